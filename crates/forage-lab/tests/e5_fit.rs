//! E5's G(N) fit on the two data sets shipped in tests/data, against
//! independent fits: `tests/data/e5_fit_reference.py` made both sets
//! (G(N) = aN / (1 + b(N-1) + c(N-1)^2) at team sizes 1-64, four runs per
//! size, 5 % Gaussian noise, numpy default_rng seeds 37 and 2) and fitted
//! them with scipy.optimize.least_squares (method "trf", bounds c >= 0,
//! the best of 20 starts). One has its optimum near 37 (true a, b, c =
//! 0.0135, 0.0274, 0.000711: N_opt = 37.0); the other a true c = 0 (0.0135,
//! 0.05, 0), where the best fit lies on the boundary.

use forage_lab::analysis::stats::{bootstrap_gn, fit_gn, fit_gn_at, Precision, Resample};

fn points(name: &str) -> Vec<(f64, f64)> {
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let (n, g) = l.split_once(',').unwrap();
            (n.parse().unwrap(), g.parse().unwrap())
        })
        .collect()
}

fn close(got: f64, want: f64, rel: f64, what: &str) {
    assert!(
        (got - want).abs() <= rel * want.abs(),
        "{what}: got {got}, want {want} (relative tolerance {rel})"
    );
}

#[test]
fn e5_fit_recovers_the_shipped_data_sets() {
    // scipy: a = 0.013166222112799478, b = 0.02309659977893568,
    // c = 0.0007946108558428445, SSE = 0.0019078556720460548,
    // N_opt = 35.077216142137395.
    let f = fit_gn(&points("e5-optimum-37.csv")).unwrap();
    close(f.a, 0.013166222112799478, 1e-5, "a");
    close(f.b, 0.02309659977893568, 1e-3, "b");
    close(f.c, 0.0007946108558428445, 1e-4, "c");
    close(f.n_opt, 35.077216142137395, 1e-4, "N_opt");
    // Never worse than the reference, and no better than rounding allows.
    assert!(f.sse <= 0.0019078556720460548 * (1.0 + 1e-9), "{f:?}");
    close(f.sse, 0.0019078556720460548, 1e-8, "SSE");
    // The bootstrap's coarse search finds the same optimum to a few digits.
    let g = fit_gn_at(&points("e5-optimum-37.csv"), Precision::Coarse).unwrap();
    close(g.n_opt, f.n_opt, 1e-3, "coarse N_opt");
    close(g.sse, f.sse, 1e-6, "coarse SSE");
    // The known optimum 37 lies in the bootstrap interval, which is finite.
    let groups = by_size(&points("e5-optimum-37.csv"));
    let ci = bootstrap_gn(&groups, Resample::Independent, 200, 0.95, 1).unwrap();
    assert!(
        ci.n_opt_lo < 37.0 && 37.0 < ci.n_opt_hi && ci.n_opt_hi < 64.0,
        "{ci:?}"
    );

    // scipy: a = 0.013336978041410897, b = 0.04796148832317521,
    // c = 6.7e-30 (on the bound), SSE = 0.0020694603587114685.
    let f = fit_gn(&points("e5-c-zero.csv")).unwrap();
    assert_eq!(f.c, 0.0, "{f:?}");
    assert!(f.n_opt.is_infinite());
    assert_eq!(
        fit_gn_at(&points("e5-c-zero.csv"), Precision::Coarse).unwrap().c,
        0.0
    );
    close(f.a, 0.013336978041410897, 1e-6, "a");
    close(f.b, 0.04796148832317521, 1e-5, "b");
    assert!(f.sse <= 0.0020694603587114685 * (1.0 + 1e-9), "{f:?}");
    close(f.sse, 0.0020694603587114685, 1e-8, "SSE");
}

fn by_size(points: &[(f64, f64)]) -> Vec<(f64, Vec<f64>)> {
    let mut out: Vec<(f64, Vec<f64>)> = Vec::new();
    for &(n, g) in points {
        match out.iter_mut().find(|x| x.0 == n) {
            Some(x) => x.1.push(g),
            None => out.push((n, vec![g])),
        }
    }
    out
}
