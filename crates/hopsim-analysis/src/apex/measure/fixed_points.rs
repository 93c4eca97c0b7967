//! The fixed points of `P_e` at the start apex's energy and their stability.

use super::{Measure, Panel, PanelValue};
use crate::apex::fixed_point::{FixedPoint, FixedPointOptions};
use crate::apex::map::ApexMap;
use hopsim_core::model::{Apex, Body};
use hopsim_core::stance::StanceModel;
use hopsim_core::table::Value;
use serde::Serialize;
use std::fmt::Debug;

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
    #[inline]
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

    #[inline]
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

    #[inline]
    fn stable(&self, out: &FixedPointsOutput) -> Option<bool> {
        Some(out.stable_apex_height.is_some())
    }

    #[inline]
    fn columns(&self) -> Vec<&'static str> {
        vec![
            "fixed_points",
            "stable_apex_height_m",
            "stable_apex_height",
            "slope",
            "stable",
        ]
    }

    #[inline]
    fn values(&self, out: &FixedPointsOutput, body: &Body, row: &mut Vec<Value>) {
        row.push(out.fixed_points.len().into());
        row.push(out.stable_apex_height.map(|y| y * body.leg_length_m).into());
        row.push(out.stable_apex_height.into());
        row.push(out.slope.into());
        row.push(out.stable_apex_height.is_some().into());
    }

    #[inline]
    fn panels(&self) -> Vec<Panel> {
        vec![Panel {
            title: "stable fixed point of the apex map".into(),
            column: "slope",
            value: PanelValue::Abs,
            colorbar_label: "|slope| of P_e at the stable fixed point",
            value_range: Some((0.0, 1.0)),
            missing_label: super::MISSING_FIXED_POINT,
        }]
    }
}
