//! The two ROS 2 messages a robot's body speaks -- `geometry_msgs/msg/Twist`
//! (the command) and `nav_msgs/msg/Odometry` (the pose it reports) -- with
//! the types they contain, each field in its `.msg` order, CDR-encoded
//! (see [`crate::cdr`]).
//!
//! Definitions (ROS 2 `common_interfaces`, `rcl_interfaces`):
//! - `builtin_interfaces/Time`: `int32 sec`, `uint32 nanosec`
//! - `std_msgs/Header`: `Time stamp`, `string frame_id`
//! - `geometry_msgs/Vector3`, `Point`: `float64 x, y, z`; `Quaternion`: `float64 x, y, z, w`
//! - `geometry_msgs/Pose`: `Point position`, `Quaternion orientation`
//! - `geometry_msgs/PoseWithCovariance`: `Pose pose`, `float64[36] covariance`
//! - `geometry_msgs/Twist`: `Vector3 linear`, `Vector3 angular`
//! - `geometry_msgs/TwistWithCovariance`: `Twist twist`, `float64[36] covariance`
//! - `nav_msgs/Odometry`: `Header header`, `string child_frame_id`,
//!   `PoseWithCovariance pose`, `TwistWithCovariance twist`

use crate::cdr::{CdrError, Reader, Writer};

/// A ROS 2 message type forage sends or receives.
pub trait Message: Sized {
    /// `package/msg/Name`, as ROS 2 tools print it.
    const TYPE_NAME: &'static str;
    /// The name rmw_zenoh puts in key expressions and liveliness tokens:
    /// `package::msg::dds_::Name_` (its `type_support_common.cpp`).
    const DDS_NAME: &'static str;
    /// The RIHS01 type hash (see [`crate::names`] for how it is computed).
    const TYPE_HASH: &'static str;

    fn write(&self, w: &mut Writer);
    fn read(r: &mut Reader) -> Result<Self, CdrError>;

    /// The CDR payload, encapsulation header included.
    fn encode(&self) -> Vec<u8> {
        let mut w = Writer::new();
        self.write(&mut w);
        w.finish()
    }

    /// Reads a payload; bytes after the message (padding) are ignored.
    fn decode(payload: &[u8]) -> Result<Self, CdrError> {
        let mut r = Reader::new(payload)?;
        Self::read(&mut r)
    }
}

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl Vector3 {
    fn write(&self, w: &mut Writer) {
        w.f64s(&[self.x, self.y, self.z]);
    }
    fn read(r: &mut Reader, field: &str) -> Result<Vector3, CdrError> {
        Ok(Vector3 {
            x: r.f64(&format!("{field}.x"))?,
            y: r.f64(&format!("{field}.y"))?,
            z: r.f64(&format!("{field}.z"))?,
        })
    }
}

/// `geometry_msgs/msg/Twist`: a velocity, linear in m/s and angular in
/// rad/s, in the robot's own frame (x forward, z up) for `cmd_vel`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Twist {
    pub linear: Vector3,
    pub angular: Vector3,
}

impl Twist {
    /// A differential-drive command: forward speed and yaw rate.
    pub fn drive(forward: f64, yaw_rate: f64) -> Twist {
        Twist {
            linear: Vector3 {
                x: forward,
                ..Vector3::default()
            },
            angular: Vector3 {
                z: yaw_rate,
                ..Vector3::default()
            },
        }
    }

    fn read_at(r: &mut Reader, field: &str) -> Result<Twist, CdrError> {
        Ok(Twist {
            linear: Vector3::read(r, &format!("{field}linear"))?,
            angular: Vector3::read(r, &format!("{field}angular"))?,
        })
    }
}

impl Message for Twist {
    const TYPE_NAME: &'static str = "geometry_msgs/msg/Twist";
    const DDS_NAME: &'static str = "geometry_msgs::msg::dds_::Twist_";
    const TYPE_HASH: &'static str = "RIHS01_9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a";

    fn write(&self, w: &mut Writer) {
        self.linear.write(w);
        self.angular.write(w);
    }
    fn read(r: &mut Reader) -> Result<Twist, CdrError> {
        Twist::read_at(r, "")
    }
}

/// `builtin_interfaces/msg/Time`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord)]
pub struct Time {
    pub sec: i32,
    pub nanosec: u32,
}

impl Time {
    /// Nanoseconds since the epoch of the sender's clock.
    pub fn nanos(self) -> i64 {
        self.sec as i64 * 1_000_000_000 + self.nanosec as i64
    }
    /// The time `ns` nanoseconds after the epoch; `None` outside `int32`
    /// seconds (years 1901-2038) or before the epoch.
    pub fn from_nanos(ns: i64) -> Option<Time> {
        if ns < 0 {
            return None;
        }
        let sec = i32::try_from(ns / 1_000_000_000).ok()?;
        Some(Time {
            sec,
            nanosec: (ns % 1_000_000_000) as u32,
        })
    }
}

/// `std_msgs/msg/Header`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Header {
    pub stamp: Time,
    pub frame_id: String,
}

/// `geometry_msgs/msg/Quaternion`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

impl Default for Quaternion {
    fn default() -> Quaternion {
        Quaternion::from_yaw(0.0)
    }
}

impl Quaternion {
    /// The rotation by `yaw` radians about z.
    pub fn from_yaw(yaw: f64) -> Quaternion {
        let h = yaw / 2.0;
        Quaternion {
            x: 0.0,
            y: 0.0,
            z: h.sin(),
            w: h.cos(),
        }
    }
    /// The rotation's yaw (about z), in (-pi, pi]; roll and pitch ignored.
    /// `None` for a quaternion too far from unit length to be a rotation.
    pub fn yaw(&self) -> Option<f64> {
        let n2 = self.x * self.x + self.y * self.y + self.z * self.z + self.w * self.w;
        if !(0.5..=1.5).contains(&n2) {
            return None;
        }
        let siny = 2.0 * (self.w * self.z + self.x * self.y);
        let cosy = 1.0 - 2.0 * (self.y * self.y + self.z * self.z);
        Some(siny.atan2(cosy))
    }
}

/// `geometry_msgs/msg/Pose` with its covariance: a pose in the odometry
/// frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseWithCovariance {
    pub position: Vector3,
    pub orientation: Quaternion,
    pub covariance: [f64; 36],
}

impl Default for PoseWithCovariance {
    fn default() -> PoseWithCovariance {
        PoseWithCovariance {
            position: Vector3::default(),
            orientation: Quaternion::default(),
            covariance: [0.0; 36],
        }
    }
}

/// `geometry_msgs/msg/TwistWithCovariance`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwistWithCovariance {
    pub twist: Twist,
    pub covariance: [f64; 36],
}

impl Default for TwistWithCovariance {
    fn default() -> TwistWithCovariance {
        TwistWithCovariance {
            twist: Twist::default(),
            covariance: [0.0; 36],
        }
    }
}

/// `nav_msgs/msg/Odometry`: where the base thinks it is in its odometry
/// frame (`header.frame_id`, usually `odom`), and its velocity in its own
/// frame (`child_frame_id`, usually `base_link` or `base_footprint`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Odometry {
    pub header: Header,
    pub child_frame_id: String,
    pub pose: PoseWithCovariance,
    pub twist: TwistWithCovariance,
}

impl Message for Odometry {
    const TYPE_NAME: &'static str = "nav_msgs/msg/Odometry";
    const DDS_NAME: &'static str = "nav_msgs::msg::dds_::Odometry_";
    const TYPE_HASH: &'static str = "RIHS01_3cc97dc7fb7502f8714462c526d369e35b603cfc34d946e3f2eda2766dfec6e0";

    fn write(&self, w: &mut Writer) {
        w.i32(self.header.stamp.sec);
        w.u32(self.header.stamp.nanosec);
        w.string(&self.header.frame_id);
        w.string(&self.child_frame_id);
        let p = &self.pose;
        p.position.write(w);
        w.f64s(&[p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w]);
        w.f64s(&p.covariance);
        self.twist.twist.write(w);
        w.f64s(&self.twist.covariance);
    }

    fn read(r: &mut Reader) -> Result<Odometry, CdrError> {
        let stamp = Time {
            sec: r.i32("header.stamp.sec")?,
            nanosec: r.u32("header.stamp.nanosec")?,
        };
        let frame_id = r.string("header.frame_id")?;
        let child_frame_id = r.string("child_frame_id")?;
        let position = Vector3::read(r, "pose.pose.position")?;
        let orientation = Quaternion {
            x: r.f64("pose.pose.orientation.x")?,
            y: r.f64("pose.pose.orientation.y")?,
            z: r.f64("pose.pose.orientation.z")?,
            w: r.f64("pose.pose.orientation.w")?,
        };
        let covariance = r.f64s::<36>("pose.covariance")?;
        let twist = Twist::read_at(r, "twist.twist.")?;
        let twist_cov = r.f64s::<36>("twist.covariance")?;
        Ok(Odometry {
            header: Header { stamp, frame_id },
            child_frame_id,
            pose: PoseWithCovariance {
                position,
                orientation,
                covariance,
            },
            twist: TwistWithCovariance {
                twist,
                covariance: twist_cov,
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yaw_survives_the_quaternion() {
        for k in -8..=8 {
            let yaw = k as f64 * 0.39;
            let back = Quaternion::from_yaw(yaw).yaw().unwrap();
            let d = forage_core::geom::wrap_angle(back - yaw);
            assert!(d.abs() < 1e-12, "{yaw} -> {back}");
        }
        let zero = Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 0.0,
        };
        assert_eq!(zero.yaw(), None);
    }

    #[test]
    fn time_splits_nanoseconds() {
        let t = Time::from_nanos(1_500_000_001).unwrap();
        assert_eq!(
            t,
            Time {
                sec: 1,
                nanosec: 500_000_001
            }
        );
        assert_eq!(t.nanos(), 1_500_000_001);
        assert_eq!(Time::from_nanos(-1), None);
        assert_eq!(Time::from_nanos(i64::MAX), None);
    }

    #[test]
    fn a_truncated_odometry_names_the_field_it_stopped_at() {
        let full = Odometry::default().encode();
        let e = Odometry::decode(&full[..100]).unwrap_err();
        assert_eq!(e.field, "pose.covariance[2]");
        let e = Odometry::decode(&full[..full.len() - 1]).unwrap_err();
        assert_eq!(e.field, "twist.covariance[35]");
        let e = Twist::decode(&Twist::default().encode()[..30]).unwrap_err();
        assert_eq!(e.field, "angular.x");
    }
}
