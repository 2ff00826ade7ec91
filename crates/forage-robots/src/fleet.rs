//! The fleet double (`forage fleet`): the robots' bodies, simulated, on
//! the other side of the network. Each body is a unicycle that follows the
//! last `cmd_vel` it received and reports `odom` at a fixed rate, in its
//! own odometry frame starting at the origin; the network between can be
//! made worse on purpose (latency, jitter, loss, position noise) and a
//! body can die or fall silent for a while.
//!
//! [`Bodies`] is the simulation with no network (tests drive it with
//! made-up commands and clocks); [`run`] puts it on a [`Bus`].

use crate::bus::{unix_ns, Bus, Inbound, Publisher};
use crate::drive_math::{integrate, Pose2};
use crate::msg::{
    Header, Message, Odometry, PoseWithCovariance, Quaternion, Time, Twist, TwistWithCovariance, Vector3,
};
use crate::names::{robot_topics, Attachment};
use crate::throttle::Throttle;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// What the network and the bodies do (times in wall-clock seconds).
#[derive(Clone, Debug, PartialEq)]
pub struct FleetOptions {
    /// Odometry messages per second and robot.
    pub odom_rate_hz: f64,
    /// Delay of every message, each way.
    pub latency_s: f64,
    /// An extra delay drawn uniformly from [0, jitter] per message: samples
    /// can overtake each other.
    pub jitter_s: f64,
    /// Probability that a message (either way) is lost.
    pub loss: f64,
    /// Standard deviation of the reported position (m) and heading (rad).
    pub noise_m: f64,
    pub noise_rad: f64,
    /// Robots that die (stop moving and answering for good) this many
    /// seconds after the first command arrives.
    pub kills: Vec<(u32, f64)>,
    /// Robots whose radio is down from..until (seconds after the first
    /// command): no odometry out, no commands in; their bodies stop.
    pub silences: Vec<(u32, f64, f64)>,
    /// A body that has had no command for this long stops (as bases with
    /// a `cmd_vel` watchdog do).
    pub cmd_timeout_s: f64,
    pub seed: u64,
}

impl Default for FleetOptions {
    fn default() -> FleetOptions {
        FleetOptions {
            odom_rate_hz: 20.0,
            latency_s: 0.0,
            jitter_s: 0.0,
            loss: 0.0,
            noise_m: 0.0,
            noise_rad: 0.0,
            kills: Vec::new(),
            silences: Vec::new(),
            cmd_timeout_s: 0.5,
            seed: 0,
        }
    }
}

impl FleetOptions {
    /// Checks the values against `robots` bodies.
    pub fn check(&self, robots: u32) -> Result<(), String> {
        let nonneg = |name: &str, v: f64| {
            if v >= 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(format!("{name} must be a number of at least 0, got {v}"))
            }
        };
        if !(self.odom_rate_hz > 0.0 && self.odom_rate_hz <= 1000.0) {
            return Err(format!(
                "--odom-rate must be above 0 and at most 1000 Hz, got {}",
                self.odom_rate_hz
            ));
        }
        nonneg("--latency", self.latency_s)?;
        nonneg("--jitter", self.jitter_s)?;
        nonneg("--noise", self.noise_m)?;
        nonneg("--yaw-noise", self.noise_rad)?;
        if !(self.cmd_timeout_s > 0.0 && self.cmd_timeout_s.is_finite()) {
            return Err(format!(
                "--cmd-timeout must be above 0, got {}",
                self.cmd_timeout_s
            ));
        }
        if !(0.0..1.0).contains(&self.loss) {
            return Err(format!(
                "--loss must be at least 0 and below 1, got {}",
                self.loss
            ));
        }
        let robot = |flag: &str, r: u32| {
            if r < robots {
                Ok(())
            } else {
                Err(format!(
                    "{flag}: there is no robot {r} (the fleet has robots 0 to {})",
                    robots.saturating_sub(1)
                ))
            }
        };
        for &(r, t) in &self.kills {
            robot("--kill", r)?;
            nonneg("--kill's time", t)?;
        }
        for &(r, a, b) in &self.silences {
            robot("--silence", r)?;
            nonneg("--silence's start", a)?;
            if !(b > a && b.is_finite()) {
                return Err(format!(
                    "--silence {r}@{a}..{b}: the end must come after the start"
                ));
            }
        }
        Ok(())
    }
}

/// A message on its way, due at `due_s`.
#[derive(Clone, Debug)]
struct InFlight<T> {
    due_s: f64,
    robot: usize,
    item: T,
}

/// Messages in flight, handed over in order of their due times (equal
/// times in the order they were sent).
#[derive(Clone, Debug)]
struct Wire<T> {
    queue: VecDeque<InFlight<T>>,
}

impl<T> Wire<T> {
    fn new() -> Wire<T> {
        Wire {
            queue: VecDeque::new(),
        }
    }
    fn push(&mut self, m: InFlight<T>) {
        let at = self.queue.partition_point(|q| q.due_s <= m.due_s);
        self.queue.insert(at, m);
    }
    fn pop_due(&mut self, now_s: f64) -> Option<InFlight<T>> {
        if self.queue.front().is_some_and(|m| m.due_s <= now_s) {
            self.queue.pop_front()
        } else {
            None
        }
    }
}

#[derive(Clone, Debug)]
struct Body {
    pose: Pose2,
    /// The command being followed: (forward, yaw rate), and since when.
    cmd: (f64, f64),
    cmd_since_s: f64,
    /// The newest command's source timestamp (older ones are ignored).
    cmd_stamp_ns: i64,
    /// Up to when the pose is integrated.
    at_s: f64,
    dead: bool,
}

impl Body {
    /// Integrates up to `t`: the command until the watchdog stops it.
    fn advance(&mut self, t: f64, cmd_timeout_s: f64) {
        if t <= self.at_s || self.dead {
            self.at_s = self.at_s.max(t);
            return;
        }
        let stop_at = self.cmd_since_s + cmd_timeout_s;
        let moving_until = t.min(stop_at);
        if moving_until > self.at_s {
            self.pose = integrate(self.pose, self.cmd.0, self.cmd.1, moving_until - self.at_s);
        }
        if t >= stop_at {
            self.cmd = (0.0, 0.0);
        }
        self.at_s = t;
    }
}

/// An odometry message ready to go out, and its measurement time.
#[derive(Clone, Debug, PartialEq)]
pub struct OdomOut {
    pub robot: usize,
    pub odom: Odometry,
    pub stamp_ns: i64,
}

/// The bodies and the network between them and `forage drive`.
pub struct Bodies {
    opts: FleetOptions,
    bodies: Vec<Body>,
    commands: Wire<(Twist, i64)>,
    odometry: Wire<OdomOut>,
    /// When the first command arrived (the clock of kills and silences).
    started_s: Option<f64>,
    next_odom_s: f64,
    rng: ChaCha8Rng,
    /// Commands taken and lost, per robot.
    pub received: Vec<u64>,
    pub lost: Vec<u64>,
}

impl Bodies {
    pub fn new(robots: usize, opts: FleetOptions) -> Bodies {
        Bodies {
            rng: ChaCha8Rng::seed_from_u64(opts.seed),
            opts,
            bodies: vec![
                Body {
                    pose: Pose2::ORIGIN,
                    cmd: (0.0, 0.0),
                    cmd_since_s: 0.0,
                    cmd_stamp_ns: i64::MIN,
                    at_s: 0.0,
                    dead: false,
                };
                robots
            ],
            commands: Wire::new(),
            odometry: Wire::new(),
            started_s: None,
            next_odom_s: 0.0,
            received: vec![0; robots],
            lost: vec![0; robots],
        }
    }

    fn delay(&mut self) -> f64 {
        self.opts.latency_s + self.opts.jitter_s * self.rng.random::<f64>()
    }

    fn lose(&mut self) -> bool {
        self.opts.loss > 0.0 && self.rng.random::<f64>() < self.opts.loss
    }

    /// A standard normal draw (Box-Muller).
    fn gauss(&mut self) -> f64 {
        let u: f64 = 1.0 - self.rng.random::<f64>();
        let v: f64 = self.rng.random::<f64>();
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }

    /// Seconds since the first command, if one came.
    fn mission_s(&self, now_s: f64) -> Option<f64> {
        self.started_s.map(|s| now_s - s)
    }

    fn silent(&self, robot: usize, now_s: f64) -> bool {
        let Some(m) = self.mission_s(now_s) else {
            return false;
        };
        self.opts
            .silences
            .iter()
            .any(|&(r, a, b)| r as usize == robot && m >= a && m < b)
    }

    /// A command for `robot` arrived at `now_s` (its source timestamp
    /// `stamp_ns`): it will reach the body after the latency, unless lost.
    pub fn command(&mut self, robot: usize, twist: Twist, stamp_ns: i64, now_s: f64) {
        self.started_s.get_or_insert(now_s);
        if robot >= self.bodies.len() || self.silent(robot, now_s) || self.lose() {
            if let Some(l) = self.lost.get_mut(robot) {
                *l += 1;
            }
            return;
        }
        let due_s = now_s + self.delay();
        self.commands.push(InFlight {
            due_s,
            robot,
            item: (twist, stamp_ns),
        });
    }

    /// Moves every body to `now_s` and returns the odometry due to arrive
    /// at the other end by then (`unix_ns` is the wall clock at `now_s`).
    pub fn tick(&mut self, now_s: f64, unix_now_ns: i64) -> Vec<OdomOut> {
        let timeout = self.opts.cmd_timeout_s;
        // Kills due by now.
        if let Some(m) = self.mission_s(now_s) {
            for &(r, t) in &self.opts.kills {
                let b = &mut self.bodies[r as usize];
                if !b.dead && m >= t {
                    let at = self.started_s.unwrap_or(0.0) + t;
                    b.advance(at, timeout);
                    b.dead = true;
                }
            }
        }
        // Commands reaching their bodies, in order.
        while let Some(m) = self.commands.pop_due(now_s) {
            let b = &mut self.bodies[m.robot];
            let (twist, stamp) = m.item;
            if stamp <= b.cmd_stamp_ns {
                continue;
            }
            b.advance(m.due_s, timeout);
            b.cmd = (twist.linear.x, twist.angular.z);
            b.cmd_since_s = m.due_s;
            b.cmd_stamp_ns = stamp;
            self.received[m.robot] += 1;
        }
        for b in &mut self.bodies {
            b.advance(now_s, timeout);
        }
        // Measurements at the odometry rate, sent with their delay.
        let period = 1.0 / self.opts.odom_rate_hz;
        while self.next_odom_s <= now_s {
            let at_s = self.next_odom_s;
            self.next_odom_s += period;
            let stamp_ns = unix_now_ns - ((now_s - at_s) * 1e9) as i64;
            for r in 0..self.bodies.len() {
                if self.bodies[r].dead || self.silent(r, at_s) || self.lose() {
                    continue;
                }
                let odom = self.measure(r, stamp_ns);
                let due_s = at_s + self.delay();
                self.odometry.push(InFlight {
                    due_s,
                    robot: r,
                    item: OdomOut {
                        robot: r,
                        odom,
                        stamp_ns,
                    },
                });
            }
        }
        let mut out = Vec::new();
        while let Some(m) = self.odometry.pop_due(now_s) {
            out.push(m.item);
        }
        out
    }

    fn measure(&mut self, r: usize, stamp_ns: i64) -> Odometry {
        let (nm, nr) = (self.opts.noise_m, self.opts.noise_rad);
        let (dx, dy, dyaw) = if nm > 0.0 || nr > 0.0 {
            (nm * self.gauss(), nm * self.gauss(), nr * self.gauss())
        } else {
            (0.0, 0.0, 0.0)
        };
        let b = &self.bodies[r];
        let mut pose_cov = [0.0; 36];
        pose_cov[0] = nm * nm;
        pose_cov[7] = nm * nm;
        pose_cov[35] = nr * nr;
        Odometry {
            header: Header {
                stamp: Time::from_nanos(stamp_ns).unwrap_or_default(),
                frame_id: "odom".into(),
            },
            child_frame_id: "base_link".into(),
            pose: PoseWithCovariance {
                position: Vector3 {
                    x: b.pose.pos.x + dx,
                    y: b.pose.pos.y + dy,
                    z: 0.0,
                },
                orientation: Quaternion::from_yaw(b.pose.yaw + dyaw),
                covariance: pose_cov,
            },
            twist: TwistWithCovariance {
                twist: Twist::drive(b.cmd.0, b.cmd.1),
                covariance: [0.0; 36],
            },
        }
    }

    /// Body `r`'s true pose in its odometry frame.
    pub fn pose(&self, r: usize) -> Pose2 {
        self.bodies[r].pose
    }

    pub fn is_dead(&self, r: usize) -> bool {
        self.bodies[r].dead
    }
}

/// How [`run`] ends.
#[derive(Clone, Debug, PartialEq)]
pub struct FleetSummary {
    pub commands_received: Vec<u64>,
    pub commands_lost: Vec<u64>,
}

/// Runs the bodies on `bus` until `stop` is set: per robot, subscribes
/// to `cmd_vel` and publishes `odom` under the namespace pattern; `ready`
/// is called once they are declared. `note` hears warnings (malformed
/// commands, at most one per robot and kind every few seconds).
pub fn run(
    bus: &mut Bus,
    robots: u32,
    namespace: &str,
    opts: FleetOptions,
    stop: &AtomicBool,
    note: &mut dyn FnMut(&str),
    ready: &mut dyn FnMut(),
) -> Result<FleetSummary, String> {
    let epoch = Instant::now();
    let (tx, rx) = std::sync::mpsc::channel::<Inbound>();
    let mut pubs: Vec<Publisher<Odometry>> = Vec::new();
    for r in 0..robots {
        let t = robot_topics(namespace, r)?;
        bus.subscribe::<Twist>(&t.cmd_vel, r as usize, tx.clone())?;
        pubs.push(bus.publisher::<Odometry>(&t.odom)?);
    }
    drop(tx);
    ready();
    let mut bodies = Bodies::new(robots as usize, opts);
    let mut throttle = Throttle::default();
    // Physics and delivery at 200 Hz: a message is handed over within 5 ms
    // of its due time.
    let tick = Duration::from_millis(5);
    let mut next = Instant::now();
    while !stop.load(Ordering::Relaxed) {
        let now_s = epoch.elapsed().as_secs_f64();
        while let Ok(m) = rx.try_recv() {
            let bad = |why: String| format!("robot {}: cmd_vel dropped: {why}", m.tag);
            let stamp = match m.attachment.as_deref().map(Attachment::decode) {
                Some(Ok(a)) => a.source_timestamp_ns,
                Some(Err(e)) => {
                    if let Some(line) = throttle.warn(now_s, m.tag as u32, "malformed", || bad(e)) {
                        note(&line);
                    }
                    continue;
                }
                None => m.arrival.unix_ns,
            };
            match Twist::decode(&m.payload) {
                Ok(tw) => bodies.command(m.tag, tw, stamp, now_s),
                Err(e) => {
                    if let Some(line) = throttle.warn(now_s, m.tag as u32, "malformed", || bad(e.to_string()))
                    {
                        note(&line);
                    }
                }
            }
        }
        for o in bodies.tick(now_s, unix_ns()) {
            pubs[o.robot].put_stamped(&o.odom, o.stamp_ns)?;
        }
        next += tick;
        let now = Instant::now();
        if next > now {
            std::thread::sleep(next - now);
        } else {
            next = now;
        }
    }
    Ok(FleetSummary {
        commands_received: bodies.received.clone(),
        commands_lost: bodies.lost.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const T0: i64 = 5_000_000_000_000;

    fn unix(t: f64) -> i64 {
        T0 + (t * 1e9) as i64
    }

    #[test]
    fn a_body_follows_its_command_after_the_latency() {
        let opts = FleetOptions {
            latency_s: 0.1,
            odom_rate_hz: 10.0,
            ..FleetOptions::default()
        };
        let mut b = Bodies::new(1, opts);
        b.tick(0.0, unix(0.0));
        b.command(0, Twist::drive(1.0, 0.0), unix(0.0), 0.0);
        b.tick(0.05, unix(0.05));
        assert_eq!(b.pose(0), Pose2::ORIGIN, "not arrived yet");
        b.tick(0.3, unix(0.3));
        // Moving since 0.1 s at 1 m/s.
        assert!((b.pose(0).pos.x - 0.2).abs() < 1e-9, "{:?}", b.pose(0));
        // The watchdog stops it 0.5 s after the command took effect.
        b.tick(2.0, unix(2.0));
        assert!((b.pose(0).pos.x - 0.5).abs() < 1e-9, "{:?}", b.pose(0));
    }

    #[test]
    fn odometry_comes_at_its_rate_late_by_the_latency_and_stamped_when_measured() {
        let opts = FleetOptions {
            latency_s: 0.1,
            odom_rate_hz: 10.0,
            ..FleetOptions::default()
        };
        let mut b = Bodies::new(2, opts);
        let mut got = Vec::new();
        for k in 0..=100 {
            let t = k as f64 * 0.01;
            got.extend(b.tick(t, unix(t)).into_iter().map(|o| (t, o)));
        }
        // Measured at 0.0, 0.1, ..., 0.9 (the one at 1.0 is still on its way), two robots each.
        assert_eq!(got.len(), 20);
        for (t, o) in &got {
            let measured = (o.stamp_ns - T0) as f64 / 1e9;
            assert!(
                (t - measured - 0.1).abs() < 0.011,
                "arrived {t}, measured {measured}"
            );
            assert_eq!(o.odom.header.stamp.nanos(), o.stamp_ns);
        }
    }

    #[test]
    fn loss_is_near_its_probability_and_a_killed_body_goes_quiet() {
        let opts = FleetOptions {
            loss: 0.05,
            odom_rate_hz: 100.0,
            kills: vec![(1, 2.0)],
            seed: 7,
            ..FleetOptions::default()
        };
        let mut b = Bodies::new(2, opts);
        b.command(0, Twist::drive(0.0, 0.0), unix(0.0), 0.0);
        let mut per_robot = [0usize; 2];
        let mut last_of_1 = 0.0;
        for k in 0..=1000 {
            let t = k as f64 * 0.01;
            for o in b.tick(t, unix(t)) {
                per_robot[o.robot] += 1;
                if o.robot == 1 {
                    last_of_1 = t;
                }
            }
        }
        // Robot 0: 1001 measurements, 5 % lost: binomial sd ~ 6.9.
        assert!(
            (per_robot[0] as f64 - 0.95 * 1001.0).abs() < 5.0 * 6.9,
            "{per_robot:?}"
        );
        assert!(b.is_dead(1));
        assert!(
            (1.95..=2.0).contains(&last_of_1),
            "robot 1 last heard at {last_of_1}"
        );
    }

    #[test]
    fn a_silenced_body_neither_hears_nor_speaks_and_stops() {
        let opts = FleetOptions {
            odom_rate_hz: 10.0,
            silences: vec![(0, 1.0, 2.0)],
            ..FleetOptions::default()
        };
        let mut b = Bodies::new(1, opts);
        let mut heard = Vec::new();
        for k in 0..=300 {
            let t = k as f64 * 0.01;
            if k % 10 == 0 {
                b.command(0, Twist::drive(0.1, 0.0), unix(t), t);
            }
            if !b.tick(t, unix(t)).is_empty() {
                heard.push(t);
            }
        }
        // (Measurement times add up 0.1 s steps: 1.0 may fall just before.)
        assert!(heard.iter().all(|&t| !(1.05..1.95).contains(&t)), "{heard:?}");
        assert!(heard.iter().any(|&t| t >= 2.0));
        // The last command before the silence comes at 0.9 s and the
        // watchdog stops the body at 1.4 s; commands resume at 2.0 s and
        // the run ends at 3.0 s: 1.4 s + 1.0 s of motion at 0.1 m/s.
        assert!((b.pose(0).pos.x - 0.24).abs() < 1e-6, "{:?}", b.pose(0));
        assert_eq!(b.lost[0], 10);
    }

    #[test]
    fn jitter_reorders_and_older_commands_are_ignored() {
        let opts = FleetOptions {
            latency_s: 0.0,
            jitter_s: 0.2,
            seed: 3,
            ..FleetOptions::default()
        };
        let mut b = Bodies::new(1, opts);
        for k in 0..20 {
            let t = k as f64 * 0.01;
            b.command(0, Twist::drive(k as f64, 0.0), unix(t), t);
        }
        b.tick(0.4, unix(0.4));
        // The newest command (k = 19) is the one followed, whatever the order they came in.
        assert_eq!(b.bodies[0].cmd.0, 19.0);
        assert_eq!(b.bodies[0].cmd_stamp_ns, unix(0.19));
        assert!(b.received[0] < 20, "some came after a newer one and were ignored");
    }

    #[test]
    fn options_are_checked() {
        let ok = FleetOptions::default();
        assert!(ok.check(3).is_ok());
        let e = FleetOptions {
            kills: vec![(3, 1.0)],
            ..ok.clone()
        }
        .check(3)
        .unwrap_err();
        assert!(e.contains("no robot 3 (the fleet has robots 0 to 2)"), "{e}");
        let e = FleetOptions {
            loss: 1.0,
            ..ok.clone()
        }
        .check(3)
        .unwrap_err();
        assert!(e.contains("--loss"), "{e}");
        let e = FleetOptions {
            silences: vec![(0, 2.0, 1.0)],
            ..ok
        }
        .check(3)
        .unwrap_err();
        assert!(e.contains("the end must come after the start"), "{e}");
    }
}
