//! Every shipped scenario validates, runs to completion and delivers every
//! puck within its `max_time`.

use forage_core::metrics::EndReason;
use forage_core::Simulation;

#[test]
fn every_shipped_scenario_delivers_every_puck() {
    let mut failures = Vec::new();
    for b in forage_scenario::builtins() {
        let sc = match forage_scenario::parse_str(b.text, b.name) {
            Ok(sc) => sc,
            Err(e) => {
                failures.push(format!("{}: does not validate: {e}", b.name));
                continue;
            }
        };
        let max_time = sc.max_time;
        let mut sim = match Simulation::new(sc) {
            Ok(s) => s,
            Err(e) => {
                failures.push(format!("{}: does not build: {e}", b.name));
                continue;
            }
        };
        let r = sim.run();
        let m = &r.mission;
        if m.end_reason != EndReason::AllDelivered || m.delivered != m.pucks || m.end_time_s > max_time {
            failures.push(format!(
                "{}: {:?} with {}/{} delivered at {:.1} s (max_time {max_time})",
                b.name, m.end_reason, m.delivered, m.pucks, m.end_time_s
            ));
        }
        assert_eq!(m.wrong_home_deliveries, 0, "{}", b.name);
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
