//! The paper's boundary-value problem (15): the stiffness `K*` and contact time `T*` of the
//! symmetric stance (lift-off at `theta = +alpha` when `L` returns to 1), solved by shooting on
//! `K` with the secant method and a bracketing fallback; and its closed-form approximations
//! `T~c` (19), `K~` (22), `K~*` (24), `theta~` (18) and `L~` (20).

use crate::model::Touchdown;
use crate::stance::{Failure, LiftOff, StanceModel};
use serde::Serialize;
use std::f64::consts::PI;

/// Why the boundary-value problem has no answer.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BvpError {
    /// The touchdown state is not one the problem is posed for (the text says which value).
    #[error("invalid touchdown state: {0}")]
    InvalidInput(String),
    /// No stiffness gives a symmetric stance.
    #[error(
        "no symmetric stance exists for V_X = {}, V_Y = {}, alpha = {} rad: {reason}",
        crate::text::fmt_num(*vx), crate::text::fmt_num(*vy), crate::text::fmt_num(*alpha)
    )]
    NoSolution {
        /// Forward Froude number at touchdown.
        vx: f64,
        /// Downward Froude number at touchdown.
        vy: f64,
        /// Angle of attack from the vertical, rad.
        alpha: f64,
        /// What the shooting found.
        reason: String,
    },
    /// The shooting did not converge.
    #[error("shooting did not converge in {iterations} iterations (last K = {k}, residual {residual:e})")]
    NotConverged {
        /// Stance integrations used.
        iterations: usize,
        /// The last stiffness tried.
        k: f64,
        /// Its residual `theta(T) - alpha`.
        residual: f64,
    },
}

/// The solution of the boundary-value problem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BvpSolution {
    /// Dimensionless stiffness `K*`.
    pub k_star: f64,
    /// Dimensionless contact time `T*`.
    pub t_star: f64,
    /// Stance integrations used.
    pub iterations: usize,
    /// `theta(T*) - alpha` at the solution.
    pub residual: f64,
    /// The stance at `K*`.
    pub lift_off: LiftOff,
}

fn check(td: &Touchdown) -> Result<(), BvpError> {
    let ok = |v: f64| v.is_finite() && v > 0.0;
    if !ok(td.vx) {
        return Err(BvpError::InvalidInput(format!(
            "V_X must be a positive number, got {}",
            td.vx
        )));
    }
    if !ok(td.vy) {
        return Err(BvpError::InvalidInput(format!(
            "V_Y must be a positive number (downward speed), got {}",
            td.vy
        )));
    }
    if !(ok(td.alpha) && td.alpha < PI / 2.0) {
        return Err(BvpError::InvalidInput(format!(
            "alpha must be in (0, pi/2) rad from the vertical, got {}",
            td.alpha
        )));
    }
    Ok(())
}

/// Shooting residual `theta(T_lo) - alpha`; `+inf` when the leg is too soft to return to its
/// rest length (the body falls or never lifts off), NaN for other failures; with the failure.
fn residual_or_failure<M: StanceModel>(
    stance: &M,
    k: f64,
    td: &Touchdown,
) -> ((f64, Option<LiftOff>), Option<Failure>) {
    match stance.rest_length_return(k, td) {
        Ok(lo) => ((lo.state.leg_angle() - td.alpha, Some(lo)), None),
        Err(f @ (Failure::Fall | Failure::NoLiftOff)) => ((f64::INFINITY, None), Some(f)),
        Err(f) => ((f64::NAN, None), Some(f)),
    }
}

/// Solves (15) for `K*` and `T*` by shooting on `K`, with any stance model (each model has its
/// own symmetric stiffness: for the paper's approximate stance it is `K~` of (22)).
///
/// Starts from `K~*` (24), takes secant steps while they stay inside the bracket known so far,
/// and falls back to bisection (in `log K`) or bracket expansion otherwise. The iterations use
/// the model's map configuration ([`StanceModel::for_maps`]); the returned lift-off is
/// computed with `stance` as given.
pub fn solve<M: StanceModel + Copy>(td: &Touchdown, stance: &M) -> Result<BvpSolution, BvpError> {
    check(td)?;
    let full = *stance;
    let stance = stance.for_maps();
    let no_solution = |reason: &str| BvpError::NoSolution {
        vx: td.vx,
        vy: td.vy,
        alpha: td.alpha,
        reason: reason.to_string(),
    };
    let guess = k_tilde_star(td);
    let k0 = if guess.is_finite() && guess > 1.0 {
        guess
    } else {
        10.0
    };
    let (k_min, k_max) = (1e-3, 1e9);
    // Bracket: f(k_soft) > 0 (lifts off past +alpha), f(k_stiff) < 0.
    let mut soft: Option<f64> = None;
    let mut stiff: Option<f64> = None;
    let mut evals = 0usize;
    // The failure at the softest-side bound, when the leg there does not return at all.
    let mut soft_failure: Option<Failure> = None;
    let mut eval = |k: f64, soft: &mut Option<f64>, stiff: &mut Option<f64>| {
        evals += 1;
        let ((f, lo), failure) = residual_or_failure(&stance, k, td);
        if f > 0.0 {
            if soft.is_none_or(|s| k >= s) {
                soft_failure = failure;
            }
            *soft = Some(soft.map_or(k, |s: f64| s.max(k)));
        } else if f < 0.0 {
            *stiff = Some(stiff.map_or(k, |s: f64| s.min(k)));
        }
        (f, lo)
    };
    let (mut ka, (mut fa, _)) = (k0, eval(k0, &mut soft, &mut stiff));
    let mut kb = k0 * 1.05;
    let (mut fb, mut lob) = eval(kb, &mut soft, &mut stiff);
    for _ in 0..200 {
        if fb.is_nan() {
            return Err(no_solution(
                "the stance ends before the leg regains its length",
            ));
        }
        if let Some(lo) = lob {
            let tol_k = 1e-13 * kb;
            let narrow = (kb - ka).abs() < tol_k;
            if narrow && fb.abs() > 1e-6 {
                // Name what happens on each side of the jump: a softer leg that does not
                // return (the body falls) against a lift-off short of +alpha (or backwards).
                let stiff_side = if lo.state.vx <= 0.0 {
                    "the runner bounces backwards".to_string()
                } else {
                    format!(
                        "the leg lifts off at theta = {} rad, short of +alpha",
                        crate::text::fmt_num(lo.state.leg_angle())
                    )
                };
                let reason = match soft_failure {
                    Some(f) => format!(
                        "just below K = {} {} ({}); from it on {stiff_side}",
                        crate::text::fmt_num(kb),
                        f.describe(),
                        f.name()
                    ),
                    None => "the lift-off angle jumps past +alpha without reaching it".into(),
                };
                return Err(no_solution(&reason));
            }
            if fb.abs() < 1e-13 || narrow {
                return Ok(BvpSolution {
                    k_star: kb,
                    t_star: lo.duration,
                    iterations: evals,
                    residual: fb,
                    lift_off: full.rest_length_return(kb, td).unwrap_or(lo),
                });
            }
        }
        // Secant proposal, accepted only inside the bracket.
        let mut next = if fa.is_finite() && fb.is_finite() && fa != fb {
            kb - fb * (kb - ka) / (fb - fa)
        } else {
            f64::NAN
        };
        let inside = |k: f64| {
            k.is_finite() && k > k_min && soft.is_none_or(|s| k > s) && stiff.is_none_or(|s| k < s)
        };
        if !inside(next) {
            next = match (soft, stiff) {
                (Some(s), Some(t)) => (s * t).sqrt(),
                (None, Some(t)) => t / 4.0,
                (Some(s), None) => s * 4.0,
                (None, None) => return Err(no_solution("no usable residual")),
            };
        }
        if next < k_min || next > k_max {
            return Err(no_solution(if next < k_min {
                "even a very soft leg lifts off before theta = +alpha"
            } else {
                "even a very stiff leg does not reach theta = +alpha"
            }));
        }
        ka = kb;
        fa = fb;
        kb = next;
        (fb, lob) = eval(kb, &mut soft, &mut stiff);
    }
    Err(BvpError::NotConverged {
        iterations: evals,
        k: kb,
        residual: fb,
    })
}

/// `T~c = log((theta_d + alpha) / (theta_d - alpha))` (19); `None` unless `theta_d > alpha`.
pub fn t_c_tilde(td: &Touchdown) -> Option<f64> {
    let th = td.theta_d();
    (th > td.alpha).then(|| ((th + td.alpha) / (th - td.alpha)).ln())
}

/// `K~ = w~^2` with `w~` the root of (22), `w = 2 (pi - atan(w L_d)) / T~c`.
pub fn k_tilde(td: &Touchdown) -> Option<f64> {
    let tc = t_c_tilde(td)?;
    let ld = td.l_d();
    // h(w) = w Tc / 2 + atan(w L_d) - pi is increasing from -pi: one root.
    let h = |w: f64| 0.5 * w * tc + (w * ld).atan() - PI;
    let dh = |w: f64| 0.5 * tc + ld / (1.0 + (w * ld).powi(2));
    let (mut lo, mut hi) = (0.0, 2.0 * PI / tc);
    let mut w = 0.5 * (lo + hi);
    for _ in 0..200 {
        let v = h(w);
        if v < 0.0 {
            lo = w
        } else {
            hi = w
        }
        let mut n = w - v / dh(w);
        if !(n > lo && n < hi) {
            n = 0.5 * (lo + hi);
        }
        if (n - w).abs() <= 1e-15 * w {
            w = n;
            break;
        }
        w = n;
    }
    Some(w * w)
}

/// `K~* = (pi theta_d / (2 alpha))^2` (24), the leading order of `K*` as `alpha -> 0`.
pub fn k_tilde_star(td: &Touchdown) -> f64 {
    (PI * td.theta_d() / (2.0 * td.alpha)).powi(2)
}

/// `theta~(T) = theta_d sinh(T) - alpha cosh(T)` (18).
pub fn theta_tilde(td: &Touchdown, t: f64) -> f64 {
    crate::stance::approximate::theta(td, t)
}

/// `L~(T) = 1 - L_d sin(w T) / w - (1 - cos(w T)) / w^2`, `w = sqrt(K)` (20).
pub fn l_tilde(td: &Touchdown, k: f64, t: f64) -> f64 {
    crate::stance::approximate::leg_length(k, td, t)
}

/// Everything `hopsim solve` reports.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BvpReport {
    /// Forward Froude number at touchdown `V_X`.
    pub vx: f64,
    /// Downward Froude number at touchdown `V_Y`.
    pub vy: f64,
    /// Angle of attack from the vertical (rad).
    pub alpha_rad: f64,
    /// Stiffness K* of the symmetric stance.
    pub k_star: f64,
    /// Contact time T* of the symmetric stance.
    pub t_star: f64,
    /// Approximation K~ of (22) (null where T~c is undefined).
    pub k_tilde: Option<f64>,
    /// Approximation K~* of (24).
    pub k_tilde_star: f64,
    /// Approximation T~c of (19) (null unless theta_d > alpha).
    pub t_c_tilde: Option<f64>,
    /// Forward lift-off velocity at `K*` (equals `V_X` for a symmetric stance).
    pub lift_off_vx: f64,
    /// Vertical lift-off velocity at `K*`, positive upward (equals `V_Y` for a symmetric stance).
    pub lift_off_vy: f64,
    /// Largest compression `1 - L_min` at `K*`.
    pub max_compression: f64,
    /// Stance integrations used.
    pub iterations: usize,
}

/// Solves the problem with `stance` and evaluates the approximations.
pub fn report<M: StanceModel + Copy>(td: &Touchdown, stance: &M) -> Result<BvpReport, BvpError> {
    let sol = solve(td, stance)?;
    Ok(BvpReport {
        vx: td.vx,
        vy: td.vy,
        alpha_rad: td.alpha,
        k_star: sol.k_star,
        t_star: sol.t_star,
        k_tilde: k_tilde(td),
        k_tilde_star: k_tilde_star(td),
        t_c_tilde: t_c_tilde(td),
        lift_off_vx: sol.lift_off.state.vx,
        lift_off_vy: sol.lift_off.state.vy,
        max_compression: sol.lift_off.max_compression,
        iterations: sol.iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stance::NumericalStance;

    #[test]
    fn mcmahon_cheng_example_matches_the_paper() {
        // Section 4: V_X = 1.60, V_Y = 0.245, alpha = 0.50 give T* = 0.622, K* = 15.493.
        let td = Touchdown::new(1.60, 0.245, 0.50);
        let s = solve(&td, &NumericalStance::default()).unwrap();
        // Recomputed K* = 15.49362: the published value differs by 4e-5 relative.
        assert!((s.k_star - 15.493).abs() < 1e-3, "K* = {}", s.k_star);
        assert!((s.t_star - 0.622).abs() < 5e-4, "T* = {}", s.t_star);
        assert!(s.residual.abs() < 1e-12);
        assert!(s.iterations < 15, "{} iterations", s.iterations);
    }

    #[test]
    fn symmetric_stance_mirrors_touchdown() {
        let td = Touchdown::new(1.60, 0.245, 0.50);
        let s = solve(&td, &NumericalStance::default()).unwrap();
        let lo = s.lift_off.state;
        assert!((lo.vx - td.vx).abs() < 1e-8, "vx {}", lo.vx - td.vx);
        assert!((lo.vy - td.vy).abs() < 1e-8, "vy {}", lo.vy - td.vy);
        assert!((lo.leg_angle() - td.alpha).abs() < 1e-10);
    }

    #[test]
    fn the_approximate_model_has_k_tilde_as_its_symmetric_stiffness() {
        // The paper's linearised stance (17) is symmetric exactly when (21) holds, whose root
        // is K~ of (22): shooting with that model must land on K~, computed independently.
        use crate::stance::{ApproximateStance, GeyerStance};
        let td = Touchdown::new(1.60, 0.245, 0.50);
        let s = solve(&td, &ApproximateStance).unwrap();
        let want = k_tilde(&td).unwrap();
        assert!(
            (s.k_star - want).abs() < 1e-9 * want,
            "{} vs {want}",
            s.k_star
        );
        assert!(s.residual.abs() < 1e-12);
        // Geyer's model has its own, close to the numerical K* (15.4936).
        let g = solve(&td, &GeyerStance).unwrap();
        assert!((g.k_star - 15.4936).abs() < 0.05 * 15.4936, "{}", g.k_star);
        let lo = g.lift_off.state;
        assert!((lo.leg_angle() - td.alpha).abs() < 1e-10);
    }

    #[test]
    fn k_tilde_solves_equation_22() {
        let td = Touchdown::new(1.0, 0.1, 0.1);
        let k = k_tilde(&td).unwrap();
        let w = k.sqrt();
        let tc = t_c_tilde(&td).unwrap();
        let rhs = 2.0 * (PI - (w * td.l_d()).atan()) / tc;
        assert!((w - rhs).abs() < 1e-12);
        // And L~ returns to 1 at T~c with that w (21).
        assert!((l_tilde(&td, k, tc) - 1.0).abs() < 1e-12);
        assert!((theta_tilde(&td, tc) - td.alpha).abs() < 1e-12);
    }

    #[test]
    fn impossible_inputs_are_errors() {
        let s = NumericalStance::default();
        assert!(matches!(
            solve(&Touchdown::new(-1.0, 0.2, 0.3), &s),
            Err(BvpError::InvalidInput(_))
        ));
        assert!(matches!(
            solve(&Touchdown::new(1.0, 0.2, 1.7), &s),
            Err(BvpError::InvalidInput(_))
        ));
        // Too slow to carry the mass over the foot: no symmetric stance.
        let e = solve(&Touchdown::new(0.05, 0.3, 0.5), &s).unwrap_err();
        assert!(matches!(e, BvpError::NoSolution { .. }), "{e}");
    }
}
