//! 201 x 201 stability charts at the Seyfarth et al. (2002) setting (80 kg, 1 m, start apex
//! 1 m at 5 m/s), k 5-50 kN/m x alpha0 50-80 deg, numerical stance: steps survived (24) and
//! fixed points (32 scan points per cell and the edge refinement, about 55 evaluations of P_e),
//! on the default rayon pool and on a 1-thread pool (for the speed-up). Targets on the 2-core
//! machine: steps 0.2 s, fixed points 1 s, speed-up 1.9 (figures in the README's Speed).
//!
//! With `sample_size(10)` a full run takes several minutes; `-- --quick` less; a filtered
//! run: `cargo bench --bench sweeps -- steps`.

use criterion::{criterion_group, criterion_main, Criterion};
use hopsim::apex::measure::CriterionMeasure;
use hopsim::apex::{linspace, sweep, Criterion as Chart, Grid, SweepOptions};
use hopsim::model::{alpha_from_horizontal_deg, Body};
use hopsim::reference::seyfarth2002;
use hopsim::stance::NumericalStance;

fn grid(n: usize) -> Grid {
    let body = Body::new(80.0, 1.0);
    let ks = linspace(5e3, 50e3, n)
        .into_iter()
        .map(|k| body.dimensionless_stiffness(k))
        .collect();
    let alphas = linspace(50.0, 80.0, n)
        .into_iter()
        .map(alpha_from_horizontal_deg)
        .collect();
    Grid::new(ks, alphas)
}

fn sweeps(c: &mut Criterion) {
    let start = seyfarth2002().start;
    let grid = grid(201);
    let model = NumericalStance::default();
    let opts = SweepOptions::new(start);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut g = c.benchmark_group("sweep201");
    g.sample_size(10);
    for chart in [Chart::Steps, Chart::FixedPoints] {
        let measure = CriterionMeasure::new(chart, 24);
        g.bench_function(format!("{}/pool", chart.name()), |b| {
            b.iter(|| sweep(model, &grid, &opts, &measure, &()))
        });
        g.bench_function(format!("{}/1thread", chart.name()), |b| {
            b.iter(|| one.install(|| sweep(model, &grid, &opts, &measure, &())))
        });
    }
    g.finish();
}

criterion_group!(benches, sweeps);
criterion_main!(benches);
