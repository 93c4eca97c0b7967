//! hopsim: the planar spring-mass (SLIP) model of running and hopping.
//!
//! A point mass on a massless spring leg alternates stance and flight. The library simulates
//! many consecutive hops, solves the boundary-value problem for the symmetric stance (the
//! stiffness `K*` and contact time `T*`), and analyses the apex return map.

mod dop853_tableau;
pub mod apex;
pub mod bvp;
pub mod flight;
pub mod integrate;
pub mod model;
pub mod sim;
pub mod stance;
