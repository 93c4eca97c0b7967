//! The numerical stance: the full nonlinear equations, integrated in the Cartesian form (6)
//! (no trigonometry in the right-hand side; equivalent to the polar form (11)) with an adaptive
//! 12th-order Runge–Kutta–Nyström method (or DOP853), lift-off located as the rising zero of
//! `L^2 - 1`.

use super::force::lossy::LossyStance;
use super::force::{LawVisitor, LegForce, LegLaw, LinearSpring, LossyLeg, Trace};
use super::{check_lift_off, Failure, LiftOff, StanceModel, StanceSettings};
use crate::integrate::{
    integrate_batch, integrate_to_event, locate, single_step, Backend, Control, Ending, Event,
    Outcome, Rhs, Stats, StepView, Tolerances, Vec4,
};
use crate::model::{State, Touchdown};

/// Stance equations (6) at stiffness `K` for the leg force law `F`:
/// `X'' = (F(1 - L) / L) X`, `Y'' = (F(1 - L) / L) Y - 1`; for the linear spring
/// `X'' = K (1/L - 1) X`, `Y'' = K (1/L - 1) Y - 1`.
#[derive(Debug, Clone, Copy)]
pub struct SlipRhs<F = LinearSpring> {
    /// Dimensionless stiffness `K`.
    pub k: f64,
    /// The leg force law.
    pub law: F,
}

impl<F: LegForce> Rhs for SlipRhs<F> {
    const SECOND_ORDER: bool = true;
    const POSITION_FORCES: bool = true;

    #[inline(always)]
    fn rhs(&self, y: &Vec4) -> Vec4 {
        let (ax, ay) = self.law.pull(self.k, y[0], y[1]);
        [y[2], y[3], ax, ay - 1.0]
    }

    #[inline]
    fn step_hint(&self) -> Option<f64> {
        Some(STEP_HINT / (self.law.stiffness_scale(self.k) + 1.0).sqrt())
    }

    #[inline(always)]
    fn jerk(&self, y: &Vec4, _f: &Vec4) -> Option<[f64; 2]> {
        Some(self.law.pull_rate(self.k, y))
    }
}

/// First step as a fraction of the spring's time scale `1/sqrt(K)`.
const STEP_HINT: f64 = 0.3;

/// Lift-off: `g = X^2 + Y^2 - 1` rises through zero (the leg regains its rest length while
/// lengthening).
pub struct LegAtRest;

impl Event for LegAtRest {
    #[inline(always)]
    fn value(&self, y: &Vec4) -> f64 {
        y[0] * y[0] + y[1] * y[1] - 1.0
    }
    #[inline(always)]
    fn rate(&self, y: &Vec4, _f: &Vec4) -> f64 {
        2.0 * (y[0] * y[2] + y[1] * y[3])
    }
}

/// Maximum compression: `g = X X' + Y Y' = L L'` rises through zero.
pub struct LegStopsShortening;

impl Event for LegStopsShortening {
    #[inline(always)]
    fn value(&self, y: &Vec4) -> f64 {
        y[0] * y[2] + y[1] * y[3]
    }
    #[inline(always)]
    fn rate(&self, y: &Vec4, f: &Vec4) -> f64 {
        y[2] * y[2] + y[3] * y[3] + y[0] * f[2] + y[1] * f[3]
    }
}

/// The integrated stance of a leg with the force law `F`: its settings (tolerances, driver and
/// method, stance time bound) and the law. [`NumericalStance`] is that of any law of the
/// registry ([`LegLaw`], the linear spring by default), its integration compiled for each law
/// and chosen once per stance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntegratedStance<F = LegLaw> {
    /// Step-size control tolerances (default 1e-10, 1e-10).
    pub tolerances: Tolerances,
    /// Which driver and method take the adaptive steps (default: the native RKN12(10)).
    pub backend: Backend,
    /// Bound on the dimensionless stance duration (default 10); beyond it: `no_lift_off`.
    pub max_duration: f64,
    /// Locate the instant of maximum compression precisely (default true). Without it the
    /// largest compression is the one seen at accepted steps, which is enough for the apex map.
    pub locate_max_compression: bool,
    /// The leg force law (default: the linear spring).
    pub law: F,
}

/// The numerical stance: the full nonlinear equations of a leg with any of the registry's force
/// laws (by default the paper's linear spring).
pub type NumericalStance = IntegratedStance<LegLaw>;

impl<F: Default> Default for IntegratedStance<F> {
    #[inline]
    fn default() -> Self {
        Self {
            tolerances: Tolerances::default(),
            backend: Backend::default(),
            max_duration: 10.0,
            locate_max_compression: true,
            law: F::default(),
        }
    }
}

impl<F> IntegratedStance<F> {
    /// The integration settings of `settings` with the leg force law `law`.
    #[inline]
    pub fn with_law<G>(settings: &IntegratedStance<G>, law: F) -> Self {
        IntegratedStance {
            tolerances: settings.tolerances,
            backend: settings.backend,
            max_duration: settings.max_duration,
            locate_max_compression: settings.locate_max_compression,
            law,
        }
    }
}

#[inline]
fn to_vec(s: &State) -> Vec4 {
    [s.x, s.y, s.vx, s.vy]
}

#[inline]
fn to_state(v: &Vec4) -> State {
    State {
        x: v[0],
        y: v[1],
        vx: v[2],
        vy: v[3],
    }
}

/// What the observer finds along the way: the smallest squared leg length, and the failure
/// that ended the integration early (a fall, or the leg outside its law's range).
struct Watch {
    min_l2: f64,
    ended: Option<Failure>,
}

impl Watch {
    const START: Watch = Watch {
        min_l2: 1.0,
        ended: None,
    };
}

impl<F: Copy> IntegratedStance<F> {
    /// The map-speed configuration: no precise maximum-compression location.
    #[inline]
    pub fn for_maps(self) -> Self {
        Self {
            locate_max_compression: false,
            ..self
        }
    }
}

impl<F: LegForce> IntegratedStance<F> {
    /// Integrates one stance; `record` receives every accepted step (the last one cut at
    /// lift-off).
    #[inline]
    pub fn integrate(
        &self,
        k: f64,
        td: &Touchdown,
        record: Option<&mut Vec<StepView>>,
    ) -> Result<LiftOff, Failure> {
        let lo = self.to_rest_length(k, td, record)?;
        check_lift_off(&lo.state)?;
        Ok(lo)
    }

    /// Integrates until the leg regains its rest length, without the lift-off checks of
    /// [`check_lift_off`] (the shooting method needs the angle there whatever the velocity).
    #[inline]
    pub fn to_rest_length(
        &self,
        k: f64,
        td: &Touchdown,
        mut record: Option<&mut Vec<StepView>>,
    ) -> Result<LiftOff, Failure> {
        if !(k > 0.0 && k.is_finite()) || td.l_d() <= 0.0 {
            // No stiffness, or the leg would not be compressed at all.
            return Err(Failure::NoFlight);
        }
        let sys = SlipRhs { k, law: self.law };
        let s0 = td.state();
        let y0 = to_vec(&s0);
        let mut w = Watch::START;
        let law = self.law;
        let mut extra = Stats::default();
        let locate_max = self.locate_max_compression;
        let out = integrate_to_event(
            &sys,
            &LegAtRest,
            0.0,
            y0,
            self.max_duration,
            &self.tolerances,
            self.backend,
            |step| {
                let l2 = step.y1[0] * step.y1[0] + step.y1[1] * step.y1[1];
                if l2 < w.min_l2 {
                    w.min_l2 = l2;
                }
                if locate_max {
                    let e = LegStopsShortening;
                    if e.value(&step.y0) < 0.0 && e.value(&step.y1) >= 0.0 {
                        let (_, ym) = locate(self.backend, &sys, &e, step, &mut extra);
                        let lm = ym[0] * ym[0] + ym[1] * ym[1];
                        w.min_l2 = w.min_l2.min(lm);
                    }
                }
                if let Some(r) = record.as_deref_mut() {
                    r.push(*step);
                }
                w.ended = ending(law, step.y1[1], l2);
                if w.ended.is_some() {
                    return Control::Abort;
                }
                Control::Continue
            },
        );
        let mut stats = out.stats;
        stats.add(&extra);
        finish(self.law, k, &s0, &out, &w, stats)
    }

    /// [`to_rest_length`](Self::to_rest_length) from each of `items` (stiffness, touchdown),
    /// in the order of `items`. In the map configuration with the native driver the stances
    /// are integrated side by side ([`integrate_batch`]), each with the same result to the bit
    /// as on its own; otherwise one after the other.
    #[inline]
    pub fn to_rest_lengths(&self, items: &[(f64, Touchdown)]) -> Vec<Result<LiftOff, Failure>> {
        if self.locate_max_compression || self.backend == Backend::OdeSolvers {
            return items
                .iter()
                .map(|(k, td)| self.to_rest_length(*k, td, None))
                .collect();
        }
        let mut out: Vec<Result<LiftOff, Failure>> = Vec::with_capacity(items.len());
        let mut jobs = Vec::with_capacity(items.len());
        let mut starts = Vec::with_capacity(items.len());
        for (i, (k, td)) in items.iter().enumerate() {
            if !(*k > 0.0 && k.is_finite()) || td.l_d() <= 0.0 {
                out.push(Err(Failure::NoFlight));
            } else {
                // A placeholder until the batch is done.
                out.push(Err(Failure::IntegrationFailed));
                let s0 = td.state();
                jobs.push((
                    SlipRhs {
                        k: *k,
                        law: self.law,
                    },
                    to_vec(&s0),
                ));
                starts.push((i, *k, s0));
            }
        }
        let mut watches: Vec<Watch> = (0..jobs.len()).map(|_| Watch::START).collect();
        let law = self.law;
        let mut observers: Vec<_> = watches
            .iter_mut()
            .map(|w| move |step: &StepView| w.see(law, step))
            .collect();
        let outcomes = integrate_batch(
            self.backend,
            &jobs,
            &LegAtRest,
            0.0,
            self.max_duration,
            &self.tolerances,
            &mut observers,
        );
        drop(observers);
        for ((o, w), (i, k, s0)) in outcomes.iter().zip(&watches).zip(starts) {
            out[i] = finish(self.law, k, &s0, o, w, o.stats);
        }
        out
    }
}

/// The failure that ends a stance at an accepted step with the body at height `y` and the
/// squared leg length `l2`, if any: the leg outside its law's range, or a fall (the body at
/// the ground, or the leg nearly fully compressed).
#[inline(always)]
fn ending<F: LegForce>(law: F, y: f64, l2: f64) -> Option<Failure> {
    if let Some(f) = law.limit(l2) {
        Some(f)
    } else if y <= 0.0 || l2 < 1e-6 {
        Some(Failure::Fall)
    } else {
        None
    }
}

impl Watch {
    /// The map configuration's observer of an accepted step: the smallest leg length seen,
    /// and a failure ([`ending`]) ends it.
    #[inline(always)]
    fn see<F: LegForce>(&mut self, law: F, step: &StepView) -> Control {
        let l2 = step.y1[0] * step.y1[0] + step.y1[1] * step.y1[1];
        if l2 < self.min_l2 {
            self.min_l2 = l2;
        }
        self.ended = ending(law, step.y1[1], l2);
        if self.ended.is_some() {
            return Control::Abort;
        }
        Control::Continue
    }
}

/// The lift-off (or failure) of an integration from `s0` at stiffness `k` that ended as `out`,
/// watched by `w`, with `stats` the work done.
#[inline]
fn finish<F: LegForce>(
    law: F,
    k: f64,
    s0: &State,
    out: &Outcome,
    w: &Watch,
    stats: Stats,
) -> Result<LiftOff, Failure> {
    match out.ending {
        Ending::Event => {}
        Ending::Aborted => return Err(w.ended.unwrap_or(Failure::NoLiftOff)),
        Ending::TimeLimit => return Err(Failure::NoLiftOff),
        Ending::Failed => return Err(Failure::IntegrationFailed),
    }
    let lo = to_state(&out.y);
    if lo.y <= 0.0 {
        // The leg regained its length below the ground: the body fell first.
        return Err(Failure::Fall);
    }
    let e0 = law.energy(k, s0);
    let e1 = law.energy(k, &lo);
    Ok(LiftOff {
        duration: out.t,
        state: lo,
        max_compression: 1.0 - w.min_l2.sqrt(),
        energy_drift: (e1 - e0) / e0,
        stats,
        work: None,
    })
}

impl<F: LegForce> StanceModel for IntegratedStance<F> {
    #[inline]
    fn name(&self) -> &'static str {
        "numerical"
    }

    #[inline]
    fn leg_force(&self, k: f64, compression: f64) -> f64 {
        self.law.force(k, compression)
    }

    #[inline]
    fn joint_angle(&self, compression: f64) -> Option<f64> {
        self.law.joint_angle(compression)
    }

    #[inline]
    fn rest_length_return(&self, k: f64, td: &Touchdown) -> Result<LiftOff, Failure> {
        self.to_rest_length(k, td, None)
    }

    #[inline]
    fn stance(&self, k: f64, td: &Touchdown) -> Result<LiftOff, Failure> {
        self.integrate(k, td, None)
    }

    #[inline]
    fn stances(&self, items: &[(f64, Touchdown)]) -> Vec<Result<LiftOff, Failure>> {
        let mut out = self.to_rest_lengths(items);
        for r in out.iter_mut() {
            if let Ok(lo) = r {
                if let Err(f) = check_lift_off(&lo.state) {
                    *r = Err(f);
                }
            }
        }
        out
    }

    #[inline]
    fn for_maps(self) -> Self {
        IntegratedStance::for_maps(self)
    }

    #[inline]
    fn configured(settings: &StanceSettings) -> Self
    where
        Self: Sized + Default,
    {
        IntegratedStance::with_law(&settings.integration, Self::default().law)
    }

    #[inline]
    fn sample(&self, k: f64, td: &Touchdown, times: &[f64]) -> Vec<State> {
        let mut steps = Vec::new();
        if self.integrate(k, td, Some(&mut steps)).is_err() && steps.is_empty() {
            return Vec::new();
        }
        sample_steps(self.backend, SlipRhs { k, law: self.law }, &steps, times)
    }

    #[inline]
    fn stance_sampled(
        &self,
        k: f64,
        td: &Touchdown,
        times: &dyn Fn(f64) -> Vec<f64>,
    ) -> Result<(LiftOff, Vec<State>), Failure> {
        let mut steps = Vec::new();
        let lo = self.integrate(k, td, Some(&mut steps))?;
        let states = sample_steps(
            self.backend,
            SlipRhs { k, law: self.law },
            &steps,
            &times(lo.duration),
        );
        Ok((lo, states))
    }
}

/// Declares a [`LawVisitor`] that runs `$body` on the stance `$s` of the law once its type is
/// known, with the named values it needs: the one place where a [`NumericalStance`] chooses
/// its law's integration.
macro_rules! on_law {
    ($stance:expr, [$($name:ident: $ty:ty = $value:expr),*], $out:ty, |$s:ident| $body:expr) => {{
        struct OnLaw<'a> {
            stance: &'a NumericalStance,
            $($name: $ty,)*
        }
        impl LawVisitor for OnLaw<'_> {
            type Output = $out;
            #[inline]
            fn visit<F: LegForce>(self, law: F) -> $out {
                let OnLaw { stance, $($name,)* } = self;
                let $s = IntegratedStance::with_law(stance, law);
                $body
            }
            #[inline]
            fn visit_lossy<F: LossyLeg>(self, law: F) -> $out {
                let OnLaw { stance, $($name,)* } = self;
                let $s = LossyStance::with_law(stance, law);
                $body
            }
        }
        let stance: &NumericalStance = $stance;
        stance.law.visit(OnLaw { stance, $($name: $value,)* })
    }};
}

impl NumericalStance {
    /// [`IntegratedStance::integrate`] with the stance's law.
    #[inline]
    pub fn integrate(
        &self,
        k: f64,
        td: &Touchdown,
        record: Option<&mut Vec<StepView>>,
    ) -> Result<LiftOff, Failure> {
        on_law!(self, [k: f64 = k, td: &'a Touchdown = td, record: Option<&'a mut Vec<StepView>> = record],
            Result<LiftOff, Failure>, |s| s.integrate(k, td, record))
    }

    /// [`IntegratedStance::to_rest_length`] with the stance's law.
    #[inline]
    pub fn to_rest_length(
        &self,
        k: f64,
        td: &Touchdown,
        record: Option<&mut Vec<StepView>>,
    ) -> Result<LiftOff, Failure> {
        on_law!(self, [k: f64 = k, td: &'a Touchdown = td, record: Option<&'a mut Vec<StepView>> = record],
            Result<LiftOff, Failure>, |s| s.to_rest_length(k, td, record))
    }
}

impl StanceModel for NumericalStance {
    #[inline]
    fn name(&self) -> &'static str {
        "numerical"
    }

    #[inline]
    fn lossy(&self) -> bool {
        self.law.is_lossy()
    }

    #[inline]
    fn leg_force(&self, k: f64, compression: f64) -> f64 {
        self.law.force(k, compression)
    }

    #[inline]
    fn joint_angle(&self, compression: f64) -> Option<f64> {
        self.law.joint_angle(compression)
    }

    #[inline]
    fn rest_length_return(&self, k: f64, td: &Touchdown) -> Result<LiftOff, Failure> {
        self.to_rest_length(k, td, None)
    }

    #[inline]
    fn stance(&self, k: f64, td: &Touchdown) -> Result<LiftOff, Failure> {
        self.integrate(k, td, None)
    }

    #[inline]
    fn stances(&self, items: &[(f64, Touchdown)]) -> Vec<Result<LiftOff, Failure>> {
        on_law!(self, [items: &'a [(f64, Touchdown)] = items], Vec<Result<LiftOff, Failure>>,
            |s| s.stances(items))
    }

    #[inline]
    fn sample(&self, k: f64, td: &Touchdown, times: &[f64]) -> Vec<State> {
        on_law!(self, [k: f64 = k, td: &'a Touchdown = td, times: &'a [f64] = times], Vec<State>,
            |s| s.sample(k, td, times))
    }

    #[inline]
    fn stance_sampled(
        &self,
        k: f64,
        td: &Touchdown,
        times: &dyn Fn(f64) -> Vec<f64>,
    ) -> Result<(LiftOff, Vec<State>), Failure> {
        on_law!(self, [k: f64 = k, td: &'a Touchdown = td, times: &'a dyn Fn(f64) -> Vec<f64> = times],
            Result<(LiftOff, Vec<State>), Failure>, |s| s.stance_sampled(k, td, times))
    }

    #[inline]
    fn stance_traced(
        &self,
        k: f64,
        td: &Touchdown,
        times: &dyn Fn(f64) -> Vec<f64>,
    ) -> Result<(LiftOff, Trace), Failure> {
        on_law!(self, [k: f64 = k, td: &'a Touchdown = td, times: &'a dyn Fn(f64) -> Vec<f64> = times],
            Result<(LiftOff, Trace), Failure>, |s| s.stance_traced(k, td, times))
    }

    #[inline]
    fn for_maps(self) -> Self {
        IntegratedStance::for_maps(self)
    }

    /// The integration settings with their law ([`StanceSettings::integration`]).
    #[inline]
    fn configured(settings: &StanceSettings) -> Self {
        settings.integration
    }
}

/// States at `times` from the recorded accepted steps of one stance: each from a single step
/// re-taken from the start of the step that contains it, with the stance's method (no
/// interpolant).
#[inline]
fn sample_steps<F: LegForce>(
    backend: Backend,
    sys: SlipRhs<F>,
    steps: &[StepView],
    times: &[f64],
) -> Vec<State> {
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
                single_step(backend, &sys, &s.y0, &s.f0, h)
            };
            to_state(&y)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mcmahon() -> Touchdown {
        Touchdown::new(1.60, 0.245, 0.50)
    }

    /// At this touchdown and stiffness the leg regains its rest length at T = 2.7212 and
    /// shortens again within one long step of RKN12(10): without the look inside the step for a
    /// hidden crossing, the stance went on to the next lift-off, at T = 6.016.
    #[test]
    fn a_lift_off_inside_a_long_step_is_found() {
        let td = Touchdown::new(0.8, 0.2, 0.782051282051282);
        let k = 3.104450973033181;
        let tight = Tolerances {
            rtol: 1e-14,
            atol: 1e-14,
        };
        let reference = NumericalStance {
            tolerances: tight,
            backend: Backend::Native,
            ..NumericalStance::default()
        };
        let want = reference.to_rest_length(k, &td, None).unwrap().duration;
        assert!((want - 2.7212475437711).abs() < 1e-12, "{want}");
        for backend in [Backend::Rkn12, Backend::Native, Backend::OdeSolvers] {
            let st = NumericalStance {
                backend,
                ..NumericalStance::default()
            };
            for st in [st, st.for_maps()] {
                let got = st.to_rest_length(k, &td, None).unwrap().duration;
                assert!(
                    (got - want).abs() < 1e-9,
                    "{backend:?}: {got} against {want}"
                );
            }
        }
    }

    #[test]
    fn energy_is_conserved_to_1e9() {
        for k in [12.0, 15.493, 40.0, 200.0] {
            let lo = NumericalStance::default().stance(k, &mcmahon()).unwrap();
            assert!(
                lo.energy_drift.abs() < 1e-9,
                "K={k}: drift {}",
                lo.energy_drift
            );
        }
    }

    #[test]
    fn backends_agree_to_1e10() {
        let a = NumericalStance::default()
            .stance(15.493, &mcmahon())
            .unwrap();
        for backend in [Backend::Native, Backend::OdeSolvers] {
            let b = NumericalStance {
                backend,
                ..Default::default()
            }
            .stance(15.493, &mcmahon())
            .unwrap();
            assert!((a.duration - b.duration).abs() < 1e-10);
            assert!((a.state.vx - b.state.vx).abs() < 1e-10);
            assert!((a.state.vy - b.state.vy).abs() < 1e-10);
            assert!((a.max_compression - b.max_compression).abs() < 1e-10);
        }
        // At tolerances 1e-14 the two methods agree to rounding.
        let tight = |backend| NumericalStance {
            backend,
            tolerances: Tolerances {
                rtol: 1e-14,
                atol: 1e-14,
            },
            ..Default::default()
        };
        for k in [15.493, 25.0, 70.0] {
            let a = tight(Backend::Rkn12).stance(k, &mcmahon()).unwrap();
            let b = tight(Backend::Native).stance(k, &mcmahon()).unwrap();
            let d = [
                a.duration - b.duration,
                a.state.vx - b.state.vx,
                a.state.vy - b.state.vy,
                a.max_compression - b.max_compression,
            ];
            assert!(d.iter().all(|d| d.abs() < 2e-14), "K {k}: {d:?}");
        }
    }

    #[test]
    fn lift_off_is_at_rest_length() {
        let lo = NumericalStance::default()
            .stance(15.493, &mcmahon())
            .unwrap();
        assert!((lo.state.leg_length() - 1.0).abs() < 1e-14);
        assert!(lo.state.leg_rate() > 0.0);
    }

    #[test]
    fn soft_leg_falls_and_slow_runner_bounces_back() {
        let s = NumericalStance::default();
        // A leg too soft to carry the weight: the body reaches the ground.
        assert_eq!(
            s.stance(0.5, &Touchdown::new(0.5, 0.3, 0.3)),
            Err(Failure::Fall)
        );
        // A soft leg at speed: the mass vaults over the foot and the leg regains its length
        // on the way down.
        assert_eq!(s.stance(5.0, &mcmahon()), Err(Failure::NoFlight));
        // Too slow to vault over the foot: the mass comes back.
        let slow = Touchdown::new(0.1, 0.3, 0.5);
        assert_eq!(s.stance(20.0, &slow), Err(Failure::BounceBackwards));
    }

    #[test]
    fn samples_match_the_located_lift_off() {
        let s = NumericalStance::default();
        let lo = s.stance(15.493, &mcmahon()).unwrap();
        let pts = s.sample(15.493, &mcmahon(), &[0.0, 0.5 * lo.duration, lo.duration]);
        assert!((pts[0].leg_length() - 1.0).abs() < 1e-15);
        assert!(pts[1].leg_length() < 0.9);
        assert!((pts[2].x - lo.state.x).abs() < 1e-12);
        assert!((pts[2].vy - lo.state.vy).abs() < 1e-12);
    }

    /// A stiffening leg `F = K c (1 + 5 c)`, written only through its force, slope and
    /// potential (the default accelerations of [`LegForce`]).
    #[derive(Debug, Clone, Copy, Default, PartialEq)]
    struct Stiffening;

    impl LegForce for Stiffening {
        fn name(&self) -> &'static str {
            "stiffening"
        }
        fn force(&self, k: f64, c: f64) -> f64 {
            let c = c.max(0.0);
            k * c * (1.0 + 5.0 * c)
        }
        fn stiffness(&self, k: f64, c: f64) -> f64 {
            if c > 0.0 {
                k * (1.0 + 10.0 * c)
            } else {
                0.0
            }
        }
        fn potential(&self, k: f64, c: f64) -> f64 {
            let c = c.max(0.0);
            k * c * c * (0.5 + 5.0 / 3.0 * c)
        }
    }

    #[test]
    fn any_force_law_is_integrated_and_conserves_its_energy() {
        let td = mcmahon();
        let plain = IntegratedStance::with_law(
            &NumericalStance::default(),
            super::super::force::test_laws::Plain,
        );
        let (a, b) = (
            plain.stance(15.493, &td).unwrap(),
            NumericalStance::default().stance(15.493, &td).unwrap(),
        );
        assert!((a.state.x - b.state.x).abs() < 1e-11, "{a:?} {b:?}");
        assert!((a.duration - b.duration).abs() < 1e-11, "{a:?} {b:?}");
        // A stiffer leg: shorter contact, less compression, and its own energy conserved.
        let stiff = IntegratedStance::with_law(&NumericalStance::default(), Stiffening);
        let c = stiff.stance(15.493, &td).unwrap();
        assert!(
            c.duration < b.duration && c.max_compression < b.max_compression,
            "{c:?}"
        );
        assert!(c.energy_drift.abs() < 1e-9, "{c:?}");
        assert_eq!(stiff.leg_force(2.0, 0.1), 2.0 * 0.1 * 1.5);
        // Side by side (the map configuration) as one by one.
        let maps = stiff.for_maps();
        let many = maps.stances(&[(15.493, td), (20.0, td)]);
        assert_eq!(many[0], maps.stance(15.493, &td));
        assert_eq!(many[1], maps.stance(20.0, &td));
    }
}
