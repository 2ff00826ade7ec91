//! `forage fleet`: the fleet double -- the robots' bodies, simulated, on
//! ROS 2 topics over Zenoh, behind a network made as bad as asked; its
//! `--listen` endpoint is the run's Zenoh router (docs/robots.md).

use crate::Failure;

#[derive(clap::Args)]
pub struct Args {
    /// A scenario file, or the name of a built-in: the fleet has its robots
    #[arg(default_value = forage_scenario::DEFAULT_SCENARIO)]
    scenario: String,
    /// Set a scenario field, e.g. `--set robots.count=6` (as `forage run`)
    #[arg(long = "set", value_name = "FIELD=VALUE")]
    set: Vec<String>,
    /// Be the Zenoh router on this endpoint (as `rmw_zenohd` is): `forage
    /// drive --connect` and ROS 2 nodes on rmw_zenoh connect here
    #[arg(long, value_name = "ENDPOINT", default_value = "tcp/127.0.0.1:7447")]
    listen: String,
    /// The robots' namespaces; `{id}` stands for the robot id
    #[arg(long, value_name = "PATTERN", default_value = "robot_{id}")]
    namespace: String,
    /// ROS 2 domain id (default: $ROS_DOMAIN_ID, else 0)
    #[arg(long, value_name = "N")]
    domain: Option<u32>,
    /// Odometry messages per second and robot
    #[arg(long, value_name = "HZ", default_value_t = 20.0)]
    odom_rate: f64,
    /// Delay of every message, each way, in milliseconds
    #[arg(long, value_name = "MS", default_value_t = 0.0)]
    latency: f64,
    /// An extra delay drawn uniformly from 0 to MS per message (messages
    /// can then overtake each other)
    #[arg(long, value_name = "MS", default_value_t = 0.0)]
    jitter: f64,
    /// Probability that a message (either way) is lost, e.g. 0.05
    #[arg(long, value_name = "P", default_value_t = 0.0)]
    loss: f64,
    /// Standard deviation of the reported position, metres
    #[arg(long, value_name = "M", default_value_t = 0.0)]
    noise: f64,
    /// Standard deviation of the reported heading, radians
    #[arg(long, value_name = "RAD", default_value_t = 0.0)]
    yaw_noise: f64,
    /// Robot ID dies (stops moving and answering) S seconds after the
    /// first command arrives, e.g. `--kill 2@20` (repeatable)
    #[arg(long, value_name = "ID@S")]
    kill: Vec<String>,
    /// Robot ID's radio is down from A to B seconds after the first
    /// command, e.g. `--silence 1@10-15` (repeatable)
    #[arg(long, value_name = "ID@A-B")]
    silence: Vec<String>,
    /// A body with no command for this long stops (a base's watchdog)
    #[arg(long, value_name = "S", default_value_t = 0.5)]
    cmd_timeout: f64,
    /// Seed of the loss, jitter and noise draws (default: the scenario's)
    #[arg(long)]
    seed: Option<u64>,
}

/// `ID@S`.
#[cfg(any(feature = "robots", test))]
fn parse_kill(s: &str) -> Result<(u32, f64), Failure> {
    let bad = || Failure::input(format!("--kill {s}: write ID@SECONDS, e.g. --kill 2@20"));
    let (id, t) = s.split_once('@').ok_or_else(bad)?;
    Ok((
        id.trim().parse().map_err(|_| bad())?,
        t.trim().parse().map_err(|_| bad())?,
    ))
}

/// `ID@A-B`.
#[cfg(any(feature = "robots", test))]
fn parse_silence(s: &str) -> Result<(u32, f64, f64), Failure> {
    let bad = || {
        Failure::input(format!(
            "--silence {s}: write ID@FROM-TO in seconds, e.g. --silence 1@10-15"
        ))
    };
    let (id, span) = s.split_once('@').ok_or_else(bad)?;
    let (a, b) = span.split_once('-').ok_or_else(bad)?;
    Ok((
        id.trim().parse().map_err(|_| bad())?,
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    ))
}

/// `--domain`, else `ROS_DOMAIN_ID`, else 0.
#[cfg(feature = "robots")]
pub fn domain(flag: Option<u32>) -> Result<u32, Failure> {
    if let Some(d) = flag {
        return Ok(d);
    }
    match std::env::var("ROS_DOMAIN_ID") {
        Ok(v) if !v.trim().is_empty() => v.trim().parse().map_err(|_| {
            Failure::input(format!(
                "ROS_DOMAIN_ID is `{v}`, not a domain id (a whole number, e.g. 0)"
            ))
        }),
        _ => Ok(0),
    }
}

#[cfg(feature = "robots")]
pub fn run(a: Args) -> Result<(), Failure> {
    use forage_robots::bus::{Bus, BusOptions, Network};
    use forage_robots::fleet::{self, FleetOptions};
    let sc = super::load_with_sets(&a.scenario, &a.set)?;
    let seed = a.seed.unwrap_or(sc.scenario.seed);
    let sim = sc.build()?;
    let robots = sim.world().robots.len() as u32;
    let opts = FleetOptions {
        odom_rate_hz: a.odom_rate,
        latency_s: a.latency / 1e3,
        jitter_s: a.jitter / 1e3,
        loss: a.loss,
        noise_m: a.noise,
        noise_rad: a.yaw_noise,
        kills: a.kill.iter().map(|k| parse_kill(k)).collect::<Result<_, _>>()?,
        silences: a
            .silence
            .iter()
            .map(|k| parse_silence(k))
            .collect::<Result<_, _>>()?,
        cmd_timeout_s: a.cmd_timeout,
        seed,
    };
    opts.check(robots).map_err(Failure::input)?;
    forage_robots::names::robot_topics(&a.namespace, 0)
        .map_err(|e| Failure::input(format!("--namespace: {e}")))?;
    forage_robots::bus::check_endpoint(&a.listen).map_err(|e| Failure::input(format!("--listen: {e}")))?;
    let stop = stop_on_signals()?;
    let mut bus = Bus::open(
        &BusOptions {
            network: Network::Listen(vec![a.listen.clone()]),
            domain: domain(a.domain)?,
            node: "forage_fleet".into(),
        },
        std::time::Instant::now(),
    )
    .map_err(Failure::runtime)?;
    // The line scripts wait for: the router listens and the topics are declared.
    let mut ready = false;
    let summary = {
        let mut note = |line: &str| crate::out::err_line(&format!("warning: {line}"));
        let result = fleet::run(
            &mut bus,
            robots,
            &a.namespace,
            opts,
            &stop,
            &mut note,
            &mut || {
                if !ready {
                    ready = true;
                    let _ = crate::out::print(&format!(
                        "forage fleet: {robots} robots on {} (Ctrl-C to stop)\n",
                        a.listen
                    ));
                }
            },
        );
        bus.close();
        result.map_err(Failure::runtime)?
    };
    note!(
        "forage fleet: stopped; commands taken per robot: {:?}, lost on the way: {:?}",
        summary.commands_received,
        summary.commands_lost
    );
    Ok(())
}

#[cfg(not(feature = "robots"))]
pub fn run(_: Args) -> Result<(), Failure> {
    Err(not_built("fleet"))
}

/// The error of a robots command in a `forage` built without them.
#[cfg(not(feature = "robots"))]
pub fn not_built(command: &str) -> Failure {
    Failure::input(format!(
        "`forage {command}` is not in this build of forage: it needs the cargo feature `robots` (Zenoh, a long build). Build it with `cargo build --release -p forage --features robots` (or `cargo install --path crates/forage --features robots`); see docs/robots.md"
    ))
}

/// A flag set by SIGINT (Ctrl-C) or SIGTERM: the loop stops its bodies
/// and returns instead of the process dying mid-message.
#[cfg(feature = "robots")]
pub fn stop_on_signals() -> Result<std::sync::Arc<std::sync::atomic::AtomicBool>, Failure> {
    let flag = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, flag.clone())
            .map_err(|e| Failure::runtime(format!("cannot catch signal {sig}: {e}")))?;
    }
    Ok(flag)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kills_and_silences_parse_or_say_how_to_write_them() {
        assert_eq!(parse_kill("2@20").ok(), Some((2, 20.0)));
        assert_eq!(parse_silence("1@10-15.5").ok(), Some((1, 10.0, 15.5)));
        let e = parse_kill("2:20").err().unwrap();
        assert!(e.message.contains("write ID@SECONDS"), "{}", e.message);
        let e = parse_silence("1@10").err().unwrap();
        assert!(e.message.contains("write ID@FROM-TO"), "{}", e.message);
    }
}
