//! `forage sweep` / `merge` / `experiment` / `report` end to end, as a user
//! runs them: a sweep killed mid-run and resumed, shards merged, and the
//! thesis report on a shrunken configuration.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn forage() -> Command {
    Command::new(env!("CARGO_BIN_EXE_forage"))
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("forage-exp-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn ok(c: &mut Command) -> String {
    let o = c.output().unwrap();
    assert!(
        o.status.success(),
        "{:?}: {}",
        c,
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn lines(p: &Path) -> usize {
    std::fs::read_to_string(p).map_or(0, |s| s.lines().count())
}

const SWEEP: &str = r#"
name = "resume-test"
base = "e1-homogeneous"
seeds = 60
[set]
max_time = 400.0
[vary]
robots.count = [1, 2]
"#;

#[test]
fn a_killed_sweep_resumes_to_exactly_one_row_per_key_and_the_same_numbers() {
    let d = scratch("resume");
    let sweep = d.join("s.toml");
    std::fs::write(&sweep, SWEEP).unwrap();
    let whole = d.join("whole");
    ok(forage()
        .args(["sweep", "-q", "--threads", "2", "--out"])
        .arg(&whole)
        .arg(&sweep));
    assert_eq!(lines(&whole.join("runs.csv")), 121);

    let part = d.join("part");
    let mut child = forage()
        .args(["sweep", "-q", "--threads", "1", "--out"])
        .arg(&part)
        .arg(&sweep)
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Kill it once some runs are in, while it is still running.
    let start = Instant::now();
    while lines(&part.join("runs.csv")) < 6 && start.elapsed() < Duration::from_secs(120) {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    let killed = child.id();
    let _ = child.kill();
    let _ = child.wait();
    let got = lines(&part.join("runs.csv"));
    assert!(got >= 1, "the sweep wrote nothing before it was killed");
    assert!(got < 121, "the sweep finished before it could be killed");
    // Without --resume the folder is refused.
    let o = forage()
        .args(["sweep", "-q", "--out"])
        .arg(&part)
        .arg(&sweep)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--resume"), "{err}");
    // The killed sweep's lock file was left behind: taken over, and said.
    assert!(
        err.contains(&format!("took over the lock left by pid {killed}: ")),
        "{err}"
    );
    ok(forage()
        .args(["sweep", "-q", "--resume", "--out"])
        .arg(&part)
        .arg(&sweep));
    for f in ["runs.csv", "robots.csv"] {
        assert_eq!(
            std::fs::read_to_string(whole.join(f)).unwrap(),
            std::fs::read_to_string(part.join(f)).unwrap(),
            "{f} differs after kill and resume (killed with {got} lines)"
        );
    }
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(part.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(m["complete"], true);
    assert_eq!(m["runs_done"], 120);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn shards_merge_and_report_regenerates() {
    let d = scratch("shards");
    let sweep = d.join("s.toml");
    std::fs::write(&sweep, SWEEP.replace("seeds = 60", "seeds = 3")).unwrap();
    let mut dirs = Vec::new();
    for k in 1..=3 {
        let out = d.join(format!("shard-{k}"));
        ok(forage()
            .args(["sweep", "-q", "--shard", &format!("{k}/3"), "--out"])
            .arg(&out)
            .arg(&sweep));
        dirs.push(out);
    }
    let merged = d.join("merged");
    ok(forage().arg("merge").args(&dirs).arg("--out").arg(&merged));
    assert_eq!(lines(&merged.join("runs.csv")), 7);
    let o = forage()
        .arg("merge")
        .args(&dirs[..2])
        .arg("--out")
        .arg(d.join("m2"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing"));
    ok(forage().arg("report").arg(&merged));
    let md = std::fs::read_to_string(merged.join("report.md")).unwrap();
    assert!(
        md.contains("| robots.count |") && md.contains("completion.svg"),
        "{md}"
    );
    // A bad sweep file: file:line:column: field.
    std::fs::write(&sweep, "base = \"e1-homogeneous\"\nsedes = 3\n").unwrap();
    let o = forage().args(["sweep"]).arg(&sweep).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("s.toml:2:1: sedes: unknown field"));
    let _ = std::fs::remove_dir_all(&d);
}

fn png_size(p: &Path) -> (u32, u32) {
    let b = std::fs::read(p).unwrap();
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "{}", p.display());
    assert_eq!(&b[12..16], b"IHDR");
    let w = u32::from_be_bytes(b[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(b[20..24].try_into().unwrap());
    (w, h)
}

#[test]
fn thesis_dry_run_prints_the_plan_and_warns_of_too_few_seeds() {
    let stdout = ok(forage().args(["experiment", "thesis", "--dry-run"]));
    for s in [
        "analysis plan thesis v",
        "cells (17):",
        "layout=uniform, sensing=15, stop=local, claims=none, motion=missionlab",
        "E5 at team sizes [1, 2, 3, 4, 5, 6, 7, 8, 10, 12, 16, 24, 32, 48, 64]",
        "estimated time: about",
    ] {
        assert!(stdout.contains(s), "dry run lacks {s}:\n{stdout}");
    }
    assert!(!stdout.contains("warning"), "{stdout}");
    let stdout = ok(forage().args(["experiment", "thesis", "--dry-run", "--reps", "4"]));
    assert!(
        stdout.contains("warning: 4 seeds per set cannot resolve any verdict: the smallest exact p on 4 pairs is 2/2^4 = 0.125"),
        "{stdout}"
    );
}

#[test]
fn thesis_quick_writes_every_file_and_valid_plots() {
    let d = scratch("thesis");
    let out = d.join("t");
    let stdout = ok(forage()
        .args(["experiment", "thesis", "--reps", "2", "--quick", "-q", "--out"])
        .arg(&out));
    assert!(stdout.contains("E1:") && stdout.contains("E5:"), "{stdout}");
    for f in [
        "runs.csv",
        "robots.csv",
        "manifest.json",
        "report.md",
        "e5-fit-points.csv",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let manifest = std::fs::read_to_string(out.join("manifest.json")).unwrap();
    assert!(manifest.contains("\"analysis_plan\": \"thesis v"), "{manifest}");
    // (4 experiments x 2 teams + 3 E5 sizes) x 2 cells, two sets of 2 seeds.
    assert_eq!(lines(&out.join("runs.csv")), 1 + 88);
    // Common random numbers: one seed per experiment and replicate, whatever
    // the team, factor cell or team size.
    let runs = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    let head: Vec<&str> = runs.lines().next().unwrap().split(',').collect();
    // Only the key (first) may hold commas: read the other fields from the right.
    let rows = runs.lines().skip(1).map(|l| {
        let f: Vec<&str> = l.split(',').collect();
        let mut r = vec![""];
        r.extend_from_slice(&f[f.len() - (head.len() - 1)..]);
        r
    });
    let col = |n: &str| head.iter().position(|h| *h == n).unwrap();
    let (ce, cr, cs, ct) = (col("experiment"), col("rep"), col("seed"), col("team"));
    let mut seeds = std::collections::BTreeMap::new();
    let mut teams = std::collections::BTreeSet::new();
    for r in rows {
        teams.insert((r[ce].to_string(), r[ct].to_string()));
        let prev = seeds.insert((r[ce].to_string(), r[cr].to_string()), r[cs].to_string());
        assert!(prev.is_none_or(|p| p == r[cs]), "{r:?}");
    }
    assert_eq!(seeds.len(), 5 * 4);
    assert_eq!(teams.len(), 4 * 2 + 1);
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    for s in [
        "## Summary",
        "## E1",
        "## E4",
        "## E5",
        "Wilcoxon",
        "Holm",
        "over the unstated factors",
        "On Total, ",
        "N_opt",
        "## Stability",
        "### E5 over the unstated factors",
        "Verdicts that differ between sets",
        "seeds 1-2 against 3-4",
        "Analysis plan: `crates/forage-lab/src/studies/thesis/plan.toml` (thesis v",
        "The runs' manifest records the same plan.",
        "## Which cell is the reproduction: fidelity",
        "**(headline)**",
        "**Too few seeds.** 2 seeds per set cannot resolve any verdict",
        "motion=missionlab",
        "the dissertation does not state its robots' speed",
        "## Time scale",
        "bootstrap",
        "129.34",
        "174.42",
    ] {
        assert!(md.contains(s), "report lacks {s}");
    }
    for stem in [
        "e1-bars",
        "e2-bars",
        "e3-bars",
        "e4-bars",
        "e5-team-size",
        "e5-interference",
        "e5-total",
    ] {
        // The data area is 900 x 540; the legend widens it, wrapped
        // category labels heighten it. SVG and PNG have one size.
        let (w, h) = png_size(&out.join(format!("{stem}.png")));
        assert!(w >= 900 && h >= 540, "{stem}: {w} x {h}");
        let svg = std::fs::read_to_string(out.join(format!("{stem}.svg"))).unwrap();
        assert!(
            svg.contains("<svg")
                && svg.contains(&format!("width=\"{w}\""))
                && svg.contains(&format!("height=\"{h}\"")),
            "{stem}"
        );
        assert!(svg.trim_end().ends_with("</svg>"), "{stem}");
        assert!(svg.contains("<text"), "{stem} has no text");
    }
    // `report` regenerates the same report from the folder alone.
    std::fs::remove_file(out.join("report.md")).unwrap();
    std::fs::remove_file(out.join("e5-team-size.png")).unwrap();
    ok(forage().arg("report").arg(&out));
    assert_eq!(std::fs::read_to_string(out.join("report.md")).unwrap(), md);
    assert!(out.join("e5-team-size.png").is_file());
    let _ = std::fs::remove_dir_all(&d);
}

/// `forage experiment lerman` on its tiny configuration: every file, a
/// verdict per claim and world on stdout and in the report, one series
/// row per sample of every run (2 worlds x 2 h x 3 replicates x 121
/// samples), a rates row per run, and `report` regenerating the same
/// verdicts from the folder.
#[test]
fn lerman_quick_gives_four_verdicts_per_world_from_the_series() {
    let d = scratch("lerman");
    let out = d.join("lerman");
    let stdout = ok(forage()
        .args(["experiment", "lerman", "--quick", "-q", "--out"])
        .arg(&out));
    let claims = [
        "the fraction of robots on red agrees with the model's n*(mu, h) at every h: ",
        "the gap between that fraction and the fraction of red pucks shrinks as h grows: ",
        "fluctuations of that fraction fall as h grows: ",
        "after a step change, adaptation takes longer as h grows: ",
    ];
    for world in ["well-mixed", "homes"] {
        for c in claims {
            let c = format!("{world}: {c}");
            let line = stdout
                .lines()
                .find(|l| l.starts_with(&c))
                .unwrap_or_else(|| panic!("{c} in {stdout}"));
            let v = &line[c.len()..];
            assert!(
                ["supported", "contradicted", "not resolved"]
                    .iter()
                    .any(|x| v.starts_with(x)),
                "{line}"
            );
        }
    }
    for f in [
        "report.md",
        "series.csv",
        "rates.csv",
        "runs.csv",
        "robots.csv",
        "manifest.json",
        "lerman-options.json",
        "lerman-simulation.svg",
        "lerman-model.png",
        "lerman-simulation-well-mixed.svg",
        "lerman-model-well-mixed.png",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    assert_eq!(lines(&out.join("series.csv")), 1 + 2 * 2 * 3 * 121);
    assert_eq!(lines(&out.join("rates.csv")), 1 + 2 * 2 * 3);
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains("## The well-mixed world")
            && report.contains("## Verdicts")
            && report.contains("λ_p ="),
        "{report}"
    );
    let before = report.clone();
    std::fs::remove_file(out.join("report.md")).unwrap();
    ok(forage().args(["report", "-q"]).arg(&out));
    let again = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert_eq!(again, before);
    // A second run into the same folder is refused, not mixed in.
    let o = forage()
        .args(["experiment", "lerman", "--quick", "-q", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("already holds results"));
}

/// One writer per results folder: while another process holds a folder's
/// lock, sweep, merge and report are refused at once with the folder and
/// the holder's pid, and nothing is written; once it is released they run.
#[test]
fn a_second_writer_of_a_results_folder_is_refused() {
    let d = scratch("lock");
    let sweep = d.join("s.toml");
    std::fs::write(
        &sweep,
        "name = \"lock-test\"\nbase = \"e1-homogeneous\"\nseeds = 2\n[set]\nmax_time = 30.0\n",
    )
    .unwrap();
    let out = d.join("out");
    // This test process is the other writer (the lock is the same
    // operating-system lock whichever process holds it).
    let held = forage_lab::engine::lock::FolderLock::take(&out).unwrap();
    let refused = |c: &mut Command| {
        let o = c.output().unwrap();
        assert_eq!(o.status.code(), Some(1), "{c:?}");
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        assert!(
            err.contains(&format!(
                "{} is being written by another forage process (pid {}: ",
                out.display(),
                std::process::id()
            )),
            "{c:?}: {err}"
        );
    };
    refused(forage().args(["sweep", "-q", "--out"]).arg(&out).arg(&sweep));
    refused(
        forage()
            .args(["sweep", "-q", "--resume", "--out"])
            .arg(&out)
            .arg(&sweep),
    );
    refused(forage().args(["report"]).arg(&out));
    refused(
        forage()
            .args(["merge", "--out"])
            .arg(&out)
            .arg(d.join("elsewhere")),
    );
    let entries: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(entries, [".forage.lock"], "nothing written while refused");
    drop(held);
    ok(forage().args(["sweep", "-q", "--out"]).arg(&out).arg(&sweep));
    assert_eq!(lines(&out.join("runs.csv")), 3);
    assert!(!out.join(".forage.lock").exists(), "released at the end");
    let _ = std::fs::remove_dir_all(&d);
}
