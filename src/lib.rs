//! hopsim: the planar spring-mass (SLIP) model of running and hopping.
//!
//! A point mass on a massless spring leg alternates stance and flight. The library simulates
//! many consecutive hops, solves the boundary-value problem for the symmetric stance (the
//! stiffness `K*` and contact time `T*`), and analyses the apex return map.
//!
//! Floors, from the bottom up: [`model`] and [`integrate`]; [`stance`] and [`flight`];
//! [`sim`] and [`bvp`]; then the edges: [`scenario`] (TOML in), [`report`] and [`export`]
//! (results out), [`plot`], and the command line ([`app`], [`cli`]).

// `!(x > 0.0)` is used on purpose: it rejects NaN along with non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod apex;
pub mod app;
pub mod bvp;
pub mod cli;
mod dop853_tableau;
pub mod export;
pub mod flight;
pub mod integrate;
pub mod model;
pub mod paper;
pub mod plot;
pub mod report;
pub mod scenario;
pub mod sim;
pub mod stance;
