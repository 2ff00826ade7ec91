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
    // One engaged_KIND column per kind; at most the team is engaged, and
    // at least every robot carrying a puck.
    let engaged: Vec<usize> = (0..h.len()).filter(|&i| h[i].starts_with("engaged_")).collect();
    assert!(!engaged.is_empty(), "{h:?}");
    for r in &rows {
        let n: u64 = engaged.iter().map(|&i| r[i].parse::<u64>().unwrap()).sum();
        let carrying: u64 = r[col(&h, "carrying")].parse().unwrap();
        assert!(carrying <= n && n <= 2, "{r:?}");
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

/// Robot `robot`'s points (t, x, y) from a trajectory table.
fn path(h: &[String], rows: &[Vec<String>], robot: &str) -> Vec<(f64, f64, f64)> {
    let (t, r, x, y) = (col(h, "t_s"), col(h, "robot"), col(h, "x_m"), col(h, "y_m"));
    rows.iter()
        .filter(|row| row[r] == robot)
        .map(|row| {
            (
                row[t].parse().unwrap(),
                row[x].parse().unwrap(),
                row[y].parse().unwrap(),
            )
        })
        .collect()
}

#[test]
fn view_exports_trajectories_that_agree_with_the_report() {
    let d = scratch("traj");
    let rec = d.join("r.frg");
    let out = ok(&[
        "run",
        "e1-homogeneous",
        "--json",
        "--record",
        rec.to_str().unwrap(),
        "--record-every",
        "10",
    ]);
    let report: serde_json::Value = serde_json::from_str(&out).expect("JSON report");
    let csv = d.join("t.csv");
    ok(&["view", rec.to_str().unwrap(), "--csv", csv.to_str().unwrap()]);
    let (h, rows) = read_csv(&csv);
    assert_eq!(
        h,
        [
            "t_s",
            "robot",
            "x_m",
            "y_m",
            "heading_rad",
            "state",
            "carrying",
            "alive"
        ]
    );
    let states = [
        "Start",
        "WanderForObject",
        "MoveToObject",
        "PickUp",
        "WanderForHome",
        "MoveToHome",
        "PutIn",
        "ReturnHome",
        "Stop",
    ];
    let pucks = report["mission"]["pucks"].as_u64().unwrap();
    for r in &rows {
        let heading: f64 = r[4].parse().unwrap();
        assert!((0.0..std::f64::consts::TAU).contains(&heading), "{r:?}");
        assert!(states.contains(&r[5].as_str()), "{r:?}");
        assert!(r[6].is_empty() || r[6].parse::<u64>().unwrap() < pucks, "{r:?}");
        assert_eq!(r[7], "true");
        assert!(
            r[0].contains('.') && r[2].contains('.'),
            "floats as floats: {r:?}"
        );
    }
    assert!(rows.iter().any(|r| !r[6].is_empty()), "someone carries a puck");
    for robot in report["robots"].as_array().unwrap() {
        let id = robot["id"].to_string();
        let p = path(&h, &rows, &id);
        // A frame every 10 steps of 0.1 s, from 0 to the end.
        assert_eq!(p[0].0, 0.0);
        for w in p.windows(2) {
            assert!(w[1].0 > w[0].0 && w[1].0 - w[0].0 <= 1.0 + 1e-9, "{:?}", w);
        }
        assert_eq!(
            p.last().unwrap().0,
            report["mission"]["end_time_s"].as_f64().unwrap()
        );
        // The sampled path is never longer than the path driven (plus the
        // 1 cm quantum per point).
        let sampled: f64 = p
            .windows(2)
            .map(|w| ((w[1].1 - w[0].1).powi(2) + (w[1].2 - w[0].2).powi(2)).sqrt())
            .sum();
        let driven = robot["distance_m"].as_f64().unwrap();
        assert!(
            sampled <= driven + 0.015 * p.len() as f64,
            "robot {id}: {sampled} > {driven}"
        );
        assert!(sampled > 0.5 * driven, "robot {id}: {sampled} vs {driven}");
    }
    // A replay that is not one is refused as a replay error, not exported.
    let bad = d.join("bad.frg");
    std::fs::write(&bad, b"hello").unwrap();
    let o = forage(&[
        "view",
        bad.to_str().unwrap(),
        "--csv",
        d.join("x.csv").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!d.join("x.csv").exists(), "nothing written");
}

#[cfg(not(feature = "parquet"))]
#[test]
fn parquet_without_the_feature_is_refused_before_anything_runs() {
    let d = scratch("nopq");
    let f = d.join("s.parquet");
    let o = forage(&["run", "e1-homogeneous", "--series", f.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains(&format!(
            "error: --series {}: this forage was built without Parquet support; rebuild it with `--features parquet`",
            f.display()
        )),
        "{e}"
    );
    assert!(o.stdout.is_empty(), "no mission ran");
    assert!(!f.exists());
}

#[cfg(feature = "parquet")]
mod parquet {
    use super::*;
    use forage_lab::engine::table::{parquet_io, Column, Columns};

    fn csv_columns(p: &Path) -> Columns {
        Columns::from_table(&forage_lab::engine::table::read_table(p).unwrap().expect("csv"))
    }

    #[test]
    fn series_and_trajectories_read_back_equal_to_their_csv() {
        let d = scratch("pq");
        let (sc, sp, rec) = (d.join("s.csv"), d.join("s.parquet"), d.join("r.frg"));
        ok(&[
            "run",
            "e1-heterogeneous",
            "--series",
            sc.to_str().unwrap(),
            "--record",
            rec.to_str().unwrap(),
        ]);
        ok(&["run", "e1-heterogeneous", "--series", sp.to_str().unwrap()]);
        let back = parquet_io::read(&sp).expect("reads");
        assert_eq!(back, csv_columns(&sc));
        assert!(
            matches!(back.columns[0], Column::Float(_)),
            "t_s is a float column"
        );
        assert!(
            matches!(back.columns[1], Column::Int(_)),
            "delivered is an integer column"
        );
        let (tc, tp) = (d.join("t.csv"), d.join("t.parquet"));
        ok(&[
            "view",
            rec.to_str().unwrap(),
            "--csv",
            tc.to_str().unwrap(),
            "--parquet",
            tp.to_str().unwrap(),
        ]);
        let back = parquet_io::read(&tp).expect("reads");
        assert_eq!(back, csv_columns(&tc));
        assert!(
            matches!(back.columns[6], Column::OptInt(_)),
            "carrying: null when empty"
        );
        assert!(matches!(back.columns[7], Column::Bool(_)));
    }

    #[test]
    fn a_sweep_writes_parquet_beside_its_csvs() {
        let d = scratch("pqsweep");
        let sweep = d.join("s.toml");
        std::fs::write(
            &sweep,
            "base = \"e1-homogeneous\"\nseeds = 2\n[set]\nmax_time = 30.0\n\"output.every\" = 10.0\n[vary]\nallocation.claims = [\"global\", 5.0]\n",
        )
        .unwrap();
        let out = d.join("out");
        ok(&[
            "sweep",
            sweep.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "-q",
            "--parquet",
        ]);
        for name in ["runs", "robots", "robot_states", "series"] {
            let back = parquet_io::read(&out.join(format!("{name}.parquet"))).expect(name);
            assert_eq!(back, csv_columns(&out.join(format!("{name}.csv"))), "{name}");
            assert!(back.rows() > 0, "{name}");
        }
        let runs = parquet_io::read(&out.join("runs.parquet")).unwrap();
        let at = |n: &str| runs.names.iter().position(|x| x == n).unwrap();
        // max_time = 30: no run finished, so no completion time (null), but
        // the column is still a float column.
        assert_eq!(runs.columns[at("finished")], Column::Bool(vec![false; 4]));
        assert_eq!(
            runs.columns[at("completion_time_s")],
            Column::OptFloat(vec![None; 4])
        );
        assert!(matches!(runs.columns[at("end_time_s")], Column::Float(_)));
        assert!(matches!(runs.columns[at("delivered")], Column::Int(_)));
        // "global" and 5.0 in one column: strings.
        assert!(matches!(runs.columns[at("allocation.claims")], Column::Str(_)));
    }
}

/// The top-level keys of `forage run --json` (sorted), for `extra` args.
fn report_keys(extra: &[&str]) -> Vec<String> {
    let mut args = vec!["run", "e1-homogeneous", "--json", "-q", "--set", "max_time=10"];
    args.extend_from_slice(extra);
    let v: serde_json::Value = serde_json::from_str(&ok(&args)).expect("JSON");
    let mut keys: Vec<String> = v.as_object().expect("an object").keys().cloned().collect();
    keys.sort();
    keys
}

/// docs/data.md's table lists the report's keys as `forage run --json`
/// writes them: `series` only when the scenario sets `output.every`.
#[test]
fn data_md_lists_the_reports_keys() {
    let doc =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/data.md")).unwrap();
    let row = doc
        .lines()
        .find(|l| l.starts_with("| one mission's report |"))
        .expect("data.md has the report's row");
    let listed = row
        .split("JSON on stdout:")
        .nth(1)
        .expect("the row lists the keys");
    let (always, _) = listed
        .split_once(", and `series` when the scenario sets `output.every`")
        .expect("the row says when `series` is there");
    let ticked = |s: &str| -> Vec<String> { s.split('`').skip(1).step_by(2).map(String::from).collect() };
    let mut always = ticked(always);
    always.sort();
    assert_eq!(always, report_keys(&[]), "{row}");
    let mut with_series = always.clone();
    with_series.push("series".into());
    with_series.sort();
    assert_eq!(report_keys(&["--set", "output.every=5"]), with_series);
}
