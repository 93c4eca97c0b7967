//! The stance dynamics a command computes: one named on the command line, all of them, or the
//! scenario's.

use hopsim::choice::{list_or, Choice};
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
