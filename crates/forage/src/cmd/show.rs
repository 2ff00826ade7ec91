//! `forage show`: a built-in scenario's TOML.

use crate::Failure;

#[derive(clap::Args)]
pub struct Args {
    /// The built-in scenario's name (see `forage list`)
    name: String,
}

pub fn run(a: Args) -> Result<(), Failure> {
    match forage_scenario::builtin(&a.name) {
        Some(b) => crate::out::print(b.text),
        None => {
            let names: Vec<&str> = forage_scenario::builtins().iter().map(|b| b.name).collect();
            Err(Failure::input(format!(
                "no built-in scenario named `{}`; valid names: {}",
                a.name,
                names.join(", ")
            )))
        }
    }
}
