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
        "finished",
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
        stdout(&v).contains("ok (3 robots, 27 pucks, 1 home, 0 events)"),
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
fn fsa_prints_one_graph_with_a_cluster_per_group() {
    let hom = stdout(&forage(&["fsa", "e4-homogeneous"]));
    assert_eq!(hom.matches("digraph").count(), 1);
    assert_eq!(hom.matches("subgraph \"cluster_").count(), 1, "{hom}");
    assert!(
        hom.contains("\"robots/WanderForObject\" -> \"robots/MoveToObject\" [label=\"DetectObject\"]"),
        "{hom}"
    );
    let het = stdout(&forage(&["fsa", "e4-heterogeneous"]));
    assert_eq!(het.matches("digraph").count(), 1, "{het}");
    assert_eq!(het.matches("subgraph \"cluster_").count(), 3, "{het}");
    for k in ["red", "green", "blue"] {
        assert!(het.contains(&format!("DetectObject({k})")), "{het}");
        assert!(het.contains(&format!("\"{k}/WanderForObject\"")), "{het}");
    }
    assert_one_graph(&het);
    // Graphviz reads it as one graph and draws one SVG document.
    match Command::new("dot")
        .arg("-Tsvg")
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
    {
        Ok(mut child) => {
            use std::io::Write;
            child.stdin.take().unwrap().write_all(het.as_bytes()).unwrap();
            let o = child.wait_with_output().unwrap();
            assert!(o.status.success(), "dot rejects the graph: {}", stderr(&o));
            let svg = stdout(&o);
            assert_eq!(svg.matches("<svg").count(), 1, "{svg}");
            assert_eq!(svg.matches("class=\"cluster\"").count(), 3, "{svg}");
        }
        Err(_) if std::env::var_os("CI").is_some() => {
            panic!("graphviz `dot` is not installed (.ci/run installs it)")
        }
        Err(_) => eprintln!("skipped the graphviz check: `dot` is not installed"),
    }
    // --group picks one group; an unknown one names the valid ones.
    let blue = stdout(&forage(&["fsa", "e4-heterogeneous", "--group", "blue"]));
    assert_eq!(blue.matches("subgraph \"cluster_").count(), 1, "{blue}");
    assert!(
        blue.contains("DetectObject(blue)") && !blue.contains("DetectObject(red)"),
        "{blue}"
    );
    assert_one_graph(&blue);
    let o = forage(&["fsa", "e4-heterogeneous", "--group", "purple"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(o.stdout.is_empty());
    assert!(stderr(&o).contains("groups: red, green, blue"), "{}", stderr(&o));
}

/// One top-level `digraph { ... }`: braces balance (outside quoted strings)
/// and close exactly once at depth 0, at the end of the text.
fn assert_one_graph(dot: &str) {
    let (mut depth, mut closes_at_top, mut in_str, mut esc) = (0i32, 0, false, false);
    for c in dot.chars() {
        if in_str {
            match (esc, c) {
                (true, _) => esc = false,
                (false, '\\') => esc = true,
                (false, '"') => in_str = false,
                _ => {}
            }
            continue;
        }
        match c {
            '"' => in_str = true,
            '{' => depth += 1,
            '}' => {
                depth -= 1;
                assert!(depth >= 0, "unbalanced braces in\n{dot}");
                if depth == 0 {
                    closes_at_top += 1;
                }
            }
            _ => {}
        }
    }
    assert_eq!((depth, closes_at_top), (0, 1), "not exactly one graph:\n{dot}");
    assert!(dot.trim_end().ends_with('}'), "{dot}");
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
    assert!(rows.iter().all(|r| r["strategy"] == "max_priority"), "{v}");
    // A strategy column: one row per case x strategy x threads.
    let v = json(&[
        "bench",
        "--cases",
        "e4-homogeneous",
        "--strategies",
        "random,optimal",
        "--steps",
        "20",
        "--threads",
        "1",
        "--json",
    ]);
    let strategies: Vec<&str> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["strategy"].as_str().unwrap())
        .collect();
    assert_eq!(strategies, ["random", "optimal"], "{v}");
    // --set reaches every case; Bertsekas's auction gets its own label.
    let v = json(&[
        "bench",
        "--cases",
        "e4-homogeneous",
        "--strategies",
        "auction,max_priority",
        "--set",
        "allocation.auction.method=\"bertsekas\"",
        "--steps",
        "20",
        "--threads",
        "1",
        "--json",
    ]);
    let strategies: Vec<&str> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["strategy"].as_str().unwrap())
        .collect();
    assert_eq!(strategies, ["auction-bertsekas", "max_priority"], "{v}");
    let bad = forage(&[
        "bench",
        "--cases",
        "e4-homogeneous",
        "--set",
        "allocation.auction.method=\"best\"",
    ]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(
        stderr(&bad).contains("--set allocation.auction.method=\"best\": ")
            && stderr(&bad).contains("unknown value `best`; expected one of `greedy`, `bertsekas`"),
        "{}",
        stderr(&bad)
    );
    let bad = forage(&["bench", "--strategies", "fastest", "--steps", "1"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(
        stderr(&bad)
            .contains("--strategies: unknown strategy `fastest`; expected one of max_priority, random"),
        "{}",
        stderr(&bad)
    );
    // --concurrent: one row per copy, all marked with how many ran at once.
    let v = json(&[
        "bench",
        "--cases",
        "e4-homogeneous",
        "--threads",
        "1",
        "--concurrent",
        "2",
        "--steps",
        "20",
        "--json",
    ]);
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 2, "{v}");
    assert!(
        rows.iter().all(|r| r["concurrent"] == 2 && r["steps"] == 20),
        "{v}"
    );
    let bad = forage(&["bench", "--concurrent", "0", "--steps", "1"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(
        stderr(&bad).contains("--concurrent: must be 1 to 64 copies at once, not 0"),
        "{}",
        stderr(&bad)
    );
    let bad = forage(&["bench", "--cases", "nope", "--steps", "1"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(
        stderr(&bad).contains("no built-in scenario of that name"),
        "{}",
        stderr(&bad)
    );
}

#[test]
fn set_overrides_fields_like_a_sweep() {
    let v = json(&[
        "run",
        "e1-homogeneous",
        "--json",
        "--set",
        "robots.count=3",
        "--set",
        "max_time=900",
    ]);
    assert_eq!(v["robots"].as_array().unwrap().len(), 3);
    // The same change made by editing a copy of the file gives the same bytes.
    let text = stdout(&forage(&["show", "e1-homogeneous"]));
    let edited = text.replacen("count = 2", "count = 3", 1);
    assert_ne!(edited, text, "the shipped file sets robots.count = 2");
    let p = temp_file("three.toml", &edited);
    let a = stdout(&forage(&[
        "run",
        p.to_str().unwrap(),
        "--json",
        "--set",
        "max_time=900",
    ]));
    let b = stdout(&forage(&[
        "run",
        "e1-homogeneous",
        "--json",
        "--set",
        "robots.count=3",
        "--set",
        "max_time=900",
    ]));
    // Only the scenario's name may differ (file stem vs built-in name).
    let strip = |s: &str| {
        s.lines()
            .filter(|l| !l.contains("\"scenario\""))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(strip(&a), strip(&b));
    // A bare word is a string; the value is checked like the file's own.
    let o = forage(&[
        "run",
        "e1-homogeneous",
        "--summary",
        "--set",
        "allocation.claims=none",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for (set, want) in [
        ("robots.count=0", "--set robots.count=0: e1-homogeneous.toml:"),
        ("robots.count=0", "robots.count: must be at least 1, got 0"),
        ("robots.cont=3", "unknown field `cont`"),
        ("pucks[9].count=3", "no [9]"),
        ("robots.count", "expected FIELD=VALUE"),
        ("a b=3", "is not a field path"),
        ("max_time=[1,", "is not a TOML value"),
        // Valid as a value, refused when the world is built: still located
        // at the field the --set wrote, and naming the --set.
        (
            "allocation.strategy=python",
            "--set allocation.strategy=python: e1-homogeneous.toml:",
        ),
    ] {
        let o = forage(&["run", "e1-homogeneous", "--set", set]);
        assert_eq!(o.status.code(), Some(2), "{set}");
        assert!(o.stdout.is_empty(), "{set}: nothing written");
        assert!(stderr(&o).contains(want), "{set}: {}", stderr(&o));
    }
    let o = forage(&["run", "e1-homogeneous", "--set", "allocation.strategy=python"]);
    let e = stderr(&o);
    assert!(
        !e.contains("e1-homogeneous.toml:1:1:"),
        "located at the field, not 1:1: {e}"
    );
    assert!(e.contains("allocation.strategy"), "{e}");
}

#[test]
fn summary_prints_the_mission_lines_of_the_full_table() {
    let full = stdout(&forage(&["run", "e2-heterogeneous"]));
    let summary = stdout(&forage(&["run", "e2-heterogeneous", "--summary"]));
    let kept: Vec<&str> = full
        .lines()
        .filter(|l| {
            let first = l.split_whitespace().next().unwrap_or("");
            let total_row = first == "Total" && !l.starts_with("Total foraging time:");
            !(first == "Robot" || total_row || first.parse::<usize>().is_ok())
        })
        .collect();
    let mut collapsed: Vec<&str> = Vec::new();
    for l in kept {
        if !(l.is_empty() && collapsed.last().is_some_and(|p| p.is_empty())) {
            collapsed.push(l);
        }
    }
    assert_eq!(summary.lines().collect::<Vec<_>>(), collapsed, "{summary}");
    assert!(summary.contains("Completion time:") && summary.contains("Delivered:"));
    let o = forage(&["run", "--summary", "--json"]);
    assert_eq!(o.status.code(), Some(2), "--summary and --json conflict");
}

#[test]
fn a_censored_run_prints_no_completion_time() {
    // 50 s is far too short for 54 pucks: the mission expires, and the
    // summary must not call its last delivery a completion time.
    let o = forage(&["run", "--summary", "--set", "max_time=50"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let report = json(&["run", "--json", "--set", "max_time=50"]);
    let delivered = report["mission"]["delivered"].as_u64().expect("delivered");
    assert!(delivered < 54, "{out}");
    // The JSON says so, and has no completion time to average by mistake.
    assert_eq!(report["mission"]["finished"], false, "{report}");
    assert!(report["mission"]["completion_time_s"].is_null(), "{report}");
    assert_eq!(report["mission"]["end_time_s"], 50.0);
    let done = json(&["run", "--json"]);
    assert_eq!(done["mission"]["finished"], true);
    assert!(done["mission"]["completion_time_s"]
        .as_f64()
        .is_some_and(|c| c > 50.0));
    assert!(
        out.contains(&format!(
            "Completion time:      not reached ({delivered} of 54 delivered; censored at 50.0 s)"
        )),
        "{out}"
    );
    assert!(
        out.contains("mission expired (max_time = 50 s) at t = 50.0 s"),
        "{out}"
    );
    assert!(!out.contains("(last delivery)"), "{out}");
}

#[test]
fn quiet_silences_notes_on_every_command() {
    let d = std::env::temp_dir().join(format!("forage-cli-q-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let rec = d.join("q.frg");
    let loud = forage(&[
        "run",
        "e1-homogeneous",
        "--summary",
        "--record",
        rec.to_str().unwrap(),
    ]);
    assert!(stderr(&loud).contains("wrote replay"), "{}", stderr(&loud));
    let quiet = forage(&[
        "run",
        "e1-homogeneous",
        "--summary",
        "-q",
        "--record",
        rec.to_str().unwrap(),
    ]);
    assert!(quiet.status.success());
    assert_eq!(stderr(&quiet), "", "-q: nothing on stderr");
    assert_eq!(stdout(&quiet), stdout(&loud), "-q leaves stdout alone");
    // Errors still show.
    let o = forage(&["-q", "show", "e9"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no built-in scenario named"));
    // Accepted by every subcommand, before or after its name.
    let help = stdout(&forage(&["--help"]));
    let subcommands: Vec<String> = help
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .filter(|c| c != "help")
        .collect();
    assert!(subcommands.len() >= 14, "{help}");
    for c in &subcommands {
        let o = forage(&[c, "-q", "--help"]);
        assert!(o.status.success(), "{c} -q: {}", stderr(&o));
        assert!(stdout(&o).contains("-q, --quiet"), "{c}: {}", stdout(&o));
    }
}

/// Spawns forage with its stdout a pipe whose reader is closed at once, as
/// `forage ... | head -1` does once head has its line.
fn with_closed_stdout(args: &[&str]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_forage"))
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("forage runs");
    drop(child.stdout.take());
    child.wait_with_output().expect("forage ends")
}

#[test]
fn a_closed_stdout_ends_every_command_quietly() {
    let d = std::env::temp_dir().join(format!("forage-cli-pipe-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let rec = d.join("p.frg");
    assert!(
        forage(&["run", "e1-homogeneous", "-q", "--record", rec.to_str().unwrap()])
            .status
            .success()
    );
    let sweep = d.join("s.toml");
    std::fs::write(&sweep, "name = \"p\"\nbase = [\"e1-homogeneous\"]\nseeds = 3\n").unwrap();
    let rec_s = rec.to_str().unwrap();
    let sweep_s = sweep.to_str().unwrap();
    let cases: Vec<Vec<&str>> = vec![
        vec!["list"],
        vec!["show", "e4-homogeneous"],
        vec!["run", "e1-homogeneous"],
        vec!["run", "e1-homogeneous", "--json"],
        vec!["run", "e1-homogeneous", "--summary"],
        vec!["validate", "e1-homogeneous", "e2-homogeneous"],
        vec!["fsa", "e4-heterogeneous"],
        vec!["view", rec_s],
        vec!["sweep", sweep_s, "--dry-run"],
        vec!["completions", "zsh"],
        vec!["--help"],
        vec!["run", "--help"],
    ];
    for args in cases {
        let o = with_closed_stdout(&args);
        let err = stderr(&o);
        assert!(
            !err.contains("panicked") && !err.contains("Broken pipe"),
            "{args:?}: {err}"
        );
        assert_eq!(o.status.code(), Some(0), "{args:?}: {err}");
    }
    // A closed stdout stops the printing, not the files a command writes.
    let page = d.join("p.html");
    let o = with_closed_stdout(&["view", rec_s, "--html", page.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        std::fs::metadata(&page).is_ok_and(|m| m.len() > 1000),
        "view --html wrote its page"
    );
    // A failing command keeps its own status and message.
    let o = with_closed_stdout(&["show", "e9"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no built-in scenario named"));
}

/// Runs forage with its stdout closed before it starts (`forage ... >&-`).
#[cfg(target_os = "linux")]
fn with_stdout_closed_from_the_start(args: &[&str]) -> Output {
    Command::new("sh")
        .arg("-c")
        .arg("exec \"$0\" \"$@\" >&-")
        .arg(env!("CARGO_BIN_EXE_forage"))
        .args(args)
        .output()
        .expect("sh runs")
}

#[cfg(target_os = "linux")]
#[test]
fn a_stdout_closed_from_the_start_is_a_failure_not_lost_output() {
    // The product would be lost without a word: exit 1 and say why.
    for args in [vec!["list"], vec!["run", "e1-homogeneous", "--summary"]] {
        let o = with_stdout_closed_from_the_start(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.contains("error: cannot write to stdout: it was closed when forage started"),
            "{args:?}: {err}"
        );
    }
    // Sent to /dev/null on purpose, write-only or read-write (Python's
    // subprocess.DEVNULL): that is the user's choice, exit 0.
    for redirect in [">/dev/null", "1<>/dev/null"] {
        let o = Command::new("sh")
            .arg("-c")
            .arg(format!("exec \"$0\" list {redirect}"))
            .arg(env!("CARGO_BIN_EXE_forage"))
            .output()
            .expect("sh runs");
        assert_eq!(o.status.code(), Some(0), "{redirect}: {}", stderr(&o));
    }
    // A command that writes files as well as printing.
    let d = std::env::temp_dir().join(format!("forage-cli-closed-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let rec = d.join("c.frg");
    let o = forage(&["run", "e1-homogeneous", "-q", "--record", rec.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let page = d.join("c.html");
    // Its files are written first; the summary it prints then fails.
    let o =
        with_stdout_closed_from_the_start(&["view", rec.to_str().unwrap(), "--html", page.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(std::fs::metadata(&page).is_ok_and(|m| m.len() > 1000));
    // `-` (stdout) as an output path is refused the same way.
    let o = with_stdout_closed_from_the_start(&["view", rec.to_str().unwrap(), "--csv", "-"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("it was closed when forage started"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn serve_speed_has_the_pages_limits() {
    for bad in ["0", "1e308", "10000.5", "NaN", "inf"] {
        let o = forage(&["serve", "e1-homogeneous", "--port", "0", "--speed", bad]);
        assert_eq!(o.status.code(), Some(2), "--speed {bad}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("--speed needs a value in (0, 10000]"),
            "--speed {bad}: {}",
            stderr(&o)
        );
    }
}

#[test]
fn exit_codes_are_documented_and_kept() {
    let help = stdout(&forage(&["--help"]));
    for line in ["0  success", "1  run-time failure", "2  bad input"] {
        assert!(help.contains(line), "{help}");
    }
    // The README lists the same codes.
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md")).unwrap();
    for code in ["| 0 |", "| 1 |", "| 2 |"] {
        assert!(readme.contains(code), "README lacks the exit status row `{code}`");
    }
    // 2: bad input, whether clap or forage finds it.
    for args in [
        vec!["run", "--no-such-flag"],
        vec!["run", "no/such/file.toml"],
        vec!["run", "--set", "robots.count=0"],
        vec!["snapshot", "e1-homogeneous", "--out", "x.bmp"],
        vec!["completions", "tcsh"],
    ] {
        assert_eq!(forage(&args).status.code(), Some(2), "{args:?}");
    }
    // 1: a run-time failure (the output cannot be written).
    let o = forage(&["run", "e1-homogeneous", "--record", "/no/such/dir/x.frg"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).starts_with("error: "), "{}", stderr(&o));
    // 0.
    assert_eq!(forage(&["list"]).status.code(), Some(0));
}

#[test]
fn completions_cover_the_subcommands_for_each_shell() {
    for (shell, marker) in [
        ("bash", "complete -F"),
        ("zsh", "#compdef forage"),
        ("fish", "complete -c forage"),
    ] {
        let o = forage(&["completions", shell]);
        assert!(o.status.success(), "{shell}: {}", stderr(&o));
        let s = stdout(&o);
        assert!(s.contains(marker), "{shell}: {s}");
        for sub in ["run", "sweep", "snapshot", "completions"] {
            assert!(s.contains(sub), "{shell} lacks {sub}");
        }
        assert!(
            s.contains("--set") || s.contains("'set'") || s.contains("-l set"),
            "{shell} lacks --set"
        );
    }
    // bash accepts the script.
    if Command::new("bash").arg("--version").output().is_ok() {
        let o = Command::new("bash")
            .args(["-n", "-c", &stdout(&forage(&["completions", "bash"]))])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
    }
}

#[test]
fn validate_and_run_count_what_the_mission_holds() {
    // Pucks added by events are counted apart by validate; the run's
    // report holds them all once they have appeared.
    let v = stdout(&forage(&["validate", "example-events"]));
    let cap = |s: &str, after: &str, before: &str| -> usize {
        let i = s.find(before).unwrap_or_else(|| panic!("`{before}` in {s}"));
        s[..i].rsplit(after).next().unwrap().trim().parse().unwrap()
    };
    let initial = cap(&v, "robots,", " pucks + ");
    let later = cap(&v, "pucks + ", " added by events");
    assert!(later > 0, "{v}");
    let r = json(&["run", "example-events", "--json"]);
    assert_eq!(
        r["mission"]["pucks"].as_u64().unwrap() as usize,
        initial + later,
        "{v}"
    );
    // A [scale] scenario's header counts the homes of every copy.
    let v = stdout(&forage(&["validate", "scale-100"]));
    let homes = cap(&v, "pucks,", " homes");
    let run = stdout(&forage(&["run", "scale-100", "--summary", "--set", "max_time=1"]));
    assert!(homes > 3, "{v}");
    assert!(
        run.lines().next().unwrap().ends_with(&format!(", {homes} homes")),
        "{run}\n{v}"
    );
}

/// Runs forage under `script`, so stdout and stderr are a terminal; the
/// output of both, or None when `script` is missing.
fn on_a_terminal(args: &str, env: &[(&str, &str)]) -> Option<String> {
    let cmd = format!("{} {args}", env!("CARGO_BIN_EXE_forage"));
    let o = Command::new("script")
        .args(["-qefc", &cmd, "/dev/null"])
        .envs(env.iter().copied())
        .output()
        .ok()?;
    assert!(o.status.success(), "{cmd}: {}", stderr(&o));
    Some(stdout(&o))
}

#[test]
fn progress_bar_only_on_a_terminal_and_not_with_q() {
    let now = [("FORAGE_PROGRESS_AFTER_MS", "0")];
    let args = "run e4-homogeneous --summary";
    let Some(tty) = on_a_terminal(args, &now) else {
        assert!(
            std::env::var_os("CI").is_none(),
            "`script` (util-linux) is missing"
        );
        eprintln!("skipped: no `script` to make a terminal");
        return;
    };
    assert!(
        tty.contains("pucks delivered, ETA"),
        "a bar on a terminal:\n{tty}"
    );
    let quiet = on_a_terminal(&format!("-q {args}"), &now).unwrap();
    assert!(!quiet.contains("ETA"), "-q: no bar:\n{quiet}");
    assert!(quiet.contains("Completion time:"));
    // Not a terminal: no bar, and the same product on stdout.
    let mut c = Command::new(env!("CARGO_BIN_EXE_forage"));
    let piped = c
        .args(["run", "e4-homogeneous", "--summary"])
        .envs(now)
        .output()
        .unwrap();
    assert_eq!(stderr(&piped), "", "no bar into a pipe");
    let plain = stdout(&piped);
    let tty_lines: Vec<&str> = tty
        .lines()
        .map(|l| l.trim_end_matches('\r'))
        .filter(|l| l.starts_with("Completion") || l.starts_with("Ended"))
        .collect();
    let plain_lines: Vec<&str> = plain
        .lines()
        .filter(|l| l.starts_with("Completion") || l.starts_with("Ended"))
        .collect();
    assert_eq!(tty_lines, plain_lines, "the bar does not change the run");
}

#[cfg(not(feature = "robots"))]
#[test]
fn fleet_without_the_robots_feature_says_how_to_build_it() {
    let o = forage(&["fleet", "e1-homogeneous"]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains("needs the cargo feature `robots`"), "{err}");
    assert!(
        err.contains("cargo build --release -p forage --features robots"),
        "{err}"
    );
}
