//! The documentation says what the program does: docs/README.md indexes
//! every document in docs/, every relative link in the docs and the README
//! leads to a file, and every sample output marked
//! `<!-- output of: forage ARGS -->` is what that command prints.
//!
//! A marked block follows its marker (a blank line between is allowed);
//! the command runs in a temporary folder holding the files of
//! `tests/docs/` (the sample's scenario and sweep files), and each line the
//! block shows must be the next line of the output (stdout, then stderr),
//! except that a line `...` (any indentation) stands for any number of
//! lines, and blank lines that end the output are not shown. When a change of output is intended,
//! `UPDATE_DOCS=1 cargo test -p forage --test docs` rewrites the blocks
//! (keeping their `...` lines where the output still has lines to skip).

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn docs() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    v.sort();
    v
}

#[test]
fn the_docs_index_lists_every_document() {
    let index = std::fs::read_to_string(root().join("docs/README.md")).expect("docs/README.md");
    let mut missing = Vec::new();
    for p in docs() {
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        if name != "README.md" && !index.contains(&format!("]({name})")) {
            missing.push(name);
        }
    }
    assert!(
        missing.is_empty(),
        "docs/README.md has no row for {missing:?}: add a line saying what each covers"
    );
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    assert!(
        readme.contains("(docs/README.md)"),
        "the README links the docs index"
    );
}

/// `](target)` links that are not URLs or anchors, with the line they are on.
fn links(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let mut rest = line;
        while let Some(at) = rest.find("](") {
            rest = &rest[at + 2..];
            let Some(end) = rest.find(')') else { break };
            let target = rest[..end].split('#').next().unwrap_or("");
            if !target.is_empty() && !target.contains("://") && !target.starts_with("mailto:") {
                out.push((i + 1, target.to_string()));
            }
            rest = &rest[end..];
        }
    }
    out
}

#[test]
fn every_relative_link_leads_to_a_file() {
    let mut files = docs();
    files.push(root().join("README.md"));
    let mut broken = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let dir = f.parent().unwrap();
        for (line, target) in links(&text) {
            if !dir.join(&target).exists() {
                broken.push(format!("{}:{line}: {target}", f.display()));
            }
        }
    }
    assert!(broken.is_empty(), "links to nothing:\n{}", broken.join("\n"));
}

/// One marked sample: the command's arguments and where its block's body is.
struct Sample {
    args: Vec<String>,
    line: usize,
    open: usize,
    close: usize,
}

const MARK: &str = "<!-- output of: forage ";

fn samples(text: &str) -> Vec<Sample> {
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(at) = text[from..].find(MARK) {
        let start = from + at + MARK.len();
        let end = start + text[start..].find("-->").expect("a marker ends with -->");
        let args = split(text[start..end].trim());
        let after = end + 3;
        let rest = &text[after..];
        let fence = rest.trim_start_matches(['\n', ' ']);
        assert!(
            fence.starts_with("```text\n"),
            "a ```text block follows the marker `{}`",
            &text[start..end]
        );
        let open = after + (rest.len() - fence.len()) + "```text\n".len();
        let close = open + text[open..].find("```\n").expect("the block is closed");
        out.push(Sample {
            args,
            line: text[..from + at].lines().count() + 1,
            open,
            close,
        });
        from = close;
    }
    out
}

/// Splits a command line at spaces, keeping "double-quoted" words whole.
fn split(s: &str) -> Vec<String> {
    let (mut words, mut cur, mut quoted) = (Vec::new(), String::new(), false);
    for c in s.chars() {
        match c {
            '"' => quoted = !quoted,
            ' ' if !quoted => {
                if !cur.is_empty() {
                    words.push(std::mem::take(&mut cur));
                }
            }
            c => cur.push(c),
        }
    }
    if !cur.is_empty() {
        words.push(cur);
    }
    words
}

fn is_elision(line: &str) -> bool {
    line.trim() == "..."
}

/// Whether `shown` (with `...` lines) matches `output`.
fn matches(shown: &[&str], output: &[&str]) -> bool {
    match shown.split_first() {
        None => output.is_empty(),
        Some((s, rest)) if is_elision(s) => (0..=output.len()).any(|k| matches(rest, &output[k..])),
        Some((s, rest)) => output.first() == Some(s) && matches(rest, &output[1..]),
    }
}

/// The block to write for `output`: the shown lines' elisions kept where
/// they still skip lines, every other line from the output.
fn rewrite(shown: &[&str], output: &[&str]) -> String {
    // Keep a leading run of output up to the first elision, then the tail
    // after the last one, as many lines as were shown there.
    let first = shown.iter().position(|l| is_elision(l));
    let text = match first {
        None => output.to_vec(),
        Some(i) => {
            let tail = shown.len() - 1 - shown.iter().rposition(|l| is_elision(l)).unwrap();
            let head = i.min(output.len());
            let tail = tail.min(output.len() - head);
            let mut v: Vec<&str> = output[..head].to_vec();
            v.push(shown[i]);
            v.extend_from_slice(&output[output.len() - tail..]);
            v
        }
    };
    text.join("\n") + "\n"
}

#[test]
fn documented_outputs_are_what_the_commands_print() {
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/docs");
    let mut files = docs();
    files.push(root().join("README.md"));
    let mut stale = Vec::new();
    let mut checked = 0;
    for f in files {
        let mut text = std::fs::read_to_string(&f).unwrap();
        let mut edits = Vec::new();
        for s in samples(&text) {
            let dir = std::env::temp_dir().join(format!("forage-docs-{}-{checked}", std::process::id()));
            let _ = std::fs::remove_dir_all(&dir);
            std::fs::create_dir_all(&dir).unwrap();
            for e in std::fs::read_dir(&fixtures).unwrap() {
                let p = e.unwrap().path();
                std::fs::copy(&p, dir.join(p.file_name().unwrap())).unwrap();
            }
            let o = Command::new(env!("CARGO_BIN_EXE_forage"))
                .args(&s.args)
                .current_dir(&dir)
                .env("NO_COLOR", "1")
                .output()
                .expect("forage runs");
            let _ = std::fs::remove_dir_all(&dir);
            checked += 1;
            let all = format!(
                "{}{}",
                String::from_utf8_lossy(&o.stdout),
                String::from_utf8_lossy(&o.stderr)
            );
            // (A blank line that ends the output is not shown.)
            let mut output: Vec<&str> = all.lines().collect();
            while output.last() == Some(&"") {
                output.pop();
            }
            let shown: Vec<&str> = text[s.open..s.close].lines().collect();
            if matches(&shown, &output) {
                continue;
            }
            if std::env::var_os("UPDATE_DOCS").is_some_and(|v| v == "1") {
                edits.push((s.open, s.close, rewrite(&shown, &output)));
                continue;
            }
            stale.push(format!(
                "{}:{}: `forage {}`\n--- the docs show:\n{}\n--- it prints:\n{all}",
                f.display(),
                s.line,
                s.args.join(" "),
                shown.join("\n")
            ));
        }
        if !edits.is_empty() {
            for (open, close, new) in edits.into_iter().rev() {
                text.replace_range(open..close, &new);
            }
            std::fs::write(&f, text).unwrap();
            eprintln!("{}: samples rewritten", f.display());
        }
    }
    assert!(checked >= 5, "the docs' samples are marked ({checked} found)");
    assert!(
        stale.is_empty(),
        "{}\n\nIf the change is intended: UPDATE_DOCS=1 cargo test -p forage --test docs",
        stale.join("\n\n")
    );
}

#[test]
fn elisions_skip_any_number_of_lines() {
    let out = ["a", "b", "c", "d"];
    assert!(matches(&["a", "...", "d"], &out));
    assert!(matches(&["a", "b", "c", "d"], &out));
    assert!(matches(&["...", "c", "d"], &out));
    assert!(matches(&["a", "  ...", "b", "c", "d"], &out));
    assert!(!matches(&["a", "c"], &out));
    assert!(!matches(&["a", "...", "e"], &out));
    assert!(!matches(&["a", "b"], &out));
    assert_eq!(rewrite(&["a", "...", "x"], &out), "a\n...\nd\n");
}
