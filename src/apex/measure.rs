//! Per-cell measures of a sweep: what is computed for one apex map and start apex, its typed
//! output, its table columns and its notion of "stable". Measures compose: `(A, B)` computes
//! both, `Option<A>` computes `A` or nothing (with the same columns, left empty).

use super::continuation::{continuation, ContinuationOptions, Family};
use super::fixed_point::{FixedPoint, FixedPointOptions};
use super::full_state::{self, FullStateFixedPoint, FullStateOptions};
use super::map::ApexMap;
use super::sweep::Criterion;
use crate::model::{Apex, Body, Failure};
use crate::stance::StanceModel;
use crate::table::Value;
use serde::Serialize;
use std::fmt::Debug;

/// A quantity computed per sweep cell.
pub trait Measure: Sync {
    /// What one cell gives.
    type Output: Send + Sync + Clone + PartialEq + Debug + Serialize;

    /// The measure of the map `map` from the start apex `start` (the map's energy is the
    /// start apex's).
    fn compute<M: StanceModel + Copy>(&self, map: &ApexMap<M>, start: Apex) -> Self::Output;

    /// Whether the cell is in the stable region by this measure's rule; `None` when the
    /// measure has no such rule (or was not computed).
    fn stable(&self, out: &Self::Output) -> Option<bool>;

    /// The names of the measure's table columns.
    fn columns(&self) -> Vec<&'static str>;

    /// The values of the columns for one cell; lengths are converted to SI with `body`.
    fn values(&self, out: &Self::Output, body: &Body, row: &mut Vec<Value>);
}

/// Steps survived from the start apex: the criterion of Seyfarth et al. (2002) (stable when
/// the runner completes `max_steps` apex-to-apex maps).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct StepsMeasure {
    /// Apex-to-apex maps to survive (default 24).
    pub max_steps: usize,
}

impl Default for StepsMeasure {
    fn default() -> Self {
        StepsMeasure { max_steps: 24 }
    }
}

/// What [`StepsMeasure`] gives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct StepsOutput {
    /// Maps completed from the start apex (at most `max_steps`).
    pub steps: usize,
    /// Whether all `max_steps` maps were completed.
    pub survived: bool,
    /// The failure that ended the run, if it did not survive.
    pub failure: Option<Failure>,
}

impl Measure for StepsMeasure {
    type Output = StepsOutput;

    fn compute<M: StanceModel + Copy>(&self, map: &ApexMap<M>, start: Apex) -> StepsOutput {
        let (steps, failure) = map.survived_steps(start, self.max_steps);
        StepsOutput {
            steps,
            survived: steps == self.max_steps,
            failure,
        }
    }

    fn stable(&self, out: &StepsOutput) -> Option<bool> {
        Some(out.survived)
    }

    fn columns(&self) -> Vec<&'static str> {
        vec!["steps", "survived", "failure"]
    }

    fn values(&self, out: &StepsOutput, _: &Body, row: &mut Vec<Value>) {
        row.push(out.steps.into());
        row.push(out.survived.into());
        row.push(out.failure.map(|f| f.name()).into());
    }
}

/// The fixed points of `P_e` at the start apex's energy (stable when one of them is).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FixedPointsMeasure {
    /// Settings of each cell's search.
    pub options: FixedPointOptions,
}

impl FixedPointsMeasure {
    /// Scan points of a sweep's fixed-point search: coarser than a single search's 64, which
    /// the near-miss refinement makes up for in all but nearly merged pairs.
    pub const DEFAULT_SCAN_POINTS: usize = 32;
}

impl Default for FixedPointsMeasure {
    fn default() -> Self {
        FixedPointsMeasure {
            options: FixedPointOptions {
                scan_points: Self::DEFAULT_SCAN_POINTS,
                ..FixedPointOptions::default()
            },
        }
    }
}

/// What [`FixedPointsMeasure`] gives.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FixedPointsOutput {
    /// Fixed points of `P_e`, increasing in height.
    pub fixed_points: Vec<FixedPoint>,
    /// The stable fixed point closest to the start apex height (dimensionless), if any.
    pub stable_apex_height: Option<f64>,
    /// Its slope `P_e'(y*)`.
    pub slope: Option<f64>,
    /// Evaluations of `P_e` by the search.
    pub evaluations: usize,
}

impl Measure for FixedPointsMeasure {
    type Output = FixedPointsOutput;

    fn compute<M: StanceModel + Copy>(&self, map: &ApexMap<M>, start: Apex) -> FixedPointsOutput {
        let r = map.fixed_points(&self.options);
        let nearest = r.stable_nearest(start.height).copied();
        FixedPointsOutput {
            stable_apex_height: nearest.map(|p| p.apex_height),
            slope: nearest.map(|p| p.slope),
            evaluations: r.evaluations,
            fixed_points: r.fixed_points,
        }
    }

    fn stable(&self, out: &FixedPointsOutput) -> Option<bool> {
        Some(out.stable_apex_height.is_some())
    }

    fn columns(&self) -> Vec<&'static str> {
        vec![
            "fixed_points",
            "stable_apex_height_m",
            "stable_apex_height",
            "slope",
            "stable",
        ]
    }

    fn values(&self, out: &FixedPointsOutput, body: &Body, row: &mut Vec<Value>) {
        row.push(out.fixed_points.len().into());
        row.push(out.stable_apex_height.map(|y| y * body.leg_length_m).into());
        row.push(out.stable_apex_height.into());
        row.push(out.slope.into());
        row.push(out.stable_apex_height.is_some().into());
    }
}

/// A measure that may be switched off: its columns stay, empty.
impl<A: Measure> Measure for Option<A> {
    type Output = Option<A::Output>;

    fn compute<M: StanceModel + Copy>(&self, map: &ApexMap<M>, start: Apex) -> Self::Output {
        self.as_ref().map(|a| a.compute(map, start))
    }

    fn stable(&self, out: &Self::Output) -> Option<bool> {
        match (self, out) {
            (Some(a), Some(o)) => a.stable(o),
            _ => None,
        }
    }

    fn columns(&self) -> Vec<&'static str> {
        // Without the measure its settings are unknown; the columns are those of a default one.
        match self {
            Some(a) => a.columns(),
            None => Vec::new(),
        }
    }

    fn values(&self, out: &Self::Output, body: &Body, row: &mut Vec<Value>) {
        if let (Some(a), Some(o)) = (self, out) {
            a.values(o, body, row);
        }
    }
}

/// Two measures in one sweep. The pair's stable rule is the second's where it has one, the
/// first's otherwise (so `(steps, fixed points)` judges by fixed points when they were
/// computed).
impl<A: Measure, B: Measure> Measure for (A, B) {
    type Output = (A::Output, B::Output);

    fn compute<M: StanceModel + Copy>(&self, map: &ApexMap<M>, start: Apex) -> Self::Output {
        (self.0.compute(map, start), self.1.compute(map, start))
    }

    fn stable(&self, out: &Self::Output) -> Option<bool> {
        self.1.stable(&out.1).or_else(|| self.0.stable(&out.0))
    }

    fn columns(&self) -> Vec<&'static str> {
        let mut c = self.0.columns();
        c.extend(self.1.columns());
        c
    }

    fn values(&self, out: &Self::Output, body: &Body, row: &mut Vec<Value>) {
        self.0.values(&out.0, body, row);
        self.1.values(&out.1, body, row);
    }
}

/// The measure a [`Criterion`] names, as `hopsim stability` writes it: the columns of the
/// steps and fixed-point measures always (those not computed left empty), and those of
/// [`MinSpeedMeasure`] or [`FullStateMeasure`] only for the criteria that compute them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CriterionMeasure {
    /// The criterion.
    pub criterion: Criterion,
    /// Settings of the steps measure.
    pub steps: StepsMeasure,
    /// Settings of the fixed-point measure.
    pub fixed_points: FixedPointsMeasure,
    /// Settings of the minimum-speed measure (criterion `min-speed`).
    pub min_speed: MinSpeedMeasure,
    /// Settings of the full-state measure (criterion `full-state`).
    pub full_state: FullStateMeasure,
}

impl CriterionMeasure {
    /// The criterion's measure with `max_steps` and default settings otherwise.
    pub fn new(criterion: Criterion, max_steps: usize) -> Self {
        CriterionMeasure {
            criterion,
            steps: StepsMeasure { max_steps },
            fixed_points: FixedPointsMeasure::default(),
            min_speed: MinSpeedMeasure::default(),
            full_state: FullStateMeasure::default(),
        }
    }

    /// The steps and fixed-point measures, each present when the criterion computes it.
    pub fn parts(&self) -> (Option<StepsMeasure>, Option<FixedPointsMeasure>) {
        (
            self.criterion.compute_steps().then_some(self.steps),
            self.criterion
                .compute_fixed_points()
                .then_some(self.fixed_points),
        )
    }

    /// The minimum-speed and full-state measures, each present when the criterion computes it.
    pub fn new_parts(&self) -> (Option<MinSpeedMeasure>, Option<FullStateMeasure>) {
        (
            (self.criterion == Criterion::MinSpeed).then_some(self.min_speed),
            (self.criterion == Criterion::FullState).then_some(self.full_state),
        )
    }

    /// The stable rule in words.
    pub fn rule(&self) -> &'static str {
        match self.criterion {
            Criterion::Steps => "survived: the run from the start apex completes all steps",
            Criterion::FixedPoints | Criterion::Both => {
                "stable fixed point: P_e has a fixed point with |slope| < 1"
            }
            Criterion::MinSpeed => {
                "stable speed: P_e has a stable fixed point at some start apex speed of the range"
            }
            Criterion::FullState => {
                "stable full-state fixed point: every eigenvalue but a neutral one has |lambda| < 1"
            }
        }
    }
}

/// What [`CriterionMeasure`] gives: each part when its criterion computes it.
pub type CriterionOutput = (
    Option<StepsOutput>,
    Option<FixedPointsOutput>,
    Option<MinSpeedOutput>,
    Option<FullStateOutput>,
);

impl Measure for CriterionMeasure {
    type Output = CriterionOutput;

    fn compute<M: StanceModel + Copy>(&self, map: &ApexMap<M>, start: Apex) -> Self::Output {
        let (steps, fixed) = self.parts().compute(map, start);
        let (min_speed, full) = self.new_parts().compute(map, start);
        (steps, fixed, min_speed, full)
    }

    fn stable(&self, out: &Self::Output) -> Option<bool> {
        let (min_speed, full) = self.new_parts();
        match self.criterion {
            Criterion::MinSpeed => min_speed.stable(&out.2),
            Criterion::FullState => full.stable(&out.3),
            _ => self.parts().stable(&(out.0, out.1.clone())),
        }
    }

    fn columns(&self) -> Vec<&'static str> {
        let mut c = self.steps.columns();
        c.extend(self.fixed_points.columns());
        let (min_speed, full) = self.new_parts();
        c.extend(min_speed.columns());
        c.extend(full.columns());
        c
    }

    fn values(&self, out: &Self::Output, body: &Body, row: &mut Vec<Value>) {
        let (steps, fixed, min_speed, full) = out;
        match steps {
            Some(o) => self.steps.values(o, body, row),
            None => row.extend(self.steps.columns().iter().map(|_| Value::Empty)),
        }
        match fixed {
            Some(o) => self.fixed_points.values(o, body, row),
            None => row.extend(self.fixed_points.columns().iter().map(|_| Value::Empty)),
        }
        let (m, f) = self.new_parts();
        m.values(min_speed, body, row);
        f.values(full, body, row);
    }
}

/// The lowest and highest start apex speed (at the start apex height) at which `P_e` has a
/// stable fixed point, from a continuation of its fixed points in the speed
/// ([`continuation`]): the ends of the stable stretches of its branches are located events
/// (fold, flip, boundary) or the ends of the range. Stable when there is such a speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MinSpeedMeasure {
    /// The start apex speeds, m/s, from `.0` to `.1`.
    pub speed_range_m_s: (f64, f64),
    /// The speed unit `sqrt(g l0)` of the runner, m/s.
    pub speed_scale: f64,
    /// Settings of the continuation.
    pub options: ContinuationOptions,
}

impl MinSpeedMeasure {
    /// The default range of `hopsim stability --criterion min-speed`, in m/s.
    pub const DEFAULT_SPEED_RANGE_M_S: (f64, f64) = (1.0, 15.0);

    /// The measure over `speed_range_m_s` (m/s) for the runner `body`.
    pub fn new(body: &Body, speed_range_m_s: (f64, f64)) -> Self {
        MinSpeedMeasure {
            speed_range_m_s,
            speed_scale: body.speed_scale(),
            options: Self::sweep_options(),
        }
    }

    /// The continuation settings of a sweep: coarser than a single continuation's (seeds at
    /// the ends and two values between, 32-point searches, longer steps, branches followed up
    /// to a steepness of 1000).
    pub fn sweep_options() -> ContinuationOptions {
        let d = ContinuationOptions::default();
        ContinuationOptions {
            interior_seeds: 2,
            seed_search: FixedPointOptions {
                scan_points: FixedPointsMeasure::DEFAULT_SCAN_POINTS,
                ..d.seed_search
            },
            max_step: 0.2,
            max_turn: 0.4,
            max_steepness: 1e3,
            event_tolerance: 1e-7,
            ..d
        }
    }
}

impl Default for MinSpeedMeasure {
    /// 1 to 15 m/s for a leg of 1 m at standard gravity (use [`MinSpeedMeasure::new`] for
    /// another runner), with [`MinSpeedMeasure::sweep_options`].
    fn default() -> Self {
        Self::new(&Body::new(1.0, 1.0), Self::DEFAULT_SPEED_RANGE_M_S)
    }
}

/// What [`MinSpeedMeasure`] gives.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MinSpeedOutput {
    /// The lowest start apex speed with a stable fixed point, m/s, if any.
    pub min_stable_speed_m_s: Option<f64>,
    /// The highest one, m/s.
    pub max_stable_speed_m_s: Option<f64>,
    /// Branches followed.
    pub branches: usize,
    /// Evaluations of `P_e`.
    pub evaluations: usize,
}

impl Measure for MinSpeedMeasure {
    type Output = MinSpeedOutput;

    fn compute<M: StanceModel + Copy>(&self, map: &ApexMap<M>, start: Apex) -> MinSpeedOutput {
        let family = Family::apex_speed(*map, start.height, self.speed_scale);
        let c = continuation(&family, self.speed_range_m_s, &self.options);
        let range = c.stable_param_range();
        MinSpeedOutput {
            min_stable_speed_m_s: range.map(|r| r.0),
            max_stable_speed_m_s: range.map(|r| r.1),
            branches: c.branches.len(),
            evaluations: c.evaluations,
        }
    }

    fn stable(&self, out: &MinSpeedOutput) -> Option<bool> {
        Some(out.min_stable_speed_m_s.is_some())
    }

    fn columns(&self) -> Vec<&'static str> {
        vec!["min_stable_speed_m_s", "max_stable_speed_m_s"]
    }

    fn values(&self, out: &MinSpeedOutput, _: &Body, row: &mut Vec<Value>) {
        row.push(out.min_stable_speed_m_s.into());
        row.push(out.max_stable_speed_m_s.into());
    }
}

/// The fixed points of the full-state map (height and speed) reached by Newton's method from
/// those of `P_e` at the start apex's energy ([`full_state::search`]), and the stable one
/// closest to the start apex (stable when there is one).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FullStateMeasure {
    /// Settings of each cell's search.
    pub options: FullStateOptions,
}

impl Default for FullStateMeasure {
    /// 1-D searches of [`FixedPointsMeasure::DEFAULT_SCAN_POINTS`] points.
    fn default() -> Self {
        let d = FullStateOptions::default();
        FullStateMeasure {
            options: FullStateOptions {
                seed_search: FixedPointOptions {
                    scan_points: FixedPointsMeasure::DEFAULT_SCAN_POINTS,
                    ..d.seed_search
                },
                ..d
            },
        }
    }
}

/// What [`FullStateMeasure`] gives.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FullStateOutput {
    /// Full-state fixed points found.
    pub fixed_points: usize,
    /// The stable one closest to the start apex, if any.
    pub stable: Option<FullStateFixedPoint>,
    /// Evaluations of the map.
    pub evaluations: usize,
}

impl Measure for FullStateMeasure {
    type Output = FullStateOutput;

    fn compute<M: StanceModel + Copy>(&self, map: &ApexMap<M>, start: Apex) -> FullStateOutput {
        let r = full_state::search(map, &self.options);
        FullStateOutput {
            fixed_points: r.fixed_points.len(),
            stable: r.stable_nearest(&start).copied(),
            evaluations: r.evaluations,
        }
    }

    fn stable(&self, out: &FullStateOutput) -> Option<bool> {
        Some(out.stable.is_some())
    }

    fn columns(&self) -> Vec<&'static str> {
        vec![
            "full_state_fixed_points",
            "full_state_apex_height_m",
            "full_state_apex_speed_m_s",
            "full_state_spectral_radius",
            "full_state_stable",
        ]
    }

    fn values(&self, out: &FullStateOutput, body: &Body, row: &mut Vec<Value>) {
        row.push(out.fixed_points.into());
        row.push(out.stable.map(|p| p.apex.height * body.leg_length_m).into());
        row.push(out.stable.map(|p| p.apex.speed * body.speed_scale()).into());
        row.push(out.stable.map(|p| p.spectral_radius).into());
        row.push(out.stable.is_some().into());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference;
    use crate::stance::NumericalStance;

    fn seyfarth_map() -> (ApexMap<NumericalStance>, Apex) {
        let s = reference::seyfarth2002();
        (
            ApexMap::new(NumericalStance::default(), s.leg, s.energy()),
            s.start,
        )
    }

    #[test]
    fn measures_compose_with_their_columns_and_rules() {
        let (map, start) = seyfarth_map();
        let body = Body::new(80.0, 1.0);
        let steps = StepsMeasure::default();
        let fixed = FixedPointsMeasure::default();
        let pair = (steps, fixed);
        let out = pair.compute(&map, start);
        assert_eq!(out.0, steps.compute(&map, start));
        assert_eq!(out.1, fixed.compute(&map, start));
        assert_eq!(out.0.steps, 24);
        assert!(out.1.stable_apex_height.is_some());
        assert_eq!(pair.stable(&out), Some(true));
        let mut row = Vec::new();
        pair.values(&out, &body, &mut row);
        assert_eq!(row.len(), pair.columns().len());
        assert_eq!(pair.columns().len(), 8);
        // Switched off: no value, no rule.
        let off: Option<StepsMeasure> = None;
        assert_eq!(off.compute(&map, start), None);
        assert_eq!(off.stable(&None), None);
    }

    #[test]
    fn criterion_measure_keeps_every_column() {
        let (map, start) = seyfarth_map();
        let body = Body::new(80.0, 1.0);
        for c in Criterion::ALL.iter().copied() {
            let m = CriterionMeasure::new(c, 24);
            let out = m.compute(&map, start);
            let mut row = Vec::new();
            m.values(&out, &body, &mut row);
            // The steps and fixed-point columns always; the new criteria add theirs.
            let extra = match c {
                Criterion::MinSpeed => 2,
                Criterion::FullState => 5,
                _ => 0,
            };
            assert_eq!(row.len(), 8 + extra, "{c}");
            assert_eq!(m.columns().len(), row.len(), "{c}");
            assert_eq!(out.0.is_some(), c.compute_steps());
            assert_eq!(out.1.is_some(), c.compute_fixed_points());
            assert_eq!(out.2.is_some(), c == Criterion::MinSpeed);
            assert_eq!(out.3.is_some(), c == Criterion::FullState);
            assert_eq!(m.stable(&out), Some(true));
        }
    }

    #[test]
    fn min_speed_agrees_with_the_continuation() {
        // The measure's band is the stable range of a continuation with its settings, and
        // the default continuation finds the same ends to 1e-6 m/s.
        let (map, start) = seyfarth_map();
        let body = Body::new(80.0, 1.0);
        let m = MinSpeedMeasure::new(&body, (3.0, 8.0));
        let out = m.compute(&map, start);
        let family = Family::new(
            map,
            super::super::continuation::Param::ApexSpeed,
            &body,
            1.0,
        );
        let c = continuation(&family, (3.0, 8.0), &ContinuationOptions::default());
        let (lo, hi) = c.stable_param_range().unwrap();
        let (a, b) = (
            out.min_stable_speed_m_s.unwrap(),
            out.max_stable_speed_m_s.unwrap(),
        );
        eprintln!("measure {a} .. {b}, continuation {lo} .. {hi}");
        assert!((a - lo).abs() < 1e-6 && (b - hi).abs() < 1e-6);
        assert!(a < 5.0 && 5.0 < b);
        let mut row = Vec::new();
        m.values(&out, &body, &mut row);
        assert_eq!(row, vec![Value::Float(a), Value::Float(b)]);
    }
}
