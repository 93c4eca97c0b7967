//! `hopsim paper` end to end: the files it writes, what it prints, a user's athletes file,
//! and bad athletes files (exit status 2, a message naming the file and the key).

mod common;
use common::{hopsim, repo, write_scenario};
use predicates::prelude::*;
use std::path::Path;

const FIGURES: [&str; 6] = [
    "figure2",
    "figure3",
    "figure4",
    "figure5",
    "figure6",
    "figure_asymptotic",
];

/// Runs `hopsim paper --out DIR` (from the crate root, so that the default athletes file is
/// found) with the extra arguments and returns its standard output.
fn paper(out: &Path, extra: &[&str]) -> String {
    let o = hopsim()
        .current_dir(repo(""))
        .args(["paper", "--out", out.to_str().unwrap()])
        .args(extra)
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    String::from_utf8(o).unwrap()
}

fn files_with_extension(dir: &Path, ext: &str) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn paper_writes_every_figure_table_and_the_report() {
    let dir = tempfile::tempdir().unwrap();
    let stdout = paper(dir.path(), &[]);
    let d = dir.path();
    let mut expected = vec![
        "REPORT.md".to_string(),
        "table4.csv".into(),
        "table5.csv".into(),
        "figure3.json".into(),
    ];
    for f in FIGURES {
        for ext in ["csv", "png", "svg"] {
            expected.push(format!("{f}.{ext}"));
        }
    }
    for name in &expected {
        let len = std::fs::metadata(d.join(name))
            .unwrap_or_else(|e| panic!("{name}: {e}"))
            .len();
        assert!(len > 0, "{name} is empty");
    }
    assert_eq!(files_with_extension(d, "png").len(), FIGURES.len());
    assert_eq!(files_with_extension(d, "svg").len(), FIGURES.len());
    let png = std::fs::read(d.join("figure2.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let svg = std::fs::read_to_string(d.join("figure5.svg")).unwrap();
    assert!(svg.contains("<svg"), "figure5.svg is not an SVG");
    // What it prints: the example, the flagged athletes and where the files went.
    assert!(stdout.contains("K* = 15.49"), "{stdout}");
    assert!(
        stdout.contains("more than 1 %: 2AJ, 7KK, 8RM"),
        "stdout does not name the flagged athletes:\n{stdout}"
    );
    assert!(
        stdout.contains(&format!("wrote {} files", expected.len())),
        "{stdout}"
    );
    let report = std::fs::read_to_string(d.join("REPORT.md")).unwrap();
    assert!(report.starts_with("# Reproduction of the paper's published numbers"));
    assert!(report.contains("## Section 5: the athletes (Table 4)"));
    assert!(report.contains("Flagged K*: 2AJ, 7KK, 8RM."));
    let t4 = std::fs::read_to_string(d.join("table4.csv")).unwrap();
    assert!(t4.starts_with("id,group,source,"), "{t4}");
}

#[test]
fn no_plots_writes_the_data_but_no_images() {
    let dir = tempfile::tempdir().unwrap();
    let stdout = paper(dir.path(), &["--no-plots"]);
    assert!(files_with_extension(dir.path(), "png").is_empty());
    assert!(files_with_extension(dir.path(), "svg").is_empty());
    assert_eq!(files_with_extension(dir.path(), "csv").len(), 8);
    assert!(dir.path().join("REPORT.md").is_file());
    assert!(dir.path().join("figure3.json").is_file());
    assert!(stdout.contains("wrote 10 files"), "{stdout}");
}

/// Two athletes with only the required keys: no Froude numbers, video or published columns.
const USER_ATHLETES: &str = r#"
[[athlete]]
id = "me"
group = "long_distance"
l0_m = 0.95
vx_m_s = 4.5
vy_m_s = 0.8
alpha_rad_from_vertical = 0.26

[[athlete]]
id = "friend"
group = "sprint"
l0_m = 1.02
vx_m_s = 8.9
vy_m_s = 0.7
alpha_rad_from_vertical = 0.31
"#;

#[test]
fn a_user_athletes_file_with_only_the_required_keys_is_computed() {
    let dir = tempfile::tempdir().unwrap();
    let athletes = write_scenario(dir.path(), "mine.toml", USER_ATHLETES);
    let out = dir.path().join("out");
    let stdout = paper(
        &out,
        &["--athletes", athletes.to_str().unwrap(), "--no-plots"],
    );
    assert!(stdout.contains("more than 1 %: none"), "{stdout}");
    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    assert!(report.contains("mine.toml"), "the report names its input");
    // Nothing published to compare but section 4's example (K* and T*).
    assert!(
        report.contains("**0 of 2 published numbers are flagged.**"),
        "{report}"
    );
    assert!(report.contains("## Section 4's example"));
    let t4 = std::fs::read_to_string(out.join("table4.csv")).unwrap();
    for id in ["me", "friend"] {
        assert!(
            t4.contains(&format!("{id},")) && t4.contains("model_b_table2_inputs"),
            "{t4}"
        );
    }
    assert!(!t4.contains(",published,"), "{t4}");
    assert!(!t4.contains("model_a_table3_inputs"), "{t4}");
}

const ONE_ATHLETE: &str = "[[athlete]]\nid = \"X\"\ngroup = \"sprint\"\nl0_m = 1.0\n\
                           vx_m_s = 5.0\nvy_m_s = 0.8\nalpha_rad_from_vertical = 0.3\n";

/// Runs `hopsim paper` on an athletes file with `text`, expects exit status 2 and a message
/// that names the file and contains `key`, and no report.
fn rejects(text: &str, key: &str) {
    let dir = tempfile::tempdir().unwrap();
    let athletes = write_scenario(dir.path(), "bad_athletes.toml", text);
    let out = dir.path().join("out");
    let assert = hopsim()
        .args([
            "paper",
            "--out",
            out.to_str().unwrap(),
            "--athletes",
            athletes.to_str().unwrap(),
            "--no-plots",
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("bad_athletes.toml"))
        .stderr(predicate::str::contains("panicked").not());
    let stderr = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
    assert!(
        stderr.contains(key),
        "message lacks {key:?}:\n{stderr}\nfile:\n{text}"
    );
    assert!(!out.join("REPORT.md").exists());
}

#[test]
fn an_unknown_key_is_rejected_naming_it() {
    rejects(&format!("{ONE_ATHLETE}alpha_deg = 17.0\n"), "alpha_deg");
}

#[test]
fn a_missing_leg_length_is_rejected_naming_it() {
    rejects(&ONE_ATHLETE.replace("l0_m = 1.0\n", ""), "l0_m");
}

#[test]
fn alpha_in_degrees_is_rejected_naming_the_key() {
    rejects(
        &ONE_ATHLETE.replace("= 0.3\n", "= 17.0\n"),
        "alpha_rad_from_vertical",
    );
}

#[test]
fn a_missing_athletes_file_is_an_input_error_naming_the_path() {
    let dir = tempfile::tempdir().unwrap();
    hopsim()
        .current_dir(dir.path())
        .args([
            "paper",
            "--out",
            "out",
            "--athletes",
            "no/such/file.toml",
            "--no-plots",
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("no/such/file.toml"))
        .stderr(predicate::str::contains("panicked").not());
}
