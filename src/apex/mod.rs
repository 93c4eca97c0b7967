//! The apex return map and its stability: the 1-D map `P_e` at fixed system energy, its fixed
//! points and slopes, and (K, alpha) sweeps of the steps-survived and fixed-point criteria.

pub mod fixed_point;
pub mod return_map;
pub mod sweep;

pub use fixed_point::{
    fixed_points, loss_of_stability, FixedPoint, FixedPointOptions, FixedPointSearch,
};
pub use return_map::{admissible_range, cobweb, full_map, orbit, return_map, Orbit};
pub use sweep::{
    linspace, mask_iou, survived_steps, sweep, Cell, Criterion, SweepOptions, SweepResult,
};
