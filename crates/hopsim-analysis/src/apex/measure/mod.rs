//! Per-cell measures of a sweep: what is computed for one apex map and start apex, its typed
//! output, its table columns and its notion of "stable". Measures compose: `(A, B)` computes
//! both, `Option<A>` computes `A` or nothing (with the same columns, left empty).

use super::map::ApexMap;
use hopsim_core::model::{Apex, Body};
use hopsim_core::stance::StanceModel;
use hopsim_core::table::Value;
use serde::Serialize;
use std::fmt::Debug;

/// A quantity computed per sweep cell.
pub trait Measure: Sync {
    /// What one cell gives.
    type Output: Send + Sync + Clone + PartialEq + Debug + Serialize;

    /// The measure of the map `map` from the start apex `start` (the map's energy is the
    /// start apex's).
    fn compute<M: StanceModel + Copy>(&self, map: &ApexMap<M>, start: Apex) -> Self::Output;

    /// [`compute`](Self::compute) for each of `maps` (one stance model, other legs), in their
    /// order. A measure may compute the cells together (the steps measure takes each round of
    /// steps side by side); the results are the same as one by one.
    #[inline]
    fn compute_many<M: StanceModel + Copy>(
        &self,
        maps: &[ApexMap<M>],
        start: Apex,
    ) -> Vec<Self::Output> {
        maps.iter().map(|m| self.compute(m, start)).collect()
    }

    /// Whether the cell is in the stable region by this measure's rule; `None` when the
    /// measure has no such rule (or was not computed).
    fn stable(&self, out: &Self::Output) -> Option<bool>;

    /// The names of the measure's table columns.
    fn columns(&self) -> Vec<&'static str>;

    /// The values of the columns for one cell; lengths are converted to SI with `body`.
    fn values(&self, out: &Self::Output, body: &Body, row: &mut Vec<Value>);

    /// The heat maps of the measure's columns over a grid, in the order a figure shows them
    /// (none by default).
    #[inline]
    fn panels(&self) -> Vec<Panel> {
        Vec::new()
    }
}

/// A heat-map panel of one of a measure's table columns over a sweep's grid: what a figure
/// of the sweep draws for the measure (the stability command, its redraws).
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// The panel's title.
    pub title: String,
    /// The column drawn.
    pub column: &'static str,
    /// How a cell's value is read from the column.
    pub value: PanelValue,
    /// The label of the colour bar.
    pub colorbar_label: &'static str,
    /// The range of the colour scale (`None`: the data's).
    pub value_range: Option<(f64, f64)>,
    /// What a cell without a value means (the legend of grey cells; empty: the figure's
    /// default).
    pub missing_label: &'static str,
}

/// How a [`Panel`] reads a cell's value from its column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PanelValue {
    /// The number as it is.
    Plain,
    /// Its absolute value.
    Abs,
    /// The number where the named column has one too (else no value).
    Where(&'static str),
}

impl PanelValue {
    /// The values of a panel over the cells, from the column's numbers and those of the named
    /// column by name (`numbers(column)`).
    #[inline]
    pub fn read(
        self,
        column: Vec<Option<f64>>,
        numbers: impl Fn(&str) -> Vec<Option<f64>>,
    ) -> Vec<Option<f64>> {
        match self {
            PanelValue::Plain => column,
            PanelValue::Abs => column.into_iter().map(|v| v.map(f64::abs)).collect(),
            PanelValue::Where(other) => column
                .into_iter()
                .zip(numbers(other))
                .map(|(v, o)| o.and(v))
                .collect(),
        }
    }
}

/// What a grey cell of the steps map means: no run could be made there.
pub const MISSING_RUN: &str = "no run (setting not computable)";
/// What a grey cell of the fixed-point and basin maps means.
pub const MISSING_FIXED_POINT: &str = "no stable fixed point";
/// What a grey cell of the speed maps means.
pub const MISSING_SPEED: &str = "no stable speed in the range";
/// What a grey cell of the full-state map means.
pub const MISSING_FULL_STATE: &str = "no stable full-state fixed point";

/// A measure that may be switched off: its columns stay, empty.
impl<A: Measure> Measure for Option<A> {
    type Output = Option<A::Output>;

    #[inline]
    fn compute<M: StanceModel + Copy>(&self, map: &ApexMap<M>, start: Apex) -> Self::Output {
        self.as_ref().map(|a| a.compute(map, start))
    }

    #[inline]
    fn compute_many<M: StanceModel + Copy>(
        &self,
        maps: &[ApexMap<M>],
        start: Apex,
    ) -> Vec<Self::Output> {
        match self {
            Some(a) => a.compute_many(maps, start).into_iter().map(Some).collect(),
            None => vec![None; maps.len()],
        }
    }

    #[inline]
    fn stable(&self, out: &Self::Output) -> Option<bool> {
        match (self, out) {
            (Some(a), Some(o)) => a.stable(o),
            _ => None,
        }
    }

    #[inline]
    fn columns(&self) -> Vec<&'static str> {
        // Without the measure its settings are unknown; the columns are those of a default one.
        match self {
            Some(a) => a.columns(),
            None => Vec::new(),
        }
    }

    #[inline]
    fn values(&self, out: &Self::Output, body: &Body, row: &mut Vec<Value>) {
        if let (Some(a), Some(o)) = (self, out) {
            a.values(o, body, row);
        }
    }

    #[inline]
    fn panels(&self) -> Vec<Panel> {
        self.as_ref().map_or_else(Vec::new, A::panels)
    }
}

/// Two measures in one sweep. The pair's stable rule is the second's where it has one, the
/// first's otherwise (so `(steps, fixed points)` judges by fixed points when they were
/// computed).
impl<A: Measure, B: Measure> Measure for (A, B) {
    type Output = (A::Output, B::Output);

    #[inline]
    fn compute<M: StanceModel + Copy>(&self, map: &ApexMap<M>, start: Apex) -> Self::Output {
        (self.0.compute(map, start), self.1.compute(map, start))
    }

    #[inline]
    fn compute_many<M: StanceModel + Copy>(
        &self,
        maps: &[ApexMap<M>],
        start: Apex,
    ) -> Vec<Self::Output> {
        let a = self.0.compute_many(maps, start);
        let b = self.1.compute_many(maps, start);
        a.into_iter().zip(b).collect()
    }

    #[inline]
    fn stable(&self, out: &Self::Output) -> Option<bool> {
        self.1.stable(&out.1).or_else(|| self.0.stable(&out.0))
    }

    #[inline]
    fn columns(&self) -> Vec<&'static str> {
        let mut c = self.0.columns();
        c.extend(self.1.columns());
        c
    }

    #[inline]
    fn values(&self, out: &Self::Output, body: &Body, row: &mut Vec<Value>) {
        self.0.values(&out.0, body, row);
        self.1.values(&out.1, body, row);
    }

    #[inline]
    fn panels(&self) -> Vec<Panel> {
        let mut p = self.0.panels();
        p.extend(self.1.panels());
        p
    }
}

mod basin;
mod criterion;
mod fixed_points;
mod full_state;
mod min_speed;
mod step_down;
mod steps;

pub use basin::{BasinMeasure, BasinOutput};
pub use criterion::{
    Criterion, CriterionMeasure, CriterionOutput, CriterionSpec, CriterionTally, Part, PartMeasure,
    SpeedTally,
};
pub use fixed_points::{FixedPointsMeasure, FixedPointsOutput};
pub use full_state::{FullStateMeasure, FullStateOutput};
pub use min_speed::{MinSpeedMeasure, MinSpeedOutput};
pub use step_down::{StepDownMeasure, StepDownOutput};
pub use steps::{StepsMeasure, StepsOutput};

#[cfg(test)]
mod tests {
    use super::Criterion;
    use super::*;
    use crate::apex::continuation::{continuation, ContinuationOptions, Family};
    use hopsim_core::reference;
    use hopsim_core::stance::NumericalStance;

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
    fn basin_measure_judges_by_the_start_apex() {
        let (map, start) = seyfarth_map();
        let body = Body::new(80.0, 1.0);
        let m = BasinMeasure::default();
        let out = m.compute(&map, start);
        // The basin (0.927184, 1.337686) holds the start apex at 1 m.
        let (lo, hi) = map.range().unwrap();
        assert_eq!(out.low.unwrap().height, lo);
        assert!((out.high.unwrap().height - 1.337686).abs() < 1e-6);
        assert!(out.start_in_basin);
        assert_eq!(m.stable(&out), Some(true));
        assert!((out.fraction() - out.width() / (hi - lo)).abs() < 1e-15);
        let mut row = Vec::new();
        m.values(&out, &body, &mut row);
        assert_eq!(row.len(), m.columns().len());
        assert_eq!(row[2], Value::Float(out.width()));
        // A start above the unstable fixed point, on the same energy level: outside.
        let high = Apex::at_energy(1.5, start.energy()).unwrap();
        let out = m.compute(&map, high);
        assert_eq!(
            out.high.unwrap().height,
            m.compute(&map, start).high.unwrap().height
        );
        assert_eq!(m.stable(&out), Some(false));
        // No stable fixed point (a leg too soft to run on): no basin, width 0.
        let soft = map.with_leg(hopsim_core::model::Leg {
            k: 2.0,
            alpha: map.leg().alpha,
        });
        let out = m.compute(&soft, start);
        assert_eq!((out.low, out.width(), out.fraction()), (None, 0.0, 0.0));
        assert_eq!(m.stable(&out), Some(false));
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
            assert_eq!(row.len(), m.columns().len(), "{c}");
            // The steps and fixed-point columns always; the other criteria add theirs.
            let extra = match c {
                Criterion::Basin => 4,
                Criterion::MinSpeed => 2,
                Criterion::FullState => 5,
                Criterion::StepDown => 2,
                _ => 0,
            };
            assert_eq!(row.len(), 8 + extra, "{c}");
            assert_eq!(out.steps.is_some(), c.compute_steps());
            assert_eq!(out.fixed_points.is_some(), c.compute_fixed_points());
            assert_eq!(out.basin.is_some(), c == Criterion::Basin);
            assert_eq!(out.min_speed.is_some(), c == Criterion::MinSpeed);
            assert_eq!(out.full_state.is_some(), c == Criterion::FullState);
            assert_eq!(out.step_down.is_some(), c == Criterion::StepDown);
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
