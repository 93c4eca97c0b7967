//! Basins of attraction end to end: `hopsim stability --criterion basin`, the basin keys of
//! `hopsim fixed-points --json` and `hopsim basin` at the Seyfarth et al. (2002) setting, checked
//! against runs of the apex map from just inside and just outside the reported ends.

mod common;
use common::{repo, stdout_of};
use hopsim::apex::ApexMap;
use hopsim::model::Apex;
use hopsim::scenario::Scenario;
use hopsim::setting::MapSetting;
use hopsim::stance::Dynamics;
use serde_json::Value;

fn seyfarth() -> String {
    repo("scenarios/seyfarth2002.toml")
        .to_str()
        .unwrap()
        .to_string()
}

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
