//! Sweep expansion, keys, seeds, shards and merge.

use forage_lab::engine::exec::{self, Options};
use forage_lab::engine::plan::{self, derive_seed, run_key, Shard};
use forage_lab::studies::sweep::parse_sweep;
use std::collections::HashSet;
use std::path::Path;

const SWEEP: &str = r#"
name = "tiny"
base = "e1-homogeneous"
seeds = 2

[set]
max_time = 20.0

[vary]
robots.count = [1, 2]
allocation.claims = ["global", "none"]
"#;

#[test]
fn grid_expands_in_order_with_stable_keys_and_seeds() {
    let p = parse_sweep(SWEEP, "tiny.toml", None).unwrap();
    assert_eq!(p.param_columns, ["robots.count", "allocation.claims"]);
    let keys: Vec<&str> = p.runs.iter().map(|r| r.key.as_str()).collect();
    assert_eq!(
        keys,
        [
            "e1-homogeneous;robots.count=1;allocation.claims=\"global\";seed=1",
            "e1-homogeneous;robots.count=1;allocation.claims=\"global\";seed=2",
            "e1-homogeneous;robots.count=1;allocation.claims=\"none\";seed=1",
            "e1-homogeneous;robots.count=1;allocation.claims=\"none\";seed=2",
            "e1-homogeneous;robots.count=2;allocation.claims=\"global\";seed=1",
            "e1-homogeneous;robots.count=2;allocation.claims=\"global\";seed=2",
            "e1-homogeneous;robots.count=2;allocation.claims=\"none\";seed=1",
            "e1-homogeneous;robots.count=2;allocation.claims=\"none\";seed=2",
        ]
    );
    // Seeds come from the key alone; these values are pinned so that a
    // change to the derivation (which would change every result) is seen.
    assert_eq!(p.runs[0].seed, derive_seed(keys[0]));
    assert_eq!(
        derive_seed("e1-homogeneous;seed=1"),
        derive_seed("e1-homogeneous;seed=1")
    );
    assert_eq!(derive_seed("a"), 3439531385082609);
    assert!(p.runs.iter().all(|r| r.seed < (1 << 53)));
    let seeds: HashSet<u64> = p.runs.iter().map(|r| r.seed).collect();
    assert_eq!(seeds.len(), 8);
    // The same file parses to the same plan.
    assert_eq!(p, parse_sweep(SWEEP, "tiny.toml", None).unwrap());
    assert_eq!(run_key("x", &[], 3), "x;seed=3");
}

#[test]
fn zip_pairs_lists_and_seed_lists_are_taken_as_given() {
    let text = r#"
base = "e1-homogeneous"
seeds = [7, 3]
[zip]
"robots.count" = [1, 2, 3]
"max_time" = [10.0, 20.0, 30.0]
"#;
    let p = parse_sweep(text, "z.toml", None).unwrap();
    assert_eq!(p.groups.len(), 3);
    assert_eq!(p.runs.len(), 6);
    assert_eq!(
        p.runs[0].key,
        "e1-homogeneous;robots.count=1;max_time=10.0;seed=7"
    );
    assert_eq!(p.runs[1].rep, 3);
    assert_eq!(p.name, "z");
}

#[test]
fn bad_sweep_files_name_file_line_and_field() {
    let cases = [
        (
            "base = \"e1-homogeneous\"\nseedz = 3\n",
            "bad.toml:2:1: seedz: unknown field `seedz`",
        ),
        (
            "base = \"nope\"\n",
            "bad.toml:1:8: base: `nope` is neither a file nor a built-in",
        ),
        (
            "base = \"e1-homogeneous\"\n[vary]\nrobots.count = [2, 0]\n",
            "bad.toml:3:20: vary.robots.count: 0 in e1-homogeneous.toml: robots.count:",
        ),
        (
            "base = \"e1-homogeneous\"\n[vary]\nrobots.cont = [2]\n",
            "bad.toml:3:16: vary.robots.cont: 2 in e1-homogeneous.toml: robots.cont: unknown field `cont`",
        ),
        (
            "base = \"e1-homogeneous\"\n[vary]\nrobots.count = 2\n",
            "bad.toml:3:16: vary.robots.count: expected a list",
        ),
        (
            "base = \"e1-homogeneous\"\nseeds = 0\n",
            "bad.toml:2:9: seeds: a count of seeds must be",
        ),
        (
            "base = \"e1-homogeneous\"\n[zip]\na = [1]\nmax_time = [1.0, 2.0]\n",
            "bad.toml:4:13: zip.max_time: zip lists must have the same length",
        ),
        ("seeds = 2\n", "bad.toml:1:1: base: missing field `base`"),
        ("base = [\n", "bad.toml:"),
    ];
    for (text, want) in cases {
        let e = parse_sweep(text, "bad.toml", None).unwrap_err().to_string();
        assert!(
            e.starts_with(want) || e.contains(want),
            "{text:?}\n got: {e}\nwant: {want}"
        );
    }
}

#[test]
fn shards_cover_every_key_exactly_once() {
    let text = "base = \"e1-homogeneous\"\nseeds = 50\n[vary]\nrobots.count = [1, 2, 3]\n";
    let p = parse_sweep(text, "s.toml", None).unwrap();
    for n in [1u64, 2, 3, 7, 16] {
        let mut seen = HashSet::new();
        let mut sizes = Vec::new();
        for k in 1..=n {
            let s = Shard { index: k, count: n };
            let mine: Vec<&str> = p
                .runs
                .iter()
                .filter(|r| s.contains(&r.key))
                .map(|r| r.key.as_str())
                .collect();
            sizes.push(mine.len());
            for key in mine {
                assert!(seen.insert(key), "{key} in two shards of {n}");
            }
        }
        assert_eq!(seen.len(), p.runs.len(), "N = {n}");
        if n <= 3 {
            assert!(sizes.iter().all(|&s| s > 0), "{sizes:?}");
        }
    }
    assert!(Shard::parse("0/3").is_err());
    assert!(Shard::parse("4/3").is_err());
    assert!(Shard::parse("x").is_err());
    assert_eq!(Shard::parse("2/3").unwrap(), Shard { index: 2, count: 3 });
}

fn opts(out: &Path, shard: Option<Shard>) -> Options {
    Options {
        out: out.to_path_buf(),
        shard,
        resume: false,
        force: false,
        progress: false,
        threads: Some(2),
    }
}

#[test]
fn sharded_runs_merge_into_the_single_machine_files() {
    let tmp = tempfile::tempdir().unwrap();
    let p = parse_sweep(SWEEP, "tiny.toml", None).unwrap();
    let whole = tmp.path().join("whole");
    exec::execute(&p, &opts(&whole, None)).unwrap();
    let mut dirs = Vec::new();
    for k in 1..=3 {
        let d = tmp.path().join(format!("shard-{k}"));
        exec::execute(&p, &opts(&d, Some(Shard { index: k, count: 3 }))).unwrap();
        dirs.push(d);
    }
    let merged = tmp.path().join("merged");
    let m = exec::merge(&dirs, &merged).unwrap();
    assert!(m.complete);
    for f in ["runs.csv", "robots.csv", "robot_states.csv"] {
        let a = std::fs::read_to_string(whole.join(f)).unwrap();
        let b = std::fs::read_to_string(merged.join(f)).unwrap();
        assert_eq!(a, b, "{f}");
    }
    assert_eq!(
        std::fs::read_to_string(whole.join("runs.csv"))
            .unwrap()
            .lines()
            .count(),
        9
    );

    // Missing: leave a shard out.
    let e = exec::merge(&dirs[..2], &tmp.path().join("m2"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing"), "{e}");
    // Duplicated: a shard twice (or the whole run with a shard).
    let e = exec::merge(&[whole.clone(), dirs[0].clone()], &tmp.path().join("m3"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("more than once"), "{e}");
    // A different plan.
    let other = parse_sweep(&SWEEP.replace("seeds = 2", "seeds = 1"), "tiny.toml", None).unwrap();
    let od = tmp.path().join("other");
    exec::execute(&other, &opts(&od, None)).unwrap();
    let e = exec::merge(&[whole.clone(), od], &tmp.path().join("m4"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("different plan"), "{e}");
    // Refuses to overwrite without --resume; resume of a finished run runs nothing.
    assert!(exec::execute(&p, &opts(&whole, None)).is_err());
    let mut o = opts(&whole, None);
    o.resume = true;
    let out = exec::execute(&p, &o).unwrap();
    assert_eq!((out.already_done, out.ran), (8, 0));
}

#[test]
fn resume_drops_torn_rows_and_unfinished_robot_rows() {
    let tmp = tempfile::tempdir().unwrap();
    let p = parse_sweep(SWEEP, "tiny.toml", None).unwrap();
    let whole = tmp.path().join("whole");
    exec::execute(&p, &opts(&whole, None)).unwrap();
    let part = tmp.path().join("part");
    exec::execute(&p, &opts(&part, Some(Shard { index: 1, count: 2 }))).unwrap();
    // Make `part` look like an interrupted whole run: relabel it, then add
    // a torn run row and robot rows of a run that never finished.
    let mut m = forage_lab::engine::results::Manifest::read(&part).unwrap();
    m.shard = None;
    m.write(&part).unwrap();
    let runs = std::fs::read_to_string(whole.join("runs.csv")).unwrap();
    let robots = std::fs::read_to_string(whole.join("robots.csv")).unwrap();
    let done: HashSet<String> = std::fs::read_to_string(part.join("runs.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().to_string())
        .collect();
    let missing_row = runs
        .lines()
        .skip(1)
        .find(|l| {
            !done.iter().any(|k| l.starts_with(&format!("\"{}", &k[1..])))
                && !done.iter().any(|k| l.starts_with(k.as_str()))
        })
        .unwrap();
    let mut f = std::fs::OpenOptions::new()
        .append(true)
        .open(part.join("robots.csv"))
        .unwrap();
    use std::io::Write;
    let key_prefix = &missing_row[..20];
    for l in robots.lines().filter(|l| l.starts_with(key_prefix)).take(1) {
        writeln!(f, "{l}").unwrap();
    }
    let mut f = std::fs::OpenOptions::new()
        .append(true)
        .open(part.join("runs.csv"))
        .unwrap();
    write!(f, "{}", &missing_row[..missing_row.len() / 2]).unwrap();
    drop(f);
    let mut o = opts(&part, None);
    o.resume = true;
    exec::execute(&p, &o).unwrap();
    for f in ["runs.csv", "robots.csv", "robot_states.csv"] {
        assert_eq!(
            std::fs::read_to_string(whole.join(f)).unwrap(),
            std::fs::read_to_string(part.join(f)).unwrap(),
            "{f}"
        );
    }
    let _ = plan::cell(&toml::Value::Integer(1));
}

/// A finished sweep, and a copy of it to damage.
fn finished(tmp: &Path) -> (plan::Plan, std::path::PathBuf) {
    let p = parse_sweep(SWEEP, "tiny.toml", None).unwrap();
    let whole = tmp.join("whole");
    exec::execute(&p, &opts(&whole, None)).unwrap();
    (p, whole)
}

fn copy_of(from: &Path, to: &Path) -> std::path::PathBuf {
    std::fs::create_dir_all(to).unwrap();
    for f in ["runs.csv", "robots.csv", "manifest.json"] {
        std::fs::copy(from.join(f), to.join(f)).unwrap();
    }
    to.to_path_buf()
}

fn resume(p: &plan::Plan, dir: &Path, force: bool) -> Result<exec::Outcome, String> {
    let mut o = opts(dir, None);
    o.resume = true;
    o.force = force;
    exec::execute(p, &o).map_err(|e| e.to_string())
}

/// With runs.csv intact and robots.csv damaged, resume finds the runs whose
/// robot rows are missing or broken and runs exactly those again: the
/// folder ends identical to the undamaged one.
#[test]
fn resume_reruns_runs_whose_robot_rows_are_damaged() {
    let tmp = tempfile::tempdir().unwrap();
    let (p, whole) = finished(tmp.path());
    let robots = std::fs::read(whole.join("robots.csv")).unwrap();
    let lines: Vec<&[u8]> = robots.split_inclusive(|&b| b == b'\n').collect();
    assert!(lines.len() > 10);
    let cut_last = robots[..robots.len() - 5].to_vec();
    let cut_half = robots[..robots.len() / 2].to_vec();
    let mut binary = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        if i == lines.len() / 2 {
            binary.extend_from_slice(b"\x00\xff\xfe garbage,\x9f\x92\x96\n");
        } else {
            binary.extend_from_slice(l);
        }
    }
    let mut bad_number = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        if i == 3 {
            let s = String::from_utf8(l.to_vec()).unwrap();
            let mut f: Vec<&str> = s.trim_end().split(',').collect();
            f[3] = "12.x";
            bad_number.extend_from_slice(format!("{}\n", f.join(",")).as_bytes());
        } else {
            bad_number.extend_from_slice(l);
        }
    }
    for (name, damaged, at_least) in [
        ("last line cut", cut_last, 1),
        ("half cut", cut_half, 2),
        ("a binary line", binary, 1),
        ("a field that is not a number", bad_number, 1),
    ] {
        let d = copy_of(&whole, &tmp.path().join(name.replace(' ', "-")));
        std::fs::write(d.join("robots.csv"), &damaged).unwrap();
        let out = resume(&p, &d, false).unwrap();
        assert!(
            out.ran >= at_least && out.ran == out.repaired.len(),
            "{name}: {out:?}"
        );
        assert!(
            out.repaired.iter().all(|(_, why)| why.contains("robots.csv")),
            "{name}: {:?}",
            out.repaired
        );
        for f in ["runs.csv", "robots.csv"] {
            assert_eq!(
                std::fs::read_to_string(whole.join(f)).unwrap(),
                std::fs::read_to_string(d.join(f)).unwrap(),
                "{name}: {f}"
            );
        }
        assert!(
            forage_lab::engine::results::Manifest::read(&d).unwrap().complete,
            "{name}"
        );
    }
}

/// Without a readable manifest the plan cannot be checked: resume refuses
/// unless told --force, and merge refuses a folder with damaged rows.
#[test]
fn resume_without_a_readable_manifest_needs_force() {
    let tmp = tempfile::tempdir().unwrap();
    let (p, whole) = finished(tmp.path());
    for (name, manifest) in [
        ("deleted", None),
        ("unparseable", Some("{\"program\": \"forage\", ")),
    ] {
        let d = copy_of(&whole, &tmp.path().join(name));
        match manifest {
            None => std::fs::remove_file(d.join("manifest.json")).unwrap(),
            Some(t) => std::fs::write(d.join("manifest.json"), t).unwrap(),
        }
        let e = resume(&p, &d, false).unwrap_err();
        assert!(
            e.contains("cannot resume") && e.contains("manifest.json") && e.contains("--force"),
            "{name}: {e}"
        );
        let out = resume(&p, &d, true).unwrap();
        assert_eq!((out.already_done, out.ran), (8, 0), "{name}");
        assert!(forage_lab::engine::results::Manifest::read(&d).unwrap().complete);
    }
    // An edited base scenario is a different plan: refused, not mixed in.
    let edited = parse_sweep(
        &SWEEP.replace("max_time = 20.0", "max_time = 25.0"),
        "tiny.toml",
        None,
    )
    .unwrap();
    let e = resume(&edited, &whole, false).unwrap_err();
    assert!(e.contains("different plan"), "{e}");
    // Merge refuses a folder whose rows are damaged.
    let d = copy_of(&whole, &tmp.path().join("to-merge"));
    let robots = std::fs::read(d.join("robots.csv")).unwrap();
    std::fs::write(d.join("robots.csv"), &robots[..robots.len() - 5]).unwrap();
    let e = exec::merge(&[d], &tmp.path().join("merged"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("damaged or missing rows") && e.contains("--resume"),
        "{e}"
    );
}
