//! Leg-placement policies end to end: retraction at 0 deg/s is the fixed policy bit for bit
//! (every output of `hopsim run` and a stability chart), the deadbeat policy holds its target,
//! the retraction chart's stable band at the Seyfarth setting, and the scenario rules.

mod common;
use common::{hopsim, stdout_of, write_scenario, BASE};
use serde_json::Value;
use std::path::Path;

/// The files `hopsim run` writes for `scenario` (its name `base`) into `out`.
fn run(scenario: &Path, out: &Path) -> [Vec<u8>; 3] {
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

fn with_leg(keys: &str) -> String {
    BASE.replace(
        "alpha0_deg = 68.0\n",
        &format!("alpha0_deg = 68.0\n{keys}\n"),
    )
}

#[test]
fn retraction_at_zero_rate_is_the_fixed_policy_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let steps = "steps = 3\n";
    let fixed = write_scenario(
        dir.path(),
        "fixed.toml",
        &BASE.replace(steps, "steps = 24\n"),
    );
    let zero = write_scenario(
        dir.path(),
        "zero.toml",
        &with_leg("policy = \"retraction\"\nretraction_deg_s = 0.0").replace(steps, "steps = 24\n"),
    );
    let a = run(&fixed, &dir.path().join("a"));
    let b = run(&zero, &dir.path().join("b"));
    assert_eq!(a[0], b[0], "steps.csv");
    assert_eq!(a[1], b[1], "trajectory.csv");
    // summary.json: identical but for the policy's own fields.
    let strip = |bytes: &[u8]| {
        let mut v: Value = serde_json::from_slice(bytes).unwrap();
        let o = v.as_object_mut().unwrap();
        let policy = (o.remove("leg_policy"), o.remove("retraction_deg_s"));
        (v, policy)
    };
    let (sa, pa) = strip(&a[2]);
    let (sb, pb) = strip(&b[2]);
    assert_eq!(sa, sb);
    assert_eq!(pa, (Some("fixed".into()), Some(Value::Null)));
    assert_eq!(pb, (Some("retraction".into()), Some(0.0.into())));
    let steps: Vec<f64> = sb["steps"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["touchdown_alpha0_deg"].as_f64().unwrap())
        .collect();
    assert!(steps.iter().all(|&a| a == 68.0), "{steps:?}");

    // A stability chart, with the scenario's policy and as a retraction axis of one rate 0.
    let chart = |scenario: &Path, out: &str, extra: &[&str]| {
        let o = dir.path().join(out);
        let mut args = vec![
            "stability",
            scenario.to_str().unwrap(),
            "--alpha0-deg",
            "60:76:9",
            "--out",
            o.to_str().unwrap(),
            "--no-plots",
            "--quiet",
        ];
        args.extend_from_slice(extra);
        stdout_of(&args);
        std::fs::read_to_string(o.join("base/stability_numerical.csv")).unwrap()
    };
    let a = chart(&fixed, "sa", &["--k-kn", "10:40:7"]);
    let b = chart(&zero, "sb", &["--k-kn", "10:40:7"]);
    assert_eq!(a, b);
    // The retraction axis at 0 deg/s is the fixed chart's 20 kN/m column, plus the rate.
    let r = chart(&fixed, "sr", &["--retraction-deg-s", "0:0:1"]);
    let column: Vec<&str> = a.lines().filter(|l| l.starts_with("20,")).collect();
    let rows: Vec<String> = r
        .lines()
        .skip(1)
        .map(|l| l.strip_suffix(",0").unwrap().to_string())
        .collect();
    assert_eq!(column.len(), 9);
    assert_eq!(column, rows);
    assert!(r
        .lines()
        .next()
        .unwrap()
        .ends_with(",in_stable_region,retraction_deg_s"));
}

#[test]
fn deadbeat_holds_its_target_apex_every_step() {
    let dir = tempfile::tempdir().unwrap();
    let p = write_scenario(
        dir.path(),
        "deadbeat.toml",
        &with_leg("policy = \"deadbeat\"\ntarget_apex_height_m = 1.05")
            .replace("steps = 3", "steps = 8"),
    );
    let v: Value = serde_json::from_slice(&stdout_of(&[
        "run",
        p.to_str().unwrap(),
        "--out",
        dir.path().to_str().unwrap(),
        "--json",
        "--no-plots",
    ]))
    .unwrap();
    assert_eq!(v["outcome"], "completed");
    assert_eq!(v["leg_policy"], "deadbeat");
    assert_eq!(v["target_apex_height_m"], 1.05);
    let steps = v["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 8);
    for s in steps {
        let y = s["apex_height_m"].as_f64().unwrap();
        assert!((y - 1.05).abs() < 1e-9, "{y}");
        assert_eq!(s["target_reached"], true);
    }
    // Every step after the first lands at the same angle (the same apex, the same solution).
    let a: Vec<f64> = steps
        .iter()
        .map(|s| s["touchdown_alpha_rad"].as_f64().unwrap())
        .collect();
    assert!(a[1..].iter().all(|x| (x - a[1]).abs() < 1e-9), "{a:?}");
    // Unreachable: the closest apex, recorded.
    let far = write_scenario(
        dir.path(),
        "far.toml",
        &with_leg("policy = \"deadbeat\"\ntarget_apex_height_m = 3.0"),
    );
    let v: Value = serde_json::from_slice(&stdout_of(&[
        "run",
        far.to_str().unwrap(),
        "--out",
        dir.path().to_str().unwrap(),
        "--json",
        "--no-plots",
    ]))
    .unwrap();
    let first = &v["steps"][0];
    assert_eq!(first["target_reached"], false);
    // The energy level is 2.27 m: the closest apex is below it, far above the gait's.
    let y = first["apex_height_m"].as_f64().unwrap();
    assert!(y > 2.0 && y < 2.28, "{y}");
}

/// The stable band in alpha_R (deg from horizontal) at each retraction rate of a chart.
fn bands(csv: &str) -> Vec<(f64, f64, f64)> {
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| head.iter().position(|h| *h == n).unwrap();
    let (ia, is, ir) = (
        col("alpha0_deg"),
        col("in_stable_region"),
        col("retraction_deg_s"),
    );
    let mut out: Vec<(f64, f64, f64)> = Vec::new();
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        if f[is] != "true" {
            continue;
        }
        let (a, r): (f64, f64) = (f[ia].parse().unwrap(), f[ir].parse().unwrap());
        match out.iter_mut().find(|b| b.0 == r) {
            Some(b) => {
                b.1 = b.1.min(a);
                b.2 = b.2.max(a);
            }
            None => out.push((r, a, a)),
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

#[test]
fn retraction_widens_the_stable_band_at_5_m_s() {
    // 80 kg, l0 1 m, k 20 kN/m, apex 1 m at 5 m/s; alpha_R 50..75 deg (0.25 deg steps) at
    // omega_R = 0, 25, 50 deg/s. Measured: 66.5-68.75, 61.0-68.0, 52.75-67.25 deg.
    let dir = tempfile::tempdir().unwrap();
    stdout_of(&[
        "stability",
        common::repo("scenarios/retraction.toml").to_str().unwrap(),
        "--retraction-deg-s",
        "0:50:3",
        "--alpha0-deg",
        "50:75:101",
        "--criterion",
        "fixed-points",
        "--out",
        dir.path().to_str().unwrap(),
        "--no-plots",
        "--quiet",
    ]);
    let csv =
        std::fs::read_to_string(dir.path().join("retraction/stability_numerical.csv")).unwrap();
    let b = bands(&csv);
    let step = 0.25;
    let want = [(0.0, 66.5, 68.75), (25.0, 61.0, 68.0), (50.0, 52.75, 67.25)];
    assert_eq!(b.len(), 3, "{b:?}");
    for (got, want) in b.iter().zip(want) {
        assert_eq!(got.0, want.0);
        assert!(
            (got.1 - want.1).abs() <= step + 1e-9 && (got.2 - want.2).abs() <= step + 1e-9,
            "{got:?} vs {want:?}"
        );
    }
    // Independent: at 0 deg/s the band is the fixed-angle one that `hopsim continuation`
    // locates from a fold at 66.3055 deg to a flip at 68.8536 deg: its ends lie within one
    // grid step inside those.
    assert!(b[0].1 >= 66.3055 && b[0].1 - 66.3055 <= step);
    assert!(b[0].2 <= 68.8536 && 68.8536 - b[0].2 <= step);
    // Independent at 25 deg/s: the continuation of the retraction map's fixed points in the
    // angle (pseudo-arclength, events located on the branch) gives the stable range, which
    // the chart's band lies within a grid step inside of.
    let v: Value = serde_json::from_slice(&stdout_of(&[
        "continuation",
        common::repo("scenarios/retraction.toml").to_str().unwrap(),
        "--param",
        "alpha0-deg",
        "--from",
        "50",
        "--to",
        "75",
        "--json",
        "--no-plots",
        "--out",
        dir.path().to_str().unwrap(),
    ]))
    .unwrap();
    let range = &v["dynamics"]["numerical"]["stable_param_range"];
    let (lo, hi) = (range[0].as_f64().unwrap(), range[1].as_f64().unwrap());
    assert!(b[1].1 >= lo && b[1].1 - lo <= step, "{lo} vs {:?}", b[1]);
    assert!(b[1].2 <= hi && hi - b[1].2 <= step, "{hi} vs {:?}", b[1]);
    // Wider with every rate.
    let w: Vec<f64> = b.iter().map(|x| x.2 - x.1).collect();
    assert!(w[0] < w[1] && w[1] < w[2], "{w:?}");
}

#[test]
fn policy_keys_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let fails = |keys: &str, want: &str| {
        let p = write_scenario(dir.path(), "bad.toml", &with_leg(keys));
        let out = hopsim()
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
        assert!(e.contains(want), "{keys}: {e}");
        assert!(e.contains("bad.toml"), "{e}");
    };
    fails(
        "policy = \"deadbeat\"",
        "leg.target_apex_height_m: missing; leg.policy = \"deadbeat\" needs it: expected a positive finite target apex height in metres",
    );
    fails(
        "policy = \"retraction\"",
        "leg.retraction_deg_s: missing; leg.policy = \"retraction\" needs it",
    );
    fails(
        "retraction_deg_s = 20",
        "leg.retraction_deg_s: applies only to leg.policy = \"retraction\" (the policy is \"fixed\")",
    );
    fails(
        "policy = \"retraction\"\nretraction_deg_s = 20\ntarget_apex_height_m = 1",
        "leg.target_apex_height_m: applies only to leg.policy = \"deadbeat\" (the policy is \"retraction\")",
    );
    fails(
        "policy = \"swing\"",
        "leg.policy: expected one of \"fixed\", \"retraction\", \"deadbeat\"",
    );
    fails(
        "policy = \"retraction\"\nretraction_deg_s = inf",
        "leg.retraction_deg_s: expected a finite retraction rate in degrees per second, got inf",
    );
    // The retraction axis does not apply to the deadbeat policy.
    let p = write_scenario(
        dir.path(),
        "db.toml",
        &with_leg("policy = \"deadbeat\"\ntarget_apex_height_m = 1"),
    );
    let out = hopsim()
        .args([
            "stability",
            p.to_str().unwrap(),
            "--retraction-deg-s",
            "0:50:3",
            "--alpha0-deg",
            "60:70:3",
            "--out",
            dir.path().to_str().unwrap(),
        ])
        .assert()
        .code(2)
        .get_output()
        .stderr
        .clone();
    let e = String::from_utf8(out).unwrap();
    assert!(
        e.contains("--retraction-deg-s: applies to leg.policy"),
        "{e}"
    );
    // And not with a stiffness axis.
    hopsim()
        .args([
            "stability",
            common::seyfarth().as_str(),
            "--retraction-deg-s",
            "0:50:3",
            "--k-kn",
            "10:20:2",
        ])
        .assert()
        .code(2);
}
