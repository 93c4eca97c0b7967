//! Bad input on the command line: a clear message naming the file, the key and what was
//! expected, exit status 2, no panic, and nothing half-written.

mod common;
use common::{hopsim, write_scenario, BASE};
use predicates::prelude::*;

/// Runs `hopsim run` on `BASE` edited by `edit`, expects exit status 2 and a message that
/// contains every one of `needles`.
fn rejects(edit: impl Fn(&str) -> String, needles: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let text = edit(BASE);
    let path = write_scenario(dir.path(), "bad.toml", &text);
    let out = dir.path().join("out");
    let assert = hopsim()
        .args([
            "run",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("bad.toml"))
        .stderr(predicate::str::contains("panicked").not());
    let stderr = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
    for n in needles {
        assert!(
            stderr.contains(n),
            "message lacks {n:?}:\n{stderr}\nscenario:\n{text}"
        );
    }
    // No results were written for a scenario that was rejected.
    assert!(!out.join("base").join("summary.json").exists());
}

fn replace(from: &'static str, to: &'static str) -> impl Fn(&str) -> String {
    move |s: &str| {
        assert!(
            s.contains(from),
            "test edit: {from:?} not in the base scenario"
        );
        s.replacen(from, to, 1)
    }
}

#[test]
fn missing_key() {
    rejects(
        replace("mass_kg = 80.0\n", ""),
        &["body.mass_kg", "kilograms"],
    );
}

#[test]
fn unknown_key() {
    rejects(
        replace("[leg]\n", "[leg]\nspring = 3\n"),
        &["leg.spring", "unknown"],
    );
}

#[test]
fn wrong_type() {
    rejects(
        replace("mass_kg = 80.0", "mass_kg = \"heavy\""),
        &["body.mass_kg", "heavy"],
    );
}

#[test]
fn non_positive_and_non_finite_body_values() {
    rejects(
        replace("mass_kg = 80.0", "mass_kg = -3.0"),
        &["body.mass_kg", "positive", "-3"],
    );
    rejects(
        replace("mass_kg = 80.0", "mass_kg = nan"),
        &["body.mass_kg"],
    );
    rejects(
        replace("leg_length_m = 1.0", "leg_length_m = 0.0"),
        &["body.leg_length_m", "positive"],
    );
    rejects(
        replace("gravity_m_s2 = 9.81", "gravity_m_s2 = inf"),
        &["body.gravity_m_s2"],
    );
    rejects(
        replace("k_kn_per_m = 20.0", "k_kn_per_m = -20.0"),
        &["leg.k_kn_per_m", "positive"],
    );
    rejects(
        replace("k_kn_per_m = 20.0", "K = 0"),
        &["leg.K", "positive"],
    );
}

/// The line (from 1) of `BASE` that starts with `start`.
fn base_line(start: &str) -> usize {
    BASE.lines().position(|l| l.starts_with(start)).unwrap() + 1
}

#[test]
fn range_errors_name_line_and_column() {
    let line = base_line("mass_kg");
    rejects(
        replace("mass_kg = 80.0", "mass_kg = -1"),
        &[&format!(
            "bad.toml: body.mass_kg: expected a positive finite number of kilograms, got -1 \
             (line {line}, column 11)"
        )],
    );
    let line = base_line("alpha0_deg");
    rejects(
        replace("alpha0_deg = 68.0", "alpha0_deg = 95.0"),
        &[&format!("got 95 (line {line}, column 14)")],
    );
    let line = base_line("steps");
    rejects(
        replace("steps = 3", "steps = 0"),
        &[&format!(
            "simulation.steps: expected an integer number of steps in 1..=100000, got 0 \
             (line {line}, column 9)"
        )],
    );
    // A rule over several keys points at the key concerned.
    let line = base_line("apex_height_m");
    rejects(
        replace("apex_height_m = 1.0", "apex_height_m = 0.9"),
        &[&format!("got 0.9 m (line {line}, column 17)")],
    );
}

#[test]
fn angles_outside_0_90_degrees() {
    rejects(
        replace("alpha0_deg = 68.0", "alpha0_deg = 95.0"),
        &["leg.alpha0_deg", "90"],
    );
    rejects(
        replace("alpha0_deg = 68.0", "alpha0_deg = 0.0"),
        &["leg.alpha0_deg"],
    );
    rejects(
        replace("alpha0_deg = 68.0", "alpha_rad = 1.6"),
        &["leg.alpha_rad"],
    );
    rejects(
        replace("alpha0_deg = 68.0", "alpha_deg = -5"),
        &["leg.alpha_deg"],
    );
}

#[test]
fn two_or_no_stiffness_or_angle_keys() {
    rejects(
        replace("k_kn_per_m = 20.0", "k_kn_per_m = 20.0\nK = 25.0"),
        &["leg", "stiffness"],
    );
    rejects(replace("alpha0_deg = 68.0\n", ""), &["leg", "alpha"]);
}

#[test]
fn apex_below_touchdown_height() {
    // l0 cos(22 deg) = 0.927 m: an apex at 0.9 m cannot place the leg.
    rejects(
        replace("apex_height_m = 1.0", "apex_height_m = 0.9"),
        &["start.apex_height_m", "0.927"],
    );
}

#[test]
fn zero_or_negative_speed() {
    rejects(
        replace("apex_speed_m_s = 5.0", "apex_speed_m_s = 0.0"),
        &["start.apex_speed_m_s"],
    );
    rejects(
        replace(
            "apex_height_m = 1.0\napex_speed_m_s = 5.0",
            "touchdown_vx_m_s = 5.0\ntouchdown_vy_m_s = -1.0",
        ),
        &["start.touchdown_vy_m_s"],
    );
}

#[test]
fn step_count_zero_or_too_large() {
    rejects(replace("steps = 3", "steps = 0"), &["simulation.steps"]);
    rejects(
        replace("steps = 3", "steps = 100000000"),
        &["simulation.steps", "100000"],
    );
}

#[test]
fn name_that_is_not_a_plain_folder_name() {
    rejects(
        replace("name = \"base\"", "name = \"../../elsewhere\""),
        &["name", "folder"],
    );
    rejects(
        replace("name = \"base\"", "name = \"\""),
        &["name", "folder"],
    );
}

#[test]
fn syntax_error_names_the_line() {
    rejects(replace("[body]", "[body"), &["line"]);
}

#[test]
fn missing_file() {
    hopsim()
        .args(["run", "no/such/scenario.toml"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("no/such/scenario.toml"));
}

#[test]
fn output_folder_that_cannot_be_written() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_scenario(dir.path(), "ok.toml", BASE);
    // A regular file where the output folder should be.
    let blocker = dir.path().join("blocker");
    std::fs::write(&blocker, "not a folder").unwrap();
    hopsim()
        .args([
            "run",
            path.to_str().unwrap(),
            "--out",
            blocker.to_str().unwrap(),
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("blocker"));
    assert_eq!(std::fs::read_to_string(&blocker).unwrap(), "not a folder");
}

#[test]
fn solve_rejects_bad_numbers() {
    for (args, needle) in [
        (vec!["--vx", "-1", "--vy", "0.2", "--alpha", "0.3"], "--vx"),
        (vec!["--vx", "1", "--vy", "0", "--alpha", "0.3"], "--vy"),
        (vec!["--vx", "1", "--vy", "0.2", "--alpha", "2"], "--alpha"),
        (vec!["--vx", "nan", "--vy", "0.2", "--alpha", "0.3"], "--vx"),
        (vec!["--vx", "one", "--vy", "0.2", "--alpha", "0.3"], "--vx"),
    ] {
        hopsim()
            .arg("solve")
            .args(&args)
            .assert()
            .code(2)
            .stderr(predicate::str::contains(needle));
    }
    // A touchdown too slow to carry the mass over the foot has no symmetric stance.
    hopsim()
        .args(["solve", "--vx", "0.05", "--vy", "0.3", "--alpha", "0.5"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("no symmetric stance"));
}

/// Runs `hopsim stability` on `scenario` with `args`, expects exit status 2, no panic, a message
/// containing every one of `needles`, and no CSV written.
fn stability_rejects(scenario: &std::path::Path, args: &[&str], needles: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let mut all = vec![
        "stability",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    all.extend_from_slice(args);
    let assert = hopsim()
        .args(&all)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("panicked").not());
    let stderr = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
    for n in needles {
        assert!(
            stderr.contains(n),
            "{args:?}: message lacks {n:?}:\n{stderr}"
        );
    }
    assert!(!out
        .join("seyfarth2002")
        .join("stability_numerical.csv")
        .exists());
}

#[test]
fn stability_rejects_bad_grid_arguments() {
    let s = common::repo("scenarios/seyfarth2002.toml");
    let ok_angle = ["--alpha0-deg", "60:70:3"];
    let with = |flag: &'static str, value: &'static str| {
        let mut v = vec![flag, value];
        v.extend_from_slice(&ok_angle);
        v
    };
    stability_rejects(&s, &with("--k-kn", "5:50"), &["--k-kn", "A:B:N", "'5:50'"]);
    stability_rejects(
        &s,
        &with("--k-kn", "a:b:3"),
        &["--k-kn", "'a' is not a number"],
    );
    stability_rejects(&s, &with("--k-kn", "5:50:0"), &["--k-kn", "N >= 1"]);
    stability_rejects(&s, &with("--k-kn", "50:5:3"), &["--k-kn", "A <= B"]);
    stability_rejects(&s, &with("--k-kn", "0:5:3"), &["--k-kn", "stiffnesses > 0"]);
    stability_rejects(&s, &with("--k-kn", ""), &["--k-kn", "A:B:N"]);
    stability_rejects(
        &s,
        &["--k-kn", "5:50:3", "--alpha0-deg", "0:95:5"],
        &["--alpha0-deg", "(0, 90) degrees"],
    );
    stability_rejects(
        &s,
        &["--k-kn", "5:50:3", "--alpha", "0.1:1.7:5"],
        &["--alpha", "(0, pi/2) radians"],
    );
    stability_rejects(
        &s,
        &["--k-kn", "1:50:2000", "--alpha0-deg", "50:80:2000"],
        &[
            "--k-kn x --alpha0-deg",
            "at most 1000000 cells",
            "2000 x 2000",
        ],
    );
    stability_rejects(&s, &["--steps", "0"], &["--steps", "1..=10000"]);
    stability_rejects(
        &s,
        &["--criterion", "stable"],
        &["unknown criterion 'stable'"],
    );
    stability_rejects(
        &s,
        &["--dynamics", "exact"],
        &["unknown dynamics 'exact': expected numerical, approximate, geyer, asymptotic or all"],
    );
}

#[test]
fn stability_rejects_conflicting_flags() {
    let s = common::repo("scenarios/seyfarth2002.toml");
    stability_rejects(
        &s,
        &["--k-kn", "5:50:3", "--K", "5:50:3"],
        &["--k-kn", "--K", "cannot be used with"],
    );
    stability_rejects(
        &s,
        &["--alpha0-deg", "50:60:3", "--alpha", "0.3:0.4:3"],
        &["--alpha0-deg", "--alpha", "cannot be used with"],
    );
}

#[test]
fn stability_needs_a_grid_from_the_flags_or_the_scenario() {
    let dir = tempfile::tempdir().unwrap();
    // BASE has no [stability] table.
    let p = write_scenario(dir.path(), "plain.toml", BASE);
    stability_rejects(
        &p,
        &[],
        &[
            "no stiffness axis",
            "--k-kn",
            "--K",
            "stability.k_kn_per_m",
            "plain.toml",
        ],
    );
    stability_rejects(
        &p,
        &["--k-kn", "5:50:3"],
        &[
            "no angle axis",
            "--alpha0-deg",
            "--alpha",
            "stability.alpha0_deg",
        ],
    );
}

#[test]
fn map_commands_reject_bad_arguments() {
    let s = common::repo("scenarios/seyfarth2002.toml");
    let dir = tempfile::tempdir().unwrap();
    hopsim()
        .args(["return-map", s.to_str().unwrap(), "--points", "1"])
        .args(["--out", dir.path().to_str().unwrap()])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--points"));
    hopsim()
        .args(["fixed-points", "/nonexistent/x.toml"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("/nonexistent/x.toml"));
}
