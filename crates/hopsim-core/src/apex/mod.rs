//! The apex return map as an object ([`ApexMap`]: one hop from apex to apex, hops, orbits, the
//! 1-D map `P_e` at fixed system energy) and its fixed points and slopes. The analyses built
//! on the map (measures, sweeps, continuation, basins, viability) are in `hopsim-analysis`.

pub mod fixed_point;
pub mod map;

pub use fixed_point::{loss_of_stability, FixedPoint, FixedPointOptions, FixedPointSearch};
pub use map::{admissible_range, cobweb, ApexMap, Hop, Hops, Orbit};
