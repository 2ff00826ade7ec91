//! The output-path target: what stands at an output's path (nothing, a
//! file, a link, a folder, ...), which writer writes it, and what it
//! writes, all read from the mutant's bytes; then the promises of
//! `forage_scenario::output` are checked on the disk.
//!
//! An input is `[setup, writer, name, payload...]`:
//! - `setup` (mod [`SETUPS`]): what is at the path before the write;
//! - `writer` (mod 3): `write`, `write_with` whose producer writes the
//!   payload, `write_with` whose producer writes half and fails;
//! - `name` (mod [`NAMES`]): the file name (dashes, spaces, non-ASCII, one
//!   too long for the file system);
//! - the rest: the bytes to write.
//!
//! Promised, whatever the input: no panic; on success the path (through
//! its links) holds exactly the payload, a link at the path is still that
//! link, and nothing else in the folder changed; on failure the message is
//! one safe line that names the path as given (never a temporary file),
//! and nothing in the folder changed at all; no temporary file is left
//! either way.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// What stands at the output's path before it is written.
pub const SETUPS: &[&str] = &[
    "nothing",
    "a file",
    "a link to a file",
    "a dangling link",
    "a folder",
    "a link to a folder",
    "a path under a missing folder",
    "a path under a file",
    "a link loop",
    "a read-only file",
];

/// File names the output may have.
pub const NAMES: &[&str] = &[
    "out.csv",
    "-dash.csv",
    "spa ce.csv",
    "ünï.frg",
    ".hidden",
    "TOO_LONG",
];

/// The seeds: every setup with every writer and a few names and payloads.
pub fn seeds() -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    for s in 0..SETUPS.len() {
        for w in 0..3u8 {
            let name = (s + w as usize) % NAMES.len();
            let mut b = vec![s as u8, w, name as u8];
            b.extend_from_slice(b"t_s,robot\n0.1,3\n");
            out.push((format!("output-{s}-{w}.bin"), b));
        }
    }
    out
}

/// Runs one input (see the module doc); whether the write succeeded.
/// Panics on a broken promise.
pub fn target(bytes: &[u8]) -> bool {
    #[cfg(unix)]
    {
        run(bytes)
    }
    #[cfg(not(unix))]
    {
        let _ = bytes;
        false
    }
}

#[cfg(unix)]
fn run(bytes: &[u8]) -> bool {
    use std::os::unix::fs::{symlink, PermissionsExt};
    static CASE: AtomicU64 = AtomicU64::new(0);
    let dir = std::env::temp_dir().join(format!(
        "forage-fuzz-output-{}-{}",
        std::process::id(),
        CASE.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a scratch folder");
    let get = |i: usize| bytes.get(i).copied().unwrap_or(0) as usize;
    let setup = get(0) % SETUPS.len();
    let writer = get(1) % 3;
    let name = match NAMES[get(2) % NAMES.len()] {
        "TOO_LONG" => "x".repeat(300),
        n => n.to_string(),
    };
    let payload = bytes.get(3..).unwrap_or_default();
    let old: &[u8] = b"what was there before\n";
    let elsewhere = dir.join("target.csv");
    let path: PathBuf = match setup {
        0 => dir.join(&name),
        1 | 9 => {
            let p = dir.join(&name);
            if std::fs::write(&p, old).is_ok() && setup == 9 {
                let _ = std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o444));
            }
            p
        }
        2 => {
            std::fs::write(&elsewhere, old).expect("the link's target");
            let p = dir.join(&name);
            let _ = symlink("target.csv", &p);
            p
        }
        3 => {
            let p = dir.join(&name);
            let _ = symlink("missing.csv", &p);
            p
        }
        4 => {
            let p = dir.join(&name);
            let _ = std::fs::create_dir(&p);
            p
        }
        5 => {
            std::fs::create_dir(dir.join("sub")).expect("a folder");
            let p = dir.join(&name);
            let _ = symlink("sub", &p);
            p
        }
        6 => dir.join("missing").join(&name),
        7 => {
            std::fs::write(&elsewhere, old).expect("a file");
            elsewhere.join(&name)
        }
        _ => {
            let p = dir.join(&name);
            let _ = symlink("loop-b", &p);
            let _ = symlink(&name, dir.join("loop-b"));
            p
        }
    };
    let before = snapshot(&dir);
    let link_before = std::fs::read_link(&path).ok();
    let r = match writer {
        0 => forage_scenario::output::write(&path, payload),
        1 => forage_scenario::output::write_with(&path, |tmp| {
            std::fs::write(tmp, payload).map_err(|e| e.to_string())
        }),
        _ => forage_scenario::output::write_with(&path, |tmp| {
            let _ = std::fs::write(tmp, &payload[..payload.len() / 2]);
            Err("the producer failed half-way".into())
        }),
    };
    let after = snapshot(&dir);
    let outcome = match &r {
        Ok(()) => {
            assert!(writer != 2, "a failed producer reported success");
            let written = std::fs::read(&path)
                .unwrap_or_else(|e| panic!("{}: written but unreadable: {e}", SETUPS[setup]));
            assert!(
                written == payload,
                "{}: the path does not hold what was written",
                SETUPS[setup]
            );
            assert_eq!(
                std::fs::read_link(&path).ok(),
                link_before,
                "{}: the link at the path was replaced",
                SETUPS[setup]
            );
            // Only the written file (the path, or its link's target) changed.
            let written_at = std::fs::canonicalize(&path).expect("the written file");
            for (p, (kind, content)) in &before {
                if std::fs::canonicalize(p).ok().as_ref() == Some(&written_at) {
                    continue;
                }
                assert_eq!(
                    after.get(p),
                    Some(&(*kind, content.clone())),
                    "{}: {} changed",
                    SETUPS[setup],
                    p.display()
                );
            }
            true
        }
        Err(e) => {
            let line = e.to_string();
            assert!(
                !line.contains('\n') && !line.chars().any(forage_core::text::is_unsafe),
                "{}: an output error that is not one safe line: {line:?}",
                SETUPS[setup]
            );
            assert_eq!(
                e.path,
                path.display().to_string(),
                "{}: the error names another path: {line}",
                SETUPS[setup]
            );
            assert!(
                !line.contains(".tmp"),
                "{}: the error names a temporary file: {line}",
                SETUPS[setup]
            );
            assert!(
                before == after,
                "{}: a failed write changed the folder: {line}",
                SETUPS[setup]
            );
            false
        }
    };
    // No temporary file is left beside the output, whatever happened.
    for p in after.keys() {
        let n = p
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        assert!(
            !n.contains(".tmp"),
            "{}: a temporary file was left: {n}",
            SETUPS[setup]
        );
    }
    let _ = std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o644));
    let _ = std::fs::remove_dir_all(&dir);
    outcome
}

/// Every entry under `dir` (not following links): its kind and, for a file,
/// its bytes; for a link, where it points.
#[cfg(unix)]
fn snapshot(dir: &Path) -> std::collections::BTreeMap<PathBuf, (char, Vec<u8>)> {
    let mut out = std::collections::BTreeMap::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        let Ok(rd) = std::fs::read_dir(&d) else { continue };
        for e in rd.flatten() {
            let p = e.path();
            let Ok(m) = std::fs::symlink_metadata(&p) else {
                continue;
            };
            let entry = if m.file_type().is_symlink() {
                (
                    'l',
                    std::fs::read_link(&p)
                        .map(|t| t.into_os_string().into_encoded_bytes())
                        .unwrap_or_default(),
                )
            } else if m.is_dir() {
                todo.push(p.clone());
                ('d', Vec::new())
            } else {
                ('f', std::fs::read(&p).unwrap_or_default())
            };
            out.insert(p, entry);
        }
    }
    out
}
