//! vibly's damping study with the damper-actuator leg (Heim, Millard, Le Mouel &
//! Badri-Sproewitz 2020) on its first guinea-fowl fit: the two-dimensional viability kernel on
//! 91 apex heights (0.05-0.5 m) x 101 speeds (0-10 m/s) x 91 landing angles (0-90 deg) =
//! 836,381 transitions, vibly's failure set, on the default rayon pool. Targets on 2 cores:
//! one damping value (D = 0.1 s) under 10 s, all 21 of the study under 2 minutes.
//!
//! `cargo bench --bench damping_study -- one_damping` (about a minute);
//! `cargo bench --bench damping_study -- all_21` (ten runs of the study: about 15 minutes).
//! vibly's own step (scipy's solve_ivp with vibly's settings) takes about 60 ms per
//! transition on one core here (`scripts/peer/daslip/daslip_timing.py`, 300 transitions of the
//! same grid): 14 hours for one damping value on one core.

use criterion::{criterion_group, criterion_main, Criterion, SamplingMode};
use hopsim::apex::viability::FailureSet;
use hopsim::apex::viability2d::{viability2, Grid2};
use hopsim::apex::{linspace, ApexMap};
use hopsim::reference::{guineafowl, guineafowl_daslip};
use hopsim::stance::NumericalStance;
use std::hint::black_box;
use std::time::Duration;

/// The guinea fowl's map with damping `d_s` seconds.
fn map(d_s: f64) -> ApexMap<NumericalStance> {
    let s = guineafowl();
    ApexMap::new(guineafowl_daslip(d_s), s.leg, s.energy())
}

fn grid() -> Grid2 {
    let b = guineafowl().body;
    Grid2 {
        heights: linspace(0.05, 0.5, 91)
            .into_iter()
            .map(|h| h / b.leg_length_m)
            .collect(),
        speeds: linspace(0.0, 10.0, 101)
            .into_iter()
            .map(|v| b.froude(v))
            .collect(),
        alpha: linspace(0.0, 90.0, 91)
            .into_iter()
            .map(f64::to_radians)
            .collect(),
    }
}

/// The study's damping values: 0.001, 0.005 and 0.01 to 0.19 s in steps of 0.01.
fn dampings() -> Vec<f64> {
    let mut d = vec![0.001, 0.005];
    d.extend((1..=19).map(|i| i as f64 / 100.0));
    d
}

fn study(c: &mut Criterion) {
    let g = grid();
    assert_eq!(g.pairs(), 836_381);
    let mut group = c.benchmark_group("damping_study");
    group.sample_size(10);
    group.warm_up_time(Duration::from_millis(1));
    group.measurement_time(Duration::from_secs(40));
    let one = map(0.1);
    group.bench_function("one_damping", |b| {
        b.iter(|| viability2(&one, black_box(&g), FailureSet::Vibly, &()))
    });
    let maps: Vec<_> = dampings().into_iter().map(map).collect();
    assert_eq!(maps.len(), 21);
    // One study per sample (not criterion's growing iteration counts).
    group.sampling_mode(SamplingMode::Flat);
    group.measurement_time(Duration::from_secs(600));
    group.bench_function("all_21", |b| {
        b.iter(|| {
            maps.iter()
                .map(|m| viability2(m, black_box(&g), FailureSet::Vibly, &()).mean_measure())
                .collect::<Vec<_>>()
        })
    });
    group.finish();
}

criterion_group!(benches, study);
criterion_main!(benches);
