//! `forage experiment lerman` in words and pictures: the mission and the
//! model, the verdicts with their evidence, the per-h table and the plots.

use super::analyse::{windows, Analysis, Report, WorldReport, SMOOTH_S};
use super::{Options, World};
use crate::analysis::fmt::{fixed as fmt, level_pct, pfmt, ALPHA};
use crate::analysis::plot::{self, Curve};
use crate::analysis::stats::{self, Summary};
use crate::LabError;
use std::fmt::Write as _;
use std::path::Path;

/// The verdict on one claim, in words.
#[derive(Clone, Debug, PartialEq)]
pub struct Claim {
    /// The world it was judged in (empty before [`report`] names it).
    pub world: &'static str,
    pub claim: &'static str,
    /// "supported", "contradicted" or "not resolved".
    pub verdict: &'static str,
    pub evidence: String,
}

/// The four claims with their verdicts and evidence.
pub fn claims(o: &Options, an: &Analysis) -> Vec<Claim> {
    let j = &an.judgement;
    let (pre, post) = windows(o);
    let outside: Vec<String> = j
        .outside
        .iter()
        .map(|(h, name, mean)| format!("h = {h} {name}: {}", fmt(*mean, 3)))
        .collect();
    let e1 =
        format!(
        "mean n − n*(μ, h) in the steady windows [{}, {}) s and [{}, {}) s within ±{} (95% CI) for every h: {}{}",
        pre.0,
        pre.1,
        post.0,
        post.1,
        o.margin,
        if j.all_within { "yes" } else { "no" },
        if outside.is_empty() {
            String::new()
        } else {
            format!("; outside it (Bonferroni over {}): {}", j.intervals, outside.join(", "))
        }
    );
    let tg = &j.gap.time;
    let e_gap = format!(
        "|n − μ| averaged over the two steady windows: h = {} {} vs h = {} {} ({} pairs; smaller at h = {} in {}, at h = {} in {}); Wilcoxon signed-rank p = {} (Holm {})",
        j.first_h,
        fmt(stats::mean(&j.gap_first), 4),
        j.last_h,
        fmt(stats::mean(&j.gap_last), 4),
        j.gap_first.len(),
        j.last_h,
        tg.b_better,
        j.first_h,
        tg.a_better,
        pfmt(tg.p()),
        pfmt(j.gap_holm)
    );
    let t2 = &j.fluctuations.time;
    let e2 = format!(
        "SD of n in [{}, {}) s: h = {} {} vs h = {} {} ({} pairs; lower at h = {} in {}, at h = {} in {}); Wilcoxon signed-rank p = {} (Holm {})",
        pre.0,
        pre.1,
        j.first_h,
        fmt(stats::mean(&j.sd_first), 4),
        j.last_h,
        fmt(stats::mean(&j.sd_last), 4),
        j.sd_first.len(),
        j.last_h,
        t2.b_better,
        j.first_h,
        t2.a_better,
        pfmt(t2.p()),
        pfmt(j.fluctuations_holm)
    );
    let c3 = &j.adaptation;
    let (f3, t3) = (&c3.finishing, &c3.time);
    let mut e3 = format!(
        "time to cross half-way to the new mix after the step. Crossing at all: only h = {} crossed in {} pairs, only h = {} in {}, neither in {}; McNemar exact p = {} (Holm {}). Where both crossed ({} pairs): h = {} faster in {}, h = {} in {}, {} ties; Wilcoxon signed-rank p = {} (Holm {})",
        j.first_h,
        f3.only_a,
        j.last_h,
        f3.only_b,
        f3.neither,
        pfmt(f3.p),
        pfmt(j.adaptation_holm.0),
        t3.n,
        j.first_h,
        t3.a_better,
        j.last_h,
        t3.b_better,
        t3.ties,
        pfmt(t3.p()),
        pfmt(j.adaptation_holm.1)
    );
    let (ha, hb) = (format!("h = {}", j.first_h), format!("h = {}", j.last_h));
    if let Some(w) = c3.stalls_in_words(&ha, &hb) {
        let _ = write!(
            e3,
            "; {}",
            w.replace("did not finish", "did not cross in")
                .replace("both finished", "both crossed")
        );
    }
    vec![
        Claim {
            world: "",
            claim: "the fraction of robots on red agrees with the model's n*(mu, h) at every h",
            verdict: j.verdicts[0],
            evidence: e1,
        },
        Claim {
            world: "",
            claim: "the gap between that fraction and the fraction of red pucks shrinks as h grows",
            verdict: j.verdicts[1],
            evidence: e_gap,
        },
        Claim {
            world: "",
            claim: "fluctuations of that fraction fall as h grows",
            verdict: j.verdicts[2],
            evidence: e2,
        },
        Claim {
            world: "",
            claim: "after a step change, adaptation takes longer as h grows",
            verdict: j.verdicts[3],
            evidence: e3,
        },
    ]
}

/// `report.md` (the plots written into `dir`) and the claims, each
/// named by its world ("well-mixed: ...").
pub fn report(dir: &Path, rep: &Report) -> Result<(String, Vec<Claim>), LabError> {
    let o = &rep.options;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# forage: Lerman et al. 2006 — kind fractions, history length and a step change\n"
    );
    crate::studies::produced_by(&mut md, rep.manifest.as_ref(), rep.runs);
    mission(&mut md, o);
    let mut all = Vec::new();
    for w in &rep.worlds {
        let claims = claims(o, &w.analysis);
        let _ = writeln!(md, "## The {} world\n", w.world.name());
        let _ = writeln!(md, "{}\n", world_words(w.world));
        model_words(&mut md, w);
        verdicts(&mut md, o, &w.analysis, &claims);
        per_h_table(&mut md, w);
        plots(dir, w, &mut md)?;
        all.extend(claims.into_iter().map(|c| Claim {
            world: w.world.name(),
            ..c
        }));
    }
    let _ = writeln!(md, "Files: `series.csv` (key, world, h, rep, t, n_red, mu_red, engaged_red, engaged_green), `rates.csv` (each run's sightings of pucks and of teammates per robot per second), `runs.csv`, `robots.csv`, `manifest.json`, `lerman-options.json`. Regenerate with `forage report DIR`.");
    Ok((md, all))
}

fn world_words(w: World) -> &'static str {
    match w {
        World::WellMixed => "A grasped puck is consumed on the spot (`pickup = \"consume\"`) and respawns at a clear random spot, so no robot goes home: what a robot sees is not shaped by where the homes are. This is the setting of the rate equation.",
        World::Homes => "Pucks are carried to their kind's home (forage's usual mission). Robots spend much of their time near the homes, where the pucks left over are short of the kind most robots collect, so what they see is a biased sample of the mix: the rate equation, which assumes unbiased windows, need not hold here.",
    }
}

fn mission(md: &mut String, o: &Options) {
    let (pre, post) = windows(o);
    let _ = writeln!(
        md,
        "**Mission.** {} robots running `lerman` (docs/allocation.md; its default transition function) on a 31 × 30 m arena \
with two kinds (red, green), one home each, foraging continuously: {} pucks in play, a consumed or delivered puck respawns. The red \
fraction of the pucks in play is {} until t = {} s, when a `kind_fractions` event makes it {} (the free pucks are re-drawn \
at once), until t = {} s. Worlds: {}. h ∈ {{{}}}, {} replicates per h on common seeds (every h meets the same layouts). Sampled every \
{} s: *n* = the fraction of robots foraging red, *μ* = the fraction of red among the free pucks on the ground. Steady \
windows: the second half of each phase, [{}, {}) s and [{}, {}) s.\n",
        o.robots,
        o.pucks,
        o.red_before,
        o.t_step,
        o.red_after,
        o.t_end,
        o.worlds.iter().map(|w| w.name()).collect::<Vec<_>>().join(", "),
        o.histories.iter().map(|h| h.to_string()).collect::<Vec<_>>().join(", "),
        o.reps,
        o.sample_s,
        pre.0,
        pre.1,
        post.0,
        post.1,
    );
}

fn model_words(md: &mut String, w: &WorldReport) {
    let (an, model) = (&w.analysis, &w.model);
    let measured: Vec<String> = w
        .analysis
        .rows
        .iter()
        .zip(&model.measured)
        .filter_map(|(r, m)| m.map(|(p, q)| format!("h = {}: λ_p = {}, λ_r = {}", r.h, fmt(p, 3), fmt(q, 3))))
        .collect();
    let rates = if measured.is_empty() {
        "no rates were recorded in this folder, so the model runs with the fitted ones".to_string()
    } else {
        format!(
            "the rates the runs measured (sightings per robot per second, from each robot's counts): {}",
            measured.join("; ")
        )
    };
    let fit = if model.mis_specified() {
        format!(
            "**a fitted rate stopped at a bound of its search** (λ_p = {}, λ_r = {}, bounds {}..{} /s): the model with two free rates does not describe these curves -- a mis-specified model, not a fit",
            fmt(model.rate_p, 3),
            fmt(model.rate_r, 3),
            super::model::RATE_BOUNDS.0,
            super::model::RATE_BOUNDS.1
        )
    } else {
        format!(
            "λ_p = {} /s, λ_r = {} /s (SSE {})",
            fmt(model.rate_p, 3),
            fmt(model.rate_r, 3),
            fmt(model.sse, 3)
        )
    };
    let _ = writeln!(
        md,
        "**Model.** The rate equation of docs/allocation.md (\"Lerman: the switching rule and its source\"): \
dn/dt = λ ((1 − n) ⟨f(M/h − R/h)⟩ − n ⟨f(R/h − M/h)⟩), M ~ Binomial(h, m̃), R ~ Binomial(h, ñ), where m̃ is μ averaged \
over the last h/λ_p seconds and ñ is n averaged over the last h/λ_r seconds (the robots' windows of h puck and h teammate \
observations) and λ = λ_p + λ_r, one decision per observation. Its fixed point for a constant mix, n*(μ, h), does not depend \
on the rates; claim 1 compares each run's n with n* at the run's own μ. Its curves run with {rates}; μ(t) is the measured \
mean (here μ ≈ {} before the step and {} after it). As a check the two rates are also fitted by least squares to all mean \
curves at once: {fit}. The equation describes the mean; fluctuations are measured only.\n",
        fmt(an.mu0, 3),
        fmt(an.mu1, 3),
    );
}

fn verdicts(md: &mut String, o: &Options, an: &Analysis, claims: &[Claim]) {
    let _ = writeln!(md, "### Verdicts\n");
    let _ = writeln!(md, "| Claim | Verdict | Evidence |");
    let _ = writeln!(md, "|---|---|---|");
    for c in claims {
        let _ = writeln!(md, "| {} | **{}** | {} |", c.claim, c.verdict, c.evidence);
    }
    let _ = writeln!(
        md,
        "\nClaim 1 is an equivalence test: supported when every {pct} CI of the mean of n − n*(μ, h) (each h, both windows) lies \
inside ±{m}, contradicted when a Bonferroni-corrected CI lies wholly outside it. Claims 2-4 compare the smallest and \
the largest h pairwise by replicate with the lab's paired policy: |n − μ| and the SDs by Wilcoxon's signed-rank test; the half-way \
times by two tests, failure apart from speed -- whether one h crosses in more runs (McNemar's exact test on the pairs \
where one alone crossed; a run whose n never crossed is censored at the end, never counted as adapted) and whether one is \
faster where both crossed (Wilcoxon signed-rank); claim 4 is supported when one of them favours the smallest h and \
neither the largest. Holm-corrected over the four tests; significant \
at corrected p < {a}. The half-way time is the first sample at or after the step where the {s} s trailing mean of n has \
crossed {lvl} (half-way between the two steady μ).\n",
        pct = level_pct(),
        m = o.margin,
        a = ALPHA,
        s = SMOOTH_S,
        lvl = fmt(an.level, 3)
    );
    match &an.half_reps {
        Some(v) => {
            let same = v.iter().zip(claims).all(|(a, c)| *a == c.verdict);
            let _ = writeln!(
                md,
                "**Stability.** With the first {} replicates only, the verdicts are: {}. {}\n",
                o.reps / 2,
                v.join(", "),
                if same {
                    "They are the same as with all of them."
                } else {
                    "They differ from those with all of them: more replicates are needed before these verdicts are quoted."
                }
            );
        }
        None => {
            let _ = writeln!(
                md,
                "**Stability.** Too few replicates (< 4) to check the verdicts at half of them.\n"
            );
        }
    }
}

fn per_h_table(md: &mut String, rep: &WorldReport) {
    let _ = writeln!(md, "### Per history length ({} world)\n", rep.world.name());
    let _ = writeln!(md, "| h | n* before, after | n − n* before (95% CI) | n − n* after (95% CI) | n − μ before (95% CI) | n − μ after (95% CI) | SD of n before | half-way time (s), mean of those that crossed | crossed | model half-way (s) |");
    let _ = writeln!(md, "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let an = &rep.analysis;
    for (i, r) in an.rows.iter().enumerate() {
        let _ = writeln!(
            md,
            "| {} | {}, {} | {} [{}, {}] | {} [{}, {}] | {} [{}, {}] | {} [{}, {}] | {} | {} | {}/{} | {} |",
            r.h,
            fmt(super::analyse::n_star(an.mu0, r.h), 3),
            fmt(super::analyse::n_star(an.mu1, r.h), 3),
            fmt(r.model_before.mean, 3),
            fmt(r.model_before.ci_lo, 3),
            fmt(r.model_before.ci_hi, 3),
            fmt(r.model_after.mean, 3),
            fmt(r.model_after.ci_lo, 3),
            fmt(r.model_after.ci_hi, 3),
            fmt(r.dev_before.mean, 3),
            fmt(r.dev_before.ci_lo, 3),
            fmt(r.dev_before.ci_hi, 3),
            fmt(r.dev_after.mean, 3),
            fmt(r.dev_after.ci_lo, 3),
            fmt(r.dev_after.ci_hi, 3),
            fmt(r.sd_summary.mean, 4),
            fmt(r.crossed_mean, 1),
            r.crossed,
            r.half.len(),
            fmt(rep.model.half.get(i).copied().unwrap_or(f64::NAN), 1)
        );
    }
    let _ = writeln!(
        md,
        "\nFor scale: robots choosing red independently with probability μ would give an SD of n of sqrt(μ(1 − μ)/N) = {} before the step.\n",
        fmt(rep.binomial_sd, 4)
    );
}

fn plots(dir: &Path, rep: &WorldReport, md: &mut String) -> Result<(), LabError> {
    // The usual world keeps the plots' old names.
    let suffix = match rep.world {
        World::Homes => "",
        World::WellMixed => "-well-mixed",
    };
    let rows = &rep.analysis.rows;
    let xs = &rep.times;
    let mu: Vec<Summary> = rep.mu_all.iter().map(|&x| Summary::point(x)).collect();
    let mut sim_curves: Vec<Curve> = rows
        .iter()
        .zip(&rep.n_curves)
        .map(|(r, c)| Curve {
            name: format!("n, h = {}", r.h),
            xs: xs.clone(),
            ys: c.clone(),
        })
        .collect();
    sim_curves.push(Curve {
        name: "μ (red pucks)".into(),
        xs: xs.clone(),
        ys: mu.clone(),
    });
    plot::curve_chart(
        &dir.join(format!("lerman-simulation{suffix}")),
        "Fraction of robots on red (mean, 95% CI band) and of red pucks",
        &sim_curves,
        None,
        "time (simulated s)",
        "fraction red",
    )?;
    let mut model_curves: Vec<Curve> = rows
        .iter()
        .zip(&rep.model.curves)
        .map(|(r, m)| Curve {
            name: format!("model, h = {}", r.h),
            xs: xs.clone(),
            ys: m.iter().map(|&x| Summary::point(x)).collect(),
        })
        .collect();
    model_curves.push(Curve {
        name: "μ (input)".into(),
        xs: xs.clone(),
        ys: mu,
    });
    plot::curve_chart(
        &dir.join(format!("lerman-model{suffix}")),
        "Rate-equation model: fraction of robots on red",
        &model_curves,
        None,
        "time (simulated s)",
        "fraction red",
    )?;
    plot::curve_chart(
        &dir.join(format!("lerman-fluctuations{suffix}")),
        "SD of the fraction on red before the step, against h (mean, 95% CI)",
        &[Curve {
            name: "simulation".into(),
            xs: rows.iter().map(|r| r.h as f64).collect(),
            ys: rows.iter().map(|r| r.sd_summary).collect(),
        }],
        None,
        "history length h",
        "SD of n",
    )?;
    let _ = writeln!(md, "![simulation](lerman-simulation{suffix}.svg)\n\n![model](lerman-model{suffix}.svg)\n\n![fluctuations](lerman-fluctuations{suffix}.svg)\n");
    Ok(())
}
