//! hopsim-core: the physics of the planar spring-mass (SLIP) model of running and hopping.
//!
//! A point mass on a massless spring leg alternates stance and flight. This crate holds
//! everything that computes a hop and knows nothing of files, figures or the command line.
//! Modules from the bottom up: [`text`] (message text), [`table`] (typed rows), [`choice`],
//! [`model`], [`terrain`] and [`numeric`] (shared numerics); [`integrate`] (the stance integrators and event location);
//! [`stance`] (the stance models), [`flight`] and [`leg`] (leg placement); [`apex`] (the
//! apex return map and its fixed points); [`bipedal`] (the two-legged model of walking and
//! running); [`sim`] (multi-step runs), [`bvp`] (the symmetric
//! stance `K*`, `T*`), [`reference`] (reference cases) and [`report`] (a run in SI units).
//!
//! ```
//! use hopsim_core::bvp;
//! use hopsim_core::model::Touchdown;
//! use hopsim_core::sim::{simulate, Leg, RunOptions, RunOutcome};
//! use hopsim_core::stance::NumericalStance;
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
pub mod bipedal;
pub mod bvp;
pub mod choice;
pub mod flight;
pub mod integrate;
pub mod leg;
pub mod model;
pub mod numeric;
pub mod reference;
pub mod report;
pub mod sim;
pub mod stance;
pub mod table;
pub mod terrain;
pub mod text;
