//! How much a computation may cost: the estimated evaluations of the apex map of a grid cell,
//! and the limit `--max-work` puts on a command's total.

use super::error::CommandError;
use hopsim::export;
use hopsim::scenario::Criterion;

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

/// Evaluations of the apex map one cell of `criterion` over `steps` steps takes, about, and
/// how that was counted (the terms of the sum); for `stability` and `sweep`.
pub fn cell_work(c: Criterion, steps: usize) -> (f64, String) {
    let mut per_cell = 0.0;
    let mut parts = Vec::new();
    if c.compute_steps() {
        per_cell += steps as f64;
        parts.push(format!("{steps} steps"));
    }
    let extra = match c {
        Criterion::Steps => 0.0,
        Criterion::FixedPoints | Criterion::Both => 100.0,
        Criterion::Basin => 300.0,
        Criterion::MinSpeed => 1000.0,
        Criterion::FullState => 500.0,
        // The fixed points, then per direction 16 sizes scanned and about 20 bisection steps,
        // each a run of `steps` maps.
        Criterion::StepDown => 100.0 + 2.0 * 36.0 * steps as f64,
    };
    if extra > 0.0 {
        per_cell += extra;
        parts.push(format!("about {extra} for {c}"));
    }
    (per_cell, parts.join(" + "))
}
