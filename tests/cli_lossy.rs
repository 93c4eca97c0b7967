//! The legs that lose and gain energy from the command line: their keys and errors, the energy
//! flow in `steps.csv` and the summary, and every analysis in two dimensions (fixed points of
//! the full-state map, its vector field, its continuation, the chart of runs, the viability
//! kernel over the (height, speed) plane and its sweep).

mod common;
use common::{hopsim, json, repo};
use std::path::Path;

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// The error of a command that must fail as bad input (exit status 2).
fn input_error(args: &[&str]) -> String {
    let out = hopsim().args(args).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {out:?}");
    String::from_utf8(out.stderr).unwrap()
}

const GUINEAFOWL: &str = "scenarios/guineafowl_daslip.toml";
const ROBOT: &str = "scenarios/lossy_robot.toml";

fn scenario(leg: &str) -> String {
    format!(
        "[body]\nmass_kg = 20.0\nleg_length_m = 0.6\n\n[leg]\nalpha_deg = 20.0\n{leg}\n\n\
         [start]\napex_height_m = 0.6\napex_speed_m_s = 3.0\n"
    )
}

#[test]
fn bad_lossy_keys_name_the_file_the_key_and_what_was_expected() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "law = \"daslip\"\nk_kn_per_m = 8.0",
            "leg.damping_s: missing; leg.law = \"daslip\" needs it",
        ),
        (
            "law = \"daslip\"\nk_kn_per_m = 8.0\ndamping_s = 0.1\nactuator_fraction = 1.2",
            "leg.actuator_fraction: the actuator's fraction of the leg must be between 0 and 1",
        ),
        (
            "law = \"daslip\"\nstiffness = \"symmetric\"\ndamping_s = 0.1",
            "leg.stiffness: leg.law = \"daslip\" replays the nominal gait at the leg's stiffness",
        ),
        (
            "law = \"daslip\"\nk_kn_per_m = 8.0\ndamping_s = 0.1\n[leg.nominal]\napex_height_m = 0.5",
            "leg.nominal.apex_height_m: the nominal apex (0.5 m) must be above the touchdown height",
        ),
        (
            "k_kn_per_m = 8.0\ndamping_s = 0.1",
            "leg.damping_s: applies only to leg.law = \"daslip\" (the law is \"linear\")",
        ),
        (
            "law = \"damped\"\nk_kn_per_m = 8.0",
            "leg.damping_n_s_per_m: missing; leg.law = \"damped\" needs it",
        ),
        (
            "law = \"damped\"\nk_kn_per_m = 8.0\ndamping_n_s_per_m = 20.0\nthrust_m = 0.7",
            "leg.thrust_m: the thrust must be at least 0 and less than the leg length (0.6 m)",
        ),
        (
            "law = \"damped\"\nstiffness = \"symmetric\"\ndamping_n_s_per_m = 20.0",
            "leg.stiffness: leg.law = \"damped\" loses and gains energy and has no symmetric stance",
        ),
        (
            "law = \"damped\"\nk_kn_per_m = 8.0\ndamping_n_s_per_m = 20.0\ndamping_s = 0.1",
            "leg.damping_s: applies only to leg.law = \"daslip\" (the law is \"damped\")",
        ),
    ];
    for (i, (leg, says)) in cases.iter().enumerate() {
        let path = write(dir.path(), &format!("s{i}.toml"), &scenario(leg));
        let p = path.to_str().unwrap();
        let err = input_error(&["run", p, "--out", dir.path().to_str().unwrap()]);
        assert!(err.contains(p), "{leg}: {err}");
        assert!(err.contains(says), "{leg}:\n{err}\nwanted: {says}");
    }
    // The closed forms are the linear leg's.
    let err = input_error(&["run", GUINEAFOWL, "--set", "simulation.dynamics=geyer"]);
    assert!(err.contains("leg.law = \"daslip\""), "{err}");
    // solve finds symmetric stances, which these legs have none of.
    let err = input_error(&[
        "solve", "--vx", "1.6", "--vy", "0.3", "--alpha", "0.4", "--law", "damped",
    ]);
    assert!(err.contains("no symmetric stance"), "{err}");
}

#[test]
fn a_run_reports_the_energy_flow_of_every_step() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    // Off the balanced gaits, so that the energy changes.
    for (s, name, set, law) in [
        (
            GUINEAFOWL,
            "guineafowl_daslip",
            "leg.nominal.apex_height_m=0.2",
            "daslip",
        ),
        (ROBOT, "lossy_robot", "start.apex_height_m=0.6", "damped"),
    ] {
        let st = hopsim()
            .args(["run", s, "--out", out, "--no-plots", "--set", set])
            .output()
            .unwrap();
        assert!(st.status.success(), "{st:?}");
        let text = std::fs::read_to_string(dir.path().join(name).join("steps.csv")).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = |c: &str| {
            header
                .iter()
                .position(|h| *h == c)
                .unwrap_or_else(|| panic!("{c}"))
        };
        let (d, a, e, drift) = (
            col("damper_work_j"),
            col("actuator_work_j"),
            col("energy_change_j"),
            col("energy_drift"),
        );
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.path().join(name).join("summary.json")).unwrap(),
        )
        .unwrap();
        let energy = summary["system_energy_j"].as_f64().unwrap();
        let mut total = 0.0;
        for line in lines {
            let v: Vec<f64> = line
                .split(',')
                .map(|x| x.parse().unwrap_or(f64::NAN))
                .collect();
            assert!(v[d] <= 0.0, "{name}: damper work {}", v[d]);
            assert!(
                (v[e] - v[d] - v[a]).abs() < 1e-9 * energy,
                "{name}: {} != {} + {}",
                v[e],
                v[d],
                v[a]
            );
            assert!(v[drift].abs() < 1e-9);
            total += v[e];
        }
        let s_total = summary["energy_change_j"].as_f64().unwrap();
        assert!(
            (s_total - total).abs() < 1e-9 * energy,
            "{s_total} against {total}"
        );
        assert!(
            summary["leg_law"].as_str().unwrap().starts_with(law),
            "{summary}"
        );
        assert!(
            total.abs() > 1e-6 * energy,
            "{name}: the energy changes: {total}"
        );
    }
    // An elastic leg's outputs have none of these columns.
    let st = hopsim()
        .args([
            "run",
            "scenarios/seyfarth2002.toml",
            "--out",
            out,
            "--no-plots",
        ])
        .output()
        .unwrap();
    assert!(st.status.success());
    let text = std::fs::read_to_string(dir.path().join("seyfarth2002").join("steps.csv")).unwrap();
    assert!(!text.lines().next().unwrap().contains("damper_work_j"));
}

#[test]
fn fixed_points_of_a_lossy_leg_are_the_full_state_map_s() {
    let v = json(&["fixed-points", ROBOT, "--json"]);
    assert!(
        v["note"].as_str().unwrap().contains("full-state map"),
        "{v}"
    );
    let fps = v["full_state_fixed_points"].as_array().unwrap();
    let p = fps
        .iter()
        .find(|p| (p["apex_height_m"].as_f64().unwrap() - 0.5734480062005104).abs() < 1e-6)
        .expect("the balanced gait");
    assert!((p["apex_speed_m_s"].as_f64().unwrap() - 3.133669758786414).abs() < 1e-6);
    let ev = p["eigenvalues"][0][0].as_f64().unwrap();
    assert!((ev - 1.0349).abs() < 1e-3, "{ev}");
    let out = hopsim().args(["fixed-points", ROBOT]).output().unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("note: the leg loses and gains energy"),
        "{text}"
    );
    assert!(text.contains("full-state map:"), "{text}");
}

#[test]
fn the_return_map_continuation_and_basin_of_a_lossy_leg_are_two_dimensional() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let r = json(&["return-map", ROBOT, "--out", out, "--no-plots", "--json"]);
    assert_eq!(r["points"], 441);
    let csv = std::fs::read_to_string(
        dir.path()
            .join("lossy_robot")
            .join("return_map_full_state.csv"),
    )
    .unwrap();
    assert!(csv.starts_with(
        "apex_height_m,apex_speed_m_s,next_apex_height_m,next_apex_speed_m_s,failure"
    ));
    assert_eq!(csv.lines().count(), 442);
    // The continuation in the angle finds the fold where the balanced branch turns.
    let c = json(&[
        "continuation",
        ROBOT,
        "--param",
        "alpha0-deg",
        "--from",
        "62",
        "--to",
        "75",
        "--out",
        out,
        "--no-plots",
        "--json",
    ]);
    assert!(c["note"].as_str().unwrap().contains("full-state map"));
    let kinds: Vec<&str> = c["events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["kind"].as_str().unwrap())
        .collect();
    assert!(kinds.contains(&"fold"), "{kinds:?}");
    assert!(!c["branches"].as_array().unwrap().is_empty());
    let err = input_error(&[
        "continuation",
        ROBOT,
        "--param",
        "apex-speed",
        "--from",
        "2",
        "--to",
        "4",
        "--out",
        out,
    ]);
    assert!(err.contains("full-state map"), "{err}");
    // The chart of runs, without a basin on one energy level.
    let b = hopsim()
        .args([
            "basin",
            ROBOT,
            "--heights",
            "0.57:0.65:5",
            "--speeds",
            "2.8:3.4:5",
            "--out",
            out,
            "--no-plots",
            "--quiet",
        ])
        .output()
        .unwrap();
    assert!(b.status.success(), "{b:?}");
    assert!(String::from_utf8(b.stdout)
        .unwrap()
        .contains("no energy level has a basin"));
}

#[test]
fn viability_in_the_plane_and_its_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let grid = [
        "--heights",
        "0.15:0.35:17",
        "--speeds",
        "1:5:17",
        "--alpha-deg",
        "10:60:17",
    ];
    let v = json(
        &[
            &[
                "viability",
                GUINEAFOWL,
                "--sweep",
                "none",
                "--out",
                out,
                "--no-plots",
                "--json",
                "--quiet",
            ][..],
            &grid[..],
        ]
        .concat(),
    );
    assert_eq!(v["pairs"], 17 * 17 * 17);
    let viable = v["viable_pairs"].as_u64().unwrap();
    assert!(viable > 0, "{v}");
    let folder = dir.path().join("guineafowl_daslip");
    let pairs = std::fs::read_to_string(folder.join("viability.csv")).unwrap();
    assert!(pairs
        .starts_with("height_m,speed_m_s,alpha_deg,failed,next_height_m,next_speed_m_s,viable\n"));
    assert_eq!(pairs.lines().count(), 1 + 17 * 17 * 17);
    assert_eq!(
        pairs.lines().filter(|l| l.ends_with(",true")).count() as u64,
        viable
    );
    let measure = std::fs::read_to_string(folder.join("measure.csv")).unwrap();
    assert_eq!(measure.lines().count(), 1 + 17 * 17);
    // The sweep: one kernel per value, the first of them the one above.
    let s = json(
        &[
            &[
                "viability",
                GUINEAFOWL,
                "--sweep",
                "leg.damping_s=0.1,0.02:0.04:2",
                "--out",
                out,
                "--no-plots",
                "--json",
                "--quiet",
            ][..],
            &grid[..],
        ]
        .concat(),
    );
    assert_eq!(s["values"], serde_json::json!([0.1, 0.02, 0.04]));
    assert_eq!(s["kernels"][0]["viable_pairs"].as_u64().unwrap(), viable);
    let table = std::fs::read_to_string(folder.join("sweep.csv")).unwrap();
    assert!(table.starts_with(
        "leg.damping_s,mean_measure,viable_states,viable_pairs,failed_pairs,states,pairs\n"
    ));
    assert_eq!(table.lines().count(), 4);
    // Errors: a lossy leg's kernel is over the plane; both axes; the sweep's key.
    let err = input_error(&["viability", ROBOT, "--alpha-deg", "10:30:5", "--out", out]);
    assert!(
        err.contains("give --heights A:B:N (m) and --speeds A:B:N"),
        "{err}"
    );
    let err = input_error(&["viability", ROBOT, "--heights", "0.1:0.3:5", "--out", out]);
    assert!(err.contains("needs --speeds"), "{err}");
    let err = input_error(&[
        "viability",
        GUINEAFOWL,
        "--sweep",
        "leg.dampign_s=0.1",
        "--out",
        out,
    ]);
    assert!(
        err.contains("\"leg.dampign_s\" is not a scenario key"),
        "{err}"
    );
    let err = input_error(&[
        "viability",
        GUINEAFOWL,
        "--sweep",
        "leg.damping_s=0.1,x",
        "--out",
        out,
    ]);
    assert!(
        err.contains("\"x\" is not a number or a range A:B:N"),
        "{err}"
    );
    let err = input_error(&[
        "viability",
        GUINEAFOWL,
        "--sweep",
        "leg.damping_s=-0.1",
        "--out",
        out,
        "--quiet",
    ]);
    assert!(err.contains("leg.damping_s"), "{err}");
    // The shipped grid is the damping study's.
    let s = hopsim::scenario::Scenario::from_file(&repo(GUINEAFOWL)).unwrap();
    let g = s.viability.unwrap();
    let (h, sp, a) = (g.heights_m.unwrap(), g.speeds_m_s.unwrap(), g.alpha_deg);
    assert_eq!((h.from, h.to, h.count), (0.05, 0.5, 91));
    assert_eq!((sp.from, sp.to, sp.count), (0.0, 10.0, 101));
    assert_eq!((a.from, a.to, a.count), (0.0, 90.0, 91));
    assert_eq!(
        g.sweep.as_deref(),
        Some("leg.damping_s=0.001,0.005,0.01:0.19:19")
    );
}
