//! hopsim: the planar spring-mass (SLIP) model of running and hopping.
//!
//! A point mass on a massless spring leg alternates stance and flight. The library simulates
//! many consecutive hops, solves the boundary-value problem for the symmetric stance (the
//! stiffness `K*` and contact time `T*`), and analyses the apex return map.
//!
//! This crate is the facade over the floors of the workspace, each a crate that depends only
//! on the ones below it:
//!
//! | floor | crate | modules re-exported here |
//! |---|---|---|
//! | physics | `hopsim-core` | [`text`], [`table`], [`choice`], [`model`], [`terrain`], [`integrate`], [`stance`], [`flight`], [`leg`], [`sim`], [`bvp`], [`reference`], [`report`] (and the map of [`apex`]) |
//! | analyses | `hopsim-analysis` | [`apex`] (the map, fixed points, measures, sweeps, continuation, basins, viability, validity) |
//! | inputs and outputs | `hopsim-io` (feature `scenario`) | `scenario`, `setting`, `param_sweep`, `export`, `shard` |
//! | figures | `hopsim-plot` (feature `plot`) | `plot` |
//! | the paper | `hopsim-paper` (feature `scenario`) | `paper` |
//!
//! The `hopsim` command line is this crate's binary (feature `cli`, on by default).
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

pub use hopsim_analysis::apex;

/// The bipedal model ([`hopsim_core::bipedal`]) and its analyses on the Poincare sections
/// ([`hopsim_analysis::bipedal`], also as `analysis`).
pub mod bipedal {
    pub use hopsim_analysis::bipedal as analysis;
    pub use hopsim_analysis::bipedal::{BipedFixedPoint, ChartCell, Family, FamilyParam};
    pub use hopsim_core::bipedal::*;
}
pub use hopsim_core::{
    bvp, choice, flight, integrate, leg, model, reference, report, sim, stance, table, terrain,
    text,
};
#[cfg(feature = "scenario")]
pub use hopsim_io::{export, param_sweep, scenario, setting, shard};
#[cfg(feature = "scenario")]
pub use hopsim_paper as paper;
#[cfg(feature = "plot")]
pub use hopsim_plot as plot;
