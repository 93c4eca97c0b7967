//! Continuation and the minimum self-stable speed at the Seyfarth et al. (2002) setting (80 kg,
//! 1 m, k = 20 kN/m, alpha0 = 68 deg, start apex 1 m), numerical stance:
//! - `continuation/speed_3_8`: the branches of fixed points of `P_e` followed in the start apex
//!   speed across 3 to 8 m/s, with the fold and the flip located (target < 50 ms);
//! - `min_speed/101x101`: the min-speed chart, k 5-50 kN/m x alpha0 50-80 deg, 1 to 15 m/s, on
//!   the default rayon pool (target < 30 s on 2 cores).
//!
//! Run: `cargo bench --bench stability` (the chart alone with `-- min_speed`; `-- --quick` for
//! a single short sample).

use criterion::{criterion_group, criterion_main, Criterion};
use hopsim::apex::continuation::{continuation, ContinuationOptions, Family, Param};
use hopsim::apex::{linspace, sweep, ApexMap, Grid, MinSpeedMeasure, SweepOptions};
use hopsim::model::alpha_from_horizontal_deg;
use hopsim::reference::seyfarth2002;
use hopsim::stance::NumericalStance;
use std::hint::black_box;

fn continuation_in_speed(c: &mut Criterion) {
    let s = seyfarth2002();
    let map = ApexMap::new(NumericalStance::default(), s.leg, s.energy());
    let family = Family::new(map, Param::ApexSpeed, &s.body, s.start.height);
    let opts = ContinuationOptions::default();
    c.bench_function("continuation/speed_3_8", |b| {
        b.iter(|| continuation(black_box(&family), (3.0, 8.0), &opts))
    });
}

fn min_speed_chart(c: &mut Criterion) {
    let s = seyfarth2002();
    let grid = Grid::new(
        linspace(5.0, 50.0, 101)
            .into_iter()
            .map(|k| s.body.dimensionless_stiffness(1e3 * k))
            .collect(),
        linspace(50.0, 80.0, 101)
            .into_iter()
            .map(alpha_from_horizontal_deg)
            .collect(),
    );
    let measure = MinSpeedMeasure::new(&s.body, MinSpeedMeasure::DEFAULT_SPEED_RANGE_M_S);
    let opts = SweepOptions::new(s.start);
    let model = NumericalStance::default();
    let mut g = c.benchmark_group("min_speed");
    g.sample_size(10);
    g.bench_function("101x101", |b| {
        b.iter(|| sweep(model, &grid, &opts, &measure, &()))
    });
    g.finish();
}

criterion_group!(benches, continuation_in_speed, min_speed_chart);
criterion_main!(benches);
