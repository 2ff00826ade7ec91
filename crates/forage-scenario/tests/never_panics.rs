//! `parse_str` never panics, whatever is done to a valid file.

use forage_scenario::{builtin, parse_str};
use proptest::prelude::*;

#[derive(Clone, Debug)]
enum Edit {
    Delete(usize, usize),
    Insert(usize, String),
    Replace(usize, char),
    Truncate(usize),
    Duplicate(usize, usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    let piece = prop_oneof![
        Just("=".to_string()),
        Just("[".to_string()),
        Just("]".to_string()),
        Just("{".to_string()),
        Just("\"".to_string()),
        Just("\n".to_string()),
        Just("-".to_string()),
        Just("0".to_string()),
        Just("1e999".to_string()),
        Just("nan".to_string()),
        Just("-inf".to_string()),
        Just("[[pucks]]\n".to_string()),
        Just("[[events]]\nat = 1\n".to_string()),
        Just("x = 1\n".to_string()),
        Just("é".to_string()),
        any::<String>(),
    ];
    prop_oneof![
        (any::<usize>(), 0usize..40).prop_map(|(a, n)| Edit::Delete(a, n)),
        (any::<usize>(), piece).prop_map(|(a, s)| Edit::Insert(a, s)),
        (any::<usize>(), any::<char>()).prop_map(|(a, c)| Edit::Replace(a, c)),
        any::<usize>().prop_map(Edit::Truncate),
        (any::<usize>(), 0usize..200).prop_map(|(a, n)| Edit::Duplicate(a, n)),
    ]
}

fn apply(text: &str, edits: &[Edit]) -> String {
    let mut cs: Vec<char> = text.chars().collect();
    for e in edits {
        let len = cs.len().max(1);
        match e {
            Edit::Delete(a, n) => {
                let a = a % len;
                let b = (a + n).min(cs.len());
                if a < b {
                    cs.drain(a..b);
                }
            }
            Edit::Insert(a, s) => {
                let a = (a % len).min(cs.len());
                cs.splice(a..a, s.chars());
            }
            Edit::Replace(a, c) => {
                if !cs.is_empty() {
                    let a = a % cs.len();
                    cs[a] = *c;
                }
            }
            Edit::Truncate(a) => cs.truncate(a % len),
            Edit::Duplicate(a, n) => {
                let a = (a % len).min(cs.len());
                let b = (a + n).min(cs.len());
                let dup: Vec<char> = cs[a..b].to_vec();
                cs.splice(b..b, dup);
            }
        }
    }
    cs.into_iter().collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn mutations_of_e1_never_panic(edits in proptest::collection::vec(edit(), 1..6)) {
        let text = apply(builtin("e1-homogeneous").unwrap().text, &edits);
        if let Err(d) = parse_str(&text, "m.toml") {
            prop_assert!(!d.0.is_empty());
            for diag in &d.0 {
                prop_assert!(diag.line >= 1 && diag.column >= 1);
                prop_assert!(diag.line <= text.lines().count().max(1) + 1);
            }
        }
    }

    #[test]
    fn mutations_of_rich_files_never_panic(
        which in 0usize..3,
        edits in proptest::collection::vec(edit(), 1..4),
    ) {
        let name = ["example-events", "example-custom-fsa", "example-obstacles"][which];
        let text = apply(builtin(name).unwrap().text, &edits);
        let _ = parse_str(&text, "m.toml");
    }

    #[test]
    fn arbitrary_text_never_panics(text in any::<String>()) {
        let _ = parse_str(&text, "m.toml");
    }
}
