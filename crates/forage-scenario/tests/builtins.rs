//! Every shipped scenario parses, validates and says what it is.

use forage_core::scenario::TeamKind;
use forage_scenario::{builtin, builtins, load, parse_str, DEFAULT_SCENARIO};

fn puck_count(s: &forage_core::scenario::Scenario) -> usize {
    s.pucks.iter().map(|g| g.count()).sum()
}

#[test]
fn every_builtin_parses() {
    assert!(builtins().len() >= 19);
    for b in builtins() {
        let s = parse_str(b.text, &format!("{}.toml", b.name)).unwrap_or_else(|e| panic!("{}:\n{e}", b.name));
        assert_eq!(s.name, b.name, "the file's name field matches its built-in name");
        assert_eq!(
            s.description, b.description,
            "{}: description in the file and in builtins() agree",
            b.name
        );
        assert!(
            b.text.starts_with(&format!("# {}:", b.name)),
            "{}: starts with a comment header",
            b.name
        );
        assert!(s.robots.fsa.check().is_empty());
    }
}

#[test]
fn default_is_a_builtin() {
    assert!(builtin(DEFAULT_SCENARIO).is_some());
    let (s, text) = load(DEFAULT_SCENARIO).unwrap();
    assert_eq!(text, builtin(DEFAULT_SCENARIO).unwrap().text);
    assert_eq!(s.robots.count, 6);
    assert_eq!(puck_count(&s), 54);
    assert_eq!(s.homes.len(), 3);
    assert_eq!(s.kinds.len(), 3);
    assert_eq!(s.robots.kind, TeamKind::Homogeneous);
}

#[test]
fn experiments_match_the_dissertation_tables() {
    let get = |n: &str| load(n).unwrap().0;
    for (name, robots, pucks, homes, het) in [
        ("e1-homogeneous", 2, 20, 1, false),
        ("e1-heterogeneous", 2, 20, 1, true),
        ("e2-homogeneous", 3, 27, 1, false),
        ("e2-heterogeneous", 3, 27, 1, true),
        ("e3-homogeneous", 3, 27, 3, false),
        ("e3-heterogeneous", 3, 27, 3, true),
        ("e4-homogeneous", 6, 54, 3, false),
        ("e4-heterogeneous", 6, 54, 3, true),
    ] {
        let s = get(name);
        assert_eq!(
            (s.robots.count, puck_count(&s), s.homes.len()),
            (robots, pucks, homes),
            "{name}"
        );
        assert_eq!(s.robots.kind == TeamKind::Heterogeneous, het, "{name}");
        // Figures 4.3-4.5's specialists take only their own kind; the stop
        // rule stays forage's global one (the thesis experiment varies it).
        let machine = if homes == 1 { "table-4.4" } else { "table-4.5" };
        assert_eq!(
            s.robots.fsa,
            forage_core::fsa::builtin(machine).unwrap(),
            "{name}"
        );
        if het {
            assert_eq!(s.robots.switch, forage_core::scenario::Switch::Never, "{name}");
        }
    }
    for n in 3..=8 {
        let s = get(&format!("e5-team-{n}"));
        assert_eq!((s.robots.count, puck_count(&s), s.homes.len()), (n, 54, 3));
    }
    let big = get("example-large-team");
    assert_eq!(
        (big.robots.count, puck_count(&big), big.homes.len()),
        (40, 200, 4)
    );
    assert_eq!((big.arena.width, big.arena.height), (62.0, 60.0));
    let ml = get("example-missionlab");
    assert_eq!(ml.physics, forage_core::scenario::defaults::physics_missionlab());
    assert_eq!(
        ml.robots.body.sensor_range,
        forage_core::scenario::defaults::MISSIONLAB_SENSOR_RANGE
    );
    assert_eq!(
        (ml.robots.body.target_range, ml.robots.body.pickup_range),
        (Some(1000.0), Some(1.0))
    );
    assert!(!ml.motion.avoid_robots);
    assert_eq!(get("example-events").events.len(), 4);
    assert!(get("example-obstacles").obstacles.len() >= 4);
    assert_eq!(get("example-custom-fsa").robots.fsa.name, "search-carry-drop");
}

#[test]
fn unknown_name_lists_builtins() {
    let e = load("no-such-scenario").unwrap_err();
    let s = e.to_string();
    assert!(s.starts_with("no-such-scenario:1:1: no such file"), "{s}");
    assert!(
        s.contains("e4-homogeneous") && s.contains("example-events"),
        "{s}"
    );
}

#[test]
fn load_reads_files_and_reports_unreadable_ones() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/e1-homogeneous.toml");
    let (s, text) = load(path).unwrap();
    assert_eq!(s.name, "e1-homogeneous");
    assert!(text.contains("[robots]"));
    let e = forage_scenario::load_file(std::path::Path::new("/nonexistent/x.toml")).unwrap_err();
    assert_eq!(e.0.len(), 1);
    assert!(
        e.to_string().starts_with("/nonexistent/x.toml:1:1: cannot read"),
        "{e}"
    );
}
