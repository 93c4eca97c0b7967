//! The one-step methods of the native drivers behind one interface: DOP853 for any system,
//! RKN12(10) for second-order systems with position-only forces (trial step, plain step,
//! side-by-side trials, the controller's error root, the first step).

use super::step::LaneStages;
use super::{Rhs, Tolerances, Vec4};

/// An embedded explicit one-step method as the native drivers use it: its constants and
/// the controller's error root.
pub(super) trait Method {
    /// Evaluations of a trial step beyond `f(y)`.
    const TRIAL_EVALUATIONS: u32;
    /// Factor on the system's first-step hint ([`Rhs::step_hint`], written for DOP853).
    const HINT_SCALE: f64;
    /// Whether a located event may end with a third-order Taylor step when the system gives
    /// its jerk ([`Rhs::jerk`]); DOP853 keeps the second-order one, as the ode_solvers driver.
    const JERK_FINISH: bool;

    /// `err^(1/(q + 1))`, `q` the order of the error estimate, for the step-size controller.
    fn error_root(err: f64) -> f64;
}

/// The steps of a method on `N`-dimensional systems (DOP853 for any `N`, RKN12(10) for the
/// body state).
pub(super) trait Stepper<const N: usize>: Method {
    /// A step of size `h` from `y` (`f = f(y)`): the new state and its scaled error.
    fn trial<S: Rhs<N> + ?Sized>(
        sys: &S,
        y: &[f64; N],
        f: &[f64; N],
        h: f64,
        tol: &Tolerances,
    ) -> ([f64; N], f64);

    /// A step of size `h` from `y` without the error estimate.
    fn step<S: Rhs<N> + ?Sized>(sys: &S, y: &[f64; N], f: &[f64; N], h: f64) -> [f64; N];
}

/// Trial steps of `L` lanes of the body state side by side.
pub(super) trait LaneMethod: Stepper<4> {
    /// [`trial`](Stepper::trial) of `L` lanes side by side, each equal to the bit to its own.
    fn trial_lanes<S: Rhs, const L: usize>(
        sys: &[S; L],
        y: &[Vec4; L],
        f: &[Vec4; L],
        h: &[f64; L],
        tol: &Tolerances,
        room: &mut LaneStages<L>,
    ) -> [(Vec4, f64); L];
}

/// Dormand–Prince 8(5,3) (Hairer's DOP853); its steps are in `step`.
pub(super) struct Dop853;

/// Dormand, El-Mikkawy & Prince's RKN12(10); its steps are in `rkn`.
pub(super) struct Rkn12;

/// `x^(1/11)` to within 1e-4 (relative) for positive normal `x`, plenty for a step-size
/// controller, at a tenth of `powf`'s cost, which the next step waits for: with `x = m 2^e`,
/// `m` in `[1, 2)` and `e = 11 q + r`, it is `m^(1/11) 2^(r/11) 2^q`, `m^(1/11)` from its
/// Taylor polynomial of degree 4 at 1.5. Zero, subnormal, infinite and NaN `x` go to `powf`.
#[inline(always)]
pub(super) fn root11(x: f64) -> f64 {
    // 2^(r/11), r = 0..10.
    const TWO_POW: [f64; 11] = [
        1.0,
        1.0650410894399627,
        1.1343125221954626,
        1.2080894444044472,
        1.2866648980094317,
        1.3703509847201236,
        1.4594801056814461,
        1.5544062817709192,
        1.6555065597696215,
        1.7631825099920424,
        1.8778618213234126,
    ];
    // binom(1/11, k) 1.5^(1/11 - k), k = 0..4.
    const TAYLOR: [f64; 5] = [
        1.037548235793919,
        0.0628817112602375,
        -0.01905506401825379,
        0.008083966553198577,
        -0.003919498934884159,
    ];
    if !(x.is_normal() && x > 0.0) {
        return x.powf(1.0 / 11.0);
    }
    let bits = x.to_bits();
    let e = ((bits >> 52) & 0x7ff) as i64 - 1023;
    let m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000);
    let (q, r) = (e.div_euclid(11), e.rem_euclid(11));
    let d = m - 1.5;
    let t = TAYLOR;
    let y = t[0] + d * (t[1] + d * (t[2] + d * (t[3] + d * t[4])));
    // 2^q: |q| <= 94, a normal number.
    let two_q = f64::from_bits(((q + 1023) as u64) << 52);
    y * TWO_POW[r as usize] * two_q
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn root11_is_the_eleventh_root_to_1e4() {
        let mut worst: f64 = 0.0;
        for i in 0..=4000 {
            let x = 10f64.powf(-300.0 + 600.0 * i as f64 / 4000.0);
            worst = worst.max((root11(x) / x.powf(1.0 / 11.0) - 1.0).abs());
        }
        assert!(worst < 1e-4, "{worst}");
        assert!(worst > 1e-6, "a polynomial, not powf: {worst}");
        assert!((root11(2048.0) - 2.0).abs() < 2e-4);
        assert_eq!(root11(0.0), 0.0);
        assert!(root11(f64::NAN).is_nan());
        assert_eq!(root11(f64::INFINITY), f64::INFINITY);
        // Subnormal: powf.
        assert_eq!(root11(1e-310), 1e-310f64.powf(1.0 / 11.0));
    }
}
