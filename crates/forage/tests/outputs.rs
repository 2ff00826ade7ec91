//! Outputs respect what is at their path (issue 25, items 1 and 7): a
//! device stays a device, a link stays a link (its target written), two
//! outputs of one command that lead to one file are refused before anything
//! runs, and a write that fails leaves no temporary file and names the
//! user's path -- for `run`, `view`, `snapshot` and the results folders of
//! `sweep`, `compare`, `experiment` and `merge`.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn forage(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_forage"))
        .args(args)
        .output()
        .expect("forage runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn ok(args: &[&str]) -> Output {
    let o = forage(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    o
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("forage-outputs-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The names in `d`, sorted (a temporary file left behind shows here).
fn names(d: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

#[cfg(unix)]
fn link(target: &str, at: &Path) {
    std::os::unix::fs::symlink(target, at).unwrap();
}

#[cfg(unix)]
fn is_link(p: &Path) -> bool {
    fs::symlink_metadata(p).unwrap().file_type().is_symlink()
}

/// Issue 25's reproduction: `mknod -m 666 nullnode c 1 3; forage run
/// --series nullnode --summary -q; stat -c %F nullnode` said "regular
/// file".
#[cfg(unix)]
#[test]
fn a_device_node_given_as_an_output_stays_a_device() {
    use std::os::unix::fs::FileTypeExt;
    let d = scratch("mknod");
    let node = d.join("nullnode");
    if !is_root() {
        println!("skipped: mknod needs root (the /dev/null part below still runs)");
    } else {
        let made = Command::new("mknod")
            .args(["-m", "666", s(&node), "c", "1", "3"])
            .status();
        if made.is_ok_and(|st| st.success()) {
            ok(&["run", "e1-homogeneous", "--series", s(&node), "--summary", "-q"]);
            ok(&["run", "e1-homogeneous", "--record", s(&node), "--summary", "-q"]);
            assert!(fs::symlink_metadata(&node).unwrap().file_type().is_char_device());
            assert_eq!(names(&d), ["nullnode"]);
        } else {
            println!("skipped the mknod part: mknod failed here (a container without the right)");
        }
    }
    // /dev/null itself, which as root used to be replaced by a file.
    for opt in ["--series", "--record", "--html"] {
        ok(&["run", "e1-homogeneous", opt, "/dev/null", "--summary", "-q"]);
    }
    assert!(fs::metadata("/dev/null").unwrap().file_type().is_char_device());
}

#[cfg(unix)]
#[test]
fn run_view_and_snapshot_follow_a_symlink_and_keep_it() {
    let d = scratch("links");
    fs::create_dir_all(d.join("real")).unwrap();
    for (name, text) in [
        ("r.frg", "old"),
        ("s.csv", "old"),
        ("p.html", "old"),
        ("t.csv", "old"),
        ("v.html", "old"),
        ("x.svg", "old"),
    ] {
        fs::write(d.join("real").join(name), text).unwrap();
        link(&format!("real/{name}"), &d.join(name));
    }
    ok(&[
        "run",
        "e1-homogeneous",
        "--record",
        s(&d.join("r.frg")),
        "--series",
        s(&d.join("s.csv")),
        "--html",
        s(&d.join("p.html")),
        "-q",
    ]);
    ok(&[
        "view",
        s(&d.join("r.frg")),
        "--csv",
        s(&d.join("t.csv")),
        "--html",
        s(&d.join("v.html")),
    ]);
    ok(&[
        "snapshot",
        s(&d.join("r.frg")),
        "--at",
        "30",
        "--out",
        s(&d.join("x.svg")),
        "-q",
    ]);
    for name in ["r.frg", "s.csv", "p.html", "t.csv", "v.html", "x.svg"] {
        assert!(is_link(&d.join(name)), "{name} is no longer a link");
    }
    let real = d.join("real");
    assert!(fs::read(real.join("r.frg")).unwrap().starts_with(b"FORAGERP"));
    assert!(fs::read_to_string(real.join("s.csv"))
        .unwrap()
        .starts_with("t_s,delivered"));
    assert!(fs::read_to_string(real.join("t.csv"))
        .unwrap()
        .starts_with("t_s,robot,x_m"));
    assert!(fs::read_to_string(real.join("x.svg"))
        .unwrap()
        .starts_with("<svg"));
    for page in ["p.html", "v.html"] {
        assert!(
            fs::read_to_string(real.join(page)).unwrap().contains("<html"),
            "{page}"
        );
    }
    assert_eq!(
        names(&real),
        ["p.html", "r.frg", "s.csv", "t.csv", "v.html", "x.svg"]
    );
}

#[cfg(unix)]
#[test]
fn two_outputs_of_one_command_on_one_file_are_refused_before_anything_runs() {
    let d = scratch("same");
    let x = d.join("X");
    let dot_x = d.join("sub").join("..").join("X");
    fs::create_dir_all(d.join("sub")).unwrap();
    link("X", &d.join("L"));
    let cases: Vec<Vec<String>> = vec![
        vec!["--record".into(), s(&x).into(), "--series".into(), s(&x).into()],
        vec![
            "--record".into(),
            s(&dot_x).into(),
            "--series".into(),
            s(&x).into(),
        ],
        vec![
            "--html".into(),
            s(&d.join("L")).into(),
            "--record".into(),
            s(&x).into(),
        ],
    ];
    for args in cases {
        let mut all = vec!["run", "e4-homogeneous"];
        all.extend(args.iter().map(String::as_str));
        let o = forage(&all);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{all:?}: {e}");
        assert!(e.contains("so one output would replace the other"), "{e}");
        assert!(!e.contains("wrote"), "{e}");
    }
    // Nothing was written, and X is still free.
    assert_eq!(names(&d), ["L", "sub"]);

    // view: its outputs, also through `-` (stdout) twice.
    let replay = d.join("r.frg");
    ok(&["run", "e1-homogeneous", "--record", s(&replay), "-q", "--summary"]);
    let o = forage(&["view", s(&replay), "--csv", s(&dot_x), "--html", s(&x)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let o = forage(&["view", s(&replay), "--csv", "-", "--html", "-"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--html and --csv both write to stdout"),
        "{}",
        stderr(&o)
    );
    assert_eq!(names(&d), ["L", "r.frg", "sub"]);
}

#[test]
fn view_csv_dash_writes_the_trajectories_to_stdout_and_the_summary_to_stderr() {
    let d = scratch("dash");
    let replay = d.join("r.frg");
    ok(&["run", "e1-homogeneous", "--record", s(&replay), "-q", "--summary"]);
    let file = d.join("t.csv");
    ok(&["view", s(&replay), "--csv", s(&file)]);
    let o = ok(&["view", s(&replay), "--csv", "-"]);
    assert_eq!(o.stdout, fs::read(&file).unwrap());
    assert!(stderr(&o).contains("e1-homogeneous (seed 1)"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("wrote"), "{}", stderr(&o));
    // Without `-` the summary is the product, on stdout.
    let o = ok(&["view", s(&replay)]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("e1-homogeneous (seed 1)"));
    assert_eq!(names(&d), ["r.frg", "t.csv"]);
}

/// `--series /dev/stdout > file`: the series goes through the command's own
/// stdout, so the report after it does not overwrite it (and the shell's
/// file is not replaced by a rename).
#[cfg(unix)]
#[test]
fn an_output_that_is_stdout_itself_shares_the_stream() {
    let d = scratch("stdout");
    let file = d.join("all.txt");
    let st = Command::new(env!("CARGO_BIN_EXE_forage"))
        .args([
            "run",
            "e1-homogeneous",
            "--series",
            "/dev/stdout",
            "--summary",
            "-q",
        ])
        .stdout(Stdio::from(fs::File::create(&file).unwrap()))
        .status()
        .unwrap();
    assert!(st.success());
    let series = d.join("series.csv");
    ok(&["run", "e1-homogeneous", "--series", s(&series), "--summary", "-q"]);
    let table = ok(&["run", "e1-homogeneous", "--summary", "-q"]).stdout;
    let mut want = fs::read(&series).unwrap();
    want.extend_from_slice(&table);
    assert_eq!(fs::read(&file).unwrap(), want);
}

/// A write that fails (here: past a file-size limit, which the kernel
/// reports as EFBIG) leaves the old file as it was, no temporary file, and
/// a message with the user's path.
#[cfg(unix)]
#[test]
fn a_failed_write_keeps_the_old_file_and_leaves_no_temporary_file() {
    let d = scratch("efbig");
    let replay = d.join("big.frg");
    fs::write(&replay, "the old replay").unwrap();
    // `trap "" XFSZ`: the signal ignored (and so after exec), so the write
    // returns an error instead of killing the process.
    let o = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "trap '' XFSZ; ulimit -f 16; exec '{}' run e1-homogeneous --record '{}' --summary -q",
            env!("CARGO_BIN_EXE_forage"),
            s(&replay)
        ))
        .output()
        .unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(e.contains(&format!("{}: cannot write:", s(&replay))), "{e}");
    assert!(!e.contains(".tmp"), "{e}");
    assert_eq!(fs::read_to_string(&replay).unwrap(), "the old replay");
    assert_eq!(names(&d), ["big.frg"]);
}

/// The same on a full disk: a small tmpfs, when this test may mount one.
#[cfg(target_os = "linux")]
#[test]
fn a_full_disk_keeps_the_old_file_and_leaves_no_temporary_file() {
    if !is_root() {
        println!("skipped: mounting a small tmpfs needs root (the EFBIG test covers the failed write)");
        return;
    }
    let d = scratch("full");
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=64k", "tmpfs", s(&d)])
        .status();
    if !mounted.is_ok_and(|st| st.success()) {
        println!("skipped: cannot mount a tmpfs here (a container without the right)");
        return;
    }
    let replay = d.join("r.frg");
    fs::write(&replay, "the old replay").unwrap();
    let o = forage(&["run", "e1-homogeneous", "--record", s(&replay), "--summary", "-q"]);
    let listed = names(&d);
    let kept = fs::read_to_string(&replay);
    let _ = Command::new("umount").arg(s(&d)).status();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(
        e.contains(&format!("{}: cannot write: No space left on device", s(&replay))),
        "{e}"
    );
    assert_eq!(kept.unwrap(), "the old replay");
    assert_eq!(listed, ["r.frg"]);
}

const SWEEP: &str = "name = \"links\"\nbase = \"e1-homogeneous\"\nseeds = 2\n[set]\nmax_time = 60.0\n";

#[cfg(unix)]
#[test]
fn a_results_folder_that_is_a_link_is_filled_and_stays_a_link() {
    let d = scratch("folder-link");
    let sweep = d.join("s.toml");
    fs::write(&sweep, SWEEP).unwrap();
    fs::create_dir_all(d.join("real")).unwrap();
    link("real", &d.join("out"));
    // A file inside that is a link is followed too.
    fs::create_dir_all(d.join("elsewhere")).unwrap();
    link("../elsewhere/robots.csv", &d.join("real/robots.csv"));
    ok(&["sweep", s(&sweep), "--out", s(&d.join("out")), "-q"]);
    assert!(is_link(&d.join("out")) && is_link(&d.join("real/robots.csv")));
    assert_eq!(
        names(&d.join("real")),
        ["manifest.json", "robot_states.csv", "robots.csv", "runs.csv"]
    );
    let robots = fs::read_to_string(d.join("elsewhere/robots.csv")).unwrap();
    assert_eq!(robots.lines().count(), 1 + 2 * 2, "{robots}");
    assert_eq!(
        fs::read_to_string(d.join("real/runs.csv"))
            .unwrap()
            .lines()
            .count(),
        3
    );
    // merge into a linked folder as well.
    link("merged-real", &d.join("merged"));
    fs::create_dir_all(d.join("merged-real")).unwrap();
    ok(&["merge", s(&d.join("out")), "--out", s(&d.join("merged")), "-q"]);
    assert!(is_link(&d.join("merged")));
    assert_eq!(
        fs::read_to_string(d.join("merged-real/runs.csv")).unwrap(),
        fs::read_to_string(d.join("real/runs.csv")).unwrap()
    );
}

#[cfg(unix)]
#[test]
fn a_results_folder_whose_tables_lead_to_one_file_is_refused_before_anything_runs() {
    let d = scratch("folder-same");
    let sweep = d.join("s.toml");
    fs::write(&sweep, SWEEP).unwrap();
    let out = d.join("out");
    fs::create_dir_all(&out).unwrap();
    link("runs.csv", &out.join("robots.csv"));
    let o_ = s(&out);
    let commands: Vec<Vec<&str>> = vec![
        vec!["sweep", s(&sweep), "--out", o_],
        vec![
            "compare",
            "e1-homogeneous",
            "--strategies",
            "max_priority,random",
            "--team",
            "1",
            "--reps",
            "2",
            "--out",
            o_,
        ],
        vec!["experiment", "strategies", "--quick", "--out", o_],
        vec!["experiment", "thesis", "--quick", "--out", o_],
        vec!["experiment", "lerman", "--quick", "--out", o_],
        vec!["merge", o_, "--out", o_],
    ];
    for args in commands {
        let o = forage(&args);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(
            e.contains("runs.csv") && e.contains("robots.csv") && e.contains("lead to one file"),
            "{args:?}: {e}"
        );
        // Nothing ran: the folder holds only the link (not even its target).
        assert_eq!(names(&out), ["robots.csv"], "{args:?}");
    }
}
