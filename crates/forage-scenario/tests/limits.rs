//! Scenarios that would exhaust memory or never finish are refused by
//! validation, quickly and with the numbers (docs/scenario-format.md, "Size
//! limits"); `--allow-large` lifts the default limits, never the hard ones.

use forage_scenario::limits::{Cost, Limits};
use forage_scenario::{builtin, builtins, parse_str_with};
use std::time::Instant;

/// E4 homogeneous with `edits` applied line by line: each `(key, value)`
/// replaces the first line starting with `key =`, or is appended to the
/// named table when no such line exists.
fn e4_with(replace: &[(&str, &str)], append: &str) -> String {
    let mut text = builtin("e4-homogeneous").unwrap().text.to_string();
    for (key, value) in replace {
        let pat = format!("\n{key} = ");
        let at = text.find(&pat).unwrap_or_else(|| panic!("no `{key}` line"));
        let end = text[at + 1..].find('\n').map_or(text.len(), |e| at + 1 + e);
        text.replace_range(at + 1..end, &format!("{key} = {value}"));
    }
    text.push_str(append);
    text
}

/// Parses under `limits`, and insists it took well under a second (the
/// point of the limits: refused before anything is built).
fn refused(text: &str, limits: &Limits) -> String {
    let t = Instant::now();
    let r = parse_str_with(text, "big.toml", limits);
    let took = t.elapsed().as_secs_f64();
    let msg = match r {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(d) => d.to_string(),
    };
    // Not a speed benchmark: a refusal that builds the world takes minutes
    // and gigabytes, one that does not takes microseconds.
    assert!(took < 5.0, "took {took} s to refuse: {msg}");
    msg
}

#[test]
fn a_huge_arena_is_refused_with_its_size() {
    let text = e4_with(&[("width", "1e7"), ("height", "1e7")], "");
    let msg = refused(&text, &Limits::DEFAULT);
    assert!(
        msg.contains("big.toml:") && msg.contains("arena.width") && msg.contains("10,000,000 m wide"),
        "{msg}"
    );
    assert!(
        msg.contains("above the limit of 100,000 m") && msg.contains("--allow-large"),
        "{msg}"
    );
}

#[test]
fn a_thousand_by_thousand_tiling_is_refused_with_its_counts() {
    let msg = refused(
        &e4_with(&[], "\n[scale]\ntiles = [1000, 1000]\n"),
        &Limits::DEFAULT,
    );
    // 6 robots and 54 pucks per tile, a million tiles.
    assert!(msg.contains("6,000,000 robots"), "{msg}");
    assert!(msg.contains("54,000,000 pucks"), "{msg}");
    assert!(msg.contains("(all tiles)"), "{msg}");
    // Reported at the `[scale]` section that multiplies them (the file's
    // last two lines), not at the one tile's `robots.count` or `[[pucks]]`.
    let lines = e4_with(&[], "\n[scale]\ntiles = [1000, 1000]\n").lines().count();
    for l in msg.lines() {
        let pos = format!("big.toml:{}:", lines);
        let head = format!("big.toml:{}:", lines - 1);
        assert!(l.starts_with(&pos) || l.starts_with(&head), "{l}");
        assert!(l.contains(": scale"), "{l}");
    }
}

#[test]
fn ten_million_robots_are_refused() {
    let text = e4_with(&[("width", "1e5"), ("height", "1e5"), ("count", "10000000")], "");
    // `count = ` also matches the first puck group; the robots' count is the last one.
    let text = text.replacen("count = 10000000", "count = 24", 1);
    let text = {
        let at = text.rfind("count = 6").unwrap();
        let mut t = text.clone();
        t.replace_range(at..at + 9, "count = 10000000");
        t
    };
    let msg = refused(&text, &Limits::DEFAULT);
    assert!(
        msg.contains("robots.count") && msg.contains("10,000,000 robots"),
        "{msg}"
    );
}

#[test]
fn a_subnormal_dt_is_refused_even_with_allow_large() {
    let text = e4_with(&[("dt", "5e-324")], "");
    for limits in [Limits::DEFAULT, Limits::HARD] {
        let msg = refused(&text, &limits);
        assert!(
            msg.contains("big.toml:") && msg.contains(": dt: max_time / dt"),
            "{msg}"
        );
        assert!(msg.contains("cannot be lifted"), "{msg}");
    }
    // A small dt that is merely long is refused by default and allowed large.
    let text = e4_with(&[("dt", "1e-5"), ("max_time", "3000.0")], "");
    let msg = refused(&text, &Limits::DEFAULT);
    assert!(
        msg.contains("300,000,000 steps") && msg.contains("--allow-large"),
        "{msg}"
    );
    assert!(parse_str_with(&text, "big.toml", &Limits::HARD).is_ok());
}

#[test]
fn an_unrepresentable_world_is_refused_not_a_panic() {
    // height 1e308 on two tiles is an infinitely high world.
    let text = e4_with(&[("height", "1e308")], "\n[scale]\ntiles = [1, 2]\n");
    for limits in [Limits::DEFAULT, Limits::HARD] {
        let msg = refused(&text, &limits);
        assert!(
            msg.contains("arena.height") && msg.contains("more than 1.8e308 m high"),
            "{msg}"
        );
        assert!(msg.contains("cannot be lifted"), "{msg}");
    }
    let msg = refused(&e4_with(&[("height", "1e308")], ""), &Limits::DEFAULT);
    assert!(msg.contains("1.000e308 m high"), "{msg}");
}

#[test]
fn per_tile_robots_times_tiles_beyond_the_maximum_is_an_error_not_a_clamp() {
    let text =
        e4_with(&[], "\n[scale]\ntiles = [1000, 1000]\n").replace("count = 6\nteam", "count = 20\nteam");
    let msg = refused(&text, &Limits::HARD);
    assert!(msg.contains("20 robots per tile x 1000000 tiles"), "{msg}");
}

#[test]
fn allow_large_lifts_the_default_limits() {
    let text = e4_with(&[("width", "200000"), ("height", "30.0")], "");
    let msg = refused(&text, &Limits::DEFAULT);
    assert!(msg.contains("200,000 m wide"), "{msg}");
    assert!(parse_str_with(&text, "big.toml", &Limits::HARD).is_ok());
}

#[test]
fn every_shipped_scenario_is_within_the_default_limits() {
    for b in builtins() {
        let sc =
            parse_str_with(b.text, b.name, &Limits::DEFAULT).unwrap_or_else(|e| panic!("{}: {e}", b.name));
        let cost = Cost::of(&sc);
        assert!(cost.memory < Limits::DEFAULT.memory / 2.0, "{}: {cost:?}", b.name);
    }
}

#[test]
fn the_cost_counts_tiles_and_events() {
    let sc = parse_str_with(
        builtin("example-events").unwrap().text,
        "example-events",
        &Limits::DEFAULT,
    )
    .unwrap();
    let cost = Cost::of(&sc);
    let added_robots: usize = sc
        .events
        .iter()
        .map(|e| match &e.change {
            forage_core::scenario::Change::AddRobots { count, .. } => *count,
            _ => 0,
        })
        .sum();
    assert!(added_robots > 0);
    assert_eq!(cost.robots, (sc.robots.count + added_robots) as f64);
    assert_eq!(cost.steps, (sc.max_time / sc.dt).ceil());

    let sc = parse_str_with(builtin("scale-100").unwrap().text, "scale-100", &Limits::DEFAULT).unwrap();
    let cost = Cost::of(&sc);
    let per_tile: usize = sc.pucks.iter().map(|g| g.count()).sum();
    assert_eq!(cost.pucks, (per_tile * sc.tiles.count()) as f64);
    assert_eq!(cost.width, sc.arena.width * sc.tiles.x as f64);
}

#[test]
fn a_recording_too_large_is_refused_before_it_starts() {
    let sc = parse_str_with(
        builtin("scale-100000").unwrap().text,
        "scale-100000",
        &Limits::DEFAULT,
    )
    .unwrap();
    let cost = Cost::of(&sc);
    let msg = cost.check_replay(1, &Limits::DEFAULT).unwrap_err();
    assert!(
        msg.contains("100,000 robots") && msg.contains("--record-every") && msg.contains("GiB"),
        "{msg}"
    );
    assert!(cost.check_replay(1, &Limits::HARD).is_ok());
    // The default mission recorded every step is small (about 0.2 MB).
    let sc = parse_str_with(builtin("e4-homogeneous").unwrap().text, "e4", &Limits::DEFAULT).unwrap();
    let c = Cost::of(&sc);
    assert!(c.check_replay(1, &Limits::DEFAULT).is_ok());
    assert!(c.replay_bytes(1) < 2.0e6, "{}", c.replay_bytes(1));
}

#[test]
fn past_the_default_limits_the_machine_is_asked_for_the_memory_first() {
    let sc = parse_str_with(builtin("e4-homogeneous").unwrap().text, "e4", &Limits::DEFAULT).unwrap();
    let mut cost = Cost::of(&sc);
    // Within what any machine gives: no complaint under lifted limits.
    cost.memory = Limits::DEFAULT.memory * 1.01;
    assert!(
        cost.check(&Limits::HARD, false).is_empty(),
        "{:?}",
        cost.check(&Limits::HARD, false)
    );
    // More than any machine can address (above isize::MAX bytes): refused
    // with a message, where building the world would have aborted.
    cost.memory = 1.0e19;
    let out = cost.check(&Limits::HARD, false);
    assert_eq!(out.len(), 1, "{out:?}");
    assert!(
        out[0].1.contains("this machine would not give that much") && out[0].1.contains("GiB"),
        "{out:?}"
    );
}
