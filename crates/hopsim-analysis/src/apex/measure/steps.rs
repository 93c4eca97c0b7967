//! Steps survived from the start apex (Seyfarth et al. 2002).

use super::{Measure, Panel, PanelValue};
use crate::apex::map::ApexMap;
use hopsim_core::model::{Apex, Body, Failure};
use hopsim_core::stance::StanceModel;
use hopsim_core::table::Value;
use serde::Serialize;
use std::fmt::Debug;

/// Steps survived from the start apex: the criterion of Seyfarth et al. (2002) (stable when
/// the runner completes `max_steps` apex-to-apex maps).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct StepsMeasure {
    /// Apex-to-apex maps to survive (default 24).
    pub max_steps: usize,
}

impl Default for StepsMeasure {
    #[inline]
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

    #[inline]
    fn compute<M: StanceModel + Copy>(&self, map: &ApexMap<M>, start: Apex) -> StepsOutput {
        let (steps, failure) = map.survived_steps(start, self.max_steps);
        StepsOutput {
            steps,
            survived: steps == self.max_steps,
            failure,
        }
    }

    #[inline]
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

    #[inline]
    fn stable(&self, out: &StepsOutput) -> Option<bool> {
        Some(out.survived)
    }

    #[inline]
    fn columns(&self) -> Vec<&'static str> {
        vec!["steps", "survived", "failure"]
    }

    #[inline]
    fn values(&self, out: &StepsOutput, _: &Body, row: &mut Vec<Value>) {
        row.push(out.steps.into());
        row.push(out.survived.into());
        row.push(out.failure.map(|f| f.name()).into());
    }

    #[inline]
    fn panels(&self) -> Vec<Panel> {
        vec![Panel {
            title: format!("steps survived from the start apex (of {})", self.max_steps),
            column: "steps",
            value: PanelValue::Plain,
            colorbar_label: "steps survived",
            value_range: Some((0.0, self.max_steps as f64)),
            missing_label: super::MISSING_RUN,
        }]
    }
}
