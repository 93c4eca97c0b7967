//! The paper's linearised stance (17)-(20): `theta'' = theta`, `L'' + K L = K - 1` in closed
//! form, lift-off where `L` returns to 1. It does not conserve energy; the drift is reported.

use super::{closed_form_lift_off, Failure, LiftOff, StanceModel};
use crate::model::{State, Touchdown};
use std::f64::consts::{FRAC_PI_2, PI};

/// The closed-form linearised stance of section 3 (no settings).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ApproximateStance;

/// `theta(T) = theta_d sinh(T) - alpha cosh(T)` (18).
pub fn theta(td: &Touchdown, t: f64) -> f64 {
    td.theta_d() * t.sinh() - td.alpha * t.cosh()
}

/// `L(T) = 1 - L_d sin(w T) / w - (1 - cos(w T)) / w^2`, `w = sqrt(K)` (20).
pub fn leg_length(k: f64, td: &Touchdown, t: f64) -> f64 {
    let w = k.sqrt();
    let (s, c) = (w * t).sin_cos();
    1.0 - td.l_d() * s / w - (1.0 - c) / (w * w)
}

/// Polar state `(L, theta, L', theta')` of the closed forms (18), (20) at time `t` after
/// touchdown.
fn polar(k: f64, td: &Touchdown, t: f64) -> (f64, f64, f64, f64) {
    let w = k.sqrt();
    let (th_d, l_d, a) = (td.theta_d(), td.l_d(), td.alpha);
    let (s, c) = (w * t).sin_cos();
    let dl = -l_d * c - s / w;
    let dth = th_d * t.cosh() - a * t.sinh();
    (leg_length(k, td, t), theta(td, t), dl, dth)
}

/// Cartesian state of the polar state `(L, theta, L', theta')` (foot at the origin).
pub(crate) fn cartesian(l: f64, th: f64, dl: f64, dth: f64) -> State {
    let (s, c) = th.sin_cos();
    State {
        x: l * s,
        y: l * c,
        vx: dl * s + l * dth * c,
        vy: dl * c - l * dth * s,
    }
}

impl ApproximateStance {
    /// Lift-off time `T_lo = 2 (pi - atan(w L_d)) / w`, `w = sqrt(K)`: the first `T > 0` with
    /// `L(T) = 1` (20).
    pub fn lift_off_time(k: f64, td: &Touchdown) -> f64 {
        let w = k.sqrt();
        2.0 * (PI - (w * td.l_d()).atan()) / w
    }

    /// Largest compression `1 - min L = (1 + sqrt(1 + K L_d^2)) / K`, reached at `T_lo / 2`
    /// (where `L' = 0`).
    pub fn max_compression(k: f64, td: &Touchdown) -> f64 {
        let l_d = td.l_d();
        (1.0 + (1.0 + k * l_d * l_d).sqrt()) / k
    }
}

impl StanceModel for ApproximateStance {
    fn name(&self) -> &'static str {
        "approximate"
    }

    fn stability_note(&self) -> Option<(&'static str, &'static str)> {
        Some((
            crate::report::APPROXIMATE_STABILITY_NOTE,
            crate::report::APPROXIMATE_STABILITY_NOTE_SHORT,
        ))
    }

    fn rest_length_return(&self, k: f64, td: &Touchdown) -> Result<LiftOff, Failure> {
        if !(k > 0.0 && k.is_finite()) || td.l_d() <= 0.0 {
            // No stiffness, or the leg would not be compressed at all (as the numerical model).
            return Err(Failure::NoFlight);
        }
        let t_lo = Self::lift_off_time(k, td);
        let max_compression = Self::max_compression(k, td);
        if max_compression >= 1.0 {
            // L reaches zero: the leg collapses.
            return Err(Failure::Fall);
        }
        // theta(T) = A e^T + B e^-T has at most one stationary point; with the end points it
        // bounds |theta| over the stance, and Y = L cos(theta) <= 0 needs |theta| >= pi/2.
        let (th_d, a) = (td.theta_d(), td.alpha);
        let theta = |t: f64| th_d * t.sinh() - a * t.cosh();
        let mut th_max = a.abs();
        let r = th_d / a;
        if r > 0.0 && r < 1.0 {
            let ts = r.atanh();
            if ts < t_lo {
                th_max = th_max.max(theta(ts).abs());
            }
        }
        let (l, th, dl, dth) = polar(k, td, t_lo);
        th_max = th_max.max(th.abs());
        if th_max >= FRAC_PI_2 {
            return Err(Failure::Fall);
        }
        // L(T_lo) = 1 up to rounding; the model's lift-off is at the rest length.
        debug_assert!((l - 1.0).abs() < 1e-9);
        closed_form_lift_off(k, td, t_lo, cartesian(1.0, th, dl, dth), max_compression)
    }

    fn sample(&self, k: f64, td: &Touchdown, times: &[f64]) -> Vec<State> {
        times
            .iter()
            .map(|&t| {
                let (l, th, dl, dth) = polar(k, td, t);
                cartesian(l, th, dl, dth)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bvp;

    fn mcmahon() -> Touchdown {
        Touchdown::new(1.60, 0.245, 0.50)
    }

    /// Touchdown of the Seyfarth et al. (2002) setting (apex 1 m at 5 m/s, alpha0 = 68 deg)
    /// and its K = 25.48.
    fn seyfarth() -> (f64, Touchdown) {
        (
            25.4842,
            Touchdown::new(1.596377, 0.381618, 22f64.to_radians()),
        )
    }

    #[test]
    fn lift_off_time_is_the_closed_form_and_l_returns_to_1() {
        let small = Touchdown::new(1.0, 0.1, 0.1);
        let sprint = Touchdown::new(2.93, 0.22, 0.32);
        for (k, td) in [
            seyfarth(),
            (bvp::k_tilde(&small).unwrap(), small),
            (bvp::k_tilde(&sprint).unwrap(), sprint),
        ] {
            let lo = ApproximateStance
                .stance(k, &td)
                .unwrap_or_else(|f| panic!("K = {k}, {td:?}: {f}"));
            let w = k.sqrt();
            let t = 2.0 * (PI - (w * td.l_d()).atan()) / w;
            assert_eq!(lo.duration, t);
            // L from (20) at the lift-off time, and from the Cartesian state.
            assert!((bvp::l_tilde(&td, k, lo.duration) - 1.0).abs() < 1e-12);
            assert!((lo.state.leg_length() - 1.0).abs() < 1e-12);
            // L'_lo = +L_d, theta_lo from (18).
            assert!((lo.state.leg_rate() - td.l_d()).abs() < 1e-12);
            assert!((lo.state.leg_angle() - bvp::theta_tilde(&td, t)).abs() < 1e-12);
        }
    }

    #[test]
    fn at_k_tilde_lift_off_is_at_plus_alpha_after_t_c_tilde() {
        // (19) and (22): at K = K~ the lift-off time is T~c and theta(T~c) = +alpha.
        for td in [
            Touchdown::new(1.0, 0.1, 0.1),
            mcmahon(),
            Touchdown::new(2.93, 0.22, 0.32),
        ] {
            let k = bvp::k_tilde(&td).unwrap();
            let tc = bvp::t_c_tilde(&td).unwrap();
            let lo = ApproximateStance.stance(k, &td).unwrap();
            assert!((lo.duration - tc).abs() < 1e-12, "{} vs {tc}", lo.duration);
            assert!((lo.state.leg_angle() - td.alpha).abs() < 1e-12);
        }
    }

    #[test]
    fn max_compression_is_the_minimum_of_l() {
        let (k, td) = seyfarth();
        let lo = ApproximateStance.stance(k, &td).unwrap();
        let n = 2000;
        let times: Vec<f64> = (0..=n).map(|i| lo.duration * i as f64 / n as f64).collect();
        let min_l = ApproximateStance
            .sample(k, &td, &times)
            .iter()
            .map(|s| s.leg_length())
            .fold(f64::INFINITY, f64::min);
        assert!((1.0 - min_l - lo.max_compression).abs() < 1e-6);
        let mid = ApproximateStance.sample(k, &td, &[0.5 * lo.duration])[0];
        assert!((1.0 - mid.leg_length() - lo.max_compression).abs() < 1e-12);
    }

    #[test]
    fn samples_start_at_touchdown_and_end_at_lift_off() {
        let (k, td) = seyfarth();
        let lo = ApproximateStance.stance(k, &td).unwrap();
        let s = ApproximateStance.sample(k, &td, &[0.0, lo.duration]);
        let s0 = td.state();
        for (a, b) in [(s[0], s0), (s[1], lo.state)] {
            assert!((a.x - b.x).abs() < 1e-12 && (a.y - b.y).abs() < 1e-12);
            assert!((a.vx - b.vx).abs() < 1e-12 && (a.vy - b.vy).abs() < 1e-12);
        }
    }

    #[test]
    fn energy_drift_is_reported_and_failures_named() {
        let (k, td) = seyfarth();
        let lo = ApproximateStance.stance(k, &td).unwrap();
        // Measured +1.1e-3 at the Seyfarth setting.
        assert!(
            lo.energy_drift != 0.0 && lo.energy_drift.abs() < 0.01,
            "{}",
            lo.energy_drift
        );
        // McMahon & Cheng's example (alpha = 0.5, 32 % compression) is outside the small-angle
        // regime: the linearised stance lasts 0.93 instead of 0.62 and ends moving down.
        assert_eq!(
            ApproximateStance.stance(15.493, &mcmahon()),
            Err(Failure::NoFlight)
        );
        // A leg too soft to carry the weight collapses.
        assert_eq!(
            ApproximateStance.stance(0.5, &Touchdown::new(0.5, 0.3, 0.3)),
            Err(Failure::Fall)
        );
        // Very slow: theta'' = theta carries the mass back over the foot.
        assert_eq!(
            ApproximateStance.stance(20.0, &Touchdown::new(0.1, 0.3, 0.5)),
            Err(Failure::BounceBackwards)
        );
    }
}
