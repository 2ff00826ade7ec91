mod common;
use forage_core::scenario::TeamKind;
use forage_core::Simulation;

#[test]
fn e4_homogeneous_delivers_everything() {
    let sc = common::mission(6, &[24, 16, 14], true, TeamKind::Homogeneous, 1);
    let mut sim = Simulation::new(sc).unwrap();
    let rep = sim.run();
    println!("{}", serde_json::to_string_pretty(&rep.mission).unwrap());
    for r in &rep.robots {
        println!(
            "{} {:.1} {} {:.1} {:.1} {}",
            r.id, r.foraging_time_s, r.delivered, r.distance_m, r.interference_s, r.conflicts
        );
    }
    assert_eq!(rep.mission.delivered, 54);
}
