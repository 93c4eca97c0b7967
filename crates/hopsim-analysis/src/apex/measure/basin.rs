//! The basin of attraction of the stable fixed point nearest the start apex.

use super::{FixedPointsMeasure, FixedPointsOutput, Measure, Panel, PanelValue, PartMeasure};
use crate::apex::basin::{BasinBound, BasinOptions};
use crate::apex::fixed_point::FixedPoint;
use crate::apex::map::ApexMap;
use hopsim_core::model::{Apex, Body};
use hopsim_core::stance::StanceModel;
use hopsim_core::table::Value;
use serde::Serialize;
use std::fmt::Debug;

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
        let basin = nearest.and_then(|p| {
            crate::apex::basin::basin(map, fixed_points, p.apex_height, &self.options)
        });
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

    fn panels(&self) -> Vec<Panel> {
        vec![Panel {
            title: "basin of attraction of the stable fixed point".into(),
            // The basin's ends are there exactly when it has a fixed point.
            column: "basin_fraction",
            value: PanelValue::Where("basin_low_m"),
            colorbar_label: "basin width / admissible range of apex heights",
            value_range: Some((0.0, 1.0)),
            missing_label: super::MISSING_FIXED_POINT,
        }]
    }
}

impl PartMeasure for BasinMeasure {
    const JUDGES: bool = true;

    fn compute_part<M: StanceModel + Copy>(
        &self,
        map: &ApexMap<M>,
        start: Apex,
        fixed: Option<&FixedPointsOutput>,
    ) -> Option<BasinOutput> {
        fixed.map(|f| self.of(map, start, &f.fixed_points))
    }
}
