//! What the commands share: their error type, their output (checked standard output and the
//! staged result sets), the reading of their scenario, their progress reports, the axis flags
//! of the grid commands, the work limit, the figure style and the figure builders that `plot`
//! redraws with. The commands import this and the library, never each other.

#[macro_use]
pub mod output;

pub mod axes;
pub mod bipedal;
pub mod dynamics;
pub mod error;
pub mod figures;
pub mod progress;
pub mod reports;
pub mod scenario;
pub mod shards;
pub mod stability_files;
pub mod style;
pub mod work;
