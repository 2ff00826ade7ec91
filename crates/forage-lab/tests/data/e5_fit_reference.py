"""Makes the shipped E5 fit data sets and their independent reference fits.

Run with numpy and scipy (python3 -m venv v && v/bin/pip install numpy scipy):
    python3 e5_fit_reference.py
writes e5-optimum-37.csv and e5-c-zero.csv beside this file and prints the
reference fit of each (scipy.optimize.least_squares, method "trf", bounds
c >= 0, the best of a grid of starts), the numbers the test
`e5_fit_recovers_the_shipped_data_sets` in tests/e5_fit.rs checks.
"""
import csv
import os

import numpy as np
from scipy.optimize import least_squares

SIZES = [1, 2, 3, 4, 5, 6, 7, 8, 10, 12, 16, 24, 32, 48, 64]
RUNS = 4
HERE = os.path.dirname(os.path.abspath(__file__))


def g(p, n):
    a, b, c = p
    m = n - 1.0
    return a * n / (1.0 + b * m + c * m * m)


def make(name, truth, seed):
    rng = np.random.default_rng(seed)
    rows = []
    for n in SIZES:
        for _ in range(RUNS):
            rows.append((n, g(truth, n) * (1.0 + 0.05 * rng.standard_normal())))
    with open(os.path.join(HERE, name), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["robots", "throughput"])
        for n, y in rows:
            w.writerow([n, repr(float(y))])
    return np.array([r[0] for r in rows], float), np.array([r[1] for r in rows], float)


def fit(n, y):
    best = None
    for b0 in [0.0, 0.05, 0.2, 1.0]:
        for c0 in [0.0, 1e-4, 1e-3, 1e-2, 0.1]:
            r = least_squares(
                lambda p: g(p, n) - y,
                x0=[y[0], b0, c0],
                bounds=([0.0, -1.0 / (max(n) - 1.0) + 1e-9, 0.0], [np.inf, np.inf, np.inf]),
                method="trf",
                x_scale="jac",
                xtol=1e-15,
                ftol=1e-15,
                gtol=1e-15,
                max_nfev=20000,
            )
            sse = float(np.sum(r.fun**2))
            if best is None or sse < best[1]:
                best = (r.x, sse)
    (a, b, c), sse = best
    n_opt = np.sqrt(1.0 + (1.0 - b) / c) if c > 0 and b < 1 else float("inf")
    return a, b, c, sse, n_opt


for name, truth, seed in [
    ("e5-optimum-37.csv", (0.0135, 0.0274, 0.000711), 37),
    ("e5-c-zero.csv", (0.0135, 0.05, 0.0), 2),
]:
    n, y = make(name, truth, seed)
    a, b, c, sse, n_opt = fit(n, y)
    print(f"{name}: a = {a!r}, b = {b!r}, c = {c!r}, SSE = {sse!r}, N_opt = {n_opt!r}")
