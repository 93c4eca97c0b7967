//! Basins of attraction end to end: `hopsim stability --criterion basin`, the basin keys of
//! `hopsim fixed-points --json` and `hopsim basin` at the Seyfarth et al. (2002) setting, checked
//! against runs of the apex map from just inside and just outside the reported ends.

mod common;
use common::{hopsim, repo, seyfarth, stdout_of};
use hopsim::apex::ApexMap;
use hopsim::model::Apex;
use hopsim::scenario::Scenario;
use hopsim::setting::MapSetting;
use hopsim::stance::Dynamics;
use serde_json::Value;

/// The Seyfarth scenario's 1-D apex map.
fn seyfarth_map() -> ApexMap<hopsim::stance::Stance> {
    let s = Scenario::from_file(&repo("scenarios/seyfarth2002.toml")).unwrap();
    MapSetting::of(&s, Dynamics::Numerical)
        .unwrap()
        .apex_map(&s)
}

/// Whether the run of the full-state map from the apex at `y` (on the map's energy level)
/// settles at `y_star` within `n` steps.
fn converges(map: &ApexMap<hopsim::stance::Stance>, y: f64, y_star: f64, n: usize) -> bool {
    let start = Apex::at_energy(y, map.energy()).unwrap();
    let o = map.orbit(start, n);
    o.failure.is_none() && (o.apexes.last().unwrap().height - y_star).abs() < 1e-8
}

#[test]
fn stability_basin_criterion_adds_its_columns_only() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let grid = ["--k-kn", "15:25:3", "--alpha0-deg", "66:70:3", "--quiet"];
    let s = seyfarth();
    for (criterion, sub) in [("both", "b"), ("basin", "c")] {
        let o = format!("{out}/{sub}");
        let mut args = vec![
            "stability",
            s.as_str(),
            "--criterion",
            criterion,
            "--out",
            &o,
        ];
        args.extend(grid);
        args.push("--no-plots");
        stdout_of(&args);
    }
    let read = |sub: &str| {
        std::fs::read_to_string(format!("{out}/{sub}/seyfarth2002/stability_numerical.csv"))
            .unwrap()
    };
    let (b, c) = (read("b"), read("c"));
    let header = |t: &str| t.lines().next().unwrap().to_string();
    let old = "k_kn_per_m,K,alpha0_deg,alpha_rad,steps,survived,failure,fixed_points,\
               stable_apex_height_m,stable_apex_height,slope,stable,in_stable_region";
    assert_eq!(header(&b), old);
    assert_eq!(
        header(&c),
        old.replace(
            "stable,in_stable_region",
            "stable,basin_low_m,basin_high_m,basin_width_m,basin_fraction,in_stable_region"
        )
    );
    // The Seyfarth cell (20 kN/m, 68 deg): the basin from the touchdown height to the
    // unstable fixed point, which holds the start apex at 1 m.
    let head = header(&c);
    let cols: Vec<&str> = head.split(',').collect();
    let row: Vec<String> = c
        .lines()
        .find(|l| l.starts_with("20,") && l.split(',').nth(2) == Some("68"))
        .unwrap()
        .split(',')
        .map(String::from)
        .collect();
    let get = |name: &str| row[cols.iter().position(|c| *c == name).unwrap()].clone();
    let f = |name: &str| get(name).parse::<f64>().unwrap();
    assert!((f("basin_low_m") - 22f64.to_radians().cos()).abs() < 1e-12);
    assert!((f("basin_high_m") - 1.337686).abs() < 1e-6);
    assert!((f("basin_width_m") - (f("basin_high_m") - f("basin_low_m"))).abs() < 1e-12);
    let range = 1.0 + 0.5 * 25.0 / 9.81 - f("basin_low_m");
    assert!((f("basin_fraction") - f("basin_width_m") / range).abs() < 1e-12);
    assert_eq!(get("in_stable_region"), "true");
    // Steps are not computed by this criterion.
    assert_eq!(get("steps"), "");
}

#[test]
fn fixed_points_json_has_the_basin_of_each_stable_fixed_point() {
    let out = stdout_of(&["fixed-points", &seyfarth(), "--json"]);
    let v: Value = serde_json::from_slice(&out).unwrap();
    let fps = v["fixed_points"].as_array().unwrap();
    let stable = &fps[0];
    assert_eq!(stable["stable"], true);
    // Unstable fixed points have no basin keys.
    assert!(fps[1].get("basin_low_m").is_none() && fps[1].get("basin_high_m").is_none());
    let low = stable["basin_low_m"].as_f64().unwrap();
    let high = stable["basin_high_m"].as_f64().unwrap();
    let y_star = stable["apex_height_m"].as_f64().unwrap();
    // l0 = 1 m: the lower end is the touchdown height, the upper one the unstable point.
    assert_eq!(low, 22f64.to_radians().cos());
    assert_eq!(high, fps[1]["apex_height_m"].as_f64().unwrap());
    // Independent check: runs of the full-state map from just inside converge to y*, from
    // just outside they do not.
    let map = seyfarth_map();
    assert!(converges(&map, low + 1e-6, y_star, 200));
    assert!(converges(&map, high - 1e-6, y_star, 200));
    assert!(!converges(&map, high + 1e-6, y_star, 200));
    assert!(!converges(&map, low - 1e-6, y_star, 200));
    // The table is unchanged by the basins.
    let t = String::from_utf8(stdout_of(&["fixed-points", &seyfarth()])).unwrap();
    assert!(!t.contains("basin"), "{t}");
}

#[test]
fn basin_chart_agrees_with_the_exact_basin_on_the_energy_level() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let s = seyfarth();
    let summary = |extra: &[&str]| -> Value {
        let mut args = vec!["basin", s.as_str(), "--out", out, "--json", "--no-plots"];
        args.extend(extra);
        serde_json::from_slice(&stdout_of(&args)).unwrap()
    };
    let v = summary(&[
        "--heights",
        "0.95:1.45:11",
        "--speeds",
        "3:6:7",
        "--steps",
        "60",
    ]);
    assert_eq!(v["cells"], 77);
    assert_eq!(
        v["converged"].as_u64().unwrap()
            + v["survived"].as_u64().unwrap()
            + v["failed"].as_u64().unwrap(),
        77
    );
    let fails: u64 = v["failures"]
        .as_object()
        .unwrap()
        .values()
        .map(|n| n.as_u64().unwrap())
        .sum();
    assert_eq!(fails, v["failed"].as_u64().unwrap());
    // The exact basin on the start apex's energy level is that of fixed-points --json.
    let fp: Value = serde_json::from_slice(&stdout_of(&["fixed-points", &s, "--json"])).unwrap();
    let (low, high) = (
        v["basin_low_m"].as_f64().unwrap(),
        v["basin_high_m"].as_f64().unwrap(),
    );
    assert_eq!(low, fp["fixed_points"][0]["basin_low_m"].as_f64().unwrap());
    assert_eq!(
        high,
        fp["fixed_points"][0]["basin_high_m"].as_f64().unwrap()
    );
    assert_eq!(v["basin_high_bound"], "fixed_point");
    assert_eq!(v["start_in_basin"], true);

    // The CSV: one row per start, speed-major.
    let csv = std::fs::read_to_string(format!("{out}/seyfarth2002/basin_numerical.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("apex_height_m,apex_speed_m_s,outcome,steps,failure")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 77);
    assert_eq!((rows[0][0], rows[0][1]), ("0.95", "3"));
    assert_eq!((rows[1][0], rows[1][1]), ("1", "3"));
    assert!((rows[11][1].parse::<f64>().unwrap() - 3.5).abs() < 1e-12);
    for r in &rows {
        let steps: usize = r[3].parse().unwrap();
        match r[2] {
            "converged" => assert!(r[4].is_empty() && steps <= 60),
            "survived" => assert!(r[4].is_empty() && steps == 60),
            "failed" => assert!(!r[4].is_empty() && steps < 60),
            o => panic!("outcome {o}"),
        }
    }

    // Single starts on the energy level (e = 1 + 25 / (2 g) in m at l0 = 1 m): just inside
    // the upper end the run converges, just outside it fails.
    let e = 1.0 + 0.5 * 25.0 / 9.81;
    let at = |h: f64| {
        let v = (2.0 * 9.81 * (e - h)).sqrt();
        let (hs, vs) = (format!("{h}:{h}:1"), format!("{v}:{v}:1"));
        let r = summary(&["--heights", &hs, "--speeds", &vs, "--steps", "200"]);
        (
            r["converged"].as_u64().unwrap(),
            r["failed"].as_u64().unwrap(),
        )
    };
    assert_eq!(at(high - 1e-4), (1, 0));
    assert_eq!(at(high + 1e-4), (0, 1));
    assert_eq!(at(low + 1e-4), (1, 0));
}

#[test]
fn basin_input_errors_name_the_flag() {
    let s = seyfarth();
    for (args, says) in [
        (vec!["--steps", "0"], "--steps"),
        (vec!["--heights", "0:1:3"], "--heights"),
        (vec!["--speeds", "5:4:3"], "--speeds"),
        (vec!["--heights", "1:2"], "--heights"),
        (
            vec!["--heights", "0.9:1.5:2000", "--speeds", "1:5:2000"],
            "at most",
        ),
    ] {
        let mut all = vec!["basin", s.as_str(), "--no-plots"];
        all.extend(&args);
        let out = hopsim().args(&all).assert().code(2).get_output().clone();
        let err = String::from_utf8(out.stderr).unwrap();
        assert!(err.contains(says), "{args:?}: {err}");
    }
}

/// `--set` overrides the scenario as editing its file does; a bad one is an input error.
#[test]
fn basin_set_equals_editing_the_file() {
    let args = [
        "basin",
        "--heights",
        "0.95:1.1:4",
        "--speeds",
        "4:6:3",
        "--steps",
        "10",
        "--quiet",
        "--no-plots",
    ];
    let mut with_json = args.to_vec();
    with_json.push("--json");
    let v = common::set_equals_editing(
        &with_json,
        &["--set", "leg.k_kn_per_m=30"],
        &[("k_kn_per_m = 20.0", "k_kn_per_m = 30.0")],
    );
    // K = k l0 / (m g) of the overridden stiffness.
    let k = v["K"].as_f64().unwrap();
    assert!((k - 30e3 / (80.0 * 9.81)).abs() < 1e-9, "{v}");
    common::bad_sets_are_input_errors(&args);
}
