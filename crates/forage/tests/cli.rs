//! The `forage` binary as a user meets it.

use std::path::PathBuf;
use std::process::{Command, Output};

fn forage(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_forage"))
        .args(args)
        .output()
        .expect("forage runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}
fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn json(args: &[&str]) -> serde_json::Value {
    let o = forage(args);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_slice(&o.stdout).expect("valid JSON on stdout")
}

fn temp_file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("forage-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn default_run_prints_six_robots_delivering_54_pucks() {
    let o = forage(&["run"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("6 robots, 54 pucks, 3 homes"), "{out}");
    let rows = out
        .lines()
        .filter(|l| {
            l.split_whitespace()
                .next()
                .is_some_and(|w| w.parse::<usize>().is_ok())
        })
        .count();
    assert_eq!(rows, 6, "{out}");
    assert!(out.contains("Delivered:            54 / 54"), "{out}");
}

#[test]
fn json_report_has_the_documented_fields_and_adds_up() {
    let v = json(&["run", "e1-homogeneous", "--json"]);
    let m = &v["mission"];
    for k in [
        "completion_time_s",
        "total_foraging_time_s",
        "delivered",
        "pucks",
        "end_reason",
        "wrong_home_deliveries",
    ] {
        assert!(!m[k].is_null(), "mission.{k} missing in {m}");
    }
    assert_eq!(m["pucks"], 20);
    assert_eq!(m["delivered"], 20);
    assert_eq!(m["end_reason"], "all_delivered");
    assert_eq!(m["wrong_home_deliveries"], 0);
    let robots = v["robots"].as_array().unwrap();
    assert_eq!(robots.len(), 2);
    let mut total = 0.0;
    let mut delivered = 0;
    for r in robots {
        for k in [
            "id",
            "foraging_time_s",
            "delivered",
            "distance_m",
            "interference_s",
        ] {
            assert!(!r[k].is_null(), "robots[].{k} missing");
        }
        total += r["foraging_time_s"].as_f64().unwrap();
        delivered += r["delivered"].as_u64().unwrap();
    }
    assert!((total - m["total_foraging_time_s"].as_f64().unwrap()).abs() < 1e-6);
    assert_eq!(delivered, 20);
}

#[test]
fn same_seed_same_json_different_seed_differs() {
    let a = stdout(&forage(&["run", "e3-homogeneous", "--json", "--seed", "7"]));
    let b = stdout(&forage(&["run", "e3-homogeneous", "--json", "--seed", "7"]));
    let c = stdout(&forage(&["run", "e3-homogeneous", "--json", "--seed", "8"]));
    assert!(!a.is_empty());
    assert_eq!(a, b);
    assert_ne!(a, c);
}

#[test]
fn list_show_and_validate_agree() {
    let list = stdout(&forage(&["list"]));
    assert!(
        list.contains("e4-homogeneous") && list.contains("(default)"),
        "{list}"
    );
    let shown = forage(&["show", "e2-heterogeneous"]);
    assert!(shown.status.success());
    let p = temp_file("copy.toml", &stdout(&shown));
    let v = forage(&["validate", p.to_str().unwrap()]);
    assert!(v.status.success(), "{}", stderr(&v));
    assert!(
        stdout(&v).contains("ok (3 robots, 27 pucks, 1 homes"),
        "{}",
        stdout(&v)
    );
}

#[test]
fn unknown_builtin_names_the_valid_ones() {
    let o = forage(&["show", "e9"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("no built-in scenario named `e9`"),
        "{}",
        stderr(&o)
    );
    assert!(stderr(&o).contains("e4-homogeneous"));
    let o = forage(&["run", "no/such/file.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!stderr(&o).is_empty());
}

#[test]
fn a_broken_copy_gets_a_precise_error_and_no_output() {
    let text = stdout(&forage(&["show", "e1-homogeneous"]));
    // Break the robot radius in a copy, as a user editing the file might.
    let broken: String = text
        .lines()
        .flat_map(|l| {
            if l.trim() == "[robots]" {
                vec![l.to_string(), "radius = -0.7".to_string()]
            } else {
                vec![l.to_string()]
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert!(
        broken.contains("radius = -0.7"),
        "the shipped file has a [robots] table"
    );
    let p = temp_file("broken.toml", &broken);
    let line = broken
        .lines()
        .position(|l| l.trim_start() == "radius = -0.7")
        .unwrap()
        + 1;
    for args in [
        vec!["validate", p.to_str().unwrap()],
        vec!["run", p.to_str().unwrap()],
    ] {
        let o = forage(&args);
        assert_eq!(o.status.code(), Some(2));
        assert!(o.stdout.is_empty(), "nothing written half-way");
        let err = stderr(&o);
        assert!(err.contains(&format!("broken.toml:{line}:")), "{err}");
        assert!(err.contains("robots.radius"), "{err}");
        assert!(err.contains("greater than 0"), "{err}");
    }
}

#[test]
fn fsa_prints_dot_for_each_group() {
    let hom = stdout(&forage(&["fsa", "e4-homogeneous"]));
    assert_eq!(hom.matches("digraph").count(), 1);
    assert!(
        hom.contains("\"WanderForObject\" -> \"MoveToObject\" [label=\"DetectObject\"]"),
        "{hom}"
    );
    let het = stdout(&forage(&["fsa", "e4-heterogeneous"]));
    assert_eq!(het.matches("digraph").count(), 3, "{het}");
    for k in ["red", "green", "blue"] {
        assert!(het.contains(&format!("DetectObject({k})")), "{het}");
    }
}

#[test]
fn bench_reports_throughput_per_case_and_thread_count() {
    let v = json(&[
        "bench",
        "--cases",
        "e1-homogeneous,e4-heterogeneous",
        "--steps",
        "50",
        "--threads",
        "1,2",
        "--json",
    ]);
    let rows = v.as_array().expect("an array of rows");
    assert_eq!(rows.len(), 4, "{v}");
    for (row, (case, robots, threads)) in rows.iter().zip([
        ("e1-homogeneous", 2, 1),
        ("e1-homogeneous", 2, 2),
        ("e4-heterogeneous", 6, 1),
        ("e4-heterogeneous", 6, 2),
    ]) {
        assert_eq!(row["scenario"], case);
        assert_eq!(row["robots"], robots);
        assert_eq!(row["threads"], threads);
        assert_eq!(row["steps"], 50);
        let rate = row["robot_steps_per_s"].as_f64().unwrap();
        let ns = row["ns_per_robot_step"].as_f64().unwrap();
        // The two figures are one measurement: rate x ns = 1e9.
        assert!(rate > 0.0 && (rate * ns / 1e9 - 1.0).abs() < 1e-6, "{row}");
        assert!(row["peak_rss_kib"].as_u64().unwrap_or(1) > 0);
    }
    let bad = forage(&["bench", "--cases", "nope", "--steps", "1"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(
        stderr(&bad).contains("no built-in scenario of that name"),
        "{}",
        stderr(&bad)
    );
}
