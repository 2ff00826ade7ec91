//! The README's sample output is the program's real output: this test runs
//! the README's first command (`forage run`, the built-in default) and
//! compares the lines the README shows. When a default changes on purpose,
//! `UPDATE_README=1 cargo test -p forage --test readme` rewrites the block.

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
