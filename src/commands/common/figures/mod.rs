//! The figure builders a command draws its figures with and `plot` redraws them with from the
//! command's CSVs (and the settings it wrote beside them), so that both draw the same figure.

pub mod basin;
pub mod continuation;
pub mod paper;
pub mod return_map;
pub mod run;
pub mod stability;
pub mod validity;
pub mod viability;
