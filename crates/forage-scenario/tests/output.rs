//! `[output]`: the time series' interval, and its errors at their place.

use forage_scenario::parse_str;

const MINIMAL: &str = r#"
dt = 0.5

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
fn every_is_read_and_absent_means_no_series() {
    let sc = parse_str(MINIMAL, "m.toml").expect("valid");
    assert_eq!(sc.output.every, None);
    let sc = parse_str(&format!("{MINIMAL}\n[output]\nevery = 2.5\n"), "m.toml").expect("valid");
    assert_eq!(sc.output.every, Some(2.5));
    let sc = parse_str(&format!("{MINIMAL}\n[output]\nevery = 0.5\n"), "m.toml").expect("one step is enough");
    assert_eq!(sc.output.every, Some(0.5));
}

#[test]
fn bad_intervals_are_refused_where_they_stand() {
    let line = MINIMAL.lines().count() + 3;
    for (v, shown) in [
        ("0.0", "0.0"),
        ("-3.0", "-3.0"),
        ("0.1", "0.1"),
        ("nan", "NaN"),
        ("inf", "inf"),
    ] {
        let text = format!("{MINIMAL}\n[output]\nevery = {v}\n");
        let e = parse_str(&text, "m.toml").expect_err(v).to_string();
        assert_eq!(
            e,
            format!(
                "m.toml:{line}:9: output.every: must be a number of seconds of at least one step (dt = 0.5 s), got {shown}"
            )
        );
    }
    let e = parse_str(&format!("{MINIMAL}\n[output]\nevry = 1.0\n"), "m.toml")
        .expect_err("typo")
        .to_string();
    assert!(e.contains("unknown field `evry`, expected `every`"), "{e}");
}
