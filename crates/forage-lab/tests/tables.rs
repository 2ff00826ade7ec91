//! The results folder's tidy tables: `robot_states.csv` (long form),
//! `series.csv` (when asked), floats as floats, the format version.

use forage_lab::engine::exec::{self, Options};
use forage_lab::engine::plan::Shard;
use forage_lab::engine::results::{Manifest, SCHEMA_VERSION};
use forage_lab::engine::table;
use forage_lab::studies::sweep::parse_sweep;
use std::collections::HashMap;
use std::path::Path;

/// Two scenarios with different kinds and different machines, so the
/// series' columns are a union.
const SWEEP: &str = r#"
name = "series"
base = ["e1-homogeneous", "example-custom-fsa"]
seeds = 2

[set]
max_time = 60.0
"output.every" = 5.0

[vary]
robots.count = [1, 3]
"#;

fn opts(out: &Path, shard: Option<Shard>) -> Options {
    Options {
        out: out.to_path_buf(),
        shard,
        resume: false,
        progress: false,
        threads: Some(2),
        force: false,
    }
}

fn table(p: &Path) -> table::Table {
    table::read_table(p)
        .unwrap()
        .unwrap_or_else(|| panic!("{} missing", p.display()))
}

fn by_name<'t>(t: &'t table::Table, row: &'t [String], name: &str) -> &'t str {
    &row[t.col(name).unwrap_or_else(|| panic!("no column {name}"))]
}

#[test]
fn a_sweep_writes_series_and_robot_states_that_agree_with_its_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let p = parse_sweep(SWEEP, "series.toml", None).unwrap();
    let whole = tmp.path().join("whole");
    exec::execute(&p, &opts(&whole, None)).unwrap();
    let runs = table(&whole.join("runs.csv"));
    let series = table(&whole.join("series.csv"));
    let states = table(&whole.join("robot_states.csv"));
    assert_eq!(states.header, ["key", "robot", "state", "seconds"]);
    // The union: e1's two kinds and e3's blue; the custom machine's states.
    for c in [
        "key",
        "t_s",
        "delivered_red",
        "delivered_blue",
        "free_blue",
        "in_WanderForObject",
        "in_Search",
        "in_Grab",
    ] {
        assert!(series.col(c).is_some(), "no {c} in {:?}", series.header);
    }
    assert_eq!(runs.rows.len(), 8);
    let end: HashMap<&str, (&str, &str)> = runs
        .rows
        .iter()
        .map(|r| {
            (
                r[0].as_str(),
                (by_name(&runs, r, "end_time_s"), by_name(&runs, r, "delivered")),
            )
        })
        .collect();
    for (key, (end_t, delivered)) in &end {
        let rows: Vec<&Vec<String>> = series.rows.iter().filter(|r| r[0] == *key).collect();
        // 0, 5, ..., 60: the mission expires at 60 s (or ends earlier).
        assert!(
            rows.len() >= 2 && rows.len() <= 13,
            "{key}: {} samples",
            rows.len()
        );
        let last = rows.last().unwrap();
        assert_eq!(by_name(&series, last, "t_s"), *end_t, "{key}");
        assert_eq!(by_name(&series, last, "delivered"), *delivered, "{key}");
        // e1 has no blue pucks: its blue columns count 0.
        if key.starts_with("e1-") {
            assert!(rows.iter().all(|r| by_name(&series, r, "free_blue") == "0"));
        }
        // Each robot's states add up to the whole mission (no robot fails or joins).
        let mut per_robot: HashMap<&str, f64> = HashMap::new();
        for r in states.rows.iter().filter(|r| r[0] == *key) {
            *per_robot.entry(r[1].as_str()).or_default() += r[3].parse::<f64>().unwrap();
        }
        let team: usize = if key.contains("robots.count=1") { 1 } else { 3 };
        assert_eq!(per_robot.len(), team, "{key}");
        let end_t: f64 = end_t.parse().unwrap();
        for (robot, t) in per_robot {
            assert!(
                (t - end_t).abs() < 1e-6,
                "{key} robot {robot}: {t} s in states, mission {end_t} s"
            );
        }
    }
    // An unfinished run has no completion time (an empty cell), a
    // finished one its time.
    let (done, fin) = (
        runs.col("completion_time_s").unwrap(),
        runs.col("finished").unwrap(),
    );
    for r in &runs.rows {
        assert_eq!(r[done].is_empty(), r[fin] == "false", "{r:?}");
        assert!(r[done].is_empty() || r[done].contains('.'), "{r:?}");
    }
    // Floats as floats: every time and distance has a decimal point.
    for c in [
        "end_time_s",
        "total_foraging_time_s",
        "interference_s",
        "distance_m",
    ] {
        let i = runs.col(c).unwrap();
        assert!(runs.rows.iter().all(|r| r[i].contains('.')), "{c}");
    }
    assert!(states.rows.iter().all(|r| r[3].contains('.')));
    let robots = table(&whole.join("robots.csv"));
    assert!(robots.col("time_in_state").is_none(), "the packed column is gone");
    let i = robots.col("foraging_time_s").unwrap();
    assert!(robots.rows.iter().all(|r| r[i].contains('.')));
    assert_eq!(Manifest::read(&whole).unwrap().schema_version, SCHEMA_VERSION);

    // Shards merge into the same bytes.
    let a = tmp.path().join("a");
    let b = tmp.path().join("b");
    exec::execute(&p, &opts(&a, Some(Shard { index: 1, count: 2 }))).unwrap();
    exec::execute(&p, &opts(&b, Some(Shard { index: 2, count: 2 }))).unwrap();
    let m = tmp.path().join("m");
    exec::merge(&[a, b], &m).unwrap();
    for f in ["runs.csv", "robots.csv", "robot_states.csv", "series.csv"] {
        assert_eq!(
            std::fs::read_to_string(whole.join(f)).unwrap(),
            std::fs::read_to_string(m.join(f)).unwrap(),
            "{f}"
        );
    }
}

#[test]
fn no_series_is_written_unless_asked_and_old_folders_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let text = SWEEP
        .replace("\"output.every\" = 5.0\n", "")
        .replace("[1, 3]", "[1]");
    let p = parse_sweep(&text, "plain.toml", None).unwrap();
    let out = tmp.path().join("plain");
    exec::execute(&p, &opts(&out, None)).unwrap();
    assert!(!out.join("series.csv").exists());
    assert!(out.join("robot_states.csv").exists());
    // A folder from before format version 2 (no version in its manifest).
    let mut m = Manifest::read(&out).unwrap();
    m.schema_version = 1;
    m.write(&out).unwrap();
    let mut o = opts(&out, None);
    o.resume = true;
    let e = exec::execute(&p, &o).unwrap_err().to_string();
    assert!(
        e.contains(&format!(
            "was written by a forage with output format version 1; this one writes version {SCHEMA_VERSION}"
        )),
        "{e}"
    );
    let e = exec::merge(std::slice::from_ref(&out), &tmp.path().join("m"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("output format version 1"), "{e}");
    let json = std::fs::read_to_string(out.join("manifest.json")).unwrap();
    let without: String = json
        .lines()
        .filter(|l| !l.contains("schema_version"))
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(out.join("manifest.json"), without).unwrap();
    assert_eq!(
        Manifest::read(&out).unwrap().schema_version,
        1,
        "a manifest without a version is version 1"
    );
}
