//! `hopsim sweep` and `--set`: overrides equal editing the file, sweep tables over one to four
//! axes (matching `hopsim stability` where they overlap), invalid cells recorded with their
//! reasons, Parquet holding the CSV's values.

mod common;

use common::{hopsim, stdout_of, write_scenario, BASE};
use std::path::Path;

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `--set` gives the outputs of the file edited to hold the values, for every command that
/// takes it.
#[test]
fn set_equals_editing_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let base = write_scenario(dir.path(), "a.toml", BASE);
    let edited = write_scenario(
        dir.path(),
        "b.toml",
        &BASE
            .replace("k_kn_per_m = 20.0", "K = 30")
            .replace("apex_speed_m_s = 5.0", "apex_speed_m_s = 6"),
    );
    let sets = ["--set", "leg.K=30", "--set", "start.apex_speed_m_s=6"];
    for cmd in [
        vec!["run", "--json", "--no-plots"],
        vec!["fixed-points", "--json"],
        vec!["return-map", "--json", "--no-plots", "--points", "20"],
        vec![
            "stability",
            "--json",
            "--no-plots",
            "--quiet",
            "--K",
            "20:30:2",
            "--alpha0-deg",
            "66:68:2",
            "--criterion",
            "steps",
        ],
    ] {
        let out_a = dir.path().join("out-a");
        let out_b = dir.path().join("out-b");
        let mut a: Vec<&str> = vec![cmd[0], s(&base)];
        a.extend(&cmd[1..]);
        a.extend(sets);
        let mut b: Vec<&str> = vec![cmd[0], s(&edited)];
        b.extend(&cmd[1..]);
        if cmd[0] != "fixed-points" {
            a.extend(["--out", s(&out_a)]);
            b.extend(["--out", s(&out_b)]);
        }
        let ja = String::from_utf8(stdout_of(&a)).unwrap();
        let jb = String::from_utf8(stdout_of(&b)).unwrap();
        // The same results; only the output folder (and the file) differ in the summary.
        let norm =
            |t: &str, out: &Path, file: &Path| t.replace(s(out), "OUT").replace(s(file), "FILE");
        assert_eq!(
            norm(&ja, &out_a, &base),
            norm(&jb, &out_b, &edited),
            "{}",
            cmd[0]
        );
        if cmd[0] != "fixed-points" {
            for entry in std::fs::read_dir(out_b.join("base")).unwrap() {
                let name = entry.unwrap().file_name();
                let (x, y) = (
                    std::fs::read(out_a.join("base").join(&name)).unwrap(),
                    std::fs::read(out_b.join("base").join(&name)).unwrap(),
                );
                if name.to_string_lossy().ends_with(".json") {
                    let t =
                        |v: &[u8], out: &Path, f: &Path| norm(&String::from_utf8_lossy(v), out, f);
                    assert_eq!(t(&x, &out_a, &base), t(&y, &out_b, &edited), "{name:?}");
                } else {
                    assert!(x == y, "{}: {name:?} differs", cmd[0]);
                }
            }
        }
    }
}

#[test]
fn set_errors_name_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    let base = write_scenario(dir.path(), "a.toml", BASE);
    let err = |args: &[&str]| {
        let out = hopsim().args(args).assert().code(2).get_output().clone();
        String::from_utf8(out.stderr).unwrap()
    };
    let e = err(&["run", s(&base), "--set", "leg.k_kn_per_m=-3", "--no-plots"]);
    assert!(
        e.contains("leg.k_kn_per_m: expected a positive finite stiffness in kN/m, got -3 (from --set leg.k_kn_per_m=-3)"),
        "{e}"
    );
    let e = err(&["fixed-points", s(&base), "--set", "leg.kk=3"]);
    assert!(
        e.contains("leg.kk: unknown key, expected one of `k_kn_per_m`"),
        "{e}"
    );
    let e = err(&["fixed-points", s(&base), "--set", "leg.K"]);
    assert!(e.contains("--set: expected KEY=VALUE"), "{e}");
}

/// The columns of a CSV file: header and rows of fields.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|rec| rec.unwrap().iter().map(String::from).collect())
        .collect();
    (header, rows)
}

fn col(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

/// A four-axis sweep's rows at the scenario's own speed and mass are `hopsim stability`'s
/// rows of the same stiffness and angle, field for field.
#[test]
fn four_axis_rows_match_stability() {
    let dir = tempfile::tempdir().unwrap();
    let sc = common::seyfarth();
    let out = dir.path().join("out");
    stdout_of(&[
        "sweep",
        &sc,
        "--axis",
        "leg.k_kn_per_m=15:35:5",
        "--axis",
        "start.apex_speed_m_s=4:5:2",
        "--axis",
        "leg.alpha0_deg=62:74:4",
        "--axis",
        "body.mass_kg=80:90:2",
        "--criterion",
        "both",
        "--steps",
        "12",
        "--quiet",
        "--out",
        s(&out),
    ]);
    stdout_of(&[
        "stability",
        &sc,
        "--k-kn",
        "15:35:5",
        "--alpha0-deg",
        "62:74:4",
        "--criterion",
        "both",
        "--steps",
        "12",
        "--quiet",
        "--no-plots",
        "--out",
        s(&out),
    ]);
    let (sh, sweep) = read_csv(&out.join("seyfarth2002/sweep_numerical.csv"));
    let (th, stab) = read_csv(&out.join("seyfarth2002/stability_numerical.csv"));
    assert_eq!(
        sh[..4],
        [
            "leg.k_kn_per_m",
            "start.apex_speed_m_s",
            "leg.alpha0_deg",
            "body.mass_kg"
        ]
    );
    assert_eq!(sweep.len(), 5 * 2 * 4 * 2);
    // The first axis varies slowest, the last fastest.
    assert_eq!(sweep[1][3], "90");
    assert_eq!(sweep[2][2], "66");
    let measure: Vec<&str> = [
        "steps",
        "survived",
        "failure",
        "fixed_points",
        "stable_apex_height_m",
        "stable_apex_height",
        "slope",
        "stable",
        "in_stable_region",
    ]
    .to_vec();
    let mut matched = 0;
    let mut stable = 0;
    for row in &sweep {
        if row[1] != "5" || row[3] != "80" {
            continue;
        }
        assert_eq!(row[col(&sh, "reason")], "");
        let other = stab
            .iter()
            .find(|r| r[col(&th, "k_kn_per_m")] == row[0] && r[col(&th, "alpha0_deg")] == row[2])
            .unwrap_or_else(|| panic!("no stability row for {row:?}"));
        for m in &measure {
            assert_eq!(row[col(&sh, m)], other[col(&th, m)], "{m} at {row:?}");
        }
        matched += 1;
        stable += usize::from(row[col(&sh, "in_stable_region")] == "true");
    }
    assert_eq!(matched, stab.len());
    // Not a vacuous comparison: both kinds of cells are there.
    assert!(stable > 0 && stable < matched, "{stable} of {matched}");
    // The other speeds and masses give other results somewhere.
    let differs = sweep.iter().any(|r| {
        r[1] == "4" && {
            let same = sweep
                .iter()
                .find(|q| q[0] == r[0] && q[1] == "5" && q[2] == r[2] && q[3] == r[3])
                .unwrap();
            same[col(&sh, "stable_apex_height")] != r[col(&sh, "stable_apex_height")]
        }
    });
    assert!(differs);
}

/// A cell that is not a valid scenario is a row with its reason; the others are computed.
#[test]
fn invalid_cells_have_reasons() {
    let dir = tempfile::tempdir().unwrap();
    let base = write_scenario(dir.path(), "a.toml", BASE);
    let out = dir.path().join("out");
    let json = stdout_of(&[
        "sweep",
        s(&base),
        "--axis",
        "leg.alpha0_deg=0:60:3",
        "--axis",
        "start.apex_height_m=0.9:1:2",
        "--criterion",
        "steps",
        "--quiet",
        "--json",
        "--out",
        s(&out),
    ]);
    let v: serde_json::Value = serde_json::from_slice(&json).unwrap();
    let (h, rows) = read_csv(&out.join("base/sweep_numerical.csv"));
    let reason = col(&h, "reason");
    let steps = col(&h, "steps");
    let by = |a: &str, y: &str| rows.iter().find(|r| r[0] == a && r[1] == y).unwrap();
    // alpha0 = 0 is outside (0, 90).
    for y in ["0.9", "1"] {
        let r = by("0", y);
        assert_eq!(
            r[reason],
            "leg.alpha0_deg: expected an angle of attack from the horizontal in degrees, in (0, 90), got 0"
        );
        assert_eq!(r[steps], "");
    }
    // alpha0 = 30 deg puts the touchdown at l0 cos(60 deg) = 0.5 m; alpha0 = 60 deg at
    // cos(30 deg) = 0.866 m: both apexes are above it.
    assert_eq!(by("30", "0.9")[reason], "");
    assert_ne!(by("30", "0.9")[steps], "");
    // A valid scenario whose apex is not above the touchdown height.
    let out2 = dir.path().join("out2");
    stdout_of(&[
        "sweep",
        s(&base),
        "--axis",
        "leg.alpha0_deg=60:80:2",
        "--set",
        "start.apex_height_m=0.95",
        "--criterion",
        "steps",
        "--quiet",
        "--out",
        s(&out2),
    ]);
    let (h2, rows2) = read_csv(&out2.join("base/sweep_numerical.csv"));
    // alpha0 = 80 deg: the touchdown at cos(10 deg) = 0.985 m, above the apex.
    let r = &rows2[1];
    assert!(
        r[col(&h2, "reason")].starts_with(
            "start.apex_height_m: expected an apex height in metres above the touchdown height l0 cos(alpha) = 0.98"
        ),
        "{r:?}"
    );
    assert_eq!(rows2[0][col(&h2, "reason")], "");
    assert_eq!(v["dynamics"]["numerical"]["invalid_cells"], 2);
    assert_eq!(v["dynamics"]["numerical"]["cells"], 6);

    // Bad axes are input errors.
    let err = |args: &[&str]| {
        let out = hopsim().args(args).assert().code(2).get_output().clone();
        String::from_utf8(out.stderr).unwrap()
    };
    let e = err(&[
        "sweep",
        s(&base),
        "--axis",
        "leg.K=1:2",
        "--criterion",
        "steps",
    ]);
    assert!(e.contains("--axis leg.K=1:2: expected A:B:N"), "{e}");
    let e = err(&[
        "sweep",
        s(&base),
        "--axis",
        "leg.K=1:2:2",
        "--axis",
        "leg.k_kn_per_m=1:2:2",
        "--criterion",
        "steps",
    ]);
    assert!(e.contains("exclude each other"), "{e}");
    let e = err(&[
        "sweep",
        s(&base),
        "--axis",
        "leg.Kx=1:2:2",
        "--criterion",
        "steps",
    ]);
    assert!(e.contains("leg.Kx is not a key of scenario files"), "{e}");
}

/// The Parquet table holds the CSV's values, column by column, with typed columns.
#[test]
fn parquet_holds_the_csv_values() {
    use hopsim::export::parquet::{read_table, ColumnType};
    let dir = tempfile::tempdir().unwrap();
    let sc = common::seyfarth();
    let out = dir.path().join("out");
    let args = [
        "sweep",
        &sc,
        "--axis",
        "leg.K=20:30:4",
        "--axis",
        "leg.alpha0_deg=0:70:3",
        "--criterion",
        "both",
        "--steps",
        "10",
        "--quiet",
        "--out",
        s(&out),
    ];
    stdout_of(&args);
    let mut p = args.to_vec();
    p.extend(["--format", "parquet"]);
    stdout_of(&p);
    let (h, rows) = read_csv(&out.join("seyfarth2002/sweep_numerical.csv"));
    let t = read_table(&std::fs::read(out.join("seyfarth2002/sweep_numerical.parquet")).unwrap())
        .unwrap();
    assert_eq!(t.columns, h);
    assert_eq!(t.rows.len(), rows.len());
    for (a, b) in t.rows.iter().zip(&rows) {
        let fields: Vec<String> = a.iter().map(|v| v.to_field().into_owned()).collect();
        assert_eq!(&fields, b);
    }
    // Typed: numbers are numbers, flags booleans, names text.
    let ty = |name: &str| hopsim::export::parquet::column_type(t.column(name).unwrap().into_iter());
    assert_eq!(ty("leg.K"), ColumnType::Double);
    assert_eq!(ty("steps"), ColumnType::Int);
    assert_eq!(ty("survived"), ColumnType::Bool);
    assert_eq!(ty("failure"), ColumnType::Text);
    assert_eq!(ty("reason"), ColumnType::Text);
}
