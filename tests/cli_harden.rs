//! Hostile input and hostile surroundings (issue 12's defects): closed pipes and full disks on
//! stdout, special files as input, result folders that would escape `--out`, runaway work, result
//! sets of two runs, and the messages. Each test fails without its fix.

mod common;
use common::{hopsim, repo, seyfarth, write_scenario, BASE};
use hopsim::choice::Choice;
use std::process::{Command as Std, Stdio};

/// The `hopsim` binary's path, for tests that wire its pipes by hand.
fn bin() -> std::path::PathBuf {
    assert_cmd::cargo::cargo_bin("hopsim")
}

// Defect 3: stdout closed or full.

#[test]
fn closed_pipe_on_stdout_ends_quietly() {
    let dir = tempfile::tempdir().unwrap();
    // The reader closes its end before hopsim writes anything.
    let mut child = Std::new(bin())
        .args(["run", &seyfarth(), "--no-plots", "--out"])
        .arg(dir.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "stderr: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(stderr.is_empty(), "a closed pipe is not an error: {stderr}");
    // The files were written all the same.
    assert!(dir.path().join("seyfarth2002/summary.json").exists());
}

#[cfg(target_os = "linux")]
#[test]
fn full_disk_on_stdout_is_exit_1_with_a_message() {
    for args in [
        &["solve", "--vx", "1.6", "--vy", "0.245", "--alpha", "0.5"][..],
        &[
            "solve", "--vx", "1.6", "--vy", "0.245", "--alpha", "0.5", "--json",
        ][..],
    ] {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let out = Std::new(bin())
            .args(args)
            .stdout(full)
            .stderr(Stdio::piped())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "stderr: {stderr}");
        assert!(stderr.contains("standard output"), "{stderr}");
        assert!(stderr.contains("No space left"), "{stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}

/// Runs `hopsim ARGS` in `dir`, expects exit status 2 without a panic, and returns stderr.
fn input_error(dir: &std::path::Path, args: &[&str]) -> String {
    let out = hopsim()
        .current_dir(dir)
        .args(args)
        .timeout(std::time::Duration::from_secs(60))
        .assert()
        .code(2);
    let stderr = String::from_utf8_lossy(&out.get_output().stderr).to_string();
    assert!(!stderr.contains("panicked"), "{stderr}");
    stderr
}

// Defect 4: special files.

#[cfg(unix)]
#[test]
fn fifo_devices_and_huge_files_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe.toml");
    assert!(Std::new("mkfifo").arg(&fifo).status().unwrap().success());
    let fifo = fifo.to_str().unwrap();
    let e = input_error(dir.path(), &["run", fifo]);
    assert!(e.contains("pipe.toml") && e.contains("FIFO"), "{e}");
    let e = input_error(dir.path(), &["paper", "--athletes", fifo, "--no-plots"]);
    assert!(e.contains("--athletes") && e.contains("FIFO"), "{e}");
    for dev in ["/dev/zero", "/dev/urandom"] {
        let e = input_error(dir.path(), &["fixed-points", dev]);
        assert!(e.contains(dev) && e.contains("regular file"), "{e}");
        let e = input_error(dir.path(), &["paper", "--athletes", dev, "--no-plots"]);
        assert!(e.contains(dev) && e.contains("regular file"), "{e}");
    }
    let e = input_error(dir.path(), &["run", "."]);
    assert!(e.contains("a directory"), "{e}");
    let big = dir.path().join("big.toml");
    let f = std::fs::File::create(&big).unwrap();
    f.set_len(11 * 1024 * 1024).unwrap();
    let e = input_error(dir.path(), &["run", big.to_str().unwrap()]);
    assert!(e.contains("big.toml") && e.contains("10 MB"), "{e}");
}

// Defect 1: the folder name derived from the file name.

#[test]
fn a_derived_name_cannot_escape_out() {
    let dir = tempfile::tempdir().unwrap();
    let text = BASE.replace("name = \"base\"\n", "");
    for file in ["...toml", "..toml"] {
        let p = write_scenario(dir.path(), file, &text);
        let out = dir.path().join("nest/out");
        let e = input_error(
            dir.path(),
            &[
                "run",
                p.to_str().unwrap(),
                "--no-plots",
                "--out",
                out.to_str().unwrap(),
            ],
        );
        assert!(e.contains("name") && e.contains("folder name"), "{e}");
        assert!(!dir.path().join("nest/summary.json").exists());
        assert!(!out.join("summary.json").exists());
    }
    // A plain stem is still the folder.
    let p = write_scenario(dir.path(), "plain.toml", &text);
    hopsim()
        .args(["run", p.to_str().unwrap(), "--no-plots", "--out"])
        .arg(dir.path().join("o"))
        .assert()
        .success();
    assert!(dir.path().join("o/plain/summary.json").exists());
}

// Defect 2: unbounded memory and time.

#[test]
fn runaway_trajectories_are_refused_or_skipped() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let cases: [(&str, &str, &[&str]); 6] = [
        (
            "apex_height_m = 1.0",
            "apex_height_m = 1e8",
            &[
                "output.sample_rate_hz",
                "samples",
                "2000000",
                "--no-trajectory",
            ][..],
        ),
        (
            "apex_height_m = 1.0",
            "apex_height_m = 1e308",
            &["start.apex_height_m", "too extreme"][..],
        ),
        (
            "gravity_m_s2 = 9.81",
            "gravity_m_s2 = 1e-15",
            &["energy", "too extreme"][..],
        ),
        (
            "leg_length_m = 1.0",
            "leg_length_m = 1e-308",
            &["too extreme"][..],
        ),
        (
            "steps = 3",
            "steps = 24\n[output]\nsample_rate_hz = 1e6",
            &["sample_rate_hz", "samples"][..],
        ),
        (
            "k_kn_per_m = 20.0",
            "k_kn_per_m = 1e308",
            &["leg.k_kn_per_m", "stiffness K"][..],
        ),
    ];
    for (from, to, needles) in cases {
        let text = BASE.replace(from, to);
        let p = write_scenario(dir.path(), "big.toml", &text);
        let e = input_error(
            dir.path(),
            &[
                "run",
                p.to_str().unwrap(),
                "--no-plots",
                "--out",
                out.to_str().unwrap(),
            ],
        );
        for n in needles {
            assert!(e.contains(n), "{to}: {n:?} not in {e}");
        }
        // No 300-digit numbers.
        assert!(e.len() < 600 && !e.contains("0000000000000000000"), "{e}");
    }
    // Without the trajectory the high apex runs; no trajectory file is written.
    let text = BASE.replace("apex_height_m = 1.0", "apex_height_m = 1e8");
    let p = write_scenario(dir.path(), "high.toml", &text);
    for extra in [&["--no-trajectory"][..], &[][..]] {
        let text = if extra.is_empty() {
            format!("{text}\n[output]\ntrajectory = false\n")
        } else {
            text.clone()
        };
        std::fs::write(&p, text).unwrap();
        hopsim()
            .args([
                "run",
                p.to_str().unwrap(),
                "--no-plots",
                "--out",
                out.to_str().unwrap(),
            ])
            .args(extra)
            .timeout(std::time::Duration::from_secs(60))
            .assert()
            .success();
        assert!(out.join("base/summary.json").exists());
        assert!(!out.join("base/trajectory.csv").exists());
        std::fs::remove_dir_all(out.join("base")).unwrap();
    }
}

/// The trajectory CSV of a scenario file as the library's in-memory run writes it.
fn held_trajectory_csv(path: &std::path::Path, dynamics: hopsim::stance::Dynamics) -> Vec<u8> {
    let s = hopsim::scenario::Scenario::from_file(path).unwrap();
    let out = hopsim::setting::simulate(s, Some(dynamics)).unwrap();
    hopsim::export::csv_records(&out.trajectory_si()).unwrap()
}

/// Every file under `dir` (recursively), relative to it.
/// The names in `dir` that start with a dot (temporary files left behind).
fn hidden_files(dir: &std::path::Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect()
}

fn files_under(dir: &std::path::Path) -> Vec<String> {
    let mut v = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            if e.path().is_dir() {
                todo.push(e.path());
            } else {
                v.push(e.path().strip_prefix(dir).unwrap().display().to_string());
            }
        }
    }
    v.sort();
    v
}

#[test]
fn the_streamed_trajectory_is_the_in_memory_one_byte_for_byte() {
    use hopsim::stance::Dynamics;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    // An apex start, a touchdown start, and a run that fails (its trajectory ends at the failing
    // stance); with every dynamics, some of which fail at once (a header alone).
    let touchdown = BASE.replace(
        "apex_height_m = 1.0\napex_speed_m_s = 5.0",
        "touchdown_vx_m_s = 5.0\ntouchdown_vy_m_s = 0.8",
    );
    let failing = BASE.replace("alpha0_deg = 68.0", "alpha0_deg = 50.0");
    for (i, text) in [BASE.to_string(), touchdown, failing].iter().enumerate() {
        let text = format!("{text}\n[output]\nsample_rate_hz = 2500\n");
        let p = write_scenario(dir.path(), &format!("s{i}.toml"), &text);
        hopsim()
            .args(["run", p.to_str().unwrap(), "--dynamics", "all", "--out"])
            .arg(&out)
            .assert()
            .success();
        for &d in Dynamics::ALL {
            let file = std::fs::read(out.join(format!("base/trajectory_{d}.csv"))).unwrap();
            let want = held_trajectory_csv(&p, d);
            if d == Dynamics::Numerical {
                assert!(want.len() > 1000, "case {i}, {d}: {} bytes", want.len());
            }
            assert!(file == want, "case {i}, {d}: the streamed file differs");
        }
    }
}

#[test]
fn a_trajectory_near_the_sample_limit_is_written_in_full_and_one_over_it_is_refused() {
    use hopsim::scenario::MAX_TRAJECTORY_SAMPLES;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let seyfarth = std::fs::read_to_string(seyfarth()).unwrap();
    let at = |rate: &str| {
        let p = write_scenario(
            dir.path(),
            "s.toml",
            &format!("{seyfarth}\n[output]\nsample_rate_hz = {rate}\n"),
        );
        p.to_str().unwrap().to_string()
    };
    // 24 steps of 0.26 s at 310 kHz: about 1.93 million samples, under the limit.
    let p = at("3.1e5");
    hopsim()
        .args(["run", &p, "--no-plots", "--out"])
        .arg(&out)
        .timeout(std::time::Duration::from_secs(120))
        .assert()
        .success();
    let held = {
        let s = hopsim::scenario::Scenario::from_file(p.as_ref()).unwrap();
        hopsim::setting::simulate(s, None).unwrap()
    };
    let n = held.run.trajectory.len();
    assert!(
        n as u64 > MAX_TRAJECTORY_SAMPLES * 9 / 10 && n as u64 <= MAX_TRAJECTORY_SAMPLES,
        "{n} samples"
    );
    let text = std::fs::read_to_string(out.join("seyfarth2002/trajectory.csv")).unwrap();
    assert_eq!(text.lines().count(), n + 1);
    // Its last row is the held run's last sample.
    let last =
        hopsim::report::SampleSi::new(held.run.trajectory.last().unwrap(), &held.scenario.body);
    let last_row = hopsim::export::csv_records(&[last]).unwrap();
    let last_row = String::from_utf8(last_row).unwrap();
    assert_eq!(text.lines().last(), last_row.lines().nth(1));
    drop(text);
    // 330 kHz: about 2.06 million, over it. The run stops when it gets there, exit 2, and the
    // folder keeps the previous run's complete set (no partial trajectory, no staging left).
    let before = files_under(&out);
    let before_bytes = std::fs::metadata(out.join("seyfarth2002/trajectory.csv"))
        .unwrap()
        .len();
    let e = input_error(
        dir.path(),
        &["run", &at("3.3e5"), "--out", out.to_str().unwrap()],
    );
    for needle in [
        "s.toml",
        "output.sample_rate_hz",
        "2000000 samples",
        "--no-trajectory",
    ] {
        assert!(e.contains(needle), "{needle:?} not in {e}");
    }
    assert_eq!(files_under(&out), before);
    let after = std::fs::metadata(out.join("seyfarth2002/trajectory.csv"))
        .unwrap()
        .len();
    assert_eq!(after, before_bytes);
    // Into a fresh folder: nothing is left at all, not even the folders it created.
    let fresh = dir.path().join("fresh/out");
    input_error(
        dir.path(),
        &["run", &at("3.3e5"), "--out", fresh.to_str().unwrap()],
    );
    assert!(!dir.path().join("fresh").exists());
}

#[test]
fn sweeps_over_the_work_limit_are_refused_and_the_limit_can_be_raised() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    let e = input_error(
        dir.path(),
        &[
            "stability",
            &seyfarth(),
            "--criterion",
            "steps",
            "--k-kn",
            "5:50:1000",
            "--alpha0-deg",
            "50:80:1000",
            "--steps",
            "10000",
            "--out",
            out,
            "--no-plots",
            "--quiet",
        ],
    );
    assert!(e.contains("--max-work") && e.contains("1000000000"), "{e}");
    assert!(!std::path::Path::new(out).join("seyfarth2002").exists());
    let e = input_error(
        dir.path(),
        &[
            "basin",
            &seyfarth(),
            "--steps",
            "10000",
            "--heights",
            "0.95:1.2:2000",
            "--out",
            out,
            "--no-plots",
        ],
    );
    assert!(e.contains("--max-work"), "{e}");
    // A small sweep with a lower limit fails; raised, it runs.
    let small = [
        "stability",
        &seyfarth(),
        "--criterion",
        "steps",
        "--k-kn",
        "10:20:3",
        "--alpha0-deg",
        "60:70:3",
        "--out",
        out,
        "--no-plots",
        "--quiet",
    ];
    let mut low = small.to_vec();
    low.extend(["--max-work", "100"]);
    input_error(dir.path(), &low);
    let mut high = small.to_vec();
    high.extend(["--max-work", "1000"]);
    hopsim().args(&high).assert().success();
}

#[test]
fn sweep_viability_and_continuation_have_a_work_limit_that_can_be_raised() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    let vibly = repo("scenarios/vibly_slip.toml");
    let vibly = vibly.to_str().unwrap();
    // Over the default limit: refused before anything is computed or written (a viability
    // grid has at most 2001 x 2001 pairs, under it).
    let huge: [&[&str]; 1] = [&[
        "sweep",
        &seyfarth(),
        "--axis",
        "leg.k_kn_per_m=5:50:2000",
        "--axis",
        "leg.alpha0_deg=50:80:2000",
        "--criterion",
        "steps",
        "--steps",
        "1000",
        "--quiet",
    ]];
    for args in huge {
        let mut args = args.to_vec();
        args.extend(["--out", out]);
        let e = input_error(dir.path(), &args);
        assert!(
            e.contains("--max-work") && e.contains("1000000000") && e.contains("evaluations"),
            "{e}"
        );
        assert!(!std::path::Path::new(out).exists(), "{args:?}");
    }
    // Small ones: a low limit refuses them (the estimate says how it was counted), a higher one
    // lets them run.
    let small: [(&[&str], &str, &str, &str); 3] = [
        (
            &[
                "sweep",
                &seyfarth(),
                "--axis",
                "leg.k_kn_per_m=10:20:3",
                "--axis",
                "leg.alpha0_deg=60:70:2",
                "--criterion",
                "steps",
                "--steps",
                "10",
                "--quiet",
            ],
            "6 cells x 1 dynamics x (10 steps)",
            "50",
            "60",
        ),
        (
            &[
                "viability",
                vibly,
                "--states",
                "0.5:0.9:5",
                "--alpha-deg",
                "20:40:4",
                "--no-plots",
                "--quiet",
            ],
            "5 states x 4 angles",
            "20",
            "24",
        ),
        (
            &[
                "continuation",
                &seyfarth(),
                "--param",
                "alpha0-deg",
                "--from",
                "66",
                "--to",
                "70",
                "--no-plots",
            ],
            "1 dynamics x 7 fixed-point searches",
            "1000",
            "1050",
        ),
    ];
    for (args, how, low, high) in small {
        let mut a = args.to_vec();
        a.extend(["--out", out, "--max-work", low]);
        let e = input_error(dir.path(), &a);
        assert!(e.contains(how) && e.contains("--max-work"), "{e}");
        let mut a = args.to_vec();
        a.extend(["--out", out, "--max-work", high]);
        hopsim().args(&a).assert().success();
    }
}

#[test]
fn progress_lines_of_sweep_viability_and_basin_when_stderr_is_not_a_terminal() {
    let dir = tempfile::tempdir().unwrap();
    let vibly = repo("scenarios/vibly_slip.toml");
    let cases: [(&[&str], &str); 3] = [
        (
            &[
                "sweep",
                &seyfarth(),
                "--axis",
                "leg.k_kn_per_m=10:20:3",
                "--axis",
                "leg.alpha0_deg=60:70:2",
                "--criterion",
                "steps",
            ],
            "6/6 cells (100 %)",
        ),
        (
            &[
                "viability",
                vibly.to_str().unwrap(),
                "--states",
                "0.5:0.9:5",
                "--alpha-deg",
                "20:40:4",
                "--no-plots",
            ],
            "20/20 cells (100 %)",
        ),
        (
            &[
                "basin",
                &seyfarth(),
                "--heights",
                "0.95:1.05:3",
                "--speeds",
                "4.5:5.5:3",
                "--steps",
                "5",
                "--no-plots",
            ],
            "9/9 cells (100 %)",
        ),
    ];
    for (args, done) in cases {
        // Without --progress a short computation prints nothing on a non-terminal stderr.
        let quiet = hopsim()
            .args(args)
            .arg("--out")
            .arg(dir.path())
            .assert()
            .success();
        let stderr = String::from_utf8_lossy(&quiet.get_output().stderr).to_string();
        assert!(stderr.is_empty(), "{args:?}: {stderr}");
        let a = hopsim()
            .args(args)
            .args(["--progress", "--out"])
            .arg(dir.path())
            .assert()
            .success();
        let stderr = String::from_utf8_lossy(&a.get_output().stderr);
        assert!(stderr.contains("numerical: 0/"), "{args:?}: {stderr}");
        assert!(
            stderr.contains(&format!("numerical: {done}")),
            "{args:?}: {stderr}"
        );
    }
}

#[test]
fn progress_lines_when_stderr_is_not_a_terminal() {
    let dir = tempfile::tempdir().unwrap();
    let a = hopsim()
        .args([
            "stability",
            &seyfarth(),
            "--criterion",
            "steps",
            "--k-kn",
            "10:20:3",
            "--alpha0-deg",
            "60:70:3",
            "--no-plots",
            "--progress",
            "--out",
        ])
        .arg(dir.path())
        .assert()
        .success();
    let stderr = String::from_utf8_lossy(&a.get_output().stderr);
    assert!(stderr.contains("numerical: 0/9 cells"), "{stderr}");
    assert!(stderr.contains("numerical: 9/9 cells (100 %)"), "{stderr}");
}

// Defect 5: result sets.

#[test]
fn stale_temporary_files_of_killed_runs_are_removed() {
    let dir = tempfile::tempdir().unwrap();
    let folder = dir.path().join("seyfarth2002");
    std::fs::create_dir_all(folder.join(".hopsim-staging.999999999.0")).unwrap();
    std::fs::write(folder.join(".hopsim-staging.999999999.0/steps.csv"), "old").unwrap();
    std::fs::write(folder.join(".summary.json.tmp.999999999.3"), "half").unwrap();
    std::fs::write(folder.join(".keep.tmp"), "not ours").unwrap();
    hopsim()
        .args(["run", &seyfarth(), "--no-plots", "--out"])
        .arg(dir.path())
        .assert()
        .success();
    let names: Vec<String> = std::fs::read_dir(&folder)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    let mut sorted = names.clone();
    sorted.sort();
    assert_eq!(
        sorted,
        [
            ".keep.tmp",
            "steps.csv",
            "steps_numerical.csv",
            "summary.json",
            "summary_numerical.json",
            "trajectory.csv",
            "trajectory_numerical.csv"
        ],
        "{names:?}"
    );
}

#[test]
fn a_failed_run_leaves_the_previous_set_untouched() {
    let dir = tempfile::tempdir().unwrap();
    let p = write_scenario(dir.path(), "s.toml", BASE);
    let args = |p: &std::path::Path| {
        vec![
            "run".to_string(),
            p.to_str().unwrap().into(),
            "--out".into(),
            dir.path().join("out").to_str().unwrap().into(),
        ]
    };
    hopsim().args(args(&p)).assert().success();
    let folder = dir.path().join("out/base");
    let before = std::fs::read(folder.join("summary.json")).unwrap();
    // The plots cannot be written: a folder stands where apex.png goes; the data files are
    // written before the plots, and must not replace the previous run's.
    std::fs::remove_file(folder.join("apex.png")).unwrap();
    std::fs::create_dir(folder.join("apex.png")).unwrap();
    std::fs::write(folder.join("apex.png/x"), "x").unwrap();
    std::fs::write(&p, BASE.replace("k_kn_per_m = 20.0", "k_kn_per_m = 21.0")).unwrap();
    let out = hopsim().args(args(&p)).assert().failure();
    let stderr = String::from_utf8_lossy(&out.get_output().stderr).to_string();
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(std::fs::read(folder.join("summary.json")).unwrap(), before);
    let left = hidden_files(&folder);
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn two_concurrent_runs_into_one_folder_leave_one_complete_set() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let scenario = |k: &str| {
        let text = BASE
            .replace("k_kn_per_m = 20.0", &format!("k_kn_per_m = {k}"))
            .replace("steps = 3", "steps = 12");
        write_scenario(dir.path(), &format!("s{k}.toml"), &text)
    };
    let (a, b) = (scenario("20.0"), scenario("21.0"));
    for _ in 0..6 {
        let spawn = |p: &std::path::Path| {
            Std::new(bin())
                .args(["run", p.to_str().unwrap(), "--no-plots", "--out"])
                .arg(&out)
                .stdout(Stdio::null())
                .spawn()
                .unwrap()
        };
        let (mut x, mut y) = (spawn(&a), spawn(&b));
        assert!(x.wait().unwrap().success() && y.wait().unwrap().success());
        let folder = out.join("base");
        let summary: serde_json::Value =
            serde_json::from_slice(&std::fs::read(folder.join("summary.json")).unwrap()).unwrap();
        let k = summary["k_kn_per_m"].as_f64().unwrap();
        // steps.csv and trajectory.csv are of the run summary.json is of.
        let steps = std::fs::read_to_string(folder.join("steps.csv")).unwrap();
        let first_row: Vec<&str> = steps.lines().nth(1).unwrap().split(',').collect();
        let json_row = &summary["steps"][0];
        assert_eq!(
            first_row[1].parse::<f64>().unwrap(),
            json_row["apex_height_m"].as_f64().unwrap(),
            "steps.csv is not of the run with k = {k}"
        );
        let traj = std::fs::read_to_string(folder.join("trajectory.csv")).unwrap();
        let last_t: f64 = traj
            .lines()
            .last()
            .unwrap()
            .split(',')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        let last_apex = summary["steps"].as_array().unwrap().last().unwrap()["apex_time_s"]
            .as_f64()
            .unwrap();
        assert!(
            (last_t - last_apex).abs() < 1e-9,
            "trajectory.csv is not of the run with k = {k}"
        );
        let dot = hidden_files(&folder);
        assert!(dot.is_empty(), "{dot:?}");
    }
}

#[test]
fn a_failing_run_does_not_remove_a_new_folder_another_run_is_preparing() {
    // Run A creates the new folder out/seyfarth2002 and fails (its trajectory goes over the
    // sample limit) while run B, into the same folder, is between creating it and locking it
    // (held there until A has ended by HOPSIM_TEST_PREPARE_WAIT_FOR). A removes the folder it
    // created and found unused; B must still write its complete set.
    let dir = tempfile::tempdir().unwrap();
    let good = seyfarth();
    let text = std::fs::read_to_string(&good).unwrap();
    let failing = write_scenario(
        dir.path(),
        "fail.toml",
        &format!("{text}\n[output]\nsample_rate_hz = 3.3e5\n"),
    );
    let out = dir.path().join("out");
    let folder = out.join("seyfarth2002");
    let go = dir.path().join("go");
    // The set a lone run writes.
    let reference = dir.path().join("reference");
    hopsim()
        .args(["run", &good, "--no-plots", "--out"])
        .arg(&reference)
        .assert()
        .success();
    let expected = files_under(&reference.join("seyfarth2002"));
    assert!(expected.len() >= 3, "{expected:?}");

    let mut a = Std::new(bin())
        .args(["run", failing.to_str().unwrap(), "--no-plots", "--out"])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    while !folder.exists() {
        assert!(
            start.elapsed().as_secs() < 60,
            "run A never created its folder"
        );
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    let b = Std::new(bin())
        .args(["run", &good, "--no-plots", "--out"])
        .arg(&out)
        .env("HOPSIM_TEST_PREPARE_WAIT_FOR", &go)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let a_status = a.wait().unwrap();
    assert_eq!(a_status.code(), Some(2), "run A was to fail");
    std::fs::write(&go, "").unwrap();
    let b = b.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&b.stderr);
    assert!(b.status.success(), "run B failed: {stderr}");
    assert_eq!(files_under(&folder), expected);
    for name in &expected {
        if name.ends_with(".csv") {
            assert_eq!(
                std::fs::read(folder.join(name)).unwrap(),
                std::fs::read(reference.join("seyfarth2002").join(name)).unwrap(),
                "{name}"
            );
        }
    }
    let dot = hidden_files(&folder);
    assert!(dot.is_empty(), "{dot:?}");
}

// Defect 9: one default criterion.

#[test]
fn the_default_criterion_is_the_same_in_code_help_and_readme() {
    use hopsim::scenario::Criterion;
    let default = Criterion::default().name();
    let dir = tempfile::tempdir().unwrap();
    // A scenario without [stability] and a command without --criterion compute it.
    let p = write_scenario(dir.path(), "s.toml", BASE);
    let v = common::json(&[
        "stability",
        p.to_str().unwrap(),
        "--k-kn",
        "10:20:2",
        "--alpha0-deg",
        "60:70:2",
        "--no-plots",
        "--quiet",
        "--json",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert_eq!(v["grid"]["criterion"], default);
    // A [stability] table without criterion too.
    let text = format!("{BASE}\n[stability]\nk_kn_per_m = \"10:20:2\"\nalpha0_deg = \"60:70:2\"\n");
    let s = hopsim::scenario::Scenario::from_str(&text, "x.toml".as_ref()).unwrap();
    assert_eq!(s.stability.unwrap().criterion.name(), default);
    let help = String::from_utf8(common::stdout_of(&["stability", "--help"])).unwrap();
    assert!(
        help.contains(&format!("`stability.criterion`, or {default})")),
        "{help}"
    );
    let readme = std::fs::read_to_string(repo("README.md")).unwrap();
    assert!(readme.contains(&format!(
        "(default `stability.criterion`, else `{default}`)"
    )));
    assert!(readme.contains(&format!("| `stability.criterion` | what each cell of the grid computes | `\"steps\"`, `\"fixed-points\"`, `\"both\"`, `\"basin\"`, `\"min-speed\"`, `\"full-state\"` or `\"step-down\"` | `\"{default}\"` |")));
    // The Seyfarth scenario says what its criterion does.
    let sey = std::fs::read_to_string(repo("scenarios/seyfarth2002.toml")).unwrap();
    assert!(sey.contains("criterion = \"both\""));
    assert!(!sey.contains("stable when the runner survives 24 steps"));
    assert!(sey.contains("the stable region it reports is the fixed-point rule"));
}

// Defect 10: `hopsim paper` from any folder.

#[test]
fn paper_works_from_any_folder() {
    let dir = tempfile::tempdir().unwrap();
    let a = hopsim()
        .current_dir(dir.path())
        .args(["paper", "--out", "out", "--no-plots"])
        .assert()
        .success();
    let stdout = String::from_utf8_lossy(&a.get_output().stdout).to_string();
    assert!(stdout.contains("2AJ, 7KK, 8RM"), "{stdout}");
    let report = std::fs::read_to_string(dir.path().join("out/REPORT.md")).unwrap();
    let shipped = repo("target/harden-paper-root");
    let _ = std::fs::remove_dir_all(&shipped);
    hopsim()
        .current_dir(repo(""))
        .args([
            "paper",
            "--no-plots",
            "--out",
            shipped.to_str().unwrap(),
            "--athletes",
            "scenarios/athletes.toml",
        ])
        .assert()
        .success();
    // The compiled-in file is the shipped one: the same report as with --athletes.
    assert_eq!(
        report,
        std::fs::read_to_string(shipped.join("REPORT.md")).unwrap()
    );
}

// Defect 11: run files carry the dynamics; `all` in run and fixed-points.

#[test]
fn run_files_of_another_dynamics_carry_its_name() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let plain = common::stdout_of(&["run", &seyfarth(), "--no-plots", "--out", out]);
    let folder = dir.path().join("seyfarth2002");
    let read = |n: &str| std::fs::read(folder.join(n)).unwrap();
    let summary = read("summary.json");
    assert_eq!(read("summary_numerical.json"), summary);
    assert_eq!(read("steps_numerical.csv"), read("steps.csv"));
    assert_eq!(read("trajectory_numerical.csv"), read("trajectory.csv"));
    common::stdout_of(&[
        "run",
        &seyfarth(),
        "--no-plots",
        "--out",
        out,
        "--dynamics",
        "geyer",
    ]);
    // The numerical run's files are kept; the plain names are the run asked for.
    assert_eq!(read("summary_numerical.json"), summary);
    let g: serde_json::Value = serde_json::from_slice(&read("summary_geyer.json")).unwrap();
    assert_eq!(g["dynamics"], "geyer");
    assert_eq!(read("summary.json"), read("summary_geyer.json"));
    assert_eq!(read("trajectory.csv"), read("trajectory_geyer.csv"));
    // all: one summary per dynamics; the plain names are the scenario's own dynamics.
    let v = common::json(&[
        "run",
        &seyfarth(),
        "--no-plots",
        "--out",
        out,
        "--dynamics",
        "all",
        "--json",
    ]);
    let names: Vec<&str> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["dynamics"].as_str().unwrap())
        .collect();
    assert_eq!(names, hopsim::stance::Dynamics::NAMES);
    assert_eq!(read("summary.json"), summary);
    for d in hopsim::stance::Dynamics::NAMES {
        let s: serde_json::Value =
            serde_json::from_slice(&read(&format!("summary_{d}.json"))).unwrap();
        assert_eq!(s["dynamics"], *d);
    }
    let text = String::from_utf8(common::stdout_of(&[
        "run",
        &seyfarth(),
        "--no-plots",
        "--out",
        out,
        "--dynamics",
        "all",
    ]))
    .unwrap();
    assert!(text.starts_with(std::str::from_utf8(&plain).unwrap().lines().next().unwrap()));
    assert_eq!(text.matches("outcome:").count(), 4);
    let v = common::json(&["fixed-points", &seyfarth(), "--dynamics", "all", "--json"]);
    let names: Vec<&str> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["dynamics"].as_str().unwrap())
        .collect();
    assert_eq!(names, hopsim::stance::Dynamics::NAMES);
    let one = common::json(&["fixed-points", &seyfarth(), "--dynamics", "geyer", "--json"]);
    assert_eq!(v[2], one);
}

// Defect 7: ranges whose values collide after rounding.

#[test]
fn ranges_whose_values_collide_are_refused_up_front() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let e = input_error(
        dir.path(),
        &[
            "stability",
            &seyfarth(),
            "--k-kn",
            "1:1.0000000000000002:3",
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ],
    );
    assert!(e.contains("--k-kn") && e.contains("collide"), "{e}");
    assert!(!out.exists());
    let text = format!(
        "{BASE}\n[stability]\nk_kn_per_m = \"10:20:2\"\nalpha0_deg = \"60:60.00000000000001:5\"\n"
    );
    let p = write_scenario(dir.path(), "r.toml", &text);
    let e = input_error(
        dir.path(),
        &[
            "stability",
            p.to_str().unwrap(),
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert!(
        e.contains("stability.alpha0_deg") && e.contains("collide"),
        "{e}"
    );
}

// Defect 8: messages.

#[test]
fn messages_are_short_exact_and_said_once() {
    let dir = tempfile::tempdir().unwrap();
    // An OS error once.
    let e = input_error(dir.path(), &["run", "no-such.toml"]);
    assert_eq!(e.matches("No such file").count(), 1, "{e}");
    // No 309-digit numbers.
    let p = write_scenario(
        dir.path(),
        "m.toml",
        &BASE.replace("mass_kg = 80.0", "mass_kg = -1e308"),
    );
    let e = input_error(dir.path(), &["run", p.to_str().unwrap()]);
    assert!(e.contains("-1e308") && e.len() < 300, "{e}");
    // A TOML syntax error does not echo a long line whole.
    let long = format!("{BASE}\nx = [{}\n", "1, ".repeat(100_000));
    let p = write_scenario(dir.path(), "long.toml", &long);
    let e = input_error(dir.path(), &["run", p.to_str().unwrap()]);
    assert!(
        e.contains("long.toml") && e.len() < 2000,
        "{} chars",
        e.len()
    );
    // A negative range works written either way.
    let sey = seyfarth();
    for args in [&["--k-kn", "-5:5:3"][..], &["--k-kn=-5:5:3"][..]] {
        let mut a = vec!["stability", &sey, "--quiet", "--alpha0-deg", "60:70:2"];
        a.extend(args);
        let e = input_error(dir.path(), &a);
        assert!(e.contains("--k-kn") && e.contains("stiffnesses > 0"), "{e}");
    }
    // Enough digits to tell the apex from the touchdown height.
    let near = BASE
        .replace("alpha0_deg = 68.0", "alpha_rad = 1e-8")
        .replace("apex_height_m = 1.0", "apex_height_m = 0.9999999999999999");
    let p = write_scenario(dir.path(), "near.toml", &near);
    let e = input_error(dir.path(), &["run", p.to_str().unwrap()]);
    assert!(e.contains("= 1 m, got 0.9999999999999999 m"), "{e}");
    // The athletes file named as --athletes.
    let e = input_error(
        dir.path(),
        &["paper", "--athletes", "missing.toml", "--no-plots"],
    );
    assert!(e.starts_with("error: --athletes: missing.toml"), "{e}");
    // solve names the failure.
    let e = input_error(
        dir.path(),
        &["solve", "--vx", "0.8", "--vy", "0.5", "--alpha", "0.8"],
    );
    assert!(e.contains("fall") && e.contains("bounces backwards"), "{e}");
    assert!(!e.contains("jumps past"), "{e}");
}

// Defect 6 and a user's athletes file.

/// An athlete of the shipped file (1EO, with its published columns) under another id.
fn published_athlete(id: &str) -> String {
    format!(
        "[[athlete]]\nid = \"{id}\"\ngroup = \"sprint\"\nl0_m = 0.94\nvx_m_s = 8.51\nvy_m_s = 0.72\n\
         VX = 2.79\nVY = 0.25\nalpha_rad_from_vertical = 0.30\n\
         published = {{ k_star = 90.0, t_star = 0.214, t_c_s = 0.067, t_a_s = 0.154, t_s_s = 0.375, l_s_m = 1.87 }}\n\n"
    )
}

/// An athlete whose touchdown (V_X 0.8, V_Y 0.5, alpha 0.8) has no symmetric stance.
const UNSOLVABLE: &str = "[[athlete]]\nid = \"slowpoke\"\ngroup = \"long_distance\"\nl0_m = 1.0\n\
    vx_m_s = 2.5059928172283334\nvy_m_s = 1.5662455107677084\nVX = 0.8\nVY = 0.5\n\
    alpha_rad_from_vertical = 0.8\n\n";

#[test]
fn paper_records_an_athlete_it_cannot_compute_and_grows_linearly() {
    let dir = tempfile::tempdir().unwrap();
    let report_size = |n: usize| {
        let text: String = (0..n)
            .map(|i| published_athlete(&format!("A{i}")))
            .collect();
        let p = write_scenario(dir.path(), &format!("a{n}.toml"), &text);
        let out = dir.path().join(format!("out{n}"));
        hopsim()
            .args([
                "paper",
                "--no-plots",
                "--athletes",
                p.to_str().unwrap(),
                "--out",
            ])
            .arg(&out)
            .assert()
            .success();
        std::fs::metadata(out.join("REPORT.md")).unwrap().len() as f64
    };
    // Every athlete has the same (flagged) published K*: the reasons must not list all others.
    let (r20, r40) = (report_size(20), report_size(40));
    let (r0, per) = (2.0 * r20 - r40, (r40 - r20) / 20.0);
    let r80 = report_size(80);
    assert!(
        (r80 - (r0 + 80.0 * per)).abs() < 0.02 * r80,
        "{r20} {r40} {r80}: not linear"
    );

    // The unsolvable athlete is recorded by name; the others are computed; exit 2 as solve.
    let text = format!("{}{UNSOLVABLE}", published_athlete("ok"));
    let p = write_scenario(dir.path(), "mixed.toml", &text);
    let out = dir.path().join("mixed");
    let e = input_error(
        dir.path(),
        &[
            "paper",
            "--no-plots",
            "--athletes",
            p.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert!(
        e.contains("slowpoke") && e.contains("1 of 2 athletes"),
        "{e}"
    );
    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    assert!(
        report.contains("## Athletes that could not be computed\n\n- slowpoke: "),
        "{report}"
    );
    assert!(report.contains("| ok | "));
    let solve = input_error(
        dir.path(),
        &["solve", "--vx", "0.8", "--vy", "0.5", "--alpha", "0.8"],
    );
    assert!(solve.contains("no symmetric stance"));
}

#[test]
fn a_user_athletes_file_gets_a_table_of_its_athletes() {
    let dir = tempfile::tempdir().unwrap();
    let text = "[[athlete]]\nid = \"me\"\ngroup = \"sprint\"\nl0_m = 0.94\nvx_m_s = 8.51\nvy_m_s = 0.72\n\
                alpha_rad_from_vertical = 0.30\nvideo = { t_c_s = 0.074, t_a_s = 0.156, t_s_s = 0.396, l_s_m = 1.86 }\n";
    let p = write_scenario(dir.path(), "mine.toml", text);
    let out = dir.path().join("out");
    hopsim()
        .args([
            "paper",
            "--no-plots",
            "--athletes",
            p.to_str().unwrap(),
            "--out",
        ])
        .arg(&out)
        .assert()
        .success();
    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    let row = report
        .lines()
        .find(|l| l.starts_with("| me | sprint | (b) |"))
        .expect(&report);
    // K* of the athlete's own touchdown, against hopsim solve.
    let fields: Vec<&str> = row.split('|').map(str::trim).collect();
    let scale = (9.81_f64 * 0.94).sqrt();
    let (vx, vy) = ((8.51 / scale).to_string(), (0.72 / scale).to_string());
    assert_eq!((fields[4], fields[5]), ("2.8024", "0.2371"));
    let solve = common::json(&[
        "solve", "--vx", &vx, "--vy", &vy, "--alpha", "0.3", "--json",
    ]);
    let k: f64 = fields[7].parse().unwrap();
    assert!(
        (k - solve["k_star"].as_f64().unwrap()).abs() < 2e-4,
        "{row}"
    );
    assert!(
        fields[13].starts_with('+') || fields[13].starts_with('-'),
        "{row}"
    );
}

// Defect 13: one naming of stability; `loss_of_stability` says whether a bifurcation is near.

#[test]
fn fixed_points_and_return_map_name_stability_alike() {
    let dir = tempfile::tempdir().unwrap();
    let v = common::json(&["fixed-points", &seyfarth(), "--json"]);
    let hi = &v["fixed_points"][1];
    // Slope +1.687: the saddle-node side, far from the bifurcation.
    assert!(hi["slope"].as_f64().unwrap() > 1.5);
    assert_eq!(hi["near_bifurcation"], false);
    assert_eq!(v["fixed_points"][0]["near_bifurcation"], false);
    let fp = String::from_utf8(common::stdout_of(&["fixed-points", &seyfarth()])).unwrap();
    let rm = String::from_utf8(common::stdout_of(&[
        "return-map",
        &seyfarth(),
        "--no-plots",
        "--out",
        dir.path().to_str().unwrap(),
    ]))
    .unwrap();
    for t in [&fp, &rm] {
        assert!(t.contains("unstable, saddle-node side"), "{t}");
        assert!(!t.contains("saddle-node (slope through +1)"), "{t}");
    }
    // Near a fold (apex speed just above the fold at 4.460179 m/s), the point is near it.
    let text = std::fs::read_to_string(seyfarth())
        .unwrap()
        .replace("apex_speed_m_s = 5.0", "apex_speed_m_s = 4.47");
    let p = write_scenario(dir.path(), "fold.toml", &text);
    let v = common::json(&["fixed-points", p.to_str().unwrap(), "--json"]);
    let near: Vec<bool> = v["fixed_points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["near_bifurcation"].as_bool().unwrap())
        .collect();
    assert!(near.contains(&true), "{v}");
}

// Defect 14: the approximate stance's empty stability region is explained.

#[test]
fn the_empty_approximate_stability_region_is_explained() {
    let dir = tempfile::tempdir().unwrap();
    let v = common::json(&[
        "stability",
        &seyfarth(),
        "--dynamics",
        "all",
        "--k-kn",
        "10:30:5",
        "--alpha0-deg",
        "62:74:7",
        "--no-plots",
        "--quiet",
        "--json",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    let approx = &v["dynamics"]["approximate"];
    assert_eq!(approx["stable_cells"], 0);
    let note = approx["note"].as_str().unwrap();
    assert!(
        note.contains("L theta'^2") && note.contains("Geyer"),
        "{note}"
    );
    assert!(v["dynamics"]["geyer"]["stable_cells"].as_u64().unwrap() > 0);
    assert!(v["dynamics"]["geyer"].get("note").is_none());
    let readme = std::fs::read_to_string(repo("README.md")).unwrap();
    assert!(readme.contains(hopsim::report::APPROXIMATE_STABILITY_NOTE));
    let out = dir.path().join("paper");
    hopsim()
        .args(["paper", "--no-plots", "--out"])
        .arg(&out)
        .assert()
        .success();
    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    assert!(report.contains("## The approximate stance and stability"));
    assert!(report.contains(hopsim::report::APPROXIMATE_STABILITY_NOTE));
}

// `hopsim solve` with SI inputs.

#[test]
fn solve_takes_si_inputs_and_reports_si_values() {
    // Seyfarth's runner: 80 kg, l0 1 m, touchdown from an apex 1 m high at 5 m/s, alpha0 68 deg.
    let (m, l0, g) = (80.0_f64, 1.0_f64, hopsim::model::STANDARD_GRAVITY);
    let alpha = (90.0_f64 - 68.0).to_radians();
    let vy = (2.0 * g * (1.0 - l0 * alpha.cos())).sqrt();
    let (vx_s, vy_s) = (5.0.to_string(), vy.to_string());
    let si = common::json(&[
        "solve",
        "--mass-kg",
        "80",
        "--leg-length-m",
        "1",
        "--vx-m-s",
        &vx_s,
        "--vy-m-s",
        &vy_s,
        "--alpha0-deg",
        "68",
        "--json",
    ]);
    let s = (g * l0).sqrt();
    let (fx, fy) = ((5.0 / s).to_string(), (vy / s).to_string());
    let dimless = common::json(&[
        "solve",
        "--vx",
        &fx,
        "--vy",
        &fy,
        "--alpha",
        &alpha.to_string(),
        "--json",
    ]);
    for key in ["k_star", "t_star", "k_tilde_star"] {
        let (a, b) = (si[key].as_f64().unwrap(), dimless[key].as_f64().unwrap());
        assert!((a - b).abs() < 1e-9 * b.abs(), "{key}: {a} against {b}");
    }
    let k = si["k_star"].as_f64().unwrap();
    let k_kn = si["k_kn_per_m"].as_f64().unwrap();
    assert!(
        (k_kn - k * m * g / l0 / 1000.0).abs() < 1e-9 * k_kn,
        "{k_kn}"
    );
    let t = si["t_star"].as_f64().unwrap();
    let tc = si["contact_time_s"].as_f64().unwrap();
    assert!((tc - t * (l0 / g).sqrt()).abs() < 1e-12, "{tc}");
    // The stiffness of a symmetric stance is the one the run of this setting would need:
    // about 20 kN/m gives a nearly periodic gait there (Seyfarth's setting), same magnitude.
    assert!(k_kn > 5.0 && k_kn < 60.0, "{k_kn}");
    let text = String::from_utf8(common::stdout_of(&[
        "solve",
        "--mass-kg",
        "80",
        "--leg-length-m",
        "1",
        "--vx-m-s",
        &vx_s,
        "--vy-m-s",
        &vy_s,
        "--alpha0-deg",
        "68",
    ]))
    .unwrap();
    assert!(text.contains("kN/m") && text.contains("t_c*"), "{text}");
    // Mixed or partial inputs are input errors naming the flags.
    let dir = tempfile::tempdir().unwrap();
    let e = input_error(dir.path(), &["solve", "--vx", "1.6", "--mass-kg", "80"]);
    assert!(e.contains("not both") && e.contains("--mass-kg"), "{e}");
    let e = input_error(
        dir.path(),
        &["solve", "--mass-kg", "80", "--leg-length-m", "1"],
    );
    assert!(e.contains("--vx-m-s") && e.contains("missing"), "{e}");
    let e = input_error(
        dir.path(),
        &[
            "solve",
            "--mass-kg",
            "80",
            "--leg-length-m",
            "1",
            "--vx-m-s",
            "5",
            "--vy-m-s",
            "1",
            "--alpha0-deg",
            "95",
        ],
    );
    assert!(e.contains("--alpha0-deg"), "{e}");
    let e = input_error(dir.path(), &["solve"]);
    assert!(e.contains("missing touchdown"), "{e}");
}

// Defect 8: user text quoted in messages is cut.

#[test]
fn long_keys_and_values_are_quoted_cut_in_messages() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    // In a scenario file: a 1 MB key, table name, value, range and name.
    let mb = "z".repeat(1 << 20);
    let seyfarth_text = std::fs::read_to_string(seyfarth()).unwrap();
    let files = [
        format!("{BASE}\n[leg.extra]\n{mb} = 3\n"),
        format!("{BASE}\n[{mb}]\na = 1\n"),
        BASE.replace(
            "name = \"base\"",
            &format!("name = \"{}\"", "n/".repeat(1 << 19)),
        ),
        BASE.replace(
            "[simulation]",
            &format!("[simulation]\ndynamics = \"{mb}\""),
        ),
        BASE.replace("k_kn_per_m = 20.0", &format!("stiffness = \"{mb}\"")),
        seyfarth_text.replace("\"5:50:46\"", &format!("\"{mb}\"")),
    ];
    for (i, text) in files.iter().enumerate() {
        let p = write_scenario(dir.path(), "long.toml", text);
        let command = if i == 5 { "stability" } else { "run" };
        let e = input_error(
            dir.path(),
            &[command, p.to_str().unwrap(), "--no-plots", "--out", out],
        );
        assert!(
            e.len() < 1000,
            "case {i}: {} bytes: {}",
            e.len(),
            &e[..2000.min(e.len())]
        );
        assert!(e.contains("long.toml"), "case {i}: {e}");
    }
    // On the command line (an argument is at most 128 KiB on Linux): 100,000 characters.
    let long = "x".repeat(100_000);
    let s = seyfarth();
    let args: Vec<Vec<String>> = [
        vec!["run", &s, "--set", &format!("{long}=1")],
        vec!["run", &s, "--set", &format!("leg.{long}=1")],
        vec!["run", &s, "--set", &format!("leg.k_kn_per_m={long}")],
        vec!["run", &s, "--set", &long],
        vec!["run", &s, "--dynamics", &long],
        vec!["run", &s, "--steps-window", &long],
        vec!["run", &s, "--format", &long],
        vec!["run", &s, "--width-mm", &long],
        vec!["stability", &s, "--k-kn", &long],
        vec!["stability", &s, "--k-kn", &format!("1:2:{long}")],
        vec!["stability", &s, "--criterion", &long],
        vec!["stability", &s, "--shard", &long],
        vec!["stability", &s, "--retraction-deg-s", &long],
        vec![
            "stability",
            &s,
            "--criterion",
            "min-speed",
            "--speed-range",
            &long,
        ],
        vec![
            "sweep",
            &s,
            "--criterion",
            "steps",
            "--axis",
            &format!("{long}=1:2:3"),
        ],
        vec![
            "sweep",
            &s,
            "--criterion",
            "steps",
            "--axis",
            &format!("leg.k_kn_per_m={long}"),
        ],
        vec!["return-map", &s, "--zoom", &long],
        vec!["basin", &s, "--heights", &long],
        vec!["viability", &s, "--states", &long],
        vec![
            "continuation",
            &s,
            "--param",
            &long,
            "--from",
            "1",
            "--to",
            "2",
        ],
        vec!["solve", "--vx", &long, "--vy", "1", "--alpha", "0.5"],
    ]
    .iter()
    .map(|a| a.iter().map(|x| x.to_string()).collect())
    .collect();
    for a in &args {
        let mut a: Vec<&str> = a.iter().map(String::as_str).collect();
        if a[0] != "solve" {
            a.extend(["--out", out]);
        }
        let e = input_error(dir.path(), &a);
        assert!(
            e.len() < 1000 && e.contains("more characters"),
            "{:?}: {} bytes: {}",
            &a[..3],
            e.len(),
            &e[..2000.min(e.len())]
        );
    }
}

#[test]
fn a_long_trajectory_is_drawn_from_the_same_bounded_samples_by_run_and_plot() {
    // 24 steps at 50 kHz: about 312,000 samples, over the 250,000 the figures draw.
    let dir = tempfile::tempdir().unwrap();
    let seyfarth_text = std::fs::read_to_string(seyfarth()).unwrap();
    let p = write_scenario(
        dir.path(),
        "long.toml",
        &format!("{seyfarth_text}\n[output]\nsample_rate_hz = 5e4\n"),
    );
    hopsim()
        .args(["run", p.to_str().unwrap(), "--format", "svg", "--out"])
        .arg(dir.path())
        .assert()
        .success();
    let folder = dir.path().join("seyfarth2002");
    let rows = std::fs::read_to_string(folder.join("trajectory.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    assert!(rows > 250_000, "{rows} samples");
    let redrawn = dir.path().join("redrawn");
    hopsim()
        .arg("plot")
        .arg(folder.join("trajectory.csv"))
        .args(["--kind", "trajectory", "--format", "svg", "--out"])
        .arg(&redrawn)
        .assert()
        .success();
    let run_svg = std::fs::read(folder.join("trajectory.svg")).unwrap();
    let plot_svg = std::fs::read(redrawn.with_extension("svg")).unwrap();
    assert!(run_svg == plot_svg, "the redrawn figure differs");
}
