//! A machine as Graphviz DOT.

use super::model::Behaviour;
use super::model::Fsa;

impl Fsa {
    pub fn to_dot(&self, graph_name: &str) -> String {
        let mut s = String::new();
        s.push_str(&format!("digraph \"{}\" {{\n", escape(graph_name)));
        s.push_str("  rankdir=LR;\n  node [shape=box, style=rounded];\n");
        self.dot_body(&mut s, "", "  ");
        s.push_str("}\n");
        s
    }

    /// The machine as one `subgraph cluster_...` of a larger DOT graph, so
    /// several robot groups' machines make one graph (one SVG with `dot`).
    /// Node ids are prefixed with `id/` to keep the groups apart; nodes are
    /// still labelled with the bare state names.
    pub fn to_dot_cluster(&self, id: &str, label: &str) -> String {
        let mut s = String::new();
        s.push_str(&format!(
            "  subgraph \"cluster_{}\" {{\n    label=\"{}\";\n",
            escape(id),
            escape(label)
        ));
        self.dot_body(&mut s, &format!("{id}/"), "    ");
        s.push_str("  }\n");
        s
    }

    /// Nodes then edges, node ids prefixed with `prefix`.
    fn dot_body(&self, s: &mut String, prefix: &str, indent: &str) {
        for (i, st) in self.states.iter().enumerate() {
            let shape = if st.behaviour == Behaviour::Stop {
                ", peripheries=2"
            } else {
                ""
            };
            let init = if i == 0 { ", penwidth=2" } else { "" };
            let label = if st.name == st.behaviour.name() {
                st.name.clone()
            } else {
                format!("{}\\n({})", st.name, st.behaviour)
            };
            s.push_str(&format!(
                "{indent}\"{}\" [label=\"{}\"{shape}{init}];\n",
                escape(&format!("{prefix}{}", st.name)),
                escape_keep_newline(&label)
            ));
        }
        for t in &self.transitions {
            s.push_str(&format!(
                "{indent}\"{}\" -> \"{}\" [label=\"{}\"];\n",
                escape(&format!("{prefix}{}", t.from)),
                escape(&format!("{prefix}{}", t.to)),
                escape(&t.when.to_string())
            ));
        }
    }
}

fn escape(s: &str) -> String {
    s.replace('\\', "\\\\").replace('"', "\\\"")
}
fn escape_keep_newline(s: &str) -> String {
    s.replace('"', "\\\"")
}
