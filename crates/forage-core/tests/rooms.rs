//! forage-core's rooms stay rooms: no import circle of more than two files
//! (a module and its parent may name each other; three files that go round
//! cannot be read one at a time), and no file over 700 lines.
//!
//! An import is any path the code names: a `use` declaration or a path
//! written in the code (`crate::world::World`, `super::scratch::Pool`,
//! `pass::run` for a child module), resolved to the file of the longest
//! module prefix. A `pub use` of a file's own child module (a room's
//! `mod.rs` listing what its files hold) is the room's index, not an
//! import; a file's inline `#[cfg(test)] mod tests` is left out.

use std::collections::{BTreeMap, BTreeSet, VecDeque};
use std::fs;
use std::path::Path;

const MAX_LINES: usize = 700;

/// Every `.rs` file under `dir`, by its path relative to `dir` (with `/`).
fn sources(dir: &Path) -> BTreeMap<String, String> {
    fn walk(dir: &Path, base: &Path, out: &mut BTreeMap<String, String>) {
        for e in fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, base, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let rel = p.strip_prefix(base).unwrap().to_string_lossy().replace('\\', "/");
                out.insert(rel, fs::read_to_string(&p).unwrap());
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

fn core_src() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// The module path of a file: `lib.rs` -> [], `a/mod.rs` and `a.rs` ->
/// [a], `a/b.rs` -> [a, b].
fn module_of(file: &str) -> Vec<String> {
    let mut parts: Vec<String> = file
        .trim_end_matches(".rs")
        .split('/')
        .map(str::to_string)
        .collect();
    if matches!(parts.last().map(String::as_str), Some("mod" | "lib")) {
        parts.pop();
    }
    parts
}

/// The code of a file without `//` comments, string and char literals.
fn code(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let c: Vec<char> = text.chars().collect();
    let mut i = 0;
    while i < c.len() {
        match c[i] {
            '/' if c.get(i + 1) == Some(&'/') => {
                while i < c.len() && c[i] != '\n' {
                    i += 1;
                }
            }
            '"' => {
                i += 1;
                while i < c.len() && c[i] != '"' {
                    i += if c[i] == '\\' { 2 } else { 1 };
                }
                i += 1;
            }
            // '"' and '\'' (a lifetime `'a` is left as it is).
            '\'' if c.get(i + 2) == Some(&'\'') => i += 3,
            '\'' if c.get(i + 1) == Some(&'\\') && c.get(i + 3) == Some(&'\'') => i += 4,
            ch => {
                out.push(ch);
                i += 1;
            }
        }
    }
    without_inline_tests(&out)
}

/// `code` without its `#[cfg(test)] mod name { .. }` blocks: a file's own
/// tests may reach anywhere in the crate.
fn without_inline_tests(code: &str) -> String {
    let mut out = String::new();
    let mut rest = code;
    while let Some(i) = rest.find("#[cfg(test)]") {
        let after = rest[i + 12..].trim_start();
        let block = after.starts_with("mod ")
            && after
                .split(['{', ';'])
                .next()
                .is_some_and(|h| after[h.len()..].starts_with('{'));
        if !block {
            out.push_str(&rest[..i + 12]);
            rest = &rest[i + 12..];
            continue;
        }
        out.push_str(&rest[..i]);
        let open = rest.len() - after.len() + after.find('{').unwrap();
        let mut depth = 0;
        let mut end = rest.len();
        for (j, ch) in rest[open..].char_indices() {
            match ch {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = open + j + 1;
                        break;
                    }
                }
                _ => {}
            }
        }
        rest = &rest[end..];
    }
    out.push_str(rest);
    out
}

/// `a::{b, c::{d, e}}` -> `a::b`, `a::c::d`, `a::c::e` (an `as` rename dropped).
fn expand(tree: &str) -> Vec<String> {
    let tree = tree.trim();
    let Some(open) = tree.find('{') else {
        return vec![tree.split(" as ").next().unwrap().trim().to_string()];
    };
    let prefix = tree[..open].trim().trim_end_matches("::");
    let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
    let (mut parts, mut depth, mut cur) = (Vec::new(), 0, String::new());
    for c in inner.chars() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(std::mem::take(&mut cur));
                continue;
            }
            _ => {}
        }
        cur.push(c);
    }
    parts.push(cur);
    let mut out = Vec::new();
    for p in parts.iter().map(|p| p.trim()).filter(|p| !p.is_empty()) {
        for e in expand(p) {
            out.push(match prefix.is_empty() {
                true => e,
                false => format!("{prefix}::{e}"),
            });
        }
    }
    out
}

fn is_word(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// The `use` declarations of `code` as (is `pub`, tree), and the code with
/// them taken out.
fn uses(code: &str) -> (Vec<(bool, String)>, String) {
    let (mut found, mut rest) = (Vec::new(), String::new());
    let mut i = 0;
    while let Some(j) = code[i..].find("use ").map(|j| i + j) {
        let before = code[..j].chars().next_back();
        if before.is_some_and(is_word) {
            rest.push_str(&code[i..j + 4]);
            i = j + 4;
            continue;
        }
        let end = code[j..].find(';').map_or(code.len(), |e| j + e);
        let head = code[..j].trim_end();
        let public = head.ends_with("pub")
            || head.ends_with(')') && head.rsplit("pub").next().is_some_and(|s| s.starts_with('('));
        found.push((public, code[j + 4..end].to_string()));
        rest.push_str(&code[i..j]);
        i = (end + 1).min(code.len());
    }
    rest.push_str(&code[i..]);
    (found, rest)
}

/// Every path of two or more segments written in `code` (`a::b::C`).
fn paths(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    let b = code.as_bytes();
    let mut i = 0;
    while i < b.len() {
        let c = b[i] as char;
        let starts = is_word(c) && (i == 0 || !(is_word(b[i - 1] as char) || b[i - 1] == b':'));
        if !starts {
            i += 1;
            continue;
        }
        let mut j = i;
        loop {
            while j < b.len() && is_word(b[j] as char) {
                j += 1;
            }
            if b[j..].starts_with(b"::") && j + 2 < b.len() && is_word(b[j + 2] as char) {
                j += 2;
            } else {
                break;
            }
        }
        let p = &code[i..j];
        if p.contains("::") {
            out.push(p.to_string());
        }
        i = j.max(i + 1);
    }
    out
}

/// The files each file imports from (see the module doc).
fn imports(files: &BTreeMap<String, String>) -> BTreeMap<String, BTreeSet<String>> {
    let modules: BTreeMap<Vec<String>, &String> = files.keys().map(|f| (module_of(f), f)).collect();
    let resolve = |segs: &[String]| -> Option<&String> {
        (1..=segs.len())
            .rev()
            .find_map(|n| modules.get(&segs[..n]).copied())
    };
    let mut out = BTreeMap::new();
    for (file, text) in files {
        let me = module_of(file);
        let code = code(text);
        let (decls, rest) = uses(&code);
        // Child modules: `mod name;` (with any `pub`, `#[cfg(..)]` before).
        let children: BTreeSet<String> = code
            .lines()
            .filter_map(|l| {
                let l = l.trim().strip_suffix(';')?;
                let (_, name) = l.rsplit_once("mod ")?;
                let head = l[..l.len() - name.len() - 4].trim();
                let head_ok =
                    head.is_empty() || head.ends_with("pub") || head.ends_with(')') || head.ends_with(']');
                (head_ok && !name.is_empty() && name.chars().all(is_word)).then(|| name.to_string())
            })
            .collect();
        let mut named: Vec<(bool, String)> = Vec::new();
        for (public, tree) in decls {
            named.extend(expand(&tree).into_iter().map(|p| (public, p)));
        }
        named.extend(paths(&rest).into_iter().map(|p| (false, p)));
        let mut to = BTreeSet::new();
        for (public, path) in named {
            let mut segs: Vec<String> = path.split("::").map(|s| s.trim().to_string()).collect();
            match segs[0].as_str() {
                "crate" => {
                    segs.remove(0);
                }
                "super" => {
                    let mut base = me.clone();
                    while segs.first().is_some_and(|s| s == "super") {
                        base.pop();
                        segs.remove(0);
                    }
                    base.extend(segs);
                    segs = base;
                }
                "self" => segs = me.iter().cloned().chain(segs.into_iter().skip(1)).collect(),
                s if children.contains(s) => {
                    if public {
                        continue;
                    }
                    segs = me.iter().cloned().chain(segs).collect();
                }
                _ => continue,
            }
            if let Some(t) = resolve(&segs) {
                if t != file {
                    to.insert(t.clone());
                }
            }
        }
        out.insert(file.clone(), to);
    }
    out
}

/// Circles of more than two files, each as the files in order.
fn long_circles(edges: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    // Strongly connected groups (Tarjan).
    struct T<'a> {
        edges: &'a BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        groups: Vec<Vec<&'a str>>,
    }
    fn visit<'a>(t: &mut T<'a>, v: &'a str) {
        let n = t.index.len();
        t.index.insert(v, n);
        t.low.insert(v, n);
        t.stack.push(v);
        for w in t.edges.get(v).into_iter().flatten() {
            let w = w.as_str();
            if !t.index.contains_key(w) {
                visit(t, w);
                let lw = t.low[w];
                let lv = t.low.get_mut(v).unwrap();
                *lv = (*lv).min(lw);
            } else if t.stack.contains(&w) {
                let iw = t.index[w];
                let lv = t.low.get_mut(v).unwrap();
                *lv = (*lv).min(iw);
            }
        }
        if t.low[v] == t.index[v] {
            let mut g = Vec::new();
            while let Some(w) = t.stack.pop() {
                g.push(w);
                if w == v {
                    break;
                }
            }
            t.groups.push(g);
        }
    }
    let mut t = T {
        edges,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        groups: Vec::new(),
    };
    for v in edges.keys() {
        if !t.index.contains_key(v.as_str()) {
            visit(&mut t, v);
        }
    }
    let has = |a: &str, b: &str| edges.get(a).is_some_and(|s| s.contains(b));
    let mut out = Vec::new();
    for g in t.groups.iter().filter(|g| g.len() > 2) {
        let inside: BTreeSet<&str> = g.iter().copied().collect();
        // A group whose every arrow goes both ways and whose pairs form a
        // tree has only two-file circles; anything else has a longer one.
        let shortest = |from: &str, to: &str, both_ways_only: bool| -> Option<Vec<String>> {
            let mut prev: BTreeMap<&str, &str> = BTreeMap::new();
            let mut queue = VecDeque::from([from]);
            while let Some(u) = queue.pop_front() {
                if u == to {
                    let mut p = vec![to.to_string()];
                    let mut c = to;
                    while c != from {
                        c = prev[c];
                        p.push(c.to_string());
                    }
                    p.reverse();
                    return Some(p);
                }
                for w in edges[u].iter().map(String::as_str) {
                    if inside.contains(w) && !prev.contains_key(w) && w != from {
                        if both_ways_only && (u, w) == (from, to) {
                            continue;
                        }
                        prev.insert(w, u);
                        queue.push_back(w);
                    }
                }
            }
            None
        };
        let one_way = g.iter().find_map(|&u| {
            edges[u]
                .iter()
                .map(String::as_str)
                .find(|&v| inside.contains(v) && !has(v, u))
                .map(|v| (u, v))
        });
        if let Some((u, v)) = one_way {
            // u -> v, and v back to u in two or more steps.
            let mut c = shortest(v, u, false).unwrap();
            c.insert(0, u.to_string());
            out.push(c);
            continue;
        }
        // Every arrow both ways: a pair closing a loop of pairs.
        let mut pairs: Vec<(&str, &str)> = Vec::new();
        for &u in g {
            for v in edges[u].iter().map(String::as_str) {
                if inside.contains(v) && u < v {
                    pairs.push((u, v));
                }
            }
        }
        if pairs.len() >= g.len() {
            if let Some((u, mut c)) = pairs
                .iter()
                .find_map(|&(u, v)| shortest(u, v, true).map(|c| (u, c)))
            {
                c.push(u.to_string());
                out.push(c);
            }
        }
    }
    // Each circle from its first file in name order.
    for c in &mut out {
        c.pop();
        let first = (0..c.len()).min_by_key(|&i| c[i].clone()).unwrap_or(0);
        c.rotate_left(first);
        c.push(c[0].clone());
    }
    out
}

fn files(list: &[(&str, &str)]) -> BTreeMap<String, String> {
    list.iter().map(|(f, t)| (f.to_string(), t.to_string())).collect()
}

#[test]
fn the_checker_sees_imports_and_circles() {
    // A room whose files name their parent and each other in a ring.
    let ring = files(&[
        ("lib.rs", "pub mod a;\npub mod b;\npub mod c;"),
        ("a.rs", "use crate::b::{Thing, other::{X}};\nfn f() {}"),
        ("b.rs", "pub struct Thing;\nfn g() -> crate::c::Y { todo }"),
        (
            "c.rs",
            "// use crate::a::Z; (a comment)\nconst S: &str = \"crate::a::Z\";\nconst Q: char = '\"';\nfn h() { super::a::f() }\n#[cfg(test)]\nmod tests {\n    use crate::b::Thing;\n}",
        ),
    ]);
    let e = imports(&ring);
    assert_eq!(e["a.rs"], BTreeSet::from(["b.rs".to_string()]));
    assert_eq!(e["b.rs"], BTreeSet::from(["c.rs".to_string()]));
    assert_eq!(e["c.rs"], BTreeSet::from(["a.rs".to_string()]));
    assert_eq!(
        long_circles(&e),
        vec![vec![
            "a.rs".to_string(),
            "b.rs".into(),
            "c.rs".into(),
            "a.rs".into()
        ]]
    );
    // A folder room: its index re-exports its files, which name the
    // parent's items; the parent calls one of them. Only two-file circles.
    let room = files(&[
        ("lib.rs", "pub mod w;"),
        (
            "w/mod.rs",
            "mod build;\nmod home;\npub use home::Home;\npub struct World;\nfn f() { build::new() }",
        ),
        ("w/home.rs", "use super::World;\npub struct Home;"),
        ("w/build.rs", "use super::World;\npub(super) fn new() {}"),
    ]);
    let e = imports(&room);
    assert_eq!(e["w/mod.rs"], BTreeSet::from(["w/build.rs".to_string()]));
    assert_eq!(e["w/build.rs"], BTreeSet::from(["w/mod.rs".to_string()]));
    assert!(long_circles(&e).is_empty(), "{:?}", long_circles(&e));
    // ... until the file the parent calls names a sibling that names the
    // parent: build -> home -> mod -> build.
    let mut e = e;
    e.get_mut("w/build.rs").unwrap().insert("w/home.rs".into());
    assert_eq!(
        long_circles(&e),
        vec![vec![
            "w/build.rs".to_string(),
            "w/home.rs".into(),
            "w/mod.rs".into(),
            "w/build.rs".into()
        ]]
    );
    // Three files naming each other both ways, in a triangle.
    let tri: BTreeMap<String, BTreeSet<String>> = [("a", ["b", "c"]), ("b", ["a", "c"]), ("c", ["a", "b"])]
        .iter()
        .map(|(k, v)| (k.to_string(), v.iter().map(|s| s.to_string()).collect()))
        .collect();
    assert_eq!(long_circles(&tri).len(), 1);
    assert_eq!(long_circles(&tri)[0].len(), 4);
}

#[test]
fn no_import_circle_in_forage_core_has_more_than_two_files() {
    let files = sources(&core_src());
    let edges = imports(&files);
    // The checker reads this crate: the step names its phases' files.
    assert!(edges["step/mod.rs"].contains("step/pass.rs"));
    assert!(edges["step/pass.rs"].contains("step/moves.rs"));
    let circles = long_circles(&edges);
    assert!(
        circles.is_empty(),
        "import circles of more than two files in crates/forage-core/src:\n{}",
        circles
            .iter()
            .map(|c| c.join(" -> "))
            .collect::<Vec<_>>()
            .join("\n")
    );
}

#[test]
fn no_forage_core_file_is_over_700_lines() {
    let files = sources(&core_src());
    assert!(files.len() > 40, "read {} files", files.len());
    let long: Vec<String> = files
        .iter()
        .map(|(f, t)| (f, t.lines().count()))
        .filter(|(_, n)| *n > MAX_LINES)
        .map(|(f, n)| format!("{f}: {n} lines"))
        .collect();
    assert!(
        long.is_empty(),
        "forage-core files over {MAX_LINES} lines (split them into rooms):\n{}",
        long.join("\n")
    );
}
