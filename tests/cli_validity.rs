//! `hopsim validity` end to end: the files and keys it writes, its numbers against the other
//! commands (`stability` for the stable regions, `fixed-points` for the fixed points), the
//! summary against its own CSV, determinism across thread counts, and bad arguments (exit
//! status 2, naming the flag).

mod common;
use common::{hopsim, json, repo, seyfarth};
use predicates::prelude::*;
use serde_json::Value;
use std::path::Path;

/// The coarse Seyfarth grid of these tests: 10..40 kN/m by 60..76 deg, 7 x 9 cells.
const GRID: [&str; 4] = ["--k-kn", "10:40:7", "--alpha0-deg", "60:76:9"];

fn validity(out: &Path, extra: &[&str]) -> Value {
    let sy = seyfarth();
    let mut args = vec!["validity", &sy];
    args.extend(GRID);
    let o = out.to_str().unwrap();
    args.extend(["--out", o, "--quiet", "--json"]);
    args.extend(extra);
    json(&args)
}

/// A CSV as its header and rows of fields.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

const COLUMNS: &str = "k_kn_per_m,K,alpha0_deg,alpha_rad,max_rel_err_map,map_points_compared,\
map_disagree_fraction,numerical_stable_apex_height_m,numerical_slope,stable_apex_height_m,slope,\
fixed_point_err_m,slope_err,numerical_stable,stability_disagrees,paper_33_ratio,paper_34_ratio,\
in_stable_region";

#[test]
fn validity_maps_of_every_approximate_model() {
    let dir = tempfile::tempdir().unwrap();
    let v = validity(dir.path(), &[]);
    assert_eq!(v["scenario"], "seyfarth2002");
    assert_eq!(v["reference"], "numerical");
    assert_eq!(v["map_points"], 32);
    assert_eq!(v["grid"]["cells"], 63);
    assert_eq!(v["grid"]["stiffness_axis"], "k_kn_per_m");
    assert_eq!(v["grid"]["angle_axis"], "alpha0_deg");
    let dynamics = v["dynamics"].as_object().unwrap();
    let names: Vec<&str> = dynamics.keys().map(|k| k.as_str()).collect();
    assert_eq!(names, ["approximate", "asymptotic", "geyer"]);
    let out = dir.path().join("seyfarth2002");
    for (d, x) in dynamics {
        for key in [
            "cells",
            "numerical_stable_cells",
            "stable_cells",
            "stability_disagree_cells",
            "iou_with_numerical",
            "max_rel_err_map",
            "max_rel_err_map_in_numerical_stable_region",
            "max_abs_fixed_point_err_m",
            "max_abs_slope_err",
            "paper_33_cells",
            "paper_34_cells",
            "csv",
        ] {
            assert!(x.get(key).is_some(), "{d}: {key} missing in {x}");
        }
        // The summary is that of the CSV's rows.
        let (header, rows) = read_csv(&out.join(format!("validity_{d}.csv")));
        assert_eq!(header.join(","), COLUMNS, "{d}");
        assert_eq!(rows.len(), 63, "{d}");
        let col = |name: &str| header.iter().position(|c| c == name).unwrap();
        let count = |name: &str| rows.iter().filter(|r| r[col(name)] == "true").count();
        assert_eq!(
            x["numerical_stable_cells"],
            count("numerical_stable"),
            "{d}"
        );
        assert_eq!(x["stable_cells"], count("in_stable_region"), "{d}");
        assert_eq!(
            x["stability_disagree_cells"],
            count("stability_disagrees"),
            "{d}"
        );
        let f = |r: &Vec<String>, name: &str| r[col(name)].parse::<f64>().ok();
        let max_in = rows
            .iter()
            .filter(|r| r[col("numerical_stable")] == "true")
            .filter_map(|r| f(r, "max_rel_err_map"))
            .fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(
            x["max_rel_err_map_in_numerical_stable_region"].as_f64(),
            Some(max_in),
            "{d}"
        );
        let (inter, union) = rows.iter().fold((0, 0), |(i, u), r| {
            let (a, b) = (
                r[col("numerical_stable")] == "true",
                r[col("in_stable_region")] == "true",
            );
            (i + (a && b) as usize, u + (a || b) as usize)
        });
        let iou = x["iou_with_numerical"].as_f64().unwrap();
        assert!((iou - inter as f64 / union as f64).abs() < 1e-15, "{d}");
        // Every error is finite and non-negative where present, a fraction a fraction.
        for r in &rows {
            if let Some(e) = f(r, "max_rel_err_map") {
                assert!(e >= 0.0 && e.is_finite(), "{d}: {r:?}");
            }
            let frac = f(r, "map_disagree_fraction").unwrap();
            assert!((0.0..=1.0).contains(&frac), "{d}: {r:?}");
            // The difference is present exactly where both have a stable fixed point.
            let both = !r[col("stable_apex_height_m")].is_empty()
                && !r[col("numerical_stable_apex_height_m")].is_empty();
            assert_eq!(both, !r[col("fixed_point_err_m")].is_empty(), "{d}: {r:?}");
        }
        for ext in ["png", "svg"] {
            assert!(
                out.join(format!("validity_{d}.{ext}")).is_file(),
                "{d} {ext}"
            );
        }
    }
    // The linearised stance has no stable fixed point at all; Geyer's region is nearly the
    // numerical one (measured IoU 0.9 on this grid) and its map the closest in that region.
    let x = |d: &str, k: &str| v["dynamics"][d][k].clone();
    assert_eq!(x("approximate", "stable_cells"), 0);
    assert_eq!(x("approximate", "iou_with_numerical"), 0.0);
    assert!(x("geyer", "iou_with_numerical").as_f64().unwrap() > 0.8);
    let in_region = |d: &str| {
        x(d, "max_rel_err_map_in_numerical_stable_region")
            .as_f64()
            .unwrap()
    };
    assert!(in_region("geyer") < in_region("approximate"));
}

#[test]
fn stable_regions_are_those_of_the_stability_command() {
    let sy = seyfarth();
    let dir = tempfile::tempdir().unwrap();
    let v = validity(dir.path(), &[]);
    let o = dir.path().join("stab");
    let mut args = vec!["stability", &sy, "--dynamics", "all"];
    args.extend(GRID);
    args.extend([
        "--criterion",
        "fixed-points",
        "--out",
        o.to_str().unwrap(),
        "--quiet",
        "--json",
        "--no-plots",
    ]);
    let s = json(&args);
    for d in ["approximate", "geyer", "asymptotic"] {
        assert_eq!(
            v["dynamics"][d]["iou_with_numerical"], s["dynamics"][d]["iou_with_numerical"],
            "{d}"
        );
        assert_eq!(
            v["dynamics"][d]["stable_cells"], s["dynamics"][d]["stable_cells"],
            "{d}"
        );
        assert_eq!(
            v["dynamics"][d]["numerical_stable_cells"], s["dynamics"]["numerical"]["stable_cells"],
            "{d}"
        );
    }
}

#[test]
fn one_cell_agrees_with_the_fixed_points_command() {
    // The Seyfarth setting itself: the difference of the Geyer and numerical stable fixed
    // points, as `hopsim fixed-points` finds them (with a finer scan of 64 points).
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let v = json(&[
        "validity",
        &seyfarth(),
        "--dynamics",
        "geyer",
        "--k-kn",
        "20:20:1",
        "--alpha0-deg",
        "68:68:1",
        "--out",
        out,
        "--quiet",
        "--json",
        "--no-plots",
    ]);
    assert_eq!(v["dynamics"].as_object().unwrap().len(), 1);
    let stable = |d: &str| -> (f64, f64) {
        let f = json(&["fixed-points", &seyfarth(), "--dynamics", d, "--json"]);
        let p = f["fixed_points"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["stable"] == true)
            .unwrap()
            .clone();
        (
            p["apex_height_m"].as_f64().unwrap(),
            p["slope"].as_f64().unwrap(),
        )
    };
    let (yn, sn) = stable("numerical");
    let (yg, sg) = stable("geyer");
    let (header, rows) = read_csv(&dir.path().join("seyfarth2002/validity_geyer.csv"));
    let col = |name: &str| rows[0][header.iter().position(|c| c == name).unwrap()].clone();
    let fp: f64 = col("fixed_point_err_m").parse().unwrap();
    let se: f64 = col("slope_err").parse().unwrap();
    // Measured: 0.938854 - 0.940267 m = -1.41 mm; slopes -0.2409 and -0.1613.
    assert!((fp - (yg - yn)).abs() < 1e-8, "{fp} vs {}", yg - yn);
    assert!((se - (sg - sn)).abs() < 1e-4, "{se} vs {}", sg - sn);
    assert!((fp + 0.00141).abs() < 5e-5, "{fp}");
    assert_eq!(col("stability_disagrees"), "false");
    // No image with --no-plots.
    assert!(!dir.path().join("seyfarth2002/validity_geyer.png").exists());
    // (33) fails at the Seyfarth setting: V_Y sqrt(K) / V_X^2 = 0.756.
    let r33: f64 = col("paper_33_ratio").parse().unwrap();
    assert!((r33 - 0.756).abs() < 1e-3, "{r33}");
    assert_eq!(v["dynamics"]["geyer"]["paper_33_cells"], 0);
}

#[test]
fn results_are_identical_on_one_and_two_threads() {
    let sy = seyfarth();
    let run = |threads: &str| {
        let dir = tempfile::tempdir().unwrap();
        let mut args = vec!["validity", &sy, "--dynamics", "asymptotic"];
        args.extend(GRID);
        let o = dir.path().to_str().unwrap().to_string();
        args.extend(["--out", &o, "--quiet", "--no-plots"]);
        hopsim()
            .env("RAYON_NUM_THREADS", threads)
            .args(&args)
            .assert()
            .success();
        std::fs::read(dir.path().join("seyfarth2002/validity_asymptotic.csv")).unwrap()
    };
    assert_eq!(run("1"), run("2"));
}

#[test]
fn the_text_summary_names_each_model_and_the_output_folder() {
    let sy = seyfarth();
    let dir = tempfile::tempdir().unwrap();
    let o = dir.path().to_str().unwrap();
    let mut args = vec!["validity", &sy];
    args.extend(GRID);
    args.extend(["--out", o, "--quiet", "--no-plots"]);
    hopsim()
        .args(&args)
        .assert()
        .success()
        .stdout(predicate::str::contains("7 x 9 = 63 cells"))
        .stdout(predicate::str::contains("  geyer: "))
        .stdout(predicate::str::contains("IoU with numerical"))
        .stdout(predicate::str::contains("results in"));
}

#[test]
fn bad_arguments_exit_2_naming_the_flag() {
    let sy = seyfarth();
    let dir = tempfile::tempdir().unwrap();
    let o = dir.path().to_str().unwrap();
    let sprinter = repo("scenarios/sprinter.toml");
    let sprinter = sprinter.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec![&sy, "--dynamics", "numerical"], "--dynamics"),
        (vec![&sy, "--dynamics", "exact"], "--dynamics"),
        (vec![&sy, "--k-kn", "5:50"], "--k-kn"),
        (vec![&sy, "--K", "a:b:3"], "--K"),
        (vec![&sy, "--alpha0-deg", "50:95:3"], "--alpha0-deg"),
        (vec![&sy, "--alpha", "0.1:0.5:0"], "--alpha"),
        (vec![&sy, "--k-kn", "5:50:3", "--K", "5:50:3"], "--k-kn"),
        (
            vec![&sy, "--k-kn", "1:2:2001", "--alpha0-deg", "50:80:2001"],
            "--k-kn x --alpha0-deg",
        ),
        // The sprinter has no [stability] table: the axes must be flags.
        (vec![sprinter, "--alpha", "0.2:0.4:3"], "--k-kn"),
        (vec![sprinter, "--K", "30:90:3"], "--alpha0-deg"),
    ];
    for (args, flag) in cases {
        hopsim()
            .arg("validity")
            .args(&args)
            .args(["--out", o, "--quiet", "--no-plots"])
            .assert()
            .code(2)
            .stderr(predicate::str::contains(flag));
    }
    // Nothing was written.
    assert!(!dir.path().join("seyfarth2002").exists());
    assert!(!dir.path().join("sprinter").exists());
}

/// `--set` overrides the scenario as editing its file does; a bad one is an input error.
#[test]
fn validity_set_equals_editing_the_file() {
    let args = [
        "validity",
        "--k-kn",
        "15:25:3",
        "--alpha0-deg",
        "64:70:3",
        "--quiet",
        "--no-plots",
    ];
    let mut with_json = args.to_vec();
    with_json.push("--json");
    let v = common::set_equals_editing(
        &with_json,
        &["--set", "start.apex_speed_m_s=6"],
        &[("apex_speed_m_s = 5.0", "apex_speed_m_s = 6.0")],
    );
    assert_eq!(v["start_apex_speed_m_s"].as_f64(), Some(6.0), "{v}");
    common::bad_sets_are_input_errors(&args);
}
