//! Every allocation strategy finishes every shipped experiment scenario
//! (E1-E5): all pucks delivered, on two seeds, through the same file
//! parsing and validation `forage run` uses.

use forage_core::metrics::EndReason;
use forage_core::scenario::Strategy;
use forage_core::Simulation;

#[test]
fn every_strategy_delivers_every_puck_on_e1_to_e5() {
    let shipped: Vec<_> = forage_scenario::builtins()
        .iter()
        .filter(|b| {
            ["e1-", "e2-", "e3-", "e4-", "e5-"]
                .iter()
                .any(|p| b.name.starts_with(p))
        })
        .collect();
    assert_eq!(shipped.len(), 14, "E1-E4 in two teams, E5 in six sizes");
    let mut failures = Vec::new();
    for b in &shipped {
        assert!(
            !b.text.contains("[allocation]"),
            "{}: the test appends its own",
            b.name
        );
        for s in Strategy::ALL {
            let text = format!("{}\n[allocation]\nstrategy = \"{}\"\n", b.text, s.name());
            let sc = forage_scenario::parse_str(&text, b.name).unwrap();
            for seed in [sc.seed, sc.seed + 1] {
                let mut sc = sc.clone();
                sc.seed = seed;
                let r = Simulation::new(sc).unwrap().run();
                let m = &r.mission;
                if m.end_reason != EndReason::AllDelivered || m.delivered != m.pucks {
                    failures.push(format!(
                        "{} {} seed {seed}: {:?}, {}/{} delivered",
                        b.name,
                        s.name(),
                        m.end_reason,
                        m.delivered,
                        m.pucks
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
