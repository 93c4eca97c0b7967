//! The bipedal model from the command line: its keys and errors, `run` (the steps with their
//! gait, phase times and forces, the trajectory with both legs, the figures), `fixed-points`
//! (the JSON contract of `full_state_fixed_points`), `stability` over (k, alpha0) and
//! (energy, alpha0) with the gait, `sweep --criterion full-state`, `continuation` in
//! stiffness, angle and energy, and `basin` on the VLO section.

mod common;
use common::{hopsim, repo};
use std::path::Path;

const WALKING: &str = "scenarios/walking.toml";
const GROUNDED: &str = "scenarios/grounded_running.toml";

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// The error of a command that must fail as bad input (exit status 2).
fn input_error(args: &[&str]) -> String {
    let out = hopsim().current_dir(repo(".")).args(args).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {out:?}");
    String::from_utf8(out.stderr).unwrap()
}

/// Runs `args` in the repository, expecting success; returns stdout.
fn ok(args: &[&str]) -> String {
    let out = hopsim().current_dir(repo(".")).args(args).output().unwrap();
    assert!(out.status.success(), "{args:?}: {out:?}");
    String::from_utf8(out.stdout).unwrap()
}

fn csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let head: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (head, rows)
}

fn column<'a>(head: &[String], rows: &'a [Vec<String>], name: &str) -> Vec<&'a str> {
    let i = head
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {head:?}"));
    rows.iter().map(|r| r[i].as_str()).collect()
}

#[test]
fn bad_bipedal_settings_name_the_key_and_what_was_expected() {
    let dir = tempfile::tempdir().unwrap();
    let base =
        "[body]\nmass_kg = 80.0\nleg_length_m = 1.0\n[leg]\nk_kn_per_m = 14.0\nalpha0_deg = 70.0\n";
    let cases = [
        (
            format!("{base}[start]\nvlo_height_m = 0.98\nvlo_speed_m_s = 1.1\n"),
            "start.vlo_height_m: a start at the vertical leg orientation is the bipedal model's",
        ),
        (
            format!("{base}[start]\nvlo_height_m = 1.2\nvlo_speed_m_s = 1.1\n[simulation]\nmodel = \"bipedal\"\n"),
            "start.vlo_height_m: the body at the vertical leg orientation stands on a leg no longer than its rest length",
        ),
        (
            format!("{base}[start]\ntouchdown_vx_m_s = 1.0\ntouchdown_vy_m_s = 0.2\n[simulation]\nmodel = \"bipedal\"\n"),
            "start: the bipedal model starts at the vertical leg orientation",
        ),
        (
            format!("{base}[start]\nvlo_height_m = 0.98\nvlo_speed_m_s = 1.1\n[simulation]\nmodel = \"bipedal\"\ndynamics = \"geyer\"\n"),
            "simulation.dynamics: the bipedal model is integrated",
        ),
        (
            format!("{base}[start]\nvlo_height_m = 0.98\nvlo_speed_m_s = 1.1\n[simulation]\nmodel = \"walker\"\n"),
            "simulation.model",
        ),
        (
            base.replace("k_kn_per_m = 14.0", "law = \"damped\"\nk_kn_per_m = 14.0\ndamping_n_s_per_m = 50")
                + "[start]\nvlo_height_m = 0.98\nvlo_speed_m_s = 1.1\n[simulation]\nmodel = \"bipedal\"\n",
            "leg.law: the bipedal model's legs are elastic",
        ),
        (
            format!("{base}[start]\nvlo_height_m = 0.98\n[simulation]\nmodel = \"bipedal\"\n"),
            "start.vlo_speed_m_s",
        ),
    ];
    for (i, (text, want)) in cases.iter().enumerate() {
        let p = write(dir.path(), &format!("b{i}.toml"), text);
        let e = input_error(&[
            "run",
            p.to_str().unwrap(),
            "--out",
            dir.path().to_str().unwrap(),
        ]);
        assert!(e.contains(want), "{i}: {e}");
        assert!(e.contains(&format!("b{i}.toml")), "{i}: {e}");
    }
    // A model's own flags: an energy axis for the one-leg model, a closed form for the biped.
    let e = input_error(&[
        "stability",
        "scenarios/seyfarth2002.toml",
        "--energy-j",
        "800:900:3",
    ]);
    assert!(
        e.contains("--energy-j: an energy axis is the bipedal model's"),
        "{e}"
    );
    let e = input_error(&["fixed-points", WALKING, "--dynamics", "geyer"]);
    assert!(
        e.contains("--dynamics geyer: the bipedal model is integrated"),
        "{e}"
    );
    // Axes out of the model's range.
    let e = input_error(&["stability", WALKING, "--energy-j", "-5:10:3"]);
    assert!(
        e.contains("--energy-j: expected positive finite energies in J, got -5"),
        "{e}"
    );
    let e = input_error(&["basin", WALKING, "--heights", "0:2:5"]);
    assert!(
        e.contains("--heights: expected heights at the vertical leg orientation above 0 and at most the leg length 1 m"),
        "{e}"
    );
    // The one-leg model's commands name the bipedal model's.
    for cmd in ["return-map", "validity", "viability"] {
        let e = input_error(&[cmd, WALKING]);
        assert!(
            e.contains(&format!("hopsim {cmd} is for the one-leg model")),
            "{cmd}: {e}"
        );
    }
}

#[test]
fn a_walking_run_writes_its_steps_trajectory_and_figures() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let table = ok(&["run", WALKING, "--out", out]);
    assert!(
        table.contains("bipedal model") && table.contains("walking"),
        "{table}"
    );
    let w = dir.path().join("walking");
    let (head, rows) = csv(&w.join("steps.csv"));
    assert_eq!(rows.len(), 20);
    for c in [
        "gait",
        "single_support_time_s",
        "double_support_time_s",
        "flight_time_s",
        "step_length_m",
        "mean_speed_m_s",
        "peak_force_n",
        "peak_vertical_force_n",
        "vlo_height_m",
    ] {
        assert!(head.iter().any(|h| h == c), "{c} not in {head:?}");
    }
    assert!(column(&head, &rows, "gait").iter().all(|g| *g == "walking"));
    for (ds, fl) in column(&head, &rows, "double_support_time_s")
        .iter()
        .zip(column(&head, &rows, "flight_time_s"))
    {
        assert!(ds.parse::<f64>().unwrap() > 0.1 && fl.parse::<f64>().unwrap() == 0.0);
    }
    // The speed of the scenario's gait: 1.13 to 1.15 m/s.
    for v in column(&head, &rows, "mean_speed_m_s") {
        let v: f64 = v.parse().unwrap();
        assert!((1.12..1.16).contains(&v), "{v}");
    }
    let (thead, trows) = csv(&w.join("trajectory.csv"));
    for c in ["leg1_force_n", "leg2_force_n", "grf_y_n", "phase"] {
        assert!(thead.iter().any(|h| h == c), "{c}");
    }
    let phases: std::collections::BTreeSet<&str> =
        column(&thead, &trows, "phase").into_iter().collect();
    assert_eq!(
        phases,
        ["double_support", "single_support"].into_iter().collect()
    );
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(w.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["model"], "bipedal");
    assert_eq!(s["outcome"], "completed");
    assert_eq!(s["gaits"]["walking"], 20);
    assert!(s["max_energy_drift"].as_f64().unwrap() < 1e-9);
    for f in ["trajectory", "forces", "ground_force"] {
        assert!(w.join(format!("{f}.png")).is_file(), "{f}");
    }
}

#[test]
fn fixed_points_give_the_walking_gait_at_the_vlo_with_its_eigenvalues() {
    let text = ok(&["fixed-points", WALKING, "--json"]);
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let fps = v["full_state_fixed_points"].as_array().unwrap();
    assert_eq!(fps.len(), 1, "{text}");
    let p = &fps[0];
    for key in [
        "section",
        "height_m",
        "vertical_speed_m_s",
        "forward_speed_m_s",
        "eigenvalues",
        "stable",
        "gait",
        "step_length_m",
        "mean_speed_m_s",
    ] {
        assert!(!p[key].is_null(), "{key}: {p}");
    }
    assert_eq!(p["section"], "vlo");
    assert_eq!(p["gait"], "walking");
    assert_eq!(p["stable"], true);
    assert!(
        (p["height_m"].as_f64().unwrap() - 0.978217).abs() < 1e-5,
        "{p}"
    );
    assert!(p["vertical_speed_m_s"].as_f64().unwrap().abs() < 1e-8);
    let e = &p["eigenvalues"];
    let (re, im) = (e[0][0].as_f64().unwrap(), e[0][1].as_f64().unwrap());
    assert!(
        (re - 0.83073).abs() < 1e-4 && (im.abs() - 0.23249).abs() < 1e-4,
        "{e}"
    );

    // Grounded running: the body lowest at the VLO, a stable gait beside an unstable walk.
    let text = ok(&["fixed-points", GROUNDED, "--json"]);
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let gaits: Vec<(&str, bool)> = v["full_state_fixed_points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p["gait"].as_str().unwrap(), p["stable"].as_bool().unwrap()))
        .collect();
    assert_eq!(gaits, [("grounded_running", true), ("walking", false)]);

    // A running gait is given at the apex, its energy eigenvalue neutral.
    let text = ok(&[
        "fixed-points",
        WALKING,
        "--json",
        "--set",
        "leg.k_kn_per_m=20",
        "--set",
        "leg.alpha0_deg=68",
        "--set",
        "start.vlo_height_m=0.95",
        "--set",
        "start.vlo_speed_m_s=5",
    ]);
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let running: Vec<&serde_json::Value> = v["full_state_fixed_points"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p["gait"] == "running")
        .collect();
    assert!(!running.is_empty(), "{text}");
    for p in running {
        assert_eq!(p["section"], "apex");
        assert_eq!(p["vertical_speed_m_s"].as_f64(), Some(0.0));
        assert!(!p["neutral_eigenvalue"].is_null(), "{p}");
    }
}

#[test]
fn stability_charts_walking_and_running_over_k_and_energy() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    ok(&[
        "stability",
        WALKING,
        "--k-kn",
        "8:20:7",
        "--alpha0-deg",
        "64:74:6",
        "--out",
        out,
    ]);
    let (head, rows) = csv(&dir.path().join("walking/stability_bipedal.csv"));
    assert_eq!(rows.len(), 42);
    let stable_walks = rows
        .iter()
        .filter(|r| {
            column(&head, std::slice::from_ref(*r), "stable")[0] == "true"
                && column(&head, std::slice::from_ref(*r), "gait")[0] == "walking"
        })
        .count();
    assert!(stable_walks >= 5, "{stable_walks}");
    assert!(dir.path().join("walking/stability_bipedal.png").is_file());
    // Over energy at 20 kN/m: walking at low energy, running at high.
    let text = ok(&[
        "stability",
        WALKING,
        "--set",
        "leg.k_kn_per_m=20",
        "--energy-j",
        "800:1900:12",
        "--alpha0-deg",
        "66:72:4",
        "--out",
        out,
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["x_axis"], "energy_j");
    assert!(
        v["stable_cells"]["running"].as_u64().unwrap() >= 3,
        "{text}"
    );
}

#[test]
fn sweep_continuation_and_basin_of_the_walking_gait() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    ok(&[
        "sweep",
        WALKING,
        "--axis",
        "leg.k_kn_per_m=10:16:4",
        "--axis",
        "leg.alpha0_deg=68:70:2",
        "--criterion",
        "full-state",
        "--out",
        out,
    ]);
    let (head, rows) = csv(&dir.path().join("walking/sweep_bipedal.csv"));
    assert_eq!(rows.len(), 8);
    assert!(head.iter().any(|h| h == "gait") && head.iter().any(|h| h == "energy_j"));
    let e = input_error(&[
        "sweep",
        WALKING,
        "--axis",
        "leg.k_kn_per_m=10:16:4",
        "--criterion",
        "steps",
    ]);
    assert!(e.contains("use --criterion full-state"), "{e}");

    // The Neimark-Sacker crossing of the walking branch in stiffness.
    let text = ok(&[
        "continuation",
        WALKING,
        "--param",
        "k-kn",
        "--from",
        "10",
        "--to",
        "20",
        "--out",
        out,
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let ns: Vec<f64> = v["events"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["kind"] == "neimark_sacker")
        .map(|e| e["param"].as_f64().unwrap())
        .collect();
    assert_eq!(ns.len(), 1, "{text}");
    assert!((ns[0] - 16.364).abs() < 0.01, "{ns:?}");
    // Over 10 to 30 kN/m the branch passes every kind of event once, and turns back onto
    // itself at the fold at 29.01 kN/m without reporting its events again. The fold at
    // 13.16 kN/m is where asymmetric gaits branch off the symmetric one (an eigenvalue +1):
    // a scan of the symmetric gait's eigenvalues at the family's energy puts it at 13.1615.
    let text = ok(&[
        "continuation",
        WALKING,
        "--param",
        "k-kn",
        "--from",
        "10",
        "--to",
        "30",
        "--out",
        out,
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let events: Vec<(&str, f64)> = v["events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| (e["kind"].as_str().unwrap(), e["param"].as_f64().unwrap()))
        .collect();
    let kinds: Vec<&str> = events.iter().map(|e| e.0).collect();
    assert_eq!(
        kinds,
        ["fold", "neimark_sacker", "flip", "flip", "fold"],
        "{text}"
    );
    assert!((events[0].1 - 13.1615).abs() < 2e-3, "{events:?}");
    for p in ["alpha0-deg", "energy-j"] {
        let (from, to) = if p == "energy-j" {
            ("800", "840")
        } else {
            ("66", "74")
        };
        let text = ok(&[
            "continuation",
            WALKING,
            "--param",
            p,
            "--from",
            from,
            "--to",
            to,
            "--out",
            out,
            "--json",
        ]);
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert!(v["branches"].as_u64().unwrap() >= 1, "{p}: {text}");
    }

    let text = ok(&["basin", WALKING, "--out", out, "--json"]);
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["section"], "vlo");
    assert!(v["outcomes"]["converged"].as_u64().unwrap() > 100, "{text}");
    assert!((v["gait_vlo_height_m"].as_f64().unwrap() - 0.978217).abs() < 1e-5);
}
