//! Each file in tests/bad/ is broken in one way (or a few) and starts with
//! `# expect: LINE:COL: FIELD: MESSAGE FRAGMENT`; more `# expect:` lines may
//! follow. Every expectation must match one reported diagnostic exactly in
//! its `file:line:col: field:` prefix and contain the fragment.

use forage_scenario::parse_str;
use std::path::Path;

#[test]
fn bad_files_report_where_and_what() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad");
    let mut entries: Vec<_> = std::fs::read_dir(&dir)
        .expect("tests/bad exists")
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    entries.sort();
    assert!(
        entries.len() >= 12,
        "expected the bad-file suite, found {}",
        entries.len()
    );
    let show = std::env::var_os("SHOW_BAD").is_some();
    let mut failures = Vec::new();
    for path in &entries {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let text = std::fs::read_to_string(path).unwrap();
        let expects: Vec<&str> = text
            .lines()
            .take_while(|l| l.starts_with("# expect:"))
            .map(|l| l["# expect:".len()..].trim())
            .collect();
        let got = match parse_str(&text, &name) {
            Ok(_) => {
                failures.push(format!("{name}: parsed without error"));
                continue;
            }
            Err(d) => d,
        };
        if show {
            println!("{got}");
        }
        assert!(!expects.is_empty(), "{name}: no `# expect:` line");
        for exp in expects {
            // exp = "L:C: field: fragment"; split after the field's colon.
            let mut parts = exp.splitn(4, ": ");
            let (lc, field, frag) = match (parts.next(), parts.next(), parts.next(), parts.next()) {
                (Some(lc), Some(field), Some(a), Some(b)) => (lc, field, format!("{a}: {b}")),
                (Some(lc), Some(field), Some(a), None) => (lc, field, a.to_string()),
                _ => {
                    failures.push(format!("{name}: malformed expectation `{exp}`; got:\n{got}"));
                    continue;
                }
            };
            let prefix = format!("{name}:{lc}: {field}: ");
            let ok = got.0.iter().any(|d| {
                let s = d.to_string();
                s.starts_with(&prefix) && s[prefix.len()..].contains(&frag)
            });
            if !ok {
                failures.push(format!("{name}: expected `{prefix}...{frag}...`, got:\n{got}"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}
