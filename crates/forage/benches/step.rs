//! Criterion benches: one simulation step at 10^3, 10^4 and 10^5 robots
//! (the scale scenarios, at the dissertation's density), on 1 and 2
//! threads, and the spatial grid alone. Throughput is robot-steps per
//! second (criterion's "elements"). Run: `cargo bench -p forage`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use forage_core::geom::Vec2;
use forage_core::grid::Grid;
use forage_core::rng;
use forage_core::Simulation;
use rand::RngExt;
use std::hint::black_box;
use std::time::Duration;

fn simulation(name: &str, threads: usize) -> Simulation {
    let b = forage_scenario::builtin(name).expect("a built-in scale scenario");
    let sc = forage_scenario::parse_str(b.text, name).expect("it validates");
    let mut sim = Simulation::new(sc).expect("it builds");
    sim.set_threads(threads).expect("threads start");
    // Past the first seconds, where every robot is still at its base.
    for _ in 0..20 {
        sim.step();
    }
    sim
}

fn step(c: &mut Criterion) {
    let mut g = c.benchmark_group("step");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(5))
        .warm_up_time(Duration::from_secs(1));
    for (name, robots) in [
        ("scale-1000", 1_000u64),
        ("scale-10000", 10_000),
        ("scale-100000", 100_000),
    ] {
        g.throughput(Throughput::Elements(robots));
        for threads in [1, 2] {
            let mut sim = simulation(name, threads);
            g.bench_with_input(
                BenchmarkId::new(format!("{threads}-thread"), robots),
                &robots,
                |b, _| b.iter(|| sim.step()),
            );
        }
    }
    g.finish();
}

fn grid(c: &mut Criterion) {
    let mut g = c.benchmark_group("grid");
    for n in [10_000usize, 100_000] {
        // The robots of the scale scenario's density: 6 per 930 m^2.
        let side = (n as f64 * 930.0 / 6.0).sqrt();
        let mut r = rng::stream(1, 99);
        let pts: Vec<(usize, Vec2)> = (0..n)
            .map(|i| (i, Vec2::new(r.random_range(0.0..side), r.random_range(0.0..side))))
            .collect();
        let mut grid = Grid::new(side, side, (side * side / n as f64).sqrt().max(3.4));
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::new("rebuild", n), &n, |b, _| {
            b.iter(|| grid.rebuild(black_box(&pts).iter().copied()))
        });
        grid.rebuild(pts.iter().copied());
        g.bench_with_input(BenchmarkId::new("query-3.4m", n), &n, |b, _| {
            b.iter(|| {
                let mut hits = 0usize;
                for &(_, p) in &pts {
                    grid.for_each_within(p, 3.4, |_, _| hits += 1);
                }
                black_box(hits)
            })
        });
    }
    g.finish();
}

criterion_group!(benches, step, grid);
criterion_main!(benches);
