//! E5: team size (Table 4.10): completion time and Total with intervals,
//! the optimum's position by bootstrap, and the fitted team-performance
//! curve G(N) = aN / (1 + b(N-1) + c(N-1)^2) with its optimum N_opt.

use super::data::Data;
use super::table::{ci, f1};
use super::verdict::{Finding, Verdict};
use super::{E5_MAX_TIME, MAIN, PUBLISHED_E5};
use crate::plot::{self, Curve};
use crate::stats::{self, Obs, Resample, Summary};
use crate::LabError;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// E5's analysis.
pub struct E5 {
    pub sizes: Vec<u64>,
    pub completion: Vec<Vec<(u64, Obs)>>,
    pub total: Vec<Vec<f64>>,
    pub interference: Vec<Vec<f64>>,
    pub proximity: Vec<Vec<f64>>,
    /// Team throughput per run: pucks delivered / completion time (1/s).
    pub throughput: Vec<Vec<f64>>,
    pub argmin: Option<stats::ArgminCi>,
    pub argmin_total: Option<stats::ArgminCi>,
    pub fit: Option<stats::GnFitCi>,
    pub verdict: Verdict,
}

/// Bootstrap resamples for the argmin and N_opt intervals.
const RESAMPLES: usize = 1000;

pub fn analyse(data: &Data, max_rep: Option<u64>) -> Option<E5> {
    let mut f = vec![("experiment", "E5")];
    let ml = MAIN.labels();
    f.extend(ml.iter().map(|(k, v)| (*k, v.as_str())));
    let rows = data.select(&f, max_rep);
    if rows.is_empty() {
        return None;
    }
    let mut by: BTreeMap<u64, Vec<&Vec<String>>> = BTreeMap::new();
    let c = data.runs.col("robots.count")?;
    for r in rows {
        if let Ok(n) = r[c].parse::<u64>() {
            by.entry(n).or_default().push(r);
        }
    }
    let sizes: Vec<u64> = by.keys().copied().collect();
    let completion: Vec<Vec<(u64, Obs)>> = by.values().map(|r| data.obs(r, "completion_time_s")).collect();
    let total: Vec<Vec<f64>> = by
        .values()
        .map(|r| data.values(r, "total_foraging_time_s"))
        .collect();
    let interference = by.values().map(|r| data.values(r, "interference_s")).collect();
    let proximity = by.values().map(|r| data.values(r, "proximity_s")).collect();
    let throughput: Vec<Vec<f64>> = by
        .values()
        .map(|r| {
            data.values(r, "delivered")
                .iter()
                .zip(data.values(r, "completion_time_s"))
                .map(|(d, t)| d / t)
                .collect()
        })
        .collect();
    // Same seeds at every size: resample replicates jointly when every
    // size has the same replicates.
    let reps: Vec<Vec<u64>> = completion
        .iter()
        .map(|v| v.iter().map(|o| o.0).collect())
        .collect();
    let how = if reps.windows(2).all(|w| w[0] == w[1]) {
        Resample::Paired
    } else {
        Resample::Independent
    };
    // Unfinished runs enter at their end time, a lower bound (the report
    // counts them).
    let times: Vec<Vec<f64>> = completion
        .iter()
        .map(|v| v.iter().map(|o| o.1.time).collect())
        .collect();
    let argmin = stats::bootstrap_argmin_ci(&times, how, RESAMPLES, 0.95, 55);
    let argmin_total = stats::bootstrap_argmin_ci(&total, how, RESAMPLES, 0.95, 56);
    let groups: Vec<(f64, Vec<f64>)> = sizes
        .iter()
        .map(|&n| n as f64)
        .zip(throughput.iter().cloned())
        .collect();
    let fit = stats::bootstrap_gn(&groups, how, RESAMPLES, 0.95, 57);
    let (lo, hi) = (
        sizes.first().copied().unwrap_or(0) as f64,
        sizes.last().copied().unwrap_or(0) as f64,
    );
    let verdict = match &fit {
        Some(f) if sizes.len() >= 3 && f.n_opt_lo > lo && f.n_opt_hi < hi => Verdict::Supported,
        Some(f) if sizes.len() >= 3 && f.n_opt_lo >= hi => Verdict::Contradicted,
        _ => Verdict::Inconclusive,
    };
    Some(E5 {
        sizes,
        completion,
        total,
        interference,
        proximity,
        throughput,
        argmin,
        argmin_total,
        fit,
        verdict,
    })
}

impl E5 {
    fn interval(&self, a: &Option<stats::ArgminCi>) -> String {
        a.as_ref().map_or("—".into(), |a| {
            format!(
                "{} robots (95% interval {}-{})",
                self.sizes[a.best], self.sizes[a.lo], self.sizes[a.hi]
            )
        })
    }

    pub fn verdict_text(&self) -> String {
        match &self.fit {
            Some(f) => format!(
                "{} (N_opt {:.1}, 95% CI [{:.1}, {}])",
                self.verdict.word(),
                f.fit.n_opt,
                f.n_opt_lo,
                if f.n_opt_hi.is_finite() {
                    format!("{:.1}", f.n_opt_hi)
                } else {
                    "∞".into()
                }
            ),
            None => format!("{} (no fit)", self.verdict.word()),
        }
    }

    pub fn verdict_text_total(&self) -> String {
        format!("smallest at {}", self.interval(&self.argmin_total))
    }
}

pub fn section(dir: &Path, _data: &Data, e: &E5) -> Result<String, LabError> {
    let mut md = String::new();
    let sz = &e.sizes;
    let _ = writeln!(
        md,
        "## E5 (Table 4.10, Figure 4.18): team size, homogeneous, 54 pucks, one home per colour\n"
    );
    let _ = writeln!(
        md,
        "The dissertation ran team sizes 3-8; we run {}-{} in the reproduction's cell, every size on the same seeds (time limit {} s so that even one robot can finish).\n",
        sz.first().copied().unwrap_or(0),
        sz.last().copied().unwrap_or(0),
        E5_MAX_TIME
    );
    let _ = writeln!(md, "| Robots | Dissertation (s) | Completion mean (s) | 95% CI | KM median (s) | Total mean (s) | 95% CI | Interference (s) | Proximity (s) | Throughput (pucks/min) | unfinished | n |");
    let _ = writeln!(
        md,
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    let mut cs = Vec::new();
    let mut ts = Vec::new();
    let mut is = Vec::new();
    for (i, n) in sz.iter().enumerate() {
        let publ = PUBLISHED_E5
            .iter()
            .find(|(s, _)| s == n)
            .map_or("—".to_string(), |(_, t)| format!("{t:.2}"));
        let obs: Vec<Obs> = e.completion[i].iter().map(|o| o.1).collect();
        let times: Vec<f64> = obs.iter().map(|o| o.time).collect();
        let c = stats::summary(&times, 0.95);
        let km = stats::kaplan_meier(&obs);
        let t = stats::summary(&e.total[i], 0.95);
        let it = stats::summary(&e.interference[i], 0.95);
        let unfinished = obs.iter().filter(|o| !o.finished).count();
        let _ = writeln!(
            md,
            "| {n} | {publ} | {} | {} | {} | {} | {} | {} | {} | {:.2} | {unfinished} | {} |",
            f1(c.mean),
            ci(&c),
            f1(km.median()),
            f1(t.mean),
            ci(&t),
            f1(it.mean),
            f1(stats::mean(&e.proximity[i])),
            60.0 * stats::mean(&e.throughput[i]),
            c.n
        );
        cs.push(c);
        ts.push(t);
        is.push(it);
    }
    let _ = writeln!(md);
    let _ = writeln!(md, "**Dissertation:** completion time falls from 3 to 6 robots and rises after: an interior optimum at 6, caused by interference.\n");
    let _ = writeln!(
        md,
        "**Where is the optimum?** Completion time is smallest at {}; Total (the sum of foraging times) at {} (bootstrap over seeds, {RESAMPLES} resamples, resampling the shared seeds jointly across sizes).\n",
        e.interval(&e.argmin),
        e.interval(&e.argmin_total)
    );
    if let Some(f) = &e.fit {
        let _ = writeln!(
            md,
            "**Fitted curve.** Team throughput G(N) (pucks per second) fitted by least squares to G(N) = aN / (1 + b(N−1) + c(N−1)²): a = {:.4}, b = {:.3}, c = {:.4}; the optimum N_opt = sqrt(1 + (1 − b)/c) = {:.2}, bootstrap 95% CI [{:.2}, {}] ({} resamples refitted). An *interior optimum* needs that interval strictly inside {}-{} → {}.\n",
            f.fit.a,
            f.fit.b,
            f.fit.c,
            f.fit.n_opt,
            f.n_opt_lo,
            if f.n_opt_hi.is_finite() { format!("{:.2}", f.n_opt_hi) } else { "∞".into() },
            f.resamples,
            sz.first().copied().unwrap_or(0),
            sz.last().copied().unwrap_or(0),
            e.verdict.word()
        );
    } else {
        let _ = writeln!(
            md,
            "**Fitted curve:** too few team sizes to fit G(N) → {}.\n",
            e.verdict.word()
        );
    }
    let _ = writeln!(
        md,
        "**Interference** (robot-seconds lost to other robots: the shortfall of each step against the step a robot would have made alone) and *proximity* (robot-seconds with another robot within avoidance range, the old measure) are team totals.\n"
    );
    let xs: Vec<f64> = sz.iter().map(|&n| n as f64).collect();
    let publ: Vec<(f64, f64)> = PUBLISHED_E5.iter().map(|&(n, t)| (n as f64, t)).collect();
    plot::curve_chart(
        &dir.join("e5-team-size"),
        "E5: completion time against team size (mean, 95% CI band)",
        &[Curve {
            name: "forage, completion time".into(),
            xs: xs.clone(),
            ys: cs,
        }],
        Some(("dissertation, Table 4.10 (its own clock)", &publ)),
        "robots",
        "completion time (s)",
    )?;
    plot::curve_chart(
        &dir.join("e5-interference"),
        "E5: interference (time lost) against team size (mean, 95% CI band)",
        &[Curve {
            name: "interference, team total".into(),
            xs: xs.clone(),
            ys: is,
        }],
        None,
        "robots",
        "interference (simulated s)",
    )?;
    let ts: Vec<Summary> = ts;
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
    Ok(md)
}

pub fn finding(e: &E5) -> Finding {
    Finding {
        claim: "E5: an interior optimum team size".into(),
        verdict: e.verdict,
        evidence: format!(
            "fitted G(N): {}; completion smallest at {}",
            e.verdict_text().replace("**", ""),
            e.interval(&e.argmin)
        ),
    }
}
