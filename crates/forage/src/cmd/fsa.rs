//! `forage fsa`: the robot groups' controllers as ONE Graphviz DOT graph,
//! one cluster per group, so `forage fsa NAME | dot -Tsvg` draws one SVG.

use crate::Failure;
use forage_core::fsa::Fsa;
use forage_core::scenario::{Switch, TeamKind};

#[derive(clap::Args)]
pub struct Args {
    /// A scenario file, or the name of a built-in
    #[arg(default_value = forage_scenario::DEFAULT_SCENARIO)]
    scenario: String,
    /// Draw only this robot group: `robots` for a homogeneous team, a kind's
    /// name (e.g. `red`) for a heterogeneous one
    #[arg(long, value_name = "NAME")]
    group: Option<String>,
}

/// One robot group: its name, a label saying who is in it, its machine.
struct Group {
    name: String,
    label: String,
    fsa: Fsa,
}

fn groups(sc: &forage_core::Scenario) -> Vec<Group> {
    let team = &sc.robots;
    match team.kind {
        TeamKind::Homogeneous => vec![Group {
            name: "robots".into(),
            label: format!("robots 0-{}: any kind", team.count.saturating_sub(1)),
            fsa: team.fsa.clone(),
        }],
        TeamKind::Heterogeneous => {
            // One group per kind: the same machine restricted to the kind
            // (Figures 4.3-4.5). With switch = "when_exhausted" the robot
            // takes other kinds once its own are gone.
            let kinds = sc.kinds.len().max(1);
            let note = match team.switch {
                Switch::Never => "",
                Switch::WhenExhausted => "; takes other kinds when its own are gone",
            };
            sc.kinds
                .iter()
                .enumerate()
                .filter_map(|(k, kind)| {
                    let ids: Vec<String> = (0..team.count)
                        .filter(|i| i % kinds == k)
                        .map(|i| i.to_string())
                        .collect();
                    (!ids.is_empty()).then(|| Group {
                        name: kind.name.clone(),
                        label: format!("robots {} specialise in {}{note}", ids.join(", "), kind.name),
                        fsa: team.fsa.specialise(&kind.name),
                    })
                })
                .collect()
        }
    }
}

pub fn run(a: Args) -> Result<(), Failure> {
    let sc = super::load(&a.scenario)?;
    let mut all = groups(&sc);
    if let Some(want) = &a.group {
        let names: Vec<String> = all.iter().map(|g| g.name.clone()).collect();
        all.retain(|g| &g.name == want);
        if all.is_empty() {
            return Err(Failure::input(format!(
                "--group {want}: {} has no robot group of that name; groups: {}",
                a.scenario,
                names.join(", ")
            )));
        }
    }
    let mut dot = format!(
        "digraph \"{}\" {{\n  rankdir=LR;\n  compound=true;\n  node [shape=box, style=rounded];\n",
        sc.name.replace('\\', "\\\\").replace('"', "\\\"")
    );
    for g in &all {
        dot.push_str(&g.fsa.to_dot_cluster(&g.name, &g.label));
    }
    dot.push_str("}\n");
    crate::out::print(&dot)
}
