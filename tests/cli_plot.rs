//! Figure options on the command line and `hopsim plot`: sizes from mm and dpi, PDF beside PNG
//! and SVG, `--zoom` and `--steps-window`, heat-map keys per criterion, and redrawing a figure
//! from its CSV exactly as the command drew it.

mod common;
use common::{hopsim, repo, seyfarth};
use predicates::prelude::*;
use std::path::Path;

fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "{}", path.display());
    let w = u32::from_be_bytes(b[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(b[20..24].try_into().unwrap());
    (w, h)
}

fn run(args: &[&str]) {
    hopsim().args(args).assert().success();
}

#[test]
fn run_figures_follow_the_figure_options_and_plot_redraws_them_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let opts = [
        "--width-mm",
        "120",
        "--height-mm",
        "70",
        "--font-scale",
        "1.2",
        "--dpi",
        "150",
        "--no-title",
        "--format",
        "png,svg,pdf",
    ];
    let mut args = vec!["run", "scenarios/mcmahon_cheng.toml", "--out", out];
    args.extend(opts);
    hopsim()
        .current_dir(repo("."))
        .args(&args)
        .assert()
        .success();
    let d = dir.path().join("mcmahon_cheng");
    for f in ["trajectory", "forces", "apex"] {
        // 120 x 70 mm at 150 dpi
        assert_eq!(png_size(&d.join(format!("{f}.png"))), (709, 413), "{f}");
        let svg = std::fs::read_to_string(d.join(format!("{f}.svg"))).unwrap();
        assert!(svg.starts_with(r#"<svg width="120mm" height="70mm" viewBox="0 0 709 413""#));
        let pdf = std::fs::read(d.join(format!("{f}.pdf"))).unwrap();
        assert!(pdf.starts_with(b"%PDF-") && String::from_utf8_lossy(&pdf).contains("DejaVuSans"));
    }
    // no title drawn, but kept in the metadata
    let svg = std::fs::read_to_string(d.join("apex.svg")).unwrap();
    let drawing = &svg[svg.find("</desc>").unwrap()..];
    assert!(svg.contains("<title>Apex height per step</title>"));
    assert!(!drawing.contains("Apex height per step"));
    // the periodic gait's constant apex: plain 3-decimal ticks, never 13 digits
    assert!(
        drawing.contains(">\n0.905\n<") || drawing.contains(">\n0.910\n<"),
        "apex ticks"
    );
    assert!(!drawing.contains("0.9075"), "no float-noise ticks");

    let originals: Vec<(String, Vec<u8>)> = ["trajectory", "forces", "apex"]
        .iter()
        .map(|f| {
            let p = d.join(format!("{f}.png"));
            let bytes = std::fs::read(&p).unwrap();
            std::fs::remove_file(&p).unwrap();
            (f.to_string(), bytes)
        })
        .collect();
    for csv in ["trajectory.csv", "steps.csv"] {
        let mut args = vec![
            "plot".to_string(),
            d.join(csv).to_string_lossy().into_owned(),
        ];
        args.extend(opts.iter().map(|s| s.to_string()));
        hopsim().args(&args).assert().success();
    }
    for (f, bytes) in originals {
        let again = std::fs::read(d.join(format!("{f}.png"))).unwrap();
        assert!(again == bytes, "{f}.png redrawn from its CSV differs");
    }
}

#[test]
fn return_map_zoom_and_its_redraw_from_the_csv() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    run(&[
        "return-map",
        &seyfarth(),
        "--out",
        out,
        "--points",
        "80",
        "--format",
        "png,svg,pdf",
    ]);
    let d = dir.path().join("seyfarth2002");
    let svg = std::fs::read_to_string(d.join("return_map.svg")).unwrap();
    // the energy is stated
    assert!(
        svg.contains("energy 1785 J (e = E/(m g l0) = 2.2742)"),
        "energy"
    );
    assert!(d.join("return_map.pdf").is_file() && d.join("return_map.json").is_file());
    let png = std::fs::read(d.join("return_map.png")).unwrap();
    std::fs::remove_file(d.join("return_map.png")).unwrap();
    run(&["plot", d.join("return_map.csv").to_str().unwrap()]);
    assert!(
        std::fs::read(d.join("return_map.png")).unwrap() == png,
        "redraw differs"
    );
    // a zoomed redraw elsewhere: ticks inside the range only
    let base = dir.path().join("zoomed");
    run(&[
        "plot",
        d.join("return_map.csv").to_str().unwrap(),
        "--zoom",
        "0.9:1.05",
        "--out",
        base.to_str().unwrap(),
        "--format",
        "svg",
    ]);
    let svg = std::fs::read_to_string(dir.path().join("zoomed.svg")).unwrap();
    assert!(svg.contains(">\n0.95\n<") && !svg.contains(">\n1.2\n<"));
    // the legend lists only what is in view: the unstable fixed point at 1.34 m is not, and
    // the subtitle says that it is left out
    let drawing = &svg[svg.find("</desc>").unwrap()..];
    assert!(
        drawing.contains("stable fixed point"),
        "the stable one is in view"
    );
    assert!(
        !drawing.contains("unstable fixed point"),
        "listed though not in view"
    );
    assert!(svg.contains("1 fixed point outside the view"), "not marked");
    assert!(!dir.path().join("zoomed.png").exists());
    // bad zooms are input errors naming the option
    for bad in ["wide", "2:1", "1:nan", ":"] {
        hopsim()
            .args(["return-map", &seyfarth(), "--out", out, "--zoom", bad])
            .assert()
            .code(2)
            .stderr(predicates::str::contains("--zoom"));
    }
}

#[test]
fn heat_map_keys_say_what_grey_cells_mean_per_criterion() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    for (criterion, texts) in [
        (
            "fixed-points",
            &["no stable fixed point", "stable: a stable fixed point"][..],
        ),
        (
            "basin",
            &["no stable fixed point", "stable: start apex in the basin"][..],
        ),
        ("full-state", &["no stable full-state fixed point"][..]),
    ] {
        hopsim()
            .args([
                "stability",
                &seyfarth(),
                "--out",
                out,
                "--quiet",
                "--criterion",
                criterion,
                "--k-kn",
                "10:40:4",
                "--alpha0-deg",
                "60:76:5",
            ])
            .assert()
            .success();
        let svg = std::fs::read_to_string(dir.path().join("seyfarth2002/stability_numerical.svg"))
            .unwrap();
        for t in texts {
            assert!(svg.contains(t), "{criterion}: {t:?}");
        }
        assert!(!svg.contains(">\nno data\n<"), "{criterion}");
    }
    // the stability CSV redraws too
    run(&[
        "plot",
        dir.path()
            .join("seyfarth2002/stability_numerical.csv")
            .to_str()
            .unwrap(),
        "--format",
        "png",
    ]);
    assert!(dir
        .path()
        .join("seyfarth2002/stability_numerical.png")
        .is_file());
}

#[test]
fn steps_window_and_formats() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    run(&[
        "run",
        &seyfarth(),
        "--out",
        out,
        "--steps-window",
        "3:5",
        "--format",
        "svg,pdf",
    ]);
    let d = dir.path().join("seyfarth2002");
    assert!(!d.join("trajectory.png").exists() && d.join("trajectory.pdf").is_file());
    let svg = std::fs::read_to_string(d.join("trajectory.svg")).unwrap();
    assert!(svg.contains("; t = "), "the window is stated");
    for (flag, value) in [
        ("--steps-window", "0:3"),
        ("--steps-window", "5:3"),
        ("--steps-window", "3"),
        ("--format", "png,gif"),
        ("--width-mm", "5"),
        ("--font-scale", "0.5"),
    ] {
        hopsim()
            .args(["run", &seyfarth(), "--out", out, flag, value])
            .assert()
            .code(2)
            .stderr(predicates::str::contains(flag));
    }
}

#[test]
fn plot_refuses_what_it_cannot_draw() {
    let dir = tempfile::tempdir().unwrap();
    let odd = dir.path().join("odd.csv");
    std::fs::write(&odd, "a,b\n1,2\n").unwrap();
    hopsim()
        .args(["plot", odd.to_str().unwrap()])
        .assert()
        .code(2)
        .stderr(predicates::str::contains("odd.csv").and(predicates::str::contains("a, b")));
    let json = dir.path().join("summary.json");
    std::fs::write(&json, "{}").unwrap();
    hopsim()
        .args(["plot", json.to_str().unwrap()])
        .assert()
        .code(2)
        .stderr(predicates::str::contains("expected a CSV file"));
    hopsim()
        .args(["plot", dir.path().join("missing.csv").to_str().unwrap()])
        .assert()
        .code(2)
        .stderr(predicates::str::contains("missing.csv"));
    hopsim()
        .args(["plot", odd.to_str().unwrap(), "--kind", "pie"])
        .assert()
        .code(2)
        .stderr(predicates::str::contains("--kind"));
}

/// Runs `plot CSV --out BASE` with `opts` and checks that the PNG and SVG it writes equal
/// `original` (`original.png`, `original.svg`) byte for byte.
fn assert_redraw_equals(csv: &Path, original: &Path, out: &Path, opts: &[&str]) {
    let base = out.join(original.file_name().unwrap());
    let mut args = vec![
        "plot".to_string(),
        csv.to_string_lossy().into_owned(),
        "--out".to_string(),
        base.to_string_lossy().into_owned(),
    ];
    args.extend(opts.iter().map(|s| s.to_string()));
    hopsim().args(&args).assert().success();
    for ext in ["png", "svg"] {
        let a = std::fs::read(format!("{}.{ext}", original.display())).unwrap();
        let b = std::fs::read(format!("{}.{ext}", base.display())).unwrap();
        assert!(
            a == b,
            "{}.{ext} redrawn from {} differs from the original",
            original.display(),
            csv.display()
        );
    }
}

#[test]
fn every_figure_plot_redraws_comes_out_byte_for_byte_as_the_command_drew_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let redraw = dir.path().join("redraw");
    std::fs::create_dir_all(&redraw).unwrap();
    let o = out.to_str().unwrap();
    // (default options, then a restyled set)
    let styled: [&str; 6] = ["--width-mm", "180", "--font-scale", "1.5", "--dpi", "150"];
    for opts in [&[][..], &styled[..]] {
        let _ = std::fs::remove_dir_all(&out);
        let with = |args: &[&str]| {
            let mut v: Vec<&str> = args.to_vec();
            v.extend(opts);
            run(&v);
        };
        with(&["run", &seyfarth(), "--out", o]);
        let d = out.join("seyfarth2002");
        for (csv, fig) in [
            ("trajectory.csv", "trajectory"),
            ("trajectory.csv", "forces"),
            ("steps.csv", "apex"),
        ] {
            let mut a: Vec<&str> = vec!["--kind", fig];
            a.extend(opts);
            assert_redraw_equals(&d.join(csv), &d.join(fig), &redraw, &a);
        }
        with(&[
            "return-map",
            &seyfarth(),
            "--dynamics",
            "all",
            "--points",
            "60",
            "--out",
            o,
        ]);
        assert_redraw_equals(
            &d.join("return_map.csv"),
            &d.join("return_map"),
            &redraw,
            opts,
        );
        // stability: every dynamics with the default criterion; the steps criterion on K and
        // alpha axes; a retraction-rate axis
        let runs: [(&str, &[&str]); 3] = [
            (
                "seyfarth2002",
                &[
                    "--dynamics",
                    "all",
                    "--k-kn",
                    "10:40:4",
                    "--alpha0-deg",
                    "62:74:4",
                ],
            ),
            (
                "seyfarth2002",
                &[
                    "--criterion",
                    "steps",
                    "--steps",
                    "5",
                    "--K",
                    "10:40:3",
                    "--alpha",
                    "0.3:0.5:3",
                ],
            ),
            (
                "retraction",
                &["--retraction-deg-s", "0:50:3", "--alpha0-deg", "64:70:3"],
            ),
        ];
        for (scenario, grid) in runs {
            let _ = std::fs::remove_dir_all(&out);
            let file = format!("scenarios/{scenario}.toml");
            let path = repo(&file);
            let mut args = vec!["stability", path.to_str().unwrap(), "--out", o, "--quiet"];
            args.extend(grid);
            with(&args);
            let d = out.join(scenario);
            let mut csvs: Vec<_> = std::fs::read_dir(&d)
                .unwrap()
                .map(|e| e.unwrap().path())
                .filter(|p| p.extension().is_some_and(|e| e == "csv"))
                .collect();
            csvs.sort();
            assert!(!csvs.is_empty());
            for csv in csvs {
                let stem = csv.file_stem().unwrap().to_str().unwrap().to_string();
                assert_redraw_equals(&csv, &d.join(&stem), &redraw, opts);
            }
        }
    }
}

/// Runs `args` (a command writing into `out/NAME`) with the default and a restyled set of
/// figure options, and checks that `plot` redraws the figure `fig` (each CSV's own figure where
/// `fig` is empty) from each of `csvs` byte for byte with the same options.
fn assert_command_redraws(args: &[&str], name: &str, csvs: &[&str], fig: &str, kind: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let redraw = dir.path().join("redraw");
    std::fs::create_dir_all(&redraw).unwrap();
    let styled: [&str; 5] = ["--width-mm", "120", "--font-scale", "1.2", "--no-title"];
    for opts in [&[][..], &styled[..]] {
        let _ = std::fs::remove_dir_all(&out);
        let mut v: Vec<&str> = args.to_vec();
        v.extend(["--out", out.to_str().unwrap()]);
        v.extend(opts);
        run(&v);
        let d = out.join(name);
        for csv in csvs {
            let mut a: Vec<&str> = kind.to_vec();
            a.extend(opts);
            // `fig`, or the CSV's own name where `fig` is empty
            let own = csv.trim_end_matches(".csv");
            let f = if fig.is_empty() { own } else { fig };
            assert_redraw_equals(&d.join(csv), &d.join(f), &redraw, &a);
        }
    }
}

#[test]
fn continuation_redraws_byte_for_byte() {
    let s = seyfarth();
    assert_command_redraws(
        &[
            "continuation",
            &s,
            "--param",
            "alpha0-deg",
            "--from",
            "62",
            "--to",
            "74",
            "--dynamics",
            "all",
        ],
        "seyfarth2002",
        &["continuation_numerical.csv", "continuation_geyer.csv"],
        "continuation",
        &[],
    );
    assert_command_redraws(
        &[
            "continuation",
            &s,
            "--param",
            "apex-speed",
            "--from",
            "3",
            "--to",
            "8",
        ],
        "seyfarth2002",
        &["continuation_numerical.csv"],
        "continuation",
        &["--kind", "continuation"],
    );
}

#[test]
fn basin_redraws_byte_for_byte() {
    let s = seyfarth();
    for d in ["numerical", "geyer"] {
        assert_command_redraws(
            &[
                "basin",
                &s,
                "--heights",
                "0.9:1.2:9",
                "--speeds",
                "4:7:8",
                "--steps",
                "20",
                "--dynamics",
                d,
                "--quiet",
            ],
            "seyfarth2002",
            &[&format!("basin_{d}.csv")],
            &format!("basin_{d}"),
            &[],
        );
    }
}

#[test]
fn viability_redraws_byte_for_byte() {
    assert_command_redraws(
        &[
            "viability",
            &seyfarth(),
            "--states",
            "0.3:0.95:12",
            "--alpha-deg",
            "15:35:9",
            "--quiet",
        ],
        "seyfarth2002",
        &["viability.csv"],
        "viability",
        &[],
    );
}

#[test]
fn validity_redraws_byte_for_byte() {
    assert_command_redraws(
        &[
            "validity",
            &seyfarth(),
            "--k-kn",
            "10:40:5",
            "--alpha0-deg",
            "62:74:4",
            "--quiet",
        ],
        "seyfarth2002",
        &[
            "validity_approximate.csv",
            "validity_geyer.csv",
            "validity_asymptotic.csv",
        ],
        "",
        &[],
    );
}

#[test]
fn stability_compare_redraws_byte_for_byte_from_any_of_the_stability_csvs() {
    assert_command_redraws(
        &[
            "stability",
            &seyfarth(),
            "--dynamics",
            "all",
            "--k-kn",
            "10:40:4",
            "--alpha0-deg",
            "62:74:4",
            "--quiet",
        ],
        "seyfarth2002",
        &["stability_numerical.csv", "stability_geyer.csv"],
        "stability_compare",
        &["--kind", "stability-compare"],
    );
}

#[test]
fn paper_figures_redraw_byte_for_byte() {
    assert_command_redraws(
        &["paper"],
        "",
        &[
            "figure2.csv",
            "figure3.csv",
            "figure4.csv",
            "figure5.csv",
            "figure6.csv",
            "figure_asymptotic.csv",
        ],
        "",
        &[],
    );
}

#[test]
fn figure3_redraw_needs_its_setting_beside_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    run(&["paper", "--out", out.to_str().unwrap(), "--no-plots"]);
    std::fs::remove_file(out.join("figure3.json")).unwrap();
    // `plot` with `args`: exit 2, and its message.
    let refused = |args: &[&str]| {
        let o = hopsim().arg("plot").args(args).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let f3 = out.join("figure3.csv");
    let err = refused(&[f3.to_str().unwrap()]);
    assert!(
        err.contains("figure3.json") && err.contains("paper"),
        "{err}"
    );
    // A figure the CSV does not hold is named.
    let err = refused(&[f3.to_str().unwrap(), "--kind", "figure-asymptotic"]);
    assert!(
        err.contains("--kind figure-asymptotic") && err.contains("holds the data of figure3"),
        "{err}"
    );
    // A figure 2 row on none of its curves is named.
    let f2 = out.join("figure2.csv");
    let text = std::fs::read_to_string(&f2).unwrap();
    std::fs::write(
        &f2,
        text.replacen("\n0.1,alpha,0.8,", "\n0.1,alpha,0.9,", 1),
    )
    .unwrap();
    let err = refused(&[f2.to_str().unwrap()]);
    assert!(
        err.contains("row 1") && err.contains("not a curve of figure 2"),
        "{err}"
    );
}
