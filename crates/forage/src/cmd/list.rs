//! `forage list`: the built-in scenarios.

use crate::Failure;

pub fn run() -> Result<(), Failure> {
    let all = forage_scenario::builtins();
    let width = all.iter().map(|b| b.name.len()).max().unwrap_or(0);
    for b in all {
        let default = if b.name == forage_scenario::DEFAULT_SCENARIO {
            " (default)"
        } else {
            ""
        };
        outln!("{:width$}  {}{default}", b.name, b.description)?;
    }
    Ok(())
}
