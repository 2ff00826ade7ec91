//! The joint strategies' solvers on random instances (Gerkey & Mataric
//! 2004): the Hungarian method equals brute force; the greedy auction
//! reaches at least half the optimum; Bertsekas's auction with integer
//! benefits and epsilon < 1/n is optimal, and within n * epsilon otherwise.

use forage_core::assignment::{bertsekas, greedy, hungarian, Arc, Problem};
use proptest::prelude::*;

/// The best total benefit by trying every assignment (persons may stay idle).
fn brute_force(p: &Problem) -> f64 {
    fn go(p: &Problem, person: usize, used: &mut Vec<bool>) -> f64 {
        if person == p.persons {
            return 0.0;
        }
        let mut best = go(p, person + 1, used);
        for e in p.arcs.iter().filter(|e| e.person == person && e.benefit > 0.0) {
            if !used[e.object] {
                used[e.object] = true;
                best = best.max(e.benefit + go(p, person + 1, used));
                used[e.object] = false;
            }
        }
        best
    }
    go(p, 0, &mut vec![false; p.objects])
}

/// Random instances: up to 6 persons and 6 objects, each pair an arc with
/// probability ~2/3, integer benefits in -5..=30 (some not worth taking).
fn instance() -> impl Strategy<Value = Problem> {
    (1usize..=6, 1usize..=6).prop_flat_map(|(n, m)| {
        proptest::collection::vec(proptest::option::weighted(0.67, -5i32..=30), n * m).prop_map(
            move |cells| Problem {
                persons: n,
                objects: m,
                arcs: cells
                    .iter()
                    .enumerate()
                    .filter_map(|(i, b)| {
                        b.map(|b| Arc {
                            person: i / m,
                            object: i % m,
                            benefit: b as f64,
                        })
                    })
                    .collect(),
            },
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn hungarian_equals_brute_force(p in instance()) {
        let a = hungarian(&p);
        let v = p.value(&a);
        prop_assert!(v.is_some(), "not a valid assignment: {a:?}");
        prop_assert_eq!(v.unwrap(), brute_force(&p));
    }

    #[test]
    fn greedy_reaches_at_least_half_the_optimum(p in instance()) {
        let a = greedy(&p);
        let v = p.value(&a);
        prop_assert!(v.is_some(), "not a valid assignment: {a:?}");
        let opt = brute_force(&p);
        prop_assert!(v.unwrap() >= opt / 2.0 - 1e-9, "greedy {} < optimum {opt} / 2", v.unwrap());
        prop_assert!(v.unwrap() <= opt + 1e-9);
    }

    #[test]
    fn bertsekas_is_optimal_with_epsilon_below_one_over_n(p in instance()) {
        let eps = 0.99 / p.persons as f64;
        let (a, bids) = bertsekas(&p, eps);
        let v = p.value(&a);
        prop_assert!(v.is_some(), "not a valid assignment: {a:?}");
        prop_assert_eq!(v.unwrap(), brute_force(&p));
        // Every assigned person bid at least once.
        for (i, o) in a.iter().enumerate() {
            prop_assert!(o.is_none() || bids[i] >= 1);
        }
    }

    #[test]
    fn bertsekas_is_within_n_epsilon_for_any_epsilon(p in instance(), eps in 0.05f64..8.0) {
        let (a, _) = bertsekas(&p, eps);
        let v = p.value(&a);
        prop_assert!(v.is_some(), "not a valid assignment: {a:?}");
        let opt = brute_force(&p);
        prop_assert!(v.unwrap() >= opt - p.persons as f64 * eps - 1e-9,
            "auction {} below optimum {opt} - n eps {}", v.unwrap(), p.persons as f64 * eps);
        prop_assert!(v.unwrap() <= opt + 1e-9);
    }
}

/// Real-valued benefits (distances), larger instances: Hungarian is never
/// beaten by the greedy auction or Bertsekas's, and Bertsekas is within n eps.
#[test]
fn hungarian_bounds_the_auctions_on_larger_real_instances() {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    for _ in 0..50 {
        let (n, m) = (rng.random_range(5..40), rng.random_range(5..40));
        let mut arcs = Vec::new();
        for person in 0..n {
            for object in 0..m {
                if rng.random::<f64>() < 0.3 {
                    arcs.push(Arc {
                        person,
                        object,
                        benefit: 100.0 - rng.random::<f64>() * 60.0,
                    });
                }
            }
        }
        let p = Problem {
            persons: n,
            objects: m,
            arcs,
        };
        let opt = p.value(&hungarian(&p)).unwrap();
        let g = p.value(&greedy(&p)).unwrap();
        let eps = 0.01;
        let b = p.value(&bertsekas(&p, eps).0).unwrap();
        assert!(g <= opt + 1e-9 && g >= opt / 2.0, "greedy {g} vs {opt}");
        assert!(
            b <= opt + 1e-9 && b >= opt - n as f64 * eps - 1e-9,
            "bertsekas {b} vs {opt}"
        );
    }
}
