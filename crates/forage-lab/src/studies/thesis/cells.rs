//! The factor cells: every combination of the choices the dissertation
//! leaves unstated (puck layout, sensing range, stop rule, claims), the
//! reproduction's own cell, and the overrides that make a built-in
//! scenario run in a cell.

use crate::engine::plan::{sha256_hex, Group};
use crate::LabError;
use forage_core::fsa::StopRule;

pub(super) fn group(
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
    /// Uniformly at random, [`EDGE_CLEARANCE`] m clear of the edge
    /// (Table 4.1), per seed.
    Uniform,
    /// Each kind's pucks at random in a [`CLUSTER_SIDE`] m square of that
    /// same area (still [`EDGE_CLEARANCE`] m clear of the edge), placed as
    /// close as it can be to the home that accepts the kind.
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

/// Table 4.1's "Distance to the Area edge": 5 m (m).
pub const EDGE_CLEARANCE: f64 = 5.0;

/// The side of a clustered kind's square (m).
pub const CLUSTER_SIDE: f64 = 7.0;

/// The square a clustered kind's pucks lie in: [`CLUSTER_SIDE`] m wide,
/// inside the area [`EDGE_CLEARANCE`] m clear of the arena's edge, its
/// centre as near to the home's centre as that allows. Pucks placed by a
/// wall (as a plain "within d m of the home" region allows next to a
/// corner home) are pucks a 0.7 m robot cannot always grasp, and Table 4.1
/// keeps every object 5 m from the edge.
pub fn cluster_square(width: f64, height: f64, home: (f64, f64)) -> ((f64, f64), (f64, f64)) {
    let half = CLUSTER_SIDE / 2.0;
    let clamp = |v: f64, size: f64| {
        let (lo, hi) = (EDGE_CLEARANCE + half, size - EDGE_CLEARANCE - half);
        if lo > hi {
            size / 2.0
        } else {
            v.clamp(lo, hi)
        }
    };
    let (cx, cy) = (clamp(home.0, width), clamp(home.1, height));
    ((cx - half, cy - half), (cx + half, cy + half))
}

/// How robots move and meet.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Motion {
    /// forage's own: solid robots that avoid each other.
    Forage,
    /// MissionLab 7.0's (`profile = "missionlab"`): robots pass through
    /// each other (docs/experiments.md).
    MissionLab,
}

impl Motion {
    pub fn name(self) -> &'static str {
        match self {
            Motion::Forage => "forage",
            Motion::MissionLab => "missionlab",
        }
    }
}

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
    pub motion: Motion,
}

/// The pilot's cell (the plan's power calculation ran in it), and the
/// quick plan's first: what the dissertation states -- Algorithm 3.1's
/// task pool (global claims), a robot that stops when nothing it may take
/// is available anywhere (the global reading of "DetectObject = 0"),
/// MissionLab's `Detect` range (15 m) -- and the literal "scattered
/// randomly" (uniform). Which cell the report's headline uses is decided
/// by fidelity ([`super::fidelity`]), not by this.
pub const MAIN: Cell = Cell {
    layout: Layout::Uniform,
    sensing: 15.0,
    stop: StopRule::Global,
    claims: "global",
    motion: Motion::Forage,
};

impl Cell {
    /// The factor labels, in table order.
    pub fn labels(&self) -> [(&'static str, String); 5] {
        [
            ("layout", self.layout.name().to_string()),
            ("sensing", format!("{}", self.sensing)),
            ("stop", self.stop.name().to_string()),
            ("claims", self.claims.to_string()),
            ("motion", self.motion.name().to_string()),
        ]
    }

    /// The labels as owned pairs (how results carry them).
    pub fn owned_labels(&self) -> Vec<(String, String)> {
        self.labels()
            .iter()
            .map(|(k, v)| (k.to_string(), v.clone()))
            .collect()
    }
}

/// The factor names, as label columns.
pub const FACTORS: [&str; 5] = ["layout", "sensing", "stop", "claims", "motion"];

/// A result of one factor cell (an E1-E4 team comparison, an E5 curve),
/// known by its factor labels.
pub trait Labelled {
    /// The factor labels (layout, sensing, stop, claims, motion), in table order.
    fn labels(&self) -> &[(String, String)];

    /// Whether this is the cell with these labels.
    fn is_cell(&self, labels: &[(String, String)]) -> bool {
        self.labels() == labels
    }

    /// `layout=uniform, sensing=15, ...`.
    fn cell_text(&self) -> String {
        self.labels()
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The value of one factor, `""` when it is not a label.
    fn label(&self, factor: &str) -> &str {
        self.labels()
            .iter()
            .find(|(k, _)| k == factor)
            .map_or("", |(_, v)| v.as_str())
    }
}

/// Whether factor labels are those of the pilot's cell, [`MAIN`].
pub fn is_main(labels: &[(String, String)]) -> bool {
    labels
        .iter()
        .zip(MAIN.labels().iter())
        .all(|((_, a), (_, b))| a == b)
}

fn layout(name: &str) -> Layout {
    if name == "clustered" {
        Layout::Clustered
    } else {
        Layout::Uniform
    }
}

fn stop(name: &str) -> StopRule {
    if name == "local" {
        StopRule::Local
    } else {
        StopRule::Global
    }
}

/// Every cell of the plan: the factor grid in the plan's order, then the
/// MissionLab-literal cell; the quick plan has the pilot's cell and the
/// literal one only.
pub fn cells(quick: bool) -> Vec<Cell> {
    let c = &super::plan::get().cells;
    let lit = &c.literal;
    let literal = Cell {
        layout: layout(&lit.layout),
        sensing: lit.sensing,
        stop: stop(&lit.stop),
        claims: lit.claims.as_str(),
        motion: if lit.motion == "missionlab" {
            Motion::MissionLab
        } else {
            Motion::Forage
        },
    };
    if quick {
        return vec![MAIN, literal];
    }
    let mut all = Vec::new();
    for l in &c.layout {
        for &sensing in &c.sensing {
            for s in &c.stop {
                for claims in &c.claims {
                    all.push(Cell {
                        layout: layout(l),
                        sensing,
                        stop: stop(s),
                        claims: claims.as_str(),
                        motion: Motion::Forage,
                    });
                }
            }
        }
    }
    if !all.contains(&literal) {
        all.push(literal);
    }
    all
}

/// The overrides that make a built-in scenario run in `cell`.
pub(super) fn cell_params(scenario: &str, cell: &Cell) -> Result<Vec<(String, toml::Value)>, LabError> {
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
    if cell.motion == Motion::MissionLab {
        p.push(("profile".to_string(), toml::Value::String("missionlab".into())));
    }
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
            let c = home.region.centre();
            let (min, max) = cluster_square(sc.arena.width, sc.arena.height, (c.x, c.y));
            let point =
                |(x, y): (f64, f64)| toml::Value::Array(vec![toml::Value::Float(x), toml::Value::Float(y)]);
            let mut t = toml::map::Map::new();
            t.insert("min".into(), point(min));
            t.insert("max".into(), point(max));
            p.push((format!("pucks[{i}].region"), toml::Value::Table(t)));
        }
    }
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The clustered squares of the dissertation's 31 x 30 m world: 5 m
    /// clear of every edge (Table 4.1), as near their home as that allows,
    /// and seen whole from a corner home at MissionLab's 15 m.
    #[test]
    fn cluster_squares_keep_table_4_1s_edge_clearance() {
        let (w, h) = (31.0, 30.0);
        for (home, want) in [
            ((2.5, 27.0), ((5.0, 18.0), (12.0, 25.0))),
            ((28.5, 27.0), ((19.0, 18.0), (26.0, 25.0))),
            ((28.5, 3.0), ((19.0, 5.0), (26.0, 12.0))),
            ((15.5, 2.5), ((12.0, 5.0), (19.0, 12.0))),
            ((15.5, 15.0), ((12.0, 11.5), (19.0, 18.5))),
        ] {
            let (min, max) = cluster_square(w, h, home);
            assert_eq!((min, max), want, "{home:?}");
            let far = [(min.0, min.1), (min.0, max.1), (max.0, min.1), (max.0, max.1)]
                .iter()
                .map(|&(x, y)| ((x - home.0).powi(2) + (y - home.1).powi(2)).sqrt())
                .fold(0.0, f64::max);
            assert!(far < 15.0, "{home:?}: {far}");
        }
        // An arena too small for the square: centred.
        assert_eq!(cluster_square(12.0, 12.0, (1.0, 1.0)), ((2.5, 2.5), (9.5, 9.5)));
    }
}
