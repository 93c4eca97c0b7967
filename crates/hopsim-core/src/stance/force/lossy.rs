//! Legs that lose and gain energy in stance: laws whose force depends on more than the leg's
//! length (a damper's rate, an actuator's state, the time since touchdown). Each integrates
//! its own stance with the extra states it needs ([`LossyLeg::lossy_stance`], DOP853 on the
//! `N`-dimensional system with the event location of the body's stance) and accounts for the
//! work of its damper and actuator ([`EnergyFlow`]), which must balance the body's energy
//! change.

use super::LegForce;
use crate::integrate::{dop853_step, Rhs, StepView, Tolerances};
use crate::model::{Failure, State, Touchdown};
use crate::stance::{EnergyFlow, LiftOff};

/// What a lossy leg's stance integration is configured with (the numerical stance's
/// settings apart from its law).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LossySettings {
    /// Step-size control tolerances.
    pub tolerances: Tolerances,
    /// Bound on the dimensionless stance duration; beyond it: `no_lift_off`.
    pub max_duration: f64,
}

/// The body's states along a stance, for trajectories: each with the leg's force along the
/// leg (body weights), which for a lossy leg depends on more than its length.
pub type Trace = Vec<(State, f64)>;

/// A leg law with states of its own: it integrates its stance itself.
pub trait LossyLeg: LegForce {
    /// The stance at stiffness `k` from `td` until lift-off (without the checks of
    /// [`crate::stance::check_lift_off`]), or the failure that ends it; when `times` is given,
    /// also the body's states and leg forces at `times(t_end)` since touchdown (`t_end` the
    /// contact time, or the time the integration ended at), each within `[0, t_end]`.
    fn lossy_stance(
        &self,
        settings: &LossySettings,
        k: f64,
        td: &Touchdown,
        times: Option<&dyn Fn(f64) -> Vec<f64>>,
    ) -> (Result<LiftOff, Failure>, Trace);
}

/// The body state of an `N`-dimensional stance state (its first four components).
#[inline(always)]
pub(crate) fn body<const N: usize>(y: &[f64; N]) -> State {
    State {
        x: y[0],
        y: y[1],
        vx: y[2],
        vy: y[3],
    }
}

/// The stance state at `times` from the recorded accepted steps `steps`: each from a single
/// DOP853 step re-taken from the start of the step that holds it (no interpolant), with its
/// leg force `force(y)`.
pub(crate) fn trace_steps<S: Rhs<N>, const N: usize>(
    sys: &S,
    steps: &[StepView<N>],
    times: &[f64],
    force: impl Fn(&[f64; N]) -> f64,
) -> Trace {
    if steps.is_empty() {
        return Vec::new();
    }
    times
        .iter()
        .map(|&t| {
            let i = steps.partition_point(|s| s.t1 < t).min(steps.len() - 1);
            let s = &steps[i];
            let h = (t - s.t0).clamp(0.0, s.t1 - s.t0);
            let y = if h == 0.0 {
                s.y0
            } else {
                dop853_step(sys, &s.y0, &s.f0, h)
            };
            (body(&y), force(&y))
        })
        .collect()
}

/// The failure that ends a lossy stance at an accepted step, if any: the body at the ground,
/// or the leg nearly fully compressed.
#[inline(always)]
pub(crate) fn fallen<const N: usize>(y: &[f64; N]) -> bool {
    y[1] <= 0.0 || y[0] * y[0] + y[1] * y[1] < 1e-6
}

/// The lift-off of a lossy stance from the touchdown state `s0` to `lo` after `duration`,
/// with the work `flow`, the smallest leg length `min_l` and the integration work `stats`:
/// its energy drift is what the work does not account for, `(e_lo - e_td - W) / e_td`.
#[inline]
pub(crate) fn lossy_lift_off(
    s0: &State,
    lo: State,
    duration: f64,
    min_l: f64,
    flow: EnergyFlow,
    stats: crate::integrate::Stats,
) -> Result<LiftOff, Failure> {
    if lo.y <= 0.0 {
        return Err(Failure::Fall);
    }
    let (e0, e1) = (s0.flight_energy(), lo.flight_energy());
    Ok(LiftOff {
        duration,
        state: lo,
        max_compression: 1.0 - min_l,
        energy_drift: (e1 - e0 - flow.total()) / e0,
        stats,
        work: Some(flow),
    })
}

/// The stance of a lossy leg `L` with the numerical stance's settings: what
/// [`crate::stance::NumericalStance`] runs for such a law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LossyStance<L> {
    /// The integration settings.
    pub settings: LossySettings,
    /// The leg.
    pub law: L,
}

impl<L: LossyLeg> LossyStance<L> {
    /// The integration settings of `stance` with the lossy law `law`.
    #[inline]
    pub fn with_law<G>(stance: &crate::stance::IntegratedStance<G>, law: L) -> Self {
        LossyStance {
            settings: LossySettings {
                tolerances: stance.tolerances,
                max_duration: stance.max_duration,
            },
            law,
        }
    }

    /// The stance until lift-off, without the lift-off checks. (A lossy leg's steps have more
    /// states than the body's: `record`, for the body's steps, is left as it is.)
    #[inline]
    pub fn to_rest_length(
        &self,
        k: f64,
        td: &Touchdown,
        record: Option<&mut Vec<StepView>>,
    ) -> Result<LiftOff, Failure> {
        let _ = record;
        self.law.lossy_stance(&self.settings, k, td, None).0
    }

    /// The stance with the lift-off checks.
    #[inline]
    pub fn integrate(
        &self,
        k: f64,
        td: &Touchdown,
        record: Option<&mut Vec<StepView>>,
    ) -> Result<LiftOff, Failure> {
        let lo = self.to_rest_length(k, td, record)?;
        crate::stance::check_lift_off(&lo.state)?;
        Ok(lo)
    }

    /// [`integrate`](Self::integrate) from each of `items`.
    #[inline]
    pub fn stances(&self, items: &[(f64, Touchdown)]) -> Vec<Result<LiftOff, Failure>> {
        items
            .iter()
            .map(|(k, td)| self.integrate(*k, td, None))
            .collect()
    }

    /// The stance with the body's states and leg forces at `times(duration)`.
    #[inline]
    pub fn stance_traced(
        &self,
        k: f64,
        td: &Touchdown,
        times: &dyn Fn(f64) -> Vec<f64>,
    ) -> Result<(LiftOff, Trace), Failure> {
        let (lo, trace) = self.law.lossy_stance(&self.settings, k, td, Some(times));
        let lo = lo?;
        crate::stance::check_lift_off(&lo.state)?;
        Ok((lo, trace))
    }

    /// The stance with the body's states at `times(duration)`.
    #[inline]
    pub fn stance_sampled(
        &self,
        k: f64,
        td: &Touchdown,
        times: &dyn Fn(f64) -> Vec<f64>,
    ) -> Result<(LiftOff, Vec<State>), Failure> {
        let (lo, trace) = self.stance_traced(k, td, times)?;
        Ok((lo, trace.into_iter().map(|(s, _)| s).collect()))
    }

    /// The body's states at `times` since touchdown (as far as the stance goes).
    #[inline]
    pub fn sample(&self, k: f64, td: &Touchdown, times: &[f64]) -> Vec<State> {
        let times = |_: f64| times.to_vec();
        let (_, trace) = self.law.lossy_stance(&self.settings, k, td, Some(&times));
        trace.into_iter().map(|(s, _)| s).collect()
    }
}
