//! Why a scenario could not be loaded: [`ScenarioError`], naming the file, the dotted key, what
//! was expected and, where the file has it, the line and column.

use super::grid::GridError;
use super::values::ValueError;
use crate::export::cut_text;
use std::fmt;
use std::path::PathBuf;

/// A line and column (both from 1) in a scenario file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Location {
    /// Line, from 1.
    pub line: usize,
    /// Column in characters, from 1.
    pub column: usize,
}

impl Location {
    /// The location of byte `offset` of `text`.
    pub fn of_offset(text: &str, offset: usize) -> Location {
        let mut offset = offset.min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let before = &text[..offset];
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        Location {
            line: before.matches('\n').count() + 1,
            column: before[line_start..].chars().count() + 1,
        }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}, column {}", self.line, self.column)
    }
}

fn location_suffix(at: &Option<Location>) -> String {
    at.map(|l| format!(" ({l})")).unwrap_or_default()
}

/// Why a scenario could not be loaded. Every message starts with the file.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{}: cannot read the scenario file: {source}", file.display())]
    Read {
        /// The file.
        file: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The text is not valid TOML; `message` is toml's report with line and column.
    #[error("{}: invalid TOML: {message}", file.display())]
    Syntax {
        /// The file.
        file: PathBuf,
        /// toml's report.
        message: String,
    },
    /// A key is unknown, missing, of the wrong type or not admissible.
    #[error("{}: {}: {problem}{}", file.display(), cut_text(key), location_suffix(at))]
    Invalid {
        /// The file.
        file: PathBuf,
        /// Dotted key, e.g. `body.mass_kg` (a table name such as `leg` when the problem
        /// concerns several of its keys; `(document)` when toml could not say).
        key: String,
        /// What is wrong (boxed, to keep `Result<_, ScenarioError>` small).
        problem: Box<Problem>,
        /// Where in the file: the key's value, or the table's header for a missing key or a
        /// rule about several keys; `None` when the file does not have it.
        at: Option<Location>,
    },
    /// A value given on the command line (`--set KEY=VALUE`, a sweep's `--axis`) makes the
    /// scenario invalid: its key is unknown, its value of the wrong type or not admissible,
    /// or a rule about several keys fails because of it.
    #[error("{}: {}: {problem} (from {})", file.display(), cut_text(key), cut_text(origin))]
    Override {
        /// The scenario file the value was applied to.
        file: PathBuf,
        /// Dotted key, as in [`ScenarioError::Invalid`].
        key: String,
        /// What is wrong.
        problem: Box<Problem>,
        /// Where the value came from, e.g. `--set leg.K=-1`.
        origin: String,
    },
}

impl ScenarioError {
    /// The dotted key the error is about, if any.
    pub fn key(&self) -> Option<&str> {
        match self {
            ScenarioError::Invalid { key, .. } | ScenarioError::Override { key, .. } => Some(key),
            _ => None,
        }
    }

    /// What is wrong with the key, if the error is about one.
    pub fn problem(&self) -> Option<&Problem> {
        match self {
            ScenarioError::Invalid { problem, .. } | ScenarioError::Override { problem, .. } => {
                Some(problem)
            }
            _ => None,
        }
    }

    /// Where in the file, when known (syntax errors carry it in their message).
    pub fn location(&self) -> Option<Location> {
        match self {
            ScenarioError::Invalid { at, .. } => *at,
            _ => None,
        }
    }
}

/// The start groups, as error messages list them.
const START_GROUPS: &str = "start.apex_height_m + start.apex_speed_m_s, \
                            start.touchdown_vx_m_s + start.touchdown_vy_m_s, or \
                            start.touchdown_vx_froude + start.touchdown_vy_froude";

/// What is wrong with a key of a scenario file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Problem {
    /// The key is not one of its table's.
    #[error("unknown key, expected {}", one_of(known))]
    UnknownKey {
        /// The keys of the table, in order.
        known: Vec<&'static str>,
    },
    /// The value has the wrong TOML type (or is not one of the names the key takes).
    #[error("expected {expected}, got {found}")]
    WrongType {
        /// What the key holds.
        expected: &'static str,
        /// The value as written (at most 60 characters).
        found: String,
    },
    /// The value is of the right type but not admissible.
    #[error("{}", value_message(expected, error))]
    Value {
        /// What the key holds.
        expected: &'static str,
        /// Why the value is not admissible.
        error: ValueError,
    },
    /// A required key or table is absent.
    #[error("missing; expected {expected}")]
    Missing {
        /// What the key holds.
        expected: &'static str,
    },
    /// One key of a start group is given without the other.
    #[error("missing; expected {expected} (the {group} start needs both {given} and {key})")]
    MissingPartner {
        /// What the missing key holds.
        expected: &'static str,
        /// The group: `apex`, `touchdown` or `dimensionless touchdown`.
        group: &'static str,
        /// The key given.
        given: &'static str,
        /// The key missing.
        key: &'static str,
    },
    /// Several keys of which at most one may be given.
    #[error("expected exactly one {what} key (one of {}), got {}", options.join(", "), given.join(", "))]
    SeveralOf {
        /// What the keys choose, e.g. `stiffness`.
        what: &'static str,
        /// The alternatives.
        options: Vec<&'static str>,
        /// Those given.
        given: Vec<&'static str>,
    },
    /// None of the keys of which exactly one must be given.
    #[error("missing {what}; expected exactly one of {}", options.join(", "))]
    NoneOf {
        /// What the keys choose, e.g. `stiffness`.
        what: &'static str,
        /// The alternatives.
        options: Vec<&'static str>,
    },
    /// No start group.
    #[error("missing start state; expected exactly one group of {START_GROUPS}")]
    NoStartGroup,
    /// Keys of several start groups.
    #[error("expected exactly one start group ({START_GROUPS}), got keys of several groups: {}", given.join(", "))]
    SeveralStartGroups {
        /// The start keys given.
        given: Vec<&'static str>,
    },
    /// An apex at or below the touchdown height, where the leg cannot be placed.
    #[error("expected an apex height in metres above the touchdown height l0 cos(alpha) = {} m, got {} m", crate::export::fmt_num(*touchdown_height_m), crate::export::fmt_num(*got_m))]
    ApexNotAboveTouchdown {
        /// `l0 cos(alpha)`, in m.
        touchdown_height_m: f64,
        /// The apex height given, in m.
        got_m: f64,
    },
    /// A name that is not one plain path component.
    #[error(
        "expected a name usable as a folder name (no '/', '\\', '.' or '..'), got {:?}",
        cut_text(name)
    )]
    NotAFolderName {
        /// The name given.
        name: String,
    },
    /// A key of one leg policy given with another policy.
    #[error("applies only to leg.policy = \"{applies}\" (the policy is \"{policy}\"); remove it or set the policy")]
    NotForPolicy {
        /// The policy the key belongs to.
        applies: &'static str,
        /// The scenario's policy.
        policy: &'static str,
    },
    /// A key the policy needs is absent.
    #[error("missing; leg.policy = \"{policy}\" needs it: expected {expected}")]
    MissingForPolicy {
        /// What the key holds.
        expected: &'static str,
        /// The scenario's policy.
        policy: &'static str,
    },
    /// A key of one leg force law given with another law.
    #[error(
        "applies only to leg.law = \"{applies}\" (the law is \"{law}\"); remove it or set the law"
    )]
    NotForLaw {
        /// The law the key belongs to.
        applies: &'static str,
        /// The scenario's law.
        law: &'static str,
    },
    /// A key the law needs is absent.
    #[error("missing; leg.law = \"{law}\" needs it: expected {expected}")]
    MissingForLaw {
        /// What the key holds.
        expected: &'static str,
        /// The scenario's law.
        law: &'static str,
    },
    /// A key that the scenario's model does not take, or a model's rule.
    #[error("{message}")]
    Model {
        /// Why.
        message: String,
    },
    /// A law's parameter that does not make a leg.
    #[error("{message}")]
    Law {
        /// Why, in the law's words.
        message: String,
    },
    /// A closed-form stance asked for with a leg that is not the linear spring.
    #[error("leg.law = \"{law}\" needs a stance that integrates the leg's force (simulation.dynamics = {integrating}); the closed forms ({dynamics} among them) are derived for the linear leg only")]
    LawNeedsIntegration {
        /// The scenario's law.
        law: &'static str,
        /// The dynamics asked for.
        dynamics: &'static str,
        /// The dynamics that integrate, quoted.
        integrating: String,
    },
    /// No `name` key, and a file stem that is not one plain path component.
    #[error("missing; the file name's stem {:?} is not usable as a folder name (no '/', '\\', '.' or '..'): give a `name` key", cut_text(stem))]
    StemNotAFolderName {
        /// The file stem.
        stem: String,
    },
    /// Values each in range whose products are not representable (infinite, zero) or too large
    /// for the integration.
    #[error("{}", not_representable(what, *value, *max))]
    NotRepresentable {
        /// What was computed from the values.
        what: &'static str,
        /// Its value.
        value: f64,
        /// Its largest admissible value.
        max: f64,
    },
    /// The stability grid as a whole.
    #[error(transparent)]
    Grid(GridError),
    /// Anything else toml reports, in its words.
    #[error("{message}")]
    Toml {
        /// toml's message.
        message: String,
    },
}

/// `` `a` ``, `` `a` or `b` `` or `` one of `a`, `b`, `c` `` (serde's wording for its field
/// lists).
fn one_of(names: &[&str]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
    match quoted.len() {
        0 => "nothing".to_string(),
        1 => quoted[0].clone(),
        2 => format!("{} or {}", quoted[0], quoted[1]),
        _ => format!("one of {}", quoted.join(", ")),
    }
}

fn not_representable(what: &str, value: f64, max: f64) -> String {
    let v = crate::export::fmt_num(value);
    if value.is_finite() && value > max {
        format!(
            "{what} is {v}, above {}: the values are too extreme to simulate",
            crate::export::fmt_num(max)
        )
    } else {
        format!(
            "{what} is {v}, not a finite positive number: the values are too extreme to simulate"
        )
    }
}

fn value_message(expected: &str, error: &ValueError) -> String {
    match (error, error.got()) {
        (ValueError::Range(e), _) => format!("{e} ({expected})"),
        (_, Some(got)) => format!("expected {expected}, got {got}"),
        (e, None) => e.to_string(),
    }
}
