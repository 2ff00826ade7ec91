//! Turning dotted field paths (`pucks[2].positions[1]`) into byte spans of a
//! TOML document and back, and byte offsets into 1-based line:column.

use std::ops::Range;
use toml_edit::{Array, Document, Item, TableLike, Value};

/// One step of a field path.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Seg {
    Key(String),
    Index(usize),
}

/// Splits `robots.fsa.transitions[3].to` into segments. Malformed parts are
/// kept as keys, so lookup simply stops there.
pub fn split_path(path: &str) -> Vec<Seg> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (key, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if !key.is_empty() {
            out.push(Seg::Key(key.to_string()));
        }
        while let Some(stripped) = rest.strip_prefix('[') {
            let Some(end) = stripped.find(']') else { break };
            match stripped[..end].parse::<usize>() {
                Ok(i) => out.push(Seg::Index(i)),
                Err(_) => out.push(Seg::Key(stripped[..end].to_string())),
            }
            rest = &stripped[end + 1..];
        }
    }
    out
}

/// Formats segments back into a dotted path.
pub fn join_path(segs: &[Seg]) -> String {
    let mut s = String::new();
    for seg in segs {
        match seg {
            Seg::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Seg::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// A node of the document tree that can be walked into.
#[derive(Clone, Copy)]
enum Node<'a> {
    Item(&'a Item),
    Value(&'a Value),
    Table(&'a toml_edit::Table),
}

impl<'a> Node<'a> {
    fn span(self) -> Option<Range<usize>> {
        match self {
            Node::Item(i) => i.span(),
            Node::Value(v) => v.span(),
            Node::Table(t) => t.span(),
        }
    }

    fn table_like(self) -> Option<&'a dyn TableLike> {
        match self {
            Node::Item(i) => i.as_table_like(),
            Node::Value(Value::InlineTable(t)) => Some(t as &dyn TableLike),
            Node::Value(_) => None,
            Node::Table(t) => Some(t as &dyn TableLike),
        }
    }

    fn array(self) -> Option<&'a Array> {
        match self {
            Node::Item(Item::Value(Value::Array(a))) | Node::Value(Value::Array(a)) => Some(a),
            _ => None,
        }
    }

    fn index(self, i: usize) -> Option<Node<'a>> {
        if let Node::Item(Item::ArrayOfTables(a)) = self {
            return a.get(i).map(Node::Table);
        }
        self.array().and_then(|a| a.get(i)).map(Node::Value)
    }
}

/// The span best describing `path`: the value at the path if it is written
/// in the file, else the key, else the deepest ancestor that is written.
pub fn span_of(doc: &Document<&str>, path: &str) -> Option<Range<usize>> {
    let mut node = Node::Item(doc.as_item());
    let mut best: Option<Range<usize>> = None;
    for seg in split_path(path) {
        let next = match seg {
            Seg::Key(k) => {
                let Some(t) = node.table_like() else { break };
                let Some((key, item)) = t.get_key_value(&k) else {
                    break;
                };
                let n = Node::Item(item);
                match n.span().or_else(|| key.span()) {
                    Some(s) => best = Some(s),
                    None => {
                        // An implicit table (`[robots.fsa]` makes `robots` implicit
                        // when there is no `[robots]`): point at its key instead.
                        if let Some(s) = key.span() {
                            best = Some(s);
                        }
                    }
                }
                n
            }
            Seg::Index(i) => {
                let Some(n) = node.index(i) else { break };
                if let Some(s) = n.span() {
                    best = Some(s);
                }
                n
            }
        };
        node = next;
    }
    best
}

/// The dotted path of the innermost key or value containing byte `offset`.
pub fn path_at(doc: &Document<&str>, offset: usize) -> Option<String> {
    let mut segs = Vec::new();
    if find(Node::Item(doc.as_item()), offset, &mut segs) {
        Some(join_path(&segs))
    } else {
        None
    }
}

fn contains(span: Option<Range<usize>>, offset: usize) -> bool {
    span.is_some_and(|s| s.start <= offset && offset < s.end.max(s.start + 1))
}

fn find(node: Node<'_>, offset: usize, segs: &mut Vec<Seg>) -> bool {
    if let Some(t) = node.table_like() {
        for (k, _) in t.iter() {
            let Some((key, item)) = t.get_key_value(k) else {
                continue;
            };
            segs.push(Seg::Key(k.to_string()));
            if contains(key.span(), offset) {
                return true;
            }
            if find(Node::Item(item), offset, segs) {
                return true;
            }
            if contains(item.span(), offset) {
                return true;
            }
            segs.pop();
        }
        return false;
    }
    if let Node::Item(Item::ArrayOfTables(a)) = node {
        for (i, t) in a.iter().enumerate() {
            segs.push(Seg::Index(i));
            if find(Node::Table(t), offset, segs) || contains(t.span(), offset) {
                return true;
            }
            segs.pop();
        }
        return false;
    }
    if let Some(a) = node.array() {
        for (i, v) in a.iter().enumerate() {
            segs.push(Seg::Index(i));
            if find(Node::Value(v), offset, segs) || contains(v.span(), offset) {
                return true;
            }
            segs.pop();
        }
    }
    false
}

/// 1-based line and column (in characters) of byte `offset` in `text`.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[line_start..].chars().count() + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_round_trip() {
        let p = "pucks[2].positions[1]";
        assert_eq!(join_path(&split_path(p)), p);
        assert_eq!(
            split_path("robots.fsa.transitions[3].to"),
            vec![
                Seg::Key("robots".into()),
                Seg::Key("fsa".into()),
                Seg::Key("transitions".into()),
                Seg::Index(3),
                Seg::Key("to".into())
            ]
        );
    }

    #[test]
    fn spans_find_values() {
        let text = "seed = 1\n[robots]\ncount = 3\nradius = -0.7\n[[pucks]]\nkind = \"a\"\n[[pucks]]\npositions = [[1.0, 2.0], [3.0, 4.0]]\n";
        let doc = Document::parse(text).unwrap();
        let at = |p: &str| span_of(&doc, p).map(|s| line_col(text, s.start));
        assert_eq!(at("robots.radius"), Some((4, 10)));
        assert_eq!(at("pucks[1].positions[1]"), Some((8, 26)));
        assert_eq!(at("pucks[1].nothing"), at("pucks[1]"));
        assert_eq!(
            path_at(&doc, text.find("-0.7").unwrap()).as_deref(),
            Some("robots.radius")
        );
        assert_eq!(
            path_at(&doc, text.find("3.0").unwrap()).as_deref(),
            Some("pucks[1].positions[1][0]")
        );
    }

    #[test]
    fn line_col_counts_chars() {
        assert_eq!(line_col("ab\ncé=1", 7), (2, 4));
        assert_eq!(line_col("", 10), (1, 1));
    }
}
