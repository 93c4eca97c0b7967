//! The viability kernel on vibly's grid (Heim & Badri-Sproewitz 2019): 180 normalised apex
//! heights x 161 angles of attack = 28,980 state-action pairs, each one apex-to-apex map of
//! the numerical stance, then the pruning; at the `vibly_slip` setting (80 kg, l0 1 m,
//! k 8.2 kN/m, apex 0.85 m at 5.5 m/s), vibly's failure set, on the default rayon pool and on
//! one thread. Target: under 1 s on 2 cores.
//!
//! `cargo bench --bench viability`

use criterion::{criterion_group, criterion_main, Criterion};
use hopsim::apex::viability::{viability, FailureSet, ViabilityGrid};
use hopsim::apex::{linspace, ApexMap};
use hopsim::model::{Apex, Body, Leg};
use hopsim::stance::NumericalStance;

fn kernel(c: &mut Criterion) {
    let body = Body::new(80.0, 1.0);
    let start = Apex {
        height: 0.85,
        speed: body.froude(5.5),
    };
    let leg = Leg {
        k: body.dimensionless_stiffness(8200.0),
        alpha: 36f64.to_radians(),
    };
    let map = ApexMap::new(NumericalStance::default(), leg, start.energy());
    let grid = ViabilityGrid {
        s: linspace(0.1, 0.995, 180),
        alpha: linspace(-10.0, 70.0, 161)
            .into_iter()
            .map(f64::to_radians)
            .collect(),
    };
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut g = c.benchmark_group("viability");
    g.sample_size(10);
    g.bench_function("vibly_grid/pool", |b| {
        b.iter(|| viability(&map, &grid, FailureSet::Vibly, &()))
    });
    g.bench_function("vibly_grid/1thread", |b| {
        b.iter(|| one.install(|| viability(&map, &grid, FailureSet::Vibly, &())))
    });
    g.finish();
}

criterion_group!(benches, kernel);
criterion_main!(benches);
