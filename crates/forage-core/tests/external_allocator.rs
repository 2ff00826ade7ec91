//! An allocator supplied by the embedding program (`allocation.strategy =
//! "python"`, docs/allocation.md): refused without one, decided on one
//! thread in robot-id order when it asks so, and handed exactly what
//! `Simulation::perceived` reports.

mod common;

use forage_core::allocation::{nearest, Allocator, Candidate, Chooser, Memory};
use forage_core::id::{PuckId, RobotId};
use forage_core::rng::RobotRng;
use forage_core::scenario::{Strategy, TeamKind, Tiles};
use forage_core::sim::PARALLEL_MIN_ROBOTS;
use forage_core::{BuildError, Simulation};
use std::sync::{Arc, Mutex};

/// Every call: (the step's time, robot, its candidates), in call order.
type Calls = Arc<Mutex<Vec<(f64, RobotId, Vec<Candidate>)>>>;

/// MaxPriority that writes down every call: (step time, robot, candidates).
struct Recording {
    calls: Calls,
    parallel: bool,
}

impl Allocator for Recording {
    fn choose(
        &self,
        robot: &Chooser,
        _: &mut Memory,
        candidates: &[Candidate],
        _: &mut RobotRng,
    ) -> Option<PuckId> {
        self.calls
            .lock()
            .unwrap()
            .push((robot.now, robot.id, candidates.to_vec()));
        nearest(robot, candidates, |_| true)
    }
    fn parallel(&self) -> bool {
        self.parallel
    }
}

fn recording(parallel: bool) -> (Box<Recording>, Calls) {
    let calls = Arc::new(Mutex::new(Vec::new()));
    (
        Box::new(Recording {
            calls: calls.clone(),
            parallel,
        }),
        calls,
    )
}

#[test]
fn a_python_strategy_without_an_allocator_is_refused_with_the_field() {
    let mut sc = common::mission(6, &[24, 16, 14], true, TeamKind::Homogeneous, 1);
    sc.allocation.strategy = Strategy::Python;
    let Err(e) = Simulation::new(sc.clone()) else {
        panic!("built a python-strategy mission without an allocator")
    };
    assert!(matches!(e, BuildError::NoAllocator(_)));
    assert!(
        e.to_string()
            .starts_with("allocation.strategy: `python` needs an allocator supplied by the program"),
        "{e}"
    );
    assert!(!Strategy::ALL.contains(&Strategy::Python));
    assert_eq!(Strategy::from_name("python"), Some(Strategy::Python));
    // Supplied, it runs, and MaxPriority supplied gives MaxPriority's run.
    let (alloc, _) = recording(true);
    let mine = Simulation::with_allocator(sc.clone(), alloc).unwrap().run();
    sc.allocation.strategy = Strategy::MaxPriority;
    let builtin = Simulation::new(sc).unwrap().run();
    assert_eq!(mine.mission, builtin.mission);
}

#[test]
fn a_sequential_allocator_is_called_in_robot_id_order_on_any_thread_count() {
    let mut sc = common::mission(6, &[24, 16, 14], true, TeamKind::Homogeneous, 3);
    sc.tiles = Tiles { x: 16, y: 12 };
    sc.robots.count = PARALLEL_MIN_ROBOTS + 128;
    let mut orders = Vec::new();
    for threads in [1, 2] {
        let (alloc, calls) = recording(false);
        let mut sim = Simulation::with_allocator(sc.clone(), alloc).unwrap();
        sim.set_threads(threads).unwrap();
        sim.advance(120);
        let calls = calls.lock().unwrap();
        let order: Vec<(u64, RobotId)> = calls.iter().map(|(t, r, _)| (t.to_bits(), *r)).collect();
        assert!(order.len() > 500, "{}", order.len());
        for w in calls.windows(2) {
            assert!(w[0].0 < w[1].0 || (w[0].0 == w[1].0 && w[0].1 < w[1].1));
        }
        orders.push(order);
    }
    assert_eq!(orders[0], orders[1]);
}

#[test]
fn perceived_is_what_the_next_decision_is_handed() {
    let sc = common::mission(6, &[24, 16, 14], true, TeamKind::Heterogeneous, 5);
    let (alloc, calls) = recording(true);
    let mut sim = Simulation::with_allocator(sc, alloc).unwrap();
    let mut checked = 0;
    for _ in 0..2000 {
        let seen = sim.perceived();
        calls.lock().unwrap().clear();
        sim.step();
        for (_, robot, cands) in calls.lock().unwrap().iter() {
            assert_eq!(&seen[*robot], cands);
            checked += 1;
        }
        if sim.ended().is_some() {
            break;
        }
    }
    assert!(checked > 20, "{checked}");
}
