//! The commands behind the command line: each takes its plain options (parsed from the command
//! line by the binary's `cli` module), reads its inputs, calls the library, prints and writes
//! its results (files through [`hopsim::export`], figures through [`hopsim::plot`]). What they
//! share is in [`common`]; a command imports that and the library, never another command.

#[macro_use]
pub mod common;

pub mod basin;
pub mod continuation;
pub mod fixed_points;
pub mod merge;
pub mod paper;
pub mod plot;
pub mod return_map;
pub mod run;
pub mod solve;
pub mod stability;
pub mod sweep;
pub mod validity;
pub mod viability;
