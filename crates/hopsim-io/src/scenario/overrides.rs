//! Dotted-key overrides of a scenario file: `--set KEY=VALUE` on the command line and the
//! per-cell values of a sweep's axes, applied to the file's keys and validated exactly as if
//! the file had held them.
//!
//! # Rules
//!
//! - `KEY` is a dotted key of the key table ([`super::KEYS`]) that holds a value (not a
//!   table); any other key is rejected with the key table's "unknown key" message.
//! - `VALUE` is read as a TOML value (`25`, `1e-9`, `true`, `"text"`, `"5:50:46"`); text
//!   that is not one (`geyer`, `symmetric`, `5:50:46`) is taken as a string.
//! - Overrides are applied in order, after the file. Setting a key **replaces its
//!   alternatives**: the keys of which a scenario may give only one (the stiffness keys
//!   `leg.k_kn_per_m`, `leg.K`, `leg.stiffness`; the angle keys `leg.alpha_rad`,
//!   `leg.alpha_deg`, `leg.alpha0_deg`; the start groups of `[start]`; the axes of
//!   `[stability]`, see [`ALTERNATIVES`]) are removed when another one of them is set, so
//!   that `--set leg.K=12` on a file with `leg.k_kn_per_m` gives `K = 12` rather than a
//!   "both given" error. Setting one key of a start group removes the other groups' keys and
//!   keeps its partner, so a new group needs both of its keys. A later override of the same
//!   key (or of an alternative) wins.
//! - The result is validated like a file (ranges, "exactly one of", the apex above the
//!   touchdown height, ...). An error caused by an override names it
//!   ([`ScenarioError::Override`]: `run.toml: leg.K: expected ..., got -1 (from --set
//!   leg.K=-1)`); one caused by the file alone keeps the file's line and column.
//!
//! ```
//! use hopsim_io::scenario::{Override, Overlay, Stiffness};
//! use std::path::Path;
//!
//! let text = "[body]\nmass_kg = 80\nleg_length_m = 1\n\
//!             [leg]\nk_kn_per_m = 20\nalpha0_deg = 68\n\
//!             [start]\napex_height_m = 1\napex_speed_m_s = 5\n";
//! let sets = [Override::parse_set("leg.K=12").unwrap()];
//! let s = Overlay::new(text, Path::new("run.toml"), &sets).unwrap().scenario().unwrap();
//! assert_eq!(s.stiffness, Stiffness::Dimensionless(12.0));
//!
//! let bad = [Override::parse_set("leg.K=-1").unwrap()];
//! let e = Overlay::new(text, Path::new("run.toml"), &bad).unwrap_err();
//! assert_eq!(
//!     e.to_string(),
//!     "run.toml: leg.K: expected a positive finite dimensionless stiffness K = k l0/(m g), \
//!      got -1 (from --set leg.K=-1)"
//! );
//! ```

use super::error::{Problem, ScenarioError};
use super::file::ScenarioFile;
use super::keys;
use super::load::{self, Locator};
use super::values::capture;
use super::Scenario;
use std::path::{Path, PathBuf};
use toml::{Table, Value};

/// The keys that exclude each other: in each entry, the groups of keys of which a scenario
/// gives at most one (a group's keys go together, as the two keys of a start group). Setting
/// a key removes the keys of the other groups of its entry.
pub static ALTERNATIVES: &[&[&[&str]]] = &[
    &[&["leg.k_kn_per_m"], &["leg.K"], &["leg.stiffness"]],
    &[&["leg.alpha_rad"], &["leg.alpha_deg"], &["leg.alpha0_deg"]],
    &[
        &["start.apex_height_m", "start.apex_speed_m_s"],
        &["start.touchdown_vx_m_s", "start.touchdown_vy_m_s"],
        &["start.touchdown_vx_froude", "start.touchdown_vy_froude"],
    ],
    &[&["stability.k_kn_per_m"], &["stability.K"]],
    &[&["stability.alpha0_deg"], &["stability.alpha_rad"]],
];

/// The keys that `key` replaces when it is set (its alternatives, see [`ALTERNATIVES`]).
pub fn replaced_by(key: &str) -> Vec<&'static str> {
    for entry in ALTERNATIVES {
        if let Some(own) = entry.iter().position(|g| g.contains(&key)) {
            return entry
                .iter()
                .enumerate()
                .filter(|(i, _)| *i != own)
                .flat_map(|(_, g)| g.iter().copied())
                .collect();
        }
    }
    Vec::new()
}

/// Whether two keys are alternatives of each other (setting both makes the first one void).
pub fn are_alternatives(a: &str, b: &str) -> bool {
    replaced_by(a).contains(&b)
}

/// A `--set` argument that is not `KEY=VALUE`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("--set: expected KEY=VALUE with a dotted scenario key, e.g. leg.k_kn_per_m=25, got {0:?}")]
pub struct SetSyntaxError(pub String);

/// One dotted key set to a value, with where the value came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// Dotted key, e.g. `leg.k_kn_per_m`.
    pub key: String,
    /// The value.
    pub value: Value,
    /// Where it came from, as error messages name it: `--set leg.K=25`, or
    /// `--axis leg.K=5:50:46 (value 5)`.
    pub origin: String,
}

impl Override {
    /// A key set to `value`, from `origin`.
    pub fn new(key: impl Into<String>, value: Value, origin: impl Into<String>) -> Override {
        Override {
            key: key.into(),
            value,
            origin: origin.into(),
        }
    }

    /// Parses `KEY=VALUE` (the text of a `--set`): `VALUE` as a TOML value, else as a string.
    pub fn parse_set(text: &str) -> Result<Override, SetSyntaxError> {
        let (key, value) = text
            .split_once('=')
            .map(|(k, v)| (k.trim(), v.trim()))
            .filter(|(k, _)| !k.is_empty() && !k.contains(char::is_whitespace))
            .ok_or_else(|| SetSyntaxError(crate::export::cut_text(text).into_owned()))?;
        Ok(Override::new(
            key,
            parse_value(value),
            format!("--set {}", crate::export::cut_text(text)),
        ))
    }

    /// `KEY=VALUE` with the value as TOML writes it (the canonical form of the override).
    pub fn canonical(&self) -> String {
        format!("{}={}", self.key, self.value)
    }
}

/// `text` as a TOML value (`25`, `true`, `"x"`, `[1, 2]`), or as a string when it is not one.
pub fn parse_value(text: &str) -> Value {
    match format!("v = {text}\n").parse::<Table>() {
        Ok(t) if t.len() == 1 => match t.into_iter().next() {
            Some((k, v)) if k == "v" => v,
            _ => Value::String(text.to_string()),
        },
        _ => Value::String(text.to_string()),
    }
}

/// A scenario file with overrides applied: the file's keys as a TOML table with the
/// `--set` overrides in, from which scenarios are made, with more overrides (a sweep's cells)
/// or none.
#[derive(Debug, Clone)]
pub struct Overlay {
    file: PathBuf,
    text: String,
    table: Table,
    sets: Vec<Override>,
}

impl Overlay {
    /// Reads `text` (the file `file`), checks its keys, checks each override alone (its key
    /// and value) and applies them in order. The scenario is validated as a whole by
    /// [`Overlay::scenario`] and [`Overlay::with`].
    pub fn new(text: &str, file: &Path, sets: &[Override]) -> Result<Overlay, ScenarioError> {
        // The file's syntax and its keys, with their lines and columns.
        let doc = load::parse_doc(text, file)?;
        check_file_keys(&doc, text, file)?;
        let table: Table = text
            .parse()
            .map_err(|e: toml::de::Error| ScenarioError::Syntax {
                file: file.to_path_buf(),
                message: e.to_string().trim_end().to_string(),
            })?;
        let mut overlay = Overlay {
            file: file.to_path_buf(),
            text: text.to_string(),
            table,
            sets: Vec::new(),
        };
        for o in sets {
            overlay.check(o)?;
            apply(&mut overlay.table, o);
            overlay.sets.push(o.clone());
        }
        Ok(overlay)
    }

    /// Reads the file `path` and applies `sets` (see [`Overlay::new`]).
    pub fn from_file(path: &Path, sets: &[Override]) -> Result<Overlay, ScenarioError> {
        let text = crate::export::read_input(path).map_err(|source| ScenarioError::Read {
            file: path.to_path_buf(),
            source,
        })?;
        Overlay::new(&text, path, sets)
    }

    /// The scenario file.
    pub fn file(&self) -> &Path {
        &self.file
    }

    /// The `--set` overrides applied, in order.
    pub fn sets(&self) -> &[Override] {
        &self.sets
    }

    /// The file's keys with the overrides applied.
    pub fn table(&self) -> &Table {
        &self.table
    }

    /// Checks one override on its own: its key is a key of the key table that holds a value,
    /// and its value is admissible for the key (the rules about several keys are checked
    /// with the whole scenario).
    pub fn check(&self, o: &Override) -> Result<(), ScenarioError> {
        let err = |key: &str, problem| ScenarioError::Override {
            file: self.file.clone(),
            key: key.to_string(),
            problem: Box::new(problem),
            origin: o.origin.clone(),
        };
        check_key(&o.key).map_err(|(key, problem)| err(&key, problem))?;
        // The value alone in an otherwise empty file: its type's checks, with the key's
        // "expected ..." message.
        let mut t = Table::new();
        apply(&mut t, o);
        let text = toml::to_string(&t).map_err(|e| {
            err(
                &o.key,
                Problem::Toml {
                    message: e.to_string(),
                },
            )
        })?;
        let doc = load::parse_doc(&text, &self.file)?;
        match load::file_of(&doc, &text, &self.file) {
            Ok(_) => Ok(()),
            Err(ScenarioError::Invalid { key, problem, .. }) => Err(ScenarioError::Override {
                file: self.file.clone(),
                key,
                problem,
                origin: o.origin.clone(),
            }),
            Err(e) => Err(e),
        }
    }

    /// The scenario of the file with the `--set` overrides.
    pub fn scenario(&self) -> Result<Scenario, ScenarioError> {
        self.with(&[])
    }

    /// The scenario with `more` overrides applied after the `--set` ones. Each of `more`
    /// must have passed [`Overlay::check`] (a sweep checks each axis value once, not once per
    /// cell); then the scenario is validated as a whole.
    pub fn with(&self, more: &[Override]) -> Result<Scenario, ScenarioError> {
        // The merged table, built again on the (rare) paths that report an error, so that
        // the valid cells of a sweep pay for one copy of the table and one parse.
        let merged = || {
            let mut table = self.table.clone();
            for o in more {
                apply(&mut table, o);
            }
            table
        };
        let all: Vec<&Override> = self.sets.iter().chain(more).collect();
        let parse = || capture(|| Value::Table(merged()).try_into::<ScenarioFile>()).0;
        let parsed = match parse() {
            Ok(p) => p,
            // A value of the file itself (overridden values were checked): the file's error,
            // with its line and column.
            Err(_) => return Err(self.attribute(self.file_error(&merged()), &all)),
        };
        super::validate::scenario(parsed, &self.file, &Locator::none()).map_err(|e| {
            // Again with the file's positions, for the message.
            let e = match (load::parse_doc(&self.text, &self.file), parse()) {
                (Ok(doc), Ok(parsed)) => {
                    super::validate::scenario(parsed, &self.file, &Locator::of(&doc, &self.text))
                        .err()
                        .unwrap_or(e)
                }
                _ => e,
            };
            self.attribute(e, &all)
        })
    }

    /// The error of the merged table, read as a file (for a value the file has wrong).
    fn file_error(&self, table: &Table) -> ScenarioError {
        let text = match toml::to_string(table) {
            Ok(t) => t,
            Err(e) => {
                return ScenarioError::Syntax {
                    file: self.file.clone(),
                    message: e.to_string(),
                }
            }
        };
        let e = match load::parse_doc(&text, &self.file) {
            Ok(doc) => match load::file_of(&doc, &text, &self.file) {
                Ok(_) => ScenarioError::Syntax {
                    file: self.file.clone(),
                    message: "the overridden file cannot be read".to_string(),
                },
                Err(e) => e,
            },
            Err(e) => e,
        };
        // The file's position of the key, if the file has it.
        match e {
            ScenarioError::Invalid {
                file, key, problem, ..
            } => {
                let at = load::parse_doc(&self.text, &self.file)
                    .ok()
                    .and_then(|doc| Locator::of(&doc, &self.text).at(&key));
                ScenarioError::Invalid {
                    file,
                    key,
                    problem,
                    at,
                }
            }
            e => e,
        }
    }

    /// `e` as an error of the last override it concerns, if it concerns one.
    fn attribute(&self, e: ScenarioError, overrides: &[&Override]) -> ScenarioError {
        let ScenarioError::Invalid {
            file, key, problem, ..
        } = &e
        else {
            return e;
        };
        let related = related_keys(key, problem);
        match overrides.iter().rev().find(|o| related.contains(&o.key)) {
            Some(o) => ScenarioError::Override {
                file: file.clone(),
                key: key.clone(),
                problem: problem.clone(),
                origin: o.origin.clone(),
            },
            None => e,
        }
    }
}

/// The keys whose values an error about `key` depends on.
fn related_keys(key: &str, problem: &Problem) -> Vec<String> {
    let mut keys = vec![key.to_string()];
    let prefixed = |table: &str| -> Vec<String> {
        keys::KEYS
            .iter()
            .filter(|k| k.parent() == table)
            .map(|k| k.name.to_string())
            .collect()
    };
    match problem {
        Problem::SeveralOf { given, .. } | Problem::SeveralStartGroups { given } => {
            keys.extend(given.iter().map(|k| k.to_string()));
        }
        Problem::MissingPartner { given, .. } => keys.push(given.to_string()),
        Problem::ApexNotAboveTouchdown { .. } => {
            keys.extend(prefixed("leg"));
            keys.push("body.leg_length_m".to_string());
        }
        Problem::NoneOf { .. } | Problem::NoStartGroup | Problem::Grid(_) => {
            keys.extend(prefixed(key));
        }
        _ => {}
    }
    keys
}

/// Checks that `key` is a key of the key table that holds a value; the error names the
/// first unknown part of it (or the table) and what was expected.
fn check_key(key: &str) -> Result<(), (String, Problem)> {
    let mut prefix = String::new();
    for part in key.split('.') {
        let name = if prefix.is_empty() {
            part.to_string()
        } else {
            format!("{prefix}.{part}")
        };
        match keys::key(&name) {
            None => {
                return Err((
                    name,
                    Problem::UnknownKey {
                        known: keys::children(&prefix).map(|k| k.leaf()).collect(),
                    },
                ))
            }
            Some(k) if k.is_table() && name != key => prefix = name,
            Some(k) if k.is_table() => {
                let leaves: Vec<&str> = keys::children(k.name).map(|k| k.leaf()).collect();
                return Err((
                    name,
                    Problem::Toml {
                        message: format!(
                            "a table cannot be set as a whole; set one of its keys ({})",
                            leaves.join(", ")
                        ),
                    },
                ));
            }
            Some(_) if name != key => {
                return Err((
                    name,
                    Problem::Toml {
                        message: format!("holds a value, not a table (got the key {key})"),
                    },
                ))
            }
            Some(_) => {}
        }
    }
    Ok(())
}

/// The file's keys checked against the key table, with their positions.
fn check_file_keys(
    doc: &toml::Spanned<toml::de::DeTable<'_>>,
    text: &str,
    file: &Path,
) -> Result<(), ScenarioError> {
    // `file_of` checks the keys first; a value error is left for the whole scenario (an
    // override may replace the value).
    match load::file_of(doc, text, file) {
        Err(e @ ScenarioError::Invalid { .. })
            if matches!(e.problem(), Some(Problem::UnknownKey { .. })) =>
        {
            Err(e)
        }
        _ => Ok(()),
    }
}

/// Sets `o.key` in `table` (creating its tables) and removes the keys it replaces.
fn apply(table: &mut Table, o: &Override) {
    for k in replaced_by(&o.key) {
        remove(table, k);
    }
    let mut parts: Vec<&str> = o.key.split('.').collect();
    let Some(leaf) = parts.pop() else { return };
    let mut t = table;
    for p in parts {
        let entry = t
            .entry(p.to_string())
            .or_insert_with(|| Value::Table(Table::new()));
        if !entry.is_table() {
            *entry = Value::Table(Table::new());
        }
        let Value::Table(inner) = entry else { return };
        t = inner;
    }
    t.insert(leaf.to_string(), o.value.clone());
}

/// Removes the dotted `key` from `table`, if it is there.
fn remove(table: &mut Table, key: &str) {
    let mut parts: Vec<&str> = key.split('.').collect();
    let Some(leaf) = parts.pop() else { return };
    let mut t = table;
    for p in parts {
        match t.get_mut(p) {
            Some(Value::Table(inner)) => t = inner,
            _ => return,
        }
    }
    t.remove(leaf);
}

/// FNV-1a, 64 bits: a small, stable, dependency-free hash of bytes (content hashes of
/// scenarios in shard manifests).
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

impl Overlay {
    /// The content hash of the scenario: FNV-1a (64 bits, 16 hex digits) of its canonical
    /// form, the validated scenario (file and `--set` overrides, without the file's path) as
    /// JSON, or, when the file with its overrides is not a valid scenario on its own (a sweep
    /// whose axes supply a key), its keys as JSON with sorted keys, followed by the overrides
    /// as `KEY=VALUE` lines. Stable across runs and machines; another file with the same
    /// content gives the same hash.
    pub fn content_hash(&self) -> String {
        let canonical = match self.scenario() {
            Ok(mut s) => {
                s.source = PathBuf::new();
                serde_json::to_string(&s).unwrap_or_default()
            }
            Err(_) => serde_json::to_value(&self.table)
                .map(|v| v.to_string())
                .unwrap_or_default(),
        };
        let mut text = format!("hopsim-scenario-v1\n{canonical}\n");
        for o in &self.sets {
            text.push_str(&o.canonical());
            text.push('\n');
        }
        format!("{:016x}", fnv1a64(text.as_bytes()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{StartState, Stiffness};

    const FILE: &str = "name = \"t\"\n[body]\nmass_kg = 80\nleg_length_m = 1\n\
                        [leg]\nk_kn_per_m = 20\nalpha0_deg = 68\n\
                        [start]\napex_height_m = 1\napex_speed_m_s = 5\n";

    fn set(texts: &[&str]) -> Vec<Override> {
        texts
            .iter()
            .map(|t| Override::parse_set(t).unwrap())
            .collect()
    }

    fn with(texts: &[&str]) -> Result<Scenario, ScenarioError> {
        Overlay::new(FILE, Path::new("run.toml"), &set(texts))?.scenario()
    }

    #[test]
    fn values_are_toml_or_strings() {
        assert_eq!(parse_value("25"), Value::Integer(25));
        assert_eq!(parse_value("2.5e1"), Value::Float(25.0));
        assert_eq!(parse_value("true"), Value::Boolean(true));
        assert_eq!(parse_value("\"a b\""), Value::String("a b".into()));
        assert_eq!(parse_value("geyer"), Value::String("geyer".into()));
        assert_eq!(parse_value("5:50:46"), Value::String("5:50:46".into()));
        // Not a second key smuggled in.
        assert_eq!(parse_value("1\nx = 2"), Value::String("1\nx = 2".into()));
        assert!(Override::parse_set("leg.K").is_err());
        assert!(Override::parse_set("=3").is_err());
        assert_eq!(Override::parse_set(" leg.K = 3 ").unwrap().key, "leg.K");
    }

    /// An override gives the scenario of the file edited to hold the value.
    #[test]
    fn overrides_equal_editing_the_file() {
        let edited = |from: &str, to: &str| {
            Scenario::from_str(&FILE.replace(from, to), Path::new("run.toml")).unwrap()
        };
        assert_eq!(
            with(&["leg.k_kn_per_m=25"]).unwrap(),
            edited("k_kn_per_m = 20", "k_kn_per_m = 25")
        );
        assert_eq!(
            with(&["leg.K=12.5", "start.apex_speed_m_s=6"]).unwrap(),
            edited("k_kn_per_m = 20", "K = 12.5").clone_with(|s| {
                s.start = StartState::Apex {
                    height_m: 1.0,
                    speed_m_s: 6.0,
                }
            })
        );
        assert_eq!(
            with(&["leg.alpha_rad=0.4"]).unwrap(),
            edited("alpha0_deg = 68", "alpha_rad = 0.4")
        );
        assert_eq!(
            with(&["simulation.dynamics=geyer", "simulation.steps=3"]).unwrap(),
            Scenario::from_str(
                &format!("{FILE}[simulation]\ndynamics = \"geyer\"\nsteps = 3\n"),
                Path::new("run.toml")
            )
            .unwrap()
        );
        let s = with(&["leg.stiffness=symmetric"]).unwrap();
        assert_eq!(s.stiffness, Stiffness::Symmetric);
        // A later override of an alternative wins.
        let s = with(&["leg.K=3", "leg.k_kn_per_m=30"]).unwrap();
        assert_eq!(s.stiffness, Stiffness::Physical { k_n_per_m: 30000.0 });
    }

    #[test]
    fn a_start_group_replaces_the_others() {
        let s = with(&["start.touchdown_vx_m_s=5", "start.touchdown_vy_m_s=1"]).unwrap();
        assert_eq!(
            s.start,
            StartState::Touchdown {
                vx_m_s: 5.0,
                vy_m_s: 1.0
            }
        );
        let e = with(&["start.touchdown_vx_m_s=5"]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "run.toml: start.touchdown_vy_m_s: missing; expected a positive finite downward \
             touchdown speed in m/s (the touchdown start needs both start.touchdown_vx_m_s and \
             start.touchdown_vy_m_s) (from --set start.touchdown_vx_m_s=5)"
        );
        assert_eq!(
            replaced_by("start.apex_speed_m_s"),
            [
                "start.touchdown_vx_m_s",
                "start.touchdown_vy_m_s",
                "start.touchdown_vx_froude",
                "start.touchdown_vy_froude"
            ]
        );
    }

    #[test]
    fn errors_name_the_override() {
        let msg = |texts: &[&str]| with(texts).unwrap_err().to_string();
        assert_eq!(
            msg(&["leg.KK=3"]),
            "run.toml: leg.KK: unknown key, expected one of `k_kn_per_m`, `K`, `stiffness`, \
             `alpha_rad`, `alpha_deg`, `alpha0_deg`, `policy`, `retraction_deg_s`, \
             `target_apex_height_m`, `law`, `knee_rest_deg`, `force_table`, `actuator_fraction`, \
             `damping_s`, `nominal`, `damping_n_s_per_m`, `thrust_m` (from --set leg.KK=3)"
        );
        assert!(
            msg(&["legs.K=3"]).starts_with("run.toml: legs: unknown key, expected one of `name`")
        );
        assert_eq!(
            msg(&["body.mass_kg=abc"]),
            "run.toml: body.mass_kg: expected a positive finite number of kilograms, got \"abc\" \
             (from --set body.mass_kg=abc)"
        );
        assert_eq!(
            msg(&["leg.alpha0_deg=95"]),
            "run.toml: leg.alpha0_deg: expected an angle of attack from the horizontal in \
             degrees, in (0, 90), got 95 (from --set leg.alpha0_deg=95)"
        );
        // A rule about several keys that fails because of an override.
        let m = msg(&["start.apex_height_m=0.95", "leg.alpha0_deg=80"]);
        assert!(
            m.starts_with("run.toml: start.apex_height_m: expected an apex height in metres above")
                && m.ends_with("(from --set leg.alpha0_deg=80)"),
            "{m}"
        );
        assert!(Override::parse_set("leg")
            .unwrap_err()
            .to_string()
            .contains("expected KEY=VALUE"));
        assert!(msg(&["leg=3"]).contains("a table cannot be set as a whole"));
        assert!(msg(&["leg.K.x=3"]).contains("holds a value, not a table"));
    }

    /// Errors of the file alone keep the file's line and column.
    #[test]
    fn file_errors_keep_their_position() {
        let text = FILE.replace("mass_kg = 80", "mass_kg = -8");
        let o = Overlay::new(&text, Path::new("run.toml"), &set(&["leg.K=3"])).unwrap();
        assert_eq!(
            o.scenario().unwrap_err().to_string(),
            Scenario::from_str(&text, Path::new("run.toml"))
                .unwrap_err()
                .to_string()
        );
        // ... and an override can repair the file.
        let fixed = Overlay::new(&text, Path::new("run.toml"), &set(&["body.mass_kg=80"]));
        assert_eq!(fixed.unwrap().scenario().unwrap(), with(&[]).unwrap());
        let unknown = FILE.replace("[body]", "zz = 1\n[body]");
        let e = Overlay::new(&unknown, Path::new("run.toml"), &[]).unwrap_err();
        assert_eq!(
            e.to_string(),
            Scenario::from_str(&unknown, Path::new("run.toml"))
                .unwrap_err()
                .to_string()
        );
    }

    /// Each entry of the alternatives is a rule of the validation: two of its groups at once
    /// is a "several of" error.
    #[test]
    fn alternatives_are_the_exclusive_keys() {
        let values = |k: &str| match k {
            "start.apex_height_m" => "1.5",
            "stability.alpha_rad" => "\"0.1:0.2:2\"",
            k if k.starts_with("stability.") => "\"1:2:2\"",
            "leg.stiffness" => "\"symmetric\"",
            _ => "0.5",
        };
        for entry in ALTERNATIVES {
            let (a, b) = (entry[0], entry[1]);
            // The file without the entry's keys.
            let mut text: String =
                FILE.lines()
                    .filter(|l| {
                        entry[0][0].starts_with("stability.")
                            || !entry.iter().flat_map(|g| g.iter()).any(|k| {
                                l.starts_with(&format!("{} =", k.rsplit('.').next().unwrap()))
                            })
                    })
                    .map(|l| format!("{l}\n"))
                    .collect();
            if a[0].starts_with("stability.") {
                text.push_str("[stability]\n");
            }
            let table = a[0].split('.').next().unwrap();
            let mut lines = String::new();
            for k in a.iter().chain(b.iter()) {
                let leaf = k.rsplit('.').next().unwrap();
                lines.push_str(&format!("{leaf} = {}\n", values(k)));
            }
            // The other axis of the grid.
            match a[0] {
                "stability.k_kn_per_m" => lines.push_str("alpha_rad = \"0.1:0.2:2\"\n"),
                "stability.alpha0_deg" => lines.push_str("K = \"1:2:2\"\n"),
                _ => {}
            }
            let text = if table == "stability" {
                format!("{text}{lines}")
            } else {
                text.replacen(&format!("[{table}]\n"), &format!("[{table}]\n{lines}"), 1)
            };
            let e = Scenario::from_str(&text, Path::new("x.toml")).unwrap_err();
            assert!(
                matches!(
                    e.problem(),
                    Some(Problem::SeveralOf { .. } | Problem::SeveralStartGroups { .. })
                ),
                "{entry:?}: {e}"
            );
        }
    }

    #[test]
    fn hashes_are_stable_and_tell_content_apart() {
        assert_eq!(fnv1a64(b""), 0xcbf29ce484222325);
        assert_eq!(fnv1a64(b"a"), 0xaf63dc4c8601ec8c);
        let h = |text: &str, sets: &[&str], file: &str| {
            Overlay::new(text, Path::new(file), &set(sets))
                .unwrap()
                .content_hash()
        };
        let base = h(FILE, &[], "a.toml");
        assert_eq!(base.len(), 16);
        assert_eq!(base, h(FILE, &[], "other/dir/a.toml"));
        assert_eq!(base, h(&FILE.replace("80", "80.0"), &[], "a.toml"));
        assert_ne!(base, h(FILE, &["leg.k_kn_per_m=21"], "a.toml"));
        assert_ne!(base, h(&FILE.replace("= 5\n", "= 6\n"), &[], "a.toml"));
    }

    trait CloneWith: Sized + Clone {
        fn clone_with(&self, f: impl FnOnce(&mut Self)) -> Self {
            let mut c = self.clone();
            f(&mut c);
            c
        }
    }
    impl CloneWith for Scenario {}
}
