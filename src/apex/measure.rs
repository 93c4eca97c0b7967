//! Per-cell measures of a sweep: what is computed for one apex map and start apex, its typed
//! output, its table columns and its notion of "stable". Measures compose: `(A, B)` computes
//! both, `Option<A>` computes `A` or nothing (with the same columns, left empty).

use super::fixed_point::{FixedPoint, FixedPointOptions};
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
    fn compute<M: StanceModel>(&self, map: &ApexMap<M>, start: Apex) -> Self::Output;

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

    fn compute<M: StanceModel>(&self, map: &ApexMap<M>, start: Apex) -> StepsOutput {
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

    fn compute<M: StanceModel>(&self, map: &ApexMap<M>, start: Apex) -> FixedPointsOutput {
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

    fn compute<M: StanceModel>(&self, map: &ApexMap<M>, start: Apex) -> Self::Output {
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

    fn compute<M: StanceModel>(&self, map: &ApexMap<M>, start: Apex) -> Self::Output {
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

/// The measure a [`Criterion`] names: steps, fixed points, or both, always with the columns
/// of both (those not computed left empty), as `hopsim stability` writes them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CriterionMeasure {
    /// The criterion.
    pub criterion: Criterion,
    /// Settings of the steps measure.
    pub steps: StepsMeasure,
    /// Settings of the fixed-point measure.
    pub fixed_points: FixedPointsMeasure,
}

impl CriterionMeasure {
    /// The criterion's measure with `max_steps` and default fixed-point settings.
    pub fn new(criterion: Criterion, max_steps: usize) -> Self {
        CriterionMeasure {
            criterion,
            steps: StepsMeasure { max_steps },
            fixed_points: FixedPointsMeasure::default(),
        }
    }

    /// The two measures, each present when the criterion computes it.
    pub fn parts(&self) -> (Option<StepsMeasure>, Option<FixedPointsMeasure>) {
        (
            self.criterion.compute_steps().then_some(self.steps),
            self.criterion
                .compute_fixed_points()
                .then_some(self.fixed_points),
        )
    }

    /// The stable rule in words.
    pub fn rule(&self) -> &'static str {
        match self.criterion {
            Criterion::Steps => "survived: the run from the start apex completes all steps",
            Criterion::FixedPoints | Criterion::Both => {
                "stable fixed point: P_e has a fixed point with |slope| < 1"
            }
        }
    }
}

impl Measure for CriterionMeasure {
    type Output = (Option<StepsOutput>, Option<FixedPointsOutput>);

    fn compute<M: StanceModel>(&self, map: &ApexMap<M>, start: Apex) -> Self::Output {
        self.parts().compute(map, start)
    }

    fn stable(&self, out: &Self::Output) -> Option<bool> {
        self.parts().stable(out)
    }

    fn columns(&self) -> Vec<&'static str> {
        let mut c = self.steps.columns();
        c.extend(self.fixed_points.columns());
        c
    }

    fn values(&self, out: &Self::Output, body: &Body, row: &mut Vec<Value>) {
        let (steps, fixed) = out;
        match steps {
            Some(o) => self.steps.values(o, body, row),
            None => row.extend(self.steps.columns().iter().map(|_| Value::Empty)),
        }
        match fixed {
            Some(o) => self.fixed_points.values(o, body, row),
            None => row.extend(self.fixed_points.columns().iter().map(|_| Value::Empty)),
        }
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
            assert_eq!(row.len(), 8, "{c}");
            assert_eq!(out.0.is_some(), c.compute_steps());
            assert_eq!(out.1.is_some(), c.compute_fixed_points());
            assert_eq!(m.stable(&out), Some(true));
        }
    }
}
