//! `mission = "continuous"` and the `kind_fractions` event: what they read
//! into and the errors a user sees.

use forage_core::scenario::{Change, MissionMode};
use forage_scenario::parse_str;

const WORLD: &str = r#"
[[kinds]]
name = "red"

[[kinds]]
name = "green"

[[homes]]
position = [15.5, 2.5]

[[pucks]]
kind = "red"
count = 3

[robots]
count = 2
"#;

#[test]
fn continuous_missions_and_step_changes_read_into_core_types() {
    let s = parse_str(WORLD, "m.toml").unwrap();
    assert_eq!(s.mission, MissionMode::Complete);
    let text = format!(
        "mission = \"continuous\"\n{WORLD}\n[[events]]\nat = 50\nkind_fractions = {{ red = 0.25, green = 0.75 }}\n\n[[events]]\nat = 60\nkind_fractions = {{ green = 1 }}\nredraw_free = false\n"
    );
    let s = parse_str(&text, "m.toml").unwrap();
    assert_eq!(s.mission, MissionMode::Continuous);
    assert_eq!(
        s.events.iter().map(|e| e.change.clone()).collect::<Vec<_>>(),
        vec![
            Change::SetKindFractions {
                fractions: vec![0.25, 0.75],
                redraw: true
            },
            Change::SetKindFractions {
                fractions: vec![0.0, 1.0],
                redraw: false
            },
        ]
    );
}

fn errors(text: &str) -> String {
    parse_str(text, "bad.toml").map(|_| ()).unwrap_err().to_string()
}

#[test]
fn bad_modes_and_fractions_are_reported_with_what_is_valid() {
    let e = errors(&format!("mission = \"forever\"\n{WORLD}"));
    assert!(
        e.contains(
            "bad.toml:1:11: mission: unknown value `forever`; expected one of `complete`, `continuous`"
        ),
        "{e}"
    );
    let text = format!(
        "{WORLD}\n[[events]]\nat = 5\nkind_fractions = {{ red = 0.5, blue = 0.5 }}\n\n[[events]]\nat = 6\nkind_fractions = {{ red = 0.5, green = 0.6 }}\n\n[[events]]\nat = 7\nkind_fractions = {{ red = 1.5 }}\n\n[[events]]\nat = 8\nfail_robot = 0\nredraw_free = true\n"
    );
    let e = errors(&text);
    for want in [
        "bad.toml:20:38: events[0].kind_fractions.blue: unknown kind `blue`; valid kinds: `red`, `green`",
        "bad.toml:24:18: events[1].kind_fractions: the fractions sum to 1.1; they must sum to 1 (kinds left out count as 0)",
        "bad.toml:28:26: events[2].kind_fractions.red: a fraction must be between 0 and 1, got 1.5",
        "bad.toml:33:15: events[3].redraw_free: only applies with `kind_fractions`; remove it",
    ] {
        assert!(e.contains(want), "missing `{want}` in:\n{e}");
    }
}
