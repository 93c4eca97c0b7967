//! Geyer, Seyfarth & Blickhan (2005) closed-form stance: small compression and conserved
//! angular momentum, `L = 1 + A (1 - cos(wh t)) + B sin(wh t)`, `wh = sqrt(K + 3 w^2)`.

use super::approximate::cartesian;
use super::{closed_form_lift_off, Failure, LiftOff, StanceModel};
use crate::model::{State, Touchdown};
use std::f64::consts::FRAC_PI_2;

/// Geyer, Seyfarth & Blickhan's approximate stance (no settings).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct GeyerStance;

/// The constants of the solution at stiffness `K` from `td`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeyerCoefficients {
    /// Angular velocity at touchdown, `w = theta'(0)`.
    pub w: f64,
    /// Radial frequency `wh = sqrt(K + 3 w^2)`.
    pub wh: f64,
    /// `A = (w^2 - 1) / wh^2`.
    pub a: f64,
    /// `B = L'(0) / wh` (negative while the leg is being compressed).
    pub b: f64,
}

impl GeyerCoefficients {
    /// The coefficients of the stance from `td` at stiffness `k`.
    pub fn new(k: f64, td: &Touchdown) -> Self {
        let w = td.theta_d();
        let wh = (k + 3.0 * w * w).sqrt();
        Self {
            w,
            wh,
            a: (w * w - 1.0) / (wh * wh),
            b: -td.l_d() / wh,
        }
    }

    /// Lift-off time: `wh t = 2 atan2(-B, A)`, the root of `tan(wh t / 2) = -B/A` with `wh t`
    /// in `(0, 2 pi)` (for `B < 0`).
    pub fn lift_off_time(&self) -> f64 {
        2.0 * (-self.b).atan2(self.a) / self.wh
    }

    /// Largest compression `sqrt(A^2 + B^2) - A`, at half the stance time.
    pub fn max_compression(&self) -> f64 {
        self.a.hypot(self.b) - self.a
    }

    /// Polar state `(L, theta, L', theta')` at `t` after touchdown at angle `-alpha`.
    pub fn polar(&self, alpha: f64, t: f64) -> (f64, f64, f64, f64) {
        let Self { w, wh, a, b } = *self;
        let (s, c) = (wh * t).sin_cos();
        let rho = a * (1.0 - c) + b * s;
        let l = 1.0 + rho;
        let dl = wh * (a * s + b * c);
        let th = -alpha + (1.0 - 2.0 * a) * w * t + (2.0 * a * w / wh) * s
            - (2.0 * b * w / wh) * (1.0 - c);
        // Derivative of the angle formula: w (1 - 2 rho), the linearised w / L^2.
        let dth = w * (1.0 - 2.0 * rho);
        (l, th, dl, dth)
    }
}

impl StanceModel for GeyerStance {
    fn name(&self) -> &'static str {
        "geyer"
    }

    fn rest_length_return(&self, k: f64, td: &Touchdown) -> Result<LiftOff, Failure> {
        if !(k > 0.0 && k.is_finite()) || td.l_d() <= 0.0 {
            // No stiffness, or the leg would not be compressed at all (as the numerical model).
            return Err(Failure::NoFlight);
        }
        let g = GeyerCoefficients::new(k, td);
        let max_compression = g.max_compression();
        if max_compression >= 1.0 {
            return Err(Failure::Fall);
        }
        let t_lo = g.lift_off_time();
        let (_, th, dl, _) = g.polar(td.alpha, t_lo);
        // theta' = w (1 - 2 rho) keeps the sign of w while compressed (rho <= 0): theta is
        // monotone, so the end points bound it, and Y = L cos(theta) <= 0 needs |theta| >= pi/2.
        if th.abs() >= FRAC_PI_2 || td.alpha.abs() >= FRAC_PI_2 {
            return Err(Failure::Fall);
        }
        // At lift-off L = 1 and theta' = w exactly.
        closed_form_lift_off(k, td, t_lo, cartesian(1.0, th, dl, g.w), max_compression)
    }

    fn sample(&self, k: f64, td: &Touchdown, times: &[f64]) -> Vec<State> {
        let g = GeyerCoefficients::new(k, td);
        times
            .iter()
            .map(|&t| {
                let (l, th, dl, dth) = g.polar(td.alpha, t);
                cartesian(l, th, dl, dth)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flight::touchdown_after;
    use crate::model::{alpha_from_horizontal_deg, Apex, Body};
    use crate::stance::NumericalStance;

    /// Seyfarth et al. (2002): 80 kg, 1 m, k = 20 kN/m, alpha0 = 68 deg, apex 1 m at 5 m/s.
    fn seyfarth() -> (f64, Touchdown) {
        let body = Body::new(80.0, 1.0);
        let k = body.dimensionless_stiffness(20_000.0);
        let apex = Apex {
            height: 1.0,
            speed: body.froude(5.0),
        };
        let td = touchdown_after(&apex, alpha_from_horizontal_deg(68.0)).unwrap();
        (k, td)
    }

    #[test]
    fn matches_the_numerical_stance_at_the_seyfarth_setting() {
        let (k, td) = seyfarth();
        let n = NumericalStance::default().stance(k, &td).unwrap();
        let g = GeyerStance.stance(k, &td).unwrap();
        let dt = (g.duration - n.duration).abs() / n.duration;
        let dth = (g.state.leg_angle() - n.state.leg_angle())
            .abs()
            .to_degrees();
        // Measured: stance time 0.93 % longer (0.51235 vs 0.50762), lift-off angle 0.023 deg
        // apart. The notes' 0.1 % on the stance time is not reproduced with A = (w^2 - 1)/wh^2;
        // with the gravity term cos(alpha) in place of 1 the stance time agrees to 0.02 %.
        assert!(dt < 1e-2, "stance time differs by {:.4} %", 100.0 * dt);
        assert!(dth < 0.3, "lift-off angle differs by {dth:.4} deg");
        // The closed form does not conserve energy; the drift is reported (measured -8.2e-3).
        assert!(
            g.energy_drift != 0.0 && g.energy_drift.abs() < 1e-2,
            "{}",
            g.energy_drift
        );
        assert!((g.max_compression - n.max_compression).abs() < 0.01);
    }

    #[test]
    fn lift_off_is_at_rest_length_with_touchdown_angular_velocity() {
        let (k, td) = seyfarth();
        let g = GeyerCoefficients::new(k, &td);
        let lo = GeyerStance.stance(k, &td).unwrap();
        assert!((lo.state.leg_length() - 1.0).abs() < 1e-14);
        let (l, _, _, _) = g.polar(td.alpha, lo.duration);
        assert!((l - 1.0).abs() < 1e-12);
        // tan(wh t / 2) = -B / A.
        assert!(((0.5 * g.wh * lo.duration).tan() + g.b / g.a).abs() < 1e-10);
        assert!((lo.state.angle_rate() - td.theta_d()).abs() < 1e-12);
        let s = GeyerStance.sample(k, &td, &[0.0, 0.5 * lo.duration]);
        assert!((s[0].x - td.state().x).abs() < 1e-15 && (s[0].vy - td.state().vy).abs() < 1e-12);
        assert!((1.0 - s[1].leg_length() - lo.max_compression).abs() < 1e-12);
    }

    #[test]
    fn failures_are_named() {
        assert_eq!(
            GeyerStance.stance(0.5, &Touchdown::new(0.5, 0.3, 0.3)),
            Err(Failure::Fall)
        );
        assert_eq!(
            GeyerStance.stance(20.0, &Touchdown::new(-0.1, 0.3, 0.5)),
            Err(Failure::BounceBackwards)
        );
    }
}
