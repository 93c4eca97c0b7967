//! The registry of sweep criteria, and the measure each names. One entry per criterion says
//! its name and description, what it builds on (the steps run from the start apex, the fixed
//! points of `P_e`), the measure of its own, its stable rule in words, the label of its stable
//! region and the work a cell takes; the criteria's own measures are listed once, by field.
//! From the registry come the [`Criterion`] choice, its [`CriterionSpec`], the composed
//! [`CriterionMeasure`] and its [`CriterionOutput`]. The stability and sweep commands, the
//! redraws and the bindings read all of it from here, and a sweep's values by column name
//! ([`crate::apex::SweepResult::table`], [`CriterionMeasure::tally`]).
//!
//! A new criterion with a measure of its own is the measure's file (a [`Measure`] and a
//! [`PartMeasure`]), its line in `parts` and its entry below.

use super::{
    BasinMeasure, FixedPointsMeasure, FixedPointsOutput, FullStateMeasure, Measure,
    MinSpeedMeasure, Panel, StepDownMeasure, StepsMeasure, StepsOutput,
};
use crate::apex::map::ApexMap;
use hopsim_core::model::{Apex, Body};
use hopsim_core::stance::StanceModel;
use hopsim_core::table::{Table, Value};
use serde::Serialize;

/// A criterion's own measure, computed on top of what the criterion builds on.
pub trait PartMeasure: Measure + Copy + Default {
    /// Whether the criterion's stable rule is this measure's own (else the fixed points' or
    /// the steps').
    const JUDGES: bool;

    /// The measure with default settings for runs of `max_steps` maps (default: its
    /// `Default`).
    #[inline]
    fn for_steps(max_steps: usize) -> Self {
        let _ = max_steps;
        Self::default()
    }

    /// The measure of `map` from `start`; `fixed` is the fixed-point output when the criterion
    /// computes it (`None` when the measure needs it and it is missing). Default: the measure
    /// on its own, [`Measure::compute`].
    #[inline]
    fn compute_part<M: StanceModel + Copy>(
        &self,
        map: &ApexMap<M>,
        start: Apex,
        fixed: Option<&FixedPointsOutput>,
    ) -> Option<Self::Output> {
        let _ = fixed;
        Some(self.compute(map, start))
    }
}

/// What the registry declares of a criterion.
#[derive(Debug, Clone, Copy)]
pub struct CriterionSpec {
    /// Whether the run of `steps` maps from the start apex is computed (columns `steps`,
    /// `survived`, `failure`).
    pub steps: bool,
    /// Whether the fixed points of `P_e` are computed (columns `fixed_points`, `slope`, ...).
    pub fixed_points: bool,
    /// The measure of its own, computed on top.
    pub part: Part,
    /// The stable rule in words, as summaries print it.
    pub rule: &'static str,
    /// The label of the stable region's outline on heat maps (`{steps}`: the steps run).
    pub region: &'static str,
    /// Evaluations of the apex map one cell takes beyond the steps run, about, as a function
    /// of the steps run.
    pub extra_work: fn(usize) -> f64,
}

macro_rules! criteria {
    (
        parts { $( $(#[$pdoc:meta])* $field:ident : $ty:ty as $pvariant:ident ),+ $(,)? }
        criteria { $(
            $(#[$doc:meta])* $variant:ident = $name:literal : $describe:literal {
                steps: $steps:literal, fixed_points: $fixed:literal, part: $part:ident,
                rule: $rule:expr, region: $region:literal, extra_work: $work:expr $(,)?
            }
        ),+ $(,)? }
    ) => {
        /// The measure a criterion adds to what it builds on.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum Part {
            /// Nothing beyond the steps and fixed points.
            None,
            $( $(#[$pdoc])* $pvariant ),+
        }

        hopsim_core::choice! {
            /// What a sweep computes per cell.
            pub enum Criterion: "criterion" {
                $( $(#[$doc])* $variant = $name : $describe ),+
            }
        }

        impl Criterion {
            /// What the registry declares of this criterion.
            #[inline]
            pub fn spec(self) -> &'static CriterionSpec {
                match self {
                    $( Criterion::$variant => {
                        const SPEC: CriterionSpec = CriterionSpec {
                            steps: $steps,
                            fixed_points: $fixed,
                            part: Part::$part,
                            rule: $rule,
                            region: $region,
                            extra_work: $work,
                        };
                        &SPEC
                    } ),+
                }
            }
        }

        /// The measure a [`Criterion`] names, as `hopsim stability` writes it: the columns of
        /// the steps and fixed-point measures always (those not computed left empty), and
        /// those of the criterion's own measure.
        #[derive(Debug, Clone, Copy, PartialEq, Serialize)]
        pub struct CriterionMeasure {
            /// The criterion.
            pub criterion: Criterion,
            /// Settings of the steps measure.
            pub steps: StepsMeasure,
            /// Settings of the fixed-point measure.
            pub fixed_points: FixedPointsMeasure,
            $( $(#[$pdoc])* pub $field: $ty ),+
        }

        /// What [`CriterionMeasure`] gives: each part when its criterion computes it.
        /// Commands and bindings read it through the table's columns
        /// ([`Measure::columns`], by name).
        #[derive(Debug, Clone, PartialEq, Serialize)]
        pub struct CriterionOutput {
            /// The run from the start apex.
            pub steps: Option<StepsOutput>,
            /// The fixed points of `P_e`.
            pub fixed_points: Option<FixedPointsOutput>,
            $( $(#[$pdoc])* pub $field: Option<<$ty as Measure>::Output> ),+
        }

        impl CriterionMeasure {
            /// The criterion's measure with `max_steps` and default settings otherwise.
            #[inline]
            pub fn new(criterion: Criterion, max_steps: usize) -> Self {
                CriterionMeasure {
                    criterion,
                    steps: StepsMeasure { max_steps },
                    fixed_points: FixedPointsMeasure::default(),
                    $( $field: <$ty as PartMeasure>::for_steps(max_steps) ),+
                }
            }

            /// A cell's output from its steps and fixed-point parts, the criterion's own
            /// measure computed on top.
            #[inline]
            fn with_parts<M: StanceModel + Copy>(
                &self,
                map: &ApexMap<M>,
                start: Apex,
                steps: Option<StepsOutput>,
                fixed: Option<FixedPointsOutput>,
            ) -> CriterionOutput {
                let part = self.criterion.part();
                CriterionOutput {
                    $( $field: (part == Part::$pvariant)
                        .then(|| self.$field.compute_part(map, start, fixed.as_ref()))
                        .flatten(), )+
                    steps,
                    fixed_points: fixed,
                }
            }

            /// The criterion's own verdict on a cell, when its measure judges.
            #[inline]
            fn own_stable(&self, out: &CriterionOutput) -> Option<Option<bool>> {
                match self.criterion.part() {
                    $( Part::$pvariant if <$ty as PartMeasure>::JUDGES => Some(
                        out.$field.as_ref().and_then(|o| self.$field.stable(o)),
                    ), )+
                    _ => None,
                }
            }

            /// The heat maps of the criterion's own measure.
            #[inline]
            fn own_panels(&self) -> Vec<Panel> {
                match self.criterion.part() {
                    $( Part::$pvariant => self.$field.panels(), )+
                    Part::None => Vec::new(),
                }
            }

            /// The columns of the criterion's own measure.
            #[inline]
            fn own_columns(&self) -> Vec<&'static str> {
                match self.criterion.part() {
                    $( Part::$pvariant => self.$field.columns(), )+
                    Part::None => Vec::new(),
                }
            }

            /// The values of the criterion's own measure (empty fields where not computed).
            #[inline]
            fn own_values(&self, out: &CriterionOutput, body: &Body, row: &mut Vec<Value>) {
                match self.criterion.part() {
                    $( Part::$pvariant => match &out.$field {
                        Some(o) => self.$field.values(o, body, row),
                        None => row.extend(self.$field.columns().iter().map(|_| Value::Empty)),
                    }, )+
                    Part::None => {}
                }
            }
        }
    };
}

/// The stable rule of the fixed-point measure.
const FIXED_POINT_RULE: &str = "stable fixed point: P_e has a fixed point with |slope| < 1";

// The registry: the criteria's own measures, one line each, then one entry per criterion.
criteria! {
    parts {
        /// Settings of the basin measure (criterion `basin`; its fixed points are those above).
        basin: BasinMeasure as Basin,
        /// Settings of the minimum-speed measure (criterion `min-speed`).
        min_speed: MinSpeedMeasure as MinSpeed,
        /// Settings of the full-state measure (criterion `full-state`).
        full_state: FullStateMeasure as FullState,
        /// Settings of the step-down measure (criterion `step-down`; its fixed points are
        /// those above).
        step_down: StepDownMeasure as StepDown,
    }
    criteria {
    /// Steps survived from the start apex (the 24-step criterion).
    Steps = "steps": "steps survived from the start apex (Seyfarth et al. 2002)" {
        steps: true, fixed_points: false, part: None,
        rule: "survived: the run from the start apex completes all steps",
        region: "stable: survived {steps} steps",
        extra_work: |_| 0.0,
    },
    /// Fixed points of `P_e` and their stability.
    FixedPoints = "fixed-points": "fixed points of the apex map P_e and their stability" {
        steps: false, fixed_points: true, part: None,
        rule: FIXED_POINT_RULE, region: "stable: a stable fixed point",
        extra_work: |_| 100.0,
    },
    /// Both.
    Both = "both": "both; the stable region is the fixed-point rule" {
        steps: true, fixed_points: true, part: None,
        rule: FIXED_POINT_RULE, region: "stable: a stable fixed point",
        extra_work: |_| 100.0,
    },
    /// The basin of attraction of the stable fixed point nearest the start apex height.
    Basin = "basin": "basin of attraction of the stable fixed point of P_e; stable: the start apex in it" {
        steps: false, fixed_points: true, part: Basin,
        rule: BasinMeasure::RULE, region: "stable: start apex in the basin",
        extra_work: |_| 300.0,
    },
    /// The lowest and highest start apex speed with a stable fixed point (continuation).
    MinSpeed = "min-speed": "lowest and highest start apex speed (at the start apex height) with a stable fixed point, by continuation" {
        steps: false, fixed_points: false, part: MinSpeed,
        rule: "stable speed: P_e has a stable fixed point at some start apex speed of the range",
        region: "stable: a stable speed in range",
        extra_work: |_| 1000.0,
    },
    /// Fixed points of the full-state map (height, speed) and their eigenvalues.
    FullState = "full-state": "fixed points of the full-state apex map (height, speed) and the eigenvalues of its Jacobian" {
        steps: false, fixed_points: false, part: FullState,
        rule: "stable full-state fixed point: every eigenvalue but a neutral one has |lambda| < 1",
        region: "stable: full-state fixed point",
        extra_work: |_| 500.0,
    },
    /// The largest single step down and up, at the stable fixed point, that the runner survives.
    StepDown = "step-down": "largest single step down and up in the ground, at the stable fixed point of P_e, that the runner survives for the rest of the run" {
        steps: false, fixed_points: true, part: StepDown,
        rule: FIXED_POINT_RULE, region: "stable: a stable fixed point",
        // The fixed points, then per direction 16 sizes scanned and about 20 bisection steps,
        // each a run of `steps` maps.
        extra_work: |steps| 100.0 + 2.0 * 36.0 * steps as f64,
    },
    }
}

// (A choice! enum cannot derive Default.) The one definition of the default criterion: what a
// scenario without `stability.criterion` and a command without `--criterion` compute, and what
// `--help` and the README name (tests check both).
#[allow(clippy::derivable_impls)]
impl Default for Criterion {
    #[inline]
    fn default() -> Self {
        Criterion::Both
    }
}

impl Criterion {
    /// Whether the steps survived are computed.
    #[inline]
    pub fn compute_steps(&self) -> bool {
        self.spec().steps
    }

    /// Whether the fixed points are computed.
    #[inline]
    pub fn compute_fixed_points(&self) -> bool {
        self.spec().fixed_points
    }

    /// The measure of its own.
    #[inline]
    pub fn part(&self) -> Part {
        self.spec().part
    }

    /// The stable rule in words.
    #[inline]
    pub fn rule(&self) -> &'static str {
        self.spec().rule
    }

    /// The label of the stable region on heat maps, for a run of `steps` maps.
    #[inline]
    pub fn region(&self, steps: usize) -> String {
        self.spec().region.replace("{steps}", &steps.to_string())
    }

    /// Evaluations of the apex map one cell takes over `steps` steps, about, and how that was
    /// counted (the terms of the sum).
    #[inline]
    pub fn cell_work(&self, steps: usize) -> (f64, String) {
        let mut per_cell = 0.0;
        let mut parts = Vec::new();
        if self.compute_steps() {
            per_cell += steps as f64;
            parts.push(format!("{steps} steps"));
        }
        let extra = (self.spec().extra_work)(steps);
        if extra > 0.0 {
            per_cell += extra;
            parts.push(format!("about {extra} for {self}"));
        }
        (per_cell, parts.join(" + "))
    }

    /// The criterion that computes what the two flags ask for (`None` when neither).
    #[inline]
    pub fn from_flags(steps: bool, fixed_points: bool) -> Option<Criterion> {
        Criterion::ALL.iter().copied().find(|c| {
            c.compute_steps() == steps
                && c.compute_fixed_points() == fixed_points
                && c.part() == Part::None
        })
    }
}

impl CriterionMeasure {
    /// The steps and fixed-point measures, each present when the criterion computes it.
    #[inline]
    pub fn parts(&self) -> (Option<StepsMeasure>, Option<FixedPointsMeasure>) {
        (
            self.criterion.compute_steps().then_some(self.steps),
            self.criterion
                .compute_fixed_points()
                .then_some(self.fixed_points),
        )
    }

    /// The stable rule in words (from the registry, [`Criterion::spec`]).
    #[inline]
    pub fn rule(&self) -> &'static str {
        self.criterion.rule()
    }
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
    #[inline]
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

    #[inline]
    fn compute<M: StanceModel + Copy>(&self, map: &ApexMap<M>, start: Apex) -> Self::Output {
        let (steps, fixed) = self.parts().compute(map, start);
        self.with_parts(map, start, steps, fixed)
    }

    #[inline]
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

    #[inline]
    fn stable(&self, out: &Self::Output) -> Option<bool> {
        match self.own_stable(out) {
            Some(verdict) => verdict,
            None => self.parts().stable(&(out.steps, out.fixed_points.clone())),
        }
    }

    #[inline]
    fn columns(&self) -> Vec<&'static str> {
        let mut c = self.steps.columns();
        c.extend(self.fixed_points.columns());
        c.extend(self.own_columns());
        c
    }

    #[inline]
    fn values(&self, out: &Self::Output, body: &Body, row: &mut Vec<Value>) {
        match &out.steps {
            Some(o) => self.steps.values(o, body, row),
            None => row.extend(self.steps.columns().iter().map(|_| Value::Empty)),
        }
        match &out.fixed_points {
            Some(o) => self.fixed_points.values(o, body, row),
            None => row.extend(self.fixed_points.columns().iter().map(|_| Value::Empty)),
        }
        self.own_values(out, body, row);
    }

    #[inline]
    fn panels(&self) -> Vec<Panel> {
        let mut p = self.parts().panels();
        p.extend(self.own_panels());
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_criterion_declares_its_rule_region_and_work() {
        for &c in Criterion::ALL {
            let s = c.spec();
            assert!(
                !s.rule.is_empty() && s.region.starts_with("stable: "),
                "{c}"
            );
            assert!(
                s.steps || s.fixed_points || s.part != Part::None,
                "{c} computes nothing"
            );
            let (work, how) = c.cell_work(24);
            assert!(work > 0.0 && !how.is_empty(), "{c}");
        }
        assert_eq!(Criterion::from_flags(true, true), Some(Criterion::Both));
        assert_eq!(Criterion::from_flags(true, false), Some(Criterion::Steps));
        assert_eq!(
            Criterion::from_flags(false, true),
            Some(Criterion::FixedPoints)
        );
        assert_eq!(Criterion::from_flags(false, false), None);
        assert_eq!(Criterion::Steps.region(24), "stable: survived 24 steps");
        assert_eq!(
            Criterion::Both.cell_work(24),
            (124.0, "24 steps + about 100 for both".into())
        );
        assert_eq!(Criterion::StepDown.cell_work(10).0, 100.0 + 720.0);
    }
}
