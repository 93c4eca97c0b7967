//! `hopsim continuation`, `hopsim fixed-points --full-state` and `hopsim stability --criterion
//! min-speed|full-state` end to end: keys, files, columns, determinism, and bad arguments
//! (exit status 2, the flag named).

mod common;
use common::{hopsim, json, seyfarth, stdout_of};
use predicates::prelude::*;
use serde_json::Value;
use std::path::Path;

fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let h = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|x| x.unwrap().iter().map(String::from).collect())
        .collect();
    (h, rows)
}

/// Runs `hopsim` expecting exit status 2 and a message naming every one of `needles`.
fn rejects(args: &[&str], needles: &[&str]) {
    let out = hopsim()
        .args(args)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("panicked").not())
        .get_output()
        .clone();
    let err = String::from_utf8_lossy(&out.stderr);
    for n in needles {
        assert!(err.contains(n), "message lacks {n:?}:\n{err}");
    }
}

#[test]
fn continuation_in_speed_at_the_seyfarth_setting() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let v = json(&[
        "continuation",
        &seyfarth(),
        "--param",
        "apex-speed",
        "--from",
        "3",
        "--to",
        "8",
        "--out",
        out,
        "--json",
    ]);
    assert_eq!(v["param"], "apex-speed");
    let n = &v["dynamics"]["numerical"];
    let branches = n["branches"].as_array().unwrap();
    assert_eq!(branches.len(), 1);
    for p in branches[0]["points"].as_array().unwrap() {
        for key in ["param", "apex_height_m", "slope", "stable"] {
            assert!(p.get(key).is_some(), "{key} missing in {p}");
        }
    }
    // The stable band: a fold at 4.4602 m/s and a flip at 5.5031 m/s (1e-4 m/s).
    let events = n["events"].as_array().unwrap();
    let at = |kind: &str| {
        let e = events.iter().find(|e| e["kind"] == kind).unwrap();
        // e = y0 + v^2 / (2 g l0) at the start apex height of 1 m; in J with m g l0 = 784.8 J.
        let speed = e["param"].as_f64().unwrap();
        let energy = 1.0 + speed * speed / (2.0 * 9.81);
        assert!((e["energy"].as_f64().unwrap() - energy).abs() < 1e-12);
        assert!((e["energy_j"].as_f64().unwrap() - 784.8 * energy).abs() < 1e-9);
        speed
    };
    assert!((at("fold") - 4.4602).abs() < 1e-4);
    assert!((at("flip") - 5.5031).abs() < 1e-4);
    let range = n["stable_param_range"].as_array().unwrap();
    assert!(range[0].as_f64().unwrap() < 5.0 && range[1].as_f64().unwrap() > 5.0);

    let base = dir.path().join("seyfarth2002");
    let (h, rows) = read_csv(&base.join("continuation_numerical.csv"));
    assert_eq!(
        h,
        [
            "branch",
            "param",
            "apex_height_m",
            "apex_height",
            "slope",
            "stable",
            "event"
        ]
    );
    assert_eq!(rows.len(), branches[0]["points"].as_array().unwrap().len());
    assert_eq!(rows.iter().filter(|r| r[6] == "fold").count(), 1);
    assert_eq!(rows.iter().filter(|r| r[6] == "flip").count(), 1);
    for ext in ["png", "svg"] {
        assert!(base.join(format!("continuation.{ext}")).is_file());
    }
    let svg = std::fs::read_to_string(base.join("continuation.svg")).unwrap();
    assert!(svg.contains("start apex speed (m/s)") && svg.contains("fold (slope +1)"));

    // The printed summary names the events.
    let t = String::from_utf8(stdout_of(&[
        "continuation",
        &seyfarth(),
        "--param",
        "apex-speed",
        "--from",
        "3",
        "--to",
        "8",
        "--out",
        out,
        "--no-plots",
    ]))
    .unwrap();
    assert!(
        t.contains("fold") && t.contains("flip") && t.contains("4.460179"),
        "{t}"
    );
}

#[test]
fn continuation_with_every_dynamics_and_in_the_angle() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let v = json(&[
        "continuation",
        &seyfarth(),
        "--param",
        "alpha0-deg",
        "--from",
        "60",
        "--to",
        "76",
        "--dynamics",
        "all",
        "--out",
        out,
        "--no-plots",
        "--json",
    ]);
    let base = dir.path().join("seyfarth2002");
    for d in ["numerical", "approximate", "geyer", "asymptotic"] {
        assert!(v["dynamics"][d]["branches"].is_array(), "{d}");
        assert!(base.join(format!("continuation_{d}.csv")).is_file(), "{d}");
        // Only the speed sets the energy: no energy keys for an angle.
        for e in v["dynamics"][d]["events"].as_array().unwrap() {
            assert!(e.get("energy").is_none() && e.get("energy_j").is_none());
        }
    }
    assert!(!base.join("continuation.png").exists());
    // 68 deg is inside the numerical stable band.
    let r = v["dynamics"]["numerical"]["stable_param_range"]
        .as_array()
        .unwrap();
    assert!(r[0].as_f64().unwrap() < 68.0 && 68.0 < r[1].as_f64().unwrap());
}

#[test]
fn continuation_rejects_bad_arguments_naming_the_flag() {
    let s = seyfarth();
    let base = [
        "continuation",
        s.as_str(),
        "--out",
        "/tmp/unused-continuation",
    ];
    let with = |extra: &[&'static str]| {
        let mut a: Vec<&str> = base.to_vec();
        a.extend_from_slice(extra);
        a
    };
    rejects(
        &with(&["--param", "apex-speed", "--from", "5", "--to", "3"]),
        &["--to", "above --from"],
    );
    rejects(
        &with(&["--param", "apex-speed", "--from", "-1", "--to", "3"]),
        &["--from", "apex-speed"],
    );
    rejects(
        &with(&["--param", "alpha0-deg", "--from", "60", "--to", "95"]),
        &["--to", "(0, 90)"],
    );
    rejects(
        &with(&["--param", "speed", "--from", "1", "--to", "3"]),
        &["--param", "apex-speed"],
    );
    rejects(
        &with(&["--param", "K", "--from", "x", "--to", "3"]),
        &["--from"],
    );
    rejects(&with(&["--from", "1", "--to", "3"]), &["--param"]);
    rejects(
        &with(&[
            "--param",
            "K",
            "--from",
            "10",
            "--to",
            "30",
            "--dynamics",
            "fast",
        ]),
        &["--dynamics", "numerical"],
    );
    // --help lists the parameters with their meaning.
    let help = String::from_utf8(stdout_of(&["continuation", "--help"])).unwrap();
    for p in [
        "apex-speed",
        "alpha0-deg",
        "alpha-rad",
        "k-kn",
        "K",
        "--no-plots",
    ] {
        assert!(help.contains(p), "{p} not in --help:\n{help}");
    }
}

#[test]
fn fixed_points_full_state_adds_eigenvalues() {
    let v = json(&["fixed-points", &seyfarth(), "--full-state", "--json"]);
    let fps = v["full_state_fixed_points"].as_array().unwrap();
    assert_eq!(fps.len(), 2);
    for p in fps {
        for key in ["apex_height_m", "apex_speed_m_s", "eigenvalues", "stable"] {
            assert!(p.get(key).is_some(), "{key} missing in {p}");
        }
        let ev = p["eigenvalues"].as_array().unwrap();
        assert_eq!(ev.len(), 2);
        assert!(ev.iter().all(|e| e.as_array().unwrap().len() == 2));
    }
    // The stable one: eigenvalues 1 (energy) and the slope -0.1613 of P_e.
    let st = &fps[0];
    assert_eq!(st["stable"], true);
    assert!((st["apex_height_m"].as_f64().unwrap() - 0.9403).abs() < 1e-4);
    let ev: Vec<f64> = st["eigenvalues"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e[0].as_f64().unwrap())
        .collect();
    assert!(
        (ev[0] - 1.0).abs() < 1e-6 && (ev[1] + 0.1613).abs() < 1e-4,
        "{ev:?}"
    );
    assert_eq!(fps[1]["stable"], false);
    // Without the flag the report has no such key; the table gains a section with it.
    let plain = json(&["fixed-points", &seyfarth(), "--json"]);
    assert!(plain.get("full_state_fixed_points").is_none());
    let t = String::from_utf8(stdout_of(&["fixed-points", &seyfarth(), "--full-state"])).unwrap();
    assert!(
        t.contains("full-state map") && t.contains("(neutral)"),
        "{t}"
    );
}

/// `hopsim stability` on a small grid with `extra` into a fresh folder: the CSV of `d`, the
/// JSON summary and the folder.
fn stability_csv(extra: &[&str], threads: &str, d: &str) -> (Vec<u8>, Value, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let mut args = vec![
        "stability".to_string(),
        seyfarth(),
        "--out".into(),
        dir.path().to_str().unwrap().into(),
        "--quiet".into(),
        "--json".into(),
        "--k-kn".into(),
        "15:25:3".into(),
        "--alpha0-deg".into(),
        "64:70:3".into(),
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    let out = hopsim()
        .env("RAYON_NUM_THREADS", threads)
        .args(&args)
        .assert()
        .success()
        .get_output()
        .clone();
    let v = serde_json::from_slice(&out.stdout).unwrap();
    let csv = std::fs::read(dir.path().join(format!("seyfarth2002/stability_{d}.csv"))).unwrap();
    (csv, v, dir)
}

#[test]
fn stability_min_speed_columns_summary_and_threads() {
    let extra = [
        "--criterion",
        "min-speed",
        "--speed-range",
        "2:12",
        "--no-plots",
    ];
    let (one, v, _) = stability_csv(&extra, "1", "numerical");
    let (two, _, _) = stability_csv(&extra, "2", "numerical");
    assert!(one == two, "the CSV differs between 1 and 2 threads");
    let text = String::from_utf8(one).unwrap();
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let h: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    let i = h.iter().position(|c| c == "min_stable_speed_m_s").unwrap();
    assert_eq!(h[i + 1], "max_stable_speed_m_s");
    assert_eq!(h.last().unwrap(), "in_stable_region");
    // A cell is in the stable region exactly when it has a stable speed in the range.
    let rows: Vec<Vec<String>> = r
        .records()
        .map(|x| x.unwrap().iter().map(String::from).collect())
        .collect();
    assert_eq!(rows.len(), 9);
    for row in &rows {
        let (lo, hi) = (&row[i], &row[i + 1]);
        assert_eq!(lo.is_empty(), hi.is_empty());
        assert_eq!(row.last().unwrap() == "true", !lo.is_empty());
        if !lo.is_empty() {
            let (lo, hi): (f64, f64) = (lo.parse().unwrap(), hi.parse().unwrap());
            assert!((2.0..=12.0).contains(&lo) && lo <= hi && hi <= 12.0);
        }
    }
    let d = &v["dynamics"]["numerical"];
    assert!(d["min_speed"]["cells"].as_u64().unwrap() >= 3);
    assert_eq!(v["grid"]["speed_range_m_s"], serde_json::json!([2.0, 12.0]));
    assert!(d.get("full_state_cells").is_none());
}

#[test]
fn stability_full_state_columns_and_plots() {
    let (csv, v, dir) = stability_csv(
        &["--criterion", "full-state", "--dynamics", "all"],
        "2",
        "geyer",
    );
    let text = String::from_utf8(csv).unwrap();
    let header = text.lines().next().unwrap();
    assert!(header.ends_with(
        "full_state_fixed_points,full_state_apex_height_m,full_state_apex_speed_m_s,full_state_spectral_radius,full_state_stable,in_stable_region"
    ), "{header}");
    for d in ["numerical", "approximate", "geyer", "asymptotic"] {
        assert!(v["dynamics"][d]["full_state_cells"].is_u64(), "{d}");
    }
    let base = dir.path().join("seyfarth2002");
    for f in [
        "stability_geyer.png",
        "stability_geyer.svg",
        "stability_compare.png",
    ] {
        assert!(base.join(f).is_file(), "{f}");
    }
    let svg = std::fs::read_to_string(base.join("stability_numerical.svg")).unwrap();
    assert!(
        svg.contains("full-state"),
        "the full-state heat map is missing"
    );
}

#[test]
fn stability_rejects_a_bad_speed_range_naming_the_flag() {
    let s = seyfarth();
    let base = [
        "stability",
        s.as_str(),
        "--out",
        "/tmp/unused-stability",
        "--k-kn",
        "10:20:2",
        "--alpha0-deg",
        "60:70:2",
    ];
    for (extra, needles) in [
        (
            vec!["--criterion", "min-speed", "--speed-range", "5"],
            vec!["--speed-range", "A:B"],
        ),
        (
            vec!["--criterion", "min-speed", "--speed-range", "8:3"],
            vec!["--speed-range", "0 < A < B"],
        ),
        (
            vec!["--criterion", "min-speed", "--speed-range", "0:3"],
            vec!["--speed-range"],
        ),
        (
            vec!["--criterion", "steps", "--speed-range", "1:3"],
            vec!["--speed-range", "min-speed"],
        ),
        (
            vec!["--criterion", "fastest"],
            vec!["--criterion", "min-speed", "full-state"],
        ),
    ] {
        let mut a: Vec<&str> = base.to_vec();
        a.extend(extra);
        rejects(&a, &needles);
    }
}

/// `--set` overrides the scenario as editing its file does; a bad one is an input error.
#[test]
fn continuation_set_equals_editing_the_file() {
    let args = [
        "continuation",
        "--param",
        "apex-speed",
        "--from",
        "3",
        "--to",
        "8",
        "--no-plots",
    ];
    let mut with_json = args.to_vec();
    with_json.push("--json");
    let v = common::set_equals_editing(
        &with_json,
        &["--set", "leg.k_kn_per_m=30"],
        &[("k_kn_per_m = 20.0", "k_kn_per_m = 30.0")],
    );
    assert!(v["dynamics"]["numerical"]["branches"].is_array(), "{v}");
    common::bad_sets_are_input_errors(&args);
}
