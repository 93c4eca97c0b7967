//! Regression of the stable regions: `hopsim stability` on a coarse grid at the Seyfarth et al.
//! (2002) setting (k 10:40:13 kN/m x alpha0 60:76:17 deg, 24 steps, criterion both, so the
//! stable mask is "a stable fixed point of P_e exists"), for each dynamics, at the default
//! numerical settings, against the committed masks in `tests/golden/stability_<dynamics>.txt`.
//!
//! The golden masks are NOT produced by the code under test at its default settings: they come
//! from an independent, much tighter run through the library, the ignored test
//! `regenerate_golden` below (`cargo test --release -- --ignored regenerate_golden`), with
//! `rtol = atol = 1e-13`, the `ode_solvers` integrator backend (instead of the default native
//! driver at 1e-10) and a fixed-point scan of 256 points (instead of the sweep's 32). The
//! closed-form dynamics (approximate, geyer) have no tolerances; their golden masks use the same
//! fine scan. The regular test must match them exactly.

mod common;
use common::{hopsim, repo};
use hopsim::apex::measure::{FixedPointsMeasure, StepsMeasure};
use hopsim::apex::{sweep, Grid, SweepOptions};
use hopsim::integrate::{Backend, Tolerances};
use hopsim::model::alpha_from_horizontal_deg;
use hopsim::scenario::{Range, Scenario};
use hopsim::setting::numerical_stance;
use hopsim::stance::{Dynamics, Stance};
use std::path::PathBuf;

const K_KN: &str = "10:40:13";
const ALPHA0_DEG: &str = "60:76:17";
const STEPS: usize = 24;
/// Scan points of the golden fixed-point searches.
const GOLDEN_SCAN_POINTS: usize = 256;
const GOLDEN_TOLERANCE: f64 = 1e-13;

fn values(text: &str) -> Vec<f64> {
    text.parse::<Range>().unwrap().values()
}

fn golden_path(d: Dynamics) -> PathBuf {
    repo(&format!("tests/golden/stability_{d}.txt"))
}

/// A mask `mask[i_alpha0 * nk + i_k]` with its axes.
#[derive(Debug, PartialEq)]
struct Mask {
    k_kn: Vec<f64>,
    alpha0_deg: Vec<f64>,
    stable: Vec<bool>,
}

impl Mask {
    /// The golden file: a comment header, the k axis, then one row per alpha0 (highest first,
    /// as on a chart), `#` stable and `.` not.
    fn render(&self, header: &str) -> String {
        let mut t = String::new();
        for line in header.lines() {
            t.push_str(&format!("# {line}\n"));
        }
        t.push_str(
            "#\n# rows: alpha0 (deg, from horizontal); columns: k (kN/m); # stable, . not\n",
        );
        t.push_str(&format!(
            "k_kn_per_m       {}\n",
            self.k_kn
                .iter()
                .map(|k| format!("{k:>5}"))
                .collect::<String>()
        ));
        let nk = self.k_kn.len();
        for (i, a) in self.alpha0_deg.iter().enumerate().rev() {
            let row: String = (0..nk)
                .map(|j| format!("{:>5}", if self.stable[i * nk + j] { '#' } else { '.' }))
                .collect();
            t.push_str(&format!("alpha0_deg {a:>5} {row}\n"));
        }
        t
    }

    fn parse(text: &str) -> Mask {
        let mut k_kn = Vec::new();
        let mut rows: Vec<(f64, Vec<bool>)> = Vec::new();
        for line in text
            .lines()
            .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        {
            let mut f = line.split_whitespace();
            match f.next() {
                Some("k_kn_per_m") => k_kn = f.map(|v| v.parse().unwrap()).collect(),
                Some("alpha0_deg") => {
                    let a: f64 = f.next().unwrap().parse().unwrap();
                    rows.push((a, f.map(|c| c == "#").collect()));
                }
                other => panic!("unexpected golden line {other:?}: {line}"),
            }
        }
        rows.reverse();
        Mask {
            k_kn,
            alpha0_deg: rows.iter().map(|r| r.0).collect(),
            stable: rows.into_iter().flat_map(|r| r.1).collect(),
        }
    }
}

/// The stable mask of `hopsim stability --dynamics all` at default settings, per dynamics.
fn cli_masks() -> Vec<(Dynamics, Mask)> {
    let dir = tempfile::tempdir().unwrap();
    hopsim()
        .args([
            "stability",
            repo("scenarios/seyfarth2002.toml").to_str().unwrap(),
            "--dynamics",
            "all",
            "--k-kn",
            K_KN,
            "--alpha0-deg",
            ALPHA0_DEG,
            "--steps",
            &STEPS.to_string(),
            "--criterion",
            "both",
            "--no-plots",
            "--quiet",
            "--out",
            dir.path().to_str().unwrap(),
        ])
        .assert()
        .success();
    Dynamics::ALL
        .iter()
        .copied()
        .map(|d| {
            let path = dir.path().join(format!("seyfarth2002/stability_{d}.csv"));
            let mut r = csv::Reader::from_path(&path).unwrap();
            let h = r.headers().unwrap().clone();
            let col = |name: &str| h.iter().position(|c| c == name).unwrap();
            let (ck, ca, cs) = (col("k_kn_per_m"), col("alpha0_deg"), col("stable"));
            let recs: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
            let (ks, a0) = (values(K_KN), values(ALPHA0_DEG));
            assert_eq!(recs.len(), ks.len() * a0.len());
            for (i, rec) in recs.iter().enumerate() {
                let k: f64 = rec[ck].parse().unwrap();
                let a: f64 = rec[ca].parse().unwrap();
                assert_eq!((k, a), (ks[i % ks.len()], a0[i / ks.len()]), "row {i}");
            }
            let stable = recs.iter().map(|rec| &rec[cs] == "true").collect();
            (
                d,
                Mask {
                    k_kn: ks,
                    alpha0_deg: a0,
                    stable,
                },
            )
        })
        .collect()
}

#[test]
fn stable_regions_match_the_golden_masks() {
    let mut failures = Vec::new();
    for (d, got) in cli_masks() {
        let text = std::fs::read_to_string(golden_path(d)).unwrap();
        let want = Mask::parse(&text);
        assert_eq!(got.k_kn, want.k_kn, "{d}: k axis of the golden file");
        assert_eq!(got.alpha0_deg, want.alpha0_deg, "{d}: alpha0 axis");
        let nk = got.k_kn.len();
        let n = got.stable.iter().filter(|&&x| x).count();
        eprintln!("{d}: {n} stable cells");
        for (i, (g, w)) in got.stable.iter().zip(&want.stable).enumerate() {
            if g != w {
                failures.push(format!(
                    "{d}: k = {} kN/m, alpha0 = {} deg: expected {}, got {}",
                    got.k_kn[i % nk],
                    got.alpha0_deg[i / nk],
                    if *w { "stable" } else { "not stable" },
                    if *g { "stable" } else { "not stable" },
                ));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} cells changed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
#[ignore = "regenerates tests/golden/stability_<dynamics>.txt from a tight independent run"]
fn regenerate_golden() {
    let s = Scenario::from_file(&repo("scenarios/seyfarth2002.toml")).unwrap();
    let mut tight = numerical_stance(&s);
    tight.tolerances = Tolerances {
        rtol: GOLDEN_TOLERANCE,
        atol: GOLDEN_TOLERANCE,
    };
    tight.backend = Backend::OdeSolvers;
    let (k_kn, alpha0) = (values(K_KN), values(ALPHA0_DEG));
    let ks: Vec<f64> = k_kn
        .iter()
        .map(|k| s.body.dimensionless_stiffness(1000.0 * k))
        .collect();
    let alphas: Vec<f64> = alpha0
        .iter()
        .map(|&a| alpha_from_horizontal_deg(a))
        .collect();
    let opts = SweepOptions::new(s.start_apex());
    let grid = Grid::new(ks, alphas);
    let default_measure = (
        StepsMeasure { max_steps: STEPS },
        FixedPointsMeasure::default(),
    );
    let mut measure = default_measure;
    measure.1.options.scan_points = GOLDEN_SCAN_POINTS;
    measure.1.options.map_noise = 1e-13;
    for &d in Dynamics::ALL {
        let r = sweep(Stance::new(d, tight), &grid, &opts, &measure, &());
        // The same sweep at the default settings (what the regular test runs through the CLI),
        // only to record how far the two are apart.
        let default_model = Stance::new(d, numerical_stance(&s));
        let q = sweep(default_model, &grid, &opts, &default_measure, &());
        let mut max_dy = 0.0f64;
        let mut max_dslope = 0.0f64;
        let mut margin = f64::INFINITY;
        for (a, b) in r.cells.iter().zip(&q.cells) {
            let (a, b) = (&a.output.1, &b.output.1);
            if let (Some(ya), Some(yb)) = (a.stable_apex_height, b.stable_apex_height) {
                max_dy = max_dy.max((ya - yb).abs());
                max_dslope = max_dslope.max((a.slope.unwrap() - b.slope.unwrap()).abs());
            }
            for p in &a.fixed_points {
                margin = margin.min((p.slope.abs() - 1.0).abs());
            }
        }
        // The rule of criterion `both`: a stable fixed point.
        let agree = r.stable_mask(&measure) == q.stable_mask(&default_measure);
        let mask = Mask {
            k_kn: k_kn.clone(),
            alpha0_deg: alpha0.clone(),
            stable: r.stable_mask(&measure),
        };
        let settings = if d == Dynamics::Numerical {
            format!(
                "numerical stance with rtol = atol = {GOLDEN_TOLERANCE:e} and the ode_solvers backend,"
            )
        } else {
            format!("{d} stance (closed form),")
        };
        let header = format!(
            "Stable mask of `hopsim stability`, {d} dynamics: a stable fixed point of P_e exists\n\
             (the rule of criterion `both`). Seyfarth et al. (2002) setting: 80 kg, l0 = 1 m,\n\
             start apex 1.0 m at 5 m/s (energy e = {:.6}); grid k {K_KN} kN/m x alpha0 {ALPHA0_DEG} deg.\n\
             Generated by `cargo test --release -- --ignored regenerate_golden` (tests/stability_golden.rs)\n\
             from an independent tight run, not the default settings:\n\
             {settings} a fixed-point scan of {GOLDEN_SCAN_POINTS} points.\n\
             {} of {} cells stable. Against the default settings (tolerances 1e-10, native\n\
             driver, 32 scan points): masks {}; stable apex heights differ by at most {max_dy:.1e},\n\
             slopes by at most {max_dslope:.1e}; the fixed point with |slope| closest to 1 is\n\
             {margin:.1e} away from it.",
            s.start_apex().energy(),
            mask.stable.iter().filter(|&&x| x).count(),
            mask.stable.len(),
            if agree { "identical" } else { "DIFFER" },
        );
        let text = mask.render(&header);
        assert_eq!(Mask::parse(&text), mask, "golden format round trip");
        std::fs::create_dir_all(golden_path(d).parent().unwrap()).unwrap();
        std::fs::write(golden_path(d), &text).unwrap();
        eprintln!("{}:\n{text}", golden_path(d).display());
    }
}
