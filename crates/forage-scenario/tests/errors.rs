//! Collecting several problems, defaults, and the mapping into core types.

use forage_core::geom::Vec2;
use forage_core::id::{KindId, RobotId};
use forage_core::scenario::*;
use forage_scenario::{builtin, parse_str};

const MINIMAL: &str = r#"
[[kinds]]
name = "red"

[[homes]]
position = [2.5, 3.0]

[[pucks]]
kind = "red"
count = 3

[robots]
count = 2
"#;

#[test]
fn two_errors_are_both_reported_in_file_order() {
    let text = r#"
[[kinds]]
name = "red"

[[homes]]
position = [2.5, 3.0]
accepts = "green"

[[pucks]]
kind = "red"
count = 3

[robots]
count = 2
radius = -0.7

[allocation]
claims = "sometimes"
"#;
    let e = parse_str(text, "two.toml").unwrap_err();
    let s = e.to_string();
    let lines: Vec<&str> = s.lines().collect();
    assert!(lines.len() >= 3, "{s}");
    assert!(
        lines[0].starts_with("two.toml:3:8: kinds[0].name: no home accepts kind `red`"),
        "{s}"
    );
    assert!(
        lines[1].starts_with("two.toml:7:11: homes[0].accepts: unknown kind `green`"),
        "{s}"
    );
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with("two.toml:15:10: robots.radius: must be greater than 0, got -0.7")),
        "{s}"
    );
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with("two.toml:18:10: allocation.claims: unknown value `sometimes`")),
        "{s}"
    );
}

#[test]
fn minimal_file_gets_every_default() {
    let s = parse_str(MINIMAL, "dir/my-mission.toml").unwrap();
    assert_eq!(s.name, "my-mission");
    assert_eq!((s.seed, s.dt, s.max_time), (1, 0.1, 3600.0));
    assert_eq!(
        s.arena,
        Arena {
            width: 31.0,
            height: 30.0,
            start: defaults::START
        }
    );
    assert_eq!(s.physics, defaults::physics());
    assert_eq!(s.motion, defaults::motion());
    assert_eq!(s.robots.body, defaults::body());
    assert_eq!(s.robots.switch, Switch::WhenExhausted);
    assert_eq!(s.robots.fsa.name, "table-4.4");
    assert_eq!(s.kinds[0].colour, "#d62728");
    assert_eq!(s.homes[0].name, "home-0");
    assert_eq!(s.homes[0].region.extent(), 1.5);
    assert_eq!(s.homes[0].accepts, None);
    assert_eq!(
        s.allocation,
        AllocationSpec::new(Strategy::MaxPriority, Claims::Global)
    );
    let g = &s.pucks[0];
    assert_eq!((g.shape, g.size, g.radius), (Shape::Circle, 1.0, 0.3));
    assert_eq!(
        g.placement,
        Placement::Random {
            count: 3,
            region: forage_core::geom::Region::Rect {
                rect: s.arena.rect().shrink(5.0)
            }
        }
    );
}

#[test]
fn profile_changes_defaults_but_explicit_fields_win() {
    let text =
        format!("profile = \"missionlab\"\n{MINIMAL}sensor_range = 9.0\n[physics]\ncontacts = \"solid\"\n");
    let s = parse_str(&text, "p.toml").unwrap();
    assert_eq!(s.robots.body.sensor_range, 9.0);
    // Solid walls and obstacles; the profile's robots still pass through
    // each other (its robot_collisions = false).
    assert_eq!(s.physics.contacts, Contacts::StaticOnly);
    assert_eq!(s.physics.near_test, NearTest::Edge);
    assert_eq!(s.physics.wall_clearance, 0.5);
    let s = parse_str(&format!("profile = \"missionlab\"\n{MINIMAL}"), "p.toml").unwrap();
    assert_eq!(s.robots.body.sensor_range, defaults::MISSIONLAB_SENSOR_RANGE);
}

/// `profile = "missionlab"` is MissionLab 7.0's rules whole: besides its
/// physics and 15 m sensor, MoveTo's 1000 m target range, PickUp's 1.0 m,
/// no robot-robot collisions and avoidance of walls and obstacles only. A
/// field written in the file wins over each.
#[test]
fn missionlab_profile_sets_the_four_literal_fields_and_written_ones_win() {
    let ml = |extra: &str| {
        parse_str(&format!("profile = \"missionlab\"\n{MINIMAL}{extra}"), "p.toml")
            .unwrap_or_else(|e| panic!("{e}"))
    };
    let s = ml("");
    assert_eq!(s.robots.body.target_range, Some(1000.0));
    assert_eq!(s.robots.body.pickup_range, Some(1.0));
    assert!(!s.physics.contacts.robots_collide());
    assert_eq!(s.physics.contacts, Contacts::None);
    assert!(!s.motion.avoid_robots);
    // A [motion] table that does not name avoid_robots keeps the profile's.
    let s = ml("[motion]\ngoal_gain = 2.0\n");
    assert_eq!((s.motion.goal_gain, s.motion.avoid_robots), (2.0, false));

    // Written fields win, one at a time.
    let s = ml("target_range = 20\n");
    assert_eq!(s.robots.body.target_range, Some(20.0));
    assert_eq!(s.robots.body.pickup_range, Some(1.0));
    let s = ml("pickup_range = 0.25\n");
    assert_eq!(s.robots.body.pickup_range, Some(0.25));
    assert_eq!(s.robots.body.target_range, Some(1000.0));
    let s = ml("[physics]\ncontacts = \"solid\"\nrobot_collisions = true\n");
    assert_eq!(s.physics.contacts, Contacts::Solid);
    let s = ml("[motion]\navoid_robots = true\n");
    assert!(s.motion.avoid_robots);
    // A sensor longer than MoveTo's 1000 m: the robot targets what it senses.
    let s = ml("sensor_range = 1500\n");
    assert_eq!(s.robots.body.target_range, Some(1500.0));
    // And the written target range is still checked against the sensor.
    let e = parse_str(
        &format!("profile = \"missionlab\"\n{MINIMAL}target_range = 10\n"),
        "p.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with(
            "p.toml:15:16: robots.target_range: must be at least robots.sensor_range (15 m), got 10.0"
        ),
        "{e}"
    );

    // The forage profile sets none of them.
    let s = parse_str(MINIMAL, "p.toml").unwrap();
    assert_eq!(
        (s.robots.body.target_range, s.robots.body.pickup_range),
        (None, None)
    );
    assert!(s.physics.contacts.robots_collide() && s.motion.avoid_robots);
}

#[test]
fn keyword_or_number_fields() {
    let text = format!(
        "{MINIMAL}home_detection_range = 12\nfield_of_view_deg = 180\n[allocation]\nclaims = 5\n[motion]\nkinematics = \"unicycle\"\nmax_turn_rate = 2\n"
    );
    let s = parse_str(&text, "k.toml").unwrap();
    assert_eq!(s.robots.body.home_detection_range, 12.0);
    assert!((s.robots.body.field_of_view - std::f64::consts::PI).abs() < 1e-12);
    assert_eq!(s.allocation.claims, Claims::Range(5.0));
    assert_eq!(s.motion.kinematics, Kinematics::Unicycle { max_turn_rate: 2.0 });
    let s = parse_str(
        &format!("{MINIMAL}home_detection_range = \"unlimited\"\n"),
        "k.toml",
    )
    .unwrap();
    assert!(s.robots.body.home_detection_range.is_infinite());
    let e = parse_str(&format!("{MINIMAL}home_detection_range = true\n"), "k.toml").unwrap_err();
    assert!(
        e.to_string()
            .starts_with("k.toml:14:24: robots.home_detection_range: invalid type: boolean"),
        "{e}"
    );
}

#[test]
fn fixed_positions_accepts_lists_and_events() {
    let text = r##"
[[kinds]]
name = "red"
[[kinds]]
name = "teal"
colour = "#00AAAA"
[[homes]]
name = "h"
position = [2.5, 3.0]
accepts = ["red", "teal"]
[[pucks]]
kind = "teal"
positions = [[10.0, 10.0], [12, 12]]
shape = "square"
[robots]
count = 2
team = "heterogeneous"
switch = "never"
[[events]]
at = 50
fail_robot = 2
[[events]]
at = 10
add_robots = { count = 1, near = [5.0, 5.0] }
[[events]]
at = 20
add_obstacle = { rect = { min = [20.0, 20.0], max = [22.0, 21.0] } }
"##;
    let s = parse_str(text, "f.toml").unwrap();
    assert_eq!(s.kinds[1].colour, "#00aaaa");
    assert_eq!(s.homes[0].accepts, Some(vec![KindId(0), KindId(1)]));
    assert_eq!(s.pucks[0].kind, KindId(1));
    assert_eq!(
        s.pucks[0].placement,
        Placement::At(vec![Vec2::new(10.0, 10.0), Vec2::new(12.0, 12.0)])
    );
    assert_eq!(s.robots.kind, TeamKind::Heterogeneous);
    assert_eq!(s.robots.switch, Switch::Never);
    // Events come out in time order; robot 2 exists because one was added at t = 10.
    let at: Vec<f64> = s.events.iter().map(|e| e.at).collect();
    assert_eq!(at, vec![10.0, 20.0, 50.0]);
    assert_eq!(
        s.events[0].change,
        Change::AddRobots {
            count: 1,
            near: Vec2::new(5.0, 5.0)
        }
    );
    assert_eq!(s.events[2].change, Change::FailRobot { robot: RobotId(2) });
}

#[test]
fn missing_tables_are_reported_together() {
    let e = parse_str("seed = 3\n", "empty.toml").unwrap_err();
    let s = e.to_string();
    for frag in [
        "kinds: at least one",
        "homes: at least one",
        "robots: missing [robots]",
        "pucks: no pucks",
    ] {
        assert!(s.contains(frag), "missing `{frag}` in:\n{s}");
    }
}

#[test]
fn builtin_fsa_naming_a_missing_kind_is_an_error() {
    let text = format!("{MINIMAL}fsa = \"figure-4.4\"\n");
    let e = parse_str(&text, "g.toml").unwrap_err();
    assert!(
        e.to_string()
            .contains("robots.fsa: the built-in machine's transition"),
        "{e}"
    );
    assert!(
        e.to_string()
            .contains("`DetectObject(green)` names unknown kind `green`"),
        "{e}"
    );
}

#[test]
fn mutated_builtins_never_panic_on_common_edits() {
    // A few hand-picked edits the proptest may not hit.
    let base = builtin("e1-homogeneous").unwrap().text;
    for (from, to) in [
        ("count = 2", "count = -2"),
        ("count = 2", "count = 9223372036854775807"),
        ("count = 12", "count = 0"),
        ("width = 31.0", "width = nan"),
        ("width = 31.0", "width = 1.0"),
        ("radius = 1.5", "radius = 1e308"),
        ("position = [15.5, 2.5]", "position = []"),
        ("start = [2.5, 3.0]", "start = [-inf, 3.0]"),
        ("fsa = \"table-4.4\"", "fsa = { states = [], transitions = [] }"),
        ("fsa = \"table-4.4\"", "fsa = 3"),
    ] {
        let t = base.replacen(from, to, 1);
        assert_ne!(t, base, "edit `{from}` applies");
        let _ = parse_str(&t, "m.toml");
    }
}

#[test]
fn serde_errors_name_the_field_and_point_at_it() {
    let text = format!("{MINIMAL}\n[[obstacles]]\ncircle = {{ radius = 1.0 }}\n");
    let e = parse_str(&text, "o.toml").unwrap_err();
    assert_eq!(e.0.len(), 1, "{e}");
    let d = &e.0[0];
    assert_eq!((d.line, d.field.as_str()), (16, "obstacles[0].circle"), "{e}");
    assert!(d.message.contains("missing field `centre`"), "{e}");

    let e = parse_str(&format!("speed = 3\n{MINIMAL}"), "t.toml").unwrap_err();
    assert!(
        e.to_string()
            .starts_with("t.toml:1:1: speed: unknown field `speed`, expected one of `name`"),
        "{e}"
    );
}

#[test]
fn fsa_as_arrays_of_tables() {
    let text = format!(
        "{MINIMAL}\n[[robots.fsa.states]]\nname = \"S\"\nbehaviour = \"Start\"\n[[robots.fsa.states]]\nname = \"Halt\"\nbehavior = \"Stop\"\n\
         [[robots.fsa.transitions]]\nfrom = \"S\"\nto = \"Halt\"\nwhen = \"Always\"\n[[robots.fsa.transitions]]\nfrom = \"Halt\"\nto = \"Nope\"\nwhen = \"Always\"\n"
    );
    let e = parse_str(&text, "a.toml").unwrap_err();
    assert_eq!(e.0.len(), 1, "{e}");
    assert!(
        e.to_string()
            .starts_with("a.toml:27:6: robots.fsa.transitions[1].to: transition to state `Nope`"),
        "{e}"
    );
}

#[test]
fn stop_rule_picks_the_builtin_variant_and_is_checked() {
    use forage_core::fsa::{self, StopRule};
    let s = parse_str(MINIMAL, "m.toml").unwrap();
    assert_eq!(s.robots.fsa, fsa::builtin("table-4.4").unwrap());
    let s = parse_str(&format!("{MINIMAL}stop_rule = \"local\"\n"), "m.toml").unwrap();
    assert_eq!(
        s.robots.fsa,
        fsa::builtin_with("table-4.4", StopRule::Local).unwrap()
    );
    let s = parse_str(
        &format!("{MINIMAL}stop_rule = \"global\"\nfsa = \"table-4.5\"\n"),
        "m.toml",
    )
    .unwrap();
    assert_eq!(s.robots.fsa, fsa::builtin("table-4.5").unwrap());

    let e = parse_str(&format!("{MINIMAL}stop_rule = \"never\"\n"), "m.toml").unwrap_err();
    assert!(
        e.to_string()
            .contains("m.toml:14:13: robots.stop_rule: unknown value `never`; expected one of"),
        "{e}"
    );
    assert!(
        e.to_string().contains("`local`") && e.to_string().contains("`global`"),
        "{e}"
    );

    let inline = format!(
        "{MINIMAL}stop_rule = \"local\"\n[robots.fsa]\nstates = [{{ name = \"Start\", behaviour = \"Start\" }}, {{ name = \"Stop\", behaviour = \"Stop\" }}]\ntransitions = [{{ from = \"Start\", to = \"Stop\", when = \"Always\" }}]\n"
    );
    let e = parse_str(&inline, "m.toml").unwrap_err();
    assert!(
        e.to_string()
            .contains("robots.stop_rule: applies to the built-in machines only"),
        "{e}"
    );
}

#[test]
fn every_strategy_is_selectable_by_name_and_an_unknown_one_lists_them_all() {
    for s in Strategy::ALL {
        let text = format!("{MINIMAL}\n[allocation]\nstrategy = \"{}\"\n", s.name());
        let sc = parse_str(&text, "s.toml").unwrap_or_else(|e| panic!("{}: {e}", s.name()));
        assert_eq!(sc.allocation.strategy, s);
        assert_eq!(Strategy::from_name(s.name()), Some(s));
        // Lerman's robots claim nothing unless the file says otherwise.
        let claims = if s == Strategy::Lerman {
            Claims::None
        } else {
            Claims::Global
        };
        assert_eq!(sc.allocation.claims, claims, "{}", s.name());
    }
    let text = format!("{MINIMAL}\n[allocation]\nstrategy = \"greedy\"\n");
    let e = parse_str(&text, "s.toml").unwrap_err().to_string();
    assert!(
        e.starts_with(
            "s.toml:16:12: allocation.strategy: unknown value `greedy`; expected one of `max_priority`, `random`, `threshold`, `lerman`, `alliance`, `auction`, `optimal`"
        ),
        "{e}"
    );
}

#[test]
fn strategy_parameters_are_read_and_bad_ones_named_with_their_line() {
    let text = format!(
        "{MINIMAL}
[allocation]
strategy = \"auction\"
claims = 10.0

[allocation.threshold]
theta = 3.0
adaptive = true
spread = 0.2

[allocation.lerman]
history = 25

[allocation.alliance]
acquiescence_s = 60.0

[allocation.auction]
method = \"bertsekas\"
epsilon = 0.001
"
    );
    let sc = parse_str(&text, "p.toml").unwrap();
    let a = &sc.allocation;
    assert_eq!(a.claims, Claims::Range(10.0));
    assert_eq!(a.threshold.theta, 3.0);
    assert!(a.threshold.adaptive);
    assert_eq!(a.threshold.spread, 0.2);
    assert_eq!(a.lerman.history, 25);
    assert_eq!(a.alliance.acquiescence_s, 60.0);
    assert_eq!(a.alliance.fast_rate, AllianceParams::default().fast_rate);
    assert_eq!(a.auction.kind, AuctionKind::Bertsekas);
    assert_eq!(a.auction.epsilon, 0.001);

    let bad = format!(
        "{MINIMAL}
[allocation]
strategy = \"threshold\"

[allocation.threshold]
theta = -1.0
spread = 1.5

[allocation.lerman]
history = 0

[allocation.alliance]
fast_rate = 0.1
slow_rate = 0.5

[allocation.auction]
method = \"english\"
"
    );
    let e = parse_str(&bad, "b.toml").unwrap_err().to_string();
    for want in [
        "b.toml:19:9: allocation.threshold.theta: must be greater than 0, got -1.0",
        "b.toml:20:10: allocation.threshold.spread: must be less than 1",
        "b.toml:23:11: allocation.lerman.history: must be at least 1, got 0",
        "b.toml:27:13: allocation.alliance.slow_rate: must not exceed fast_rate = 0.1",
        "b.toml:30:10: allocation.auction.method: unknown value `english`; expected one of `greedy`, `bertsekas`",
    ] {
        assert!(e.lines().any(|l| l.starts_with(want)), "missing {want:?} in\n{e}");
    }
    let unknown = format!("{MINIMAL}\n[allocation.lerman]\nwindow = 3\n");
    let e = parse_str(&unknown, "u.toml").unwrap_err().to_string();
    assert!(e.contains("u.toml:16:1") && e.contains("window"), "{e}");
}

#[test]
fn a_section_of_the_wrong_type_is_called_a_table_not_a_rust_type() {
    let text = format!("robots = 3\n{}", MINIMAL.replace("[robots]\ncount = 2\n", ""));
    let e = parse_str(&text, "t.toml").unwrap_err().to_string();
    assert!(
        e.starts_with("t.toml:1:10: robots: invalid type: integer `3`, expected a table"),
        "{e}"
    );
    assert!(!e.contains("struct") && !e.contains("File"), "{e}");
}

/// MissionLab's rules as their own fields: read into the core types, left
/// at today's behaviour when absent (the MissionLab profile sets them:
/// see `missionlab_profile_sets_the_four_literal_fields_and_written_ones_win`),
/// and each bad value named by file, line and field with what is valid.
#[test]
fn missionlab_rule_fields() {
    let s = parse_str(MINIMAL, "m.toml").unwrap();
    assert_eq!(
        (s.robots.body.target_range, s.robots.body.pickup_range),
        (None, None)
    );
    assert!(s.motion.avoid_robots);
    assert_eq!(s.physics.contacts, Contacts::Solid);

    let text = format!(
        "{MINIMAL}target_range = 1000\npickup_range = 1.0\n[physics]\nrobot_collisions = false\n[motion]\navoid_robots = false\n"
    );
    let s = parse_str(&text, "m.toml").unwrap();
    assert_eq!(s.robots.body.target_range, Some(1000.0));
    assert_eq!(s.robots.body.pickup_range, Some(1.0));
    assert_eq!(s.physics.contacts, Contacts::StaticOnly);
    assert!(!s.motion.avoid_robots);
    let s = parse_str(
        &format!("{MINIMAL}[physics]\ncontacts = \"none\"\nrobot_collisions = false\n"),
        "m.toml",
    )
    .unwrap();
    assert_eq!(s.physics.contacts, Contacts::None);

    // MINIMAL ends at line 13 (`count = 2`): what follows starts at line 14.
    let bad = |extra: &str| {
        parse_str(&format!("{MINIMAL}{extra}"), "m.toml")
            .unwrap_err()
            .to_string()
    };
    let e = bad("target_range = 5\n");
    assert!(
        e.starts_with(
            "m.toml:14:16: robots.target_range: must be at least robots.sensor_range (8 m), got 5.0"
        ),
        "{e}"
    );
    let e = bad("pickup_range = 0\n");
    assert!(
        e.starts_with("m.toml:14:16: robots.pickup_range: must be greater than 0, got 0.0"),
        "{e}"
    );
    let e = bad("[physics]\ncontacts = \"none\"\nrobot_collisions = true\n");
    assert!(
        e.starts_with("m.toml:16:20: physics.robot_collisions: cannot be true with contacts = \"none\""),
        "{e}"
    );
    let e = parse_str(
        &format!("profile = \"missionlab\"\n{MINIMAL}[physics]\nrobot_collisions = true\n"),
        "m.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("physics.robot_collisions: cannot be true with profile = \"missionlab\" (its default contacts = \"none\")"), "{e}");
    let e = bad("[motion]\navoid_robots = \"no\"\n");
    assert!(
        e.starts_with("m.toml:15:16:") && e.contains("avoid_robots"),
        "{e}"
    );
}

/// `allocation.observe` and `forget_s`: the fair model by default, the old
/// one by name, and a clear error for anything else.
#[test]
fn observation_model_is_named_and_checked() {
    let sc = parse_str(MINIMAL, "s.toml").unwrap();
    assert_eq!(sc.allocation.observe, Observe::Fair);
    assert_eq!(sc.allocation.forget_s, 30.0);
    let text = format!("{MINIMAL}\n[allocation]\nobserve = \"nearest\"\nforget_s = 5\n");
    let sc = parse_str(&text, "s.toml").unwrap();
    assert_eq!(
        (sc.allocation.observe, sc.allocation.forget_s),
        (Observe::Nearest, 5.0)
    );
    let text = format!("{MINIMAL}\n[allocation]\nobserve = \"closest\"\nforget_s = 0\n");
    let e = parse_str(&text, "s.toml").unwrap_err().to_string();
    assert!(
        e.contains(
            "s.toml:16:11: allocation.observe: unknown value `closest`; expected one of `fair`, `nearest`"
        ),
        "{e}"
    );
    assert!(
        e.contains("s.toml:17:12: allocation.forget_s: must be greater than 0, got 0"),
        "{e}"
    );
}

#[test]
fn a_file_that_is_not_utf8_is_reported_at_its_first_bad_byte() {
    let dir = std::env::temp_dir().join(format!("forage-scenario-utf8-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("latin1.toml");
    // "café" saved in Latin-1: the é is the single byte 0xE9 on line 3.
    let mut bytes = MINIMAL.as_bytes().to_vec();
    bytes.extend_from_slice(b"\n# caf\xe9\n");
    std::fs::write(&path, &bytes).unwrap();
    let lines_before = MINIMAL.matches('\n').count() + 1;
    let e = forage_scenario::load_file(&path).unwrap_err();
    assert_eq!(e.0.len(), 1, "{e}");
    let d = &e.0[0];
    assert_eq!((d.line, d.column), (lines_before + 1, 6), "{e}");
    assert!(
        d.message.contains("not UTF-8") && d.message.contains("0xE9"),
        "{e}"
    );
    assert!(
        e.to_string()
            .starts_with(&format!("{}:{}:6:", path.display(), lines_before + 1)),
        "{e}"
    );
    // A bad byte on the first line, at its start.
    std::fs::write(&path, b"\xff\xfename = \"x\"\n").unwrap();
    let e = forage_scenario::load_file(&path).unwrap_err();
    assert_eq!((e.0[0].line, e.0[0].column), (1, 1), "{e}");
    assert!(e.0[0].message.contains("0xFF"), "{e}");
    // A multi-byte character before the bad byte counts as one column.
    std::fs::write(
        &path,
        "name = \"é".bytes().chain(*b"\x80\"\n").collect::<Vec<u8>>(),
    )
    .unwrap();
    let e = forage_scenario::load_file(&path).unwrap_err();
    assert_eq!((e.0[0].line, e.0[0].column), (1, 10), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

/// The profile's MoveTo range in behaviour: one robot whose machine heads
/// straight for a puck (Start -> MoveToObject -> PickUp -> Stop, nothing
/// wandering) and a puck 20 m away, beyond MissionLab's 15 m Detect.
/// Under `profile = "missionlab"` the robot drives there and grasps it
/// (19 m edge to edge at 1 m/s); with `target_range = 15` written it never
/// learns of the puck and stands still.
#[test]
fn missionlab_profile_robots_head_for_a_puck_beyond_their_sensor() {
    let world = |extra: &str| {
        format!(
            r#"profile = "missionlab"
max_time = 60.0
[arena]
width = 40.0
height = 20.0
start = [5.0, 10.0]
[[kinds]]
name = "red"
[[homes]]
position = [37.0, 17.0]
[[pucks]]
kind = "red"
positions = [[25.0, 10.0]]
[motion]
wander_gain = 0.0
[robots]
count = 1
{extra}
[robots.fsa]
states = [
    {{ name = "Start", behaviour = "Start" }},
    {{ name = "Go", behaviour = "MoveToObject" }},
    {{ name = "Take", behaviour = "PickUp" }},
    {{ name = "Done", behaviour = "Stop" }},
]
transitions = [
    {{ from = "Start", to = "Go", when = "Always" }},
    {{ from = "Go", to = "Take", when = "NearObject" }},
    {{ from = "Take", to = "Done", when = "HoldingObject" }},
]
"#
        )
    };
    let grasped = |text: &str| {
        let sc = parse_str(text, "w.toml").unwrap_or_else(|e| panic!("{e}"));
        let mut sim = forage_core::Simulation::new(sc).unwrap();
        while sim.time() < 30.0 {
            sim.step();
            if sim.world().robots.as_slice()[0].carrying.is_some() {
                return Some(sim.time());
            }
        }
        let pos = sim.world().robots.as_slice()[0].pos;
        assert_eq!(pos, Vec2::new(5.0, 10.0), "a robot with no target stands still");
        None
    };
    let t = grasped(&world("")).expect("the profile's robot reaches the puck at 20 m");
    assert!((18.5..=20.5).contains(&t), "grasped at t = {t}");
    assert_eq!(grasped(&world("target_range = 15")), None);
}

/// The observation clock and the decision rule (`allocation.expiry`,
/// `allocation.lerman.decide`) and the well-mixed world (`pickup`): the
/// defaults, the other choice by name, and clear errors -- "consume" only
/// in a continuous mission.
#[test]
fn expiry_decide_and_pickup_are_named_and_checked() {
    let sc = parse_str(MINIMAL, "s.toml").unwrap();
    assert_eq!(sc.allocation.expiry, Expiry::Staggered);
    assert_eq!(sc.allocation.lerman.decide, LermanDecide::Sighting);
    assert_eq!(sc.pickup, Pickup::Carry);
    let text = format!(
        "mission = \"continuous\"\npickup = \"consume\"\n{MINIMAL}\n[allocation]\nexpiry = \"fixed\"\n[allocation.lerman]\ndecide = \"step\"\n"
    );
    let sc = parse_str(&text, "s.toml").unwrap();
    assert_eq!(
        (sc.pickup, sc.allocation.expiry, sc.allocation.lerman.decide),
        (Pickup::Consume, Expiry::Fixed, LermanDecide::Step)
    );
    let text = format!("pickup = \"consume\"\n{MINIMAL}\n[allocation]\nexpiry = \"random\"\n[allocation.lerman]\ndecide = \"often\"\n");
    let e = parse_str(&text, "s.toml").unwrap_err().to_string();
    for want in [
        "s.toml:1:10: pickup: \"consume\" needs mission = \"continuous\"",
        "allocation.expiry: unknown value `random`; expected one of `staggered`, `fixed`",
        "allocation.lerman.decide: unknown value `often`; expected one of `sighting`, `step`",
    ] {
        assert!(e.contains(want), "{want}: {e}");
    }
}
