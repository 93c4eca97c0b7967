//! Helpers shared by the integration tests.
#![allow(dead_code)]

use assert_cmd::Command;
use std::path::{Path, PathBuf};

/// The `hopsim` binary.
pub fn hopsim() -> Command {
    Command::cargo_bin("hopsim").expect("binary built")
}

/// Path of a file in the repository.
pub fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// A valid scenario (the Seyfarth 2002 setting) in TOML, for tests to edit.
pub const BASE: &str = r#"
name = "base"

[body]
mass_kg = 80.0
leg_length_m = 1.0
gravity_m_s2 = 9.81

[leg]
k_kn_per_m = 20.0
alpha0_deg = 68.0

[start]
apex_height_m = 1.0
apex_speed_m_s = 5.0

[simulation]
steps = 3
"#;

/// Writes `text` as `name` into `dir` and returns its path.
pub fn write_scenario(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Runs `hopsim` with `args`, expects success and returns its stdout.
pub fn stdout_of(args: &[&str]) -> Vec<u8> {
    hopsim()
        .args(args)
        .assert()
        .success()
        .get_output()
        .stdout
        .clone()
}

/// Path of the shipped Seyfarth et al. (2002) scenario, as a command-line argument.
pub fn seyfarth() -> String {
    repo("scenarios/seyfarth2002.toml")
        .to_str()
        .unwrap()
        .to_string()
}

/// The JSON a successful command prints on stdout.
pub fn json(args: &[&str]) -> serde_json::Value {
    serde_json::from_slice(&stdout_of(args)).unwrap()
}
