//! The stance dynamics a command computes: one named on the command line, all of them, or the
//! scenario's.

use super::error::CommandError;
use hopsim::choice::{list_or, Choice};
use hopsim::scenario::Scenario;
use hopsim::stance::Dynamics;

/// One stance dynamics, or all of them (`--dynamics D|all`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DynamicsChoice {
    One(Dynamics),
    All,
}

impl DynamicsChoice {
    /// The dynamics to compute, `default` when none was given.
    pub fn resolve(choice: Option<DynamicsChoice>, default: Dynamics) -> Vec<Dynamics> {
        match choice {
            None => vec![default],
            Some(DynamicsChoice::One(d)) => vec![d],
            Some(DynamicsChoice::All) => Dynamics::ALL.to_vec(),
        }
    }
}

impl DynamicsChoice {
    /// The dynamics to compute for the scenario `s`, its own when none was given: `all` is
    /// those that apply to its leg (a leg force law other than the linear spring has only
    /// the integrated stance), and a closed form named for such a leg is an input error.
    pub fn resolve_for(
        choice: Option<DynamicsChoice>,
        s: &Scenario,
    ) -> Result<Vec<Dynamics>, CommandError> {
        let all = DynamicsChoice::resolve(choice, s.dynamics);
        if s.law.is_linear() {
            return Ok(all);
        }
        if let Some(DynamicsChoice::One(d)) = choice {
            hopsim::setting::check_law(s, d).map_err(|e| super::error::bad("--dynamics", e))?;
        }
        Ok(all.into_iter().filter(|d| d.integrates()).collect())
    }
}

impl std::str::FromStr for DynamicsChoice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        if s == "all" {
            return Ok(DynamicsChoice::All);
        }
        s.parse::<Dynamics>().map(DynamicsChoice::One).map_err(|_| {
            let mut names = Dynamics::NAMES.to_vec();
            names.push("all");
            format!(
                "unknown dynamics '{}': expected {}",
                hopsim::export::cut_text(s),
                list_or(&names)
            )
        })
    }
}
