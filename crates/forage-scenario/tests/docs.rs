//! The full example in docs/scenario-format.md parses, so the document stays true.

use forage_core::scenario::{Claims, Kinematics, TeamKind};

#[test]
fn full_example_in_the_docs_parses() {
    let doc = include_str!("../../../docs/scenario-format.md");
    let start = doc.find("## A full example").expect("section exists");
    let block = &doc[start..];
    let open = block.find("```toml\n").expect("toml block") + "```toml\n".len();
    let close = block[open..].find("```").expect("closed block");
    let text = &block[open..open + close];
    let s = forage_scenario::parse_str(text, "everything.toml").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.name, "everything");
    assert_eq!(s.robots.kind, TeamKind::Heterogeneous);
    assert_eq!(s.allocation.claims, Claims::Range(10.0));
    assert!(matches!(s.motion.kinematics, Kinematics::Unicycle { .. }));
    assert_eq!(s.events.len(), 4);
    assert_eq!(s.pucks.len(), 3);
}
