//! The bipedal spring-mass model (Geyer, Seyfarth & Blickhan 2006) at 80 kg, l0 = 1 m,
//! 820 J:
//! - `bipedal/walking_map`: one VLO-to-VLO step of the stable walking gait (k = 14 kN/m,
//!   alpha0 = 70 deg) from its fixed point, default tolerances (1e-10): single support, the
//!   swing leg's touchdown, double support, the trailing leg's take-off, single support to the
//!   VLO; the force peaks taken at the accepted steps (the map's setting);
//! - `bipedal/walking_step_exact_peaks`: the same step with each force peak located inside
//!   the integrator's steps (the setting of runs);
//! - `bipedal/chart_101x101`: the walking chart over k 5-30 kN/m x alpha0 62-76 deg (101 x
//!   101 models), each cell the fixed points of the VLO map on the energy level (a scan of 48
//!   VLO heights, Newton from each sign change, the eigenvalues at tolerance 1e-12), on the
//!   default rayon pool.
//!
//! Run: `cargo bench --bench bipedal` (the chart alone: `-- chart`; a few minutes in all).

use criterion::{criterion_group, criterion_main, Criterion, SamplingMode};
use hopsim_analysis::apex::linspace;
use hopsim_analysis::bipedal::{chart, fixed_points, SearchOptions};
use hopsim_core::bipedal::{Biped, BipedSettings, Gait, Section, SectionMap};
use hopsim_core::stance::LegLaw;
use std::hint::black_box;
use std::time::Duration;

const MASS: f64 = 80.0;
const G: f64 = 9.81;

/// The model at `k_kn` kN/m and `alpha0_deg` from the horizontal.
fn walker(k_kn: f64, alpha0_deg: f64) -> Biped {
    Biped::new(
        LegLaw::default(),
        1e3 * k_kn / (MASS * G),
        (90.0 - alpha0_deg).to_radians(),
    )
    .expect("a model")
}

fn energy() -> f64 {
    820.0 / (MASS * G)
}

fn walking_map(c: &mut Criterion) {
    let b = walker(14.0, 70.0);
    let e = energy();
    let fp = fixed_points(&b, e, &SearchOptions::default())
        .into_iter()
        .find(|p| p.gait == Gait::Walking && p.stable)
        .expect("the stable walking gait");
    let map = SectionMap {
        biped: b.with_settings(BipedSettings {
            exact_peaks: false,
            ..b.settings
        }),
        section: Section::Vlo,
        energy: e,
    };
    c.bench_function("bipedal/walking_map", |bench| {
        bench.iter(|| map.next(black_box(fp.vlo)).expect("a step"))
    });
    let exact = SectionMap { biped: b, ..map };
    c.bench_function("bipedal/walking_step_exact_peaks", |bench| {
        bench.iter(|| exact.next(black_box(fp.vlo)).expect("a step"))
    });
}

fn walking_chart(c: &mut Criterion) {
    let e = energy();
    let cells: Vec<(Biped, f64)> = linspace(5.0, 30.0, 101)
        .into_iter()
        .flat_map(|k| {
            linspace(62.0, 76.0, 101)
                .into_iter()
                .map(move |a0| (walker(k, a0), e))
        })
        .collect();
    assert_eq!(cells.len(), 101 * 101);
    let opts = SearchOptions::default();
    let mut group = c.benchmark_group("bipedal");
    group.sample_size(10);
    group.warm_up_time(Duration::from_millis(1));
    group.measurement_time(Duration::from_secs(60));
    // One chart per sample.
    group.sampling_mode(SamplingMode::Flat);
    group.bench_function("chart_101x101", |bench| {
        bench.iter(|| chart(black_box(&cells), &opts, &()))
    });
    group.finish();
}

criterion_group!(benches, walking_map, walking_chart);
criterion_main!(benches);
