//! Golden bytes of the CDR encoding of both message types.
//!
//! How the bytes were obtained: derived by hand from the CDR rules (OMG
//! CDR / DDS-RTPS: the encapsulation header `00 01 00 00` for little-endian
//! plain CDR; every primitive aligned to its own size counted from the end
//! of that header; a string as a `uint32` length counting its NUL, the
//! bytes, the NUL; fixed arrays without a length) and the IEEE-754 bit
//! patterns of the chosen values (1.0 = 3FF0000000000000, 0.5 =
//! 3FE0..., 0.25 = 3FD0..., 2.0 = 4000..., sign bit 8 for negatives),
//! written below segment by segment with their offsets. Then
//! cross-checked against an independent encoder: the PyPI package `rosbags`
//! 0.11.9 (`get_typestore(Stores.ROS2_JAZZY).serialize_cdr(msg, type)`)
//! gives the same 52 and 724 bytes; `tests/python/test_cdr_rosbags.py`
//! repeats that check in CI against the `.hex` files this test also reads.

use forage_robots::msg::{
    Header, Message, Odometry, PoseWithCovariance, Quaternion, Time, Twist, TwistWithCovariance, Vector3,
};

/// A double's little-endian bytes from its bit pattern written by hand.
fn le(bits: u64) -> [u8; 8] {
    bits.to_le_bytes()
}

const ONE: u64 = 0x3FF0_0000_0000_0000;
const HALF: u64 = 0x3FE0_0000_0000_0000;
const QUARTER: u64 = 0x3FD0_0000_0000_0000;
const TWO: u64 = 0x4000_0000_0000_0000;
const NEG: u64 = 0x8000_0000_0000_0000;

fn golden_file(name: &str) -> Vec<u8> {
    let path = format!("{}/tests/golden/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let hex: String = text.chars().filter(|c| c.is_ascii_hexdigit()).collect();
    (0..hex.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&hex[i..i + 2], 16).unwrap())
        .collect()
}

fn twist() -> Twist {
    Twist {
        linear: Vector3 {
            x: 0.5,
            y: -0.25,
            z: 0.0,
        },
        angular: Vector3 {
            x: 0.0,
            y: 0.0,
            z: 1.0,
        },
    }
}

fn twist_bytes() -> Vec<u8> {
    let mut b = vec![0x00, 0x01, 0x00, 0x00]; // 0: CDR little-endian, no options
    b.extend(le(HALF)); // 4: linear.x = 0.5 (offset 0 after the header: aligned)
    b.extend(le(NEG | QUARTER)); // 12: linear.y = -0.25
    b.extend(le(0)); // 20: linear.z
    b.extend(le(0)); // 28: angular.x
    b.extend(le(0)); // 36: angular.y
    b.extend(le(ONE)); // 44: angular.z = 1.0
    b // 52 bytes
}

fn odometry() -> Odometry {
    let mut pose_cov = [0.0; 36];
    pose_cov[0] = 0.25;
    pose_cov[35] = 2.0;
    let mut twist_cov = [0.0; 36];
    twist_cov[7] = 1.0;
    Odometry {
        header: Header {
            stamp: Time {
                sec: 1,
                nanosec: 500_000_000,
            },
            frame_id: "odom".into(),
        },
        child_frame_id: "base_link".into(),
        pose: PoseWithCovariance {
            position: Vector3 {
                x: 2.0,
                y: -1.0,
                z: 0.0,
            },
            orientation: Quaternion {
                x: 0.0,
                y: 0.0,
                z: 0.0,
                w: 1.0,
            },
            covariance: pose_cov,
        },
        twist: TwistWithCovariance {
            twist: Twist::drive(0.5, -0.25),
            covariance: twist_cov,
        },
    }
}

fn odometry_bytes() -> Vec<u8> {
    let mut b = vec![0x00, 0x01, 0x00, 0x00]; // 0: CDR little-endian
    b.extend(1i32.to_le_bytes()); // 4: header.stamp.sec = 1
    b.extend([0x00, 0x65, 0xCD, 0x1D]); // 8: nanosec = 500000000 = 0x1DCD6500
    b.extend([5, 0, 0, 0]); // 12: frame_id length 5 ("odom" + NUL)
    b.extend(b"odom\0"); // 16..21
    b.extend([0, 0, 0]); // 21: pad to data offset 20 (a multiple of 4)
    b.extend([10, 0, 0, 0]); // 24: child_frame_id length 10
    b.extend(b"base_link\0"); // 28..38
    b.extend([0; 6]); // 38: pad to data offset 40 (a multiple of 8)
    b.extend(le(TWO)); // 44: pose.pose.position.x = 2.0
    b.extend(le(NEG | ONE)); // 52: position.y = -1.0
    b.extend(le(0)); // 60: position.z
    b.extend(le(0)); // 68: orientation.x
    b.extend(le(0)); // 76: orientation.y
    b.extend(le(0)); // 84: orientation.z
    b.extend(le(ONE)); // 92: orientation.w = 1.0
    b.extend(le(QUARTER)); // 100: pose.covariance[0] = 0.25
    b.extend([0; 34 * 8]); // 108: covariance[1..35]
    b.extend(le(TWO)); // 380: covariance[35] = 2.0
    b.extend(le(HALF)); // 388: twist.twist.linear.x = 0.5
    b.extend([0; 4 * 8]); // 396: linear.y, linear.z, angular.x, angular.y
    b.extend(le(NEG | QUARTER)); // 428: angular.z = -0.25
    b.extend([0; 7 * 8]); // 436: twist.covariance[0..7]
    b.extend(le(ONE)); // 492: twist.covariance[7] = 1.0
    b.extend([0; 28 * 8]); // 500: twist.covariance[8..36]
    b // 724 bytes
}

#[test]
fn twist_encodes_to_the_golden_bytes() {
    let golden = twist_bytes();
    assert_eq!(golden.len(), 52);
    assert_eq!(golden, golden_file("twist.hex"));
    assert_eq!(twist().encode(), golden);
    assert_eq!(Twist::decode(&golden).unwrap(), twist());
}

#[test]
fn odometry_encodes_to_the_golden_bytes() {
    let golden = odometry_bytes();
    assert_eq!(golden.len(), 724);
    assert_eq!(golden, golden_file("odometry.hex"));
    assert_eq!(odometry().encode(), golden);
    assert_eq!(Odometry::decode(&golden).unwrap(), odometry());
}

#[test]
fn big_endian_odometry_decodes_to_the_same_message() {
    // The same message in big-endian CDR (header 00 00): every multi-byte
    // value byte-reversed in place; alignment and padding are the same.
    let le_bytes = odometry_bytes();
    let mut be = le_bytes.clone();
    be[1] = 0x00;
    let mut swap = |at: usize, n: usize| be[at..at + n].reverse();
    swap(4, 4);
    swap(8, 4);
    swap(12, 4);
    swap(24, 4);
    for k in 0..((724 - 44) / 8) {
        swap(44 + 8 * k, 8);
    }
    assert_eq!(Odometry::decode(&be).unwrap(), odometry());
}

#[test]
fn trailing_padding_is_ignored() {
    let mut b = twist_bytes();
    b.extend([0, 0, 0, 0]);
    assert_eq!(Twist::decode(&b).unwrap(), twist());
}
