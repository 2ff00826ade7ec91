//! The viewer page in headless Chromium (Debian's `chromium`, driven by
//! `playwright-core` from `tests/browser/`). Screenshots go to
//! `target/browser/`.
//!
//! Without chromium or the node packages these tests print how to get them
//! and pass, unless `FORAGE_BROWSER_TESTS=1` (set by `.ci/run`), when a
//! missing browser is a failure.

use forage_view::replay::{self, RecordOptions};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn browser_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/browser")
}

fn out_dir() -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let target = std::env::var_os("CARGO_TARGET_DIR").map_or(root.join("target"), PathBuf::from);
    let d = target.join("browser");
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn chromium() -> PathBuf {
    std::env::var_os("CHROMIUM").map_or(PathBuf::from("/usr/bin/chromium"), PathBuf::from)
}

/// Whether the browser tests can run; `false` means skip (after saying why).
fn available() -> bool {
    let mut missing = Vec::new();
    if !chromium().exists() {
        missing.push(format!("{} (apt-get install chromium)", chromium().display()));
    }
    if Command::new("node").arg("--version").output().is_err() {
        missing.push("node".to_string());
    }
    if !browser_dir().join("node_modules/playwright-core").exists() {
        missing.push(format!(
            "playwright-core (run npm ci in {})",
            browser_dir().display()
        ));
    }
    if missing.is_empty() {
        return true;
    }
    let msg = format!(
        "missing {}: install chromium (apt-get install chromium) and run npm ci in {}",
        missing.join(", "),
        browser_dir().display()
    );
    if std::env::var("FORAGE_BROWSER_TESTS").as_deref() == Ok("1") {
        panic!("FORAGE_BROWSER_TESTS=1 but {msg}");
    }
    println!("skipped: {msg}");
    false
}

/// Runs a node script with a time limit; panics with its output on failure.
fn node(script: &str, args: &[&str], limit: Duration) -> String {
    let mut child = Command::new("node")
        .arg(browser_dir().join(script))
        .args(args)
        .current_dir(browser_dir())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("node starts");
    let start = Instant::now();
    loop {
        if let Some(_status) = child.try_wait().expect("wait for node") {
            break;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            break;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let out = child.wait_with_output().expect("node output");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    println!("{text}");
    assert!(out.status.success(), "{script} failed:\n{text}");
    assert!(text.contains("PASS"), "{script} did not pass:\n{text}");
    text
}

#[test]
fn html_replay_plays_to_the_reports_end() {
    if !available() {
        return;
    }
    let (sc, _) = forage_scenario::load("e4-homogeneous").unwrap();
    let mut sim = forage_core::Simulation::new(sc).unwrap();
    let bytes = replay::record_run(&mut sim, RecordOptions { every: 1 });
    let report = sim.report();
    let dir = out_dir();
    let html = dir.join("mission.html");
    forage_scenario::output::write(
        &html,
        forage_view::html::replay_page(&bytes, "e4-homogeneous (seed 1)").as_bytes(),
    )
    .unwrap();
    let expected = serde_json::json!({
        "robots": report.mission.robots,
        "pucks": report.mission.pucks,
        "pucks_at_start": report.mission.pucks,
        "delivered": report.mission.delivered,
        "end_time": report.mission.end_time_s,
        "per_robot": report.robots.iter().map(|r| r.delivered).collect::<Vec<_>>(),
    });
    let exp = dir.join("mission.expected.json");
    std::fs::write(&exp, expected.to_string()).unwrap();
    node(
        "replay.js",
        &[
            html.to_str().unwrap(),
            exp.to_str().unwrap(),
            dir.to_str().unwrap(),
        ],
        Duration::from_secs(100),
    );
    assert!(dir.join("replay-end.png").exists());
}

#[test]
fn live_page_adds_a_puck_that_is_then_delivered() {
    if !available() {
        return;
    }
    let (sc, text) = forage_scenario::load("e4-homogeneous").unwrap();
    let session =
        forage_view::session::Session::new(sc, text, "e4-homogeneous", RecordOptions { every: 2 }).unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let opts = forage_view::live::ServeOptions {
            port: 0,
            speed: 20.0,
            ..Default::default()
        };
        let r = forage_view::live::serve(session, opts, |end| tx.send(end.clone()).unwrap());
        if let Err(e) = r {
            eprintln!("server: {e}");
        }
    });
    let end = rx
        .recv_timeout(Duration::from_secs(10))
        .expect("the server starts");
    assert!(end.addr.ip().is_loopback());
    let dir = out_dir();
    // The URL the command prints, token included.
    node(
        "live.js",
        &[&end.url(), dir.to_str().unwrap()],
        Duration::from_secs(100),
    );
    assert!(dir.join("live-added.png").exists());
}
