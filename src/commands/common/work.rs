//! How much a computation may cost: the estimated evaluations of the apex map of a grid cell,
//! and the limit `--max-work` puts on a command's total.

use super::error::CommandError;
use hopsim::export;

/// Default of `--max-work`: the most evaluations of the apex map a command may ask for (about
/// half an hour on two cores at a few microseconds each).
pub const DEFAULT_MAX_WORK: f64 = 1e9;

/// Refuses a computation estimated at `work` evaluations of the apex map (`how` says how it
/// was counted) when that is more than `max` (`--max-work`).
pub fn check_work(what: &str, how: &str, work: f64, max: f64) -> Result<(), CommandError> {
    if !(max > 0.0) {
        return Err(CommandError::input(anyhow::anyhow!(
            "--max-work: expected a positive number of map evaluations, got {}",
            export::fmt_num(max)
        )));
    }
    if work > max {
        return Err(CommandError::input(anyhow::anyhow!(
            "{what} needs about {} evaluations of the apex map ({how}), more than the limit of {}: \
             use a smaller grid or fewer steps, or raise the limit with --max-work N",
            export::fmt_num(work.round()),
            export::fmt_num(max)
        )));
    }
    Ok(())
}
