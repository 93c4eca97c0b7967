//! Shards and `hopsim merge`: for 1, 2, 3 and 7 shards of grids whose cell counts they do not
//! divide, the merge writes the unsharded run's files byte for byte (sweep in CSV and Parquet,
//! stability with its figures); a missing, duplicated or foreign part is an input error (exit
//! 2) that names it; `--shard slurm` reads the array task's variables.

mod common;

use common::{hopsim, seyfarth, stdout_of};
use std::path::{Path, PathBuf};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// 25 cells: 2, 3 and 7 shards do not divide them.
fn sweep_args(scenario: &str) -> Vec<String> {
    [
        "sweep",
        scenario,
        "--axis",
        "leg.K=20:30:5",
        "--axis",
        "leg.alpha0_deg=64:72:5",
        "--axis",
        "start.apex_speed_m_s=5:5:1",
        "--criterion",
        "steps",
        "--steps",
        "10",
        "--quiet",
    ]
    .map(String::from)
    .to_vec()
}

/// 25 cells, every dynamics (and so the comparison figure).
fn stability_args(scenario: &str) -> Vec<String> {
    [
        "stability",
        scenario,
        "--k-kn",
        "15:35:5",
        "--alpha0-deg",
        "62:74:5",
        "--criterion",
        "both",
        "--steps",
        "10",
        "--dynamics",
        "all",
        "--quiet",
    ]
    .map(String::from)
    .to_vec()
}

fn run(args: &[String], extra: &[&str]) {
    let mut a: Vec<&str> = args.iter().map(String::as_str).collect();
    a.extend(extra);
    stdout_of(&a);
}

/// The files of a folder (not the parts and manifests), sorted.
fn files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| !p.to_string_lossy().contains(".part-"))
        .collect();
    v.sort();
    v
}

fn assert_same_files(whole: &Path, merged: &Path, what: &str) {
    let w = files(whole);
    let m = files(merged);
    let names = |v: &[PathBuf]| -> Vec<String> {
        v.iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect()
    };
    assert_eq!(names(&w), names(&m), "{what}: the same files");
    assert!(!w.is_empty());
    for (a, b) in w.iter().zip(&m) {
        assert!(
            std::fs::read(a).unwrap() == std::fs::read(b).unwrap(),
            "{what}: {} differs from the unsharded run's",
            b.display()
        );
    }
}

fn merge(dir: &Path) {
    stdout_of(&["merge", s(dir)]);
}

fn merge_error(dir: &Path) -> String {
    let out = hopsim()
        .args(["merge", s(dir)])
        .assert()
        .code(2)
        .get_output()
        .clone();
    String::from_utf8(out.stderr).unwrap()
}

#[test]
fn merged_shards_are_the_unsharded_files() {
    let tmp = tempfile::tempdir().unwrap();
    let sc = seyfarth();
    for (what, args, extra) in [
        ("sweep csv", sweep_args(&sc), vec![]),
        (
            "sweep parquet",
            sweep_args(&sc),
            vec!["--format", "parquet"],
        ),
        ("stability", stability_args(&sc), vec![]),
    ] {
        let whole = tmp.path().join(format!("{what}-whole"));
        let mut e = extra.clone();
        e.extend(["--out", s(&whole)]);
        run(&args, &e);
        let whole = whole.join("seyfarth2002");
        for n in [1usize, 2, 3, 7] {
            let out = tmp.path().join(format!("{what}-{n}"));
            // In reverse order, to show that the order of the shards does not matter.
            for i in (1..=n).rev() {
                let shard = format!("{i}/{n}");
                let mut e = extra.clone();
                e.extend(["--out", s(&out), "--shard", &shard]);
                run(&args, &e);
            }
            let dir = out.join("seyfarth2002");
            merge(&dir);
            assert_same_files(&whole, &dir, &format!("{what}, {n} shards"));
        }
    }
}

/// A sweep of more cells than one slice of the computation (16384): its files, written slice
/// by slice, equal those merged from two shards of one slice each, in CSV and in Parquet.
#[test]
fn a_sweep_over_several_slices_equals_its_merged_shards() {
    let tmp = tempfile::tempdir().unwrap();
    let sc = seyfarth();
    let args: Vec<String> = [
        "sweep",
        sc.as_str(),
        "--axis",
        "leg.K=10:40:130",
        "--axis",
        "leg.alpha0_deg=55:75:130",
        "--criterion",
        "steps",
        "--steps",
        "6",
        "--dynamics",
        "geyer",
        "--quiet",
    ]
    .map(String::from)
    .to_vec();
    for format in ["csv", "parquet"] {
        let whole = tmp.path().join(format!("whole-{format}"));
        run(&args, &["--format", format, "--out", s(&whole)]);
        let out = tmp.path().join(format!("shards-{format}"));
        for shard in ["1/2", "2/2"] {
            run(
                &args,
                &["--format", format, "--out", s(&out), "--shard", shard],
            );
        }
        let dir = out.join("seyfarth2002");
        merge(&dir);
        assert_same_files(&whole.join("seyfarth2002"), &dir, format);
    }
}

#[test]
fn missing_duplicated_and_foreign_parts_are_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let sc = seyfarth();
    let args = sweep_args(&sc);
    let shards = |out: &Path, n: usize, which: &[usize], extra: &[&str]| {
        for &i in which {
            let shard = format!("{i}/{n}");
            let mut e = vec!["--out", s(out), "--shard", &shard];
            e.extend(extra);
            run(&args, &e);
        }
    };

    // Missing: part 2 of 3.
    let out = tmp.path().join("missing");
    shards(&out, 3, &[1, 3], &[]);
    let dir = out.join("seyfarth2002");
    let e = merge_error(&dir);
    assert!(
        e.contains(
            "cells 8..16 of 25 are in no part: missing part 2 of 3 (sweep.part-2-of-3.json)"
        ),
        "{e}"
    );

    // Duplicated: the cells of 1/2 are also in 1/3 and 2/3.
    let out = tmp.path().join("duplicated");
    shards(&out, 3, &[1, 2, 3], &[]);
    shards(&out, 2, &[1], &[]);
    let e = merge_error(&out.join("seyfarth2002"));
    assert!(e.contains("duplicated part: cells 0..8 are in both"), "{e}");
    assert!(e.contains("sweep.part-1-of-2.json"), "{e}");

    // Foreign: another grid.
    let out = tmp.path().join("grid");
    shards(&out, 2, &[1], &[]);
    let mut other = args.clone();
    other[3] = "leg.K=20:31:5".into();
    let mut e = other.iter().map(String::as_str).collect::<Vec<_>>();
    e.extend(["--out", s(&out), "--shard", "2/2"]);
    stdout_of(&e);
    let e = merge_error(&out.join("seyfarth2002"));
    assert!(
        e.contains("sweep.part-2-of-2.json: foreign part: its grid")
            && e.contains("it belongs to another grid"),
        "{e}"
    );

    // Foreign: another scenario (an override changes its content).
    let out = tmp.path().join("scenario");
    shards(&out, 2, &[1], &[]);
    shards(&out, 2, &[2], &["--set", "body.mass_kg=81"]);
    let e = merge_error(&out.join("seyfarth2002"));
    assert!(
        e.contains("foreign part: its scenario_hash") && e.contains("another scenario"),
        "{e}"
    );

    // A part file that is not there, or cut short.
    let out = tmp.path().join("lost");
    shards(&out, 2, &[1, 2], &[]);
    let dir = out.join("seyfarth2002");
    let part = dir.join("sweep_numerical.part-2-of-2.csv");
    let text = std::fs::read_to_string(&part).unwrap();
    let cut: String = text.lines().take(3).map(|l| format!("{l}\n")).collect();
    std::fs::write(&part, cut).unwrap();
    let e = merge_error(&dir);
    assert!(e.contains("an incomplete part"), "{e}");
    std::fs::remove_file(&part).unwrap();
    let e = merge_error(&dir);
    assert!(
        e.contains("part 2 of 2 listed in") && e.contains("cannot be read"),
        "{e}"
    );

    // Nothing to merge.
    let e = merge_error(tmp.path());
    assert!(e.contains("no shard manifests"), "{e}");
}

#[test]
fn shard_slurm_reads_the_array_variables() {
    let tmp = tempfile::tempdir().unwrap();
    let sc = seyfarth();
    let args = sweep_args(&sc);
    let out = tmp.path().join("slurm");
    let mut a: Vec<&str> = args.iter().map(String::as_str).collect();
    a.extend(["--out", s(&out), "--shard", "slurm", "--json"]);
    // A 0-based array of 3 tasks.
    for id in ["0", "1", "2"] {
        let json = hopsim()
            .args(&a)
            .env("SLURM_ARRAY_TASK_ID", id)
            .env("SLURM_ARRAY_TASK_MIN", "0")
            .env("SLURM_ARRAY_TASK_MAX", "2")
            .env("SLURM_ARRAY_TASK_COUNT", "3")
            .assert()
            .success()
            .get_output()
            .stdout
            .clone();
        let v: serde_json::Value = serde_json::from_slice(&json).unwrap();
        let i: usize = id.parse::<usize>().unwrap() + 1;
        assert_eq!(v["shard"]["shard"], format!("{i}/3"));
    }
    merge(&out.join("seyfarth2002"));
    let whole = tmp.path().join("whole");
    run(&args, &["--out", s(&whole)]);
    assert_same_files(
        &whole.join("seyfarth2002"),
        &out.join("seyfarth2002"),
        "slurm",
    );

    // Unset or garbage variables.
    let err = |vars: &[(&str, &str)]| {
        let mut c = hopsim();
        c.args(&a).env_remove("SLURM_ARRAY_TASK_ID");
        for (k, v) in vars {
            c.env(k, v);
        }
        String::from_utf8(c.assert().code(2).get_output().stderr.clone()).unwrap()
    };
    assert!(err(&[]).contains("--shard slurm: SLURM_ARRAY_TASK_ID is not set"));
    assert!(err(&[
        ("SLURM_ARRAY_TASK_ID", "two"),
        ("SLURM_ARRAY_TASK_COUNT", "3")
    ])
    .contains("SLURM_ARRAY_TASK_ID must be a non-negative integer, got \"two\""));
    let e = hopsim()
        .args(["stability", &sc, "--shard", "4/3", "--out", s(tmp.path())])
        .assert()
        .code(2)
        .get_output()
        .stderr
        .clone();
    assert!(String::from_utf8(e)
        .unwrap()
        .contains("--shard: expected I/N"));
}
