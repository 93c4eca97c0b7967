//! The fixed points of the full-state apex map and their eigenvalues.

use super::{FixedPointsMeasure, Measure, Panel, PanelValue, PartMeasure};
use crate::apex::fixed_point::FixedPointOptions;
use crate::apex::full_state::{self, FullStateFixedPoint, FullStateOptions};
use crate::apex::map::ApexMap;
use hopsim_core::model::{Apex, Body};
use hopsim_core::stance::StanceModel;
use hopsim_core::table::Value;
use serde::Serialize;
use std::fmt::Debug;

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
        // A lossy leg's fixed points need not lie at the start energy: its start apex's orbit
        // seeds them too.
        let starts = if map.model().lossy() {
            vec![start]
        } else {
            Vec::new()
        };
        let r = full_state::search_from(map, &starts, &self.options);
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

    fn panels(&self) -> Vec<Panel> {
        vec![Panel {
            title: "stable fixed point of the full-state map".into(),
            column: "full_state_spectral_radius",
            value: PanelValue::Plain,
            colorbar_label: "largest |eigenvalue| (the neutral one aside)",
            value_range: Some((0.0, 1.0)),
            missing_label: super::MISSING_FULL_STATE,
        }]
    }
}

impl PartMeasure for FullStateMeasure {
    const JUDGES: bool = true;
}
