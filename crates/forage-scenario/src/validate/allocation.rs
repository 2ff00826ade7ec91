//! `[allocation]`: the strategy, claims, and each strategy's parameter table
//! (docs/allocation.md).

use super::checker::Checker;
use crate::file::{AllocationFile, LermanFile, StrOrNum};
use forage_core::scenario::{
    defaults, AllocationSpec, AuctionKind, Claims, Expiry, LermanDecide, LermanParams, LermanRule, Observe,
    Strategy,
};

/// `[allocation]` and its per-strategy tables (docs/allocation.md).
pub(super) fn check(c: &mut Checker, a: Option<AllocationFile>) -> AllocationSpec {
    let Some(a) = a else {
        return AllocationSpec::new(defaults::STRATEGY, defaults::claims(defaults::STRATEGY));
    };
    let names: Vec<(&str, Strategy)> = Strategy::SELECTABLE.iter().map(|s| (s.name(), *s)).collect();
    let strategy = c.choice(
        "allocation.strategy",
        a.strategy.as_deref(),
        defaults::STRATEGY,
        &names,
    );
    let claims = match a.claims {
        None => defaults::claims(strategy),
        Some(StrOrNum::Str(s)) if s == "global" => Claims::Global,
        Some(StrOrNum::Str(s)) if s == "none" => Claims::None,
        Some(StrOrNum::Str(s)) => {
            c.err(
                "allocation.claims",
                format!("unknown value `{s}`; expected \"global\", \"none\" or a communication range in metres (> 0)"),
            );
            Claims::Global
        }
        Some(StrOrNum::Num(v)) => Claims::Range(c.positive("allocation.claims", Some(v), 1.0)),
    };
    let mut spec = AllocationSpec::new(strategy, claims);
    spec.observe = c.choice(
        "allocation.observe",
        a.observe.as_deref(),
        spec.observe,
        &[("fair", Observe::Fair), ("nearest", Observe::Nearest)],
    );
    spec.forget_s = c.positive("allocation.forget_s", a.forget_s, spec.forget_s);
    spec.expiry = c.choice(
        "allocation.expiry",
        a.expiry.as_deref(),
        spec.expiry,
        &[("staggered", Expiry::Staggered), ("fixed", Expiry::Fixed)],
    );
    if let Some(t) = a.threshold {
        let p = &mut spec.threshold;
        let at = |f: &str| format!("allocation.threshold.{f}");
        p.theta = c.positive(&at("theta"), t.theta, p.theta);
        p.spread = c.non_negative(&at("spread"), t.spread, p.spread);
        if p.spread >= 1.0 {
            c.err(
                at("spread"),
                format!(
                    "must be less than 1 (thresholds stay positive), got {:?}",
                    p.spread
                ),
            );
        }
        p.adaptive = t.adaptive.unwrap_or(p.adaptive);
        p.learning = c.non_negative(&at("learning"), t.learning, p.learning);
        p.forgetting = c.non_negative(&at("forgetting"), t.forgetting, p.forgetting);
        p.min = c.positive(&at("min"), t.min, p.min);
        p.max = c.positive(&at("max"), t.max, p.max);
        if p.min > p.max {
            c.err(
                at("max"),
                format!("must be at least min = {:?}, got {:?}", p.min, p.max),
            );
        } else if p.adaptive && (p.theta * (1.0 - p.spread) < p.min || p.theta * (1.0 + p.spread) > p.max) {
            c.err(
                at("theta"),
                format!(
                    "initial thresholds theta * (1 +- spread) = {:?}..{:?} must lie within min..max = {:?}..{:?}",
                    p.theta * (1.0 - p.spread),
                    p.theta * (1.0 + p.spread),
                    p.min,
                    p.max
                ),
            );
        }
    }
    if let Some(l) = a.lerman {
        spec.lerman.history = c.count("allocation.lerman.history", l.history, spec.lerman.history, 1);
        spec.lerman.observe_s = c.positive("allocation.lerman.observe_s", l.observe_s, spec.lerman.observe_s);
        spec.lerman.decide = c.choice(
            "allocation.lerman.decide",
            l.decide.as_deref(),
            spec.lerman.decide,
            &[("sighting", LermanDecide::Sighting), ("step", LermanDecide::Step)],
        );
        lerman_rule(c, &l, &mut spec.lerman);
    }
    if let Some(l) = a.alliance {
        let p = &mut spec.alliance;
        let at = |f: &str| format!("allocation.alliance.{f}");
        p.fast_rate = c.positive(&at("fast_rate"), l.fast_rate, p.fast_rate);
        p.slow_rate = c.non_negative(&at("slow_rate"), l.slow_rate, p.slow_rate);
        p.threshold = c.positive(&at("threshold"), l.threshold, p.threshold);
        p.acquiescence_s = c.positive(&at("acquiescence_s"), l.acquiescence_s, p.acquiescence_s);
        p.broadcast_s = c.positive(&at("broadcast_s"), l.broadcast_s, p.broadcast_s);
        if p.slow_rate > p.fast_rate {
            c.err(
                at("slow_rate"),
                format!(
                    "must not exceed fast_rate = {:?} (impatience grows more slowly while a teammate works on the kind), got {:?}",
                    p.fast_rate, p.slow_rate
                ),
            );
        }
    }
    if let Some(u) = a.auction {
        let p = &mut spec.auction;
        p.kind = c.choice(
            "allocation.auction.method",
            u.method.as_deref(),
            p.kind,
            &[
                ("greedy", AuctionKind::Greedy),
                ("bertsekas", AuctionKind::Bertsekas),
            ],
        );
        p.value = c.positive("allocation.auction.value", u.value, p.value);
        p.distance_cost = c.non_negative(
            "allocation.auction.distance_cost",
            u.distance_cost,
            p.distance_cost,
        );
        p.epsilon = c.positive("allocation.auction.epsilon", u.epsilon, p.epsilon);
    }
    spec
}

/// `[allocation.lerman]`'s transition function: its shape, floor and gain.
fn lerman_rule(c: &mut Checker, l: &LermanFile, p: &mut LermanParams) {
    let at = |f: &str| format!("allocation.lerman.{f}");
    p.rule = c.choice(
        &at("rule"),
        l.rule.as_deref(),
        p.rule,
        &[("linear", LermanRule::Linear), ("step", LermanRule::Step)],
    );
    p.epsilon = c.non_negative(&at("epsilon"), l.epsilon, p.epsilon);
    p.alpha = c.positive(&at("alpha"), l.alpha, p.alpha);
    if p.epsilon >= 1.0 {
        c.err(
            at("epsilon"),
            format!(
                "must be less than 1 (it is a switch probability floor), got {:?}",
                p.epsilon
            ),
        );
    } else if p.rule == LermanRule::Step && p.epsilon + p.alpha > 1.0 {
        c.err(
            at("alpha"),
            format!(
                "with rule = \"step\" epsilon + alpha is a probability and must be at most 1, got {:?} + {:?}",
                p.epsilon, p.alpha
            ),
        );
    }
}
