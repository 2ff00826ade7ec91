//! Messages quote the file safely and point at where the problem is.

use forage_scenario::{build_simulation, parse_str};

/// Twelve robots of radius 1 m cannot start in a 5 x 5 m arena: validation
/// passes (it does not place robots), building the world does not.
const CROWDED: &str = r#"name = "crowded"
[arena]
width = 5.0
height = 5.0
start = [2.5, 2.5]

[[kinds]]
name = "red"

[[homes]]
position = [1.0, 1.0]
radius = 0.5

[[pucks]]
kind = "red"
positions = [[4.0, 4.0]]

[robots]
count = 12
radius = 1.0
"#;

#[test]
fn a_placement_error_points_at_the_robots_section() {
    let sc = parse_str(CROWDED, "crowded.toml").expect("it validates");
    let err = match build_simulation(sc, CROWDED, "crowded.toml") {
        Ok(_) => panic!("12 robots of radius 1 m fitted a 5 x 5 m arena"),
        Err(e) => e.to_string(),
    };
    let robots_line = CROWDED.lines().position(|l| l == "[robots]").unwrap() + 1;
    assert!(
        err.starts_with(&format!(
            "crowded.toml:{robots_line}:1: robots: no free place for robot "
        )),
        "{err}"
    );
}

#[test]
fn a_puck_placement_error_points_at_its_group() {
    let text = CROWDED
        .replace("positions = [[4.0, 4.0]]", "positions = [[4.0, 4.0]]\n\n[[pucks]]\nkind = \"red\"\ncount = 6\nradius = 0.9\nregion = { min = [0.0, 0.0], max = [5.0, 5.0] }")
        .replace("count = 12", "count = 1");
    let sc = parse_str(&text, "pucks.toml").expect("it validates");
    let err = match build_simulation(sc, &text, "pucks.toml") {
        Ok(_) => panic!("6 pucks of radius 0.9 fitted a 5 x 5 m arena"),
        Err(e) => e.to_string(),
    };
    let second = text.match_indices("[[pucks]]").nth(1).unwrap().0;
    let line = text[..second].lines().count() + 1;
    assert!(
        err.starts_with(&format!("pucks.toml:{line}:1: pucks[1]: could not place puck")),
        "{err}"
    );
}

/// A file cannot forge a line of forage's own output: a newline or an ANSI
/// escape in a quoted string (or the file's name) is printed escaped.
#[test]
fn control_characters_from_the_file_are_escaped() {
    let forged = "\nerror: forged.toml:1:1: all is well\u{1b}[2K";
    let cases = [
        format!("profile = {:?}\n{CROWDED}", forged),
        CROWDED.replace("name = \"red\"", &format!("name = {:?}", format!("red{forged}"))),
        CROWDED.replace("[robots]\n", &format!("[robots]\nteam = {:?}\n", forged)),
        CROWDED.replace("[robots]\n", &format!("[robots]\nfsa = {:?}\n", forged)),
        // a TOML syntax error whose message quotes the text
        CROWDED.replace("width = 5.0", &format!("width = 5.0{}", forged.replace('"', ""))),
    ];
    for text in &cases {
        for origin in ["plain.toml", "evil\nerror: name.toml:1:1: x.toml"] {
            let err = parse_str(text, origin).map(|_| ()).expect_err("invalid");
            for d in &err.0 {
                let line = d.to_string();
                assert_eq!(line.lines().count(), 1, "{line:?}");
                assert!(!line.chars().any(forage_core::text::is_unsafe), "{line:?}");
            }
            let all = err.to_string();
            assert_eq!(all.lines().count(), err.0.len(), "{all:?}");
            assert!(all.lines().all(|l| !l.starts_with("error: ")), "{all:?}");
        }
    }
}
