//! The human-readable report: a per-robot table like the dissertation's
//! Table 4.9, then the mission summary.

use forage_core::metrics::{EndReason, Report};
use forage_core::scenario::MissionMode;
use forage_core::Scenario;
use std::fmt::Write;

/// `n` and the noun, plural unless `n` is 1 (`1 robot`, `3 homes`).
pub fn count(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}

/// The first line: the mission, its seed and its size (`homes` counted in
/// the built world, so a `[scale]` scenario shows all its copies).
pub fn header(r: &Report, homes: usize) -> String {
    let m = &r.mission;
    if m.mission == MissionMode::Continuous {
        return format!(
            "Mission {} (seed {}, continuous): {}, {} in play, {}\n\n",
            r.scenario,
            r.seed,
            count(m.robots, "robot"),
            count(m.undelivered, "puck"),
            count(homes, "home")
        );
    }
    format!(
        "Mission {} (seed {}): {}, {}, {}\n\n",
        r.scenario,
        r.seed,
        count(m.robots, "robot"),
        count(m.pucks, "puck"),
        count(homes, "home")
    )
}

/// The per-robot table and its total line.
pub fn robots(r: &Report) -> String {
    let m = &r.mission;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:>5}  {:<10}  {:>17}  {:>9}  {:>12}  {:>16}  {:>9}",
        "Robot",
        "Speciality",
        "Foraging time (s)",
        "Delivered",
        "Distance (m)",
        "Interference (s)",
        "Conflicts"
    );
    for rb in &r.robots {
        let failed = if rb.failed { "  (failed)" } else { "" };
        let _ = writeln!(
            s,
            "{:>5}  {:<10}  {:>17.1}  {:>9}  {:>12.1}  {:>16.1}  {:>9}{failed}",
            rb.id,
            rb.speciality,
            rb.foraging_time_s,
            rb.delivered,
            rb.distance_m,
            rb.interference_s,
            rb.conflicts
        );
    }
    let _ = writeln!(
        s,
        "{:>5}  {:<10}  {:>17.1}  {:>9}  {:>12.1}  {:>16.1}  {:>9}\n",
        "Total", "", m.total_foraging_time_s, m.delivered, m.distance_m, m.interference_s, m.conflicts
    );
    s
}

/// The mission lines: completion time, total foraging time, deliveries, end.
pub fn summary(sc: &Scenario, r: &Report) -> String {
    let m = &r.mission;
    let mut s = String::new();
    let outcome = match m.end_reason {
        EndReason::AllDelivered => "every puck delivered and every robot stopped".to_string(),
        EndReason::MaxTime => format!("mission expired (max_time = {} s)", sc.max_time),
        EndReason::NoRobotLeft => "no working robot left".to_string(),
        EndReason::Stalled => "stalled: the pucks left are of kinds no working robot may take".to_string(),
    };
    if m.mission == MissionMode::Continuous {
        // Delivered pucks respawn: throughput, not completion, is the measure.
        let by_kind: Vec<String> = m
            .throughput_by_kind
            .iter()
            .map(|k| format!("{} {:.2}", k.kind, k.per_min))
            .collect();
        let _ = writeln!(
            s,
            "Throughput:           {:.2} deliveries/min ({})",
            m.throughput_per_min,
            by_kind.join(", ")
        );
        let _ = writeln!(
            s,
            "Total foraging time:  {:.1} s (sum over robots)",
            m.total_foraging_time_s
        );
        let _ = writeln!(
            s,
            "Delivered:            {} ({} respawned, {} in play at the end, {} to a wrong home)",
            m.delivered, m.respawned, m.undelivered, m.wrong_home_deliveries
        );
        let _ = writeln!(
            s,
            "Ended:                {} at t = {:.1} s ({} steps of {} s); continuous mission",
            outcome, m.end_time_s, m.steps, r.dt
        );
        return s;
    }
    if let Some(c) = m.completion_time_s {
        let _ = writeln!(s, "Completion time:      {c:.1} s (last delivery)");
    } else {
        // A censored run: the mission was not completed, so there is no
        // completion time to print (the last delivery would understate it).
        let _ = writeln!(
            s,
            "Completion time:      not reached ({} of {} delivered; censored at {:.1} s)",
            m.delivered, m.pucks, m.end_time_s
        );
    }
    let _ = writeln!(
        s,
        "Total foraging time:  {:.1} s (sum over robots)",
        m.total_foraging_time_s
    );
    let _ = writeln!(
        s,
        "Delivered:            {} / {} ({} undelivered, {} to a wrong home)",
        m.delivered, m.pucks, m.undelivered, m.wrong_home_deliveries
    );
    let _ = writeln!(
        s,
        "Ended:                {} at t = {:.1} s ({} steps of {} s)",
        outcome, m.end_time_s, m.steps, r.dt
    );
    s
}
