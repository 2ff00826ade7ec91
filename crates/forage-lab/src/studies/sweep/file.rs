//! Sweep files: `[vary]` grid, `[zip]` pairs, `[set]` fixed overrides and
//! `seeds`, read with a diagnostic (file, line, column, field) for every
//! mistake, and expanded into the engine's plan.

use super::Sweep;
use crate::engine::plan::{cell, resolve_base, sha256_hex, Group, Plan};
use crate::studies::Study;
use forage_scenario::{Diagnostic, Diagnostics};
use std::path::Path;

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

struct Ctx<'a> {
    origin: &'a str,
    text: &'a str,
    errors: Vec<Diagnostic>,
}

impl Ctx<'_> {
    /// The diagnostics so far as an error, if there are any.
    fn check(&mut self) -> Result<(), Diagnostics> {
        if self.errors.is_empty() {
            Ok(())
        } else {
            Err(Diagnostics(std::mem::take(&mut self.errors)))
        }
    }

    fn err(&mut self, span: Span, field: &str, message: impl Into<String>) {
        let (line, column) = span.map_or((1, 1), |s| line_col(self.text, s.start));
        self.errors.push(Diagnostic {
            file: self.origin.to_string(),
            line,
            column,
            field: field.to_string(),
            message: message.into(),
        });
    }
}

/// A varied parameter as read from the file.
struct Param {
    path: String,
    /// `vary.robots.count` / `zip.robots.count` / `set.max_time`.
    field: String,
    values: Vec<toml::Value>,
    spans: Vec<Span>,
}

fn edit_to_toml(v: &toml_edit::Value) -> Option<toml::Value> {
    let mut v = v.clone();
    v.decor_mut().clear();
    let t: toml::Table = format!("v = {v}").parse().ok()?;
    t.get("v").cloned()
}

/// Flattens a `[vary]`/`[zip]`/`[set]` table: every leaf is a parameter,
/// its path the keys joined by `.`. With `lists`, leaves must be non-empty
/// arrays (the values to take); without, a leaf is the single value.
fn flatten(
    ctx: &mut Ctx,
    table: &dyn toml_edit::TableLike,
    prefix: &str,
    section: &str,
    lists: bool,
    out: &mut Vec<Param>,
) {
    for (k, item) in table.iter() {
        let path = if prefix.is_empty() {
            k.to_string()
        } else {
            format!("{prefix}.{k}")
        };
        let field = format!("{section}.{path}");
        let span = item.span();
        if let Some(t) = item.as_table_like() {
            if item.is_table() || item.is_inline_table() {
                flatten(ctx, t, &path, section, lists, out);
                continue;
            }
        }
        let Some(v) = item.as_value() else {
            ctx.err(span, &field, "expected a value");
            continue;
        };
        if forage_scenario::overrides::parse_path(&path).is_none() {
            ctx.err(span, &field, format!("`{path}` is not a scenario field path"));
            continue;
        }
        if lists {
            let Some(arr) = v.as_array() else {
                ctx.err(span, &field, "expected a list of values to take, e.g. [2, 4, 6]");
                continue;
            };
            if arr.is_empty() {
                ctx.err(span, &field, "the list of values is empty");
                continue;
            }
            let mut values = Vec::new();
            let mut spans = Vec::new();
            for e in arr.iter() {
                match edit_to_toml(e) {
                    Some(tv) => values.push(tv),
                    None => ctx.err(e.span(), &field, "cannot read this value"),
                }
                spans.push(e.span());
            }
            out.push(Param {
                path,
                field,
                values,
                spans,
            });
        } else {
            match edit_to_toml(v) {
                Some(tv) => out.push(Param {
                    path,
                    field,
                    values: vec![tv],
                    spans: vec![span],
                }),
                None => ctx.err(span, &field, "cannot read this value"),
            }
        }
    }
}

const SWEEP_FIELDS: &[&str] = &["name", "description", "base", "seeds", "set", "vary", "zip"];

/// The JSON Schema of a sweep file (`forage schema sweep`). Written out
/// because the sweep file is read field by field (for its diagnostics);
/// a test checks that it names exactly the fields [`parse_sweep`] accepts.
pub fn sweep_schema() -> schemars::Schema {
    // Dotted keys (`robots.count = [...]`) are nested tables in TOML, so
    // `set`, `vary` and `zip` are open tables.
    schemars::json_schema!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "forage sweep",
        "description": "A parameter sweep: a base scenario, the fields to vary, and the seeds. See docs/experiments.md.",
        "type": "object",
        "additionalProperties": false,
        "required": ["base"],
        "properties": {
            "name": { "type": "string", "description": "Default: the file name." },
            "description": { "type": "string" },
            "base": {
                "description": "A scenario file (relative to the sweep file) or a built-in name, or a list of them.",
                "anyOf": [
                    { "type": "string" },
                    { "type": "array", "items": { "type": "string" }, "minItems": 1 }
                ]
            },
            "seeds": {
                "description": "A count (replicates 1..=N) or a list of replicate numbers.",
                "anyOf": [
                    { "type": "integer", "minimum": 1, "maximum": 1000000 },
                    { "type": "array", "items": { "type": "integer", "minimum": 0 }, "minItems": 1, "uniqueItems": true }
                ]
            },
            "set": {
                "description": "Fixed overrides for every run: scenario fields by dotted path.",
                "type": "object"
            },
            "vary": {
                "description": "Every combination (full grid), in file order: a list of values per scenario field.",
                "type": "object"
            },
            "zip": {
                "description": "Equal-length lists taken in pairs (one grid axis).",
                "type": "object"
            }
        }
    })
}

/// A span in the sweep file's text.
type Span = Option<std::ops::Range<usize>>;

/// The fields of a sweep file, read but not yet resolved.
struct Fields {
    name: String,
    description: String,
    /// Each base scenario as written, with its span.
    bases: Vec<(String, Span)>,
    reps: Vec<u64>,
    set: Vec<Param>,
    vary: Vec<Param>,
    zip: Vec<Param>,
}

/// Reads a sweep file. `origin` names it in diagnostics; relative `base`
/// paths are looked up beside it (`dir`), then as given, then as built-ins.
pub fn parse_sweep(text: &str, origin: &str, dir: Option<&Path>) -> Result<Plan, Diagnostics> {
    let mut ctx = Ctx {
        origin,
        text,
        errors: Vec::new(),
    };
    let doc = match toml_edit::Document::parse(text) {
        Ok(d) => d,
        Err(e) => {
            ctx.err(e.span(), "toml", e.message().trim().replace('\n', " "));
            return Err(Diagnostics(ctx.errors));
        }
    };
    let f = read_fields(&mut ctx, doc.as_table());
    ctx.check()?;
    // Resolve the bases: (name, origin, text) each.
    let mut bases: Vec<(String, String, String)> = Vec::new();
    for (b, span) in &f.bases {
        match resolve_base(b, dir) {
            Ok(t) => bases.push(t),
            Err(m) => ctx.err(span.clone(), "base", m),
        }
    }
    ctx.check()?;
    let all: Vec<&Param> = f.vary.iter().chain(f.zip.iter()).collect();
    let points = grid(&f.vary, &f.zip);
    if points
        .len()
        .saturating_mul(f.reps.len())
        .saturating_mul(bases.len())
        > 10_000_000
    {
        ctx.err(None, "vary", "more than 10 000 000 runs");
        return Err(Diagnostics(ctx.errors));
    }
    let groups = groups(&mut ctx, &bases, &points, &all, &f.set);
    ctx.check()?;
    let plan = Plan {
        kind: Sweep::NAME.to_string(),
        name: f.name,
        description: f.description,
        source: text.to_string(),
        label_columns: Vec::new(),
        param_columns: all.iter().map(|p| p.path.clone()).collect(),
        groups,
        runs: Vec::new(),
        analysis_plan: None,
    };
    Ok(plan.expand(&f.reps))
}

/// Every field of the file's root table, each mistake a diagnostic.
fn read_fields(ctx: &mut Ctx, root: &toml_edit::Table) -> Fields {
    for (k, item) in root.iter() {
        if !SWEEP_FIELDS.contains(&k) {
            let span = root.key(k).and_then(|key| key.span()).or_else(|| item.span());
            ctx.err(
                span,
                k,
                format!(
                    "unknown field `{k}`, expected one of {}",
                    SWEEP_FIELDS
                        .iter()
                        .map(|f| format!("`{f}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            );
        }
    }
    let stem = Path::new(ctx.origin)
        .file_stem()
        .map_or("sweep".to_string(), |s| s.to_string_lossy().into_owned());
    let get_str = |ctx: &mut Ctx, k: &str| -> Option<String> {
        let item = root.get(k)?;
        match item.as_str() {
            Some(s) => Some(s.to_string()),
            None => {
                ctx.err(item.span(), k, "expected a string");
                None
            }
        }
    };
    let name = get_str(ctx, "name").unwrap_or(stem);
    let description = get_str(ctx, "description").unwrap_or_default();
    let bases = read_bases(ctx, root.get("base"));
    let reps = read_seeds(ctx, root.get("seeds"));
    let mut set = Vec::new();
    let mut vary = Vec::new();
    let mut zip = Vec::new();
    for (section, lists, out) in [
        ("set", false, &mut set),
        ("vary", true, &mut vary),
        ("zip", true, &mut zip),
    ] {
        if let Some(item) = root.get(section) {
            match item.as_table_like() {
                Some(t) => flatten(ctx, t, "", section, lists, out),
                None => ctx.err(item.span(), section, "expected a table"),
            }
        }
    }
    check_axes(ctx, &vary, &zip);
    Fields {
        name,
        description,
        bases,
        reps,
        set,
        vary,
        zip,
    }
}

/// `base`: a string or a list of strings.
fn read_bases(ctx: &mut Ctx, item: Option<&toml_edit::Item>) -> Vec<(String, Span)> {
    let mut bases = Vec::new();
    let Some(item) = item else {
        ctx.err(
            None,
            "base",
            "missing field `base`: the scenario to vary (a file or a built-in name)",
        );
        return bases;
    };
    if let Some(s) = item.as_str() {
        bases.push((s.to_string(), item.span()));
    } else if let Some(arr) = item.as_array() {
        for e in arr.iter() {
            match e.as_str() {
                Some(s) => bases.push((s.to_string(), e.span())),
                None => ctx.err(e.span(), "base", "expected a scenario name or path"),
            }
        }
        if arr.is_empty() {
            ctx.err(item.span(), "base", "the list of scenarios is empty");
        }
    } else {
        ctx.err(
            item.span(),
            "base",
            "expected a scenario name or path, or a list of them",
        );
    }
    bases
}

/// `seeds`: a count (replicates 1..=count) or an explicit list; 1 when absent.
fn read_seeds(ctx: &mut Ctx, item: Option<&toml_edit::Item>) -> Vec<u64> {
    let mut reps: Vec<u64> = Vec::new();
    let Some(item) = item else {
        return vec![1];
    };
    if let Some(n) = item.as_integer() {
        if !(1..=1_000_000).contains(&n) {
            ctx.err(
                item.span(),
                "seeds",
                format!("a count of seeds must be 1..=1000000, got {n}"),
            );
        } else {
            reps = (1..=n as u64).collect();
        }
    } else if let Some(arr) = item.as_array() {
        for e in arr.iter() {
            match e.as_integer() {
                Some(n) if n >= 0 => {
                    if reps.contains(&(n as u64)) {
                        ctx.err(e.span(), "seeds", format!("seed {n} is listed twice"));
                    }
                    reps.push(n as u64)
                }
                _ => ctx.err(e.span(), "seeds", "expected a non-negative integer"),
            }
        }
        if arr.is_empty() {
            ctx.err(item.span(), "seeds", "the list of seeds is empty");
        }
    } else {
        ctx.err(
            item.span(),
            "seeds",
            "expected a count (e.g. 30) or a list of seeds (e.g. [1, 2, 7])",
        );
    }
    reps
}

/// `[zip]` lists of one length; no parameter varied twice.
fn check_axes(ctx: &mut Ctx, vary: &[Param], zip: &[Param]) {
    if let Some(first) = zip.first() {
        let n = first.values.len();
        for p in &zip[1..] {
            if p.values.len() != n {
                let span = p.spans.first().cloned().flatten();
                ctx.err(
                    span,
                    &p.field,
                    format!(
                        "zip lists must have the same length: `{}` has {n}, this has {}",
                        first.path,
                        p.values.len()
                    ),
                );
            }
        }
    }
    let mut seen = std::collections::BTreeSet::new();
    for p in vary.iter().chain(zip.iter()) {
        if !seen.insert(p.path.clone()) {
            let span = p.spans.first().cloned().flatten();
            ctx.err(span, &p.field, format!("`{}` is varied twice", p.path));
        }
    }
}

/// The grid points: vary[0] x vary[1] x ... x zip (one axis). Each point
/// lists (parameter index in vary-then-zip order, value index).
fn grid(vary: &[Param], zip: &[Param]) -> Vec<Vec<(usize, usize)>> {
    let mut axes: Vec<Vec<Vec<(usize, usize)>>> = Vec::new();
    for (i, p) in vary.iter().enumerate() {
        axes.push((0..p.values.len()).map(|j| vec![(i, j)]).collect());
    }
    if !zip.is_empty() {
        let n = zip[0].values.len();
        axes.push(
            (0..n)
                .map(|j| (0..zip.len()).map(|z| (vary.len() + z, j)).collect())
                .collect(),
        );
    }
    let mut points: Vec<Vec<(usize, usize)>> = vec![Vec::new()];
    for axis in &axes {
        let mut next = Vec::new();
        for p in &points {
            for choice in axis {
                let mut q = p.clone();
                q.extend(choice.iter().copied());
                next.push(q);
            }
        }
        points = next;
    }
    points
}

/// One group per base and grid point, each scenario validated with the
/// overrides; a scenario's complaint is blamed on the override it is about.
fn groups(
    ctx: &mut Ctx,
    bases: &[(String, String, String)],
    points: &[Vec<(usize, usize)>],
    all: &[&Param],
    set: &[Param],
) -> Vec<Group> {
    let fixed: Vec<(String, toml::Value)> = set
        .iter()
        .map(|p| (p.path.clone(), p.values[0].clone()))
        .collect();
    let mut groups = Vec::new();
    for (bname, borigin, btext) in bases {
        for point in points {
            let params: Vec<(String, toml::Value)> = point
                .iter()
                .map(|&(pi, vi)| (all[pi].path.clone(), all[pi].values[vi].clone()))
                .collect();
            let mut overrides = fixed.clone();
            overrides.extend(params.iter().cloned());
            match forage_scenario::parse_with_overrides(btext, borigin, &overrides) {
                Ok((_, text)) => {
                    let sha256 = sha256_hex(text.as_bytes());
                    groups.push(Group {
                        scenario: bname.clone(),
                        labels: Vec::new(),
                        params,
                        text,
                        origin: borigin.clone(),
                        sha256,
                    });
                }
                Err(ds) => blame(ctx, ds, point, all, set),
            }
        }
    }
    groups
}

/// Turns a base scenario's diagnostics under a grid point's overrides into
/// the sweep file's: at the override that touches the failing field.
fn blame(ctx: &mut Ctx, ds: Diagnostics, point: &[(usize, usize)], all: &[&Param], set: &[Param]) {
    for d in ds.0 {
        let culprit = point
            .iter()
            .map(|&(pi, vi)| (all[pi], vi))
            .chain(set.iter().map(|p| (p, 0)))
            .find(|(p, _)| touches(&d.field, &p.path));
        match culprit {
            Some((p, vi)) => {
                let what = cell(&p.values[vi]);
                let d2 = format!("{what} in {}: {}: {}", d.file, d.field, d.message);
                if !ctx.errors.iter().any(|e| e.message == d2) {
                    ctx.err(p.spans[vi].clone(), &p.field, d2);
                }
            }
            None => {
                if !ctx.errors.contains(&d) {
                    ctx.errors.push(d)
                }
            }
        }
    }
}

/// Whether a diagnostic at `field` is about the override at `path`.
fn touches(field: &str, path: &str) -> bool {
    let starts = |a: &str, b: &str| {
        a == b || (a.starts_with(b) && matches!(a.as_bytes().get(b.len()), Some(b'.') | Some(b'[')))
    };
    starts(field, path) || starts(path, field) && !field.is_empty()
}

/// Reads a sweep file from disk.
pub fn load_sweep(path: &Path) -> Result<Plan, Diagnostics> {
    let text = forage_scenario::read_text(path, "sweep")?;
    parse_sweep(&text, &path.display().to_string(), path.parent())
}

#[cfg(test)]
mod schema_tests {
    #[test]
    fn the_sweep_schema_names_exactly_the_fields_the_reader_accepts() {
        let s = super::sweep_schema();
        let props = s
            .get("properties")
            .and_then(|p| p.as_object())
            .expect("properties");
        let names: Vec<&str> = props.keys().map(|k| k.as_str()).collect();
        let mut want = super::SWEEP_FIELDS.to_vec();
        want.sort();
        let mut names = names;
        names.sort();
        assert_eq!(names, want);
    }
}
