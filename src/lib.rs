//! hopsim: the planar spring-mass (SLIP) model of running and hopping.
//!
//! A point mass on a massless spring leg alternates stance and flight. The library simulates
//! many consecutive hops, solves the boundary-value problem for the symmetric stance (the
//! stiffness `K*` and contact time `T*`), and analyses the apex return map.
//!
//! Floors, from the bottom up: [`model`] and [`integrate`]; [`stance`] and [`flight`];
//! [`sim`] and [`bvp`]; then the edges: [`scenario`] (TOML in), [`report`] and [`export`]
//! (results out), [`plot`], and the command line ([`app`], [`cli`]).
//!
//! ```
//! use hopsim::bvp;
//! use hopsim::model::Touchdown;
//! use hopsim::sim::{simulate, Leg, RunOptions, RunOutcome};
//! use hopsim::stance::NumericalStance;
//!
//! // The paper's section 4 example: V_X = 1.60, V_Y = 0.245, alpha = 0.50 rad.
//! let td = Touchdown::new(1.60, 0.245, 0.50);
//! let stance = NumericalStance::default();
//! let sol = bvp::solve(&td, &stance).unwrap();
//! assert!((sol.k_star - 15.493).abs() < 1e-3 && (sol.t_star - 0.622).abs() < 1e-3);
//!
//! // At K = K* the gait repeats its apex step after step.
//! let leg = Leg { k: sol.k_star, alpha: td.alpha };
//! let opts = RunOptions { steps: 5, sample_interval: None, start_time: 0.0 };
//! let run = simulate(&stance, leg, td.apex(), &opts);
//! assert_eq!(run.outcome, RunOutcome::Completed);
//! assert!((run.steps[4].apex_height - td.apex().height).abs() < 1e-8);
//! ```

#![warn(missing_docs)]
// `!(x > 0.0)` is used on purpose: it rejects NaN along with non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod apex;
pub mod bvp;
pub mod choice;
mod dop853_tableau;
pub mod export;
pub mod flight;
pub mod integrate;
pub mod model;
#[cfg(feature = "scenario")]
pub mod paper;
#[cfg(feature = "scenario")]
pub mod param_sweep;
#[cfg(feature = "plot")]
pub mod plot;
pub mod reference;
pub mod report;
#[cfg(feature = "scenario")]
pub mod scenario;
#[cfg(feature = "scenario")]
pub mod setting;
pub mod shard;
pub mod sim;
pub mod stance;
pub mod table;
