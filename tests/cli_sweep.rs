//! `hopsim sweep` and `--set`: overrides equal editing the file, sweep tables over one to four
//! axes (matching `hopsim stability` where they overlap), invalid cells recorded with their
//! reasons, Parquet holding the CSV's values.

mod common;

use common::{hopsim, stdout_of, write_scenario, BASE};
use std::path::Path;

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `--set` gives the outputs of the file edited to hold the values, for every command that
/// takes it.
#[test]
fn set_equals_editing_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let base = write_scenario(dir.path(), "a.toml", BASE);
    let edited = write_scenario(
        dir.path(),
        "b.toml",
        &BASE
            .replace("k_kn_per_m = 20.0", "K = 30")
            .replace("apex_speed_m_s = 5.0", "apex_speed_m_s = 6"),
    );
    let sets = ["--set", "leg.K=30", "--set", "start.apex_speed_m_s=6"];
    for cmd in [
        vec!["run", "--json", "--no-plots"],
        vec!["fixed-points", "--json"],
        vec!["return-map", "--json", "--no-plots", "--points", "20"],
        vec![
            "stability",
            "--json",
            "--no-plots",
            "--quiet",
            "--K",
            "20:30:2",
            "--alpha0-deg",
            "66:68:2",
            "--criterion",
            "steps",
        ],
    ] {
        let out_a = dir.path().join("out-a");
        let out_b = dir.path().join("out-b");
        let mut a: Vec<&str> = vec![cmd[0], s(&base)];
        a.extend(&cmd[1..]);
        a.extend(sets);
        let mut b: Vec<&str> = vec![cmd[0], s(&edited)];
        b.extend(&cmd[1..]);
        if cmd[0] != "fixed-points" {
            a.extend(["--out", s(&out_a)]);
            b.extend(["--out", s(&out_b)]);
        }
        let ja = String::from_utf8(stdout_of(&a)).unwrap();
        let jb = String::from_utf8(stdout_of(&b)).unwrap();
        // The same results; only the output folder (and the file) differ in the summary.
        let norm =
            |t: &str, out: &Path, file: &Path| t.replace(s(out), "OUT").replace(s(file), "FILE");
        assert_eq!(
            norm(&ja, &out_a, &base),
            norm(&jb, &out_b, &edited),
            "{}",
            cmd[0]
        );
        if cmd[0] != "fixed-points" {
            for entry in std::fs::read_dir(out_b.join("base")).unwrap() {
                let name = entry.unwrap().file_name();
                let (x, y) = (
                    std::fs::read(out_a.join("base").join(&name)).unwrap(),
                    std::fs::read(out_b.join("base").join(&name)).unwrap(),
                );
                if name.to_string_lossy().ends_with(".json") {
                    let t =
                        |v: &[u8], out: &Path, f: &Path| norm(&String::from_utf8_lossy(v), out, f);
                    assert_eq!(t(&x, &out_a, &base), t(&y, &out_b, &edited), "{name:?}");
                } else {
                    assert!(x == y, "{}: {name:?} differs", cmd[0]);
                }
            }
        }
    }
}

#[test]
fn set_errors_name_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    let base = write_scenario(dir.path(), "a.toml", BASE);
    let err = |args: &[&str]| {
        let out = hopsim().args(args).assert().code(2).get_output().clone();
        String::from_utf8(out.stderr).unwrap()
    };
    let e = err(&["run", s(&base), "--set", "leg.k_kn_per_m=-3", "--no-plots"]);
    assert!(
        e.contains("leg.k_kn_per_m: expected a positive finite stiffness in kN/m, got -3 (from --set leg.k_kn_per_m=-3)"),
        "{e}"
    );
    let e = err(&["fixed-points", s(&base), "--set", "leg.kk=3"]);
    assert!(
        e.contains("leg.kk: unknown key, expected one of `k_kn_per_m`"),
        "{e}"
    );
    let e = err(&["fixed-points", s(&base), "--set", "leg.K"]);
    assert!(e.contains("--set: expected KEY=VALUE"), "{e}");
}
