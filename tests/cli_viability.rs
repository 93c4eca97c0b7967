//! `hopsim viability` end to end on the shipped vibly scenario and on small grids: the keys it
//! reports, the CSV against the pruning rule (the kernel is a fixed point of its own pruning),
//! determinism across thread counts, and input errors naming the flag.

mod common;
use common::{hopsim, repo, stdout_of};
use serde_json::Value;

fn vibly() -> String {
    repo("scenarios/vibly_slip.toml")
        .to_str()
        .unwrap()
        .to_string()
}

/// The CSV rows: s, alpha_deg, failed, next_s (None when empty), viable.
fn rows(path: &str) -> Vec<(f64, f64, bool, Option<f64>, bool)> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("s,alpha_deg,failed,next_s,viable"));
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (
                f[0].parse().unwrap(),
                f[1].parse().unwrap(),
                f[2] == "true",
                (!f[3].is_empty()).then(|| f[3].parse().unwrap()),
                f[4] == "true",
            )
        })
        .collect()
}

#[test]
fn vibly_grid_kernel_is_a_fixed_point_of_its_pruning() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let v: Value = serde_json::from_slice(&stdout_of(&[
        "viability",
        &vibly(),
        "--out",
        out,
        "--json",
        "--no-plots",
    ]))
    .unwrap();
    assert_eq!(v["failure_set"], "vibly");
    assert_eq!(
        (v["states"].as_u64(), v["angles"].as_u64()),
        (Some(180), Some(161))
    );
    assert_eq!(v["pairs"], 28980);
    let viable = v["viable_pairs"].as_u64().unwrap();
    let failed = v["failed_pairs"].as_u64().unwrap();
    assert!(viable > 0 && failed > 0 && viable + failed <= 28980);
    let r = rows(&format!("{out}/vibly_slip/viability.csv"));
    assert_eq!(r.len(), 28980);
    assert_eq!(r.iter().filter(|x| x.4).count() as u64, viable);
    assert_eq!(r.iter().filter(|x| x.2).count() as u64, failed);
    // The grid as vibly's: s 0.1 to 0.995 in steps of 0.005, alpha -10 to 70 in 0.5 deg.
    let s: Vec<f64> = r.iter().step_by(161).map(|x| x.0).collect();
    assert_eq!((s[0], s[179]), (0.1, 0.995));
    assert!(s.windows(2).all(|w| (w[1] - w[0] - 0.005).abs() < 1e-12));
    assert_eq!((r[0].1, r[160].1, r[1].1), (-10.0, 70.0, -9.5));
    // Independently of the program's pruning: the viable states (those with a viable pair),
    // and each pair is viable exactly when it does not fail and both ends of the grid
    // interval of its next state are viable states.
    let states: Vec<bool> = (0..180)
        .map(|i| r[i * 161..(i + 1) * 161].iter().any(|x| x.4))
        .collect();
    assert_eq!(
        states.iter().filter(|&&x| x).count() as u64,
        v["viable_states"].as_u64().unwrap()
    );
    for x in &r {
        let stays = x.3.is_some_and(|n| {
            if !(n >= s[0] && n <= s[179]) {
                return false;
            }
            let k = s.iter().rposition(|&g| g <= n).unwrap().min(178);
            states[k] && states[k + 1]
        });
        assert_eq!(x.4, !x.2 && stays, "{x:?}");
        assert_eq!(x.2, x.3.is_none());
    }
    // The measure: the largest fraction of viable angles of a state.
    let best = (0..180)
        .map(|i| r[i * 161..(i + 1) * 161].iter().filter(|x| x.4).count())
        .max()
        .unwrap();
    assert_eq!(v["measure_max"].as_f64().unwrap(), best as f64 / 161.0);
    // The start state (0.85 m at 5.5 m/s) is viable, with the scenario's 36 deg among its
    // viable angles.
    let start_s = v["start_s"].as_f64().unwrap();
    let e = 0.85 + 0.5 * 5.5 * 5.5 / 9.81;
    assert!((start_s - 0.85 / e).abs() < 1e-12);
    let m = v["start_measure"].as_f64().unwrap();
    assert!(m > 0.0 && m <= 1.0);
    let range = v["start_viable_alpha_deg"].as_array().unwrap();
    let (lo, hi) = (range[0].as_f64().unwrap(), range[1].as_f64().unwrap());
    assert!(lo <= 36.0 && 36.0 <= hi, "{lo}..{hi}");
}

#[test]
fn results_do_not_depend_on_the_threads_and_the_failure_sets_agree() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let run = |threads: &str, set: &str, sub: &str| {
        let o = format!("{out}/{sub}");
        hopsim()
            .env("RAYON_NUM_THREADS", threads)
            .args([
                "viability",
                &vibly(),
                "--states",
                "0.2:0.9:36",
                "--alpha-deg",
                "-10:70:41",
                "--failure-set",
                set,
                "--out",
                &o,
                "--no-plots",
                "--json",
            ])
            .assert()
            .success();
        std::fs::read(format!("{o}/vibly_slip/viability.csv")).unwrap()
    };
    let one = run("1", "hopsim", "a");
    let two = run("2", "hopsim", "b");
    assert_eq!(one, two);
    // Away from measure-zero boundaries hopsim's and vibly's rules fail the same pairs.
    assert_eq!(run("2", "vibly", "c"), one);
}

#[test]
fn viability_input_errors_name_the_flag_or_key() {
    let base = common::BASE;
    let dir = tempfile::tempdir().unwrap();
    let plain = common::write_scenario(dir.path(), "plain.toml", base);
    let plain = plain.to_str().unwrap();
    for (args, says) in [
        (vec![plain], "--states"),
        (vec![plain, "--states", "0.2:0.8:5"], "--alpha-deg"),
        (
            vec![plain, "--states", "0:0.8:5", "--alpha-deg", "0:60:5"],
            "--states",
        ),
        (
            vec![plain, "--states", "0.2:0.8:5", "--alpha-deg", "-95:60:5"],
            "--alpha-deg",
        ),
        (
            vec![plain, "--states", "0.2:0.8", "--alpha-deg", "0:60:5"],
            "--states",
        ),
        (
            vec![
                plain,
                "--states",
                "0.1:0.9:2000",
                "--alpha-deg",
                "0:60:2000",
            ],
            "at most",
        ),
    ] {
        let mut all = vec!["viability"];
        all.extend(&args);
        all.push("--no-plots");
        let out = hopsim().args(&all).assert().code(2).get_output().clone();
        let err = String::from_utf8(out.stderr).unwrap();
        assert!(err.contains(says), "{args:?}: {err}");
    }
    let out = hopsim()
        .args(["viability", &vibly(), "--failure-set", "both"])
        .assert()
        .code(2)
        .get_output()
        .clone();
    assert!(String::from_utf8(out.stderr).unwrap().contains("hopsim"));
}

#[test]
fn the_figure_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    stdout_of(&[
        "viability",
        &vibly(),
        "--states",
        "0.2:0.9:15",
        "--alpha-deg",
        "0:60:13",
        "--out",
        out,
    ]);
    for ext in ["png", "svg"] {
        let p = format!("{out}/vibly_slip/viability.{ext}");
        assert!(std::fs::metadata(&p).unwrap().len() > 1000, "{p}");
    }
    let svg = std::fs::read_to_string(format!("{out}/vibly_slip/viability.svg")).unwrap();
    assert!(svg.contains("viable") && svg.contains("start state"));
}

/// `--set` overrides the scenario as editing its file does; a bad one is an input error.
#[test]
fn viability_set_equals_editing_the_file() {
    let args = [
        "viability",
        "--states",
        "0.2:0.9:8",
        "--alpha-deg",
        "10:40:7",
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
    let k = v["K"].as_f64().unwrap();
    assert!((k - 30e3 / (80.0 * 9.81)).abs() < 1e-9, "{v}");
    common::bad_sets_are_input_errors(&args);
}
