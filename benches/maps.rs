//! One apex-to-apex map with each stance model, 32 numerical maps one by one and side by side,
//! and one fixed-point search, at the Seyfarth et al. (2002) setting (80 kg, 1 m, k = 20 kN/m,
//! alpha0 = 68 deg, apex 1 m at 5 m/s). Target: one numerical map within 1.5 µs; the same map
//! with the segmented leg (knee at 170 deg, the same secant stiffness) or a force table within
//! 1.5 times the linear map (`cargo bench --bench maps -- '^map/(numerical|segmented|table)$'`).
//! Run: `cargo bench --bench maps`; the fixed and the retraction map alone:
//! `cargo bench --bench maps -- '^map/numerical(_retraction(_same_touchdown)?)?$'`.

use criterion::{criterion_group, criterion_main, Criterion};
use hopsim::apex::{ApexMap, FixedPointOptions};
use hopsim::integrate::{dop853_step, rkn12_step, Backend, Rhs};
use hopsim::leg::LegPolicy;
use hopsim::model::Leg;
use hopsim::model::{Apex, Body};
use hopsim::reference::{guineafowl, guineafowl_daslip, seyfarth2002};
use hopsim::stance::numerical::SlipRhs;
use hopsim::stance::{
    ApproximateStance, AsymptoticStance, DampedLeg, GeyerStance, NumericalStance, SegmentedLeg,
    TableLeg,
};
use std::hint::black_box;

fn setting() -> (Leg, Apex) {
    let s = seyfarth2002();
    (s.leg, s.start)
}

fn maps(c: &mut Criterion) {
    let (leg, apex) = setting();
    let e = apex.energy();
    let numerical = ApexMap::new(NumericalStance::default(), leg, e);
    c.bench_function("map/numerical", |b| {
        b.iter(|| numerical.next_apex(black_box(&apex)).unwrap())
    });
    // Other leg force laws: the segmented leg, and a table of the linear spring's forces.
    let segmented = ApexMap::new(
        NumericalStance {
            law: SegmentedLeg::default().into(),
            ..NumericalStance::default()
        },
        leg,
        e,
    );
    c.bench_function("map/segmented", |b| {
        b.iter(|| segmented.next_apex(black_box(&apex)).unwrap())
    });
    let points: Vec<(f64, f64)> = (0..=8)
        .map(|i| (0.05 * i as f64, 0.05 * i as f64))
        .collect();
    let table = ApexMap::new(
        NumericalStance {
            law: TableLeg::new(&points).expect("a table").into(),
            ..NumericalStance::default()
        },
        leg,
        e,
    );
    c.bench_function("map/table", |b| {
        b.iter(|| table.next_apex(black_box(&apex)).unwrap())
    });
    // The lossy legs: vibly's damper-actuator leg on its guinea-fowl gait (D = 0.1 s), and
    // the damped, thrusting leg.
    let bird = guineafowl();
    let daslip_map = ApexMap::new(guineafowl_daslip(0.1), bird.leg, bird.energy());
    c.bench_function("map/daslip", |b| {
        b.iter(|| daslip_map.next_apex(black_box(&bird.start)).unwrap())
    });
    let damped = ApexMap::new(
        NumericalStance {
            law: DampedLeg::new(0.3, 0.01).expect("a damped leg").into(),
            ..NumericalStance::default()
        },
        leg,
        e,
    );
    c.bench_function("map/damped", |b| {
        b.iter(|| damped.next_apex(black_box(&apex)).unwrap())
    });
    // The same map with swing-leg retraction at 25 deg/s from alpha_R = 68 deg: the touchdown
    // is a scalar root of the flight instead of a closed form.
    let rate = 25f64.to_radians() * Body::new(80.0, 1.0).time_scale();
    let retraction = numerical.with_policy(LegPolicy::Retraction { rate });
    c.bench_function("map/numerical_retraction", |b| {
        b.iter(|| retraction.next_apex(black_box(&apex)).unwrap())
    });
    // Retraction at the same rate, from the alpha_R that lands at the fixed map's touchdown
    // (angle and time): the same stance, so the difference is the policy's own cost.
    let t_fixed = (2.0 * (apex.height - leg.alpha.cos())).sqrt();
    let same_touchdown = ApexMap::new(
        NumericalStance::default(),
        Leg {
            k: leg.k,
            alpha: leg.alpha + rate * t_fixed,
        },
        e,
    )
    .with_policy(LegPolicy::Retraction { rate });
    c.bench_function("map/numerical_retraction_same_touchdown", |b| {
        b.iter(|| same_touchdown.next_apex(black_box(&apex)).unwrap())
    });
    // The same map with DOP853 instead of the default RKN12(10).
    let dop853 = ApexMap::new(
        NumericalStance {
            backend: Backend::Native,
            ..NumericalStance::default()
        },
        leg,
        e,
    );
    c.bench_function("map/numerical_dop853", |b| {
        b.iter(|| dop853.next_apex(black_box(&apex)).unwrap())
    });
    let via_crate = NumericalStance {
        backend: Backend::OdeSolvers,
        ..NumericalStance::default()
    };
    let via_crate = ApexMap::new(via_crate, leg, e);
    c.bench_function("map/numerical_ode_solvers_driver", |b| {
        b.iter(|| via_crate.next_apex(black_box(&apex)).unwrap())
    });
    // The integrators' unit costs, to compare the map with what its work allows: one
    // right-hand-side evaluation, one DOP853 step (11 evaluations and the stage sums) and one
    // RKN12(10) step (16 evaluations).
    let rhs = SlipRhs {
        k: leg.k,
        law: hopsim::stance::LinearSpring,
    };
    let y = [-0.37, 0.93, 1.6, -0.38];
    c.bench_function("unit/rhs_evaluation", |b| b.iter(|| rhs.rhs(black_box(&y))));
    let f = rhs.rhs(&y);
    c.bench_function("unit/dop853_step", |b| {
        b.iter(|| dop853_step(&rhs, black_box(&y), black_box(&f), black_box(0.06)))
    });
    c.bench_function("unit/rkn12_step", |b| {
        b.iter(|| rkn12_step(&rhs, black_box(&y), black_box(&f), black_box(0.15)))
    });
    let approximate = ApexMap::new(ApproximateStance, leg, e);
    c.bench_function("map/approximate", |b| {
        b.iter(|| approximate.next_apex(black_box(&apex)).unwrap())
    });
    let geyer = ApexMap::new(GeyerStance, leg, e);
    c.bench_function("map/geyer", |b| {
        b.iter(|| geyer.next_apex(black_box(&apex)).unwrap())
    });
    let asymptotic = ApexMap::new(AsymptoticStance, leg, e);
    c.bench_function("map/asymptotic", |b| {
        b.iter(|| asymptotic.next_apex(black_box(&apex)).unwrap())
    });
    // 32 apex heights over the admissible range: one map at a time, and all 32 together with
    // the stances integrated side by side (the same results).
    let (lo, hi) = numerical.range().unwrap();
    let ys: Vec<f64> = (0..32)
        .map(|i| lo + (hi - lo) * ((i as f64 + 0.5) / 32.0).powi(2))
        .collect();
    c.bench_function("map/numerical_x32/one_by_one", |b| {
        b.iter(|| {
            black_box(&ys)
                .iter()
                .map(|&y| numerical.next_height(y))
                .collect::<Vec<_>>()
        })
    });
    c.bench_function("map/numerical_x32/side_by_side", |b| {
        b.iter(|| numerical.next_heights(black_box(&ys)))
    });
    for scan_points in [64, 32] {
        let opts = FixedPointOptions {
            scan_points,
            ..FixedPointOptions::default()
        };
        c.bench_function(&format!("fixed_points/numerical/scan{scan_points}"), |b| {
            b.iter(|| black_box(&numerical).fixed_points(&opts))
        });
    }
}

criterion_group!(benches, maps);
criterion_main!(benches);
