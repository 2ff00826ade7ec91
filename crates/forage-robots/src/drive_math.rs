//! The geometry between forage and a differential-drive base: planar poses
//! and the frames they are in, the motor schemas' velocity turned into a
//! forward speed and a yaw rate, and the unicycle that follows such a
//! command (the fleet double's body).

use forage_core::geom::{wrap_angle, Vec2};

/// A pose in the plane: a position and a heading (radians from +x).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose2 {
    pub pos: Vec2,
    pub yaw: f64,
}

impl Pose2 {
    pub const ORIGIN: Pose2 = Pose2 {
        pos: Vec2::ZERO,
        yaw: 0.0,
    };

    pub fn new(x: f64, y: f64, yaw: f64) -> Pose2 {
        Pose2 {
            pos: Vec2::new(x, y),
            yaw,
        }
    }

    /// `v` rotated by this pose's heading.
    fn rotate(&self, v: Vec2) -> Vec2 {
        let (s, c) = self.yaw.sin_cos();
        Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
    }

    /// `self ∘ other`: `other`, given in the frame this pose defines,
    /// expressed in the frame this pose is given in.
    pub fn compose(&self, other: &Pose2) -> Pose2 {
        Pose2 {
            pos: self.pos + self.rotate(other.pos),
            yaw: wrap_angle(self.yaw + other.yaw),
        }
    }

    /// The pose that composed with this one gives the origin.
    pub fn inverse(&self) -> Pose2 {
        let back = Pose2 {
            pos: Vec2::ZERO,
            yaw: -self.yaw,
        };
        Pose2 {
            pos: back.rotate(-self.pos),
            yaw: wrap_angle(-self.yaw),
        }
    }
}

/// How one robot's odometry frame sits in the arena. A base's odometry
/// starts wherever it was switched on, so the frame is anchored by the
/// first odometry message: at that moment the robot stands at its start
/// pose in the arena (where forage placed it; docs/robots.md, "Frames").
/// Then `arena pose = start ∘ first⁻¹ ∘ odom pose`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Anchor {
    /// Odometry frame -> arena frame.
    odom_to_arena: Pose2,
}

impl Anchor {
    /// The anchor that puts the odometry pose `first` at `start`.
    pub fn new(start: Pose2, first: Pose2) -> Anchor {
        Anchor {
            odom_to_arena: start.compose(&first.inverse()),
        }
    }

    pub fn to_arena(&self, odom: &Pose2) -> Pose2 {
        self.odom_to_arena.compose(odom)
    }
}

/// The limits of a differential-drive command.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// m/s, the scenario's `robots.max_speed`.
    pub max_speed: f64,
    /// rad/s, the scenario's unicycle `max_turn_rate`.
    pub max_turn_rate: f64,
    /// Yaw rate per radian of heading error (1/s). The simulation turns as
    /// far as it can in one step (a gain of 1/dt); against a real base with
    /// latency that overshoots and oscillates, so the command steers with a
    /// gentler proportional gain, saturated at `max_turn_rate`.
    pub turn_gain: f64,
}

/// The default [`Limits::turn_gain`]: with a round trip of 0.3 s (odometry
/// and command latency plus half a control period) a gain of 2/s keeps a
/// phase margin of about 55 degrees.
pub const DEFAULT_TURN_GAIN: f64 = 2.0;

/// A motor-schema velocity `wish` (arena frame, m/s) for a robot heading
/// `yaw`, as a differential-drive command `(forward m/s, yaw rate rad/s)`:
/// turn towards the wish at `turn_gain` per radian of error (at most
/// `max_turn_rate`), and drive forward at the wish's speed (at most
/// `max_speed`) times the cosine of the error -- full speed when facing
/// the wish, none when it lies 90 degrees or more to the side (the
/// simulation's unicycle drives forward only, the same way).
pub fn command(wish: Vec2, yaw: f64, limits: &Limits) -> (f64, f64) {
    let speed = wish.norm().min(limits.max_speed);
    if speed < forage_core::motion::STANDSTILL {
        return (0.0, 0.0);
    }
    let err = wrap_angle(wish.angle() - yaw);
    let turn = (limits.turn_gain * err).clamp(-limits.max_turn_rate, limits.max_turn_rate);
    (speed * err.cos().max(0.0), turn)
}

/// Where a unicycle at `pose` ends after following `(forward, yaw_rate)`
/// for `dt` seconds: the exact arc (a straight line when not turning).
pub fn integrate(pose: Pose2, forward: f64, yaw_rate: f64, dt: f64) -> Pose2 {
    let turn = yaw_rate * dt;
    let d = if turn.abs() < 1e-9 {
        Vec2::from_angle(pose.yaw + turn / 2.0) * (forward * dt)
    } else {
        let r = forward / yaw_rate;
        Vec2::new(
            r * ((pose.yaw + turn).sin() - pose.yaw.sin()),
            -r * ((pose.yaw + turn).cos() - pose.yaw.cos()),
        )
    };
    Pose2 {
        pos: pose.pos + d,
        yaw: wrap_angle(pose.yaw + turn),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn close(a: Pose2, b: Pose2) -> bool {
        a.pos.dist(b.pos) < 1e-9 && wrap_angle(a.yaw - b.yaw).abs() < 1e-9
    }

    #[test]
    fn compose_and_inverse_agree_with_hand_worked_frames() {
        // A frame at (2, 1) turned 90 degrees: its +x is the arena's +y.
        let f = Pose2::new(2.0, 1.0, FRAC_PI_2);
        assert!(close(
            f.compose(&Pose2::new(1.0, 0.0, 0.0)),
            Pose2::new(2.0, 2.0, FRAC_PI_2)
        ));
        assert!(close(
            f.compose(&Pose2::new(0.0, 1.0, 0.5)),
            Pose2::new(1.0, 1.0, FRAC_PI_2 + 0.5)
        ));
        for p in [f, Pose2::new(-3.0, 0.5, 2.9), Pose2::new(0.1, -7.0, -1.2)] {
            assert!(close(p.compose(&p.inverse()), Pose2::ORIGIN));
            assert!(close(p.inverse().compose(&p), Pose2::ORIGIN));
        }
    }

    #[test]
    fn the_anchor_puts_the_first_odometry_at_the_start_and_follows_motion() {
        let start = Pose2::new(5.0, 4.0, PI / 3.0);
        // The base was switched on elsewhere: odometry reads (1, -2, 0.4).
        let first = Pose2::new(1.0, -2.0, 0.4);
        let a = Anchor::new(start, first);
        assert!(close(a.to_arena(&first), start));
        // It then drives 1 m forward (in its own frame): in the arena that
        // is 1 m along the start heading.
        let moved = first.compose(&Pose2::new(1.0, 0.0, 0.0));
        let want = Pose2::new(5.0 + (PI / 3.0).cos(), 4.0 + (PI / 3.0).sin(), PI / 3.0);
        assert!(close(a.to_arena(&moved), want));
    }

    #[test]
    fn commands_turn_towards_the_wish_and_respect_the_limits() {
        let l = Limits {
            max_speed: 0.5,
            max_turn_rate: 1.0,
            turn_gain: 2.0,
        };
        // Straight ahead, too fast: clamped to max speed, no turn.
        assert_eq!(command(Vec2::new(3.0, 0.0), 0.0, &l), (0.5, 0.0));
        // 0.3 rad to the left: gain 2 -> 0.6 rad/s, speed times cos(0.3).
        let (v, w) = command(Vec2::from_angle(0.3) * 0.4, 0.0, &l);
        assert!((v - 0.4 * 0.3f64.cos()).abs() < 1e-12 && (w - 0.6).abs() < 1e-12);
        // Behind to the right: turn at the limit, do not drive.
        assert_eq!(command(Vec2::new(-0.1, -0.4), 0.0, &l), (0.0, -1.0));
        // The error wraps: heading 3.0, wish at -3.0 is 0.28 rad to the left.
        let (_, w) = command(Vec2::from_angle(-3.0), 3.0, &l);
        assert!((w - 2.0 * (2.0 * PI - 6.0)).abs() < 1e-12);
        // No wish, no motion.
        assert_eq!(command(Vec2::ZERO, 1.0, &l), (0.0, 0.0));
    }

    #[test]
    fn the_unicycle_arc_matches_many_small_steps() {
        let start = Pose2::new(1.0, 2.0, 0.7);
        let exact = integrate(start, 0.4, 0.9, 2.0);
        let mut p = start;
        for _ in 0..200_000 {
            let (s, c) = p.yaw.sin_cos();
            p.pos += Vec2::new(c, s) * (0.4 * 1e-5);
            p.yaw += 0.9 * 1e-5;
        }
        assert!(exact.pos.dist(p.pos) < 1e-5, "{exact:?} vs {p:?}");
        assert!(wrap_angle(exact.yaw - p.yaw).abs() < 1e-9);
        // A quarter circle of radius 1 from the origin facing +x ends at (1, 1) facing +y.
        let q = integrate(Pose2::ORIGIN, 1.0, 1.0, FRAC_PI_2);
        assert!(close(q, Pose2::new(1.0, 1.0, FRAC_PI_2)));
        // Straight.
        assert!(close(
            integrate(Pose2::ORIGIN, 2.0, 0.0, 0.5),
            Pose2::new(1.0, 0.0, 0.0)
        ));
    }
}
