//! `forage experiment lerman`: Lerman, Jones, Galstyan & Mataric 2006
//! (IJRR 25(3)) on forage. Robots running the `lerman` strategy forage two
//! kinds in a continuous mission (a delivered puck respawns, so the mix in
//! play stays fixed); at `t_step` a `kind_fractions` event changes the mix
//! in a step (the free pucks are re-drawn at once). Two worlds: the
//! well-mixed one of the paper's model (`pickup = "consume"`: a grasped
//! puck is consumed on the spot and respawns at random, so no robot
//! travels home) and forage's usual one (pucks carried home). Four claims
//! are tested in each, each with a verdict, beside the rate equation
//! integrated numerically ([`model`]) with the observation rates the runs
//! measured (`Memory::sightings`):
//!
//! 1. the fraction n of robots on red agrees with the model's fixed point
//!    n*(mu, h) within a margin at every h;
//! 2. the gap between n and mu shrinks as the history length h grows;
//! 3. the fluctuations of n fall as h grows;
//! 4. after a step change, adaptation takes longer as h grows.
//!
//! The runs are a plan (common seeds: every h meets the same layouts)
//! executed by [`run`] rather than by the engine, because the analysis
//! needs each run's time series (the fraction of robots on red, and of red
//! pucks, sampled every `sample_s`), written to `series.csv`. The analysis
//! ([`analyse`]) is a pure function of those series, tested on constructed
//! data; [`render`] writes the report; [`model`] is the rate equation.

pub mod analyse;
pub mod model;
pub mod render;
pub mod run;

pub use render::Claim;

use super::{Experiment, Rendered, Settings, Study};
use crate::engine::exec;
use crate::engine::plan::{sha256_hex, Group, Plan};
use crate::LabError;
use std::path::Path;

/// The lerman study.
pub struct Lerman;

impl Study for Lerman {
    const NAME: &'static str = "lerman";
    type Options = Options;
    type Analysis = analyse::Report;

    fn plan(o: &Options) -> Result<Plan, LabError> {
        plan(o)
    }

    /// Its own runner (see [`run`]); it neither resumes nor runs shards.
    fn execute(plan: &Plan, o: &Options, opts: &exec::Options) -> Result<exec::Outcome, LabError> {
        if opts.shard.is_some() || opts.resume {
            return Err(LabError::new(
                "the lerman experiment runs whole, in seconds: it takes neither --shard nor --resume",
            ));
        }
        let elapsed_s = run::execute(plan, o, &opts.out, opts.threads)?;
        Ok(exec::Outcome {
            in_shard: plan.runs.len(),
            already_done: 0,
            ran: plan.runs.len(),
            repaired: Vec::new(),
            elapsed_s,
        })
    }

    fn analyse(dir: &Path) -> Result<analyse::Report, LabError> {
        analyse::report(dir)
    }

    fn render(dir: &Path, rep: &analyse::Report) -> Result<Rendered, LabError> {
        let (markdown, claims) = render::report(dir, rep)?;
        Ok(Rendered {
            markdown,
            terminal: claims
                .iter()
                .map(|c| format!("{}: {}: {} ({})\n", c.world, c.claim, c.verdict, c.evidence))
                .collect(),
        })
    }
}

impl Experiment for Lerman {
    fn options(s: &Settings) -> Result<Options, LabError> {
        let mut o = if s.quick {
            Options::quick()
        } else {
            Options::full()
        };
        if let Some(r) = s.reps {
            o.reps = r;
        }
        Ok(o)
    }
}

/// The world a cell runs in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum World {
    /// `pickup = "consume"`: no trip home, pucks respawn at random (the
    /// model's well-mixed world).
    WellMixed,
    /// Pucks carried to their kind's home (forage's usual mission).
    Homes,
}

impl World {
    pub fn name(self) -> &'static str {
        match self {
            World::WellMixed => "well-mixed",
            World::Homes => "homes",
        }
    }

    pub fn from_name(s: &str) -> Option<World> {
        [World::WellMixed, World::Homes]
            .into_iter()
            .find(|w| w.name() == s)
    }
}

/// Options of `forage experiment lerman` (every choice the paper leaves
/// open is a field here).
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// The worlds to run (each a cell of every h).
    pub worlds: Vec<World>,
    /// History lengths h to compare.
    pub histories: Vec<u64>,
    /// Replicates per h (the same layouts for every h).
    pub reps: u64,
    pub robots: u64,
    /// Pucks in play (kept constant: a delivered puck respawns).
    pub pucks: u64,
    /// Fraction of red pucks before and after the step.
    pub red_before: f64,
    pub red_after: f64,
    pub t_step: f64,
    pub t_end: f64,
    /// Sampling interval of the time series, s.
    pub sample_s: f64,
    /// Claim 1's equivalence margin: "agrees" means the mean of n - n* in
    /// the steady windows is within +-margin.
    pub margin: f64,
}

impl Options {
    pub fn full() -> Options {
        Options {
            worlds: vec![World::WellMixed, World::Homes],
            histories: vec![2, 5, 10, 20, 40],
            reps: 20,
            robots: 20,
            pucks: 60,
            red_before: 0.3,
            red_after: 0.8,
            t_step: 400.0,
            t_end: 800.0,
            sample_s: 1.0,
            margin: 0.1,
        }
    }

    /// A tiny configuration for tests.
    pub fn quick() -> Options {
        Options {
            worlds: vec![World::WellMixed, World::Homes],
            histories: vec![2, 20],
            reps: 3,
            robots: 8,
            pucks: 30,
            red_before: 0.3,
            red_after: 0.8,
            t_step: 60.0,
            t_end: 120.0,
            sample_s: 1.0,
            margin: 0.1,
        }
    }

    /// Red pucks at the start (largest remainder of pucks x red_before).
    pub fn red_pucks(&self) -> u64 {
        (self.pucks as f64 * self.red_before).round() as u64
    }
}

/// The mission: E4's world (31 x 30 m) with two kinds, one home each, a
/// homogeneous team running `lerman`, continuous foraging and the step
/// change as a `kind_fractions` event; in the well-mixed world a grasped
/// puck is consumed at once (the homes are there, unvisited).
pub fn scenario_text(o: &Options, world: World) -> String {
    let red = o.red_pucks();
    let pickup = match world {
        World::WellMixed => "consume",
        World::Homes => "carry",
    };
    format!(
        r#"name = "lerman"
description = "Lerman et al. 2006: two kinds, the lerman strategy, continuous foraging ({world} world), the mix of kinds changes at {t_step} s"
seed = 1
dt = 0.1
max_time = {t_end:?}
mission = "continuous"
pickup = "{pickup}"

[arena]
width = 31.0
height = 30.0
start = [15.5, 15.0]

[[kinds]]
name = "red"

[[kinds]]
name = "green"

[[homes]]
name = "home-red"
position = [2.5, 27.0]
radius = 1.5
accepts = "red"

[[homes]]
name = "home-green"
position = [28.5, 27.0]
radius = 1.5
accepts = "green"

[[pucks]]
kind = "red"
count = {red}

[[pucks]]
kind = "green"
count = {green}

[robots]
count = {robots}
team = "homogeneous"
fsa = "table-4.5"

[allocation]
strategy = "lerman"

[[events]]
at = {t_step:?}
kind_fractions = {{ red = {after:?}, green = {after_green:?} }}
"#,
        t_step = o.t_step,
        t_end = o.t_end,
        green = o.pucks - red,
        robots = o.robots,
        after = o.red_after,
        after_green = 1.0 - o.red_after,
        world = world.name(),
    )
}

/// The plan: one group per h, `reps` replicates each on common seeds.
pub fn plan(o: &Options) -> Result<Plan, LabError> {
    if o.reps == 0 || o.histories.is_empty() {
        return Err(LabError::new(
            "--reps must be at least 1 and at least one history length given",
        ));
    }
    if !(o.t_step > 0.0 && o.t_step < o.t_end) {
        return Err(LabError::new("the step change must come before the end"));
    }
    if o.histories.contains(&0) {
        return Err(LabError::new("history lengths must be at least 1"));
    }
    if o.worlds.is_empty() {
        return Err(LabError::new("at least one world must be given"));
    }
    let origin = "lerman.toml";
    let mut groups = Vec::new();
    for &world in &o.worlds {
        let text = scenario_text(o, world);
        for &h in &o.histories {
            let params = vec![(
                "allocation.lerman.history".to_string(),
                toml::Value::Integer(h as i64),
            )];
            let (_, t) = forage_scenario::parse_with_overrides(&text, origin, &params)?;
            groups.push(Group {
                scenario: "lerman".into(),
                labels: vec![("world".into(), world.name().into()), ("h".into(), h.to_string())],
                params,
                sha256: sha256_hex(t.as_bytes()),
                text: t,
                origin: origin.into(),
            });
        }
    }
    let reps: Vec<u64> = (1..=o.reps).collect();
    Ok(Plan {
        kind: Lerman::NAME.to_string(),
        name: "lerman".into(),
        description: "Lerman et al. 2006: kind fractions track puck fractions; history length h".into(),
        source: format!(
            "forage experiment lerman: worlds {:?}, h in {:?}, {} replicates, {} robots, {} pucks, red {} -> {} at {} s, until {} s",
            o.worlds.iter().map(|w| w.name()).collect::<Vec<_>>(),
            o.histories,
            o.reps,
            o.robots,
            o.pucks,
            o.red_before,
            o.red_after,
            o.t_step,
            o.t_end
        ),
        label_columns: vec!["world".into(), "h".into()],
        param_columns: vec!["allocation.lerman.history".into()],
        groups,
        runs: Vec::new(),
        analysis_plan: None,
    }
    .expand_paired(&reps))
}
