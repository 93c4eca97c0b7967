//! The band of start apex speeds with a stable fixed point, by continuation.

use super::{FixedPointsMeasure, Measure, Panel, PanelValue, PartMeasure};
use crate::apex::continuation::{continuation, ContinuationOptions, Family};
use crate::apex::fixed_point::FixedPointOptions;
use crate::apex::map::ApexMap;
use hopsim_core::model::{Apex, Body};
use hopsim_core::stance::StanceModel;
use hopsim_core::table::Value;
use serde::Serialize;
use std::fmt::Debug;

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

    fn panels(&self) -> Vec<Panel> {
        let range = Some(self.speed_range_m_s);
        vec![
            Panel {
                title: "lowest self-stable start apex speed".into(),
                column: "min_stable_speed_m_s",
                value: PanelValue::Plain,
                colorbar_label: "lowest stable speed (m/s)",
                value_range: range,
                missing_label: super::MISSING_SPEED,
            },
            Panel {
                title: "highest self-stable start apex speed".into(),
                column: "max_stable_speed_m_s",
                value: PanelValue::Plain,
                colorbar_label: "highest stable speed (m/s)",
                value_range: range,
                missing_label: super::MISSING_SPEED,
            },
        ]
    }
}

impl PartMeasure for MinSpeedMeasure {
    const JUDGES: bool = true;
}
