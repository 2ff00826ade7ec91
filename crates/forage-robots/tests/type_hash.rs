//! The RIHS01 type hashes of the two messages, computed the way ROS 2's
//! `rosidl_generator_type_description` does (REP 2011): the type's
//! description and those of every type it refers to (sorted by name), each
//! field as name and type (type id, capacity, string capacity, nested type
//! name; default values left out), written as Python's
//! `json.dumps(..., separators=(", ", ": "))` writes it, then SHA-256.
//!
//! The results agree with three other sources: ROS 2's generated C code
//! (`*__description.c`, e.g. `builtin_interfaces__msg__Time__EXPECTED_HASH`
//! = b1 06 23 5e ...; `geometry_msgs__msg__Vector3` = cc 12 fe 83 ...), the
//! PyPI package `rosbags` 0.11.9 (`Typestore.hash_rihs01`, Jazzy store),
//! and the key expressions of public rmw_zenoh users (`...Twist_/RIHS01_9c45bf16...`).

use forage_robots::msg::{Message, Odometry, Twist};
use sha2::{Digest, Sha256};

// Field type ids (type_description_interfaces/msg/FieldType.msg).
const NESTED: u32 = 1;
const INT32: u32 = 6;
const UINT32: u32 = 7;
const DOUBLE: u32 = 11;
const STRING: u32 = 17;
/// Added to an element type id for a fixed-size array.
const ARRAY: u32 = 48;

struct Field {
    name: &'static str,
    type_id: u32,
    capacity: u32,
    nested: &'static str,
}

const fn f(name: &'static str, type_id: u32) -> Field {
    Field {
        name,
        type_id,
        capacity: 0,
        nested: "",
    }
}
const fn nested(name: &'static str, ty: &'static str) -> Field {
    Field {
        name,
        type_id: NESTED,
        capacity: 0,
        nested: ty,
    }
}
const fn doubles(name: &'static str, n: u32) -> Field {
    Field {
        name,
        type_id: DOUBLE + ARRAY,
        capacity: n,
        nested: "",
    }
}

/// The `.msg` definitions, field by field.
fn definition(ty: &str) -> Vec<Field> {
    let xyz = || vec![f("x", DOUBLE), f("y", DOUBLE), f("z", DOUBLE)];
    match ty {
        "geometry_msgs/msg/Vector3" | "geometry_msgs/msg/Point" => xyz(),
        "geometry_msgs/msg/Quaternion" => {
            vec![f("x", DOUBLE), f("y", DOUBLE), f("z", DOUBLE), f("w", DOUBLE)]
        }
        "geometry_msgs/msg/Twist" => vec![
            nested("linear", "geometry_msgs/msg/Vector3"),
            nested("angular", "geometry_msgs/msg/Vector3"),
        ],
        "geometry_msgs/msg/Pose" => vec![
            nested("position", "geometry_msgs/msg/Point"),
            nested("orientation", "geometry_msgs/msg/Quaternion"),
        ],
        "geometry_msgs/msg/PoseWithCovariance" => {
            vec![
                nested("pose", "geometry_msgs/msg/Pose"),
                doubles("covariance", 36),
            ]
        }
        "geometry_msgs/msg/TwistWithCovariance" => {
            vec![
                nested("twist", "geometry_msgs/msg/Twist"),
                doubles("covariance", 36),
            ]
        }
        "builtin_interfaces/msg/Time" => vec![f("sec", INT32), f("nanosec", UINT32)],
        "std_msgs/msg/Header" => vec![
            nested("stamp", "builtin_interfaces/msg/Time"),
            f("frame_id", STRING),
        ],
        "nav_msgs/msg/Odometry" => vec![
            nested("header", "std_msgs/msg/Header"),
            f("child_frame_id", STRING),
            nested("pose", "geometry_msgs/msg/PoseWithCovariance"),
            nested("twist", "geometry_msgs/msg/TwistWithCovariance"),
        ],
        other => panic!("no definition of {other}"),
    }
}

fn referenced(ty: &str, into: &mut std::collections::BTreeSet<&'static str>) {
    for field in definition(ty) {
        if !field.nested.is_empty() && into.insert(field.nested) {
            referenced(field.nested, into);
        }
    }
}

fn description_json(ty: &str) -> String {
    let fields = definition(ty)
        .iter()
        .map(|x| {
            format!(
                "{{\"name\": \"{}\", \"type\": {{\"type_id\": {}, \"capacity\": {}, \"string_capacity\": 0, \"nested_type_name\": \"{}\"}}}}",
                x.name, x.type_id, x.capacity, x.nested
            )
        })
        .collect::<Vec<_>>()
        .join(", ");
    format!("{{\"type_name\": \"{ty}\", \"fields\": [{fields}]}}")
}

fn rihs01(ty: &str) -> String {
    let mut refs = std::collections::BTreeSet::new();
    referenced(ty, &mut refs);
    let refs = refs
        .iter()
        .map(|r| description_json(r))
        .collect::<Vec<_>>()
        .join(", ");
    let text = format!(
        "{{\"type_description\": {}, \"referenced_type_descriptions\": [{refs}]}}",
        description_json(ty)
    );
    let digest = Sha256::digest(text.as_bytes());
    let hex: String = digest.iter().map(|b| format!("{b:02x}")).collect();
    format!("RIHS01_{hex}")
}

#[test]
fn the_hashes_in_the_code_are_the_computed_ones() {
    assert_eq!(rihs01(Twist::TYPE_NAME), Twist::TYPE_HASH);
    assert_eq!(rihs01(Odometry::TYPE_NAME), Odometry::TYPE_HASH);
}

#[test]
fn nested_types_match_ros_2s_generated_code() {
    // `builtin_interfaces__msg__Time__EXPECTED_HASH` and
    // `geometry_msgs__msg__Vector3__EXPECTED_HASH` in ROS 2's generated
    // `*__description.c` files begin with these bytes.
    assert!(rihs01("builtin_interfaces/msg/Time").starts_with("RIHS01_b106235e25a4c5ed35098aa0a61a3ee9"));
    assert!(rihs01("geometry_msgs/msg/Vector3").starts_with("RIHS01_cc12fe83e4c02719f1ce8070bfd14aec"));
}
