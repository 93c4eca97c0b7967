//! Hostile input and hostile surroundings (issue 12's defects): closed pipes and full disks on
//! stdout, special files as input, result folders that would escape `--out`, runaway work, result
//! sets of two runs, and the messages. Each test fails without its fix.

mod common;
use common::{hopsim, repo, seyfarth, write_scenario, BASE};
use predicates::prelude::*;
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
        &["solve", "--vx", "1.6", "--vy", "0.245", "--alpha", "0.5", "--json"][..],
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
