//! The leg force laws from the command line: `leg.law` and its keys in scenarios, their
//! errors, the closed forms refused for other legs, and every analysis with the segmented and
//! the table leg.

mod common;
use common::{hopsim, repo};
use std::path::Path;

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

const BODY: &str = "[body]\nmass_kg = 80.0\nleg_length_m = 1.0\n";
const START: &str = "[start]\napex_height_m = 1.0\napex_speed_m_s = 5.0\n";

fn scenario(leg: &str) -> String {
    format!("{BODY}\n[leg]\nk_kn_per_m = 20.0\nalpha0_deg = 62.0\n{leg}\n{START}")
}

/// The error of a command that must fail as bad input (exit status 2).
fn input_error(args: &[&str]) -> String {
    let out = hopsim().args(args).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {out:?}");
    String::from_utf8(out.stderr).unwrap()
}

#[test]
fn bad_law_keys_name_the_file_the_key_and_what_was_expected() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "law = \"springy\"",
            "leg.law: expected one of \"linear\", \"segmented\", \"table\"",
        ),
        (
            "law = \"segmented\"\nknee_rest_deg = 180.0",
            "leg.knee_rest_deg: the knee must be bent at rest: an angle between 0 and 180 degrees",
        ),
        (
            "knee_rest_deg = 150.0",
            "leg.knee_rest_deg: applies only to leg.law = \"segmented\" (the law is \"linear\")",
        ),
        (
            "law = \"table\"",
            "leg.force_table: missing; leg.law = \"table\" needs it",
        ),
        (
            "law = \"table\"\nforce_table = [[0.0, 0.0], [0.05, 1000.0], [0.04, 2000.0]]",
            "leg.force_table: point 3 must have a larger compression and a larger force than point 2",
        ),
        (
            "law = \"table\"\nforce_table = [[0.01, 0.0], [0.2, 4000.0]]",
            "leg.force_table: the first point must be [0, 0]",
        ),
        (
            "law = \"table\"\nforce_table = [[0.0, 0.0], [0.05, 1000.0]]",
            "leg.force_table: the last compression must reach 10 % of the leg length (0.1 m",
        ),
        (
            "force_table = [[0.0, 0.0], [0.2, 4000.0]]",
            "leg.force_table: applies only to leg.law = \"table\"",
        ),
        (
            "law = \"segmented\"\n[simulation]\ndynamics = \"geyer\"",
            "leg.law: leg.law = \"segmented\" needs a stance that integrates the leg's force (simulation.dynamics = \"numerical\")",
        ),
    ];
    for (i, (leg, want)) in cases.iter().enumerate() {
        let text = if let Some((leg, sim)) = leg.split_once("\n[simulation]") {
            format!("{}\n[simulation]{sim}\n", scenario(leg))
        } else {
            scenario(leg)
        };
        let f = write(dir.path(), &format!("s{i}.toml"), &text);
        let err = input_error(&[
            "run",
            f.to_str().unwrap(),
            "--no-plots",
            "--out",
            "/dev/null",
        ]);
        assert!(err.contains(want), "{leg}:\n{err}\nwanted: {want}");
        assert!(err.contains(&format!("s{i}.toml")), "{err}");
    }
}

#[test]
fn a_closed_form_named_for_another_leg_is_an_input_error_and_all_means_those_that_apply() {
    let s = repo("scenarios/segmented_leg.toml");
    let s = s.to_str().unwrap();
    let err = input_error(&["fixed-points", s, "--dynamics", "approximate"]);
    assert!(
        err.contains("--dynamics")
            && err.contains("leg.law = \"segmented\"")
            && err.contains("\"approximate\""),
        "{err}"
    );
    let out = hopsim()
        .args(["fixed-points", s, "--dynamics", "all", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{out:?}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let list = v.as_array().map_or_else(|| vec![v.clone()], |a| a.clone());
    assert_eq!(list.len(), 1, "{v}");
    let err = input_error(&["validity", s, "--out", "/dev/null", "--quiet"]);
    assert!(
        err.contains("validity compares the closed-form stances"),
        "{err}"
    );
}

#[test]
fn a_segmented_run_writes_the_knee_angle_and_matches_the_peer() {
    let dir = tempfile::tempdir().unwrap();
    let s = repo("scenarios/segmented_leg.toml");
    let out = hopsim()
        .args(["run", s.to_str().unwrap(), "--no-plots", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(out.status.success(), "{out:?}");
    let run = dir.path().join("segmented_leg");
    let traj = std::fs::read_to_string(run.join("trajectory.csv")).unwrap();
    let header: Vec<&str> = traj.lines().next().unwrap().split(',').collect();
    assert_eq!(header.last(), Some(&"knee_angle_deg"));
    let knee: Vec<f64> = traj
        .lines()
        .skip(1)
        .map(|l| l.rsplit(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(knee[0], 170.0);
    let least = knee.iter().cloned().fold(f64::INFINITY, f64::min);
    // vibly's nslip: the least knee angle of the first stance is 104.2635 deg.
    assert!((least - 104.2635).abs() < 0.1, "{least}");
    // The first step's apex as vibly's nslip has it: 0.982491992016 m, 5.03423351829 m/s.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).unwrap()).unwrap();
    let step = &summary["steps"][0];
    assert!((step["apex_height_m"].as_f64().unwrap() - 0.982491992016).abs() < 1e-8);
    assert!((step["apex_speed_m_s"].as_f64().unwrap() - 5.03423351829).abs() < 1e-8);
    // The linear leg's trajectory has no knee column.
    let lin = hopsim()
        .args([
            "run",
            s.to_str().unwrap(),
            "--no-plots",
            "--set",
            "leg.law=linear",
            "--out",
        ])
        .arg(dir.path().join("lin"))
        .output()
        .unwrap();
    assert!(lin.status.success(), "{lin:?}");
    let traj =
        std::fs::read_to_string(dir.path().join("lin/segmented_leg/trajectory.csv")).unwrap();
    assert!(!traj.lines().next().unwrap().contains("knee"));
}

#[test]
fn a_table_leg_runs_through_the_analyses_and_equals_the_linear_leg_it_samples() {
    let dir = tempfile::tempdir().unwrap();
    // 20 kN/m sampled every 2 cm to 40 cm.
    let rows: Vec<String> = (0..=20)
        .map(|i| format!("[{}, {}]", 0.02 * i as f64, 400.0 * i as f64))
        .collect();
    let table = scenario(&format!(
        "law = \"table\"\nforce_table = [{}]",
        rows.join(", ")
    ));
    let t = write(dir.path(), "table.toml", &table);
    let l = write(dir.path(), "linear.toml", &scenario(""));
    let fp = |f: &Path| {
        let out = hopsim()
            .args(["fixed-points", f.to_str().unwrap(), "--json"])
            .output()
            .unwrap();
        assert!(out.status.success(), "{out:?}");
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()
    };
    let (a, b) = (fp(&t), fp(&l));
    let pa = a["fixed_points"].as_array().unwrap();
    let pb = b["fixed_points"].as_array().unwrap();
    assert_eq!(pa.len(), pb.len());
    for (p, q) in pa.iter().zip(pb) {
        let (x, y) = (
            p["apex_height_m"].as_f64().unwrap(),
            q["apex_height_m"].as_f64().unwrap(),
        );
        assert!((x - y).abs() < 1e-6, "{x} {y}");
    }
    // Stability, sweep over the knee angle of a segmented leg, return map, basin: each runs.
    let seg = repo("scenarios/segmented_leg.toml");
    let seg = seg.to_str().unwrap();
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    for args in [
        vec![
            "stability",
            seg,
            "--k-kn",
            "15:25:3",
            "--alpha0-deg",
            "60:66:3",
            "--quiet",
            "--no-plots",
            "--out",
            out,
        ],
        vec![
            "sweep",
            seg,
            "--axis",
            "leg.knee_rest_deg=150:175:3",
            "--criterion",
            "fixed-points",
            "--quiet",
            "--out",
            out,
        ],
        vec![
            "return-map",
            t.to_str().unwrap(),
            "--no-plots",
            "--out",
            out,
        ],
        vec![
            "basin",
            seg,
            "--heights",
            "0.95:1.1:3",
            "--speeds",
            "4.5:5.5:3",
            "--quiet",
            "--no-plots",
            "--out",
            out,
        ],
    ] {
        let o = hopsim().args(&args).output().unwrap();
        assert!(o.status.success(), "{args:?}: {o:?}");
    }
    let sweep =
        std::fs::read_to_string(dir.path().join("out/segmented_leg/sweep_numerical.csv")).unwrap();
    assert_eq!(sweep.lines().count(), 4, "{sweep}");
    assert!(
        sweep.lines().skip(1).all(|l| l.contains(",true,")),
        "{sweep}"
    );
}

#[test]
fn a_sweep_takes_the_law_as_an_axis_of_names() {
    let dir = tempfile::tempdir().unwrap();
    let s = repo("scenarios/segmented_leg.toml");
    let o = hopsim()
        .args([
            "sweep",
            s.to_str().unwrap(),
            "--axis",
            "leg.law=linear,segmented",
            "--axis",
        ])
        .args([
            "leg.alpha0_deg=60:64:3",
            "--criterion",
            "fixed-points",
            "--quiet",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{o:?}");
    let csv =
        std::fs::read_to_string(dir.path().join("segmented_leg/sweep_numerical.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(rows[0][..2], ["leg.law", "leg.alpha0_deg"]);
    let laws: Vec<&str> = rows[1..].iter().map(|r| r[0]).collect();
    assert_eq!(
        laws,
        ["linear"; 3]
            .iter()
            .chain(&["segmented"; 3])
            .copied()
            .collect::<Vec<_>>()
    );
    // At 5 m/s the linear leg is stable at none of 60, 62, 64 deg; the segmented at all.
    let col = rows[0].iter().position(|c| *c == "stable").unwrap();
    let stable: Vec<&str> = rows[1..].iter().map(|r| r[col]).collect();
    assert_eq!(
        stable,
        ["false", "false", "false", "true", "true", "true"],
        "{csv}"
    );
    // A name that is no law makes its cells invalid, with the reason; an empty name is an
    // input error.
    let o = hopsim()
        .args([
            "sweep",
            s.to_str().unwrap(),
            "--axis",
            "leg.law=linear,springy",
            "--criterion",
        ])
        .args(["fixed-points", "--quiet", "--out"])
        .arg(dir.path().join("b"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{o:?}");
    let csv =
        std::fs::read_to_string(dir.path().join("b/segmented_leg/sweep_numerical.csv")).unwrap();
    assert!(
        csv.contains("springy") && csv.contains("expected one of"),
        "{csv}"
    );
    let err = input_error(&[
        "sweep",
        s.to_str().unwrap(),
        "--axis",
        "leg.law=linear,",
        "--criterion",
        "steps",
    ]);
    assert!(
        err.contains("leg.law takes names: expected leg.law=NAME,NAME,..."),
        "{err}"
    );
}

#[test]
fn solve_finds_the_symmetric_scale_of_a_segmented_leg() {
    let out = hopsim()
        .args([
            "solve", "--vx", "1.6", "--vy", "0.245", "--alpha", "0.5", "--law",
        ])
        .args(["segmented", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{out:?}");
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let k = r["k_star"].as_f64().unwrap();
    // A stiffer secant than the linear leg's 15.49: the segmented leg is soft when bent.
    assert!((k - 18.924116).abs() < 1e-5, "{k}");
    // Symmetric: the lift-off velocity mirrors the touchdown's.
    assert!((r["lift_off_vx"].as_f64().unwrap() - 1.6).abs() < 1e-9);
    assert!((r["lift_off_vy"].as_f64().unwrap() - 0.245).abs() < 1e-9);
    assert!(r["k_tilde"].is_null() && r["k_tilde_star"].is_null());
    let err = input_error(&[
        "solve",
        "--vx",
        "1.6",
        "--vy",
        "0.245",
        "--alpha",
        "0.5",
        "--knee-rest-deg",
        "150",
    ]);
    assert!(
        err.contains("--knee-rest-deg: applies only to --law segmented"),
        "{err}"
    );
    let err = input_error(&[
        "solve",
        "--vx",
        "1.6",
        "--vy",
        "0.245",
        "--alpha",
        "0.5",
        "--law",
        "segmented",
        "--dynamics",
        "geyer",
    ]);
    assert!(err.contains("derived for the linear leg only"), "{err}");
}

/// The files of a folder without shard parts and manifests, with their bytes.
fn folder(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| !p.to_string_lossy().contains(".part-") && p.is_file())
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read(&p).unwrap())
        })
        .collect();
    v.sort();
    v
}

#[test]
fn a_segmented_leg_takes_shards_policies_and_terrain() {
    let dir = tempfile::tempdir().unwrap();
    let s = repo("scenarios/segmented_leg.toml");
    let s = s.to_str().unwrap();
    let args = |out: &Path| -> Vec<String> {
        [
            "stability",
            s,
            "--k-kn",
            "15:25:4",
            "--alpha0-deg",
            "56:70:5",
            "--criterion",
            "both",
            "--steps",
            "10",
            "--quiet",
            "--no-plots",
            "--out",
        ]
        .iter()
        .map(|a| a.to_string())
        .chain([out.to_str().unwrap().to_string()])
        .collect()
    };
    let whole = dir.path().join("whole");
    assert!(hopsim()
        .args(args(&whole))
        .output()
        .unwrap()
        .status
        .success());
    let parts = dir.path().join("parts");
    for shard in ["2/2", "1/2"] {
        let o = hopsim()
            .args(args(&parts))
            .args(["--shard", shard])
            .output()
            .unwrap();
        assert!(o.status.success(), "{o:?}");
    }
    let merged = parts.join("segmented_leg");
    let o = hopsim().arg("merge").arg(&merged).output().unwrap();
    assert!(o.status.success(), "{o:?}");
    let (a, b) = (folder(&whole.join("segmented_leg")), folder(&merged));
    assert!(!a.is_empty());
    assert_eq!(
        a.iter().map(|f| &f.0).collect::<Vec<_>>(),
        b.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    for (x, y) in a.iter().zip(&b) {
        assert!(x.1 == y.1, "{} differs from the unsharded run's", x.0);
    }
    // Swing-leg retraction and a step in the ground: the run completes, and the step moves
    // the apex heights.
    let run = |sets: &[&str], out: &str| -> serde_json::Value {
        let mut c = hopsim();
        c.args(["run", s, "--no-plots", "--json", "--out"])
            .arg(dir.path().join(out));
        for set in sets {
            c.args(["--set", set]);
        }
        let o = c.output().unwrap();
        assert!(o.status.success(), "{o:?}");
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let plain = run(&[], "plain");
    let retracted = run(&["leg.policy=retraction", "leg.retraction_deg_s=30"], "r");
    assert_eq!(retracted["outcome"], "completed", "{retracted}");
    assert_eq!(retracted["leg_law"], "segmented (knee at rest 170 deg)");
    let stepped = run(&["terrain.profile=[0.0, -0.02, 0.0]"], "t");
    let h = |v: &serde_json::Value, i: usize| v["steps"][i]["apex_height_m"].as_f64().unwrap();
    assert_eq!(h(&plain, 0), h(&stepped, 0));
    assert!((h(&plain, 1) - h(&stepped, 1)).abs() > 1e-3, "{stepped}");
}
