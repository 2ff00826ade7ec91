//! `forage_scenario::output`, the one writer: an output respects what is at
//! its path.

use forage_scenario::output::{self, check_distinct, dest, Dest, Named};
use std::fs;
use std::path::{Path, PathBuf};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("forage-output-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

/// The names in `d`, sorted: a temporary file left behind shows here.
fn names(d: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn a_new_path_and_a_regular_file_are_written_whole_and_nothing_else_is_left() {
    let d = dir("file");
    let p = d.join("runs.csv");
    output::write(&p, b"a,b\n1,2\n").unwrap();
    assert_eq!(fs::read(&p).unwrap(), b"a,b\n1,2\n");
    output::write(&p, b"x\n").unwrap();
    assert_eq!(fs::read(&p).unwrap(), b"x\n");
    assert_eq!(names(&d), ["runs.csv"]);
}

#[cfg(unix)]
#[test]
fn a_replaced_file_keeps_its_permissions() {
    use std::os::unix::fs::PermissionsExt;
    let d = dir("mode");
    let p = d.join("report.md");
    fs::write(&p, "old").unwrap();
    fs::set_permissions(&p, fs::Permissions::from_mode(0o640)).unwrap();
    output::write(&p, b"new").unwrap();
    assert_eq!(fs::metadata(&p).unwrap().permissions().mode() & 0o777, 0o640);
    assert_eq!(fs::read_to_string(&p).unwrap(), "new");
}

#[cfg(unix)]
#[test]
fn a_symlink_is_followed_and_stays_a_link() {
    let d = dir("link");
    fs::create_dir_all(d.join("real")).unwrap();
    fs::write(d.join("real/target.csv"), "old").unwrap();
    // A relative link, read from the link's folder, through a second link.
    std::os::unix::fs::symlink("real/target.csv", d.join("hop.csv")).unwrap();
    std::os::unix::fs::symlink("hop.csv", d.join("out.csv")).unwrap();
    output::write(&d.join("out.csv"), b"new").unwrap();
    for l in ["out.csv", "hop.csv"] {
        assert!(
            fs::symlink_metadata(d.join(l)).unwrap().file_type().is_symlink(),
            "{l}"
        );
    }
    assert_eq!(fs::read_to_string(d.join("real/target.csv")).unwrap(), "new");
    assert_eq!(names(&d.join("real")), ["target.csv"]);
    // A dangling link: its target is created, the link kept.
    std::os::unix::fs::symlink("real/later.frg", d.join("later.frg")).unwrap();
    output::write(&d.join("later.frg"), b"replay").unwrap();
    assert!(fs::symlink_metadata(d.join("later.frg"))
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(fs::read_to_string(d.join("real/later.frg")).unwrap(), "replay");
    // A loop is an error naming the path.
    std::os::unix::fs::symlink("b", d.join("a")).unwrap();
    std::os::unix::fs::symlink("a", d.join("b")).unwrap();
    let e = output::write(&d.join("a"), b"x").unwrap_err();
    assert!(e.path.ends_with("/a"), "{e}");
}

#[cfg(unix)]
#[test]
fn a_device_and_a_fifo_are_written_in_place() {
    use std::os::unix::fs::FileTypeExt;
    output::write(Path::new("/dev/null"), b"gone").unwrap();
    assert!(fs::metadata("/dev/null").unwrap().file_type().is_char_device());
    assert!(matches!(dest(Path::new("/dev/null"), false), Ok(Dest::Stream(_))));
    // /dev/full is a device whose writes fail: the error names the path.
    if Path::new("/dev/full").exists() {
        let e = output::write(Path::new("/dev/full"), b"x").unwrap_err();
        assert_eq!(e.path, "/dev/full");
        assert!(e.to_string().contains("No space left"), "{e}");
    }
    let d = dir("fifo");
    let fifo = d.join("pipe");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        println!("skipped the FIFO part: mkfifo is not available");
        return;
    }
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || fs::read(fifo).unwrap())
    };
    let bytes: Vec<u8> = (0..200_000u32).map(|i| (i % 251) as u8).collect();
    output::write(&fifo, &bytes).unwrap();
    assert_eq!(reader.join().unwrap(), bytes);
    assert!(fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo());
    assert_eq!(names(&d), ["pipe"]);
}

#[test]
fn a_folder_is_refused_with_its_path() {
    let d = dir("folder");
    let e = output::write(&d, b"x").unwrap_err();
    assert_eq!(e.path, d.display().to_string());
    assert!(e.message.contains("is a folder"), "{e}");
}

#[test]
fn a_failed_write_leaves_no_temporary_file_and_names_the_users_path() {
    let d = dir("fail");
    let p = d.join("plot.png");
    fs::write(&p, "the old plot").unwrap();
    // The producer writes part of the file, then fails.
    let e = output::write_with(&p, |tmp| {
        fs::write(tmp, "half a plot").unwrap();
        assert!(
            tmp.file_name().unwrap().to_string_lossy().ends_with(".png"),
            "{}",
            tmp.display()
        );
        Err("the encoder failed".into())
    })
    .unwrap_err();
    assert_eq!(e.to_string(), format!("{}: the encoder failed", p.display()));
    assert_eq!(fs::read_to_string(&p).unwrap(), "the old plot");
    assert_eq!(names(&d), ["plot.png"]);
    // No folder to write in: the message names the path, not a temp file.
    let e = output::write(&d.join("nowhere/x.csv"), b"x").unwrap_err();
    assert!(
        e.path.ends_with("nowhere/x.csv") && !e.to_string().contains(".tmp"),
        "{e}"
    );
    // And a producer that succeeds puts its file in place.
    output::write_with(&p, |tmp| {
        fs::write(tmp, "the new plot").map_err(|e| e.to_string())
    })
    .unwrap();
    assert_eq!(fs::read_to_string(&p).unwrap(), "the new plot");
    assert_eq!(names(&d), ["plot.png"]);
}

/// Temporary names are unique per write, so writers of one path in
/// parallel never share one: every write lands whole.
#[test]
fn parallel_writers_of_one_path_never_mix() {
    let d = dir("parallel");
    let p = d.join("series.csv");
    let payload = |t: usize, i: usize| -> Vec<u8> {
        let n = 1000 + 997 * ((t * 31 + i) % 50);
        [b'a' + (t as u8), n as u8].repeat(n)
    };
    std::thread::scope(|s| {
        for t in 0..8 {
            let p = &p;
            s.spawn(move || {
                for i in 0..40 {
                    output::write(p, &payload(t, i)).unwrap();
                }
            });
        }
    });
    let got = fs::read(&p).unwrap();
    let whole = (0..8).any(|t| (0..40).any(|i| payload(t, i) == got));
    assert!(whole, "the file is no one write's bytes ({} bytes)", got.len());
    assert_eq!(names(&d), ["series.csv"]);
}

#[cfg(unix)]
#[test]
fn two_outputs_that_lead_to_one_file_are_refused_before_anything_is_written() {
    let d = dir("distinct");
    let n = |option, path| Named {
        option,
        path,
        dash_is_stdout: false,
    };
    let x = d.join("X");
    let dot_x = d.join(".").join("X");
    // Neither exists yet: the same folder and name.
    let e = check_distinct(&[n("--record", &x), n("--series", &x)]).unwrap_err();
    assert!(e.message.contains("--record and --series both name it"), "{e}");
    let e = check_distinct(&[n("--record", &dot_x), n("--series", &x)]).unwrap_err();
    assert!(e.message.contains("lead to one file"), "{e}");
    // A relative path and an absolute one (the current folder is not
    // changed in a test: compare with a relative path to the folder).
    let sub = d.join("sub");
    fs::create_dir_all(&sub).unwrap();
    let up = sub.join("..").join("X");
    assert!(check_distinct(&[n("--html", &up), n("--series", &x)]).is_err());
    // A link and its target, existing or not.
    std::os::unix::fs::symlink("X", d.join("L")).unwrap();
    let l = d.join("L");
    let e = check_distinct(&[n("--record", &l), n("--series", &x)]).unwrap_err();
    assert!(e.message.contains("--record") && e.message.contains("L"), "{e}");
    fs::write(&x, "there now").unwrap();
    assert!(check_distinct(&[n("--record", &l), n("--series", &x)]).is_err());
    // Different files pass, and nothing was written by checking.
    let (y, z) = (d.join("Y"), d.join("Z"));
    check_distinct(&[n("--record", &x), n("--series", &y), n("--html", &z)]).unwrap();
    assert_eq!(names(&d), ["L", "X", "sub"]);
    // `-`: stdout twice where it means stdout; two files named `-` where not.
    let dash = Path::new("-");
    let s = |option| Named {
        option,
        path: dash,
        dash_is_stdout: true,
    };
    let e = check_distinct(&[s("--csv"), s("--html")]).unwrap_err();
    assert!(e.message.contains("both write to stdout"), "{e}");
    check_distinct(&[s("--csv"), n("--parquet", &x)]).unwrap();
}
