//! Numerical claims of the stance integration checked against independent references:
//! conserved energy, time-reversal symmetry of the symmetric stance, and a much finer
//! fixed-step integration of the polar equations (11) with ode_solvers' RK4.

use hopsim::bvp;
use hopsim::integrate::Backend;
use hopsim::model::Touchdown;
use hopsim::stance::{NumericalStance, StanceModel};
use ode_solvers::{Rk4, System, Vector4};

/// The default stance (RKN12(10)) and the two DOP853 drivers.
fn backends() -> [NumericalStance; 3] {
    [Backend::Rkn12, Backend::Native, Backend::OdeSolvers].map(|backend| NumericalStance {
        backend,
        ..NumericalStance::default()
    })
}

#[test]
fn energy_is_conserved_through_a_stance_to_1e9() {
    for s in backends() {
        for (vx, vy, alpha, k) in [
            (1.6, 0.245, 0.5, 15.5),
            (2.93, 0.22, 0.32, 70.0),
            (1.35, 0.27, 0.24, 60.0),
            (1.6, 0.4, 0.38, 25.5),
        ] {
            let lo = s.stance(k, &Touchdown::new(vx, vy, alpha)).unwrap();
            assert!(
                lo.energy_drift.abs() < 1e-9,
                "{:?} K={k}: drift {:e}",
                s.backend,
                lo.energy_drift
            );
        }
    }
}

#[test]
fn symmetric_stance_is_time_reversal_symmetric_to_1e8() {
    for td in [
        Touchdown::new(1.60, 0.245, 0.50),
        Touchdown::new(2.93, 0.22, 0.32),
    ] {
        let s = NumericalStance::default();
        let sol = bvp::solve(&td, &s).unwrap();
        let t = sol.t_star;
        let times: Vec<f64> = (0..=10).map(|i| t * i as f64 / 10.0).collect();
        let pts = s.sample(sol.k_star, &td, &times);
        for i in 0..=10 {
            let (a, b) = (pts[i], pts[10 - i]);
            // Mirror in the vertical through the foot, with time reversed.
            assert!((a.x + b.x).abs() < 1e-8, "x at {i}: {} {}", a.x, b.x);
            assert!((a.y - b.y).abs() < 1e-8, "y at {i}");
            assert!((a.vx - b.vx).abs() < 1e-8, "vx at {i}");
            assert!((a.vy + b.vy).abs() < 1e-8, "vy at {i}");
        }
    }
}

/// The polar form (11): y = (theta, L, theta', L').
struct Polar {
    k: f64,
}

impl System<f64, Vector4<f64>> for Polar {
    fn system(&self, _t: f64, y: &Vector4<f64>, dy: &mut Vector4<f64>) {
        let (th, l, thd, ld) = (y[0], y[1], y[2], y[3]);
        dy[0] = thd;
        dy[1] = ld;
        dy[2] = (th.sin() - 2.0 * ld * thd) / l;
        dy[3] = l * thd * thd + self.k * (1.0 - l) - th.cos();
    }
}

/// Lift-off time and state from a fixed-step RK4 run of (11) with step `h`: the first upward
/// crossing of L = 1 after compression, by cubic Hermite interpolation of L between grid points.
fn rk4_lift_off(td: &Touchdown, k: f64, h: f64) -> (f64, f64, f64) {
    let y0 = Vector4::new(-td.alpha, 1.0, td.theta_d(), -td.l_d());
    let mut rk = Rk4::new(Polar { k }, 0.0, y0, 2.0, h);
    rk.integrate().unwrap();
    let (ts, ys) = (rk.x_out(), rk.y_out());
    for i in 1..ts.len() {
        let (a, b) = (&ys[i - 1], &ys[i]);
        if a[1] < 1.0 && b[1] >= 1.0 && b[3] > 0.0 {
            // Hermite on [t_{i-1}, t_i] in s, Newton for the root of L - 1.
            let hh = ts[i] - ts[i - 1];
            let (p0, m0, p1, m1) = (a[1] - 1.0, a[3] * hh, b[1] - 1.0, b[3] * hh);
            let mut s = p0 / (p0 - p1);
            for _ in 0..50 {
                let (s2, s3) = (s * s, s * s * s);
                let v = (2.0 * s3 - 3.0 * s2 + 1.0) * p0
                    + (s3 - 2.0 * s2 + s) * m0
                    + (-2.0 * s3 + 3.0 * s2) * p1
                    + (s3 - s2) * m1;
                let dv = (6.0 * s2 - 6.0 * s) * p0
                    + (3.0 * s2 - 4.0 * s + 1.0) * m0
                    + (-6.0 * s2 + 6.0 * s) * p1
                    + (3.0 * s2 - 2.0 * s) * m1;
                s -= v / dv;
            }
            let t = ts[i - 1] + s * hh;
            let (s2, s3) = (s * s, s * s * s);
            let th = (2.0 * s3 - 3.0 * s2 + 1.0) * a[0]
                + (s3 - 2.0 * s2 + s) * a[2] * hh
                + (-2.0 * s3 + 3.0 * s2) * b[0]
                + (s3 - s2) * b[2] * hh;
            let ldot = a[3] + s * (b[3] - a[3]);
            return (t, th, ldot);
        }
    }
    panic!("no lift-off in the RK4 run");
}

#[test]
fn located_lift_off_agrees_with_a_much_finer_fixed_step_integration() {
    for (td, k) in [
        (Touchdown::new(1.60, 0.245, 0.50), 15.493),
        (
            Touchdown::new(5.0 / 9.81f64.sqrt(), 0.3829, 22f64.to_radians()),
            25.484,
        ),
        (Touchdown::new(2.93, 0.22, 0.32), 69.6),
    ] {
        // RK4 at h = 1e-4 has a global error of order 1e-14 here; its Hermite interpolation
        // between grid points about 1e-17 in time.
        let (t_ref, th_ref, ld_ref) = rk4_lift_off(&td, k, 1e-4);
        for s in backends() {
            let lo = s.stance(k, &td).unwrap();
            eprintln!(
                "{:?} K = {k}: |T - T_ref| = {:.1e}, |theta - theta_ref| = {:.1e}",
                s.backend,
                (lo.duration - t_ref).abs(),
                (lo.state.leg_angle() - th_ref).abs()
            );
            // DOP853 at its default tolerances is within 1e-10 (seen: 5e-12 to 4e-11); the
            // default RKN12(10) at the same tolerances within 1e-12 (seen: 6e-14 to 3.3e-13).
            let bound = if s.backend == Backend::Rkn12 {
                1e-12
            } else {
                1e-10
            };
            assert!(
                (lo.duration - t_ref).abs() < bound,
                "{:?}: T {} vs {}",
                s.backend,
                lo.duration,
                t_ref
            );
            assert!((lo.state.leg_angle() - th_ref).abs() < 1e-9);
            // Linear interpolation of L' between grid points costs about h^2 |L'''| / 8.
            assert!((lo.state.leg_rate() - ld_ref).abs() < 1e-6);
            assert!(lo.stats.event_iterations <= 3);
        }
    }
}

#[test]
fn integration_work_of_one_seyfarth_map_is_pinned() {
    // A silent slow-down (more steps, rejected steps, extra event iterations) fails here.
    // RKN12(10): 4 steps of 17 evaluations, 1 re-taken step of 16 and 1 at its end, and the
    // first; DOP853: 8 steps of 12, 1 re-taken step of 11 and 1 at its end, and the first.
    let s = hopsim::reference::seyfarth2002();
    let [rkn12, dop853, _] = backends();
    for (model, steps, evaluations) in [(rkn12, 4, 86), (dop853, 8, 109)] {
        let map = hopsim::apex::ApexMap::new(model, s.leg, s.energy());
        let stats = map.hop(&s.start).unwrap().lift_off.stats;
        assert_eq!(stats.accepted_steps, steps, "{stats:?}");
        assert_eq!(stats.rejected_steps, 0, "{stats:?}");
        assert_eq!(stats.event_iterations, 1, "{stats:?}");
        assert_eq!(stats.evaluations, evaluations, "{stats:?}");
    }
}
