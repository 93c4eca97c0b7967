//! hopsim-analysis: the analyses on the apex return map of the spring-mass model.
//!
//! Everything here asks a question of [`hopsim_core::apex::ApexMap`] over many maps or many
//! starts: per-cell measures and sweeps over a grid of legs, continuation of fixed points in a
//! parameter, basins of attraction, viability, the full-state map and the validity of the
//! approximate stance models. The [`apex`] module re-exports the map floor beside them.

#![warn(missing_docs)]
// `!(x > 0.0)` is used on purpose: it rejects NaN along with non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod apex;
pub mod bipedal;
