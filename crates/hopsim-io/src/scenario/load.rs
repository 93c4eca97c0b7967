//! From scenario text to a [`ScenarioFile`]: TOML syntax, unknown keys (checked against
//! [`KEYS`]), then deserialisation, during which the checked value types reject values out of
//! range. Every error names the dotted key and the line and column toml gives for it.

use super::error::{Location, Problem, ScenarioError};
use super::file::ScenarioFile;
use super::keys;
use super::values::{capture, ValueError};
use serde::Deserialize;
use std::path::Path;
use toml::de::{DeTable, DeValue};

/// Finds the line and column of a dotted key in a parsed file.
pub(super) struct Locator<'a, 'i> {
    doc: Option<(&'a DeTable<'i>, &'a str)>,
}

impl<'a, 'i> Locator<'a, 'i> {
    /// A locator that knows no positions (for a file built in code).
    pub(super) fn none() -> Self {
        Locator { doc: None }
    }

    /// A locator of the keys of `doc`, parsed from `text`.
    pub(super) fn of(doc: &'a toml::Spanned<DeTable<'i>>, text: &'a str) -> Self {
        Locator {
            doc: Some((doc.get_ref(), text)),
        }
    }

    /// Where the value of the dotted `key` starts (a table's header for a table), if the file
    /// has it.
    pub(super) fn at(&self, key: &str) -> Option<Location> {
        let (root, text) = self.doc?;
        let mut table = root;
        let mut parts = key.split('.').peekable();
        while let Some(part) = parts.next() {
            let (_, v) = table.iter().find(|(k, _)| k.get_ref().as_ref() == part)?;
            if parts.peek().is_none() {
                return Some(Location::of_offset(text, v.span().start));
            }
            let DeValue::Table(t) = v.get_ref() else {
                return None;
            };
            table = t;
        }
        None
    }

    /// The latest in the file of `keys` that it has.
    pub(super) fn last_of(&self, keys: &[&str]) -> Option<Location> {
        keys.iter().filter_map(|k| self.at(k)).max()
    }
}

/// Parses `text` (read from `file`) and turns it into a [`super::Scenario`].
pub(super) fn scenario(text: &str, file: &Path) -> Result<super::Scenario, ScenarioError> {
    let doc = parse_doc(text, file)?;
    let parsed = file_of(&doc, text, file)?;
    super::validate::scenario(parsed, file, &Locator::of(&doc, text))
}

/// The TOML document of `text`, or its syntax error.
pub(super) fn parse_doc<'i>(
    text: &'i str,
    file: &Path,
) -> Result<toml::Spanned<DeTable<'i>>, ScenarioError> {
    DeTable::parse(text).map_err(|e| ScenarioError::Syntax {
        file: file.to_path_buf(),
        message: hopsim_core::text::cut_lines(e.to_string().trim_end(), MAX_MESSAGE_LINE),
    })
}

/// The [`ScenarioFile`] of a parsed document: unknown keys rejected, each value checked by
/// its type; the rules that tie keys together are not applied.
pub(super) fn file_of(
    doc: &toml::Spanned<DeTable<'_>>,
    text: &str,
    file: &Path,
) -> Result<ScenarioFile, ScenarioError> {
    check_keys(doc.get_ref(), "", text, file)?;
    let (parsed, rejected) =
        capture(|| ScenarioFile::deserialize(toml::de::Deserializer::from(doc.clone())));
    parsed.map_err(|e| deserialize_error(&e, rejected, doc.get_ref(), text, file))
}

use hopsim_core::text::MAX_MESSAGE_LINE;

/// Rejects the first key (depth first, in toml's order) that is not in [`KEYS`].
fn check_keys(table: &DeTable, prefix: &str, text: &str, file: &Path) -> Result<(), ScenarioError> {
    for (k, v) in table.iter() {
        let name = if prefix.is_empty() {
            k.get_ref().to_string()
        } else {
            format!("{prefix}.{}", k.get_ref())
        };
        match keys::key(&name) {
            None => {
                return Err(ScenarioError::Invalid {
                    file: file.to_path_buf(),
                    key: name,
                    problem: Box::new(Problem::UnknownKey {
                        known: keys::children(prefix).map(|k| k.leaf()).collect(),
                    }),
                    at: Some(Location::of_offset(text, k.span().start)),
                })
            }
            Some(entry) if entry.is_table() => {
                if let DeValue::Table(t) = v.get_ref() {
                    check_keys(t, &name, text, file)?;
                }
            }
            Some(_) => {}
        }
    }
    Ok(())
}

/// The dotted key whose name or value span is the smallest one containing `span`.
fn key_at(table: &DeTable, span: &std::ops::Range<usize>) -> Option<String> {
    fn walk(
        table: &DeTable,
        span: &std::ops::Range<usize>,
        prefix: &str,
        best: &mut Option<(usize, String)>,
    ) {
        for (k, v) in table.iter() {
            let path = if prefix.is_empty() {
                k.get_ref().to_string()
            } else {
                format!("{prefix}.{}", k.get_ref())
            };
            for s in [k.span(), v.span()] {
                if s.start <= span.start && span.end <= s.end {
                    let width = s.end - s.start;
                    if best.as_ref().is_none_or(|(w, _)| width < *w) {
                        *best = Some((width, path.clone()));
                    }
                }
            }
            if let DeValue::Table(t) = v.get_ref() {
                walk(t, span, &path, best);
            }
        }
    }
    let mut best = None;
    walk(table, span, "", &mut best);
    best.map(|(_, p)| p)
}

/// The error for a failed deserialisation: a value a checked type rejected (`rejected`, when
/// it is the error toml reports), or a value of the wrong type.
fn deserialize_error(
    e: &toml::de::Error,
    rejected: Option<ValueError>,
    doc: &DeTable,
    text: &str,
    file: &Path,
) -> ScenarioError {
    let invalid = |key: String, problem, at| ScenarioError::Invalid {
        file: file.to_path_buf(),
        key,
        problem: Box::new(problem),
        at,
    };
    let message = e.message().to_string();
    let Some(span) = e.span() else {
        return invalid("(document)".into(), Problem::Toml { message }, None);
    };
    let at = Some(Location::of_offset(text, span.start));
    let Some(key) = key_at(doc, &span) else {
        return invalid("(document)".into(), Problem::Toml { message }, at);
    };
    let expected = keys::expected(&key);
    let problem = match rejected.filter(|v| v.to_string() == message) {
        Some(error) => Problem::Value { expected, error },
        None if keys::key(&key).is_some() => {
            let found = text.get(span.clone()).unwrap_or("").trim();
            let found = if found.chars().count() > 60 {
                format!("{}...", found.chars().take(60).collect::<String>())
            } else {
                found.to_string()
            };
            Problem::WrongType { expected, found }
        }
        None => Problem::Toml { message },
    };
    invalid(key, problem, at)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unknown-key message of each table names its keys as serde's own message for the
    /// table's struct does: `KEYS` and the structs agree, in order.
    #[test]
    fn unknown_key_lists_match_the_structs() {
        use super::super::file::*;
        fn serde_message<T: for<'de> Deserialize<'de> + std::fmt::Debug>(text: &str) -> String {
            toml::from_str::<T>(text).unwrap_err().message().to_string()
        }
        let cases = [
            ("", serde_message::<ScenarioFile>("zzz = 1")),
            ("body", serde_message::<BodyTable>("zzz = 1")),
            ("leg", serde_message::<LegTable>("zzz = 1")),
            ("leg.nominal", serde_message::<NominalTable>("zzz = 1")),
            ("start", serde_message::<StartTable>("zzz = 1")),
            ("simulation", serde_message::<SimulationTable>("zzz = 1")),
            ("output", serde_message::<OutputTable>("zzz = 1")),
            ("stability", serde_message::<StabilityTable>("zzz = 1")),
            ("viability", serde_message::<ViabilityTable>("zzz = 1")),
            ("terrain", serde_message::<TerrainTable>("zzz = 1")),
            (
                "terrain.random",
                serde_message::<RandomTerrainTable>("zzz = 1"),
            ),
        ];
        for (table, serde) in cases {
            let ours = Problem::UnknownKey {
                known: keys::children(table).map(|k| k.leaf()).collect(),
            }
            .to_string();
            let serde_rest = serde.strip_prefix("unknown field `zzz`, ").unwrap();
            assert_eq!(
                ours.strip_prefix("unknown key, ").unwrap(),
                serde_rest,
                "[{table}]"
            );
        }
        // Every table of KEYS is one of those above.
        let tables: Vec<&str> = keys::KEYS
            .iter()
            .filter(|k| k.is_table())
            .map(|k| k.name)
            .collect();
        assert_eq!(
            tables,
            [
                "body",
                "leg",
                "leg.nominal",
                "start",
                "simulation",
                "output",
                "stability",
                "viability",
                "terrain",
                "terrain.random"
            ]
        );
    }

    #[test]
    fn locator_finds_values_and_headers() {
        let text = "name = \"x\"\n\n[body]\nmass_kg = 1\n[leg]\n  K = 2\n";
        let doc = DeTable::parse(text).unwrap();
        let loc = Locator {
            doc: Some((doc.get_ref(), text)),
        };
        let at = |k| loc.at(k).map(|l| (l.line, l.column));
        assert_eq!(at("name"), Some((1, 8)));
        assert_eq!(at("body"), Some((3, 1)));
        assert_eq!(at("body.mass_kg"), Some((4, 11)));
        assert_eq!(at("leg.K"), Some((6, 7)));
        assert_eq!(at("leg.alpha_rad"), None);
        assert_eq!(at("start"), None);
        assert_eq!(at("name.x"), None);
        assert_eq!(
            loc.last_of(&["leg.K", "body.mass_kg", "leg.x"])
                .map(|l| l.line),
            Some(6)
        );
        assert_eq!(Locator::none().at("name"), None);
    }

    #[test]
    fn locations_count_characters() {
        let text = "a = \"é\"\nb = 1\n";
        assert_eq!(
            Location::of_offset(text, text.find('b').unwrap()),
            Location { line: 2, column: 1 }
        );
        let after = text.find('"').unwrap() + 3;
        assert_eq!(
            Location::of_offset(text, after),
            Location { line: 1, column: 7 }
        );
        assert_eq!(
            Location::of_offset(text, 1000),
            Location { line: 3, column: 1 }
        );
    }
}
