//! `forage schema`: the JSON Schema of the scenario file, the sweep file or
//! the report, for editors (completion and checking as you type) and for
//! validating data in other tools. docs/schema/ holds copies.

use crate::Failure;
use schemars::generate::SchemaSettings;
use schemars::JsonSchema;
use std::io::Write;

#[derive(Clone, Copy, clap::ValueEnum)]
pub enum Which {
    /// The scenario file (TOML), docs/scenario-format.md
    Scenario,
    /// The sweep file (TOML), docs/experiments.md
    Sweep,
    /// The report of `forage run --json`, docs/data.md
    Report,
}

#[derive(clap::Args)]
pub struct Args {
    /// Which schema to print
    which: Which,
}

/// Draft 2020-12.
fn schema_for<T: JsonSchema>() -> schemars::Schema {
    SchemaSettings::draft2020_12()
        .into_generator()
        .into_root_schema_for::<T>()
}

/// Optional fields are left out, never null (TOML has no null; the report
/// omits what it lacks): drops the `null` alternatives schemars gives
/// `Option` fields.
fn drop_null(v: &mut serde_json::Value) {
    use serde_json::Value;
    match v {
        Value::Object(m) => {
            if let Some(Value::Array(types)) = m.get_mut("type") {
                types.retain(|t| t != "null");
                if types.len() == 1 {
                    let only = types[0].clone();
                    m.insert("type".into(), only);
                }
            }
            let fields = m.len();
            for k in ["anyOf", "oneOf"] {
                if let Some(Value::Array(alts)) = m.get_mut(k) {
                    alts.retain(|a| a.get("type").is_none_or(|t| t != "null"));
                    if alts.len() == 1 && fields == 1 {
                        let only = alts[0].clone();
                        *v = only;
                        return drop_null(v);
                    }
                }
            }
            m.values_mut().for_each(drop_null);
        }
        Value::Array(a) => a.iter_mut().for_each(drop_null),
        _ => {}
    }
}

/// The schema's text, as printed and as kept in docs/schema/.
pub fn text(which: Which) -> Result<String, Failure> {
    let schema = match which {
        Which::Scenario => schema_for::<forage_scenario::file::ScenarioFile>(),
        Which::Sweep => forage_lab::studies::sweep::sweep_schema(),
        Which::Report => schema_for::<forage_core::Report>(),
    };
    let mut v = schema.to_value();
    drop_null(&mut v);
    if let Which::Report = which {
        // The one field the report writes as null: the completion time of
        // a run that did not finish (docs/data.md). Always present.
        let c = &mut v["$defs"]["MissionReport"];
        c["properties"]["completion_time_s"]["type"] = serde_json::json!(["number", "null"]);
        if let Some(req) = c["required"].as_array_mut() {
            req.insert(0, "completion_time_s".into());
        }
    }
    serde_json::to_string_pretty(&v)
        .map(|s| s + "\n")
        .map_err(|e| Failure {
            message: format!("cannot encode the schema: {e}"),
            code: 1,
        })
}

pub fn run(a: Args) -> Result<(), Failure> {
    let t = text(a.which)?;
    // A closed pipe (e.g. `| head`) is not an error worth a message.
    let _ = std::io::stdout().lock().write_all(t.as_bytes());
    Ok(())
}
