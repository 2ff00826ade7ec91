//! `forage compare` as a user runs it: a ranking on stdout, a report and
//! plots with `--out`, resumable, and clear errors for bad options.

use std::path::PathBuf;
use std::process::{Command, Output};

fn forage(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_forage"))
        .args(args)
        .output()
        .unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("forage-compare-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn compare_prints_a_ranking_and_keeps_files_with_out() {
    let out = scratch("out");
    let o = forage(&[
        "compare",
        "e1-homogeneous",
        "--strategies",
        "max_priority",
        "--claims",
        "global,none",
        "--team",
        "1..2",
        "--reps",
        "3",
        "-q",
        "--out",
        out.to_str().unwrap(),
    ]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for want in [
        "e1-homogeneous, 1 robot — completion time (s), lower is better",
        "e1-homogeneous, 2 robots",
        "max_priority, claims=global",
        "max_priority, claims=none",
        // One robot runs the same with and without claims: identical
        // times, no test; the 2-robot pair is the family's one test.
        "Holm-corrected over 1 test,",
    ] {
        assert!(text.contains(want), "missing `{want}` in\n{text}");
    }
    // Two rows per block (ranked 1 and 2), each with 3 of 3 finished.
    assert_eq!(text.matches("3/3").count(), 4, "{text}");
    for f in [
        "runs.csv",
        "robots.csv",
        "manifest.json",
        "report.md",
        "compare-e1-homogeneous.svg",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let runs = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    assert_eq!(runs.lines().count(), 1 + 2 * 2 * 3);
    // Rerunning into the same folder needs --resume, and then runs nothing.
    let again = forage(&[
        "compare",
        "e1-homogeneous",
        "--strategies",
        "max_priority",
        "--claims",
        "global,none",
        "--team",
        "1..2",
        "--reps",
        "3",
        "-q",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("--resume"));
    let resumed = forage(&[
        "compare",
        "e1-homogeneous",
        "--strategies",
        "max_priority",
        "--claims",
        "global,none",
        "--team",
        "1..2",
        "--reps",
        "3",
        "--resume",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(resumed.status.success());
    assert_eq!(String::from_utf8_lossy(&resumed.stdout), text);
    let note = String::from_utf8_lossy(&resumed.stderr);
    assert!(note.contains("12 already done, 0 run now"), "{note}");
    // `forage report` regenerates the same report.
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    std::fs::remove_file(out.join("report.md")).unwrap();
    assert!(forage(&["report", out.to_str().unwrap()]).status.success());
    assert_eq!(std::fs::read_to_string(out.join("report.md")).unwrap(), md);
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn bad_compare_options_exit_2_with_a_message() {
    for (args, want) in [
        (
            vec!["compare", "e1-homogeneous", "--strategies", "nope"],
            "unknown strategy `nope`",
        ),
        (
            vec!["compare", "e1-homogeneous", "--team", "5..2"],
            "--team `5..2`",
        ),
        (
            vec!["compare", "e1-homogeneous", "--reps", "0"],
            "--reps must be at least 1",
        ),
        (
            vec!["compare", "nowhere.toml"],
            "`nowhere.toml` is neither a file nor a built-in scenario",
        ),
    ] {
        let o = forage(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains(want), "{args:?}: {e}");
    }
}

#[test]
fn experiment_strategies_quick_prints_rankings_and_writes_the_report() {
    let out = scratch("strategies");
    let o = forage(&[
        "experiment",
        "strategies",
        "--quick",
        "--reps",
        "2",
        "--scale-reps",
        "1",
        "--strategies",
        "max_priority",
        "-q",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    for want in [
        "E1 homogeneous: max_priority (",
        "E5, 3 robots: ",
        "scale-100: max_priority (",
        "interference, max_priority: per-robot rate",
    ] {
        assert!(text.contains(want), "missing `{want}` in\n{text}");
    }
    assert!(out.join("report.md").is_file() && out.join("strategies-gn.svg").is_file());
    let _ = std::fs::remove_dir_all(&out);
}
