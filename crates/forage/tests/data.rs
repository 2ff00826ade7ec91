//! The data forage writes for pandas and plotting tools, read back as a
//! user's script would.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn forage(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_forage"))
        .args(args)
        .output()
        .expect("forage runs")
}

fn ok(args: &[&str]) -> String {
    let o = forage(args);
    assert!(
        o.status.success(),
        "forage {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("forage-data-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch folder");
    d
}

/// A CSV file as (header, rows), through the csv crate as pandas would see it.
fn read_csv(p: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let header = r.headers().expect("header").iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|x| x.expect("record").iter().map(String::from).collect())
        .collect();
    (header, rows)
}

fn col(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

#[test]
fn run_series_writes_one_row_per_sample_ending_at_the_report() {
    let d = scratch("series");
    let f = d.join("s.csv");
    let out = ok(&["run", "e1-homogeneous", "--json", "--series", f.to_str().unwrap()]);
    let v: serde_json::Value = serde_json::from_str(&out).expect("JSON report");
    let (h, rows) = read_csv(&f);
    assert_eq!(&h[..2], ["t_s", "delivered"]);
    for c in [
        "delivered_red",
        "free_green",
        "carrying",
        "in_WanderForObject",
        "in_Stop",
        "failed_robots",
        "interference_s",
    ] {
        col(&h, c);
    }
    let samples = v["series"]["samples"]
        .as_array()
        .expect("the report holds the series");
    assert_eq!(rows.len(), samples.len());
    assert_eq!(v["series"]["every_s"], 10.0, "the default interval");
    // t = 0, 10, 20, ... and the end.
    let t: Vec<f64> = rows
        .iter()
        .map(|r| r[0].parse().expect("t_s is a number"))
        .collect();
    for (i, ti) in t[..t.len() - 1].iter().enumerate() {
        assert!((ti - 10.0 * i as f64).abs() < 1e-6, "{t:?}");
    }
    let m = &v["mission"];
    assert_eq!(*t.last().unwrap(), m["end_time_s"].as_f64().unwrap());
    let last = rows.last().unwrap();
    assert_eq!(last[1], m["delivered"].to_string());
    // Floats are written as floats, counts as integers.
    assert!(rows.iter().all(|r| r[0].contains('.')), "t_s as floats");
    assert!(rows.iter().all(|r| r[col(&h, "interference_s")].contains('.')));
    assert!(rows.iter().all(|r| r[1].parse::<u64>().is_ok()));
    // Robots per state add up to the team.
    let states: Vec<usize> = (0..h.len()).filter(|&i| h[i].starts_with("in_")).collect();
    for r in &rows {
        let n: u64 = states.iter().map(|&i| r[i].parse::<u64>().unwrap()).sum();
        assert_eq!(n, 2, "{r:?}");
    }
}

#[test]
fn the_schemas_in_docs_are_the_commands_output() {
    let docs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/schema");
    for which in ["scenario", "sweep", "report"] {
        let printed = ok(&["schema", which]);
        let file = docs.join(format!("{which}.schema.json"));
        let kept = std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        assert!(
            printed == kept,
            "{} is stale: run `forage schema {which} > docs/schema/{which}.schema.json`",
            file.display()
        );
        let v: serde_json::Value = serde_json::from_str(&printed).expect("valid JSON");
        assert_eq!(
            v["$schema"], "https://json-schema.org/draft/2020-12/schema",
            "{which}"
        );
        assert_eq!(v["type"], "object", "{which}");
    }
    let o = forage(&["schema", "replay"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("[possible values: scenario, sweep, report]"));
}

/// The scenario schema describes the file format: every top-level table of
/// every shipped scenario is a property, and unknown fields are refused as
/// forage refuses them.
#[test]
fn the_scenario_schema_knows_every_field_the_shipped_scenarios_use() {
    let v: serde_json::Value = serde_json::from_str(&ok(&["schema", "scenario"])).expect("JSON");
    assert_eq!(v["additionalProperties"], false);
    let defs = &v["$defs"];
    let props = |s: &serde_json::Value| -> Vec<String> {
        s["properties"]
            .as_object()
            .map_or(Vec::new(), |m| m.keys().cloned().collect())
    };
    let top = props(&v);
    for want in [
        "arena",
        "kinds",
        "homes",
        "pucks",
        "robots",
        "allocation",
        "events",
        "scale",
        "output",
    ] {
        assert!(top.contains(&want.to_string()), "{want} not in {top:?}");
    }
    assert_eq!(props(&defs["OutputFile"]), ["every"]);
    assert_eq!(v["properties"]["output"]["$ref"], "#/$defs/OutputFile");
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    for e in std::fs::read_dir(&dir).expect("scenarios/") {
        let p = e.expect("entry").path();
        if p.extension().is_none_or(|x| x != "toml") {
            continue;
        }
        let t: toml::Table = toml::from_str(&std::fs::read_to_string(&p).unwrap()).expect("TOML");
        for k in t.keys() {
            assert!(top.contains(k), "{}: `{k}` is not in the schema", p.display());
        }
        if let Some(toml::Value::Table(r)) = t.get("robots") {
            let fields = props(&defs["RobotsFile"]);
            for k in r.keys() {
                assert!(
                    fields.contains(k),
                    "{}: robots.{k} is not in the schema",
                    p.display()
                );
            }
        }
    }
}
