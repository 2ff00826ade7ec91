//! The results folder: `runs.csv`, `robots.csv`, `robot_states.csv`,
//! `series.csv` (when the scenarios ask for a time series) and
//! `manifest.json`, written so that no reader ever sees half a row or half
//! a file.

use super::plan::{cell, Plan, Run};
use super::table::{csv_line, float, read_table};
use crate::LabError;
use forage_core::Report;
use forage_scenario::output;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap, HashSet};
use std::io::Write;
use std::path::{Path, PathBuf};

pub const RUNS: &str = "runs.csv";
pub const ROBOTS: &str = "robots.csv";
pub const MANIFEST: &str = "manifest.json";
pub const ROBOT_STATES: &str = "robot_states.csv";
pub const SERIES: &str = "series.csv";

/// The version of the results folder's formats (the CSV columns, the
/// manifest) and of the report JSON: see docs/experiments.md.
pub use forage_core::metrics::SCHEMA_VERSION;

/// Manifests written before versions were recorded had version 1.
fn schema_v1() -> u32 {
    1
}

/// Metric columns of `runs.csv`, after key, labels, scenario, parameters,
/// rep and seed.
pub const RUN_METRICS: &[&str] = &[
    "finished",
    "completion_time_s",
    "end_time_s",
    "total_foraging_time_s",
    "pucks",
    "delivered",
    "undelivered",
    "end_reason",
    "wrong_home_deliveries",
    "conflicts",
    "interference_s",
    "proximity_s",
    "distance_m",
    "robots",
    "failed_robots",
    "steps",
    "messages",
    "mission",
    "respawned",
    "throughput_per_min",
];

pub const ROBOT_COLUMNS: &[&str] = &[
    "key",
    "robot",
    "speciality",
    "foraging_time_s",
    "delivered",
    "distance_m",
    "interference_s",
    "proximity_s",
    "conflicts",
    "claims",
    "abandoned",
    "messages",
    "failed",
];

/// `robot_states.csv`: seconds each robot spent in each FSA state, one row
/// per (run, robot, state) (tidy, "long" form).
pub const ROBOT_STATE_COLUMNS: &[&str] = &["key", "robot", "state", "seconds"];

/// A resolved scenario, as the manifest lists it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScenarioEntry {
    pub scenario: String,
    pub labels: BTreeMap<String, String>,
    pub params: BTreeMap<String, String>,
    pub sha256: String,
}

/// `manifest.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// [`SCHEMA_VERSION`] of the forage that wrote the folder.
    #[serde(default = "schema_v1")]
    pub schema_version: u32,
    pub program: String,
    pub version: String,
    /// The study that planned the runs (its name, e.g. `sweep`, `thesis`):
    /// which report `forage report DIR` writes.
    pub kind: String,
    pub name: String,
    pub description: String,
    /// The sweep file's text, or the thesis options.
    pub source: String,
    pub plan_sha256: String,
    pub label_columns: Vec<String>,
    pub param_columns: Vec<String>,
    pub scenarios: Vec<ScenarioEntry>,
    /// Every key of the whole plan (not only this shard), in output order.
    pub keys: Vec<String>,
    /// `K/N` for a shard's folder, null for a whole plan.
    pub shard: Option<String>,
    pub runs_total: usize,
    pub runs_in_shard: usize,
    pub runs_done: usize,
    pub complete: bool,
    /// Wall-clock seconds spent running, summed over resumed sessions (and
    /// over shards after a merge).
    pub elapsed_s: f64,
    pub threads: usize,
    /// Folders a merge combined.
    #[serde(default)]
    pub merged_from: Vec<String>,
    /// The analysis plan the runs were made under (see [`Plan::analysis_plan`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub analysis_plan: Option<String>,
}

impl Manifest {
    pub fn new(plan: &Plan, shard: Option<String>, runs_in_shard: usize, threads: usize) -> Manifest {
        Manifest {
            schema_version: SCHEMA_VERSION,
            program: "forage".into(),
            version: env!("CARGO_PKG_VERSION").into(),
            kind: plan.kind.clone(),
            name: plan.name.clone(),
            description: plan.description.clone(),
            source: plan.source.clone(),
            plan_sha256: plan.sha256(),
            label_columns: plan.label_columns.clone(),
            param_columns: plan.param_columns.clone(),
            scenarios: plan
                .groups
                .iter()
                .map(|g| ScenarioEntry {
                    scenario: g.scenario.clone(),
                    labels: g.labels.iter().cloned().collect(),
                    params: g.params.iter().map(|(k, v)| (k.clone(), cell(v))).collect(),
                    sha256: g.sha256.clone(),
                })
                .collect(),
            keys: plan.runs.iter().map(|r| r.key.clone()).collect(),
            shard,
            runs_total: plan.runs.len(),
            runs_in_shard,
            runs_done: 0,
            complete: false,
            elapsed_s: 0.0,
            threads,
            merged_from: Vec::new(),
            analysis_plan: plan.analysis_plan.clone(),
        }
    }

    pub fn read(dir: &Path) -> Result<Manifest, LabError> {
        let p = dir.join(MANIFEST);
        let text = std::fs::read_to_string(&p).map_err(|e| LabError::io(&p, e))?;
        serde_json::from_str(&text)
            .map_err(|e| LabError::new(format!("{}: not a forage manifest: {e}", p.display())))
    }

    pub fn write(&self, dir: &Path) -> Result<(), LabError> {
        let text = serde_json::to_string_pretty(self).map_err(|e| LabError::new(e.to_string()))? + "\n";
        Ok(output::write(&dir.join(MANIFEST), text.as_bytes())?)
    }
}

/// The header of `runs.csv` for a plan.
pub fn run_header(label_columns: &[String], param_columns: &[String]) -> Vec<String> {
    let mut h = vec!["key".to_string()];
    h.extend(label_columns.iter().cloned());
    h.push("scenario".into());
    h.extend(param_columns.iter().cloned());
    h.push("rep".into());
    h.push("seed".into());
    h.extend(RUN_METRICS.iter().map(|s| s.to_string()));
    h
}

/// The `runs.csv` row of a finished run.
pub fn run_row(plan: &Plan, run: &Run, r: &Report) -> String {
    let g = &plan.groups[run.group];
    let mut f: Vec<String> = vec![run.key.clone()];
    for l in &plan.label_columns {
        f.push(
            g.labels
                .iter()
                .find(|(k, _)| k == l)
                .map(|(_, v)| v.clone())
                .unwrap_or_default(),
        );
    }
    f.push(g.scenario.clone());
    for p in &plan.param_columns {
        f.push(
            g.params
                .iter()
                .find(|(k, _)| k == p)
                .map(|(_, v)| cell(v))
                .unwrap_or_default(),
        );
    }
    let m = &r.mission;
    f.push(run.rep.to_string());
    f.push(run.seed.to_string());
    f.extend([
        m.finished.to_string(),
        m.completion_time_s.map_or(String::new(), float),
        float(m.end_time_s),
        float(m.total_foraging_time_s),
        m.pucks.to_string(),
        m.delivered.to_string(),
        m.undelivered.to_string(),
        m.end_reason.name().to_string(),
        m.wrong_home_deliveries.to_string(),
        m.conflicts.to_string(),
        float(m.interference_s),
        float(m.proximity_s),
        float(m.distance_m),
        m.robots.to_string(),
        m.failed_robots.to_string(),
        m.steps.to_string(),
        m.messages.to_string(),
        m.mission.name().to_string(),
        m.respawned.to_string(),
        float(m.throughput_per_min),
    ]);
    csv_line(f)
}

/// The `robots.csv` rows of a finished run.
pub fn robot_rows(run: &Run, r: &Report) -> String {
    let mut s = String::new();
    for rb in &r.robots {
        s.push_str(&csv_line([
            run.key.clone(),
            rb.id.to_string(),
            rb.speciality.clone(),
            float(rb.foraging_time_s),
            rb.delivered.to_string(),
            float(rb.distance_m),
            float(rb.interference_s),
            float(rb.proximity_s),
            rb.conflicts.to_string(),
            rb.claims.to_string(),
            rb.abandoned.to_string(),
            rb.messages.to_string(),
            rb.failed.to_string(),
        ]));
    }
    s
}

/// The `robot_states.csv` rows of a finished run: every robot, every state
/// of its machine (zeros included, so each robot's rows sum to its time).
pub fn robot_state_rows(run: &Run, r: &Report) -> String {
    let mut s = String::new();
    for rb in &r.robots {
        for st in &rb.time_in_state_s {
            s.push_str(&csv_line([
                run.key.clone(),
                rb.id.to_string(),
                st.state.clone(),
                float(st.seconds),
            ]));
        }
    }
    s
}

/// The header of `series.csv`: `key` and the time-series columns for the
/// union of the plan's kinds and states.
pub fn series_header(kinds: &[String], states: &[String]) -> Vec<String> {
    let mut h = vec!["key".to_string()];
    h.extend(super::series::columns(kinds, states));
    h
}

/// The `series.csv` rows of a finished run (none if it recorded no series).
pub fn series_rows(run: &Run, r: &Report, kinds: &[String], states: &[String]) -> String {
    let mut s = String::new();
    if let Some(series) = &r.series {
        for row in super::series::rows(series, kinds, states) {
            s.push_str(&csv_line(std::iter::once(run.key.clone()).chain(row)));
        }
    }
    s
}

/// Appends whole lines to a results file, flushing after each batch.
pub struct Appender {
    file: std::fs::File,
    path: PathBuf,
}

impl Appender {
    pub fn open(path: &Path) -> Result<Appender, LabError> {
        let file = std::fs::OpenOptions::new()
            .append(true)
            .create(true)
            .open(path)
            .map_err(|e| LabError::io(path, e))?;
        Ok(Appender {
            file,
            path: path.to_path_buf(),
        })
    }

    pub fn append(&mut self, lines: &str) -> Result<(), LabError> {
        self.file
            .write_all(lines.as_bytes())
            .map_err(|e| LabError::io(&self.path, e))?;
        self.file.flush().map_err(|e| LabError::io(&self.path, e))
    }
}

/// The rows of `runs.csv` and of the per-run tables by key.
#[derive(Clone, Debug, Default)]
pub struct Rows {
    pub run_header: Vec<String>,
    pub runs: HashMap<String, Vec<String>>,
    pub robots: HashMap<String, Vec<Vec<String>>>,
    pub robot_states: HashMap<String, Vec<Vec<String>>>,
    /// `series.csv`'s header; empty when the folder has no time series.
    pub series_header: Vec<String>,
    pub series: HashMap<String, Vec<Vec<String>>>,
    /// Damaged lines found while reading: (file, 1-based line).
    pub damaged_lines: Vec<(&'static str, u64)>,
}

impl Rows {
    /// The runs whose rows do not hold together, with the reason: a run row
    /// whose numbers do not parse, or robot rows that are not exactly
    /// robots 0 .. n-1 once each (n = the run row's `robots`), each with
    /// numbers that parse. Sorted by key.
    pub fn incomplete(&self) -> Vec<(String, String)> {
        let col = |name: &str| self.run_header.iter().position(|h| h == name);
        let (robots_col, seed_col) = (col("robots"), col("seed"));
        let mut out = Vec::new();
        for (key, row) in &self.runs {
            let want = robots_col
                .and_then(|c| row.get(c))
                .and_then(|v| v.parse::<usize>().ok());
            let Some(want) = want else {
                out.push((key.clone(), format!("its {RUNS} row has no robot count")));
                continue;
            };
            if seed_col
                .and_then(|c| row.get(c))
                .and_then(|v| v.parse::<u64>().ok())
                .is_none()
            {
                out.push((key.clone(), format!("its {RUNS} row has no seed")));
                continue;
            }
            let rows = self.robots.get(key).map_or(&[][..], |v| &v[..]);
            let mut ids: Vec<usize> = Vec::with_capacity(rows.len());
            let mut bad = None;
            for r in rows {
                match robot_row_problem(r) {
                    Some(p) => {
                        bad = Some(p);
                        break;
                    }
                    None => ids.push(r[1].parse().unwrap_or(usize::MAX)),
                }
            }
            if let Some(p) = bad {
                out.push((key.clone(), format!("a {ROBOTS} row {p}")));
                continue;
            }
            ids.sort_unstable();
            if ids.len() != want || ids.iter().enumerate().any(|(i, &id)| i != id) {
                out.push((
                    key.clone(),
                    format!("{} of its {want} robot rows in {ROBOTS}", ids.len()),
                ));
            }
        }
        out.sort();
        out
    }

    /// Drops `key`'s rows (to run it again).
    pub fn forget(&mut self, key: &str) {
        self.runs.remove(key);
        self.robots.remove(key);
        self.robot_states.remove(key);
        self.series.remove(key);
    }
}

/// What is wrong with a `robots.csv` row, if anything: the robot id an
/// integer, every count and time a number.
fn robot_row_problem(r: &[String]) -> Option<String> {
    if r[1].parse::<usize>().is_err() {
        return Some(format!("has robot id `{}`", forage_core::text::escape(&r[1])));
    }
    for (i, name) in ROBOT_COLUMNS.iter().enumerate() {
        let numeric = matches!(
            *name,
            "foraging_time_s"
                | "delivered"
                | "distance_m"
                | "interference_s"
                | "conflicts"
                | "claims"
                | "abandoned"
        );
        if numeric && r[i].parse::<f64>().is_err() {
            return Some(format!(
                "of robot {} has {name} `{}`",
                r[1],
                forage_core::text::escape(&r[i])
            ));
        }
    }
    None
}

/// Reads a results folder's CSVs, keeping each key's first complete
/// `runs.csv` row and only the per-run rows of keys that have one (they
/// are written before their run row, so a run without its run row is
/// unfinished). Per-run rows of one key are deduplicated by their identity
/// (robot; robot and state; sample time).
pub fn read_rows(dir: &Path) -> Result<Rows, LabError> {
    let mut out = Rows::default();
    if let Some(t) = read_table(&dir.join(RUNS))? {
        out.run_header = t.header.clone();
        out.damaged_lines.extend(t.damaged.iter().map(|&l| (RUNS, l)));
        for row in t.rows {
            out.runs.entry(row[0].clone()).or_insert(row);
        }
    }
    out.robots = read_detail(
        dir,
        ROBOTS,
        Some(ROBOT_COLUMNS),
        2,
        &out.runs,
        &mut out.damaged_lines,
    )?
    .1;
    out.robot_states = read_detail(
        dir,
        ROBOT_STATES,
        Some(ROBOT_STATE_COLUMNS),
        3,
        &out.runs,
        &mut out.damaged_lines,
    )?
    .1;
    (out.series_header, out.series) = read_detail(dir, SERIES, None, 2, &out.runs, &mut out.damaged_lines)?;
    Ok(out)
}

type Detail = (Vec<String>, HashMap<String, Vec<Vec<String>>>);

/// One per-run table: its header (checked against `expect` when given) and
/// the rows of finished keys, unique in their first `id` columns.
fn read_detail(
    dir: &Path,
    name: &'static str,
    expect: Option<&[&str]>,
    id: usize,
    runs: &HashMap<String, Vec<String>>,
    damaged: &mut Vec<(&'static str, u64)>,
) -> Result<Detail, LabError> {
    let path = dir.join(name);
    let Some(t) = read_table(&path)? else {
        return Ok(Default::default());
    };
    damaged.extend(t.damaged.iter().map(|&l| (name, l)));
    let bad_header = match expect {
        Some(e) => t.header != e,
        None => t.header.first().is_none_or(|h| h != "key"),
    };
    if bad_header {
        return Err(LabError::new(format!(
            "{}: unexpected header (written by another version of forage?)",
            path.display()
        )));
    }
    let mut seen: HashSet<Vec<String>> = HashSet::new();
    let mut rows: HashMap<String, Vec<Vec<String>>> = HashMap::new();
    for row in t.rows {
        if runs.contains_key(&row[0]) && seen.insert(row[..id.min(row.len())].to_vec()) {
            rows.entry(row[0].clone()).or_default().push(row);
        }
    }
    Ok((t.header, rows))
}

/// Writes `runs.csv` and the per-run tables whole, rows in `order` (keys
/// missing from `rows` are skipped), each via a temporary file and a
/// rename. `series.csv` is written when `rows.series_header` is set.
pub fn write_sorted(dir: &Path, header: &[String], rows: &Rows, order: &[String]) -> Result<(), LabError> {
    let mut runs = csv_line(header);
    let mut robots = csv_line(ROBOT_COLUMNS);
    let mut states = csv_line(ROBOT_STATE_COLUMNS);
    let mut series = csv_line(&rows.series_header);
    // Robots in id order (the file order already, unless a merge mixed them).
    let by_robot = |r: &Vec<String>| r[1].parse::<u64>().unwrap_or(u64::MAX);
    for k in order {
        if let Some(r) = rows.runs.get(k) {
            runs.push_str(&csv_line(r));
            if let Some(rs) = rows.robots.get(k) {
                let mut rs = rs.clone();
                rs.sort_by_key(by_robot);
                for r in rs {
                    robots.push_str(&csv_line(&r));
                }
            }
            if let Some(rs) = rows.robot_states.get(k) {
                let mut rs = rs.clone();
                // Stable: each robot's states stay in their machine's order.
                rs.sort_by_key(by_robot);
                for r in rs {
                    states.push_str(&csv_line(&r));
                }
            }
            for r in rows.series.get(k).into_iter().flatten() {
                series.push_str(&csv_line(r));
            }
        }
    }
    // Per-run tables first: a crash between the renames leaves runs.csv
    // (the record of what is done) as it was, which resume handles.
    output::write(&dir.join(ROBOTS), robots.as_bytes())?;
    output::write(&dir.join(ROBOT_STATES), states.as_bytes())?;
    if !rows.series_header.is_empty() {
        output::write(&dir.join(SERIES), series.as_bytes())?;
    }
    Ok(output::write(&dir.join(RUNS), runs.as_bytes())?)
}
