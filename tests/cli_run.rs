//! `hopsim run` and `hopsim solve` end to end: the shipped scenarios, the files they write,
//! and the published check of the boundary-value problem.

mod common;
use common::{hopsim, repo, stdout_of};
use serde_json::Value;

#[test]
fn solve_reproduces_the_papers_section_4_example() {
    // Published: K* = 15.493, T* = 0.622 (V_X = 1.60, V_Y = 0.245, alpha = 0.50).
    let out = hopsim()
        .args([
            "solve", "--vx", "1.60", "--vy", "0.245", "--alpha", "0.50", "--json",
        ])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let v: Value = serde_json::from_slice(&out).unwrap();
    let k = v["k_star"].as_f64().unwrap();
    let t = v["t_star"].as_f64().unwrap();
    assert!((k - 15.493).abs() < 1e-3, "K* = {k}");
    assert!((t - 0.622).abs() < 5e-4, "T* = {t}");
    for key in ["k_tilde", "k_tilde_star", "t_c_tilde"] {
        assert!(v[key].as_f64().unwrap() > 0.0, "{key}");
    }
    // (24) by hand: (pi theta_d / (2 alpha))^2.
    let th = 1.6 * 0.5f64.cos() - 0.245 * 0.5f64.sin();
    let kts = (std::f64::consts::PI * th / 1.0).powi(2);
    assert!((v["k_tilde_star"].as_f64().unwrap() - kts).abs() < 1e-9);
}

fn run_json(scenario: &str, out: &std::path::Path) -> Value {
    let o = stdout_of(&[
        "run",
        repo(scenario).to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    serde_json::from_slice(&o).unwrap()
}

#[test]
fn seyfarth_2002_completes_its_steps_and_writes_every_output() {
    let dir = tempfile::tempdir().unwrap();
    let v = run_json("scenarios/seyfarth2002.toml", dir.path());
    assert_eq!(v["outcome"], "completed");
    assert_eq!(v["steps_completed"], 24);
    assert_eq!(v["scenario"], "seyfarth2002");
    assert!((v["K"].as_f64().unwrap() - 25.484).abs() < 1e-3);
    assert!((v["alpha_rad"].as_f64().unwrap() - 22f64.to_radians()).abs() < 1e-12);
    let steps = v["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 24);
    for key in [
        "apex_height_m",
        "apex_speed_m_s",
        "contact_time_s",
        "aerial_time_s",
        "step_length_m",
    ] {
        assert!(steps[0][key].as_f64().is_some(), "{key}");
    }
    let d = dir.path().join("seyfarth2002");
    for f in [
        "steps.csv",
        "trajectory.csv",
        "summary.json",
        "trajectory.png",
        "forces.png",
        "apex.png",
        "trajectory.svg",
    ] {
        assert!(d.join(f).is_file(), "{f} missing");
    }
    let steps_csv = std::fs::read_to_string(d.join("steps.csv")).unwrap();
    assert!(steps_csv.starts_with(
        "step,apex_height_m,apex_speed_m_s,contact_time_s,aerial_time_s,step_length_m"
    ));
    assert_eq!(steps_csv.lines().count(), 25);
    let traj = std::fs::read_to_string(d.join("trajectory.csv")).unwrap();
    assert!(traj.starts_with("t_s,x_m,y_m,vx_m_s,vy_m_s,leg_length_m,leg_force_n,phase"));
    // Sampled at 1 kHz over about 6 s.
    let n = traj.lines().count();
    assert!(n > 5000 && n < 8000, "{n} trajectory rows");
    // No temporary files left behind.
    for e in std::fs::read_dir(&d).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().to_string();
        assert!(!name.starts_with('.'), "left over: {name}");
    }
}

#[test]
fn symmetric_scenario_repeats_the_same_apex_every_step() {
    // K = K* of its own start state: a fixed point of the apex map by construction.
    let dir = tempfile::tempdir().unwrap();
    let v = run_json("scenarios/mcmahon_cheng.toml", dir.path());
    assert_eq!(v["outcome"], "completed");
    assert!((v["K"].as_f64().unwrap() - 15.4936).abs() < 1e-3);
    let h: Vec<f64> = v["steps"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["apex_height_m"].as_f64().unwrap())
        .collect();
    let start = v["start_apex_height_m"].as_f64().unwrap();
    for (i, y) in h.iter().enumerate() {
        assert!(
            (y - start).abs() < 1e-8,
            "step {}: apex {y} vs start {start}",
            i + 1
        );
    }
}

#[test]
fn athlete_scenarios_run_symmetric_gaits() {
    let dir = tempfile::tempdir().unwrap();
    for s in ["scenarios/sprinter.toml", "scenarios/long_distance.toml"] {
        let v = run_json(s, dir.path());
        assert_eq!(v["outcome"], "completed", "{s}");
        assert_eq!(v["steps_completed"], 20, "{s}");
        let steps = v["steps"].as_array().unwrap();
        let first = steps[0]["apex_height_m"].as_f64().unwrap();
        let last = steps[19]["apex_height_m"].as_f64().unwrap();
        assert!((first - last).abs() < 1e-8, "{s}: {first} vs {last}");
    }
}

#[test]
fn table_output_lists_every_step() {
    let dir = tempfile::tempdir().unwrap();
    let o = stdout_of(&[
        "run",
        repo("scenarios/seyfarth2002.toml").to_str().unwrap(),
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    let text = String::from_utf8(o).unwrap();
    assert!(text.contains("apex height (m)"));
    assert!(text.contains("outcome: completed (24 of 24"));
    assert_eq!(
        text.lines()
            .filter(|l| l.trim_end().ends_with("ok"))
            .count(),
        24
    );
}

#[test]
fn run_with_closed_form_dynamics_reports_them() {
    for d in ["geyer", "approximate"] {
        let dir = tempfile::tempdir().unwrap();
        let o = stdout_of(&[
            "run",
            repo("scenarios/seyfarth2002.toml").to_str().unwrap(),
            "--dynamics",
            d,
            "--no-plots",
            "--json",
            "--out",
            dir.path().to_str().unwrap(),
        ]);
        let v: Value = serde_json::from_slice(&o).unwrap();
        assert_eq!(v["dynamics"], d);
        assert_eq!(v["integrator"], "closed form");
        // Measured: geyer completes the 24 steps; the approximate stance stumbles at step 2.
        let expected = if d == "geyer" { "completed" } else { "stumble" };
        assert_eq!(v["outcome"], expected, "{d}");
        let summary = dir.path().join("seyfarth2002/summary.json");
        let written: Value = serde_json::from_slice(&std::fs::read(summary).unwrap()).unwrap();
        assert_eq!(written["dynamics"], d);
    }
}

#[test]
fn solve_with_another_dynamics_uses_that_models_symmetric_stiffness() {
    // The paper's linearised stance is symmetric exactly at K~ of (22), which the same output
    // reports from its own closed form: shooting with that model must land on it.
    let json = |d: &str| -> Value {
        let o = stdout_of(&[
            "solve",
            "--vx",
            "1.60",
            "--vy",
            "0.245",
            "--alpha",
            "0.50",
            "--dynamics",
            d,
            "--json",
        ]);
        serde_json::from_slice(&o).unwrap()
    };
    let v = json("approximate");
    let (k_star, k_tilde) = (
        v["k_star"].as_f64().unwrap(),
        v["k_tilde"].as_f64().unwrap(),
    );
    assert!(
        (k_star - k_tilde).abs() < 1e-9 * k_tilde,
        "{k_star} vs {k_tilde}"
    );
    // The default is the numerical model's K* = 15.4936.
    let n = json("numerical");
    assert!((n["k_star"].as_f64().unwrap() - 15.4936).abs() < 1e-4);
    hopsim()
        .args([
            "solve",
            "--vx",
            "1.6",
            "--vy",
            "0.245",
            "--alpha",
            "0.5",
            "--dynamics",
            "x",
        ])
        .assert()
        .code(2);
}
