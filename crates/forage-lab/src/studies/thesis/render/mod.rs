//! The thesis report in words and pictures: the summary, the method, one
//! section per experiment ([`teams`], [`e5`]), the time scale and the
//! stability check; and the CLI's findings.

pub mod e5;
pub mod teams;

use super::cells::{Labelled, CLUSTER_SIDE, EDGE_CLEARANCE};
use super::family::{flips, Judged};
use super::plan;
use super::published::Published;
use super::scale::TimeScale;
use super::verdict::{deciding_factor, Decider, Verdict};
use super::Report;
use crate::analysis::fmt::{f1, level_pct, pfmt, ALPHA};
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
    md.push_str(&plan_line(r));
    if let Some(w) = &r.too_few {
        let _ = writeln!(md, "**Too few seeds.** {w}.\n");
    }
    let mut findings = Vec::new();
    md.push_str(&fidelity_section(r));
    md.push_str(&summary(judged));
    md.push_str(&method_text());
    for (i, e) in judged.full.teams.iter().enumerate() {
        md.push_str(&teams::section(dir, e, judged, i)?);
        findings.extend(teams::findings(e, judged, i));
    }
    md.push_str(&e5::section(dir, judged)?);
    findings.extend(e5::finding(judged));
    md.push_str(&time_scale(&r.time_scale));
    md.push_str(&stability(judged));
    let _ = writeln!(md, "Files: `runs.csv` (one row per run), `robots.csv` (one row per robot per run), `manifest.json`, `e5-fit-points.csv`, plots as SVG and PNG. Regenerate this report with `forage report DIR`.\n");
    Ok((md, findings))
}

/// The analysis plan this report follows, and the one the runs were made
/// under when that differs.
pub fn plan_line(r: &Report) -> String {
    let now = plan::id();
    let mut s = format!("Analysis plan: `{}` ({now}), fixed before the runs.", plan::PATH);
    match r.manifest.as_ref().and_then(|m| m.analysis_plan.as_ref()) {
        Some(then) if *then != now => {
            let _ = write!(
                s,
                " **The runs were made under {then}**: this report analyses them under the plan above; its changelog says what changed."
            );
        }
        Some(_) => s.push_str(" The runs' manifest records the same plan."),
        None => {
            s.push_str(" The runs' manifest records no analysis plan (runs made before plans were recorded).")
        }
    }
    s.push_str("\n\n");
    s
}

/// The cells ranked by fidelity, the most faithful named as the headline.
pub fn fidelity_section(r: &Report) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "## Which cell is the reproduction: fidelity\n");
    let _ = writeln!(s, "Every cell's runs against the dissertation's Tables 4.6-4.9 (set A's seeds), by the plan's rule, before any verdict: per experiment and team, the median over runs of shortest/longest robot foraging time (*spread*) and of Total / (robots x longest) (*usage*), each as |ln(ours / the table's)|, and the per-robot ordering as (1 - Spearman's rho) / 2; the score is the mean over the 8 tables of their mean (0 = exactly like the tables). The most faithful cell is the headline; every cell stays in the factor tables. The share of pucks delivered is shown beside it (the dissertation never states it).\n");
    let _ = writeln!(
        s,
        "| rank | cell | score | pucks delivered | E4 hom spread (table 0.53) | E4 hom usage (table 0.81) |"
    );
    let _ = writeln!(s, "|---:|---|---:|---:|---:|---:|");
    for (i, c) in r.fidelity.iter().enumerate() {
        let e4 = c
            .teams
            .iter()
            .find(|t| t.experiment == "E4" && t.team == "homogeneous");
        let _ = writeln!(
            s,
            "| {} | {}{} | {:.3} | {:.1} % | {} | {} |",
            i + 1,
            c.cell_text(),
            if i == 0 { " **(headline)**" } else { "" },
            c.score,
            100.0 * c.delivered,
            e4.map_or("—".into(), |t| format!("{:.2}", t.spread.0)),
            e4.map_or("—".into(), |t| format!("{:.2}", t.usage.0)),
        );
    }
    let _ = writeln!(s);
    if let Some(c) = r.fidelity.first() {
        let _ = writeln!(s, "The most faithful cell, **{}**, per table:\n", c.cell_text());
        let _ = writeln!(s, "| experiment | team | runs | spread (ours / table) | usage (ours / table) | Spearman rho | pucks delivered | score |");
        let _ = writeln!(s, "|---|---|---:|---|---|---:|---:|---:|");
        for t in &c.teams {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {:.2} / {:.2} | {:.2} / {:.2} | {:.2} | {:.1} % | {:.3} |",
                t.experiment,
                t.team,
                t.runs,
                t.spread.0,
                t.spread.1,
                t.usage.0,
                t.usage.1,
                t.rho,
                100.0 * t.delivered,
                t.score
            );
        }
        let _ = writeln!(s);
    }
    s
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

/// The summary: the dissertation's conclusions in the headline cell,
/// finishing and time apart, how many cells agree, and the deciding factor.
pub fn summary(j: &Judged) -> String {
    let full = &j.full;
    let mut s = String::new();
    let _ = writeln!(s, "## Summary: the dissertation's conclusions\n");
    let headline = full
        .headline
        .iter()
        .map(|(k, v)| format!("{k}={v}"))
        .collect::<Vec<_>>()
        .join(", ");
    let _ = writeln!(
        s,
        "Headline verdicts in the most faithful cell ({headline}), paired by seed, with Holm's correction over the headline family ({} tests); seeds {}-{} (set A). A verdict stands only if the disjoint seeds {} give it too; otherwise it is *unstable*. \"Cells\" counts the cells in which the conclusion is supported on Total (factor family, {} tests).\n",
        full.headline_m,
        j.a_reps.0,
        j.a_reps.1,
        j.b_reps.map_or("(none: too few seeds)".to_string(), |(a, b)| format!("{a}-{b} (set B)")),
        full.m,
    );
    let _ = writeln!(s, "| | Conclusion | On Total | On completion time | Cells supported | Decided by | Verdicts that differ between sets |");
    let _ = writeln!(s, "|---|---|---|---|---:|---|---|");
    let (flipped, _) = match &j.half {
        Some(h) => flips(full, h),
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
        if e.index_of(&full.headline).is_none() {
            continue;
        }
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
            word(j.headline_verdict(ei, 0)),
            pfmt(full.p_headline(ei, 0)),
            word(j.headline_verdict(ei, 1)),
            pfmt(full.p_headline(ei, 1)),
            e.cells.len(),
            dec.map_or("—".to_string(), |d| decider_text(&d)),
            flip_text(e.p.id, 2 * e.cells.len()),
        );
    }
    if let Some(mi) = full.e5.iter().position(|e| e.is_cell(&full.headline)) {
        let e5 = &full.e5[mi];
        let cells: Vec<(&[(String, String)], Verdict)> = (0..full.e5.len())
            .map(|c| (full.e5[c].labels.as_slice(), j.e5_verdict(c)))
            .collect();
        let n_sup = cells.iter().filter(|c| c.1 == Verdict::Supported).count();
        let _ = writeln!(
            s,
            "| E5 | an optimum team size near 6 (of 3-8) | {} | {} | {n_sup}/{} | {} | {} |",
            e5::verdict_text_total(e5),
            e5::verdict_text(e5, j.e5_verdict(mi)),
            cells.len(),
            deciding_factor(&cells).map_or("—".to_string(), |d| decider_text(&d)),
            flip_text("E5", full.e5.len()),
        );
    }
    let _ = writeln!(
        s,
        "\n*supported*: the difference has the dissertation's sign and Holm-adjusted p < {ALPHA}; *contradicted*: the opposite sign with adjusted p < {ALPHA}; *not resolved*: adjusted p >= {ALPHA}; *unstable*: the other seed set gives another of these. For E5, *supported* needs the bootstrap interval of the fitted optimum N_opt to hold 6 and lie within 3-8, *contradicted* an interval that excludes 6.\n"
    );
    s
}

/// The stability check: every verdict on set A against set B (disjoint
/// seeds).
pub fn stability(j: &Judged) -> String {
    let mut s = String::new();
    let (a, b) = (j.a_reps, j.b_reps);
    let Some(h) = &j.half else {
        let _ = writeln!(s, "## Stability\n");
        let _ = writeln!(
            s,
            "Too few seeds for the check (it needs two sets of at least one seed); verdicts are shown as computed.\n"
        );
        return s;
    };
    let b = b.unwrap_or((0, 0));
    let _ = writeln!(s, "## Stability: seeds {}-{} against {}-{}\n", a.0, a.1, b.0, b.1);
    let (list, total) = flips(&j.full, h);
    let _ = writeln!(
        s,
        "Each verdict of the report recomputed on the disjoint seeds {}-{} (E5: {}) with the same tests and Holm families, a replication rather than a nested half: **{} of {total} verdicts differ** between the sets (E1-E4: {} of {}; E5: {} of {}). Those are the verdicts the report shows as *unstable*.\n",
        b.0,
        b.1,
        j.b_e5.map_or("none".to_string(), |(x, y)| format!("{x}-{y}")),
        list.len(),
        list.iter().filter(|f| f.experiment != "E5").count(),
        total - j.full.e5.len(),
        list.iter().filter(|f| f.experiment == "E5").count(),
        j.full.e5.len(),
    );
    for f in &list {
        let _ = writeln!(
            s,
            "- {} {} ({}): {} on set A, {} on set B",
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
    s
}

/// How the report was computed, and the rules and choices it ran with.
pub fn method_text() -> String {
    let p = plan::get();
    let mut s = String::new();
    let _ = writeln!(s, "## Method\n");
    let _ = writeln!(s, "**The plan.** Everything below was fixed in the analysis plan before the runs: the cells, the measures, the tests and their Holm families, the seeds ({} per set for E1-E4, from a power calculation: {} % of Total at {} % power on the pilot's variance; {} per set for E5) and the fidelity rule that picks the headline cell.\n", p.seeds.n, 100.0 * p.seeds.power.effect, 100.0 * p.seeds.power.power, p.seeds.n_e5);
    let _ = writeln!(s, "**Paired design.** Both teams of an experiment, every cell and every E5 team size run on the same seeds (replicate r has one seed per experiment), hence on the same puck layouts (within a layout) from the same start poses: common random numbers. Comparisons are paired by seed and follow the lab's one paired policy (docs/experiments.md): finishing and time are judged apart; a run that stalled or expired is never counted as finished, and its times are not a slower mission but another outcome. *Finishing*: {}. *Time* (the dissertation's claims): {}, with the paired t interval at {} of the mean difference; where a team did not finish most runs the text says so. Two Holm families: the headline ({}) and the factor tables ({}). **Stability rule:** every verdict is computed on two disjoint seed sets; it stands only when both agree, otherwise the report calls it *unstable* and counts it neither way.\n", p.tests.finishing, p.tests.time, level_pct(), p.tests.headline_family, p.tests.factor_family);
    let _ = writeln!(s, "**Rules and choices.** Where the dissertation is explicit the scenarios follow it: specialists that take only their own colour (`switch = \"never\"`, Figures 4.3-4.5), a robot that stops when no object it may take is available, goes to the home base and stops (section 3.3, Figure 4.4), Tables 4.1-4.3 for the world and the teams. Where it is silent or can be read two ways the choice is a factor of every table: puck layout (`uniform`: at random {EDGE_CLEARANCE} m clear of the edge, Table 4.1; `clustered`: each colour in a {CLUSTER_SIDE} m square of that area as near its home as it fits), sensing range (8 m, forage's default; 15 m, MissionLab's `Detect`), the stop test (`global`: no puck the robot may take is left anywhere, Algorithm 3.1's \"while a task is available in the environment\"; `local`: after a delivery, none within sensing range, MissionLab's `UnDetect`), claims (`global`, Algorithm 3.1's task pool; `none`, as MissionLab's robots, which can chase one object and the first PickUp wins) and motion (`forage`: solid robots that avoid each other; `missionlab`: MissionLab 7.0's, robots pass through each other). The MissionLab-literal cell ({}) is what MissionLab 7.0's source does. Home positions and speeds (1 m/s, dt = 0.1 s) are the shipped scenarios' named choices.\n", {
        let l = &p.cells.literal;
        format!("layout={}, sensing={}, stop={}, claims={}, motion={}", l.layout, l.sensing, l.stop, l.claims, l.motion)
    });
    let _ = writeln!(s, "Measures: *Robot i* is robot i's foraging time (until it stops); *Total* is their sum, the dissertation's \"Total\"; *Completion* is the time of the last delivery.\n");
    s
}

/// forage's seconds against the dissertation's, per experiment and team,
/// on the runs that finished.
pub fn time_scale(ts: &TimeScale) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "## Time scale\n");
    let _ = writeln!(s, "forage's mean over the **finished runs only** of the headline cell (how many is shown) over the dissertation's single run, per experiment and team. MissionLab's cycle is known (one cycle moves a robot velocity x 1 s of simulated time), but the dissertation does not state its robots' speed (MissionLab ships base and maximum velocities of 0.1/0.2 in one default file and 2.5/5.0 in another), so no ratio is predicted; the ratios are reported, not used to rescale anything.\n");
    let _ = writeln!(
        s,
        "| Experiment | Measure | Team | finished runs | forage (s) | dissertation (s) | ratio |"
    );
    let _ = writeln!(s, "|---|---|---|---:|---:|---:|---:|");
    for r in &ts.rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {}/{} | {} | {:.1} | {} |",
            r.experiment,
            r.what,
            r.team,
            r.finished,
            r.runs,
            f1(r.ours),
            r.theirs,
            f1(r.ratio),
        );
    }
    for e in &ts.e5 {
        let _ = writeln!(
            s,
            "| E5 | {}, sizes 3-8 against Table 4.10's \"Total Time\" (mean of per-size ratios) | homogeneous | {}/{} | — | — | {} |",
            e.what,
            e.finished,
            e.runs,
            f1(e.ratio),
        );
    }
    let _ = writeln!(s);
    // Within an experiment, the two teams' Total ratios.
    let mut apart = Vec::new();
    for pair in ts.rows.chunks(4) {
        if let [h, _, e, _] = pair {
            if h.ratio.is_finite() && e.ratio.is_finite() && h.ratio > 0.0 && e.ratio > 0.0 {
                apart.push(format!(
                    "{} {:.2}",
                    h.experiment,
                    (h.ratio / e.ratio).max(e.ratio / h.ratio)
                ));
            }
        }
    }
    if apart.is_empty() {
        let _ = writeln!(s, "No experiment has finished runs of both teams in the headline cell, so their ratios cannot be set side by side.\n");
    } else {
        let _ = writeln!(
            s,
            "Within an experiment the homogeneous and heterogeneous Total ratios differ by a factor of {} (larger over smaller): a single time scale cannot fit both teams.\n",
            apart.join(", ")
        );
    }
    s
}
