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
