//! Formatting shared by the report's sections, the method text and the
//! time-scale table.

use super::verdict::Family;
use super::{MAIN, PUBLISHED_E5};
use crate::stats::{self, Summary};
use std::fmt::Write as _;

pub fn f1(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.1}")
    } else {
        "—".into()
    }
}

pub fn ci(s: &Summary) -> String {
    if s.ci_lo.is_finite() {
        format!("[{:.1}, {:.1}]", s.ci_lo, s.ci_hi)
    } else {
        "—".into()
    }
}

pub fn pfmt(p: f64) -> String {
    if !p.is_finite() {
        "—".into()
    } else if p < 1e-4 {
        format!("{p:.1e}")
    } else {
        format!("{p:.4}")
    }
}

/// How the report was computed, and the rules and choices it ran with.
pub fn method_text() -> String {
    let mut s = String::new();
    let _ = writeln!(s, "## Method\n");
    let _ = writeln!(s, "**Paired design.** Both teams of an experiment, every factor cell and every E5 team size run on the same seeds (replicate r has one seed per experiment), hence on the same puck layouts from the same start poses: common random numbers. Comparisons are paired by seed. When every run of a comparison finished, the verdict test is Wilcoxon's signed-rank test (exact for small samples, normal approximation with tie correction otherwise); the paired t-test gives the mean difference and its 95% interval. When some runs did not finish (they hit `max_time` or stalled with pucks left), their times are censored, never counted as finished: the verdict test is then the paired sign test, in which a run that did not finish is slower than one that did and pairs where neither finished are ties, and Kaplan-Meier medians with 95% intervals are shown. Every p-value of the E1-E4 verdicts is adjusted with Holm's method across all of them.\n");
    let _ = writeln!(s, "**Rules and choices.** Where the dissertation is explicit the scenarios follow it: the local stop rule (section 3.3: after a delivery, a robot that detects no object goes to the home base and stops; Figure 4.4), specialists that take only their own colour (`switch = \"never\"`, Figures 4.3-4.5), Algorithm 3.1's task pool (`claims = \"global\"`), Tables 4.1-4.3 for the world and the teams. Where it is silent the choice is named and varied as a factor: puck layout (`uniform`: at random 5 m clear of the edge; `clustered`: each colour within {} m of its home's edge), sensing range (8 m, forage's default; 15 m, MissionLab's AuRA robots), the stop rule read globally (`global`: stop when no puck is left anywhere, resume when one appears) and claims (`none`: robots may chase the same puck). The reproduction's own cell is layout `{}`, sensing {} m, stop `{}`, claims `{}`. Home positions and speeds (1 m/s, dt = 0.1 s) are the shipped scenarios' named choices.\n", super::CLUSTER_DISTANCE, MAIN.layout.name(), MAIN.sensing, MAIN.stop.name(), MAIN.claims);
    let _ = writeln!(s, "Measures: *Robot i* is robot i's foraging time (until it stops); *Total* is their sum, the dissertation's \"Total\"; *Completion* is the time of the last delivery.\n");
    s
}

/// forage's seconds against the dissertation's, per experiment.
pub fn time_scale(f: &Family) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "## Time scale\n");
    let _ = writeln!(s, "MissionLab moves each robot velocity × 1 s per cycle and runs about ten cycles per wall-clock second, so the dissertation's seconds should be roughly a tenth of simulated seconds. The ratio below is forage's mean (reproduction's cell) over the dissertation's single run; it is reported, not used to rescale anything. *Near 10* means within a factor 1.5 of 10 (6.7-15).\n");
    let _ = writeln!(
        s,
        "| Experiment | Measure | forage (s) | dissertation (s) | ratio | near 10? |"
    );
    let _ = writeln!(s, "|---|---|---:|---:|---:|---|");
    let near = |r: f64| {
        if (10.0 / 1.5..=15.0).contains(&r) {
            "yes"
        } else {
            "no"
        }
    };
    for e in &f.teams {
        let Some(mi) = e.main_index() else { continue };
        let c = &e.cells[mi];
        for (team, ours, theirs) in [
            ("homogeneous", c.mean_total.0, e.p.hom_total),
            ("heterogeneous", c.mean_total.1, e.p.het_total),
        ] {
            let r = ours / theirs;
            let _ = writeln!(
                s,
                "| {} | Total, {team} | {} | {theirs:.1} | {:.1} | {} |",
                e.p.id,
                f1(ours),
                r,
                near(r)
            );
        }
    }
    if let Some(e5) = &f.e5 {
        let mut rs = Vec::new();
        for (n, t) in PUBLISHED_E5 {
            if let Some(i) = e5.sizes.iter().position(|&s| s == n) {
                let times: Vec<f64> = e5.completion[i].iter().map(|o| o.1.time).collect();
                rs.push(stats::mean(&times) / t);
            }
        }
        if !rs.is_empty() {
            let r = stats::mean(&rs);
            let _ = writeln!(
                s,
                "| E5 | completion, sizes 3-8 (mean of per-size ratios) | — | — | {r:.1} | {} |",
                near(r)
            );
        }
    }
    let _ = writeln!(s);
    s
}
