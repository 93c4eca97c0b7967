//! Per-cell measures of a sweep: what is computed for one apex map and start apex, its typed
//! output, its table columns and its notion of "stable". Measures compose: `(A, B)` computes
//! both, `Option<A>` computes `A` or nothing (with the same columns, left empty).

use super::basin::{BasinBound, BasinOptions};
use super::continuation::{continuation, ContinuationOptions, Family};
use super::criteria::{Criterion, Part};
use super::fixed_point::{FixedPoint, FixedPointOptions};
use super::full_state::{self, FullStateFixedPoint, FullStateOptions};
use super::map::ApexMap;
use hopsim_core::model::{Apex, Body, Failure};
use hopsim_core::stance::StanceModel;
use hopsim_core::table::{Table, Value};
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

    fn compute_many<M: StanceModel + Copy>(
        &self,
        maps: &[ApexMap<M>],
        start: Apex,
    ) -> Vec<StepsOutput> {
        ApexMap::survived_steps_many(maps, start, self.max_steps)
            .into_iter()
            .map(|(steps, failure)| StepsOutput {
                steps,
                survived: steps == self.max_steps,
                failure,
            })
            .collect()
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

    fn compute_many<M: StanceModel + Copy>(
        &self,
        maps: &[ApexMap<M>],
        start: Apex,
    ) -> Vec<Self::Output> {
        let a = self.0.compute_many(maps, start);
        let b = self.1.compute_many(maps, start);
        a.into_iter().zip(b).collect()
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
    /// Settings of the basin measure (with `basin`; its fixed points are those above).
    pub basin: BasinMeasure,
    /// Settings of the minimum-speed measure (criterion `min-speed`).
    pub min_speed: MinSpeedMeasure,
    /// Settings of the full-state measure (criterion `full-state`).
    pub full_state: FullStateMeasure,
    /// Settings of the step-down measure (criterion `step-down`; its fixed points are those
    /// above).
    pub step_down: StepDownMeasure,
}

impl CriterionMeasure {
    /// The criterion's measure with `max_steps` and default settings otherwise.
    pub fn new(criterion: Criterion, max_steps: usize) -> Self {
        CriterionMeasure {
            criterion,
            steps: StepsMeasure { max_steps },
            fixed_points: FixedPointsMeasure::default(),
            basin: BasinMeasure::default(),
            min_speed: MinSpeedMeasure::default(),
            full_state: FullStateMeasure::default(),
            step_down: StepDownMeasure { max_steps },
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
    fn new_parts(&self) -> (Option<MinSpeedMeasure>, Option<FullStateMeasure>) {
        let part = self.criterion.part();
        (
            (part == Part::MinSpeed).then_some(self.min_speed),
            (part == Part::FullState).then_some(self.full_state),
        )
    }

    /// The stable rule in words (from the registry, [`Criterion::spec`]).
    pub fn rule(&self) -> &'static str {
        self.criterion.rule()
    }

    /// A cell's output from its steps and fixed-point parts: the basin, minimum-speed and
    /// full-state parts computed on top.
    fn with_parts<M: StanceModel + Copy>(
        &self,
        map: &ApexMap<M>,
        start: Apex,
        steps: Option<StepsOutput>,
        fixed: Option<FixedPointsOutput>,
    ) -> CriterionOutput {
        let part = self.criterion.part();
        let basin = match (part, &fixed) {
            (Part::Basin, Some(f)) => Some(self.basin.of(map, start, &f.fixed_points)),
            _ => None,
        };
        let (min_speed, full_state) = self.new_parts().compute(map, start);
        let step_down = match (part, &fixed) {
            (Part::StepDown, Some(f)) => Some(self.step_down.at(map, f.stable_apex_height)),
            _ => None,
        };
        CriterionOutput {
            steps,
            fixed_points: fixed,
            basin,
            min_speed,
            full_state,
            step_down,
        }
    }
}

/// What [`CriterionMeasure`] gives: each part when its criterion computes it. Commands and
/// bindings read it through the table's columns ([`Measure::columns`], by name).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CriterionOutput {
    /// The run from the start apex.
    pub steps: Option<StepsOutput>,
    /// The fixed points of `P_e`.
    pub fixed_points: Option<FixedPointsOutput>,
    /// The basin of the stable fixed point nearest the start apex.
    pub basin: Option<BasinOutput>,
    /// The stable speed band.
    pub min_speed: Option<MinSpeedOutput>,
    /// The full-state fixed points.
    pub full_state: Option<FullStateOutput>,
    /// The largest step down and up.
    pub step_down: Option<StepDownOutput>,
}

/// What a summary reports of a criterion's sweep, counted from its table by column name: each
/// count present when the criterion computes it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CriterionTally {
    /// Cells whose run survived every step (column `survived`).
    pub survived_cells: Option<usize>,
    /// Cells with a stable fixed point of `P_e` (column `stable`).
    pub fixed_point_cells: Option<usize>,
    /// Criterion `min-speed`: the stable speed band over the grid.
    pub min_speed: Option<SpeedTally>,
    /// Criterion `full-state`: cells with a stable full-state fixed point (column
    /// `full_state_stable`).
    pub full_state_cells: Option<usize>,
}

/// The stable speed band of a `min-speed` sweep.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SpeedTally {
    /// Cells with a stable speed in the range.
    pub cells: usize,
    /// The lowest stable speed over the grid, m/s.
    pub min_stable_speed_m_s: Option<f64>,
    /// The highest stable speed over the grid, m/s.
    pub max_stable_speed_m_s: Option<f64>,
}

impl CriterionMeasure {
    /// The counts of a sweep's table (written with this measure) that summaries report.
    pub fn tally(&self, table: &Table) -> CriterionTally {
        let trues = |name: &str| {
            table
                .column(name)
                .map(|c| c.iter().filter(|v| ***v == Value::Bool(true)).count())
        };
        let floats = |name: &str| -> Vec<Option<f64>> {
            table
                .column(name)
                .map(|c| c.iter().map(|v| v.as_f64()).collect())
                .unwrap_or_default()
        };
        let part = self.criterion.part();
        CriterionTally {
            survived_cells: self
                .criterion
                .compute_steps()
                .then(|| trues("survived"))
                .flatten(),
            fixed_point_cells: self
                .criterion
                .compute_fixed_points()
                .then(|| trues("stable"))
                .flatten(),
            min_speed: (part == Part::MinSpeed).then(|| {
                let (lows, highs) = (
                    floats("min_stable_speed_m_s"),
                    floats("max_stable_speed_m_s"),
                );
                SpeedTally {
                    cells: lows.iter().filter(|v| v.is_some()).count(),
                    min_stable_speed_m_s: lows.iter().flatten().copied().reduce(f64::min),
                    max_stable_speed_m_s: highs.iter().flatten().copied().reduce(f64::max),
                }
            }),
            full_state_cells: (part == Part::FullState)
                .then(|| trues("full_state_stable"))
                .flatten(),
        }
    }
}

impl Measure for CriterionMeasure {
    type Output = CriterionOutput;

    fn compute<M: StanceModel + Copy>(&self, map: &ApexMap<M>, start: Apex) -> Self::Output {
        let (steps, fixed) = self.parts().compute(map, start);
        self.with_parts(map, start, steps, fixed)
    }

    fn compute_many<M: StanceModel + Copy>(
        &self,
        maps: &[ApexMap<M>],
        start: Apex,
    ) -> Vec<Self::Output> {
        let parts = self.parts().compute_many(maps, start);
        maps.iter()
            .zip(parts)
            .map(|(map, (steps, fixed))| self.with_parts(map, start, steps, fixed))
            .collect()
    }

    fn stable(&self, out: &Self::Output) -> Option<bool> {
        let (min_speed, full) = self.new_parts();
        match self.criterion.part() {
            Part::Basin => out.basin.as_ref().and_then(|o| self.basin.stable(o)),
            Part::MinSpeed => min_speed.stable(&out.min_speed),
            Part::FullState => full.stable(&out.full_state),
            Part::None | Part::StepDown => {
                self.parts().stable(&(out.steps, out.fixed_points.clone()))
            }
        }
    }

    fn columns(&self) -> Vec<&'static str> {
        let mut c = self.steps.columns();
        c.extend(self.fixed_points.columns());
        if self.criterion.part() == Part::Basin {
            c.extend(self.basin.columns());
        }
        let (min_speed, full) = self.new_parts();
        c.extend(min_speed.columns());
        c.extend(full.columns());
        if self.criterion.part() == Part::StepDown {
            c.extend(self.step_down.columns());
        }
        c
    }

    fn values(&self, out: &Self::Output, body: &Body, row: &mut Vec<Value>) {
        let CriterionOutput {
            steps,
            fixed_points: fixed,
            basin,
            min_speed,
            full_state: full,
            step_down,
        } = out;
        match steps {
            Some(o) => self.steps.values(o, body, row),
            None => row.extend(self.steps.columns().iter().map(|_| Value::Empty)),
        }
        match fixed {
            Some(o) => self.fixed_points.values(o, body, row),
            None => row.extend(self.fixed_points.columns().iter().map(|_| Value::Empty)),
        }
        if self.criterion.part() == Part::Basin {
            match basin {
                Some(o) => self.basin.values(o, body, row),
                None => row.extend(self.basin.columns().iter().map(|_| Value::Empty)),
            }
        }
        let (m, f) = self.new_parts();
        m.values(min_speed, body, row);
        f.values(full, body, row);
        if self.criterion.part() == Part::StepDown {
            match step_down {
                Some(o) => self.step_down.values(o, body, row),
                None => row.extend(self.step_down.columns().iter().map(|_| Value::Empty)),
            }
        }
    }
}

/// The largest single step down and up of the ground, at the stable fixed point `y*` of `P_e`
/// nearest the start apex height, that the runner survives for the rest of the run: from the
/// fixed-point apex, the ground changes by `-d` (down) or `+d` (up) at the next touchdown, and
/// the run on the new level must complete `max_steps` apex-to-apex maps (the first one onto the
/// new level included) without a failure. Heights are relative to the ground of the stance, so
/// a step down of `d` is the apex `(y* + d, v*)` and a step up `(y* - d, v*)`.
///
/// Each is found by bisection: the bracket is `[0, 1]` `l0` for a step down and `[0, y* -
/// h_min]` for a step up (`h_min` the lowest apex the policy can place the leg from,
/// `l0 cos(alpha)` or 0 for the deadbeat policy: a step up by more stumbles); the bracket is
/// scanned at 16 equal steps for the first failing size, and the interval between it and the
/// survived size before it is bisected to `1e-6 l0`. The result is the last survived size: the
/// largest step such that every smaller scanned step is survived as well. A step down that
/// survives the whole bracket gives its end, 1 `l0`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct StepDownMeasure {
    /// Apex-to-apex maps to survive after the step (the first one included).
    pub max_steps: usize,
}

impl StepDownMeasure {
    /// End of the bracket of a step down, units of `l0`.
    pub const MAX_STEP_DOWN: f64 = 1.0;
    /// Sizes scanned over the bracket before the bisection.
    pub const SCAN: usize = 16;
    /// Width of the final bisection interval, units of `l0`.
    pub const TOLERANCE: f64 = 1e-6;

    /// The measure at the fixed point of height `y_star` of `map` (`None`: no stable fixed
    /// point, nothing is computed).
    pub fn at<M: StanceModel + Copy>(
        &self,
        map: &ApexMap<M>,
        y_star: Option<f64>,
    ) -> StepDownOutput {
        let Some(apex) = y_star.and_then(|y| Apex::at_energy(y, map.energy())) else {
            return StepDownOutput::default();
        };
        let survives = |dy: f64| {
            let start = Apex {
                height: apex.height - dy,
                speed: apex.speed,
            };
            map.survived_steps(start, self.max_steps).1.is_none()
        };
        let up_end = apex.height - map.policy().lowest_apex(map.leg().alpha);
        StepDownOutput {
            max_step_down: Some(self.largest(|d| survives(-d), Self::MAX_STEP_DOWN)),
            max_step_up: Some(self.largest(survives, up_end.max(0.0))),
        }
    }

    /// The largest `d` in `[0, end]` with `ok` at every scanned size up to it (see the type).
    fn largest(&self, ok: impl Fn(f64) -> bool, end: f64) -> f64 {
        let n = Self::SCAN;
        let mut good = 0.0;
        for i in 1..=n {
            let d = end * i as f64 / n as f64;
            if ok(d) {
                good = d;
                continue;
            }
            let mut bad = d;
            while bad - good > Self::TOLERANCE {
                let mid = 0.5 * (good + bad);
                if ok(mid) {
                    good = mid;
                } else {
                    bad = mid;
                }
            }
            return good;
        }
        good
    }
}

/// What [`StepDownMeasure`] gives (units of `l0`; `None` without a stable fixed point).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct StepDownOutput {
    /// The largest step down survived.
    pub max_step_down: Option<f64>,
    /// The largest step up survived.
    pub max_step_up: Option<f64>,
}

impl Measure for StepDownMeasure {
    type Output = StepDownOutput;

    fn compute<M: StanceModel + Copy>(&self, map: &ApexMap<M>, start: Apex) -> StepDownOutput {
        let found = map.fixed_points(&FixedPointsMeasure::default().options);
        self.at(
            map,
            found.stable_nearest(start.height).map(|p| p.apex_height),
        )
    }

    fn stable(&self, out: &StepDownOutput) -> Option<bool> {
        Some(out.max_step_down.is_some())
    }

    fn columns(&self) -> Vec<&'static str> {
        vec!["max_step_down_m", "max_step_up_m"]
    }

    fn values(&self, out: &StepDownOutput, body: &Body, row: &mut Vec<Value>) {
        let l = body.leg_length_m;
        row.push(out.max_step_down.map(|d| d * l).into());
        row.push(out.max_step_up.map(|d| d * l).into());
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

/// The basin of attraction of the stable fixed point of `P_e` nearest the start apex height
/// (see [`super::basin`]); stable when the start apex lies in it: on its energy level, the
/// run from it converges to that gait.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BasinMeasure {
    /// Settings of the fixed-point search (when the measure searches on its own).
    pub fixed_points: FixedPointsMeasure,
    /// Settings of each basin.
    pub options: BasinOptions,
}

impl BasinMeasure {
    /// The stable rule in words.
    pub const RULE: &'static str = "in basin: the start apex height lies in the basin of attraction of the stable fixed point of P_e nearest it";

    /// The basin of the stable one of `fixed_points` (of the map's `P_e`) nearest the start
    /// apex height.
    pub fn of<M: StanceModel>(
        &self,
        map: &ApexMap<M>,
        start: Apex,
        fixed_points: &[FixedPoint],
    ) -> BasinOutput {
        let nearest = fixed_points.iter().filter(|p| p.stable).min_by(|a, b| {
            (a.apex_height - start.height)
                .abs()
                .total_cmp(&(b.apex_height - start.height).abs())
        });
        let basin = nearest
            .and_then(|p| super::basin::basin(map, fixed_points, p.apex_height, &self.options));
        BasinOutput {
            range: map.range(),
            fixed_point: basin.map(|b| b.fixed_point),
            low: basin.map(|b| b.low),
            high: basin.map(|b| b.high),
            start_in_basin: basin.is_some_and(|b| b.contains(start.height)),
            evaluations: basin.map_or(0, |b| b.evaluations),
        }
    }
}

impl Default for BasinMeasure {
    /// A sweep's settings: 32 scan points for the fixed points and for the basin, 16 more on
    /// each side of the fixed point.
    fn default() -> Self {
        BasinMeasure {
            fixed_points: FixedPointsMeasure::default(),
            options: BasinOptions {
                scan_points: 32,
                local_points: 16,
                ..BasinOptions::default()
            },
        }
    }
}

/// What [`BasinMeasure`] gives.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BasinOutput {
    /// The admissible range of apex heights (dimensionless).
    pub range: Option<(f64, f64)>,
    /// The stable fixed point whose basin this is (none without a stable fixed point).
    pub fixed_point: Option<f64>,
    /// The lower end of the basin.
    pub low: Option<BasinBound>,
    /// The upper end.
    pub high: Option<BasinBound>,
    /// Whether the start apex height lies in the basin.
    pub start_in_basin: bool,
    /// Evaluations of `P_e` for the basin.
    pub evaluations: usize,
}

impl BasinOutput {
    /// The basin's width (dimensionless; 0 without a stable fixed point).
    pub fn width(&self) -> f64 {
        match (self.low, self.high) {
            (Some(a), Some(b)) => b.height - a.height,
            _ => 0.0,
        }
    }

    /// The width over that of the admissible range (0 without a stable fixed point).
    pub fn fraction(&self) -> f64 {
        match self.range {
            Some((lo, hi)) => self.width() / (hi - lo),
            None => 0.0,
        }
    }
}

impl Measure for BasinMeasure {
    type Output = BasinOutput;

    fn compute<M: StanceModel + Copy>(&self, map: &ApexMap<M>, start: Apex) -> BasinOutput {
        let search = map.fixed_points(&self.fixed_points.options);
        self.of(map, start, &search.fixed_points)
    }

    fn stable(&self, out: &BasinOutput) -> Option<bool> {
        Some(out.start_in_basin)
    }

    fn columns(&self) -> Vec<&'static str> {
        vec![
            "basin_low_m",
            "basin_high_m",
            "basin_width_m",
            "basin_fraction",
        ]
    }

    fn values(&self, out: &BasinOutput, body: &Body, row: &mut Vec<Value>) {
        let l0 = body.leg_length_m;
        row.push(out.low.map(|b| b.height * l0).into());
        row.push(out.high.map(|b| b.height * l0).into());
        row.push((out.width() * l0).into());
        row.push(out.fraction().into());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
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
