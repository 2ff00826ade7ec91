//! docs/scenario-format.md stays true: its full example parses, and the
//! defaults its tables state are the defaults.

use forage_core::scenario::{Claims, Kinematics, TeamKind};

#[test]
fn full_example_in_the_docs_parses() {
    let doc = include_str!("../../../docs/scenario-format.md");
    let start = doc.find("## A full example").expect("section exists");
    let block = &doc[start..];
    let open = block.find("```toml\n").expect("toml block") + "```toml\n".len();
    let close = block[open..].find("```").expect("closed block");
    let text = &block[open..open + close];
    let s = forage_scenario::parse_str(text, "everything.toml").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.name, "everything");
    assert_eq!(s.robots.kind, TeamKind::Heterogeneous);
    assert_eq!(s.allocation.claims, Claims::Range(10.0));
    assert!(matches!(s.motion.kinematics, Kinematics::Unicycle { .. }));
    assert_eq!(s.events.len(), 4);
    assert_eq!(s.pucks.len(), 3);
}

/// Every default docs/scenario-format.md states in a field table behaves as
/// the default: writing the stated value into a minimal scenario gives the
/// same scenario as leaving the field out. Rows whose default is not a
/// value one can write are listed in `NOT_A_VALUE` (and each must exist).
#[test]
fn stated_defaults_are_the_defaults() {
    const BASE: &str = "[[kinds]]\nname = \"red\"\n[[homes]]\nposition = [10.0, 10.0]\n\
                        [[pucks]]\nkind = \"red\"\ncount = 3\n[robots]\ncount = 2\n";
    const NOT_A_VALUE: &[&str] = &[
        "name",                 // the file name
        "kinds.name",           // required
        "kinds.colour",         // from the palette
        "homes.name",           // home-{index}
        "homes.position",       // required (or rect)
        "homes.rect",           // or position
        "pucks.kind",           // required
        "pucks.count",          // or positions
        "pucks.positions",      // or count
        "pucks.region",         // the arena shrunk by edge_margin
        "robots.count",         // required
        "robots.target_range",  // the sensor range
        "robots.pickup_range",  // none: PickUp grasps the target
        "motion.max_turn_rate", // required with unicycle
        "scale.factor",         // or tiles
        "scale.robots",         // robots.count x tiles
        "output.every",         // no time series
    ];
    let doc = include_str!("../../../docs/scenario-format.md");
    let mut section = String::new();
    let mut table = String::new();
    let mut default_cols: Vec<(usize, bool)> = Vec::new(); // (column, missionlab)
    let (mut checked, mut skipped) = (0, Vec::new());
    for line in doc.lines() {
        if let Some(h) = line.strip_prefix("## ").or_else(|| line.strip_prefix("### ")) {
            section = h.trim_matches('`').trim_matches(['[', ']']).to_string();
            if h == "Top level" {
                section.clear();
            }
            default_cols.clear();
            continue;
        }
        let Some(row) = line.strip_prefix('|') else {
            default_cols.clear();
            continue;
        };
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        if cells[0] == "field" || cells[0] == "table.field" {
            default_cols = (0..cells.len())
                .filter(|&i| cells[i].starts_with("default"))
                .map(|i| (i, cells[i].contains("missionlab")))
                .collect();
            table = section.clone();
            continue;
        }
        if default_cols.is_empty() || cells[0].starts_with("---") {
            continue;
        }
        // The field cell: `a`, `[allocation.x]` `a` (that table's rows follow),
        // `a`, `b` (defaults `1, 2`), `colour` (or `color`).
        let mut names: Vec<String> = Vec::new();
        for tick in cells[0].split('`').skip(1).step_by(2) {
            if let Some(t) = tick.strip_prefix('[') {
                table = t.trim_end_matches(']').to_string();
            } else {
                names.push(tick.to_string());
            }
        }
        if cells[0].contains("(or ") {
            names.truncate(1);
        }
        for &(col, missionlab) in &default_cols {
            let stated = cells[col];
            let values: Vec<&str> = if names.len() > 1 {
                stated.split(", ").collect()
            } else {
                vec![stated]
            };
            assert_eq!(values.len(), names.len(), "row {line}");
            for (name, value) in names.iter().zip(values) {
                let path = if table.is_empty() {
                    name.clone()
                } else {
                    format!("{table}.{name}")
                };
                // The value: the first `...` of the cell, or the cell up to a remark.
                let literal = match value.strip_prefix('`') {
                    Some(v) => v.split('`').next().unwrap_or(""),
                    None => value.split(" (").next().unwrap_or(""),
                };
                let parsed = literal.parse::<toml_edit::Value>();
                if NOT_A_VALUE.contains(&path.as_str()) {
                    skipped.push(path);
                    continue;
                }
                let v = parsed
                    .unwrap_or_else(|e| panic!("{path}: the stated default `{literal}` is not a value: {e}"));
                let mut base: toml_edit::DocumentMut = BASE.parse().unwrap();
                if missionlab {
                    base["profile"] = toml_edit::value("missionlab");
                }
                let mut with = base.clone();
                let item = match path.split('.').collect::<Vec<_>>()[..] {
                    [f] => &mut with[f],
                    [t @ ("kinds" | "homes" | "pucks"), f] => &mut with[t][0][f],
                    [t, f] => &mut with[t][f],
                    [t, u, f] => &mut with[t][u][f],
                    _ => panic!("{path}"),
                };
                *item = toml_edit::Item::Value(v);
                let want =
                    forage_scenario::parse_str(&base.to_string(), "d.toml").unwrap_or_else(|e| panic!("{e}"));
                let got = forage_scenario::parse_str(&with.to_string(), "d.toml")
                    .unwrap_or_else(|e| panic!("{path} = {literal}: {e}"));
                assert_eq!(
                    got,
                    want,
                    "{path} = {literal} is not the default{}",
                    if missionlab {
                        " with profile = \"missionlab\""
                    } else {
                        ""
                    }
                );
                checked += 1;
            }
        }
    }
    skipped.sort();
    skipped.dedup();
    let mut listed: Vec<String> = NOT_A_VALUE.iter().map(|s| s.to_string()).collect();
    listed.sort();
    assert_eq!(skipped, listed, "every listed row exists");
    assert!(checked >= 68, "only {checked} stated defaults checked");
}
