//! One module per subcommand.

pub mod bench;
pub mod compare;
pub mod completions;
pub mod experiment;
pub mod fleet;
pub mod fsa;
pub mod import;
pub mod list;
pub mod merge;
pub mod report;
pub mod run;
pub mod schema;
pub mod serve;
pub mod show;
pub mod snapshot;
pub mod sweep;
pub mod validate;
pub mod view;

use crate::Failure;
use forage_core::{Scenario, Simulation};

/// Loads a scenario by path or built-in name; returns it with the name to
/// show in messages.
pub fn load(name_or_path: &str) -> Result<Scenario, Failure> {
    forage_scenario::load(name_or_path)
        .map(|(sc, _)| sc)
        .map_err(|d| Failure::input(d.to_string()))
}

/// A scenario loaded with its `--set FIELD=VALUE` overrides, and what a
/// world that cannot be built is reported against: the text with the
/// overrides written in, and the `--set`s.
pub struct Loaded {
    pub scenario: Scenario,
    text: String,
    origin: String,
    /// (`--set` argument, field path), in order.
    sets: Vec<(String, String)>,
}

impl Loaded {
    /// Builds the simulation of `self.scenario`; a world that cannot be
    /// built is bad input located in the file as the overrides left it
    /// (FILE:LINE:COLUMN), naming the `--set` that set the field.
    pub fn build(self) -> Result<Simulation, Failure> {
        let Loaded {
            scenario,
            text,
            origin,
            sets,
        } = self;
        Simulation::new(scenario).map_err(|e| {
            let d = forage_scenario::build_diagnostic(&text, &origin, &e);
            Failure::input(named_set(&sets, &d))
        })
    }
}

/// A diagnostic, prefixed by the `--set` that touches its field if any.
fn named_set(sets: &[(String, String)], d: &forage_scenario::Diagnostic) -> String {
    match sets.iter().rev().find(|(_, path)| touches(&d.field, path)) {
        Some((arg, _)) => format!("--set {}: {d}", forage_scenario::clip(arg)),
        None => d.to_string(),
    }
}

/// Loads a scenario and applies `--set FIELD=VALUE` overrides with the
/// sweep's override code, so a bad path or value gets the same
/// `FILE:LINE:COLUMN: FIELD: MESSAGE` a sweep would report, prefixed by the
/// `--set` that caused it. The value is TOML (`8`, `900.0`, `"none"`,
/// `[1, 2]`); a bare word that is not TOML (`none`) is taken as a string.
pub fn load_with_sets(name_or_path: &str, sets: &[String]) -> Result<Loaded, Failure> {
    let (sc, text) = forage_scenario::load(name_or_path).map_err(|d| Failure::input(d.to_string()))?;
    let origin = if std::path::Path::new(name_or_path).exists() {
        name_or_path.to_string()
    } else {
        format!("{}.toml", sc.name)
    };
    if sets.is_empty() {
        return Ok(Loaded {
            scenario: sc,
            text,
            origin,
            sets: Vec::new(),
        });
    }
    let mut overrides = Vec::new();
    for s in sets {
        overrides.push((s.clone(), parse_set(s)?));
    }
    let pairs: Vec<(String, toml::Value)> = overrides.iter().map(|(_, ov)| ov.clone()).collect();
    let named: Vec<(String, String)> = overrides
        .iter()
        .map(|(arg, (path, _))| (arg.clone(), path.clone()))
        .collect();
    let (scenario, text) = forage_scenario::parse_with_overrides(&text, &origin, &pairs).map_err(|ds| {
        let lines: Vec<String> = ds.0.iter().map(|d| named_set(&named, d)).collect();
        Failure::input(lines.join("\n"))
    })?;
    Ok(Loaded {
        scenario,
        text,
        origin,
        sets: named,
    })
}

/// Splits `FIELD=VALUE` and reads VALUE as TOML.
fn parse_set(full: &str) -> Result<(String, toml::Value), Failure> {
    // Messages echo the argument clipped: a 100,000-digit value is one line.
    let arg = &*forage_scenario::clip(full);
    let Some((path, value)) = full.split_once('=') else {
        return Err(Failure::input(format!(
            "--set {arg}: expected FIELD=VALUE, e.g. --set robots.count=8"
        )));
    };
    let path = path.trim();
    if forage_scenario::overrides::parse_path(path).is_none() {
        return Err(Failure::input(format!(
            "--set {arg}: `{}` is not a field path (write e.g. `robots.count` or `pucks[0].count`)",
            forage_scenario::clip(path)
        )));
    }
    let value = value.trim();
    let parsed = format!("v = {value}")
        .parse::<toml::Table>()
        .ok()
        .and_then(|mut t| t.remove("v"));
    let v = match parsed {
        Some(v) => v,
        None if !value.is_empty()
            && value
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.')) =>
        {
            toml::Value::String(value.to_string())
        }
        None => {
            return Err(Failure::input(format!(
                "--set {arg}: `{}` is not a TOML value (write e.g. 8, 900.0, \"none\" or [1, 2])",
                forage_scenario::clip(value)
            )))
        }
    };
    Ok((path.to_string(), v))
}

/// Whether a diagnostic at `field` is about the override at `path` (one is
/// a prefix of the other, at a `.` or `[`).
fn touches(field: &str, path: &str) -> bool {
    let starts = |a: &str, b: &str| {
        a == b || (a.starts_with(b) && matches!(a.as_bytes().get(b.len()), Some(b'.') | Some(b'[')))
    };
    !field.is_empty() && (starts(field, path) || starts(path, field))
}

/// Builds the simulation; a world that cannot be built is bad input too,
/// reported at the section of the file responsible (FILE:LINE:COLUMN).
pub fn build(origin: &str, sc: Scenario) -> Result<Simulation, Failure> {
    Simulation::new(sc).map_err(|e| {
        let text = forage_scenario::source_text(origin).unwrap_or_default();
        // Named as `load` names it: the path, or NAME.toml for a built-in.
        let file = match forage_scenario::builtin(origin) {
            Some(b) if !std::path::Path::new(origin).exists() => format!("{}.toml", b.name),
            _ => origin.to_string(),
        };
        Failure::input(forage_scenario::build_diagnostic(&text, &file, &e).to_string())
    })
}

/// Applies `--threads` (default: every core).
pub fn set_threads(sim: &mut Simulation, threads: Option<usize>) -> Result<(), Failure> {
    let n = match threads {
        Some(0) => return Err(Failure::input("--threads must be at least 1")),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    sim.set_threads(n).map_err(Failure::runtime)
}
