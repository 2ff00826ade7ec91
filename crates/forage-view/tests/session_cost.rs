//! Live sessions stay near-linear as the user's changes accumulate: adding
//! pucks one by one, and loading the saved session, cost about 4x the work
//! at 4x the size (the cost used to grow with the square: 2,000 adds/s fell
//! to 150/s, and a saved session of 69,216 events took over a minute to
//! validate).
//!
//! Work is counted, not timed: the bytes this thread allocates (a counting
//! global allocator) follow every per-add copy or rebuild of the world, and
//! do not depend on the machine's load.

use forage_core::geom::Vec2;
use forage_core::id::KindId;
use forage_core::scenario::Change;
use forage_view::replay::RecordOptions;
use forage_view::session::Session;
/// The change a page's "add a puck of `kind` at (x, y)" makes.
fn puck(s: &Session, kind: u32, x: f64, y: f64) -> Change {
    Change::add_puck(s.sim().scenario(), KindId(kind), Vec2::new(x, y))
}

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCATED: Cell<u64> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let _ = ALLOCATED.try_with(|c| c.set(c.get() + l.size() as u64));
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
        let _ = ALLOCATED.try_with(|c| c.set(c.get() + new as u64));
        unsafe { System.realloc(p, l, new) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Bytes allocated on this thread while `f` runs.
fn allocated(f: impl FnOnce()) -> u64 {
    let before = ALLOCATED.with(Cell::get);
    f();
    ALLOCATED.with(Cell::get) - before
}

fn session() -> Session {
    let (sc, text) = forage_scenario::load("e1-homogeneous").unwrap();
    Session::new(sc, text, "e1-homogeneous", RecordOptions { every: 1 }).unwrap()
}

/// `n` pucks added at distinct places on a lattice inside the 30 m arena,
/// shown in one frame, as a script filling a paused mission would (the
/// server shows what changed once per tick). Steps are left out: a step
/// costs as much as the world is large, whoever added the pucks.
fn add(s: &mut Session, n: usize) {
    for i in 0..n {
        let (x, y) = (3.0 + (i % 97) as f64 * 0.25, 8.0 + (i / 97 % 61) as f64 * 0.25);
        s.apply(puck(s, 0, x, y)).unwrap();
    }
    assert!(s.flush().is_some(), "the added pucks are shown");
    assert!(s.flush().is_none(), "once");
}

fn ratio(small: u64, big: u64) -> f64 {
    big as f64 / small.max(1) as f64
}

#[test]
fn adding_pucks_costs_about_the_same_per_puck_however_many_there_are() {
    let n = 400;
    let mut a = session();
    let small = allocated(|| add(&mut a, n));
    let mut b = session();
    let big = allocated(|| add(&mut b, 4 * n));
    assert_eq!(b.edits().len(), 4 * n);
    // Linear is 4; quadratic would be about 16.
    let r = ratio(small, big);
    println!(
        "add_puck: {n} adds {small} B, {} adds {big} B, ratio {r:.2}",
        4 * n
    );
    assert!(
        r < 7.0,
        "4x the pucks cost {r:.1}x the work ({small} B vs {big} B)"
    );
}

#[test]
fn loading_a_saved_session_is_near_linear_in_its_events() {
    let save = |n: usize| {
        let mut s = session();
        add(&mut s, n);
        s.scenario_toml().unwrap()
    };
    let n = 400;
    let (t1, t4) = (save(n), save(4 * n));
    let load = |t: &str| {
        allocated(|| {
            let sc = forage_scenario::parse_str(t, "session.toml").unwrap();
            assert!(sc.events.len() >= n);
            // Building the simulation schedules every event (placing its pucks).
            forage_core::Simulation::new(sc).unwrap();
        })
    };
    let (small, big) = (load(&t1), load(&t4));
    let r = ratio(small, big);
    println!(
        "load: {n} events {small} B, {} events {big} B, ratio {r:.2}",
        4 * n
    );
    assert!(
        r < 7.0,
        "4x the events cost {r:.1}x the work ({small} B vs {big} B)"
    );
}

#[test]
fn a_session_keeps_at_most_max_edits_changes() {
    use forage_view::session::MAX_EDITS;
    let mut s = session();
    add(&mut s, MAX_EDITS);
    let e = s.apply(puck(&s, 0, 10.0, 10.0)).expect_err("one change too many");
    assert!(e.contains(&format!("{MAX_EDITS} changes")), "{e}");
    assert_eq!(s.edits().len(), MAX_EDITS);
    s.restart(2).unwrap();
    s.apply(puck(&s, 0, 10.0, 10.0)).expect("a restart clears them");
}

/// A saved session always loads: a change with which it would exceed a
/// scenario size limit (here 10,000 obstacles) is refused, not saved.
#[test]
fn changes_beyond_a_scenario_limit_are_refused_so_the_saved_session_loads() {
    use forage_core::geom::{Obstacle, Vec2};
    let limit = forage_scenario::limits::Limits::DEFAULT.obstacles as usize;
    let mut s = session();
    let base = s.sim().world().obstacles.len();
    let circle = |i: usize| {
        Change::AddObstacle(Obstacle::Circle {
            centre: Vec2::new(3.0 + (i % 100) as f64 * 0.2, 8.0 + (i / 100 % 100) as f64 * 0.2),
            radius: 0.01,
        })
    };
    for i in 0..limit - base {
        s.apply(circle(i)).unwrap();
    }
    let e = s.apply(circle(limit)).expect_err("one obstacle too many");
    assert!(e.contains("would not load") && e.contains("obstacles"), "{e}");
    let toml = s.scenario_toml().unwrap();
    let sc = forage_scenario::parse_str(&toml, "session.toml").expect("the saved session loads");
    assert_eq!(sc.events.len(), limit - base);
}
