//! The allocator shipped as an example (docs/allocation.md, "Adding a
//! strategy") does what it says and finishes a mission.

#[path = "../examples/sticky_kind.rs"]
#[allow(dead_code)]
mod sticky_kind;

use forage_core::allocation::{Allocator, Candidate, Chooser, Memory};
use forage_core::geom::Vec2;
use forage_core::id::{KindId, PuckId, RobotId};
use sticky_kind::StickyKind;

fn c(puck: u32, x: f64, kind: u32) -> Candidate {
    Candidate {
        puck: PuckId(puck),
        pos: Vec2::new(x, 0.0),
        kind: KindId(kind),
    }
}

#[test]
fn sticky_kind_keeps_to_the_kind_it_fetched_last() {
    let robot = Chooser {
        id: RobotId(0),
        pos: Vec2::ZERO,
        at_home: None,
        now: 0.0,
    };
    let mut rng = forage_core::rng::robot_stream(1, 0);
    let mut memory = Memory::default();
    // Nothing fetched yet: the nearest (puck 1, kind 0).
    let cands = [c(1, 1.0, 0), c(2, 5.0, 1)];
    let choose =
        |memory: &mut Memory, cands: &[Candidate], rng: &mut _| StickyKind.choose(&robot, memory, cands, rng);
    assert_eq!(choose(&mut memory, &cands, &mut rng), Some(PuckId(1)));
    assert_eq!(memory.kind, Some(KindId(0)));
    // Kind 1 is nearer now, but it sticks to kind 0 while it sees one ...
    let cands = [c(3, 1.0, 1), c(4, 6.0, 0)];
    assert_eq!(choose(&mut memory, &cands, &mut rng), Some(PuckId(4)));
    // ... and takes the nearest once it sees none.
    let cands = [c(3, 1.0, 1), c(5, 2.0, 2)];
    assert_eq!(choose(&mut memory, &cands, &mut rng), Some(PuckId(3)));
    assert_eq!(memory.kind, Some(KindId(1)));
    assert_eq!(choose(&mut memory, &[], &mut rng), None);
}

#[test]
fn sticky_kind_finishes_e4() {
    let r = sticky_kind::run("e4-homogeneous").unwrap();
    assert_eq!(r.mission.delivered, r.mission.pucks);
    assert_eq!(
        r.mission.end_reason,
        forage_core::metrics::EndReason::AllDelivered
    );
    assert!(sticky_kind::run("nowhere.toml")
        .unwrap_err()
        .contains("nowhere.toml"));
}
