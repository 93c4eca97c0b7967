//! The README documents the scenario keys that the code knows, no more and no fewer: its key
//! table is exactly the rendering of `hopsim::scenario::KEYS`, its TOML example uses only known
//! keys with admissible values, and every dotted key it mentions anywhere is in the table.

mod common;
use hopsim::scenario::{keys, ScenarioFile, KEYS};
use std::collections::BTreeSet;

const BEGIN: &str = "<!-- scenario keys: begin -->\n";
const END: &str = "<!-- scenario keys: end -->";

fn readme() -> String {
    std::fs::read_to_string(common::repo("README.md")).expect("README.md")
}

/// The "## Scenario format" section of the README.
fn scenario_section(readme: &str) -> &str {
    let start = readme
        .find("\n## Scenario format\n")
        .expect("a '## Scenario format' section");
    let rest = &readme[start + 1..];
    let end = rest[3..].find("\n## ").map_or(rest.len(), |i| i + 4);
    &rest[..end]
}

#[test]
fn key_table_is_the_rendering_of_keys() {
    let readme = readme();
    let section = scenario_section(&readme);
    let begin = section
        .find(BEGIN)
        .expect("the begin marker in the section")
        + BEGIN.len();
    let end = section[begin..].find(END).expect("the end marker") + begin;
    let documented = &section[begin..end];
    let expected = keys::markdown_table();
    assert!(
        documented == expected,
        "README.md's key table differs from hopsim::scenario::KEYS; put this between the \
         markers:\n\n{expected}"
    );
    // Both directions, said key by key (implied by the equality, and clearer when it fails).
    let rows: BTreeSet<&str> = documented
        .lines()
        .skip(2)
        .filter_map(|l| l.split('`').nth(1))
        .map(|k| k.trim_start_matches('[').trim_end_matches(']'))
        .collect();
    let table: BTreeSet<&str> = KEYS.iter().map(|k| k.name).collect();
    assert_eq!(rows, table);
}

#[test]
fn toml_example_uses_known_keys_and_admissible_values() {
    let readme = readme();
    let section = scenario_section(&readme);
    let start = section.find("```toml\n").expect("a TOML example") + "```toml\n".len();
    let end = section[start..].find("```").unwrap() + start;
    let example = &section[start..end];

    // Every value passes its key's check (the example gives each alternative at once, so the
    // rules across keys are not applied).
    let file: ScenarioFile = toml::from_str(example).unwrap_or_else(|e| panic!("{e}"));
    assert!(file.body.is_some() && file.stability.is_some());

    // And it shows every key of the table.
    fn walk(t: &toml::Table, prefix: &str, out: &mut BTreeSet<String>) {
        for (k, v) in t {
            let name = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            if let toml::Value::Table(inner) = v {
                walk(inner, &name, out);
            }
            out.insert(name);
        }
    }
    let mut shown = BTreeSet::new();
    walk(&toml::from_str(example).unwrap(), "", &mut shown);
    let all: BTreeSet<String> = KEYS.iter().map(|k| k.name.to_string()).collect();
    let missing: Vec<&String> = all.difference(&shown).collect();
    // One of each pair of stability axes is enough.
    assert_eq!(missing, ["stability.K", "stability.alpha_rad"]);
    let unknown: Vec<&String> = shown.difference(&all).collect();
    assert!(unknown.is_empty(), "{unknown:?}");
}

#[test]
fn every_dotted_key_the_readme_mentions_is_known() {
    let readme = readme();
    let tables: Vec<&str> = KEYS
        .iter()
        .filter(|k| k.is_table())
        .map(|k| k.name)
        .collect();
    // Inline code spans, outside fenced blocks.
    let prose: String = readme
        .split("```")
        .step_by(2)
        .collect::<Vec<_>>()
        .join("\n");
    let mut mentioned = 0;
    for code in prose.split('`').skip(1).step_by(2) {
        let Some((table, leaf)) = code.split_once('.') else {
            continue;
        };
        let is_key = tables.contains(&table)
            && !leaf.is_empty()
            && leaf.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        if is_key {
            assert!(
                keys::key(code).is_some(),
                "README.md mentions `{code}`, which is not a scenario key"
            );
            mentioned += 1;
        }
    }
    // The prose outside the table mentions keys too (output.sample_rate_hz, stability.steps...).
    assert!(mentioned > KEYS.len() - tables.len(), "{mentioned}");
}
