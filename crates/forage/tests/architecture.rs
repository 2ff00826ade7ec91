//! docs/architecture.md stays true: its crate table names every workspace
//! member with exactly the dependencies of its Cargo.toml, and each rooms
//! table (`| room | job | uses |`) lists every room of its crate with
//! exactly the rooms its code names.

use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn doc() -> String {
    fs::read_to_string(root().join("docs/architecture.md")).expect("docs/architecture.md")
}

/// The cells of a table row (`| a | b |` -> ["a", "b"]), or None.
fn cells(line: &str) -> Option<Vec<String>> {
    let row = line.trim().strip_prefix('|')?.strip_suffix('|')?;
    Some(row.split('|').map(|c| c.trim().to_string()).collect())
}

/// `a, b (note, more), c` -> the items, commas inside parentheses kept.
fn items(cell: &str) -> Vec<String> {
    let (mut out, mut cur, mut depth) = (Vec::new(), String::new(), 0);
    for ch in cell.chars() {
        match ch {
            '(' => depth += 1,
            ')' => depth -= 1,
            ',' if depth == 0 => {
                out.push(cur.trim().to_string());
                cur.clear();
                continue;
            }
            _ => {}
        }
        cur.push(ch);
    }
    if !cur.trim().is_empty() {
        out.push(cur.trim().to_string());
    }
    out
}

/// A dependency as the doc writes it: `name (note)`; optional when the
/// note starts with "optional".
fn dependency(item: &str) -> (String, bool) {
    let (name, note) = match item.split_once('(') {
        Some((n, rest)) => (n, rest.trim_end_matches(')')),
        None => (item, ""),
    };
    (
        name.trim().trim_matches('`').to_string(),
        note.trim_start().starts_with("optional"),
    )
}

#[test]
fn the_crate_table_lists_every_member_with_its_real_dependencies() {
    let doc = doc();
    let section = &doc[doc.find("## Crates\n").expect("a Crates section")..];
    let section = &section[..section[3..].find("\n## ").map_or(section.len(), |i| i + 3)];
    let workspace: toml::Table =
        toml::from_str(&fs::read_to_string(root().join("Cargo.toml")).unwrap()).unwrap();
    let members: BTreeSet<String> = workspace["workspace"]["members"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m.as_str().unwrap().to_string())
        .collect();
    let mut rows = BTreeSet::new();
    let mut problems = Vec::new();
    for line in section.lines() {
        let Some(c) = cells(line) else { continue };
        let Some(krate) = c[0].strip_prefix('`').and_then(|s| s.strip_suffix('`')) else {
            continue;
        };
        if !krate.starts_with("crates/") {
            continue;
        }
        assert!(rows.insert(krate.to_string()), "{krate} has two rows");
        let Ok(text) = fs::read_to_string(root().join(krate).join("Cargo.toml")) else {
            problems.push(format!("{krate}: a row for a crate that does not exist"));
            continue;
        };
        let manifest: toml::Table = toml::from_str(&text).unwrap();
        // [dependencies] and any [target.'cfg(..)'.dependencies].
        let mut real = BTreeSet::new();
        let mut tables = vec![manifest.get("dependencies")];
        if let Some(targets) = manifest.get("target").and_then(|t| t.as_table()) {
            tables.extend(targets.values().map(|t| t.get("dependencies")));
        }
        for deps in tables.into_iter().flatten() {
            for (name, spec) in deps.as_table().unwrap() {
                let optional = spec.get("optional").and_then(|o| o.as_bool()) == Some(true);
                real.insert((name.clone(), optional));
            }
        }
        let stated: BTreeSet<(String, bool)> = items(&c[2]).iter().map(|i| dependency(i)).collect();
        for (name, optional) in real.difference(&stated) {
            problems.push(format!(
                "{krate}: Cargo.toml has {name}{}, the table does not",
                if *optional { " (optional)" } else { "" }
            ));
        }
        for (name, optional) in stated.difference(&real) {
            problems.push(format!(
                "{krate}: the table says {name}{}, Cargo.toml does not",
                if *optional { " (optional)" } else { "" }
            ));
        }
    }
    for m in members.difference(&rows) {
        problems.push(format!("{m}: a workspace member without a row"));
    }
    for r in rows.difference(&members) {
        problems.push(format!("{r}: a row for a crate that is not a workspace member"));
    }
    assert!(
        problems.is_empty(),
        "docs/architecture.md:\n{}",
        problems.join("\n")
    );
}

/// The Rust source of `path` without `//` comments (so prose that mentions
/// `crate::x` is not an arrow).
fn code(path: &Path) -> String {
    fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| l.find("//").map_or(l, |i| &l[..i]))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The names after `prefix::` in `text`: `prefix::a::b` gives `a`, and
/// `prefix::{a, b::c}` gives `a` and `b`.
fn named_after(text: &str, prefix: &str) -> BTreeSet<String> {
    let word = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect()
    };
    let mut out = BTreeSet::new();
    let pat = format!("{prefix}::");
    let mut rest = text;
    while let Some(i) = rest.find(&pat) {
        rest = &rest[i + pat.len()..];
        if let Some(list) = rest.strip_prefix('{') {
            let end = list.find('}').unwrap_or(list.len());
            for part in list[..end].split(',') {
                out.insert(word(part.trim()));
            }
        } else {
            out.insert(word(rest));
        }
    }
    out.remove("");
    out
}

/// Every `.rs` file at or under `p`.
fn rust_files(p: &Path) -> Vec<PathBuf> {
    if p.is_file() {
        return vec![p.to_path_buf()];
    }
    let mut v = Vec::new();
    for e in fs::read_dir(p).unwrap() {
        let e = e.unwrap().path();
        if e.is_dir() {
            v.extend(rust_files(&e));
        } else if e.extension().is_some_and(|x| x == "rs") {
            v.push(e);
        }
    }
    v.sort();
    v
}

/// The rooms of a folder: `name.rs` files and `name/` folders with a
/// `mod.rs`, as the doc writes them (with `prefix` before them).
fn rooms_in(dir: &Path, prefix: &str, skip: &[&str]) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for e in fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        if p.is_dir() && p.join("mod.rs").exists() {
            out.insert(format!("{prefix}{name}/"));
        } else if name.ends_with(".rs") && !skip.contains(&name.as_str()) {
            out.insert(format!("{prefix}{name}"));
        }
    }
    out
}

/// A room's module name: `draw/` -> `draw`, `replay/format.rs` -> `format`.
fn module_of(room: &str) -> String {
    room.trim_end_matches('/')
        .rsplit('/')
        .next()
        .unwrap()
        .trim_end_matches(".rs")
        .to_string()
}

#[test]
fn every_rooms_table_lists_every_room_with_the_rooms_it_uses() {
    let doc = doc();
    // (source folder, room, uses) from every `| room | job | uses |` table;
    // the folder is the backticked path in the heading above the table.
    let mut rows: Vec<(String, String, BTreeSet<String>)> = Vec::new();
    let (mut src, mut in_table) = (None::<String>, false);
    for line in doc.lines() {
        if line.starts_with("## ") || line.starts_with("### ") {
            src = line
                .split('`')
                .nth(1)
                .filter(|p| p.starts_with("crates/"))
                .map(str::to_string);
            in_table = false;
            continue;
        }
        let Some(c) = cells(line) else {
            in_table = false;
            continue;
        };
        if c.len() == 3 && c[0] == "room" && c[2] == "uses" {
            assert!(
                src.is_some(),
                "a rooms table needs a heading naming `crates/NAME/src` above it: {line}"
            );
            in_table = true;
            continue;
        }
        if !in_table || c[0].starts_with("---") {
            continue;
        }
        let dir = src.clone().unwrap();
        let room = c[0].trim_matches('`').to_string();
        let uses = items(&c[2])
            .iter()
            .map(|u| u.trim_matches('`').to_string())
            .collect();
        rows.push((dir, room, uses));
    }
    assert!(
        rows.iter().any(|(d, _, _)| d == "crates/forage-view/src"),
        "no rooms table for forage-view"
    );
    let mut problems = Vec::new();
    let dirs: BTreeSet<String> = rows.iter().map(|(d, _, _)| d.clone()).collect();
    for dir in &dirs {
        let base = root().join(dir);
        let listed: BTreeSet<String> = rows
            .iter()
            .filter(|(d, _, _)| d == dir)
            .map(|(_, r, _)| r.clone())
            .collect();
        // Every room of the crate, and of every folder room, has a row.
        let top = rooms_in(&base, "", &["lib.rs", "main.rs"]);
        let mut all = top.clone();
        for folder in top.iter().filter(|r| r.ends_with('/')) {
            all.extend(rooms_in(&base.join(folder), folder, &["mod.rs"]));
        }
        for r in all.difference(&listed) {
            problems.push(format!("{dir}: room {r} has no row"));
        }
        for r in listed.difference(&all) {
            problems.push(format!("{dir}: a row for {r}, which is not a room there"));
        }
        // The arrows.
        for (_, room, uses) in rows.iter().filter(|(d, r, _)| d == dir && all.contains(r)) {
            let (siblings, prefix, parent) = match room.trim_end_matches('/').rsplit_once('/') {
                None => (&top, "crate", String::new()),
                Some((p, _)) => (&all, "super", format!("{p}/")),
            };
            let by_module: Vec<(String, &String)> = siblings
                .iter()
                .filter(|r| r.starts_with(&parent) && !r[parent.len()..].trim_end_matches('/').contains('/'))
                .map(|r| (module_of(r), r))
                .collect();
            let mut named = BTreeSet::new();
            for f in rust_files(&base.join(room)) {
                for n in named_after(&code(&f), prefix) {
                    if let Some((_, r)) = by_module.iter().find(|(m, _)| *m == n) {
                        if *r != room {
                            named.insert((*r).clone());
                        }
                    }
                }
            }
            if &named != uses {
                problems.push(format!(
                    "{dir}: {room} uses {:?} in its code, the table says {:?}",
                    named, uses
                ));
            }
        }
    }
    assert!(
        problems.is_empty(),
        "docs/architecture.md:\n{}",
        problems.join("\n")
    );
}
