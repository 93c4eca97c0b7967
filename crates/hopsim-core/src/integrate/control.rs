//! Hairer's step-size controller, and the constants that configure it. The native drivers run
//! [`StepControl`]; the ode_solvers driver hands the same constants to `Dop853::from_param`, so
//! that both take the same DOP853 steps.

use super::method::Method;

/// Hairer's step-size controller (PI coefficient [`BETA`](Self::BETA) = 0), for DOP853 the
/// same rule as ode_solvers' `Controller` written without `powf` (`err^(1/8)` by three square
/// roots), for another method with its own error root ([`Method::error_root`]).
pub(super) struct StepControl {
    h_max: f64,
    reject: bool,
}

impl StepControl {
    /// Safety factor on the optimal step size.
    pub(super) const SAFETY: f64 = 0.9;
    /// The PI controller's `beta`: 0, a plain (I) controller. [`accept`](Self::accept) is
    /// written for this value.
    pub(super) const BETA: f64 = 0.0;
    /// The new step is at least `FAC_MIN` times the old one...
    pub(super) const FAC_MIN: f64 = 0.333;
    /// ...and at most `FAC_MAX` times.
    pub(super) const FAC_MAX: f64 = 6.0;
    /// Steps (accepted or rejected) before an integration gives up.
    pub(super) const MAX_STEPS: u32 = 100_000;

    /// A controller whose steps never exceed `h_max`.
    #[inline]
    pub(super) fn new(h_max: f64) -> Self {
        Self {
            h_max,
            reject: false,
        }
    }

    /// Accept or reject a step of method `M` of size `h` with scaled error `err`; returns the
    /// next size.
    #[inline(always)]
    pub(super) fn accept<M: Method>(&mut self, err: f64, h: f64) -> (bool, f64) {
        let fac11 = M::error_root(err);
        let fac = (fac11 / Self::SAFETY).clamp(1.0 / Self::FAC_MAX, 1.0 / Self::FAC_MIN);
        let mut h_new = h / fac;
        if err <= 1.0 {
            h_new = h_new.min(self.h_max);
            if self.reject {
                h_new = h_new.min(h);
            }
            self.reject = false;
            (true, h_new)
        } else {
            self.reject = true;
            (false, h / (1.0 / Self::FAC_MIN).min(fac11 / Self::SAFETY))
        }
    }
}

// For DOP853 `accept` takes `err^(1/8)`, the exponent `1/8 - 0.2 beta` of ode_solvers for
// beta = 0, and keeps no memory of the previous error.
const _: () = assert!(StepControl::BETA == 0.0);
