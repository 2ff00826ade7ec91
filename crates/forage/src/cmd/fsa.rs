//! `forage fsa`: each robot group's controller as Graphviz DOT.

use crate::Failure;
use forage_core::scenario::{Switch, TeamKind};

#[derive(clap::Args)]
pub struct Args {
    /// A scenario file, or the name of a built-in
    #[arg(default_value = forage_scenario::DEFAULT_SCENARIO)]
    scenario: String,
}

pub fn run(a: Args) -> Result<(), Failure> {
    let sc = super::load(&a.scenario)?;
    let team = &sc.robots;
    match team.kind {
        TeamKind::Homogeneous => {
            println!("// {} robots, any kind", team.count);
            print!("{}", team.fsa.to_dot(&format!("{}: robots", sc.name)));
        }
        TeamKind::Heterogeneous => {
            // One group per kind: the same machine restricted to the kind
            // (Figures 4.3-4.5). With switch = "when_exhausted" the robot
            // takes other kinds once its own are gone.
            let kinds = sc.kinds.len().max(1);
            for (k, kind) in sc.kinds.iter().enumerate() {
                let ids: Vec<String> = (0..team.count)
                    .filter(|i| i % kinds == k)
                    .map(|i| i.to_string())
                    .collect();
                if ids.is_empty() {
                    continue;
                }
                let note = match team.switch {
                    Switch::Never => "",
                    Switch::WhenExhausted => "; takes other kinds when its own are gone",
                };
                println!("// robots {} specialise in {}{note}", ids.join(", "), kind.name);
                print!(
                    "{}",
                    team.fsa
                        .specialise(&kind.name)
                        .to_dot(&format!("{}: robot_{}", sc.name, kind.name))
                );
            }
        }
    }
    Ok(())
}
