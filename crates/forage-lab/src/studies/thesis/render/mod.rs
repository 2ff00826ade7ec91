//! The thesis report in words and pictures: the summary, the method, one
//! section per experiment ([`teams`], [`e5`]), the time scale and the
//! stability check; and the CLI's findings.

pub mod e5;
pub mod teams;

use super::cells::{Labelled, MAIN};
use super::family::{flips, Family, Flip, Judged};
use super::published::Published;
use super::scale::TimeScale;
use super::verdict::{deciding_factor, Decider, Verdict};
use super::Report;
use crate::analysis::fmt::{f1, pfmt, ALPHA};
use crate::LabError;
use std::fmt::Write as _;
use std::path::Path;

/// One line per conclusion, for the summary and the CLI.
pub struct Finding {
    pub claim: String,
    pub verdict: Verdict,
    pub evidence: String,
}

/// `report.md` (the plots written into `dir`) and the findings (one per
/// dissertation conclusion).
pub fn report(dir: &Path, r: &Report) -> Result<(String, Vec<Finding>), LabError> {
    let judged = &r.judged;
    let mut md = String::new();
    let _ = writeln!(md, "# forage: the dissertation's chapter 4, with statistics\n");
    if let Some(m) = &r.manifest {
        let _ = writeln!(
            md,
            "Produced by `{}` (forage {}), {} runs in {:.0} s of wall-clock time on {} thread(s); plan {}.\n",
            m.source,
            m.version,
            r.runs,
            m.elapsed_s,
            m.threads,
            &m.plan_sha256[..12.min(m.plan_sha256.len())]
        );
    }
    let mut findings = Vec::new();
    md.push_str(&summary(judged));
    md.push_str(&method_text());
    for (i, e) in judged.full.teams.iter().enumerate() {
        md.push_str(&teams::section(dir, e, judged, i)?);
        findings.extend(teams::findings(e, judged, i));
    }
    md.push_str(&e5::section(dir, judged)?);
    findings.extend(e5::finding(judged));
    md.push_str(&time_scale(&r.time_scale));
    md.push_str(&stability(judged, r.at_100.as_ref(), r.at_200()));
    let _ = writeln!(md, "Files: `runs.csv` (one row per run), `robots.csv` (one row per robot per run), `manifest.json`, plots as SVG and PNG. Regenerate this report with `forage report DIR`.\n");
    Ok((md, findings))
}

/// A verdict as the report's tables write it.
pub fn word(v: Verdict) -> &'static str {
    match v {
        Verdict::Supported => "**supported**",
        Verdict::Contradicted => "**contradicted**",
        Verdict::Inconclusive => "**not resolved**",
        Verdict::Unstable => "**unstable**",
    }
}

/// `uniform 0/8, clustered 6/8`: cells supported per level, for prose.
pub fn levels_list(d: &Decider) -> String {
    d.levels
        .iter()
        .map(|(l, s, n)| format!("{l} {s}/{n}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// `layout (uniform: 0/8, clustered: 6/8)`.
pub fn decider_text(d: &Decider) -> String {
    let parts: Vec<String> = d.levels.iter().map(|(l, s, n)| format!("{l}: {s}/{n}")).collect();
    format!("{} ({})", d.factor, parts.join(", "))
}

/// The dissertation's conclusion for one of E1-E4.
pub fn claim(p: &Published) -> &'static str {
    if p.hom_faster {
        "the homogeneous team is faster with one home"
    } else {
        "the heterogeneous team is faster with one home per colour"
    }
}

/// The summary: the dissertation's conclusions in the reproduction's cell,
/// how many factor cells agree, and the deciding factor.
pub fn summary(j: &Judged) -> String {
    let full = &j.full;
    let mut s = String::new();
    let _ = writeln!(s, "## Summary: the dissertation's conclusions\n");
    let _ = writeln!(
        s,
        "Verdicts in the reproduction's cell (layout `{}`, sensing {} m, stop rule `{}`, claims `{}`: see \"Rules and choices\"), paired tests with Holm's correction across the report's {} tests, {} seeds per configuration. A verdict stands only if the first {} seeds give it too; otherwise it is *unstable*. \"Cells\" counts the factor cells in which the conclusion is supported (on Total for E1-E4).\n",
        MAIN.layout.name(),
        MAIN.sensing,
        MAIN.stop.name(),
        MAIN.claims,
        full.m,
        j.max_rep,
        j.half_reps,
    );
    let _ = writeln!(s, "| | Conclusion | On Total | On completion time | Cells supported | Decided by | Raw verdicts that flip ({} vs {} seeds) |", j.half_reps, j.max_rep);
    let _ = writeln!(s, "|---|---|---|---|---:|---|---|");
    let (flipped, _) = match &j.half {
        Some(h) => flips(h, full),
        None => (Vec::new(), 0),
    };
    let flip_text = |id: &str, n: usize| -> String {
        if j.half.is_none() {
            return "—".into();
        }
        let k = flipped.iter().filter(|f| f.experiment == id).count();
        format!("{k} of {n}")
    };
    for (ei, e) in full.teams.iter().enumerate() {
        let Some(mi) = e.main_index() else { continue };
        let cells: Vec<(&[(String, String)], Verdict)> = (0..e.cells.len())
            .map(|c| (e.cells[c].labels.as_slice(), j.verdict(ei, c, 0)))
            .collect();
        let n_sup = cells.iter().filter(|c| c.1 == Verdict::Supported).count();
        let dec = deciding_factor(&cells);
        let _ = writeln!(
            s,
            "| {} | {} | {} (p = {}) | {} (p = {}) | {n_sup}/{} | {} | {} |",
            e.p.id,
            claim(e.p),
            word(j.verdict(ei, mi, 0)),
            pfmt(j.p_holm(ei, mi, 0)),
            word(j.verdict(ei, mi, 1)),
            pfmt(j.p_holm(ei, mi, 1)),
            e.cells.len(),
            dec.map_or("—".to_string(), |d| decider_text(&d)),
            flip_text(e.p.id, 2 * e.cells.len()),
        );
    }
    if let Some(mi) = full.e5.iter().position(|e| e.is_main()) {
        let e5 = &full.e5[mi];
        let cells: Vec<(&[(String, String)], Verdict)> = (0..full.e5.len())
            .map(|c| (full.e5[c].labels.as_slice(), j.e5_verdict(c)))
            .collect();
        let n_sup = cells.iter().filter(|c| c.1 == Verdict::Supported).count();
        let _ = writeln!(
            s,
            "| E5 | an interior optimum team size (6 of 3-8) | {} | {} | {n_sup}/{} | {} | {} |",
            e5::verdict_text_total(e5),
            e5::verdict_text(e5, j.e5_verdict(mi)),
            cells.len(),
            deciding_factor(&cells).map_or("—".to_string(), |d| decider_text(&d)),
            flip_text("E5", full.e5.len()),
        );
    }
    let _ = writeln!(
        s,
        "\n*supported*: the difference has the dissertation's sign and Holm-adjusted p < {ALPHA}; *contradicted*: the opposite sign with adjusted p < {ALPHA}; *not resolved*: adjusted p >= {ALPHA}; *unstable*: the first half of the seeds gives another of these. For E5, *supported* needs the bootstrap 95% interval of the fitted optimum N_opt to lie strictly inside the range of team sizes run, *contradicted* an interval wholly at or beyond its largest size.\n"
    );
    s
}

fn flip_lines(s: &mut String, list: &[Flip], a: u64, b: u64) {
    for f in list {
        let _ = writeln!(
            s,
            "- {} {} ({}): {} at {a} seeds, {} at {b}",
            f.experiment,
            f.cell,
            f.measure,
            f.fewer.plain(),
            f.more.plain()
        );
    }
    if !list.is_empty() {
        let _ = writeln!(s);
    }
}

/// The stability check: every verdict at the first half of the seeds and
/// at all of them (the rule), and, when the report has 200 seeds or more,
/// at 100 against 200 as well.
pub fn stability(j: &Judged, at_100: Option<&Family>, at_200: Option<&Family>) -> String {
    let mut s = String::new();
    let (half_reps, max_rep) = (j.half_reps, j.max_rep);
    let _ = writeln!(s, "## Stability: {half_reps} seeds against {max_rep}\n");
    let Some(h) = &j.half else {
        let _ = writeln!(
            s,
            "Too few seeds for the check (it needs at least 4); verdicts are shown as computed.\n"
        );
        return s;
    };
    let (list, total) = flips(h, &j.full);
    let _ = writeln!(
        s,
        "Each verdict of the report recomputed from replicates 1-{half_reps} only (Holm's correction again across the same tests; E5's fit and bootstrap again): **{} of {total} raw verdicts flip** between {half_reps} and {max_rep} seeds (E1-E4: {} of {}; E5: {} of {}). Those are the verdicts the report shows as *unstable*.\n",
        list.len(),
        list.iter().filter(|f| f.experiment != "E5").count(),
        total - j.full.e5.len(),
        list.iter().filter(|f| f.experiment == "E5").count(),
        j.full.e5.len(),
    );
    flip_lines(&mut s, &list, half_reps, max_rep);
    if let (Some(a), Some(b)) = (at_100, at_200) {
        let (l2, t2) = flips(a, b);
        let _ = writeln!(
            s,
            "The same check on replicates 1-100 against 1-200: **{} of {t2} raw verdicts flip**.\n",
            l2.len()
        );
        flip_lines(&mut s, &l2, 100, 200);
    }
    s
}

/// How the report was computed, and the rules and choices it ran with.
pub fn method_text() -> String {
    let mut s = String::new();
    let _ = writeln!(s, "## Method\n");
    let _ = writeln!(s, "**Paired design.** Both teams of an experiment, every factor cell and every E5 team size run on the same seeds (replicate r has one seed per experiment), hence on the same puck layouts (within a layout) from the same start poses: common random numbers. Comparisons are paired by seed. When every run of a comparison finished, the verdict test is Wilcoxon's signed-rank test (exact for small samples, normal approximation with tie correction otherwise); the paired t-test gives the mean difference and its 95% interval. When some runs did not finish (they hit `max_time` or stalled with pucks left), their times are censored, never counted as finished: the verdict test is then the paired sign test, in which a run that did not finish is slower than one that did and pairs where neither finished are ties, and Kaplan-Meier medians with 95% intervals are shown. Every p-value of the E1-E4 verdicts is adjusted with Holm's method across all of them. **Stability rule:** every verdict is computed twice, from all the seeds and from the first half of them; it stands only when both agree, otherwise the report calls it *unstable* and counts it neither way.\n");
    let _ = writeln!(s, "**Rules and choices.** Where the dissertation is explicit the scenarios follow it: specialists that take only their own colour (`switch = \"never\"`, Figures 4.3-4.5), Algorithm 3.1's task pool (`claims = \"global\"`), a robot that stops when no object it may take is available, goes to the home base and stops (section 3.3, Figure 4.4), Tables 4.1-4.3 for the world and the teams. Sensing is MissionLab's: its `Detect` trigger (MissionLab 7.0, `agents.AuRA`) tests for objects within 15 m. The stop test has two readings, both run as a factor: `global` (no puck the robot may take is left unclaimed anywhere: Algorithm 3.1's \"while a task is available in the environment\"; a stopped robot resumes only if pucks appear) and `local` (after a delivery, no such puck within sensing range, then stop for good). The reproduction's cell uses `global`: with 15 m sensing a robot at a corner home sees about 27 % of the object area (E1's home 56 %), so the local reading leaves pucks behind in almost every run (the tables count them), while the dissertation reports finished missions. Where the dissertation is silent the choice is named and varied as a factor: puck layout (`uniform`: at random {} m clear of the edge, Table 4.1; `clustered`: each colour in a {} m square of that area as near its home as it fits), sensing range (8 m, forage's default; 15 m) and claims (`none`: robots may chase the same puck, as MissionLab's robots could). The reproduction's own cell is layout `{}`, sensing {} m, stop `{}`, claims `{}`. Home positions and speeds (1 m/s, dt = 0.1 s) are the shipped scenarios' named choices.\n", super::cells::EDGE_CLEARANCE, super::cells::CLUSTER_SIDE, MAIN.layout.name(), MAIN.sensing, MAIN.stop.name(), MAIN.claims);
    let _ = writeln!(s, "Measures: *Robot i* is robot i's foraging time (until it stops); *Total* is their sum, the dissertation's \"Total\"; *Completion* is the time of the last delivery.\n");
    s
}

/// forage's seconds against the dissertation's, per experiment, on the
/// runs that finished.
pub fn time_scale(ts: &TimeScale) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "## Time scale\n");
    let _ = writeln!(s, "MissionLab moves each robot velocity × 1 s per cycle and runs about ten cycles per wall-clock second, so the dissertation's seconds should be roughly a tenth of simulated seconds. The ratio below is forage's mean over the **finished runs only** of the reproduction's cell (runs that did not deliver every puck are left out and counted) over the dissertation's single run; it is reported, not used to rescale anything. *Near 10* means within a factor 1.5 of 10 (6.7-15).\n");
    let _ = writeln!(
        s,
        "| Experiment | Measure | finished runs | forage (s) | dissertation (s) | ratio | near 10? |"
    );
    let _ = writeln!(s, "|---|---|---:|---:|---:|---:|---|");
    for r in &ts.rows {
        let _ = writeln!(
            s,
            "| {} | {}, {} | {}/{} | {} | {:.1} | {} | {} |",
            r.experiment,
            r.what,
            r.team,
            r.finished,
            r.runs,
            f1(r.ours),
            r.theirs,
            f1(r.ratio),
            near(r.ratio)
        );
    }
    for e in &ts.e5 {
        let _ = writeln!(
            s,
            "| E5 | {}, sizes 3-8 against Table 4.10's \"Total Time\" (mean of per-size ratios) | {}/{} | — | — | {} | {} |",
            e.what,
            e.finished,
            e.runs,
            f1(e.ratio),
            near(e.ratio)
        );
    }
    let _ = writeln!(s);
    let all = ts.ratios();
    if !all.is_empty() {
        let lo = all.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = all.iter().cloned().fold(0.0, f64::max);
        let near_n = all.iter().filter(|r| near(**r) == "yes").count();
        let _ = writeln!(
            s,
            "E1-E4 ratios range from {lo:.1} to {hi:.1}; {near_n} of {} are near 10.\n",
            all.len()
        );
    }
    s
}

fn near(r: f64) -> &'static str {
    if !r.is_finite() {
        "—"
    } else if (10.0 / 1.5..=15.0).contains(&r) {
        "yes"
    } else {
        "no"
    }
}
