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

/// `--set` on a command that reads a scenario: runs `args` (the command, then its arguments
/// without the scenario and `--out`; they must make it print JSON and write no plots) on
/// [`BASE`] with the overrides `sets`, on `BASE` edited by replacing each `(from, to)` of
/// `edits`, and on `BASE` as it is, each into an output folder of its own. The first two must
/// print the same JSON and write the same files (their output folder and scenario file aside),
/// the third something else. Returns the JSON of the run with the overrides.
pub fn set_equals_editing(
    args: &[&str],
    sets: &[&str],
    edits: &[(&str, &str)],
) -> serde_json::Value {
    let dir = tempfile::tempdir().unwrap();
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let mut edited_text = BASE.to_string();
    for (from, to) in edits {
        assert!(edited_text.contains(from), "BASE has no {from:?}");
        edited_text = edited_text.replace(from, to);
    }
    let base = write_scenario(dir.path(), "a.toml", BASE);
    let edited = write_scenario(dir.path(), "b.toml", &edited_text);
    // (scenario file, extra arguments, output folder)
    let runs = [
        (&base, sets, dir.path().join("out-set")),
        (&edited, &[][..], dir.path().join("out-edited")),
        (&base, &[][..], dir.path().join("out-base")),
    ];
    let mut printed = Vec::new();
    for (file, extra, out) in &runs {
        let (file, out) = (s(file), s(out));
        let mut a: Vec<&str> = vec![args[0], &file];
        a.extend(&args[1..]);
        a.extend(extra.iter());
        a.extend(["--out", &out]);
        printed.push(String::from_utf8(stdout_of(&a)).unwrap());
    }
    // The same results; only the output folder and the scenario file differ in the JSON.
    let norm = |i: usize, text: &str| {
        text.replace(&s(&runs[i].2), "OUT")
            .replace(&s(runs[i].0), "FILE")
    };
    assert_eq!(norm(0, &printed[0]), norm(1, &printed[1]), "{}", args[0]);
    assert_ne!(
        norm(0, &printed[0]),
        norm(2, &printed[2]),
        "{}: the overrides {sets:?} change nothing",
        args[0]
    );
    let written = |i: usize| -> Vec<(String, Vec<u8>)> {
        let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(runs[i].2.join("base"))
            .unwrap()
            .map(|e| {
                let e = e.unwrap();
                let name = e.file_name().to_string_lossy().into_owned();
                let bytes = std::fs::read(e.path()).unwrap();
                let bytes = if name.ends_with(".json") {
                    norm(i, &String::from_utf8(bytes).unwrap()).into_bytes()
                } else {
                    bytes
                };
                (name, bytes)
            })
            .collect();
        files.sort();
        files
    };
    let (set_files, edited_files) = (written(0), written(1));
    assert!(!set_files.is_empty(), "{}: no files written", args[0]);
    let names = |f: &[(String, Vec<u8>)]| f.iter().map(|x| x.0.clone()).collect::<Vec<_>>();
    assert_eq!(names(&set_files), names(&edited_files), "{}", args[0]);
    for ((name, x), (_, y)) in set_files.iter().zip(&edited_files) {
        assert!(x == y, "{}: {name} differs", args[0]);
    }
    serde_json::from_str(&printed[0]).unwrap()
}

/// Bad `--set` overrides of a command that reads a scenario (`args`: the command, then its
/// arguments without the scenario and `--out`): each an input error (exit status 2) naming the
/// key and the override, as for `run`, before any output folder is created.
pub fn bad_sets_are_input_errors(args: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let base = write_scenario(dir.path(), "a.toml", BASE);
    let out = dir.path().join("out");
    for (set, expected) in [
        (
            "leg.k_kn_per_m=-3",
            "leg.k_kn_per_m: expected a positive finite stiffness in kN/m, got -3 (from --set leg.k_kn_per_m=-3)",
        ),
        ("leg.kk=3", "leg.kk: unknown key, expected one of `k_kn_per_m`"),
        ("leg.K", "--set: expected KEY=VALUE"),
    ] {
        let mut a: Vec<&str> = vec![args[0], base.to_str().unwrap()];
        a.extend(&args[1..]);
        a.extend(["--set", set, "--out", out.to_str().unwrap()]);
        let o = hopsim().args(&a).assert().code(2).get_output().clone();
        let stderr = String::from_utf8(o.stderr).unwrap();
        assert!(stderr.starts_with("error: "), "{}: {stderr}", args[0]);
        assert!(stderr.contains(expected), "{} --set {set}: {stderr}", args[0]);
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert!(o.stdout.is_empty(), "{}: printed {:?}", args[0], o.stdout);
        assert!(!out.exists(), "{} --set {set}: created {}", args[0], out.display());
    }
}
