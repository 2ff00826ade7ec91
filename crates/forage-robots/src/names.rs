//! What rmw_zenoh (ROS 2's Zenoh middleware, `rmw_zenoh_cpp`) puts on the
//! wire besides the CDR payload: topic key expressions, the liveliness
//! tokens that make ROS 2's graph see publishers and subscriptions, the
//! attachment on every sample, and the GIDs. Learnt from rmw_zenoh's
//! `liveliness_utils.cpp`, `attachment_helpers.cpp` and `docs/design.md`
//! (the layout of rmw_zenoh_cpp 0.6 and later, i.e. Jazzy, Kilted and
//! Rolling on Zenoh 1.x); docs/robots.md, "The protocol", has the whole
//! story with examples.
//!
//! ## Type hashes
//!
//! `RIHS01_<sha256>` (ROS Interface Hashing Standard 1, REP 2011): the
//! SHA-256 of a JSON text of the type's description -- its fields (name,
//! type id, capacity, string capacity, nested type name; default values
//! left out) and those of every type it refers to, sorted by name -- as
//! `rosidl_generator_type_description` writes it (`json.dumps` with `", "`
//! and `": "` separators). The hashes in [`crate::msg`] are computed that
//! way by this crate's tests (`tests/type_hash.rs`) and agree with the
//! values ROS 2's generated code and the PyPI package `rosbags`
//! (`Typestore.hash_rihs01`, Jazzy store) give.

use crate::msg::Message;

/// The liveliness tokens' key prefix ("admin space").
pub const ADMIN_SPACE: &str = "@ros2_lv";

/// rmw_zenoh's QoS chunk for reliable, volatile, keep-last 10: a component
/// equal to rmw_zenoh's default (reliable, volatile, keep-last, depth 42,
/// infinite deadline / lifespan / lease, automatic liveliness) is left
/// empty; the depth is not the default.
pub const QOS_KEEP_LAST_10: &str = "::,10:,:,:,,";

/// The size of a GID in bytes (`RMW_GID_STORAGE_SIZE`).
pub const GID_SIZE: usize = 16;

/// Checks a ROS 2 name: tokens of ASCII letters, digits and `_`, none
/// starting with a digit, joined by single `/` (a leading `/` allowed, no
/// trailing one). The rules of `rcl`'s `rmw_validate_full_topic_name`, less
/// its length limit.
pub fn check_name(name: &str) -> Result<(), String> {
    let body = name.strip_prefix('/').unwrap_or(name);
    if body.is_empty() {
        return Err(format!("`{name}` is empty"));
    }
    for token in body.split('/') {
        if token.is_empty() {
            return Err(format!("`{name}` has an empty token (`//` or a trailing `/`)"));
        }
        if token.starts_with(|c: char| c.is_ascii_digit()) {
            return Err(format!("`{name}`: token `{token}` starts with a digit"));
        }
        if let Some(c) = token.chars().find(|c| !(c.is_ascii_alphanumeric() || *c == '_')) {
            return Err(format!(
                "`{name}`: `{c}` is not allowed (ROS names use letters, digits, `_` and `/`)"
            ));
        }
    }
    Ok(())
}

/// The namespace pattern's placeholder for the robot id.
pub const ID_PLACEHOLDER: &str = "{id}";

/// The default namespace pattern: `robot_0`, `robot_1`, ...
pub const DEFAULT_NAMESPACE: &str = "robot_{id}";

/// A robot's two topics, as fully qualified ROS names.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RobotTopics {
    /// `/robot_3`
    pub namespace: String,
    /// `/robot_3/odom`
    pub odom: String,
    /// `/robot_3/cmd_vel`
    pub cmd_vel: String,
}

/// Robot `id`'s topics under the namespace `pattern`, in which `{id}`
/// stands for the robot's id (without one, only a single robot can be
/// named: the caller checks the names are distinct).
pub fn robot_topics(pattern: &str, id: u32) -> Result<RobotTopics, String> {
    let ns = pattern.replace(ID_PLACEHOLDER, &id.to_string());
    let ns = format!("/{}", ns.trim_start_matches('/'));
    check_name(&ns).map_err(|e| format!("namespace pattern `{pattern}` gives a bad name: {e}"))?;
    Ok(RobotTopics {
        odom: format!("{ns}/odom"),
        cmd_vel: format!("{ns}/cmd_vel"),
        namespace: ns,
    })
}

/// The Zenoh key expression of topic `name` of type `M` in `domain`:
/// `<domain>/<name less its leading slash>/<DDS type name>/<type hash>`,
/// e.g. `0/robot_3/cmd_vel/geometry_msgs::msg::dds_::Twist_/RIHS01_9c45...`.
pub fn topic_key<M: Message>(domain: u32, name: &str) -> String {
    format!(
        "{domain}/{}/{}/{}",
        name.trim_start_matches('/'),
        M::DDS_NAME,
        M::TYPE_HASH
    )
}

/// The key expression forage subscribes to for topic `name` of type `M`:
/// the topic key with any type hash, so a sender whose ROS 2 computes
/// hashes differently (or not at all: Humble's `TypeHashNotSupported`)
/// still gets through (the hash it used is checked and reported).
pub fn topic_key_any_hash<M: Message>(domain: u32, name: &str) -> String {
    format!("{domain}/{}/{}/*", name.trim_start_matches('/'), M::DDS_NAME)
}

/// `/` cannot appear inside one chunk of a liveliness token: rmw_zenoh
/// writes it as `%` (and an empty name as `%`).
pub fn mangle(name: &str) -> String {
    if name.is_empty() {
        "%".into()
    } else {
        name.replace('/', "%")
    }
}

/// Who declares the tokens: one Zenoh session (its id as Zenoh prints it,
/// lowercase hex) holding one ROS 2 node.
#[derive(Clone, Debug)]
pub struct Node {
    pub domain: u32,
    pub zid: String,
    /// The node's entity id; its publishers and subscriptions count on from it.
    pub nid: u32,
    /// The node's namespace (`/` for none).
    pub namespace: String,
    pub name: String,
}

/// Whether an entity publishes or subscribes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    Publisher,
    Subscription,
}

impl Node {
    /// `@ros2_lv/<domain>/<zid>/<nid>/<nid>/NN/<enclave>/<namespace>/<name>`
    /// (enclave `%`: none set).
    pub fn token(&self) -> String {
        format!(
            "{ADMIN_SPACE}/{}/{}/{}/{}/NN/%/{}/{}",
            self.domain,
            self.zid,
            self.nid,
            self.nid,
            mangle(self.ns_chunk()),
            mangle(&self.name)
        )
    }

    /// The token of entity `eid` of this node, publishing or subscribing to
    /// topic `topic` of type `M`:
    /// `.../<eid>/MP|MS/%/<ns>/<node>/<topic>/<type>/<hash>/<qos>`.
    pub fn entity_token<M: Message>(&self, eid: u32, role: Role, topic: &str) -> String {
        let kind = match role {
            Role::Publisher => "MP",
            Role::Subscription => "MS",
        };
        format!(
            "{ADMIN_SPACE}/{}/{}/{}/{eid}/{kind}/%/{}/{}/{}/{}/{}/{QOS_KEEP_LAST_10}",
            self.domain,
            self.zid,
            self.nid,
            mangle(self.ns_chunk()),
            mangle(&self.name),
            mangle(topic),
            mangle(M::DDS_NAME),
            mangle(M::TYPE_HASH),
        )
    }

    /// rcl hands rmw the namespace `/` for none; mangled, that is `%`.
    fn ns_chunk(&self) -> &str {
        if self.namespace.is_empty() {
            "/"
        } else {
            &self.namespace
        }
    }
}

/// An entity's GID: the 128-bit XXH3 hash of its liveliness token, low 64
/// bits then high 64 bits, each little-endian (rmw_zenoh's
/// `simplified_XXH3_128bits` and `memcpy` on a little-endian host).
pub fn gid(token: &str) -> [u8; GID_SIZE] {
    let h = twox_hash::XxHash3_128::oneshot(token.as_bytes());
    let mut out = [0; GID_SIZE];
    out[..8].copy_from_slice(&(h as u64).to_le_bytes());
    out[8..].copy_from_slice(&((h >> 64) as u64).to_le_bytes());
    out
}

/// The attachment rmw_zenoh puts on every sample, 33 bytes: the sequence
/// number (`int64`, little-endian, per publisher, from 1), the source
/// timestamp (`int64` nanoseconds since the Unix epoch, little-endian),
/// then the publisher's GID as Zenoh's serializer writes a 16-byte array
/// (a LEB128 length, `0x10`, then the bytes).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Attachment {
    pub sequence: i64,
    pub source_timestamp_ns: i64,
    pub gid: [u8; GID_SIZE],
}

/// The attachment's length on the wire.
pub const ATTACHMENT_LEN: usize = 8 + 8 + 1 + GID_SIZE;

impl Attachment {
    pub fn encode(&self) -> [u8; ATTACHMENT_LEN] {
        let mut out = [0; ATTACHMENT_LEN];
        out[..8].copy_from_slice(&self.sequence.to_le_bytes());
        out[8..16].copy_from_slice(&self.source_timestamp_ns.to_le_bytes());
        out[16] = GID_SIZE as u8;
        out[17..].copy_from_slice(&self.gid);
        out
    }

    pub fn decode(bytes: &[u8]) -> Result<Attachment, String> {
        if bytes.len() != ATTACHMENT_LEN {
            return Err(format!(
                "attachment of {} bytes; rmw_zenoh's is {ATTACHMENT_LEN} (sequence number, source timestamp, GID)",
                bytes.len()
            ));
        }
        if bytes[16] != GID_SIZE as u8 {
            return Err(format!(
                "attachment's GID length is {}, not {GID_SIZE}",
                bytes[16]
            ));
        }
        let i64_at = |i: usize| {
            let mut b = [0; 8];
            b.copy_from_slice(&bytes[i..i + 8]);
            i64::from_le_bytes(b)
        };
        let mut gid = [0; GID_SIZE];
        gid.copy_from_slice(&bytes[17..]);
        Ok(Attachment {
            sequence: i64_at(0),
            source_timestamp_ns: i64_at(8),
            gid,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msg::{Odometry, Twist};

    #[test]
    fn names_follow_ros_rules() {
        assert!(check_name("/robot_3/cmd_vel").is_ok());
        assert!(check_name("fleet/tb_0").is_ok());
        for (bad, why) in [
            ("/", "empty"),
            ("/a//b", "empty token"),
            ("/a/", "empty token"),
            ("/3robot", "starts with a digit"),
            ("/robot-3", "`-` is not allowed"),
            ("/robot 3", "` ` is not allowed"),
        ] {
            let e = check_name(bad).unwrap_err();
            assert!(e.contains(why), "{bad}: {e}");
        }
    }

    #[test]
    fn robot_topics_fill_in_the_id() {
        let t = robot_topics(DEFAULT_NAMESPACE, 3).unwrap();
        assert_eq!(t.namespace, "/robot_3");
        assert_eq!(t.odom, "/robot_3/odom");
        assert_eq!(t.cmd_vel, "/robot_3/cmd_vel");
        assert_eq!(
            robot_topics("/lab/tb{id}", 12).unwrap().cmd_vel,
            "/lab/tb12/cmd_vel"
        );
        let e = robot_topics("{id}", 0).unwrap_err();
        assert!(e.contains("starts with a digit"), "{e}");
    }

    #[test]
    fn key_expressions_and_tokens_have_rmw_zenohs_layout() {
        // The layout of rmw_zenoh's design.md examples, for our types.
        assert_eq!(
            topic_key::<Twist>(0, "/robot_3/cmd_vel"),
            "0/robot_3/cmd_vel/geometry_msgs::msg::dds_::Twist_/RIHS01_9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a"
        );
        assert_eq!(
            topic_key_any_hash::<Odometry>(7, "/robot_3/odom"),
            "7/robot_3/odom/nav_msgs::msg::dds_::Odometry_/*"
        );
        let node = Node {
            domain: 0,
            zid: "8b20917502ee955ac4476e0266340d5c".into(),
            nid: 0,
            namespace: "/".into(),
            name: "forage_drive".into(),
        };
        assert_eq!(
            node.token(),
            "@ros2_lv/0/8b20917502ee955ac4476e0266340d5c/0/0/NN/%/%/forage_drive"
        );
        assert_eq!(
            node.entity_token::<Twist>(1, Role::Publisher, "/robot_3/cmd_vel"),
            "@ros2_lv/0/8b20917502ee955ac4476e0266340d5c/0/1/MP/%/%/forage_drive/%robot_3%cmd_vel/geometry_msgs::msg::dds_::Twist_/RIHS01_9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a/::,10:,:,:,,"
        );
        assert!(node
            .entity_token::<Odometry>(2, Role::Subscription, "/robot_3/odom")
            .contains("/0/2/MS/%/%/forage_drive/%robot_3%odom/nav_msgs::msg::dds_::Odometry_/"));
    }

    #[test]
    fn the_gid_is_xxh3_128_of_the_token_low_half_first() {
        // Expected bytes from the PyPI package `xxhash` 4.1.0:
        // xxhash.xxh3_128_intdigest(token) split into low and high 64 bits,
        // each packed little-endian -- the same hash computed by another
        // implementation.
        let token = "@ros2_lv/0/8b20917502ee955ac4476e0266340d5c/0/0/NN/%/%/forage_drive";
        assert_eq!(gid(token), GID_FORAGE_DRIVE_NODE);
    }

    /// See `the_gid_is_xxh3_128_of_the_token_low_half_first`.
    const GID_FORAGE_DRIVE_NODE: [u8; 16] = [
        0xf2, 0x0c, 0x94, 0x6a, 0xea, 0x5f, 0xc0, 0xf3, 0xd5, 0x8b, 0xf6, 0x84, 0xa9, 0xfa, 0x65, 0x04,
    ];

    #[test]
    fn attachments_round_trip_and_bad_ones_are_refused() {
        let a = Attachment {
            sequence: 258,
            source_timestamp_ns: 1_700_000_000_123_456_789,
            gid: [7; 16],
        };
        let b = a.encode();
        // seq 258 = 0x102, little-endian; then the timestamp; then 0x10.
        assert_eq!(&b[..8], &[2, 1, 0, 0, 0, 0, 0, 0]);
        assert_eq!(&b[8..16], &1_700_000_000_123_456_789i64.to_le_bytes());
        assert_eq!(b[16], 0x10);
        assert_eq!(Attachment::decode(&b).unwrap(), a);
        assert!(Attachment::decode(&b[..32]).unwrap_err().contains("32 bytes"));
        let mut bad = b;
        bad[16] = 15;
        assert!(Attachment::decode(&bad).unwrap_err().contains("GID length is 15"));
    }
}
