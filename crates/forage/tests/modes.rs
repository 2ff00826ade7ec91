//! Continuous missions and MissionLab overlays from the command line.

use std::process::{Command, Output};

fn forage(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_forage"))
        .args(args)
        .output()
        .expect("forage runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn a_continuous_mission_reports_throughput_in_the_summary_and_the_json() {
    let o = forage(&["run", "argos-foraging", "--json"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let m = &j["mission"];
    assert_eq!(m["mission"], "continuous");
    assert_eq!(m["end_reason"], "max_time");
    let delivered = m["delivered"].as_u64().unwrap();
    assert!(delivered > 0);
    assert_eq!(m["respawned"].as_u64(), Some(delivered));
    let per_min = m["throughput_per_min"].as_f64().unwrap();
    let end = m["end_time_s"].as_f64().unwrap();
    assert!((per_min - delivered as f64 * 60.0 / end).abs() < 1e-9);
    assert_eq!(m["throughput_by_kind"][0]["kind"], "food");
    assert_eq!(m["throughput_by_kind"][0]["delivered"].as_u64(), Some(delivered));

    let o = forage(&["run", "argos-foraging", "--summary"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    assert!(
        out.contains("(seed 1, continuous): 20 robots, 15 pucks in play, 1 homes"),
        "{out}"
    );
    let line = out
        .lines()
        .find(|l| l.starts_with("Throughput:"))
        .unwrap_or_else(|| panic!("{out}"));
    assert!(
        line.contains(&format!("{per_min:.2} deliveries/min (food {per_min:.2})")),
        "{line}"
    );
    assert!(
        out.contains(&format!(
            "Delivered:            {delivered} ({delivered} respawned, 15 in play at the end"
        )),
        "{out}"
    );
    assert!(!out.contains("Completion time"), "{out}");
}
