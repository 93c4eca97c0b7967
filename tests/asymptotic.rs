//! The second-order asymptotic stance checked against independent references: energy kept by
//! construction, the time-reversal symmetry of its own symmetric stance, the order of its
//! lift-off errors against a tight numerical integration (as the paper's figure 4), and its
//! distance from the numerical stance at the Seyfarth et al. (2002) setting.

use hopsim::bvp;
use hopsim::flight::touchdown_after;
use hopsim::integrate::Tolerances;
use hopsim::model::Touchdown;
use hopsim::reference::seyfarth2002;
use hopsim::stance::asymptotic::{
    first_order_lift_off, lift_off_angle_rate, second_order_lift_off, symmetric_stiffness,
    AsymptoticTerms,
};
use hopsim::stance::{AsymptoticStance, Dynamics, NumericalStance, Stance, StanceModel};
use std::f64::consts::PI;

/// The numerical stance at rtol = atol = 1e-13.
fn tight() -> NumericalStance {
    NumericalStance {
        tolerances: Tolerances {
            rtol: 1e-13,
            atol: 1e-13,
        },
        ..NumericalStance::default()
    }
}

/// Least-squares slope of `ln |y|` against `ln x`.
fn log_log_slope(x: &[f64], y: &[f64]) -> f64 {
    let lx: Vec<f64> = x.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = y.iter().map(|v| v.abs().ln()).collect();
    let n = lx.len() as f64;
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = lx.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

#[test]
fn energy_is_conserved_to_1e12() {
    let s = seyfarth2002();
    let seyfarth = touchdown_after(&s.start, s.leg.alpha).unwrap();
    let model = Stance::new(Dynamics::Asymptotic, NumericalStance::default());
    assert_eq!(model.name(), "asymptotic");
    for (k, td) in [
        (s.leg.k, seyfarth),
        (25.0, Touchdown::new(1.60, 0.245, 0.50)),
        (120.0, Touchdown::new(2.93, 0.22, 0.32)),
        (60.0, Touchdown::new(1.35, 0.27, 0.24)),
        (1e3, Touchdown::new(1.2, 0.4, 1.8 / 1e3f64.sqrt())),
        (1e5, Touchdown::new(1.2, 0.4, 1.8 / 1e5f64.sqrt())),
    ] {
        let lo = model
            .stance(k, &td)
            .unwrap_or_else(|f| panic!("K = {k}, {td:?}: {f}"));
        // Energies from the states themselves, at L = 1 (no spring energy).
        let (a, b) = (td.state(), lo.state);
        let e0 = a.y + 0.5 * (a.vx * a.vx + a.vy * a.vy);
        let e1 = b.y + 0.5 * (b.vx * b.vx + b.vy * b.vy);
        assert!((b.leg_length() - 1.0).abs() < 1e-15);
        assert!((e1 - e0).abs() < 1e-12 * e0, "K = {k}: {e0} -> {e1}");
        assert!(
            lo.energy_drift.abs() < 1e-12,
            "K = {k}: {}",
            lo.energy_drift
        );
    }
}

#[test]
fn lift_off_mirrors_touchdown_at_the_symmetric_stiffness() {
    let s = seyfarth2002();
    for td in [
        Touchdown::new(1.2, 0.4, 0.1),
        Touchdown::new(1.60, 0.245, 0.50),
        touchdown_after(&s.start, s.leg.alpha).unwrap(),
        Touchdown::new(2.93, 0.22, 0.32),
    ] {
        let k = symmetric_stiffness(&td).unwrap();
        // Independently of the quadratic's root: bisection on theta_lo(K) - alpha (theta_lo
        // falls as K grows) over a bracket found by doubling.
        let g = |k: f64| second_order_lift_off(k, &td).1 - td.alpha;
        let (mut lo, mut hi) = (4.0, 8.0);
        while g(hi) > 0.0 {
            (lo, hi) = (hi, 2.0 * hi);
        }
        assert!(g(lo) > 0.0);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if g(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        assert!((k - lo).abs() < 1e-9 * k, "{td:?}: {k} vs bisection {lo}");
        let out = AsymptoticStance.stance(k, &td).unwrap().state;
        let (a, b) = (td.state(), out);
        assert!((b.leg_angle() - td.alpha).abs() < 1e-12, "{td:?}: {b:?}");
        assert!(
            (b.x + a.x).abs() < 1e-12 && (b.y - a.y).abs() < 1e-12,
            "{td:?}: {b:?}"
        );
        assert!((b.vx - td.vx).abs() < 1e-12, "{td:?}: {b:?}");
        assert!((b.vy - td.vy).abs() < 1e-12, "{td:?}: {b:?}");
        // Against the symmetric stiffness K* of the full dynamics (the boundary-value problem).
        let k_num = bvp::solve(&td, &NumericalStance::default()).unwrap().k_star;
        println!(
            "{td:?}: symmetric K {k:.3}, numerical K* {k_num:.3} ({:+.1} %)",
            100.0 * (k - k_num) / k_num
        );
        if td.alpha <= 0.1 {
            // Measured +1.8 % at alpha = 0.1 (eps = 0.054); +27 % to +62 % at the larger angles.
            assert!((k - k_num).abs() < 0.03 * k_num, "{k} vs {k_num}");
        }
    }
}

/// Lift-off errors against the tight numerical stance at `V_X = 1.2`, `V_Y = 0.4`,
/// `alpha = 1.8 eps`, for 10 log-spaced `K` from `10^lo` to `10^hi`: `(eps, [T_c 2nd order,
/// theta_lo 2nd order, T_c 1st order, theta_1, h_lo as used, h_lo first-order form])`.
fn errors(lo: f64, hi: f64) -> (Vec<f64>, [Vec<f64>; 6]) {
    let num = tight();
    let mut eps = Vec::new();
    let mut e: [Vec<f64>; 6] = Default::default();
    for i in 0..10 {
        let k = 10f64.powf(lo + (hi - lo) * i as f64 / 9.0);
        let ep = 1.0 / k.sqrt();
        let td = Touchdown::new(1.2, 0.4, 1.8 * ep);
        let n = num.stance(k, &td).unwrap();
        let (t2, th2) = second_order_lift_off(k, &td);
        let (t1, th1) = first_order_lift_off(k, &td);
        let terms = AsymptoticTerms::new(k, &td);
        let h = lift_off_angle_rate(&terms, t2, th2);
        let h_first = terms.omega + 0.5 * PI * ep * (th1 - td.alpha);
        let (th_n, h_n) = (n.state.leg_angle(), n.state.angle_rate());
        eps.push(ep);
        for (v, x) in e.iter_mut().zip([
            t2 - n.duration,
            th2 - th_n,
            t1 - n.duration,
            th1 - th_n,
            h - h_n,
            h_first - h_n,
        ]) {
            v.push(x);
        }
        println!(
            "K = {k:9.1}  eps = {ep:.3e}  T_c: 2nd {:+.3e} 1st {:+.3e}  theta_lo: 2nd {:+.3e} \
             1st {:+.3e}  h_lo: {:+.3e} (first-order form {:+.3e})",
            t2 - n.duration,
            t1 - n.duration,
            th2 - th_n,
            th1 - th_n,
            h - h_n,
            h_first - h_n
        );
    }
    (eps, e)
}

#[test]
fn lift_off_errors_fall_as_eps_cubed_and_eps_squared_at_first_order() {
    // The paper's figure 4 regime, K = 1e2 .. 1e5. At K = 1e5 the second-order errors are
    // ~ 2e-7 (T_c) and ~ 4e-7 (theta_lo), far above the integration error at 1e-13.
    let (eps, e) = errors(2.0, 5.0);
    let s: Vec<f64> = e.iter().map(|v| log_log_slope(&eps, v)).collect();
    println!(
        "K = 1e2..1e5 slopes: T_c {:.3} (1st order {:.3}), theta_lo {:.3} (1st order {:.3}), \
         h_lo {:.3} (first-order form {:.3})",
        s[0], s[2], s[1], s[3], s[4], s[5]
    );
    assert!((s[0] - 3.0).abs() < 0.15, "T_c second order: {}", s[0]);
    assert!((s[1] - 3.0).abs() < 0.15, "theta_lo second order: {}", s[1]);
    assert!((s[2] - 2.0).abs() < 0.15, "T_c first order: {}", s[2]);
    // The first-order angle error changes sign in this range (near K = 700): its eps^2 term,
    // -eps^2 Omega (4 L_d - 2 c / L_d), nearly cancels at V_Y = 0.4 (about 0.6 eps^2 against
    // about 13 eps^3 for the next term), so a slope fitted here means little (measured 1.84).
    // Its order is asserted below, where the eps^2 term dominates.
    let crossing = e[3].windows(2).filter(|w| w[0] * w[1] < 0.0).count();
    assert_eq!(crossing, 1, "{:?}", e[3]);
    // The second-order contact time is better at every K; the angle, once past the crossing
    // (at K = 1e3 and 2.2e3 the nearly cancelled first-order error is the smaller).
    for (i, (t2, t1)) in e[0].iter().zip(&e[2]).enumerate() {
        assert!(t2.abs() < t1.abs(), "K index {i}");
    }
    for (i, (th2, th1)) in e[1].iter().zip(&e[3]).enumerate().skip(5) {
        assert!(th2.abs() < 0.5 * th1.abs(), "K index {i}");
    }
    // h_lo: at least third order; from K = 1e4 on, more accurate than the first-order form.
    assert!(s[4] > 3.0, "h_lo: {}", s[4]);
    for (i, (h, h_first)) in e[4].iter().zip(&e[5]).enumerate().skip(6) {
        assert!(h.abs() < h_first.abs(), "K index {i}");
    }
}

#[test]
fn first_order_errors_fall_as_eps_squared_once_asymptotic() {
    // K = 1e4 .. 1e7: the first-order angle error keeps its sign and its eps^2 term dominates.
    // The second-order errors (down to ~ 4e-10 in the angle at K = 1e7) are still far above
    // the integration error.
    let (eps, e) = errors(4.0, 7.0);
    let s: Vec<f64> = e.iter().map(|v| log_log_slope(&eps, v)).collect();
    println!(
        "K = 1e4..1e7 slopes: T_c {:.3} (1st order {:.3}), theta_lo {:.3} (1st order {:.3}), \
         h_lo {:.3} (first-order form {:.3})",
        s[0], s[2], s[1], s[3], s[4], s[5]
    );
    assert!(e[3].iter().all(|&x| x > 0.0), "{:?}", e[3]);
    assert!((s[2] - 2.0).abs() < 0.15, "T_c first order: {}", s[2]);
    assert!((s[3] - 2.0).abs() < 0.15, "theta_1: {}", s[3]);
    assert!((s[0] - 3.0).abs() < 0.05, "T_c second order: {}", s[0]);
    assert!((s[1] - 3.0).abs() < 0.05, "theta_lo second order: {}", s[1]);
}

#[test]
fn agreement_with_the_numerical_stance_at_the_seyfarth_setting() {
    // K = 25.48, alpha = 22 deg from the vertical, apex 1 m at 5 m/s: eps = 0.198 and
    // Omega^2 = 1.8, well outside the regime where the expansion is accurate.
    let s = seyfarth2002();
    let (k, td) = (s.leg.k, touchdown_after(&s.start, s.leg.alpha).unwrap());
    let n = NumericalStance::default().stance(k, &td).unwrap();
    let a = AsymptoticStance.stance(k, &td).unwrap();
    let dt = (a.duration - n.duration) / n.duration;
    let dth = (a.state.leg_angle() - n.state.leg_angle()) / n.state.leg_angle();
    let dc = (a.max_compression - n.max_compression) / n.max_compression;
    println!(
        "Seyfarth setting: contact time {:.5} vs {:.5} ({:+.2} %), lift-off angle {:.5} vs \
         {:.5} rad ({:+.2} %, {:+.2} deg), max compression {:.4} vs {:.4} ({:+.1} %), \
         lift-off Y' {:.4} vs {:.4}",
        a.duration,
        n.duration,
        100.0 * dt,
        a.state.leg_angle(),
        n.state.leg_angle(),
        100.0 * dth,
        (a.state.leg_angle() - n.state.leg_angle()).to_degrees(),
        a.max_compression,
        n.max_compression,
        100.0 * dc,
        a.state.vy,
        n.state.vy
    );
    // Measured: +9.80 % contact time, +30.3 % (+7.47 deg) lift-off angle, +9.2 % compression.
    // Sanity bounds: within 12 % in time and compression, 35 % (9 deg) in angle.
    assert!(dt.abs() < 0.12, "{dt}");
    assert!(dth.abs() < 0.35, "{dth}");
    assert!(dc.abs() < 0.12, "{dc}");
    // The contact-time gap is the next order: the centrifugal stiffening -3 Omega^2 eps u of
    // the radial equation raises the frequency by sqrt(1 + 3 Omega^2 eps^2), 1.100 here, an
    // eps^3 term of the contact time. With it the contact time agrees to 1 %.
    let om = td.theta_d();
    let stiffened = a.duration / (1.0 + 3.0 * om * om / k).sqrt();
    assert!(
        ((stiffened - n.duration) / n.duration).abs() < 0.01,
        "{stiffened}"
    );
}
