//! Continuation of fixed points, the minimum self-stable speed and the full-state fixed points
//! against independent computations: brute-force scans of the fixed points on fine parameter
//! grids, bisection on "P_e has a stable fixed point", the extremum of `P_e(y) - y` at a fold,
//! a grazing touchdown's return at a boundary, a long run from the start apex, and the 1-D
//! slopes for the full-state eigenvalues of an energy-conserving stance.

use hopsim::apex::continuation::{
    continuation, Continuation, ContinuationOptions, EventKind, Family, Param,
};
use hopsim::apex::full_state::{self, FullStateOptions};
use hopsim::apex::{
    linspace, sweep, ApexMap, FixedPointOptions, FixedPointsMeasure, FullStateMeasure, Grid,
    Measure, MinSpeedMeasure, SweepOptions,
};
use hopsim::model::{alpha_from_horizontal_deg, Apex, Leg};
use hopsim::reference::{seyfarth2002, Setting};
use hopsim::stance::{Dynamics, NumericalStance, Stance};

fn map(d: Dynamics, s: &Setting) -> ApexMap<Stance> {
    ApexMap::new(
        Stance::new(d, NumericalStance::default()),
        s.leg,
        s.energy(),
    )
}

/// The continuation of the Seyfarth runner's fixed points in the start apex speed, m/s.
fn in_speed(d: Dynamics, range: (f64, f64)) -> Continuation {
    let s = seyfarth2002();
    let family = Family::new(map(d, &s), Param::ApexSpeed, &s.body, s.start.height);
    continuation(&family, range, &ContinuationOptions::default())
}

/// The map of the Seyfarth runner from a 1 m apex at `v` m/s.
fn at_speed(d: Dynamics, v: f64) -> ApexMap<Stance> {
    let s = seyfarth2002();
    let e = Apex {
        height: 1.0,
        speed: s.body.froude(v),
    }
    .energy();
    map(d, &s).at_energy(e)
}

fn event(c: &Continuation, kind: EventKind) -> f64 {
    let e: Vec<_> = c.events.iter().filter(|e| e.kind == kind).collect();
    assert_eq!(e.len(), 1, "{kind}: {:?}", c.events);
    e[0].param
}

/// Bisection of `pred` on `[a, b]` (`pred(a) != pred(b)`) to `tol`.
fn bisect(mut a: f64, mut b: f64, tol: f64, pred: impl Fn(f64) -> bool) -> f64 {
    let pa = pred(a);
    assert_ne!(pa, pred(b), "no change of the predicate on [{a}, {b}]");
    while (b - a).abs() > tol {
        let m = 0.5 * (a + b);
        if pred(m) == pa {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

fn has_stable(d: Dynamics, v: f64) -> bool {
    let opts = FixedPointOptions {
        scan_points: 512,
        ..Default::default()
    };
    at_speed(d, v).fixed_points(&opts).has_stable()
}

/// The smallest `P_e(y) - y` on `[a, b]` by golden-section search (one minimum there).
fn min_of_g(map: &ApexMap<Stance>, (mut a, mut b): (f64, f64)) -> f64 {
    let g = |y: f64| map.next_height(y).unwrap() - y;
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    while b - a > 1e-9 {
        if g(c) < g(d) {
            b = d;
        } else {
            a = c;
        }
        c = b - r * (b - a);
        d = a + r * (b - a);
    }
    g(0.5 * (a + b))
}

#[test]
fn seyfarth_fold_and_flip_agree_with_scans_and_bisection() {
    // Measured: fold at 4.4601794 m/s (y* = 1.01441 m), flip at 5.5030933 m/s (0.93353 m).
    let c = in_speed(Dynamics::Numerical, (3.0, 8.0));
    let fold = event(&c, EventKind::Fold);
    let flip = event(&c, EventKind::Flip);
    let fold_y = c
        .events
        .iter()
        .find(|e| e.kind == EventKind::Fold)
        .unwrap()
        .apex_height;
    eprintln!(
        "continuation: fold {fold}, flip {flip}; {} evaluations",
        c.evaluations
    );

    // 1. Brute force on grids of 0.002 m/s (fixed in advance, from a coarse look: fold in
    //    4.4-4.5 m/s, flip in 5.45-5.55 m/s): the fixed points at every speed (a fine search);
    //    the flip where the slope of the lower fixed point passes -1 (linear interpolation),
    //    the fold between the last speed without and the first with the pair born there.
    let opts = FixedPointOptions {
        scan_points: 512,
        ..Default::default()
    };
    let lower_slope = |v: f64| {
        let r = at_speed(Dynamics::Numerical, v).fixed_points(&opts);
        r.fixed_points[0].slope
    };
    let vs = linspace(5.45, 5.55, 51);
    let slopes: Vec<f64> = vs.iter().map(|&v| lower_slope(v)).collect();
    let i = slopes
        .windows(2)
        .position(|w| w[0] > -1.0 && w[1] <= -1.0)
        .unwrap();
    let flip_scan = vs[i] + (vs[i + 1] - vs[i]) * (-1.0 - slopes[i]) / (slopes[i + 1] - slopes[i]);
    let near_fold = |v: f64| {
        let r = at_speed(Dynamics::Numerical, v).fixed_points(&opts);
        r.fixed_points
            .iter()
            .filter(|p| (p.apex_height - fold_y).abs() < 0.05)
            .count()
    };
    let vs = linspace(4.4, 4.5, 51);
    let counts: Vec<usize> = vs.iter().map(|&v| near_fold(v)).collect();
    let j = counts.iter().position(|&n| n == 2).unwrap();
    assert!(j > 0 && counts[..j].iter().all(|&n| n == 0), "{counts:?}");
    eprintln!("scan: fold in [{}, {}], flip {flip_scan}", vs[j - 1], vs[j]);
    assert!((flip - flip_scan).abs() < 1e-4, "{flip} vs {flip_scan}");
    assert!(vs[j - 1] < fold && fold < vs[j]);

    // 2. The fold is where the smallest P_e(y) - y near the fold height reaches 0 (the double
    //    root; between the two fixed points born there P_e(y) < y): golden-section search in
    //    y, bisection in the speed.
    let window = (fold_y - 0.03, fold_y + 0.03);
    let fold_max = bisect(4.4, 4.5, 1e-8, |v| {
        min_of_g(&at_speed(Dynamics::Numerical, v), window) > 0.0
    });
    eprintln!("extremum of g: fold {fold_max}");
    assert!((fold - fold_max).abs() < 1e-4, "{fold} vs {fold_max}");

    // 3. Bisection on "P_e has a stable fixed point" at both ends of the band.
    let lo = bisect(4.4, 4.5, 1e-7, |v| has_stable(Dynamics::Numerical, v));
    let hi = bisect(5.45, 5.55, 1e-7, |v| has_stable(Dynamics::Numerical, v));
    eprintln!("has a stable fixed point: from {lo} to {hi}");
    assert!((fold - lo).abs() < 1e-4, "{fold} vs {lo}");
    assert!((flip - hi).abs() < 1e-4, "{flip} vs {hi}");
    assert_eq!(c.stable_param_range(), Some((fold, flip)));
}

#[test]
fn seyfarth_band_contains_5_m_s_and_a_run_at_5_m_s_converges_to_0_9403() {
    let c = in_speed(Dynamics::Numerical, (3.0, 8.0));
    let (lo, hi) = c.stable_param_range().unwrap();
    assert!(lo < 5.0 && 5.0 < hi, "{lo} .. {hi}");
    // The run from the 1 m apex at 5 m/s settles on the stable fixed point, 0.9403 m.
    let s = seyfarth2002();
    let m = map(Dynamics::Numerical, &s);
    let orbit = m.orbit(s.start, 400);
    assert_eq!(orbit.failure, None);
    let last = orbit.apexes.last().unwrap().height;
    assert!((last - 0.9403).abs() < 5e-5, "{last}");
    // The stable branch passes there at 5 m/s (between two of its points).
    let b = &c.branches[0].points;
    let k = b
        .windows(2)
        .position(|w| w[0].stable && w[1].stable && (w[0].param - 5.0) * (w[1].param - 5.0) <= 0.0)
        .unwrap();
    let (p, q) = (b[k], b[k + 1]);
    let y = p.apex_height + (q.apex_height - p.apex_height) * (5.0 - p.param) / (q.param - p.param);
    assert!((y - last).abs() < 2e-3, "{y} vs {last}");
}

#[test]
fn every_point_of_every_branch_is_a_fixed_point_for_every_dynamics() {
    for &d in Dynamics::ALL {
        let c = in_speed(d, (3.0, 8.0));
        assert!(!c.branches.is_empty(), "{d}");
        let mut stable_points = 0;
        for b in &c.branches {
            for p in &b.points {
                let m = at_speed(d, p.param);
                let g = m.next_height(p.apex_height).map(|n| n - p.apex_height);
                match g {
                    Ok(g) => assert!(g.abs() < 1e-8, "{d}: {p:?}: g = {g}"),
                    // At a boundary the map is undefined within a hair of the point.
                    Err(_) => assert_eq!(p.event, Some(EventKind::Boundary), "{d}: {p:?}"),
                }
                if p.slope.abs() < 10.0 && p.event.is_none() {
                    // The slope against central differences in y (Richardson from h and h/2,
                    // h = 1e-5 or 1 % of the height above the touchdown height; accuracy 1e-4),
                    // where it decides stability (not next to a grazing touchdown, where it
                    // diverges).
                    let h = 1e-5f64.min(0.01 * (p.apex_height - m.leg().alpha.cos()));
                    let diff = |h: f64| {
                        let a = m.next_height(p.apex_height + h).ok()?;
                        let b = m.next_height(p.apex_height - h).ok()?;
                        Some((a - b) / (2.0 * h))
                    };
                    if let (Some(d1), Some(d2)) = (diff(h), diff(0.5 * h)) {
                        let cd = (4.0 * d2 - d1) / 3.0;
                        let tol = 1e-4 * p.slope.abs().max(1.0) + 1e-10 / h;
                        assert!((cd - p.slope).abs() < tol, "{d}: {p:?}: {cd}");
                    }
                }
                stable_points += p.stable as usize;
            }
        }
        eprintln!(
            "{d}: {} events, {} stable points",
            c.events.len(),
            stable_points
        );
        for e in &c.events {
            if e.kind != EventKind::Boundary {
                let level = if e.kind == EventKind::Fold { 1.0 } else { -1.0 };
                assert!((e.slope - level).abs() < 1e-6, "{d}: {e:?}");
            }
        }
    }
}

#[test]
fn boundary_is_where_a_grazing_touchdown_returns_to_its_height() {
    // The approximate stance's only branch ends as the fixed point reaches the touchdown
    // height: independently, the speed where P_e(cos(alpha) + eps) = cos(alpha) + eps for eps =
    // 1e-14 (it moves as sqrt(eps): 4e-6 m/s at 1e-12, so about 4e-7 m/s off the limit).
    let c = in_speed(Dynamics::Approximate, (3.0, 8.0));
    let b = event(&c, EventKind::Boundary);
    let s = seyfarth2002();
    let y = s.leg.alpha.cos() + 1e-14;
    let v = bisect(3.0, 3.4, 1e-10, |v| {
        at_speed(Dynamics::Approximate, v)
            .next_height(y)
            .is_ok_and(|p| p > y)
    });
    eprintln!("boundary {b}, grazing return {v}");
    assert!((b - v).abs() < 1e-5, "{b} vs {v}");
    // The located point is at the touchdown height.
    let e = c
        .events
        .iter()
        .find(|e| e.kind == EventKind::Boundary)
        .unwrap();
    assert!((e.apex_height - s.leg.alpha.cos()).abs() < 1e-9);
}

#[test]
fn the_parameters_in_other_units_give_the_same_events() {
    // alpha0 (deg from horizontal) against alpha (rad from vertical), k (kN/m) against K:
    // each event of one is the same event of the other, converted, to 1e-6 (relative).
    let s = seyfarth2002();
    let m = map(Dynamics::Numerical, &s);
    let opts = ContinuationOptions::default();
    let run = |p: Param, r: (f64, f64)| {
        continuation(&Family::new(m, p, &s.body, s.start.height), r, &opts)
    };
    let deg = run(Param::Alpha0Deg, (55.0, 80.0));
    let rad = run(Param::AlphaRad, (10f64.to_radians(), 35f64.to_radians()));
    let kn = run(Param::KKn, (5.0, 50.0));
    let big_k = run(
        Param::BigK,
        (
            s.body.dimensionless_stiffness(5e3),
            s.body.dimensionless_stiffness(50e3),
        ),
    );
    fn k_of(k_kn: f64) -> f64 {
        seyfarth2002().body.dimensionless_stiffness(1e3 * k_kn)
    }
    /// Two continuations and the conversion of the first one's parameter to the second's.
    type Pair<'a> = (&'a Continuation, &'a Continuation, fn(f64) -> f64);
    let pairs: [Pair; 2] = [(&deg, &rad, alpha_from_horizontal_deg), (&kn, &big_k, k_of)];
    for (a, b, to_b) in pairs {
        for kind in [EventKind::Fold, EventKind::Flip, EventKind::Boundary] {
            let (x, y) = (event(a, kind), event(b, kind));
            eprintln!("{kind}: {x} -> {}, {y}", to_b(x));
            assert!((to_b(x) - y).abs() < 1e-6 * y.abs(), "{kind}: {x} vs {y}");
        }
    }
    // The Seyfarth setting (68 deg, 20 kN/m) is inside both stable bands.
    let (lo, hi) = deg.stable_param_range().unwrap();
    assert!(lo < 68.0 && 68.0 < hi);
    let (lo, hi) = kn.stable_param_range().unwrap();
    assert!(lo < 20.0 && 20.0 < hi);
    // Bisection on "has a stable fixed point" in the angle, at the fold end of the band.
    let fold = event(&deg, EventKind::Fold);
    let stable_at = |a0: f64| {
        let leg = Leg {
            alpha: alpha_from_horizontal_deg(a0),
            ..s.leg
        };
        m.with_leg(leg)
            .fixed_points(&FixedPointOptions {
                scan_points: 512,
                ..Default::default()
            })
            .has_stable()
    };
    let edge = bisect(fold - 0.05, fold + 0.05, 1e-7, stable_at);
    assert!((fold - edge).abs() < 1e-4, "{fold} vs {edge}");
}

#[test]
fn min_speed_agrees_with_the_continuation_on_every_cell_and_thread_count() {
    let s = seyfarth2002();
    let grid = Grid::new(
        linspace(15.0, 25.0, 3)
            .into_iter()
            .map(|k| s.body.dimensionless_stiffness(1e3 * k))
            .collect(),
        linspace(64.0, 70.0, 3)
            .into_iter()
            .map(alpha_from_horizontal_deg)
            .collect(),
    );
    let measure = MinSpeedMeasure::new(&s.body, (1.0, 15.0));
    let model = Stance::new(Dynamics::Numerical, NumericalStance::default());
    let opts = SweepOptions::new(s.start);
    let on = |n: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap();
        pool.install(|| sweep(model, &grid, &opts, &measure, &()))
    };
    let (one, two) = (on(1), on(2));
    assert_eq!(one, two);
    let mut stable = 0;
    for (cell, leg) in one.cells.iter().zip(grid.legs()) {
        // The cell is the stable range of the continuation with the measure's settings...
        let m = ApexMap::new(model, leg, s.energy());
        let family = Family::new(m, Param::ApexSpeed, &s.body, s.start.height);
        let c = continuation(&family, (1.0, 15.0), &measure.options);
        let r = c.stable_param_range();
        assert_eq!(cell.output.min_stable_speed_m_s, r.map(|r| r.0));
        assert_eq!(cell.output.max_stable_speed_m_s, r.map(|r| r.1));
        // ...and of the default (finer) continuation, to 1e-5 m/s.
        let fine = continuation(&family, (1.0, 15.0), &ContinuationOptions::default());
        match (r, fine.stable_param_range()) {
            (Some(a), Some(b)) => {
                assert!(
                    (a.0 - b.0).abs() < 1e-5 && (a.1 - b.1).abs() < 1e-5,
                    "{a:?} {b:?}"
                );
                stable += 1;
            }
            (a, b) => assert_eq!(a, b),
        }
        assert_eq!(measure.stable(&cell.output), Some(r.is_some()));
    }
    assert!(stable >= 3, "{stable} cells with a stable speed");
}

#[test]
fn numerical_full_state_stability_is_the_fixed_point_rule() {
    // With the energy-conserving stance the full-state map has an eigenvalue 1 and the other
    // one is the slope of P_e: its stable region is that of the fixed points, cell by cell.
    let s = seyfarth2002();
    let grid = Grid::new(
        linspace(10.0, 40.0, 7)
            .into_iter()
            .map(|k| s.body.dimensionless_stiffness(1e3 * k))
            .collect(),
        linspace(60.0, 76.0, 5)
            .into_iter()
            .map(alpha_from_horizontal_deg)
            .collect(),
    );
    let model = NumericalStance::default();
    let opts = SweepOptions::new(s.start);
    let full = FullStateMeasure::default();
    let fixed = FixedPointsMeasure::default();
    let a = sweep(model, &grid, &opts, &full, &());
    let b = sweep(model, &grid, &opts, &fixed, &());
    let n = a.stable_mask(&full).iter().filter(|&&x| x).count();
    assert!(n >= 3, "{n} stable cells");
    assert_eq!(a.stable_mask(&full), b.stable_mask(&fixed));
    for (x, y) in a.cells.iter().zip(&b.cells) {
        if let (Some(p), Some(h)) = (x.output.stable, y.output.stable_apex_height) {
            assert!((p.apex.height - h).abs() < 1e-9);
            assert!((p.spectral_radius - y.output.slope.unwrap().abs()).abs() < 1e-5);
        }
    }
    // For the Geyer stance the non-neutral eigenvalue differs from the slope of P_e (its
    // energy changes off the fixed point): -0.2702 against -0.2409 at the Seyfarth setting.
    let g = ApexMap::new(Stance::new(Dynamics::Geyer, model), s.leg, s.energy());
    let r = full_state::search(&g, &FullStateOptions::default());
    let p = r.fixed_points.iter().find(|p| p.stable).unwrap();
    let other = p.eigenvalues[1 - p.neutral.unwrap()][0];
    let slope = g.fixed_points(&FixedPointOptions::default()).fixed_points[0].slope;
    eprintln!("geyer: eigenvalue {other}, slope {slope}");
    assert!((other + 0.2702).abs() < 1e-3 && (slope + 0.2409).abs() < 1e-3);
}
