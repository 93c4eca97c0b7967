//! Inputs from anywhere (manifests and results copied between machines, edited or damaged):
//! each test reproduces a defect of the hostile-input battery and fails without its fix.

mod common;
use common::{hopsim, seyfarth};
use std::path::Path;

/// Runs `args`, expecting an input error (exit 2); returns stderr.
fn input_error(args: &[&str]) -> String {
    let out = hopsim().args(args).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {out:?}");
    String::from_utf8(out.stderr).unwrap()
}

fn ok(args: &[&str]) {
    let out = hopsim().args(args).output().unwrap();
    assert!(out.status.success(), "{args:?}: {out:?}");
}

/// N4: a manifest's shard `{"index": 2, "count": 0}` divided by zero in `merge` (exit 101);
/// the shard is now checked as the manifest is read.
#[test]
fn a_manifest_shard_out_of_range_is_an_input_error() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let s = seyfarth();
    for i in 1..=3 {
        let shard = format!("{i}/3");
        ok(&[
            "sweep",
            &s,
            "--axis",
            "leg.K=10:20:9",
            "--criterion",
            "steps",
            "--shard",
            &shard,
            "--out",
            out,
            "--quiet",
        ]);
    }
    let folder = dir.path().join("seyfarth2002");
    let manifest = folder.join("sweep.part-2-of-3.json");
    for (from, to) in [
        ("\"count\": 3", "\"count\": 0"),
        ("\"index\": 2", "\"index\": 0"),
    ] {
        let text = std::fs::read_to_string(&manifest).unwrap();
        let good = text.clone();
        assert!(text.contains(from), "{text}");
        std::fs::write(&manifest, text.replace(from, to)).unwrap();
        let e = input_error(&["merge", folder.to_str().unwrap()]);
        assert!(
            e.contains("sweep.part-2-of-3.json: not a shard manifest: shard: expected an index from 1 to the count"),
            "{e}"
        );
        std::fs::write(&manifest, good).unwrap();
    }
    // Untouched, the parts merge.
    ok(&["merge", folder.to_str().unwrap()]);
}

/// N4: a continuation CSV with a branch number of 1e18 made `plot` allocate that many
/// branches (capacity overflow, exit 101); a branch number must be below the rows' count.
#[test]
fn a_continuation_branch_number_beyond_the_rows_is_an_input_error() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    ok(&[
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
    ]);
    let csv = Path::new(out).join("seyfarth2002/continuation_numerical.csv");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    assert!(lines[1].starts_with("0,"), "{}", lines[1]);
    lines[1] = lines[1].replacen("0,", "1000000000000000000,", 1);
    std::fs::write(&csv, lines.join("\n") + "\n").unwrap();
    let e = input_error(&["plot", csv.to_str().unwrap()]);
    assert!(
        e.contains("row 2, column 'branch': expected a branch number below the number of rows"),
        "{e}"
    );
}

/// N9: a stiffness axis in kN/m whose dimensionless value overflows (`--k-kn 1e308:1e308:1`)
/// exited 0 with an empty K column; it is an input error naming the flag.
#[test]
fn a_stiffness_axis_that_overflows_is_an_input_error() {
    let s = seyfarth();
    for cmd in ["stability", "validity"] {
        let e = input_error(&[
            cmd,
            &s,
            "--k-kn",
            "1e308:1e308:1",
            "--alpha0-deg",
            "60:70:3",
            "--no-plots",
        ]);
        assert!(
            e.contains("--k-kn: the dimensionless stiffness K = k l0 / (m g) of this axis is not a finite number"),
            "{cmd}: {e}"
        );
    }
}
