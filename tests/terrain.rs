//! Uneven ground end to end: a profile of zeros is flat ground bit for bit, the energy
//! bookkeeping of a step down, the random ground's reproducibility, and the step-down chart
//! against runs over the ground it reports.

mod common;
use common::{stdout_of, write_scenario, BASE};
use hopsim::terrain::Terrain;
use serde_json::Value;
use std::path::Path;

fn run_files(scenario: &Path, out: &Path) -> [Vec<u8>; 3] {
    stdout_of(&[
        "run",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ]);
    let dir = out.join("base");
    ["steps.csv", "trajectory.csv", "summary.json"].map(|f| std::fs::read(dir.join(f)).unwrap())
}

fn run_json(scenario: &Path, out: &Path) -> Value {
    serde_json::from_slice(&stdout_of(&[
        "run",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
        "--json",
    ]))
    .unwrap()
}

fn with(extra: &str, steps: usize) -> String {
    format!(
        "{}\n{extra}\n",
        BASE.replace("steps = 3", &format!("steps = {steps}"))
    )
}

#[test]
fn a_profile_of_zeros_is_flat_ground_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let flat = write_scenario(dir.path(), "flat.toml", &with("", 12));
    let zeros = write_scenario(
        dir.path(),
        "zeros.toml",
        &with("[terrain]\nprofile = [0.0, 0.0, 0.0, 0.0, 0.0]", 12),
    );
    let random0 = write_scenario(
        dir.path(),
        "random0.toml",
        &with("[terrain]\nrandom = { std_m = 0.0, seed = 3 }", 12),
    );
    let a = run_files(&flat, &dir.path().join("a"));
    let b = run_files(&zeros, &dir.path().join("b"));
    let c = run_files(&random0, &dir.path().join("c"));
    for i in 0..3 {
        assert_eq!(a[i], b[i], "file {i}");
        assert_eq!(a[i], c[i], "file {i}");
    }
}

#[test]
fn a_step_down_adds_m_g_dy_to_the_body() {
    let dir = tempfile::tempdir().unwrap();
    let dy = 0.05;
    let p = write_scenario(
        dir.path(),
        "down.toml",
        &with(&format!("[terrain]\nprofile = [0.0, -{dy}]"), 6),
    );
    let v = run_json(&p, dir.path());
    assert_eq!(v["outcome"], "completed");
    let (m, g) = (80.0, 9.81);
    let e0 = v["system_energy_j"].as_f64().unwrap();
    for (i, s) in v["steps"].as_array().unwrap().iter().enumerate() {
        let ground = s["ground_height_m"].as_f64().unwrap();
        assert_eq!(ground, if i == 0 { 0.0 } else { -dy });
        let (h, u) = (
            s["apex_height_m"].as_f64().unwrap(),
            s["apex_speed_m_s"].as_f64().unwrap(),
        );
        // Energy above the ground of this stance: the start's plus m g dy after the step down.
        let e = m * g * h + 0.5 * m * u * u;
        let want = e0 - m * g * ground;
        assert!(
            (e - want).abs() < 1e-9 * e0,
            "step {}: {e} vs {want}",
            i + 1
        );
    }
    // Measured from the start's ground, nothing drifts.
    assert!(v["max_energy_drift"].as_f64().unwrap() < 1e-9);
    // The trajectory is drawn from the start's ground: the stance of step 2 reaches down to
    // the lower ground (its leg is at most l0 long).
    let traj = std::fs::read_to_string(dir.path().join("base/trajectory.csv")).unwrap();
    let lowest = traj
        .lines()
        .skip(1)
        .filter(|l| l.contains(",stance,"))
        .map(|l| l.split(',').nth(2).unwrap().parse::<f64>().unwrap())
        .fold(f64::INFINITY, f64::min);
    assert!(lowest < 0.9 - dy, "{lowest}");
}

#[test]
fn random_ground_is_reproducible_and_follows_the_generator() {
    let dir = tempfile::tempdir().unwrap();
    let text = with("[terrain]\nrandom = { std_m = 0.004, seed = 7 }", 10);
    let p = write_scenario(dir.path(), "random.toml", &text);
    let a = run_files(&p, &dir.path().join("a"));
    let b = run_files(&p, &dir.path().join("b"));
    assert_eq!(a, b);
    let v: Value = serde_json::from_slice(&a[2]).unwrap();
    let grounds: Vec<f64> = v["steps"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["ground_height_m"].as_f64().unwrap())
        .collect();
    assert!(!grounds.is_empty());
    // Each ground is the sum of the generator's changes (l0 = 1 m).
    let mut level = 0.0;
    for (g, dy) in grounds.iter().zip(
        Terrain::Random {
            std: 0.004,
            seed: 7,
        }
        .changes(),
    ) {
        level += dy;
        assert!((g - level).abs() < 1e-15, "{g} vs {level}");
    }
    assert!(grounds.iter().any(|&g| g != 0.0));
}

#[test]
fn terrain_keys_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let fails = |extra: &str, want: &str| {
        let p = write_scenario(dir.path(), "bad.toml", &with(extra, 3));
        let out = common::hopsim()
            .args([
                "run",
                p.to_str().unwrap(),
                "--out",
                dir.path().to_str().unwrap(),
            ])
            .assert()
            .code(2)
            .get_output()
            .stderr
            .clone();
        let e = String::from_utf8(out).unwrap();
        assert!(e.contains(want), "{extra}: {e}");
    };
    fails(
        "[terrain]\nprofile = [0.1]\nrandom = { std_m = 0.01, seed = 1 }",
        "terrain: expected exactly one terrain key (one of terrain.profile, terrain.random)",
    );
    fails(
        "[terrain]\n",
        "terrain: missing terrain; expected exactly one of terrain.profile, terrain.random",
    );
    fails(
        "[terrain]\nrandom = { std_m = 0.01 }",
        "terrain.random.seed: missing; expected a non-negative integer seed",
    );
    fails(
        "[terrain]\nrandom = { std_m = -1, seed = 2 }",
        "terrain.random.std_m: expected a finite standard deviation in metres, >= 0, got -1",
    );
    fails("[terrain]\nprofile = [0.1, nan]", "terrain.profile:");
    fails(
        "[terrain]\nprofile = 0.1",
        "terrain.profile: expected an array of finite ground height changes in metres",
    );
}

#[test]
fn step_down_chart_is_what_runs_over_that_ground_survive() {
    let dir = tempfile::tempdir().unwrap();
    let seyfarth = common::seyfarth();
    stdout_of(&[
        "stability",
        seyfarth.as_str(),
        "--criterion",
        "step-down",
        "--k-kn",
        "20:20:1",
        "--alpha0-deg",
        "67:68:2",
        "--out",
        dir.path().to_str().unwrap(),
        "--no-plots",
        "--quiet",
    ]);
    let csv =
        std::fs::read_to_string(dir.path().join("seyfarth2002/stability_numerical.csv")).unwrap();
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| head.iter().position(|h| *h == n).unwrap();
    assert_eq!(
        head[head.len() - 3..],
        ["max_step_down_m", "max_step_up_m", "in_stable_region"]
    );
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        let num = |n: &str| f[col(n)].parse::<f64>().unwrap();
        let (alpha0, y_star) = (num("alpha0_deg"), num("stable_apex_height_m"));
        let (down, up) = (num("max_step_down_m"), num("max_step_up_m"));
        assert!(down > 0.0 && up > 0.0, "{line}");
        // Runs from the fixed-point apex (on the start's energy level) over one step of the
        // ground, 24 steps: just inside the reported size it survives, just outside it fails.
        let e = 1.0 + 25.0 / (2.0 * 9.81);
        let speed = (2.0 * 9.81 * (e - y_star)).sqrt();
        let outcome = |dy: f64| {
            let text = format!(
                "name = \"base\"\n[body]\nmass_kg = 80.0\nleg_length_m = 1.0\n[leg]\nk_kn_per_m = 20.0\nalpha0_deg = {alpha0}\n[start]\napex_height_m = {y_star}\napex_speed_m_s = {speed}\n[simulation]\nsteps = 24\n[terrain]\nprofile = [{dy}]\n"
            );
            let p = write_scenario(dir.path(), "one.toml", &text);
            run_json(&p, &dir.path().join("runs"))["outcome"]
                .as_str()
                .unwrap()
                .to_string()
        };
        for (size, sign) in [(down, -1.0), (up, 1.0)] {
            assert_eq!(outcome(sign * (size - 1e-5)), "completed", "{line}: {size}");
            assert_ne!(outcome(sign * (size + 1e-5)), "completed", "{line}: {size}");
        }
    }
}
