//! The README's sample output is the program's real output: this test runs
//! the README's first command (`forage run`, the built-in default) and
//! compares the lines the README shows; the docs' figures of the default
//! mission (replay size, frames, steps) are checked the same way. When a
//! default changes on purpose,
//! `UPDATE_README=1 cargo test -p forage --test readme` rewrites them.

use std::process::Command;

const README: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md");
/// The sentence just before the block, which the block follows.
const INTRO: &str = "The first command prints";

/// The lines the README shows from `forage run`'s output: the header, the
/// table's head, its first two robots, the total, the completion time.
fn sample(output: &str) -> String {
    let lines: Vec<&str> = output.lines().collect();
    let find = |p: &str| {
        lines
            .iter()
            .position(|l| l.starts_with(p))
            .unwrap_or_else(|| panic!("no line starting with `{p}` in\n{output}"))
    };
    let head = find("Robot");
    let total = find("Total");
    let completion = find("Completion time:");
    let mut s = Vec::new();
    s.extend_from_slice(&lines[..head + 1]);
    s.extend(lines[head + 1..total].iter().take(2));
    s.push("  ...");
    s.push(lines[total]);
    s.push("");
    s.push(lines[completion]);
    s.push("...");
    s.join("\n") + "\n"
}

/// The README's text block after INTRO: (start, end) byte offsets of its body.
fn block(readme: &str) -> (usize, usize) {
    let at = readme
        .find(INTRO)
        .expect("the README introduces its sample output");
    let open = at + readme[at..].find("```text\n").expect("a ```text block follows") + "```text\n".len();
    let close = open + readme[open..].find("```\n").expect("the block is closed");
    (open, close)
}

#[test]
fn readme_sample_output_is_what_forage_run_prints() {
    let o = Command::new(env!("CARGO_BIN_EXE_forage"))
        .arg("run")
        .output()
        .expect("forage runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let want = sample(&String::from_utf8_lossy(&o.stdout));
    let readme = std::fs::read_to_string(README).expect("README.md");
    let (open, close) = block(&readme);
    let shown = &readme[open..close];
    if shown == want {
        return;
    }
    if std::env::var_os("UPDATE_README").is_some_and(|v| v == "1") {
        let new = format!("{}{want}{}", &readme[..open], &readme[close..]);
        std::fs::write(README, new).expect("README.md is writable");
        eprintln!("README.md: sample output rewritten");
        return;
    }
    panic!(
        "README.md's sample output is stale.\n--- README shows:\n{shown}--- `forage run` prints:\n{want}\
         If the change is intended, rewrite the block with\n  UPDATE_README=1 cargo test -p forage --test readme"
    );
}

/// `12345` as `12 345` (the replay table's style) or `12,345` (prose).
fn grouped(n: u64, sep: char) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i).is_multiple_of(3) {
            out.push(sep);
        }
        out.push(c);
    }
    out
}

/// Checks that the line of `file` containing `key` continues as `want`
/// from `key` on; with UPDATE_README=1 rewrites it. Returns a complaint.
fn check_line(file: &str, key: &str, want: &str) -> Option<String> {
    let path = format!("{}/../../{file}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{file}: {e}"));
    let line = text
        .lines()
        .find(|l| l.contains(key))
        .unwrap_or_else(|| panic!("{file} has no line with `{key}`"));
    let at = line.find(key).unwrap();
    if &line[at..] == want {
        return None;
    }
    if std::env::var_os("UPDATE_README").is_some_and(|v| v == "1") {
        let new_line = format!("{}{want}", &line[..at]);
        std::fs::write(&path, text.replacen(line, &new_line, 1)).unwrap();
        eprintln!("{file}: rewritten: {new_line}");
        return None;
    }
    Some(format!("{file}:\n  has:  {}\n  want: {want}", &line[at..]))
}

#[test]
fn docs_quote_the_default_missions_replay_and_steps() {
    let dir = std::env::temp_dir().join(format!("forage-readme-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (rec, page) = (dir.join("e4.frg"), dir.join("e4.html"));
    let o = Command::new(env!("CARGO_BIN_EXE_forage"))
        .args(["run", "-q", "--summary", "--record"])
        .arg(&rec)
        .arg("--html")
        .arg(&page)
        .output()
        .expect("forage runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary = String::from_utf8_lossy(&o.stdout).into_owned();
    let steps: u64 = summary
        .split(" steps of ")
        .next()
        .and_then(|s| s.rsplit('(').next())
        .and_then(|s| s.trim().parse().ok())
        .unwrap_or_else(|| panic!("no step count in\n{summary}"));
    let view = Command::new(env!("CARGO_BIN_EXE_forage"))
        .arg("view")
        .arg(&rec)
        .output()
        .expect("forage view runs");
    let view = String::from_utf8_lossy(&view.stdout).into_owned();
    let frames: u64 = view
        .split(" frames every")
        .next()
        .and_then(|s| s.rsplit(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no frame count in\n{view}"));
    let bytes = std::fs::metadata(&rec).unwrap().len();
    let page_bytes = std::fs::metadata(&page).unwrap().len();
    let kb = |b: u64| (b as f64 / 1000.0).round() as u64;
    let per_frame = (bytes as f64 / frames as f64).round() as u64;
    let problems: Vec<String> = [
        check_line(
            "docs/replay-format.md",
            "| default (`e4-homogeneous`",
            &format!(
                "| default (`e4-homogeneous`, 6 robots, 54 pucks), every step | {} | {} KB ({per_frame} bytes a frame) | {} KB |",
                grouped(frames, ' '),
                kb(bytes),
                kb(page_bytes)
            ),
        ),
        check_line(
            "docs/viewer.md",
            "the default mission recorded every step is",
            &format!(
                "the default mission recorded every step is {} KB (a {} KB page);",
                kb(bytes),
                kb(page_bytes)
            ),
        ),
        check_line(
            "docs/performance.md",
            "The dissertation's own E4 mission (6 robots,",
            &format!(
                "The dissertation's own E4 mission (6 robots, {} steps to the",
                grouped(steps, ',')
            ),
        ),
    ]
    .into_iter()
    .flatten()
    .collect();
    assert!(
        problems.is_empty(),
        "the docs quote stale figures of the default mission:\n{}\n\
         If the change is intended, rewrite them with\n  UPDATE_README=1 cargo test -p forage --test readme",
        problems.join("\n")
    );
}
