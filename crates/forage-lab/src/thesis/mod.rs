//! The dissertation's chapter 4 (E1-E5) as a plan, and the report that
//! sets our statistics beside its single runs.
//!
//! The plan runs every experiment over the factors the dissertation does
//! not state (puck layout, sensing range, stop rule, claims; see
//! [`Cell`]), both teams of an experiment on common seeds. The report is
//! one section per experiment ([`teams`] for E1-E4, [`e5`]) built on the
//! shared helpers in [`verdict`] and [`table`].

mod data;
pub mod e5;
pub mod table;
pub mod teams;
pub mod verdict;

pub use data::Data;
pub use verdict::{Finding, Verdict};

use crate::plan::{derive_seed, sha256_hex, Group, Kind, Plan};
use crate::results::{write_atomic, Manifest};
use crate::LabError;
use forage_core::fsa::StopRule;
use std::fmt::Write as _;
use std::path::Path;

/// Options of `forage experiment thesis`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Options {
    /// Seeds per configuration.
    pub reps: u64,
    /// A shrunken configuration for tests: `max_time = 300` s everywhere,
    /// two factor cells only (the reproduction's and its clustered twin)
    /// and E5 team sizes 1, 3 and 6 only.
    pub quick: bool,
}

/// Seeds per configuration by default: enough that no verdict of the
/// report flips between the first half of the seeds and all of them (the
/// report's stability check measures exactly that).
pub const DEFAULT_REPS: u64 = 200;

impl Default for Options {
    fn default() -> Options {
        Options {
            reps: DEFAULT_REPS,
            quick: false,
        }
    }
}

/// The dissertation's numbers: per-robot foraging times and Total.
pub struct Published {
    pub id: &'static str,
    pub table: &'static str,
    pub figure: &'static str,
    pub what: &'static str,
    pub hom: &'static [f64],
    pub hom_total: f64,
    pub het: &'static [f64],
    pub het_total: f64,
    /// The dissertation's claim: true = homogeneous faster.
    pub hom_faster: bool,
}

pub const PUBLISHED: [Published; 4] = [
    Published {
        id: "E1",
        table: "4.6",
        figure: "4.13",
        what: "2 robots, 12 red + 8 green pucks, one home",
        hom: &[68.132, 61.205],
        hom_total: 129.337,
        het: &[69.55, 68.473],
        het_total: 138.023,
        hom_faster: true,
    },
    Published {
        id: "E2",
        table: "4.7",
        figure: "4.14",
        what: "3 robots, 12/8/7 pucks of mixed sizes, one home",
        hom: &[57.29, 53.52, 49.79],
        hom_total: 160.60,
        het: &[40.16, 65.64, 58.70],
        het_total: 164.50,
        hom_faster: true,
    },
    Published {
        id: "E3",
        table: "4.8",
        figure: "4.15",
        what: "3 robots, 12/8/7 pucks of mixed sizes, one home per colour",
        hom: &[67.772, 67.375, 73.614],
        hom_total: 208.761,
        het: &[77.749, 41.454, 62.124],
        het_total: 181.327,
        hom_faster: false,
    },
    Published {
        id: "E4",
        table: "4.9",
        figure: "4.16",
        what: "6 robots, 24/16/14 pucks, one home per colour",
        hom: &[79.86, 84.65, 80.12, 51.06, 96.03, 77.20],
        hom_total: 468.93,
        het: &[55.99, 76.81, 57.55, 50.10, 72.78, 51.70],
        het_total: 364.93,
        hom_faster: false,
    },
];

/// Table 4.10: team size and "Total Time".
pub const PUBLISHED_E5: [(u64, f64); 6] = [
    (3, 197.85),
    (4, 185.37),
    (5, 183.24),
    (6, 174.42),
    (7, 189.23),
    (8, 197.49),
];

/// E5's team sizes: 1-16 (the dissertation's 3-8, extended both ways).
pub fn e5_sizes(quick: bool) -> Vec<u64> {
    if quick {
        vec![1, 3, 6]
    } else {
        (1..=16).collect()
    }
}

/// E5's time limit: long enough that one robot finishes 54 pucks.
pub const E5_MAX_TIME: f64 = 12000.0;

fn group(
    scenario: &str,
    labels: &[(&str, &str)],
    params: Vec<(String, toml::Value)>,
    set: &[(String, toml::Value)],
) -> Result<Group, LabError> {
    let b = forage_scenario::builtin(scenario)
        .ok_or_else(|| LabError::new(format!("no built-in scenario `{scenario}`")))?;
    let origin = format!("{scenario}.toml");
    let mut ov = set.to_vec();
    ov.extend(params.iter().cloned());
    let (_, text) = forage_scenario::parse_with_overrides(b.text, &origin, &ov)?;
    Ok(Group {
        scenario: scenario.to_string(),
        labels: labels
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect(),
        params,
        sha256: sha256_hex(text.as_bytes()),
        text,
        origin,
    })
}

/// How the pucks lie.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// Uniformly at random, 5 m clear of the edge (Table 4.1), per seed.
    Uniform,
    /// Each kind's pucks at random within [`CLUSTER_DISTANCE`] m of the
    /// edge of the home that accepts it.
    Clustered,
}

impl Layout {
    pub fn name(self) -> &'static str {
        match self {
            Layout::Uniform => "uniform",
            Layout::Clustered => "clustered",
        }
    }
}

/// How far beyond its home's edge a clustered kind's pucks may lie (m).
pub const CLUSTER_DISTANCE: f64 = 6.0;

/// One combination of the choices the dissertation leaves unstated (or
/// states in a way forage can read two ways): the factors of the report's
/// tables.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cell {
    pub layout: Layout,
    /// Puck sensing range, m: forage's default 8 or MissionLab's 15.
    pub sensing: f64,
    pub stop: StopRule,
    /// `allocation.claims`: "global" (Algorithm 3.1's task pool) or "none".
    pub claims: &'static str,
}

/// The reproduction's own cell: what the dissertation states (the local
/// stop rule of section 3.3; Algorithm 3.1's pool = global claims) and, where
/// it is silent, the shipped scenarios' named choices (uniform layout,
/// MissionLab's 15 m sensing).
pub const MAIN: Cell = Cell {
    layout: Layout::Uniform,
    sensing: 15.0,
    stop: StopRule::Local,
    claims: "global",
};

impl Cell {
    /// The factor labels, in table order.
    pub fn labels(&self) -> [(&'static str, String); 4] {
        [
            ("layout", self.layout.name().to_string()),
            ("sensing", format!("{}", self.sensing)),
            ("stop", self.stop.name().to_string()),
            ("claims", self.claims.to_string()),
        ]
    }
}

/// The factor names, as label columns.
pub const FACTORS: [&str; 4] = ["layout", "sensing", "stop", "claims"];

/// Every cell of the factor grid (2 x 2 x 2 x 2), the reproduction's first.
pub fn cells(quick: bool) -> Vec<Cell> {
    let mut all = vec![MAIN];
    for layout in [Layout::Uniform, Layout::Clustered] {
        for sensing in [8.0, 15.0] {
            for stop in [StopRule::Local, StopRule::Global] {
                for claims in ["global", "none"] {
                    let c = Cell {
                        layout,
                        sensing,
                        stop,
                        claims,
                    };
                    if c != MAIN {
                        all.push(c);
                    }
                }
            }
        }
    }
    if quick {
        all.retain(|c| {
            *c == MAIN
                || *c
                    == Cell {
                        layout: Layout::Clustered,
                        ..MAIN
                    }
        });
    }
    all
}

/// The overrides that make a built-in scenario run in `cell`.
fn cell_params(scenario: &str, cell: &Cell) -> Result<Vec<(String, toml::Value)>, LabError> {
    let mut p = vec![
        (
            "robots.sensor_range".to_string(),
            toml::Value::Float(cell.sensing),
        ),
        (
            "robots.stop_rule".to_string(),
            toml::Value::String(cell.stop.name().into()),
        ),
        (
            "allocation.claims".to_string(),
            toml::Value::String(cell.claims.into()),
        ),
    ];
    if cell.layout == Layout::Clustered {
        let b = forage_scenario::builtin(scenario)
            .ok_or_else(|| LabError::new(format!("no built-in scenario `{scenario}`")))?;
        let sc = forage_scenario::parse_str(b.text, &format!("{scenario}.toml"))?;
        for (i, g) in sc.pucks.iter().enumerate() {
            let home = sc
                .homes
                .iter()
                .find(|h| h.accepts(g.kind))
                .ok_or_else(|| LabError::new(format!("{scenario}: no home accepts pucks[{i}]")))?;
            let mut t = toml::map::Map::new();
            t.insert("near".into(), toml::Value::String(home.name.clone()));
            t.insert("distance".into(), toml::Value::Float(CLUSTER_DISTANCE));
            p.push((format!("pucks[{i}].region"), toml::Value::Table(t)));
        }
    }
    Ok(p)
}

/// The plan of `forage experiment thesis`.
pub fn plan(opts: Options) -> Result<Plan, LabError> {
    if opts.reps == 0 {
        return Err(LabError::new("--reps must be at least 1"));
    }
    let mut set: Vec<(String, toml::Value)> = Vec::new();
    if opts.quick {
        set.push(("max_time".into(), toml::Value::Float(300.0)));
    }
    let mut groups = Vec::new();
    for cell in cells(opts.quick) {
        let cl = cell.labels();
        for p in &PUBLISHED {
            let e = p.id.to_lowercase();
            for team in ["homogeneous", "heterogeneous"] {
                let scenario = format!("{e}-{team}");
                let mut labels: Vec<(&str, &str)> = vec![("experiment", p.id), ("team", team)];
                labels.extend(cl.iter().map(|(k, v)| (*k, v.as_str())));
                groups.push(group(&scenario, &labels, cell_params(&scenario, &cell)?, &set)?);
            }
        }
    }
    // E5 in the reproduction's cell only (a factor grid over 16 team sizes
    // would cost more than the rest of the report together).
    let mut e5_set = set.clone();
    if !opts.quick {
        e5_set.push(("max_time".into(), toml::Value::Float(E5_MAX_TIME)));
    }
    let cl = MAIN.labels();
    for n in e5_sizes(opts.quick) {
        let mut labels: Vec<(&str, &str)> = vec![("experiment", "E5"), ("team", "homogeneous")];
        labels.extend(cl.iter().map(|(k, v)| (*k, v.as_str())));
        let mut params = vec![("robots.count".to_string(), toml::Value::Integer(n as i64))];
        params.extend(cell_params("e5-team-6", &MAIN)?);
        groups.push(group("e5-team-6", &labels, params, &e5_set)?);
    }
    let reps: Vec<u64> = (1..=opts.reps).collect();
    let mut label_columns = vec!["experiment".to_string(), "team".to_string()];
    label_columns.extend(FACTORS.iter().map(|s| s.to_string()));
    let plan = Plan {
        kind: Kind::Thesis,
        name: "thesis".into(),
        description: "the dissertation's chapter 4: E1-E5 over the unstated factors".into(),
        source: format!(
            "forage experiment thesis --reps {}{}",
            opts.reps,
            if opts.quick { " --quick" } else { "" }
        ),
        label_columns,
        param_columns: vec!["robots.count".into()],
        groups,
        runs: Vec::new(),
    };
    let mut plan = plan.expand(&reps);
    // Common random numbers: every run of an experiment with replicate r
    // gets the same seed, whatever its team, cell or team size, so both
    // teams forage the same puck layouts from the same start poses.
    for r in &mut plan.runs {
        let g = &plan.groups[r.group];
        let e = g
            .labels
            .iter()
            .find(|(k, _)| k == "experiment")
            .map_or("", |(_, v)| v.as_str());
        r.seed = derive_seed(&format!("thesis;{e};seed={}", r.rep));
    }
    Ok(plan)
}

/// Writes `report.md` and the plots into `dir` from its CSVs. Returns the
/// findings (one per dissertation conclusion).
pub fn write_report(dir: &Path) -> Result<Vec<Finding>, LabError> {
    let data = Data::read(dir)?;
    let manifest = Manifest::read(dir).ok();
    let max_rep = data.max_rep();
    // Every test of the report, at all seeds and at the first half (the
    // stability check), each with Holm's correction across the report.
    let full = verdict::Family::new(teams::analyse(&data, None), e5::analyse(&data, None));
    let half_reps = max_rep / 2;
    let half = (half_reps >= 2).then(|| {
        verdict::Family::new(
            teams::analyse(&data, Some(half_reps)),
            e5::analyse(&data, Some(half_reps)),
        )
    });
    let mut md = String::new();
    let _ = writeln!(md, "# forage: the dissertation's chapter 4, with statistics\n");
    if let Some(m) = &manifest {
        let _ = writeln!(
            md,
            "Produced by `{}` (forage {}), {} runs in {:.0} s of wall-clock time on {} thread(s); plan {}.\n",
            m.source,
            m.version,
            data.runs.rows.len(),
            m.elapsed_s,
            m.threads,
            &m.plan_sha256[..12.min(m.plan_sha256.len())]
        );
    }
    let mut findings = Vec::new();
    let summary = verdict::summary(&full, half.as_ref(), max_rep, half_reps);
    md.push_str(&summary);
    md.push_str(&table::method_text());
    for (i, e) in full.teams.iter().enumerate() {
        md.push_str(&teams::section(dir, &data, e, &full, i)?);
        findings.extend(teams::findings(e, &full, i));
    }
    if let Some(e) = &full.e5 {
        md.push_str(&e5::section(dir, &data, e)?);
        findings.push(e5::finding(e));
    }
    md.push_str(&table::time_scale(&full));
    md.push_str(&verdict::stability(&full, half.as_ref(), max_rep, half_reps));
    let _ = writeln!(md, "Files: `runs.csv` (one row per run), `robots.csv` (one row per robot per run), `manifest.json`, plots as SVG and PNG. Regenerate this report with `forage report DIR`.\n");
    write_atomic(&dir.join("report.md"), md.as_bytes())?;
    Ok(findings)
}
