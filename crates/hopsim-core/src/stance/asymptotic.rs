//! Second-order asymptotic stance: the stance expanded in `eps = 1/sqrt(K)` for a short contact
//! and an angle of attack of order `eps`, with the lift-off state in closed form. The radial
//! lift-off speed comes from the energy, so the model conserves energy by construction.
//!
//! With the fast time `s = t / eps` and `L = 1 + eps u(s)`, the touchdown data in the leg frame
//! `L_d = V_X sin(alpha) + V_Y cos(alpha)` (shortening speed), `Omega = V_X cos(alpha) -
//! V_Y sin(alpha)` (angular rate, the angular momentum `h` at `L = 1`) and `c = Omega^2 - 1`
//! (centrifugal minus gravity along the leg), the stance to first order is
//! `u(s) = -L_d sin(s) + eps c (1 - cos(s))`, `theta(t) = -alpha + Omega t`. Lift-off:
//!
//! - contact time `T_c = eps (pi - 2 eps c / L_d)`: the root of `u` expanded to second order.
//!   The exact root of the first-order `u`, `2 eps atan2(L_d / eps, c)`, is the same to
//!   `O(eps^4)` (`2 c^3 eps^4 / (3 L_d^3)` apart) and no more accurate: both err by `O(eps^3)`
//!   from the neglected second-order part of `u`. The expanded form is used, as the one whose
//!   order is measured.
//! - angle `theta_lo = -alpha + eps Omega (pi + eps (4 L_d - 2 c / L_d))`: the shortened leg
//!   turns faster (`theta' = h / L^2`), and the stance ends `2 eps^2 c / L_d` earlier.
//! - angular rate `h_lo = Omega + (T_c / 2 - eps^2 L_d) (theta_lo - alpha)`: the angular momentum
//!   gained from gravity's torque `L sin(theta)` over the stance. See [`lift_off_angle_rate`]
//!   for how it relates to the shorter first-order form.
//! - radial speed `L'_lo = +sqrt(L_d^2 + Omega^2 + 2 (cos(alpha) - cos(theta_lo)) - h_lo^2)`
//!   from the energy at `L = 1`.
//!
//! The first-order lift-off (`T_c = pi eps`, `theta_1 = -alpha + pi eps Omega`) is exposed
//! as [`first_order_lift_off`], to measure the order of both against the numerical stance.

use super::approximate::cartesian;
use super::{Failure, LiftOff, StanceModel};
use crate::integrate::Stats;
use crate::model::{State, Touchdown};
use std::f64::consts::{FRAC_PI_2, PI};

/// The second-order asymptotic stance (no settings).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct AsymptoticStance;

/// The terms of the expansion at stiffness `K` from a touchdown.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AsymptoticTerms {
    /// Expansion parameter `eps = 1 / sqrt(K)`.
    pub eps: f64,
    /// Angle of attack `alpha` from the vertical (touchdown at `theta = -alpha`).
    pub alpha: f64,
    /// Shortening speed at touchdown, `L_d` (`L'(0) = -L_d`).
    pub l_d: f64,
    /// Angular rate at touchdown, `Omega = theta'(0)`.
    pub omega: f64,
    /// `c = Omega^2 - 1`: centrifugal minus gravity along the leg.
    pub c: f64,
    /// `cos(alpha)`, the height at touchdown.
    pub cos_alpha: f64,
}

impl AsymptoticTerms {
    /// The terms at stiffness `k` (`k > 0`) for the touchdown `td`.
    pub fn new(k: f64, td: &Touchdown) -> Self {
        // As Touchdown::theta_d and Touchdown::l_d, with one sine and one cosine.
        let (sa, ca) = td.alpha.sin_cos();
        let omega = td.vx * ca - td.vy * sa;
        Self {
            eps: 1.0 / k.sqrt(),
            alpha: td.alpha,
            l_d: td.vx * sa + td.vy * ca,
            omega,
            c: omega * omega - 1.0,
            cos_alpha: ca,
        }
    }

    /// `L'_lo^2 = L_d^2 + Omega^2 + 2 (cos(alpha) - cos(theta_lo)) - h_lo^2`: what the energy
    /// leaves for the radial speed at lift-off, `L = 1`.
    pub fn radial_speed_squared(&self, cos_theta_lo: f64, h_lo: f64) -> f64 {
        self.l_d * self.l_d + self.omega * self.omega + 2.0 * (self.cos_alpha - cos_theta_lo)
            - h_lo * h_lo
    }

    /// Contact time to second order, `T_c = eps (pi - 2 eps c / L_d)`.
    pub fn contact_time(&self) -> f64 {
        self.eps * (PI - 2.0 * self.eps * self.c / self.l_d)
    }

    /// The exact root of the first-order `u`, `2 eps atan2(L_d / eps, c)`; it differs from
    /// [`contact_time`](Self::contact_time) by `2 c^3 eps^4 / (3 L_d^3) + O(eps^6)`.
    pub fn first_order_root(&self) -> f64 {
        2.0 * self.eps * (self.l_d / self.eps).atan2(self.c)
    }

    /// Lift-off angle to second order, `-alpha + eps Omega (pi + eps (4 L_d - 2 c / L_d))`.
    pub fn lift_off_angle(&self) -> f64 {
        let Self {
            eps,
            alpha,
            l_d,
            omega,
            c,
            ..
        } = *self;
        -alpha + eps * omega * (PI + eps * (4.0 * l_d - 2.0 * c / l_d))
    }

    /// First-order lift-off angle `theta_1 = -alpha + pi eps Omega`.
    pub fn first_order_lift_off_angle(&self) -> f64 {
        -self.alpha + PI * self.eps * self.omega
    }

    /// Largest compression of the first-order stance, `-eps min u = eps (sqrt(L_d^2 +
    /// eps^2 c^2) - eps c)`, at `s = atan2(L_d, eps c)` (half the first-order root).
    pub fn max_compression(&self) -> f64 {
        let ec = self.eps * self.c;
        self.eps * ((self.l_d * self.l_d + ec * ec).sqrt() - ec)
    }

    /// Polar state `(L, theta, L', theta')` of the expansion at `t` after touchdown:
    /// `L = 1 + eps u(t / eps)`, `L' = u'(s)`, `theta = -alpha + Omega t + 2 eps^2 Omega L_d
    /// (1 - cos(s))` (the faster turn of the shortened leg), `theta' = h(t) (1 - 2 eps u)` with
    /// `h(t) = Omega - alpha t + Omega t^2 / 2` (gravity's torque on the first-order angle).
    pub fn polar(&self, t: f64) -> (f64, f64, f64, f64) {
        let Self {
            eps,
            alpha,
            l_d,
            omega,
            c,
            ..
        } = *self;
        let (sn, cs) = (t / eps).sin_cos();
        let u = -l_d * sn + eps * c * (1.0 - cs);
        let du = -l_d * cs + eps * c * sn;
        let th = -alpha + omega * t + 2.0 * eps * eps * omega * l_d * (1.0 - cs);
        let h = omega - alpha * t + 0.5 * omega * t * t;
        (1.0 + eps * u, th, du, h * (1.0 - 2.0 * eps * u))
    }
}

/// The angular rate at lift-off, `h_lo = Omega + (T_c / 2 - eps^2 L_d) (theta_lo - alpha)`.
///
/// Gravity's torque changes the angular momentum by `int L sin(theta) dt` over the stance. To
/// the order of the expansion this is `T (theta_lin(T) - alpha) / 2 + 2 pi eps^3 Omega L_d -
/// eps^2 L_d (theta_1 - alpha)`, with `theta_lin = -alpha + Omega t`: the trapezoid rule on the
/// straight first-order angle, the second-order turn of the shortened leg, and the shortening
/// (`L = 1 + eps u`). The first two are `T_c (theta_lo - alpha) / 2`; in the last, `theta_1` is
/// replaced by `theta_lo` (the same to this order). The shorter form
/// `(pi eps / 2) (theta_1 - alpha)` is right to the same order but does not vanish where the
/// stance is symmetric (`theta_lo = alpha`), where the exact change is zero; the form used here
/// keeps that time-reversal symmetry exactly. Against the numerical stance (`V_X = 1.2`,
/// `V_Y = 0.4`, `alpha = 1.8 eps`, `tests/asymptotic.rs`) its error falls as `eps^4` (fitted
/// 3.9 to 4.0), the shorter form's as `eps^3` (2.8 to 2.9), 19 times larger at `K = 1e5`.
pub fn lift_off_angle_rate(terms: &AsymptoticTerms, t_c: f64, theta_lo: f64) -> f64 {
    let AsymptoticTerms {
        eps, alpha, l_d, ..
    } = *terms;
    terms.omega + (0.5 * t_c - eps * eps * l_d) * (theta_lo - alpha)
}

/// First-order lift-off `(T_c, theta_1) = (pi eps, -alpha + pi eps Omega)` at stiffness `k`:
/// the leading terms alone, whose errors fall as `eps^2`.
pub fn first_order_lift_off(k: f64, td: &Touchdown) -> (f64, f64) {
    let t = AsymptoticTerms::new(k, td);
    (PI * t.eps, t.first_order_lift_off_angle())
}

/// Second-order lift-off `(T_c, theta_lo)` at stiffness `k` (what [`AsymptoticStance`] uses),
/// whose errors fall as `eps^3`.
pub fn second_order_lift_off(k: f64, td: &Touchdown) -> (f64, f64) {
    let t = AsymptoticTerms::new(k, td);
    (t.contact_time(), t.lift_off_angle())
}

/// The stiffness at which the model's stance is symmetric, `theta_lo = +alpha`: the root of
/// `Omega (4 L_d - 2 c / L_d) eps^2 + pi Omega eps - 2 alpha = 0` in `eps` continuous with the
/// first-order `eps = 2 alpha / (pi Omega)`, as `K = 1 / eps^2`. `None` when there is none
/// (`alpha <= 0`, `Omega <= 0`, `L_d <= 0`, or no real root).
pub fn symmetric_stiffness(td: &Touchdown) -> Option<f64> {
    let t = AsymptoticTerms::new(1.0, td);
    if !(td.alpha > 0.0 && t.omega > 0.0 && t.l_d > 0.0) {
        return None;
    }
    let a = t.omega * (4.0 * t.l_d - 2.0 * t.c / t.l_d);
    let b = PI * t.omega;
    let disc = b * b + 8.0 * a * td.alpha;
    if !(disc >= 0.0) {
        return None;
    }
    // 2 c0 / (b + sqrt(disc)) with c0 = 2 alpha: no cancellation whatever the sign of a.
    let eps = 4.0 * td.alpha / (b + disc.sqrt());
    let k = 1.0 / (eps * eps);
    k.is_finite().then_some(k)
}

impl StanceModel for AsymptoticStance {
    fn name(&self) -> &'static str {
        "asymptotic"
    }

    /// Failures: `no_flight` without stiffness or without compression (`L_d <= 0`), as the
    /// other models; `fall` when the first-order compression reaches the whole leg or the leg
    /// passes the horizontal; `no_lift_off` where the expansion gives no lift-off (a contact
    /// time `T_c <= 0`, or a lift-off angle and rate that need more than the available energy:
    /// a negative radicand of `L'_lo`); then the shared lift-off checks.
    fn rest_length_return(&self, k: f64, td: &Touchdown) -> Result<LiftOff, Failure> {
        let t = AsymptoticTerms::new(k, td);
        if !(k > 0.0 && k.is_finite() && t.l_d > 0.0) {
            return Err(Failure::NoFlight);
        }
        let max_compression = t.max_compression();
        if max_compression >= 1.0 {
            return Err(Failure::Fall);
        }
        let t_c = t.contact_time();
        if !(t_c > 0.0) {
            return Err(Failure::NoLiftOff);
        }
        let th = t.lift_off_angle();
        // theta is monotone along the expansion: the end points bound |theta|.
        if th.abs() >= FRAC_PI_2 || td.alpha.abs() >= FRAC_PI_2 {
            return Err(Failure::Fall);
        }
        let h = lift_off_angle_rate(&t, t_c, th);
        let (sn, cs) = th.sin_cos();
        let radicand = t.radial_speed_squared(cs, h);
        if !(radicand >= 0.0) {
            return Err(Failure::NoLiftOff);
        }
        let dl = radicand.sqrt();
        // The Cartesian state at L = 1 (as `cartesian(1.0, th, dl, h)`).
        let state = State {
            x: sn,
            y: cs,
            vx: dl * sn + h * cs,
            vy: dl * cs - h * sn,
        };
        // The energy change measured from the states (zero up to rounding), as for the other
        // closed forms. Both are at L = 1, where the spring holds no energy: the height is
        // cos(alpha) at touchdown, cos(theta_lo) at lift-off.
        let e0 = t.cos_alpha + 0.5 * (td.vx * td.vx + td.vy * td.vy);
        Ok(LiftOff {
            duration: t_c,
            state,
            max_compression,
            energy_drift: (state.flight_energy() - e0) / e0,
            stats: Stats::default(),
            work: None,
        })
    }

    /// States along the expansion ([`AsymptoticTerms::polar`]). Its residual at the contact
    /// time against the lift-off state (of the order of the neglected terms; the largest is
    /// `O(eps^2)` in `L'`) is spread linearly in time over the stance, so the samples start at
    /// the touchdown and end at the lift-off state exactly.
    fn sample(&self, k: f64, td: &Touchdown, times: &[f64]) -> Vec<State> {
        let t = AsymptoticTerms::new(k, td);
        let t_c = t.contact_time();
        let th_lo = t.lift_off_angle();
        let h_lo = lift_off_angle_rate(&t, t_c, th_lo);
        let radicand = t.radial_speed_squared(th_lo.cos(), h_lo);
        let (l1, th1, dl1, dth1) = t.polar(t_c);
        let residual = (
            1.0 - l1,
            th_lo - th1,
            radicand.max(0.0).sqrt() - dl1,
            h_lo - dth1,
        );
        times
            .iter()
            .map(|&time| {
                let (l, th, dl, dth) = t.polar(time);
                let w = if t_c > 0.0 { time / t_c } else { 0.0 };
                cartesian(
                    l + w * residual.0,
                    th + w * residual.1,
                    dl + w * residual.2,
                    dth + w * residual.3,
                )
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flight::touchdown_after;
    use crate::reference::seyfarth2002;

    fn seyfarth() -> (f64, Touchdown) {
        let s = seyfarth2002();
        (s.leg.k, touchdown_after(&s.start, s.leg.alpha).unwrap())
    }

    #[test]
    fn lift_off_is_the_closed_form_at_rest_length() {
        let (k, td) = seyfarth();
        let t = AsymptoticTerms::new(k, &td);
        let lo = AsymptoticStance.stance(k, &td).unwrap();
        let eps = 1.0 / k.sqrt();
        let (l_d, om) = (td.l_d(), td.theta_d());
        let c = om * om - 1.0;
        assert_eq!(lo.duration, eps * (PI - 2.0 * eps * c / l_d));
        let th = -td.alpha + eps * om * (PI + eps * (4.0 * l_d - 2.0 * c / l_d));
        assert!((lo.state.leg_angle() - th).abs() < 1e-15);
        assert!((lo.state.leg_length() - 1.0).abs() < 1e-15);
        let h = lift_off_angle_rate(&t, lo.duration, th);
        assert!((lo.state.angle_rate() - h).abs() < 1e-14);
        // The radial speed is the one that keeps the energy, and it is positive.
        let dl = lo.state.leg_rate();
        let e_td = td.alpha.cos() + 0.5 * (l_d * l_d + om * om);
        let e_lo = th.cos() + 0.5 * (dl * dl + h * h);
        assert!(dl > 0.0 && (e_lo - e_td).abs() < 1e-14 * e_td);
        assert_eq!(
            second_order_lift_off(k, &td),
            (lo.duration, t.lift_off_angle())
        );
        // The same lift-off as the shared closed-form path would build.
        let shared = crate::stance::closed_form_lift_off(
            k,
            &td,
            lo.duration,
            cartesian(1.0, th, dl, h),
            lo.max_compression,
        )
        .unwrap();
        assert!((shared.state.vx - lo.state.vx).abs() < 1e-15);
        assert!((shared.state.vy - lo.state.vy).abs() < 1e-15);
        assert!((shared.energy_drift - lo.energy_drift).abs() < 1e-15);
        assert_eq!(
            first_order_lift_off(k, &td),
            (PI * eps, -td.alpha + PI * eps * om)
        );
    }

    #[test]
    fn expanded_contact_time_and_first_order_root_agree_to_fourth_order() {
        // atan2(x, c) = pi/2 - c/x + c^3/(3 x^3) + O(x^-5) for large x = L_d / eps: the exact
        // root of the first-order u exceeds the expanded contact time by 2 c^3 eps^4 / (3 L_d^3).
        let td = Touchdown::new(1.2, 0.4, 0.1);
        let mut ratios = Vec::new();
        for k in [1e2, 1e3, 1e4] {
            let t = AsymptoticTerms::new(k, &td);
            ratios.push((t.first_order_root() - t.contact_time()) / t.eps.powi(4));
        }
        let t = AsymptoticTerms::new(1.0, &td);
        let limit = 2.0 * t.c.powi(3) / (3.0 * t.l_d.powi(3));
        assert!(
            (ratios[2] - limit).abs() < 1e-3 * limit.abs(),
            "{ratios:?} vs {limit}"
        );
        assert!(
            (ratios[0] - limit).abs() < 0.1 * limit.abs(),
            "{ratios:?} vs {limit}"
        );
    }

    #[test]
    fn max_compression_is_the_minimum_of_the_first_order_u() {
        let (k, td) = seyfarth();
        let t = AsymptoticTerms::new(k, &td);
        let root = t.first_order_root();
        let n = 20_000;
        let min_l = (0..=n)
            .map(|i| t.polar(root * i as f64 / n as f64).0)
            .fold(f64::INFINITY, f64::min);
        assert!((1.0 - min_l - t.max_compression()).abs() < 1e-9);
        // At half the root, exactly.
        let (l, _, dl, _) = t.polar(0.5 * root);
        assert!((1.0 - l - t.max_compression()).abs() < 1e-14 && dl.abs() < 1e-14);
        // L' of the samples is the derivative of L.
        let h = 1e-6;
        for x in [0.1, 0.4, 0.8] {
            let tm = x * root;
            let fd = (t.polar(tm + h).0 - t.polar(tm - h).0) / (2.0 * h);
            assert!((fd - t.polar(tm).2).abs() < 1e-8);
        }
    }

    #[test]
    fn samples_start_at_touchdown_and_end_at_lift_off() {
        let (k, td) = seyfarth();
        let lo = AsymptoticStance.stance(k, &td).unwrap();
        let s = AsymptoticStance.sample(k, &td, &[0.0, 0.5 * lo.duration, lo.duration]);
        for (a, b) in [(s[0], td.state()), (s[2], lo.state)] {
            assert!(
                (a.x - b.x).abs() < 1e-14 && (a.y - b.y).abs() < 1e-14,
                "{a:?} {b:?}"
            );
            assert!(
                (a.vx - b.vx).abs() < 1e-14 && (a.vy - b.vy).abs() < 1e-14,
                "{a:?} {b:?}"
            );
        }
        // Mid-stance is compressed by about the largest compression.
        assert!((1.0 - s[1].leg_length() - lo.max_compression).abs() < 0.01);
    }

    #[test]
    fn failures_are_named() {
        let m = AsymptoticStance;
        // No compression at touchdown, or no stiffness.
        assert_eq!(
            m.stance(20.0, &Touchdown::new(1.0, 0.0, 0.0)),
            Err(Failure::NoFlight)
        );
        assert_eq!(
            m.stance(f64::NAN, &Touchdown::new(1.0, 0.3, 0.2)),
            Err(Failure::NoFlight)
        );
        // A leg too soft to carry the weight collapses.
        assert_eq!(
            m.stance(0.5, &Touchdown::new(0.5, 0.3, 0.3)),
            Err(Failure::Fall)
        );
        // Fast rotation with hardly any compression: the expanded contact time is negative.
        let fast = Touchdown::new(3.0, 0.01, 0.0);
        assert!(AsymptoticTerms::new(100.0, &fast).contact_time() < 0.0);
        assert_eq!(m.stance(100.0, &fast), Err(Failure::NoLiftOff));
        // Nearly no speed: the lift-off angle and rate need more energy than there is.
        let slow = Touchdown::new(0.05, 0.0, 0.1);
        let t = AsymptoticTerms::new(25.0, &slow);
        let th = t.lift_off_angle();
        let h = lift_off_angle_rate(&t, t.contact_time(), th);
        assert!(t.radial_speed_squared(th.cos(), h) < 0.0);
        assert!(t.l_d.powi(2) + t.omega.powi(2) + 2.0 * (0.1f64.cos() - th.cos()) - h * h < 0.0);
        assert_eq!(m.stance(25.0, &slow), Err(Failure::NoLiftOff));
        // Straight down onto a vertical leg: no forward speed at lift-off (the shared check).
        assert_eq!(
            m.stance(20.0, &Touchdown::new(0.0, 0.2, 0.1)),
            Err(Failure::BounceBackwards)
        );
    }

    #[test]
    fn symmetric_stiffness_solves_the_quadratic_or_is_none() {
        let td = Touchdown::new(1.2, 0.4, 0.1);
        let k = symmetric_stiffness(&td).unwrap();
        assert!((AsymptoticTerms::new(k, &td).lift_off_angle() - td.alpha).abs() < 1e-15);
        assert_eq!(symmetric_stiffness(&Touchdown::new(1.2, 0.4, 0.0)), None);
        assert_eq!(symmetric_stiffness(&Touchdown::new(-1.0, 0.4, 0.1)), None);
    }
}
