//! The dissertation's chapter 4 (E1-E5, DESIGN.md section 6) as a plan, and
//! the report that sets our statistics beside its single runs.

use crate::plan::{sha256_hex, Group, Kind, Plan};
use crate::plot::{self, BarSeries, Curve};
use crate::results::{self, write_atomic, Manifest, Table};
use crate::stats::{self, Summary};
use crate::LabError;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// Options of `forage experiment thesis`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Options {
    /// Seeds per configuration.
    pub reps: u64,
    /// A shrunken configuration for tests: `max_time = 300` s everywhere and
    /// E5 team sizes 1, 3 and 6 only.
    pub quick: bool,
}

impl Default for Options {
    fn default() -> Options {
        Options {
            reps: 30,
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
    for p in &PUBLISHED {
        let e = p.id.to_lowercase();
        for team in ["homogeneous", "heterogeneous"] {
            groups.push(group(
                &format!("{e}-{team}"),
                &[("experiment", p.id), ("team", team)],
                Vec::new(),
                &set,
            )?);
        }
    }
    let mut e5_set = set.clone();
    if !opts.quick {
        e5_set.push(("max_time".into(), toml::Value::Float(E5_MAX_TIME)));
    }
    for n in e5_sizes(opts.quick) {
        groups.push(group(
            "e5-team-6",
            &[("experiment", "E5"), ("team", "homogeneous")],
            vec![("robots.count".into(), toml::Value::Integer(n as i64))],
            &e5_set,
        )?);
    }
    let reps: Vec<u64> = (1..=opts.reps).collect();
    let plan = Plan {
        kind: Kind::Thesis,
        name: "thesis".into(),
        description: "the dissertation's chapter 4: E1-E5 (DESIGN.md section 6)".into(),
        source: format!(
            "forage experiment thesis --reps {}{}",
            opts.reps,
            if opts.quick { " --quick" } else { "" }
        ),
        label_columns: vec!["experiment".into(), "team".into()],
        param_columns: vec!["robots.count".into()],
        groups,
        runs: Vec::new(),
    };
    Ok(plan.expand(&reps))
}

// ---------------------------------------------------------------------------
// Analysis

/// Runs and robots of one results folder, indexed for the report.
pub struct Data {
    pub runs: Table,
    pub robots: Table,
    /// key -> per-robot foraging times by robot id.
    pub robot_times: BTreeMap<String, Vec<(u64, f64)>>,
}

impl Data {
    pub fn read(dir: &Path) -> Result<Data, LabError> {
        let runs = results::read_table(&dir.join(results::RUNS))?
            .ok_or_else(|| LabError::new(format!("{}: no runs.csv", dir.display())))?;
        let robots = results::read_table(&dir.join(results::ROBOTS))?.unwrap_or_default();
        let mut robot_times: BTreeMap<String, Vec<(u64, f64)>> = BTreeMap::new();
        if let (Some(k), Some(id), Some(t)) = (
            robots.col("key"),
            robots.col("robot"),
            robots.col("foraging_time_s"),
        ) {
            for r in &robots.rows {
                if let (Ok(i), Ok(x)) = (r[id].parse(), r[t].parse()) {
                    robot_times.entry(r[k].clone()).or_default().push((i, x));
                }
            }
        }
        Ok(Data {
            runs,
            robots,
            robot_times,
        })
    }

    /// Rows whose columns equal the given values.
    pub fn select(&self, filter: &[(&str, &str)]) -> Vec<&Vec<String>> {
        let cols: Vec<Option<usize>> = filter.iter().map(|(c, _)| self.runs.col(c)).collect();
        self.runs
            .rows
            .iter()
            .filter(|r| {
                filter
                    .iter()
                    .zip(&cols)
                    .all(|((_, v), c)| c.is_some_and(|c| r[c] == *v))
            })
            .collect()
    }

    /// A numeric column of some rows.
    pub fn values(&self, rows: &[&Vec<String>], col: &str) -> Vec<f64> {
        match self.runs.col(col) {
            Some(c) => rows.iter().filter_map(|r| r[c].parse().ok()).collect(),
            None => Vec::new(),
        }
    }

    /// Per-robot foraging times (robot id `i`) over some rows.
    pub fn robot_values(&self, rows: &[&Vec<String>], i: u64) -> Vec<f64> {
        let Some(k) = self.runs.col("key") else {
            return Vec::new();
        };
        rows.iter()
            .filter_map(|r| self.robot_times.get(&r[k]))
            .filter_map(|ts| ts.iter().find(|(id, _)| *id == i).map(|(_, t)| *t))
            .collect()
    }
}

/// What our runs say about one of the dissertation's conclusions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    Supported,
    Contradicted,
    Inconclusive,
}

impl Verdict {
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Supported => "**supported**",
            Verdict::Contradicted => "**contradicted**",
            Verdict::Inconclusive => "**not resolved**",
        }
    }
}

/// The outcome of testing one comparison.
pub struct Comparison {
    pub verdict: Verdict,
    pub welch: stats::Welch,
    pub boot: (f64, f64),
}

/// Tests "a is faster than b" (smaller mean) at the 5% level.
pub fn compare(a: &[f64], b: &[f64], seed: u64) -> Comparison {
    let w = stats::welch(a, b);
    let boot = stats::bootstrap_diff_ci(a, b, 10_000, 0.95, seed);
    let verdict = if w.p.is_nan() || w.p >= 0.05 {
        Verdict::Inconclusive
    } else if w.diff < 0.0 {
        Verdict::Supported
    } else {
        Verdict::Contradicted
    };
    Comparison {
        verdict,
        welch: w,
        boot,
    }
}

fn f1(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.1}")
    } else {
        "—".into()
    }
}

fn ci(s: &Summary) -> String {
    if s.ci_lo.is_finite() {
        format!("[{:.1}, {:.1}]", s.ci_lo, s.ci_hi)
    } else {
        "—".into()
    }
}

fn pfmt(p: f64) -> String {
    if !p.is_finite() {
        "—".into()
    } else if p < 1e-4 {
        format!("{p:.1e}")
    } else {
        format!("{p:.4}")
    }
}

fn describe(c: &Comparison, what: &str) -> String {
    format!(
        "{what}: difference {} s (Welch 95% CI {}), t = {:.2}, df = {:.1}, p = {}; bootstrap 95% CI of the difference [{:.1}, {:.1}] s",
        f1(c.welch.diff),
        if c.welch.ci_lo.is_finite() { format!("[{:.1}, {:.1}]", c.welch.ci_lo, c.welch.ci_hi) } else { "—".into() },
        c.welch.t,
        c.welch.df,
        pfmt(c.welch.p),
        c.boot.0,
        c.boot.1
    )
}

/// One line per conclusion, for the summary and the CLI.
pub struct Finding {
    pub claim: String,
    pub verdict: Verdict,
    pub evidence: String,
}

/// Writes `report.md` and the plots into `dir` from its CSVs. Returns the
/// findings (one per dissertation conclusion).
pub fn write_report(dir: &Path) -> Result<Vec<Finding>, LabError> {
    let data = Data::read(dir)?;
    let manifest = Manifest::read(dir).ok();
    let mut md = String::new();
    let mut findings = Vec::new();
    let n_runs = data.runs.rows.len();
    let _ = writeln!(md, "# forage: the dissertation's chapter 4, with statistics\n");
    if let Some(m) = &manifest {
        let _ = writeln!(
            md,
            "Produced by `{}` (forage {}), {} runs in {:.0} s of wall-clock time on {} thread(s); plan {}.\n",
            m.source,
            m.version,
            n_runs,
            m.elapsed_s,
            m.threads,
            &m.plan_sha256[..12.min(m.plan_sha256.len())]
        );
    }
    let _ = writeln!(
        md,
        "Each configuration was run with many seeds (each run's seed is derived from its key; see `runs.csv`). \
Tables give the mean, the sample standard deviation (SD) and the t-based 95% confidence interval of the mean beside \
the dissertation's single run. Comparisons use Welch's two-sample t-test (two-sided, 5% level) and a percentile bootstrap \
(10 000 resamples) of the difference of means.\n"
    );
    let _ = writeln!(
        md,
        "**About the seconds.** The dissertation's times come from MissionLab 7.0, whose clock and robot speeds it does not \
state; ours are simulated seconds at the scenarios' speeds (1 m/s, dt = 0.1 s, DESIGN.md 2a) and include every puck being \
delivered. Absolute seconds are therefore not expected to match, and do not: what we test are the orderings \
(which team is faster) and the position of the optimum team size.\n"
    );
    let _ = writeln!(md, "Measures: *Robot i* is robot i's foraging time (until it stops); *Total* is their sum, the dissertation's \"Total\"; *Completion* is the time of the last delivery.\n");

    let mut summary_lines = Vec::new();
    for (ei, p) in PUBLISHED.iter().enumerate() {
        let hom_rows = data.select(&[("experiment", p.id), ("team", "homogeneous")]);
        let het_rows = data.select(&[("experiment", p.id), ("team", "heterogeneous")]);
        if hom_rows.is_empty() && het_rows.is_empty() {
            continue;
        }
        let _ = writeln!(
            md,
            "## {} (Table {}, Figure {}): {}\n",
            p.id, p.table, p.figure, p.what
        );
        let _ = writeln!(
            md,
            "| Team | Measure | Dissertation (s) | Mean (s) | SD | 95% CI | n |"
        );
        let _ = writeln!(md, "|---|---|---:|---:|---:|---:|---:|");
        let mut series = Vec::new();
        let nrob = p.hom.len();
        let mut cats: Vec<String> = (1..=nrob).map(|i| format!("Robot {i}")).collect();
        cats.push("Total".into());
        for (team, rows, publ, ptotal) in [
            ("Homogeneous", &hom_rows, p.hom, p.hom_total),
            ("Heterogeneous", &het_rows, p.het, p.het_total),
        ] {
            let mut bars = Vec::new();
            for (i, pv) in publ.iter().enumerate() {
                let s = stats::summary(&data.robot_values(rows, i as u64), 0.95);
                let _ = writeln!(
                    md,
                    "| {team} | Robot {} | {pv:.2} | {} | {} | {} | {} |",
                    i + 1,
                    f1(s.mean),
                    f1(s.sd),
                    ci(&s),
                    s.n
                );
                bars.push(s);
            }
            let s = stats::summary(&data.values(rows, "total_foraging_time_s"), 0.95);
            let _ = writeln!(
                md,
                "| {team} | **Total** | **{ptotal:.2}** | **{}** | {} | {} | {} |",
                f1(s.mean),
                f1(s.sd),
                ci(&s),
                s.n
            );
            bars.push(s);
            let c = stats::summary(&data.values(rows, "completion_time_s"), 0.95);
            let _ = writeln!(
                md,
                "| {team} | Completion | — | {} | {} | {} | {} |",
                f1(c.mean),
                f1(c.sd),
                ci(&c),
                c.n
            );
            series.push(BarSeries {
                name: team.to_string(),
                values: bars,
            });
        }
        let unfinished = hom_rows
            .iter()
            .chain(het_rows.iter())
            .filter(|r| {
                data.runs
                    .col("end_reason")
                    .is_some_and(|c| r[c] != "all_delivered")
            })
            .count();
        let _ = writeln!(md);
        if unfinished > 0 {
            let _ = writeln!(
                md,
                "{unfinished} of these runs did not deliver every puck (see `end_reason` in runs.csv).\n"
            );
        }
        let (a, b, claim) = if p.hom_faster {
            (
                &hom_rows,
                &het_rows,
                format!("{}: the homogeneous team is faster with one home", p.id),
            )
        } else {
            (
                &het_rows,
                &hom_rows,
                format!(
                    "{}: the heterogeneous team is faster with one home per colour",
                    p.id
                ),
            )
        };
        let total = compare(
            &data.values(a, "total_foraging_time_s"),
            &data.values(b, "total_foraging_time_s"),
            100 + ei as u64,
        );
        let comp = compare(
            &data.values(a, "completion_time_s"),
            &data.values(b, "completion_time_s"),
            200 + ei as u64,
        );
        let order = if p.hom_faster {
            "homogeneous − heterogeneous"
        } else {
            "heterogeneous − homogeneous"
        };
        let _ = writeln!(
            md,
            "**Dissertation:** {} (Total {:.1} s vs {:.1} s).\n",
            claim.split_once(": ").map_or(claim.as_str(), |x| x.1),
            if p.hom_faster { p.hom_total } else { p.het_total },
            if p.hom_faster { p.het_total } else { p.hom_total }
        );
        let _ = writeln!(
            md,
            "**Our runs, Total** ({order}): {} → {}.\n",
            describe(&total, "Total"),
            total.verdict.word()
        );
        let _ = writeln!(
            md,
            "**Our runs, completion time** ({order}): {} → {}.\n",
            describe(&comp, "Completion"),
            comp.verdict.word()
        );
        let stem = dir.join(format!("{}-bars", p.id.to_lowercase()));
        plot::bar_chart(
            &stem,
            &format!(
                "{}: foraging time, homogeneous vs heterogeneous (mean, 95% CI)",
                p.id
            ),
            &cats,
            &series,
            "foraging time (simulated s)",
        )?;
        let _ = writeln!(md, "![{} bars]({}-bars.svg)\n", p.id, p.id.to_lowercase());
        summary_lines.push(format!(
            "| {} | {} | {} (p = {}) | {} (p = {}) |",
            p.id,
            claim.split_once(": ").map_or(claim.as_str(), |x| x.1),
            total.verdict.word(),
            pfmt(total.welch.p),
            comp.verdict.word(),
            pfmt(comp.welch.p)
        ));
        findings.push(Finding {
            claim: claim.clone(),
            verdict: total.verdict,
            evidence: format!(
                "Total {order} {} s, Welch p = {}; completion {} s, p = {} ({})",
                f1(total.welch.diff),
                pfmt(total.welch.p),
                f1(comp.welch.diff),
                pfmt(comp.welch.p),
                match comp.verdict {
                    Verdict::Supported => "supported",
                    Verdict::Contradicted => "contradicted",
                    Verdict::Inconclusive => "not resolved",
                }
            ),
        });
    }

    // E5
    let e5 = data.select(&[("experiment", "E5")]);
    if !e5.is_empty() {
        let mut by_size: BTreeMap<u64, Vec<&Vec<String>>> = BTreeMap::new();
        if let Some(c) = data.runs.col("robots.count") {
            for r in &e5 {
                if let Ok(n) = r[c].parse::<u64>() {
                    by_size.entry(n).or_default().push(r);
                }
            }
        }
        let sizes: Vec<u64> = by_size.keys().copied().collect();
        let comp: Vec<Vec<f64>> = by_size
            .values()
            .map(|rows| data.values(rows, "completion_time_s"))
            .collect();
        let total: Vec<Vec<f64>> = by_size
            .values()
            .map(|rows| data.values(rows, "total_foraging_time_s"))
            .collect();
        let interf: Vec<Vec<f64>> = by_size
            .values()
            .map(|rows| data.values(rows, "interference_s"))
            .collect();
        let cs: Vec<Summary> = comp.iter().map(|v| stats::summary(v, 0.95)).collect();
        let ts: Vec<Summary> = total.iter().map(|v| stats::summary(v, 0.95)).collect();
        let is: Vec<Summary> = interf.iter().map(|v| stats::summary(v, 0.95)).collect();
        let mut e5_total: Option<(Verdict, u64, f64, f64)> = None;
        let _ = writeln!(
            md,
            "## E5 (Table 4.10, Figure 4.18): team size, homogeneous, 54 pucks, one home per colour\n"
        );
        let _ = writeln!(
            md,
            "The dissertation ran team sizes 3-8; we run {}-{} so that an optimum, if any, is visible on both sides (time limit {} s so that even one robot finishes).\n",
            sizes.first().copied().unwrap_or(0),
            sizes.last().copied().unwrap_or(0),
            E5_MAX_TIME
        );
        let _ = writeln!(md, "| Robots | Dissertation (s) | Completion mean (s) | SD | 95% CI | Total mean (s) | Interference mean (s) | 95% CI | n |");
        let _ = writeln!(md, "|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
        for (i, n) in sizes.iter().enumerate() {
            let publ = PUBLISHED_E5
                .iter()
                .find(|(s, _)| s == n)
                .map_or("—".to_string(), |(_, t)| format!("{t:.2}"));
            let _ = writeln!(
                md,
                "| {n} | {publ} | {} | {} | {} | {} | {} | {} | {} |",
                f1(cs[i].mean),
                f1(cs[i].sd),
                ci(&cs[i]),
                f1(ts[i].mean),
                f1(is[i].mean),
                ci(&is[i]),
                cs[i].n
            );
        }
        let _ = writeln!(md);
        let argmin = |v: &[Summary], range: &[usize]| -> Option<usize> {
            range
                .iter()
                .copied()
                .filter(|&i| v[i].mean.is_finite())
                .min_by(|&a, &b| v[a].mean.total_cmp(&v[b].mean))
        };
        let all_idx: Vec<usize> = (0..sizes.len()).collect();
        if let Some(best) = argmin(&cs, &all_idx) {
            let counts = stats::bootstrap_argmin(&comp, 2000, 55);
            let total_count: usize = counts.iter().sum();
            let mut ranked: Vec<(usize, usize)> = counts
                .iter()
                .copied()
                .enumerate()
                .filter(|(_, c)| *c > 0)
                .collect();
            ranked.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
            let mut set = Vec::new();
            let mut acc = 0;
            for (i, c) in &ranked {
                if total_count > 0 && acc * 100 >= total_count * 95 {
                    break;
                }
                acc += c;
                set.push(sizes[*i]);
            }
            set.sort();
            let first = 0;
            let last = sizes.len() - 1;
            let interior = best != first && best != last;
            let lo = compare(&comp[best], &comp[first], 301);
            let hi = compare(&comp[best], &comp[last], 302);
            let verdict = if sizes.len() < 3 {
                Verdict::Inconclusive
            } else if interior && lo.verdict == Verdict::Supported && hi.verdict == Verdict::Supported {
                Verdict::Supported
            } else if !interior {
                Verdict::Contradicted
            } else {
                Verdict::Inconclusive
            };
            let in_range: Vec<usize> = all_idx
                .iter()
                .copied()
                .filter(|&i| (3..=8).contains(&sizes[i]))
                .collect();
            let best38 = argmin(&cs, &in_range).map(|i| sizes[i]);
            let share = |n: u64| {
                sizes
                    .iter()
                    .position(|&s| s == n)
                    .map_or(0.0, |i| counts[i] as f64 / total_count.max(1) as f64 * 100.0)
            };
            let _ = writeln!(md, "**Dissertation:** completion time falls from 3 to 6 robots and rises after: an interior optimum at 6, caused by interference.\n");
            let _ = writeln!(
                md,
                "**Our runs:** the mean completion time is smallest with **{} robots** ({} s); the bootstrap (2 000 resamples of every team size) puts the optimum at {} in {:.0}% of resamples, and a 95% set of optimum sizes is {{{}}}. Optimum vs {} robot(s): {} → {}. Optimum vs {} robots: {} → {}. Within the dissertation's range 3-8 our optimum is {} (its 6 wins {:.0}% of bootstrap resamples over 1-{}).\n",
                sizes[best],
                f1(cs[best].mean),
                sizes[best],
                share(sizes[best]),
                set.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(", "),
                sizes[first],
                describe(&lo, "difference"),
                lo.verdict.word(),
                sizes[last],
                describe(&hi, "difference"),
                hi.verdict.word(),
                best38.map_or("—".to_string(), |b| b.to_string()),
                share(6),
                sizes[last]
            );
            let ifirst = is[first].mean;
            let ibest = is[best].mean;
            let ilast = is[last].mean;
            let _ = writeln!(
                md,
                "**Interference** (time robots spend avoiding or blocked by each other, summed over the team) grows with team size: {} s with {} robot(s), {} s at the optimum, {} s with {} robots.\n",
                f1(ifirst),
                sizes[first],
                f1(ibest),
                f1(ilast),
                sizes[last]
            );
            let _ = writeln!(
                md,
                "Interior optimum team size (completion time) → {}.\n",
                verdict.word()
            );
            // The dissertation's Table 4.10 says "Total Time": test the sum of foraging times too.
            let tsum: Vec<Summary> = total.iter().map(|v| stats::summary(v, 0.95)).collect();
            if let Some(tb) = argmin(&tsum, &all_idx) {
                let tinterior = tb != first && tb != last;
                let tlo = compare(&total[tb], &total[first], 303);
                let thi = compare(&total[tb], &total[last], 304);
                let tverdict = if sizes.len() < 3 {
                    Verdict::Inconclusive
                } else if tinterior && tlo.verdict == Verdict::Supported && thi.verdict == Verdict::Supported
                {
                    Verdict::Supported
                } else if !tinterior {
                    Verdict::Contradicted
                } else {
                    Verdict::Inconclusive
                };
                let tcounts = stats::bootstrap_argmin(&total, 2000, 56);
                let tshare = tcounts[tb] as f64 / tcounts.iter().sum::<usize>().max(1) as f64 * 100.0;
                let _ = writeln!(
                    md,
                    "**On Total** (the sum of the robots' foraging times, if that is what Table 4.10's \"Total Time\" is): smallest with **{} robots** ({} s; {:.0}% of bootstrap resamples). Optimum vs {}: {} → {}. Optimum vs {}: {} → {}. Interior optimum on Total → {}.\n",
                    sizes[tb],
                    f1(tsum[tb].mean),
                    tshare,
                    sizes[first],
                    describe(&tlo, "difference"),
                    tlo.verdict.word(),
                    sizes[last],
                    describe(&thi, "difference"),
                    thi.verdict.word(),
                    tverdict.word()
                );
                e5_total = Some((tverdict, sizes[tb], tlo.welch.p, thi.welch.p));
            }
            let tot = e5_total.map_or("—".to_string(), |(v, b, p1, p2)| {
                format!(
                    "{} (optimum {b}; vs {}: p = {}, vs {}: p = {})",
                    v.word(),
                    sizes[first],
                    pfmt(p1),
                    sizes[last],
                    pfmt(p2)
                )
            });
            summary_lines.push(format!(
                "| E5 | an interior optimum team size (6 of 3-8) | {tot} | {} (optimum {} of {}-{}; vs {}: p = {}, vs {}: p = {}) |",
                verdict.word(),
                sizes[best],
                sizes[first],
                sizes[last],
                sizes[first],
                pfmt(lo.welch.p),
                sizes[last],
                pfmt(hi.welch.p)
            ));
            if let Some((v, b, p1, p2)) = e5_total {
                findings.push(Finding {
                    claim: "E5: an interior optimum team size, on Total (sum of foraging times)".into(),
                    verdict: v,
                    evidence: format!(
                        "optimum at {b} robots; vs {}: p = {}, vs {}: p = {}",
                        sizes[first],
                        pfmt(p1),
                        sizes[last],
                        pfmt(p2)
                    ),
                });
            }
            findings.push(Finding {
                claim: "E5: an interior optimum team size, on completion time".into(),
                verdict,
                evidence: format!(
                    "optimum at {} robots over {}-{} (bootstrap 95% set {{{}}}); vs {}: p = {}, vs {}: p = {}; within 3-8: {}",
                    sizes[best],
                    sizes[first],
                    sizes[last],
                    set.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(", "),
                    sizes[first],
                    pfmt(lo.welch.p),
                    sizes[last],
                    pfmt(hi.welch.p),
                    best38.map_or("—".to_string(), |b| b.to_string())
                ),
            });
        }
        let xs: Vec<f64> = sizes.iter().map(|&n| n as f64).collect();
        let publ: Vec<(f64, f64)> = PUBLISHED_E5.iter().map(|&(n, t)| (n as f64, t)).collect();
        plot::curve_chart(
            &dir.join("e5-team-size"),
            "E5: completion time against team size (mean, 95% CI band)",
            &[Curve {
                name: "forage, completion time".into(),
                xs: xs.clone(),
                ys: cs.clone(),
            }],
            Some(("dissertation, Table 4.10 (its own clock)", &publ)),
            "robots",
            "completion time (s)",
        )?;
        plot::curve_chart(
            &dir.join("e5-interference"),
            "E5: interference against team size (mean, 95% CI band)",
            &[Curve {
                name: "interference, team total".into(),
                xs: xs.clone(),
                ys: is.clone(),
            }],
            None,
            "robots",
            "interference (simulated s)",
        )?;
        plot::curve_chart(
            &dir.join("e5-total"),
            "E5: Total (sum of foraging times) against team size",
            &[Curve {
                name: "Total".into(),
                xs,
                ys: ts,
            }],
            None,
            "robots",
            "sum of foraging times (s)",
        )?;
        let _ = writeln!(md, "![E5 team size](e5-team-size.svg)\n\n![E5 interference](e5-interference.svg)\n\n![E5 Total](e5-total.svg)\n");
    }

    // The summary goes first.
    let mut head = String::new();
    let _ = writeln!(head, "## Summary: the dissertation's conclusions\n");
    let _ = writeln!(
        head,
        "| | Conclusion | On Total (sum of foraging times) | On completion time |"
    );
    let _ = writeln!(head, "|---|---|---|---|");
    for l in &summary_lines {
        let _ = writeln!(head, "{l}");
    }
    let _ = writeln!(
        head,
        "\n*supported*: the difference has the dissertation's sign and p < 0.05; *contradicted*: the opposite sign with p < 0.05; *not resolved*: p >= 0.05. For E5, supported needs the optimum strictly inside the range of sizes and significantly faster than both ends.\n"
    );
    let _ = writeln!(head, "Files: `runs.csv` (one row per run), `robots.csv` (one row per robot per run), `manifest.json`, plots as SVG and PNG. Regenerate this report with `forage report DIR`.\n");
    let insert_at = md.find("## ").unwrap_or(md.len());
    md.insert_str(insert_at, &head);
    write_atomic(&dir.join("report.md"), md.as_bytes())?;
    Ok(findings)
}
