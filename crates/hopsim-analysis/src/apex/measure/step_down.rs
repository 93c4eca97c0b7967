//! The largest single step down and up of the ground that the runner survives.

use super::{FixedPointsMeasure, FixedPointsOutput, Measure, Panel, PanelValue, PartMeasure};
use crate::apex::map::ApexMap;
use hopsim_core::model::{Apex, Body};
use hopsim_core::stance::StanceModel;
use hopsim_core::table::Value;
use serde::Serialize;
use std::fmt::Debug;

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

impl Default for StepDownMeasure {
    fn default() -> Self {
        StepDownMeasure { max_steps: 24 }
    }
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

    fn panels(&self) -> Vec<Panel> {
        vec![
            Panel {
                title: "largest step down survived at the fixed point".into(),
                column: "max_step_down_m",
                value: PanelValue::Plain,
                colorbar_label: "max step down (m)",
                value_range: None,
                missing_label: "",
            },
            Panel {
                title: "largest step up survived at the fixed point".into(),
                column: "max_step_up_m",
                value: PanelValue::Plain,
                colorbar_label: "max step up (m)",
                value_range: None,
                missing_label: "",
            },
        ]
    }
}

impl PartMeasure for StepDownMeasure {
    /// Judged by the fixed points it starts from.
    const JUDGES: bool = false;

    fn for_steps(max_steps: usize) -> Self {
        StepDownMeasure { max_steps }
    }

    fn compute_part<M: StanceModel + Copy>(
        &self,
        map: &ApexMap<M>,
        _: Apex,
        fixed: Option<&FixedPointsOutput>,
    ) -> Option<StepDownOutput> {
        fixed.map(|f| self.at(map, f.stable_apex_height))
    }
}
