//! `hopsim fixed-points`, `hopsim return-map` and `hopsim stability` end to end at the
//! Seyfarth et al. (2002) setting: the values and keys they report, the files they write, the
//! two stability criteria against each other, and determinism across thread counts.

mod common;
use common::{hopsim, json, seyfarth};
use serde_json::Value;
use std::path::Path;

#[test]
fn fixed_points_at_the_seyfarth_setting() {
    // Measured (numerical, 64 scan points, 81 evaluations of P_e):
    //   0.940267 m, slope -0.16131 +- 1e-5, stable;
    //   1.337686 m, slope +1.68697 +- 2e-7, unstable (saddle-node side).
    let v = json(&["fixed-points", &seyfarth(), "--json"]);
    assert_eq!(v["scenario"], "seyfarth2002");
    assert_eq!(v["dynamics"], "numerical");
    assert!((v["K"].as_f64().unwrap() - 25.4842).abs() < 1e-4);
    assert!((v["alpha_rad"].as_f64().unwrap() - 22f64.to_radians()).abs() < 1e-12);
    // e = 1 + (5 / sqrt(9.81))^2 / 2.
    let e = 1.0 + 0.5 * 25.0 / 9.81;
    assert!((v["energy"].as_f64().unwrap() - e).abs() < 1e-12);
    let fps = v["fixed_points"].as_array().unwrap();
    assert_eq!(fps.len(), 2, "{fps:?}");
    for p in fps {
        for key in [
            "apex_height_m",
            "apex_height",
            "slope",
            "slope_error",
            "stable",
            "loss_of_stability",
        ] {
            assert!(p.get(key).is_some(), "{key} missing in {p}");
        }
        // l0 = 1 m: both heights agree.
        assert_eq!(p["apex_height_m"], p["apex_height"]);
        assert!(p["slope_error"].as_f64().unwrap() < 1e-4);
    }
    let (lo, hi) = (&fps[0], &fps[1]);
    // Tolerances: 1e-4 m on the heights, 0.01 on the slopes.
    assert_eq!(lo["stable"], true);
    assert!((lo["apex_height_m"].as_f64().unwrap() - 0.9403).abs() < 1e-4);
    assert!((lo["slope"].as_f64().unwrap() + 0.16).abs() < 0.01);
    assert!(lo["loss_of_stability"].is_null());
    assert_eq!(hi["stable"], false);
    assert!((hi["apex_height_m"].as_f64().unwrap() - 1.3377).abs() < 1e-4);
    assert!((hi["slope"].as_f64().unwrap() - 1.687).abs() < 0.01);
    assert_eq!(hi["loss_of_stability"], "saddle-node (slope through +1)");

    // The table names both.
    let out = hopsim()
        .args(["fixed-points", &seyfarth()])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let t = String::from_utf8(out).unwrap();
    assert!(t.contains("0.940267") && t.contains("1.337686"), "{t}");
    assert!(t.contains("stable") && t.contains("saddle-node"), "{t}");
}

#[test]
fn fixed_points_for_the_closed_form_dynamics() {
    // Measured: geyer 0.938854 m (slope -0.2409, stable) and 1.281756 m (slope 1.660);
    // approximate only 1.134946 m (slope 2.382, unstable).
    let v = json(&["fixed-points", &seyfarth(), "--dynamics", "geyer", "--json"]);
    assert_eq!(v["dynamics"], "geyer");
    let fps = v["fixed_points"].as_array().unwrap();
    assert_eq!(fps.len(), 2);
    assert!((fps[0]["apex_height_m"].as_f64().unwrap() - 0.938854).abs() < 1e-5);
    assert_eq!(fps[0]["stable"], true);
    let v = json(&[
        "fixed-points",
        &seyfarth(),
        "--dynamics",
        "approximate",
        "--json",
    ]);
    let fps = v["fixed_points"].as_array().unwrap();
    assert_eq!(fps.len(), 1);
    assert!((fps[0]["apex_height_m"].as_f64().unwrap() - 1.134946).abs() < 1e-5);
    assert_eq!(fps[0]["stable"], false);
}

fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let h = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|x| x.unwrap().iter().map(String::from).collect())
        .collect();
    (h, rows)
}

#[test]
fn return_map_writes_its_csv_and_chart() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let v = json(&[
        "return-map",
        &seyfarth(),
        "--out",
        out,
        "--points",
        "120",
        "--json",
    ]);
    let base = dir.path().join("seyfarth2002");
    let (h, rows) = read_csv(&base.join("return_map.csv"));
    assert_eq!(
        h,
        [
            "dynamics",
            "apex_height_m",
            "apex_height",
            "next_apex_height_m",
            "next_apex_height",
            "failure"
        ]
    );
    assert_eq!(rows.len(), 120);
    assert!(rows.iter().all(|r| r[0] == "numerical"));
    // Defined points have a next apex and no failure; undefined ones the other way round.
    assert!(rows.iter().all(|r| r[3].is_empty() != r[5].is_empty()));
    assert!(rows.iter().any(|r| r[5].is_empty()));
    for ext in ["png", "svg"] {
        assert!(base.join(format!("return_map.{ext}")).is_file());
    }
    let svg = std::fs::read_to_string(base.join("return_map.svg")).unwrap();
    assert!(svg.contains("apex height y (m)") && svg.contains("next apex height (m)"));
    // The cobweb is the scenario's 24-step run, converging to the stable fixed point.
    let r = &v["results"][0];
    let web = r["cobweb_apex_heights_m"].as_array().unwrap();
    assert_eq!(web.len(), 25);
    assert_eq!(web[0], 1.0);
    let last = web[24].as_f64().unwrap();
    assert!((last - 0.9403).abs() < 1e-3, "{last}");
    let (h, rows) = read_csv(&base.join("cobweb.csv"));
    assert_eq!(h[..3], ["dynamics", "step", "apex_height_m"]);
    assert_eq!(rows.len(), 25);
}

#[test]
fn return_map_with_all_dynamics() {
    let dir = tempfile::tempdir().unwrap();
    hopsim()
        .args([
            "return-map",
            &seyfarth(),
            "--dynamics",
            "all",
            "--points",
            "50",
            "--out",
            dir.path().to_str().unwrap(),
        ])
        .assert()
        .success();
    let base = dir.path().join("seyfarth2002");
    let (_, rows) = read_csv(&base.join("return_map.csv"));
    assert_eq!(rows.len(), 200);
    for d in ["numerical", "approximate", "geyer", "asymptotic"] {
        assert_eq!(rows.iter().filter(|r| r[0] == d).count(), 50, "{d}");
    }
    assert!(base.join("return_map.png").is_file() && base.join("return_map.svg").is_file());
}

/// Runs `hopsim stability` on the Seyfarth scenario with extra arguments into `out`.
fn stability(out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "stability".to_string(),
        seyfarth(),
        "--out".into(),
        out.to_str().unwrap().into(),
        "--quiet".into(),
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    hopsim().args(&args).assert().success().get_output().clone()
}

#[test]
fn stability_csv_is_identical_on_one_and_two_threads() {
    let grid = ["--k-kn", "10:40:7", "--alpha0-deg", "60:76:9", "--no-plots"];
    let csv = |threads: &str| {
        let dir = tempfile::tempdir().unwrap();
        let mut args = vec![
            "stability".to_string(),
            seyfarth(),
            "--out".into(),
            dir.path().to_str().unwrap().into(),
            "--quiet".into(),
        ];
        args.extend(grid.iter().map(|s| s.to_string()));
        hopsim()
            .env("RAYON_NUM_THREADS", threads)
            .args(&args)
            .assert()
            .success();
        std::fs::read(dir.path().join("seyfarth2002/stability_numerical.csv")).unwrap()
    };
    let (one, two) = (csv("1"), csv("2"));
    assert!(one.len() > 1000);
    assert!(one == two, "the CSV differs between 1 and 2 threads");
}

#[test]
fn stability_writes_csv_heat_maps_and_the_comparison() {
    let dir = tempfile::tempdir().unwrap();
    let o = stability(
        dir.path(),
        &[
            "--dynamics",
            "all",
            "--k-kn",
            "10:40:7",
            "--alpha0-deg",
            "60:76:9",
            "--json",
        ],
    );
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["grid"]["cells"], 63);
    assert_eq!(v["grid"]["criterion"], "both");
    assert_eq!(v["grid"]["stiffness"], "10:40:7");
    let base = dir.path().join("seyfarth2002");
    for d in ["numerical", "approximate", "geyer"] {
        let x = &v["dynamics"][d];
        assert_eq!(x["cells"], 63, "{d}");
        for key in ["stable_cells", "survived_cells"] {
            assert!(x[key].as_u64().is_some(), "{d}: {key}");
        }
        assert_eq!(x.get("iou_with_numerical").is_some(), d != "numerical");
        for ext in ["csv", "png", "svg"] {
            assert!(
                base.join(format!("stability_{d}.{ext}")).is_file(),
                "{d} {ext}"
            );
        }
        let (h, rows) = read_csv(&base.join(format!("stability_{d}.csv")));
        for col in [
            "k_kn_per_m",
            "K",
            "alpha0_deg",
            "alpha_rad",
            "steps",
            "survived",
            "failure",
            "fixed_points",
            "stable_apex_height_m",
            "slope",
            "stable",
        ] {
            assert!(h.iter().any(|c| c == col), "{d}: column {col}");
        }
        assert_eq!(rows.len(), 63);
    }
    // Measured: numerical and geyer agree on this grid (7 stable cells each, IoU 1);
    // the approximate stance has no stable fixed point here (IoU 0).
    assert_eq!(v["dynamics"]["numerical"]["stable_cells"], 7);
    assert_eq!(v["dynamics"]["geyer"]["iou_with_numerical"], 1.0);
    assert_eq!(v["dynamics"]["approximate"]["iou_with_numerical"], 0.0);
    for ext in ["png", "svg"] {
        assert!(base.join(format!("stability_compare.{ext}")).is_file());
    }
    let svg = std::fs::read_to_string(base.join("stability_numerical.svg")).unwrap();
    assert!(svg.contains("leg stiffness k (kN/m)"));
    assert!(svg.contains("alpha0 (deg, from horizontal)"));
}

#[test]
fn stability_on_dimensionless_axes_and_the_steps_criterion() {
    let dir = tempfile::tempdir().unwrap();
    let o = stability(
        dir.path(),
        &[
            "--K",
            "15:45:4",
            "--alpha",
            "0.3:0.45:4",
            "--criterion",
            "steps",
            "--steps",
            "10",
        ],
    );
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.contains("16 cells"), "{text}");
    let base = dir.path().join("seyfarth2002");
    let (h, rows) = read_csv(&base.join("stability_numerical.csv"));
    let col = |n: &str| h.iter().position(|c| c == n).unwrap();
    assert_eq!(rows[0][col("K")], "15");
    assert_eq!(rows[0][col("alpha_rad")], "0.3");
    for r in &rows {
        // Fixed points were not computed: their fields are empty.
        assert!(r[col("fixed_points")].is_empty() && r[col("stable")].is_empty());
        assert!(r[col("steps")].parse::<usize>().unwrap() <= 10);
    }
    let svg = std::fs::read_to_string(base.join("stability_numerical.svg")).unwrap();
    assert!(svg.contains("alpha (rad, from vertical)"));
    assert!(svg.contains("K = k l0 / (m g)"));
}

#[test]
fn steps_and_fixed_point_criteria_agree_away_from_the_boundary() {
    // The golden grid (k 10:40:13 kN/m x alpha0 60:76:17 deg), numerical, criterion both.
    let dir = tempfile::tempdir().unwrap();
    stability(
        dir.path(),
        &[
            "--k-kn",
            "10:40:13",
            "--alpha0-deg",
            "60:76:17",
            "--criterion",
            "both",
            "--no-plots",
        ],
    );
    let (h, rows) = read_csv(&dir.path().join("seyfarth2002/stability_numerical.csv"));
    let col = |n: &str| h.iter().position(|c| c == n).unwrap();
    let (cs, cf) = (col("survived"), col("stable"));
    let (nk, na) = (13usize, 17usize);
    let survived: Vec<bool> = rows.iter().map(|r| r[cs] == "true").collect();
    let stable: Vec<bool> = rows.iter().map(|r| r[cf] == "true").collect();
    let mut differ = Vec::new();
    let mut inside = 0;
    for i in 0..na {
        for j in 0..nk {
            let idx = i * nk + j;
            if survived[idx] == stable[idx] {
                continue;
            }
            differ.push((
                rows[idx][col("k_kn_per_m")].clone(),
                rows[idx][col("alpha0_deg")].clone(),
            ));
            // Next to the boundary: a 4-neighbour has the other fixed-point verdict.
            let next_to_boundary = [(0, 1), (2, 1), (1, 0), (1, 2)].iter().any(|(di, dj)| {
                let (Some(ii), Some(jj)) = ((i + di).checked_sub(1), (j + dj).checked_sub(1))
                else {
                    return false;
                };
                ii < na && jj < nk && stable[ii * nk + jj] != stable[idx]
            });
            if !next_to_boundary {
                inside += 1;
            }
        }
    }
    eprintln!("cells that differ (k, alpha0): {differ:?}");
    assert!(stable.iter().any(|&x| x) && survived.iter().any(|&x| x));
    assert_eq!(inside, 0, "cells away from the boundary differ: {differ:?}");
    assert!(
        differ.len() <= MAX_DIFFERING,
        "{} cells differ",
        differ.len()
    );
}

/// Cells of the 221-cell grid where the two criteria may differ, all next to the boundary of
/// the fixed-point mask. Measured: 2 (k = 12.5 kN/m, alpha0 = 60 deg and k = 40 kN/m,
/// alpha0 = 73 deg: both survive 24 steps without a stable fixed point; a run that converges
/// slowly, or a fixed point just past |slope| = 1, can last 24 steps).
const MAX_DIFFERING: usize = 4;
