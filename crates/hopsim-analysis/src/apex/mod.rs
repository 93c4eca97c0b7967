//! The apex return map and its stability: the map as an object ([`ApexMap`]: the 1-D map
//! `P_e` at fixed system energy, the full-state map, hops and orbits), its fixed points and
//! slopes, and sweeps of per-cell measures over a grid.

pub mod basin;
pub mod continuation;
pub mod continuation2d;
pub mod full_state;
pub mod measure;
pub mod sweep;
pub mod validity;
pub mod viability;
pub mod viability2d;

pub use basin::{
    Basin, BasinBound, BasinOptions, BoundKind, ChartCell, ChartOptions, StartOutcome,
};
// The map floor (hopsim-core), so that `apex::ApexMap` and `apex::map` name it here too.
pub use hopsim_core::apex::*;
pub use measure::{
    BasinMeasure, CriterionMeasure, FixedPointsMeasure, FullStateMeasure, Measure, MinSpeedMeasure,
    StepDownMeasure, StepsMeasure,
};
pub use measure::{CriterionSpec, Part, PartMeasure};
pub use sweep::{
    linspace, mask_iou, par_map, sweep, sweep_policies, Criterion, Grid, Progress, SweepOptions,
    SweepResult,
};
