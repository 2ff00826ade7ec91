//! One robot's link as `forage drive` sees it: which odometry messages to
//! believe, when the robot counts as gone and when it is back, and what was
//! observed (rates, latencies, losses). No network here: the transport
//! hands each sample in with its arrival times, which makes every fault
//! testable with made-up samples.

use crate::drive_math::Pose2;
use crate::msg::{Message, Odometry};
use crate::names::Attachment;
use serde::Serialize;

/// When a sample arrived: seconds on the run's monotonic clock (timeouts
/// and rates), and the wall clock in nanoseconds since the Unix epoch
/// (compared with the sender's timestamps: latency and age).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arrival {
    pub mono_s: f64,
    pub unix_ns: i64,
}

/// A pose the robot reported, in its odometry frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OdomPose {
    pub pose: Pose2,
    /// The sender's time of the measurement (ns since the Unix epoch): the
    /// attachment's source timestamp, or the header stamp without one.
    pub stamp_ns: i64,
    pub arrival: Arrival,
}

/// Why a sample was not believed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Drop {
    /// Not an Odometry in CDR, a bad attachment, or a pose that is no pose.
    Malformed,
    /// A sequence number not above the last one from the same publisher
    /// (a duplicate or a reordered sample).
    OutOfOrder,
    /// Older than the newest pose already taken, or older than the age limit.
    Stale,
}

impl Drop {
    pub fn name(self) -> &'static str {
        match self {
            Drop::Malformed => "malformed",
            Drop::OutOfOrder => "out of order",
            Drop::Stale => "stale",
        }
    }
}

/// A change of a robot's standing, for the control loop to act on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Change {
    /// Silent for longer than the timeout.
    Lost,
    /// A fresh pose after being lost.
    Back,
}

/// The link's limits (wall-clock seconds).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkLimits {
    /// A robot whose last believed pose arrived longer ago than this is lost.
    pub timeout_s: f64,
    /// A pose measured longer ago than this (by the sender's clock) is stale.
    pub max_age_s: f64,
}

/// Latency samples kept per robot; later ones are counted, not kept.
const MAX_SAMPLES: usize = 1 << 20;

/// One robot's link.
#[derive(Clone, Debug)]
pub struct Link {
    limits: LinkLimits,
    /// The last sequence number seen from the current publisher, and its GID.
    last_seq: Option<([u8; 16], i64)>,
    newest_stamp_ns: Option<i64>,
    /// The newest believed pose not yet taken by the control loop.
    fresh: Option<OdomPose>,
    /// The newest believed pose ever.
    last: Option<OdomPose>,
    lost: bool,
    stats: Stats,
}

#[derive(Clone, Debug, Default)]
struct Stats {
    received: u64,
    accepted: u64,
    /// Sequence numbers skipped (messages that never came).
    gaps: u64,
    /// Samples whose sequence could be followed (with an attachment).
    sequenced: u64,
    dropped: [u64; 3],
    first_accepted_s: Option<f64>,
    last_accepted_s: Option<f64>,
    latencies_ms: Vec<f64>,
    commands: u64,
    first_command_s: Option<f64>,
    last_command_s: Option<f64>,
    /// Type hashes seen that differ from ours.
    foreign_hash: Option<String>,
}

impl Link {
    pub fn new(limits: LinkLimits) -> Link {
        Link {
            limits,
            last_seq: None,
            newest_stamp_ns: None,
            fresh: None,
            last: None,
            lost: false,
            stats: Stats::default(),
        }
    }

    /// Takes one odometry sample: its CDR payload, its attachment if it had
    /// one, and the type hash of the key it came on. `Ok` if believed.
    pub fn receive(
        &mut self,
        payload: &[u8],
        attachment: Option<&[u8]>,
        key_hash: &str,
        at: Arrival,
    ) -> Result<(), (Drop, String)> {
        self.stats.received += 1;
        let r = self.judge(payload, attachment, key_hash, at);
        match &r {
            Ok(p) => {
                self.stats.accepted += 1;
                self.stats.first_accepted_s.get_or_insert(at.mono_s);
                self.stats.last_accepted_s = Some(at.mono_s);
                if self.stats.latencies_ms.len() < MAX_SAMPLES {
                    self.stats
                        .latencies_ms
                        .push((at.unix_ns - p.stamp_ns) as f64 / 1e6);
                }
                self.newest_stamp_ns = Some(p.stamp_ns);
                self.fresh = Some(*p);
                self.last = Some(*p);
            }
            Err((d, _)) => self.stats.dropped[*d as usize] += 1,
        }
        r.map(|_| ())
    }

    fn judge(
        &mut self,
        payload: &[u8],
        attachment: Option<&[u8]>,
        key_hash: &str,
        at: Arrival,
    ) -> Result<OdomPose, (Drop, String)> {
        let att = match attachment.map(Attachment::decode) {
            Some(Err(e)) => return Err((Drop::Malformed, e)),
            Some(Ok(a)) => Some(a),
            None => None,
        };
        let odom =
            Odometry::decode(payload).map_err(|e| (Drop::Malformed, format!("not an Odometry: {e}")))?;
        let Some(yaw) = odom.pose.orientation.yaw() else {
            return Err((
                Drop::Malformed,
                format!(
                    "orientation {:?} is not a rotation (not of unit length)",
                    odom.pose.orientation
                ),
            ));
        };
        if key_hash != Odometry::TYPE_HASH && self.stats.foreign_hash.is_none() {
            self.stats.foreign_hash = Some(key_hash.to_string());
        }
        if let Some(a) = att {
            self.stats.sequenced += 1;
            match self.last_seq {
                Some((gid, last)) if gid == a.gid && a.sequence <= last => {
                    return Err((
                        Drop::OutOfOrder,
                        format!("sequence number {} after {last}", a.sequence),
                    ))
                }
                Some((gid, last)) if gid == a.gid => self.stats.gaps += (a.sequence - last - 1) as u64,
                // A new publisher (the robot's driver restarted): count afresh.
                _ => {}
            }
            self.last_seq = Some((a.gid, a.sequence));
        }
        let stamp_ns = att.map_or(odom.header.stamp.nanos(), |a| a.source_timestamp_ns);
        if let Some(newest) = self.newest_stamp_ns {
            if stamp_ns <= newest {
                return Err((
                    Drop::Stale,
                    format!(
                        "measured {:.3} s before the newest pose already taken",
                        (newest - stamp_ns) as f64 / 1e9
                    ),
                ));
            }
        }
        let age_s = (at.unix_ns - stamp_ns) as f64 / 1e9;
        if age_s > self.limits.max_age_s {
            return Err((
                Drop::Stale,
                format!(
                    "measured {age_s:.3} s ago, over the {} s age limit (are the clocks synchronised?)",
                    self.limits.max_age_s
                ),
            ));
        }
        let p = odom.pose.position;
        Ok(OdomPose {
            pose: Pose2::new(p.x, p.y, yaw),
            stamp_ns,
            arrival: at,
        })
    }

    /// The newest believed pose that the control loop has not taken yet.
    pub fn take_fresh(&mut self) -> Option<OdomPose> {
        self.fresh.take()
    }

    /// The newest believed pose ever (kept while the robot is lost).
    pub fn last(&self) -> Option<&OdomPose> {
        self.last.as_ref()
    }

    /// Whether the robot counts as gone.
    pub fn is_lost(&self) -> bool {
        self.lost
    }

    /// Looks at the clock: a robot heard from within the timeout is up, one
    /// silent for longer is lost. Says when that changes. A robot never
    /// heard from is not judged here (the control loop waits for each
    /// robot's first pose before the mission starts).
    pub fn check(&mut self, now_s: f64) -> Option<Change> {
        let heard = self.last.map(|p| p.arrival.mono_s)?;
        let silent = now_s - heard > self.limits.timeout_s;
        match (self.lost, silent) {
            (false, true) => {
                self.lost = true;
                Some(Change::Lost)
            }
            (true, false) => {
                self.lost = false;
                Some(Change::Back)
            }
            _ => None,
        }
    }

    /// Counts a command sent at `now_s`.
    pub fn sent(&mut self, now_s: f64) {
        self.stats.commands += 1;
        self.stats.first_command_s.get_or_insert(now_s);
        self.stats.last_command_s = Some(now_s);
    }

    /// What was observed, for the report.
    pub fn observed(&self) -> Observed {
        let s = &self.stats;
        let rate = |n: u64, a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(a), Some(b)) if b > a && n > 1 => Some((n - 1) as f64 / (b - a)),
            _ => None,
        };
        Observed {
            odom_received: s.received,
            odom_accepted: s.accepted,
            odom_rate_hz: rate(s.accepted, s.first_accepted_s, s.last_accepted_s),
            odom_lost: s.gaps,
            odom_loss: (s.sequenced > 0).then(|| s.gaps as f64 / (s.gaps + s.sequenced) as f64),
            dropped_malformed: s.dropped[Drop::Malformed as usize],
            dropped_out_of_order: s.dropped[Drop::OutOfOrder as usize],
            dropped_stale: s.dropped[Drop::Stale as usize],
            latency_ms: Quantiles::of(&s.latencies_ms),
            commands_sent: s.commands,
            command_rate_hz: rate(s.commands, s.first_command_s, s.last_command_s),
            foreign_type_hash: s.foreign_hash.clone(),
        }
    }
}

/// What one robot's link showed over the run.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct Observed {
    /// Odometry samples that arrived, believed or not.
    pub odom_received: u64,
    pub odom_accepted: u64,
    /// Believed odometry per wall-clock second, between the first and the last.
    pub odom_rate_hz: Option<f64>,
    /// Odometry samples that never arrived (gaps in rmw_zenoh's sequence numbers).
    pub odom_lost: u64,
    /// `odom_lost` over the samples sent; none without sequence numbers.
    pub odom_loss: Option<f64>,
    pub dropped_malformed: u64,
    pub dropped_out_of_order: u64,
    pub dropped_stale: u64,
    /// Arrival minus the sender's timestamp, over believed samples (one
    /// clock on one machine; across machines it includes the clock offset).
    pub latency_ms: Option<Quantiles>,
    pub commands_sent: u64,
    pub command_rate_hz: Option<f64>,
    /// A type hash other than ours on the odometry key (a ROS 2 that
    /// hashes differently: check the message definitions agree).
    pub foreign_type_hash: Option<String>,
}

/// A summary of a set of samples.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct Quantiles {
    pub count: usize,
    pub mean: f64,
    pub p50: f64,
    pub p95: f64,
    pub max: f64,
}

impl Quantiles {
    /// Nearest-rank quantiles; none of no samples.
    pub fn of(samples: &[f64]) -> Option<Quantiles> {
        if samples.is_empty() {
            return None;
        }
        let mut v = samples.to_vec();
        v.sort_by(f64::total_cmp);
        let rank = |q: f64| v[((q * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1];
        Some(Quantiles {
            count: v.len(),
            mean: v.iter().sum::<f64>() / v.len() as f64,
            p50: rank(0.5),
            p95: rank(0.95),
            max: v[v.len() - 1],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msg::{Header, Quaternion, Time};

    const LIMITS: LinkLimits = LinkLimits {
        timeout_s: 1.0,
        max_age_s: 0.5,
    };
    const GID: [u8; 16] = [9; 16];
    /// The sender's clock at the start: 1000 s after the epoch.
    const T0: i64 = 1_000_000_000_000;

    fn odom(x: f64, stamp_ns: i64) -> Vec<u8> {
        Odometry {
            header: Header {
                stamp: Time::from_nanos(stamp_ns).unwrap(),
                frame_id: "odom".into(),
            },
            child_frame_id: "base_link".into(),
            ..Odometry::default()
        }
        .tap(|o| o.pose.position.x = x)
        .encode()
    }

    trait Tap: Sized {
        fn tap(mut self, f: impl FnOnce(&mut Self)) -> Self {
            f(&mut self);
            self
        }
    }
    impl Tap for Odometry {}

    fn att(seq: i64, stamp_ns: i64) -> Vec<u8> {
        Attachment {
            sequence: seq,
            source_timestamp_ns: stamp_ns,
            gid: GID,
        }
        .encode()
        .to_vec()
    }

    /// Arrives `delay_ms` after it was sent at `t` seconds.
    fn at(t: f64, delay_ms: f64) -> Arrival {
        Arrival {
            mono_s: t + delay_ms / 1e3,
            unix_ns: T0 + ((t * 1e3 + delay_ms) * 1e6) as i64,
        }
    }

    fn stamp(t: f64) -> i64 {
        T0 + (t * 1e9) as i64
    }

    fn send(l: &mut Link, seq: i64, t: f64, delay_ms: f64) -> Result<(), (Drop, String)> {
        let s = stamp(t);
        l.receive(
            &odom(t, s),
            Some(&att(seq, s)),
            Odometry::TYPE_HASH,
            at(t, delay_ms),
        )
    }

    #[test]
    fn in_order_samples_are_believed_and_measured() {
        let mut l = Link::new(LIMITS);
        for k in 0..=20 {
            send(&mut l, k + 1, k as f64 * 0.05, 10.0 + k as f64).unwrap();
        }
        let p = l.take_fresh().unwrap();
        assert_eq!(p.pose.pos.x, 1.0);
        assert_eq!(l.take_fresh(), None);
        let o = l.observed();
        assert_eq!((o.odom_received, o.odom_accepted, o.odom_lost), (21, 21, 0));
        // From the first arrival (0.010 s) to the last (1.030 s).
        assert!((o.odom_rate_hz.unwrap() - 20.0 / 1.02).abs() < 1e-6);
        let q = o.latency_ms.unwrap();
        // Latencies 10..30 ms: nearest-rank median is the 11th, 20 ms.
        assert!(
            (q.p50 - 20.0).abs() < 1e-3 && (q.max - 30.0).abs() < 1e-3,
            "{q:?}"
        );
        assert_eq!(o.odom_loss, Some(0.0));
    }

    #[test]
    fn gaps_count_as_losses_and_reordered_samples_are_dropped() {
        let mut l = Link::new(LIMITS);
        send(&mut l, 1, 0.0, 5.0).unwrap();
        send(&mut l, 4, 0.15, 5.0).unwrap(); // 2 and 3 never come
        let e = send(&mut l, 3, 0.10, 80.0).unwrap_err(); // 3 comes late after all
        assert_eq!(e.0, Drop::OutOfOrder);
        assert!(e.1.contains("sequence number 3 after 4"), "{}", e.1);
        let e = send(&mut l, 4, 0.15, 9.0).unwrap_err(); // a duplicate
        assert_eq!(e.0, Drop::OutOfOrder);
        let o = l.observed();
        assert_eq!((o.odom_lost, o.dropped_out_of_order, o.odom_accepted), (2, 2, 2));
        // 2 lost of the 6 that were sent (4 sequenced arrivals + 2 gaps).
        assert!((o.odom_loss.unwrap() - 2.0 / 6.0).abs() < 1e-12);
    }

    #[test]
    fn old_poses_are_stale_and_bad_bytes_are_malformed() {
        let mut l = Link::new(LIMITS);
        let e = send(&mut l, 1, 0.0, 600.0).unwrap_err();
        assert_eq!(e.0, Drop::Stale);
        assert!(e.1.contains("over the 0.5 s age limit"), "{}", e.1);
        send(&mut l, 2, 1.0, 5.0).unwrap();
        // Without an attachment the header stamp orders them.
        let s = stamp(0.9);
        let e = l
            .receive(&odom(0.9, s), None, Odometry::TYPE_HASH, at(0.9, 120.0))
            .unwrap_err();
        assert_eq!(e.0, Drop::Stale);
        let e = l
            .receive(&[0, 1, 0, 0, 1], None, Odometry::TYPE_HASH, at(1.1, 1.0))
            .unwrap_err();
        assert_eq!(e.0, Drop::Malformed);
        assert!(e.1.contains("header.stamp.sec"), "{}", e.1);
        let e = l
            .receive(
                &odom(1.2, stamp(1.2)),
                Some(&[1, 2, 3]),
                Odometry::TYPE_HASH,
                at(1.2, 1.0),
            )
            .unwrap_err();
        assert!(
            e.0 == Drop::Malformed && e.1.contains("attachment of 3 bytes"),
            "{}",
            e.1
        );
        let mut bad = Odometry::default();
        bad.pose.orientation = Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 0.0,
        };
        bad.header.stamp = Time::from_nanos(stamp(1.3)).unwrap();
        let e = l
            .receive(&bad.encode(), None, Odometry::TYPE_HASH, at(1.3, 1.0))
            .unwrap_err();
        assert!(e.1.contains("not a rotation"), "{}", e.1);
        let o = l.observed();
        assert_eq!((o.dropped_stale, o.dropped_malformed, o.odom_accepted), (2, 3, 1));
    }

    #[test]
    fn silence_past_the_timeout_loses_the_robot_and_a_fresh_pose_brings_it_back() {
        let mut l = Link::new(LIMITS);
        assert_eq!(l.check(5.0), None, "never heard: not judged");
        send(&mut l, 1, 0.0, 0.0).unwrap();
        assert_eq!(l.check(0.9), None);
        assert_eq!(l.check(1.01), Some(Change::Lost));
        assert!(l.is_lost());
        assert_eq!(l.check(3.0), None);
        send(&mut l, 2, 3.0, 0.0).unwrap();
        assert_eq!(l.check(3.0), Some(Change::Back));
        assert!(!l.is_lost());
    }

    #[test]
    fn a_restarted_publisher_is_followed_afresh() {
        let mut l = Link::new(LIMITS);
        send(&mut l, 50, 0.0, 1.0).unwrap();
        // Same robot, new driver process: new GID, numbering from 1 again.
        let s = stamp(0.1);
        let a = Attachment {
            sequence: 1,
            source_timestamp_ns: s,
            gid: [1; 16],
        }
        .encode();
        l.receive(&odom(0.1, s), Some(&a), Odometry::TYPE_HASH, at(0.1, 1.0))
            .unwrap();
        assert_eq!(l.observed().odom_lost, 0);
    }

    #[test]
    fn quantiles_use_nearest_rank() {
        let v: Vec<f64> = (1..=100).rev().map(f64::from).collect();
        let q = Quantiles::of(&v).unwrap();
        assert_eq!((q.p50, q.p95, q.max, q.count), (50.0, 95.0, 100.0, 100));
        assert!((q.mean - 50.5).abs() < 1e-12);
        assert_eq!(Quantiles::of(&[]), None);
    }
}
