//! `hopsim plot FILE.csv`: redraws a figure from the CSV a command wrote, with the figure
//! options (size, font scale, title, formats, zoom, steps window), without recomputing.
//!
//! The kind of figure comes from the CSV's columns (or `--kind`): `trajectory.csv` of `run`
//! gives `trajectory` and `forces`, `steps.csv` gives `apex` (the setting and start apex from
//! `summary.json` beside it), `return_map.csv` gives `return_map` (with `cobweb.csv` and
//! `return_map.json` beside it), `stability_D.csv` gives `stability_D` (the grid, criterion and
//! setting from `stability_figure.json` beside it), any `continuation_D.csv` gives
//! `continuation` (with `continuation_figure.json` and the other dynamics' CSVs beside it),
//! `basin_D.csv` gives `basin_D` (with `basin_D_figure.json`), `viability.csv` gives
//! `viability` (with `viability_figure.json`), `validity_D.csv` gives `validity_D` (with
//! `validity_figure.json`); `--kind stability-compare` draws `stability_compare` from the
//! `stability_D.csv` of every dynamics in the folder; the paper's `figureN.csv` and
//! `figure_asymptotic.csv` give their figures (figure 3 with `figure3.json`). The figures of
//! `run`, `return-map`, `stability`, `continuation`, `basin`, `viability`, `validity` and
//! `paper` come out exactly as the command draws them.

use super::common::error::CommandError;
use super::common::figures as fig;
use super::common::figures::continuation::CONTINUATION_COLUMNS;
use super::common::figures::paper::to_plot;
use super::common::figures::return_map::{chart, MapCurve, MapMeta, Zoom};
use super::common::figures::run::{
    apex_figure, parse_window, path_figures, setting, time_window, Decimated, RunData, RunMeta,
    StepPoint,
};
use super::common::figures::stability::{MISSING_FIXED_POINT, MISSING_RUN};
use super::common::style::FigureOptions;
use anyhow::{anyhow, Context};
use hopsim::paper;
use hopsim::plot::{self, mask_outline, Figure, HeatMap, Heatmaps, Series};
use hopsim::stance::Dynamics;
use std::path::{Path, PathBuf};

/// The options of `hopsim plot`.
#[derive(Debug, Clone)]
pub struct Options {
    /// A CSV written by a command: trajectory.csv, steps.csv, return_map.csv, stability_D.csv,
    /// continuation_D.csv, basin_D.csv, viability.csv, validity_D.csv, or the paper's
    /// figure2.csv ... figure6.csv, figure_asymptotic.csv.
    pub csv: PathBuf,
    /// The figure to draw: trajectory, forces, apex, return-map, stability,
    /// stability-compare (from every stability_D.csv in the folder), continuation, basin,
    /// viability, validity, figure2 ... figure6 or figure-asymptotic (default: from the
    /// CSV's columns; trajectory.csv gives both trajectory and forces).
    pub kind: Option<String>,
    /// Output path without extension (default: the figure's own name beside the CSV).
    pub out: Option<PathBuf>,
    /// Return map: `auto`, `full` or A:B (apex heights in m).
    pub zoom: String,
    /// Trajectory and forces: steps A:B.
    pub steps_window: Option<String>,
    /// How the figures are sized and written.
    pub figure: FigureOptions,
}

/// The figure kinds `hopsim plot` draws.
const KINDS: [&str; 16] = [
    "trajectory",
    "forces",
    "apex",
    "return-map",
    "stability",
    "continuation",
    "basin",
    "viability",
    "validity",
    "stability-compare",
    "figure2",
    "figure3",
    "figure4",
    "figure5",
    "figure6",
    "figure-asymptotic",
];

/// A CSV file read as text columns.
struct Csv {
    path: PathBuf,
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Csv {
    fn read(path: &Path) -> anyhow::Result<Csv> {
        let meta =
            std::fs::metadata(path).with_context(|| format!("cannot read {}", path.display()))?;
        if !meta.is_file() {
            return Err(anyhow!("{}: not a regular file", path.display()));
        }
        let mut r = csv::Reader::from_path(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let header: Vec<String> = r
            .headers()
            .with_context(|| format!("{}: no CSV header", path.display()))?
            .iter()
            .map(String::from)
            .collect();
        // A run's trajectory is drawn from the samples its run drew (at most
        // MAX_FIGURE_SAMPLES, every n-th beyond), so that a long one stays in bounded memory.
        let trajectory = ["t_s", "phase"]
            .iter()
            .all(|c| header.iter().any(|h| h == c));
        let mut kept = Decimated::new();
        let mut rows = Vec::new();
        for (i, rec) in r.records().enumerate() {
            let rec = rec.with_context(|| format!("{}: row {}", path.display(), i + 2))?;
            let row: Vec<String> = rec.iter().map(String::from).collect();
            if trajectory {
                kept.push(row);
            } else {
                rows.push(row);
            }
        }
        if trajectory {
            rows = kept.finish();
        }
        Ok(Csv {
            path: path.to_path_buf(),
            header,
            rows,
        })
    }

    fn has(&self, name: &str) -> bool {
        self.header.iter().any(|h| h == name)
    }

    fn index(&self, name: &str) -> anyhow::Result<usize> {
        self.header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| anyhow!("{}: no column '{name}'", self.path.display()))
    }

    fn text(&self, name: &str) -> anyhow::Result<Vec<String>> {
        let i = self.index(name)?;
        Ok(self
            .rows
            .iter()
            .map(|r| r.get(i).cloned().unwrap_or_default())
            .collect())
    }

    /// A numeric column; empty cells are `None`.
    fn opt(&self, name: &str) -> anyhow::Result<Vec<Option<f64>>> {
        let i = self.index(name)?;
        self.rows
            .iter()
            .enumerate()
            .map(|(row, r)| {
                let v = r.get(i).map(|s| s.trim()).unwrap_or("");
                if v.is_empty() {
                    return Ok(None);
                }
                v.parse::<f64>().map(Some).map_err(|_| {
                    anyhow!(
                        "{}: row {}, column '{}': expected a number, got '{}'",
                        self.path.display(),
                        row + 2,
                        hopsim::export::cut_text(name),
                        hopsim::export::cut_text(v)
                    )
                })
            })
            .collect()
    }

    /// A numeric column without empty cells (NaN where empty).
    fn num(&self, name: &str) -> anyhow::Result<Vec<f64>> {
        Ok(self
            .opt(name)?
            .into_iter()
            .map(|v| v.unwrap_or(f64::NAN))
            .collect())
    }
}

/// The kind of figure a CSV is drawn as, from its columns.
fn detect(c: &Csv) -> Option<&'static str> {
    let starts = |cols: &[&str]| {
        c.header.len() >= cols.len() && c.header.iter().zip(cols).all(|(a, b)| a == b)
    };
    if starts(&["t_s", "x_m", "y_m"]) {
        Some("trajectory")
    } else if starts(&["step", "apex_height_m"]) {
        Some("apex")
    } else if starts(&[
        "dynamics",
        "apex_height_m",
        "apex_height",
        "next_apex_height_m",
    ]) {
        Some("return-map")
    } else if starts(&CONTINUATION_COLUMNS) {
        Some("continuation")
    } else if starts(&[
        "apex_height_m",
        "apex_speed_m_s",
        "outcome",
        "steps",
        "failure",
    ]) {
        Some("basin")
    } else if starts(&["s", "alpha_deg", "failed", "next_s", "viable"]) {
        Some("viability")
    } else if starts(&paper::FIGURE2_COLUMNS) {
        Some("figure2")
    } else if starts(&paper::FIGURE3_COLUMNS) {
        Some("figure3")
    } else if starts(&paper::FIGURE4_COLUMNS) {
        Some("figure4")
    } else if starts(&paper::FIGURE5_COLUMNS) {
        Some("figure5")
    } else if starts(&paper::FIGURE6_COLUMNS) {
        Some("figure6")
    } else if starts(&paper::FIGURE_ASYMPTOTIC_COLUMNS) {
        Some("figure-asymptotic")
    } else if c.has("max_rel_err_map") && c.has("fixed_point_err_m") && c.has("alpha_rad") {
        Some("validity")
    } else if c.has("in_stable_region") && c.has("alpha_rad") && c.has("K") {
        Some("stability")
    } else {
        None
    }
}

/// Draws the figure (or figures) of the CSV and prints the files written.
pub fn execute(a: Options) -> Result<(), CommandError> {
    let style = a.figure.style()?;
    let zoom: Zoom = a.zoom.parse().map_err(CommandError::input)?;
    let window = a
        .steps_window
        .as_deref()
        .map(|w| parse_window(w).map_err(CommandError::input))
        .transpose()?;
    if let Some(k) = &a.kind {
        if !KINDS.contains(&k.as_str()) {
            return Err(CommandError::input(anyhow!(
                "--kind: unknown figure '{k}': expected {}",
                hopsim::choice::list_or(&KINDS)
            )));
        }
    }
    if !a
        .csv
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"))
    {
        return Err(CommandError::input(anyhow!(
            "{}: expected a CSV file written by a command (trajectory.csv, steps.csv, return_map.csv, stability_D.csv, continuation_D.csv, basin_D.csv, viability.csv, validity_D.csv, figureN.csv)",
            a.csv.display()
        )));
    }
    let csv = Csv::read(&a.csv).map_err(CommandError::input)?;
    let detected = detect(&csv);
    let Some(found) = detected else {
        return Err(CommandError::input(anyhow!(
            "cannot draw {}: its columns ({}) are not those of a CSV hopsim draws \
             (trajectory.csv and steps.csv of run, return_map.csv, stability_D.csv, continuation_D.csv, basin_D.csv, viability.csv, validity_D.csv, the figureN.csv of paper)",
            a.csv.display(),
            csv.header.join(", ")
        )));
    };
    let kinds: Vec<&str> = match a.kind.as_deref() {
        None if found == "trajectory" => vec!["trajectory", "forces"],
        None => vec![found],
        Some(k) => {
            let fits = match k {
                "trajectory" | "forces" => found == "trajectory",
                "stability-compare" => found == "stability",
                other => other == found,
            };
            if !fits {
                let what = if found.starts_with("figure") {
                    found.replace('-', "_")
                } else {
                    format!("a {found} figure")
                };
                return Err(CommandError::input(anyhow!(
                    "--kind {k}: {} holds the data of {what}",
                    a.csv.display()
                )));
            }
            vec![k]
        }
    };
    let dir = a.csv.parent().map(Path::to_path_buf).unwrap_or_default();
    let figs = figures(&csv, &dir, &kinds, zoom, window).map_err(CommandError::input)?;
    let single = figs.len() == 1;
    for (name, fig) in figs {
        let base = match &a.out {
            Some(o) if single => o.clone(),
            Some(o) => PathBuf::from(format!("{}_{name}", o.display())),
            None => dir.join(&name),
        };
        let files = plot::save_styled(&fig, &base, &style).map_err(CommandError::runtime)?;
        for f in files {
            println!("{}", f.display());
        }
    }
    Ok(())
}

/// The run's setting from `summary.json` beside the CSV (a plain line without it).
fn run_meta(dir: &Path) -> anyhow::Result<RunMeta> {
    let path = dir.join("summary.json");
    let Ok(text) = std::fs::read_to_string(&path) else {
        return Ok(RunMeta {
            setting: String::new(),
            start_apex_height_m: f64::NAN,
        });
    };
    let v: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("{}: not JSON", path.display()))?;
    let num = |k: &str| {
        v[k].as_f64()
            .ok_or_else(|| anyhow!("{}: no number '{k}'", path.display()))
    };
    let txt = |k: &str| v[k].as_str().unwrap_or_default().to_string();
    Ok(RunMeta {
        setting: setting(
            &txt("scenario"),
            &txt("dynamics"),
            v["leg_law"].as_str(),
            num("K")?,
            num("alpha0_deg")?,
        ),
        start_apex_height_m: num("start_apex_height_m")?,
    })
}

fn steps_of(c: &Csv) -> anyhow::Result<Vec<StepPoint>> {
    let step = c.num("step")?;
    let h = c.num("apex_height_m")?;
    let t = if c.has("apex_time_s") {
        c.opt("apex_time_s")?
    } else {
        vec![None; step.len()]
    };
    let or_zero = |name: &str| -> anyhow::Result<Vec<f64>> {
        Ok(if c.has(name) {
            c.num(name)?
        } else {
            vec![0.0; step.len()]
        })
    };
    let (foot, ground) = (or_zero("foot_x_m")?, or_zero("ground_height_m")?);
    Ok(step
        .iter()
        .zip(h)
        .zip(t)
        .zip(foot.into_iter().zip(ground))
        .map(|(((&s, h), t), (foot_x_m, ground_height_m))| StepPoint {
            step: s as usize,
            apex_height_m: h,
            apex_time_s: t,
            foot_x_m,
            ground_height_m,
        })
        .collect())
}

fn figures(
    c: &Csv,
    dir: &Path,
    kinds: &[&str],
    zoom: Zoom,
    window: Option<(usize, usize)>,
) -> anyhow::Result<Vec<(String, Figure)>> {
    let mut out = Vec::new();
    match kinds[0] {
        "trajectory" | "forces" => {
            let meta = run_meta(dir)?;
            let data = RunData {
                t: c.num("t_s")?,
                x: c.num("x_m")?,
                y: c.num("y_m")?,
                stance: c.text("phase")?.iter().map(|p| p == "stance").collect(),
                leg_force: c.num("leg_force_n")?,
                grf_x: c.num("grf_x_n")?,
                grf_y: c.num("grf_y_n")?,
            };
            // The run's steps (the ground, the window) from its steps.csv beside the trajectory.
            let steps_path = dir.join("steps.csv");
            let steps =
                match window {
                    Some(_) => steps_of(&Csv::read(&steps_path).context(
                        "--steps-window needs the run's steps.csv beside the trajectory",
                    )?)?,
                    None if steps_path.is_file() => steps_of(&Csv::read(&steps_path)?)?,
                    None => Vec::new(),
                };
            let t = time_window(window, &steps)?;
            for (name, fig) in path_figures(&meta, &data, &steps, t) {
                if kinds.contains(&name) {
                    out.push((name.to_string(), fig));
                }
            }
        }
        "apex" => {
            let meta = run_meta(dir)?;
            out.push(("apex".into(), apex_figure(&meta, &steps_of(c)?)));
        }
        "return-map" => out.push(("return_map".into(), return_map(c, dir, zoom)?)),
        "stability-compare" => out.push(("stability_compare".into(), stability_compare(dir)?)),
        "continuation" => out.push(("continuation".into(), continuation(dir)?)),
        "validity" => {
            let d = dynamics_of(c, "validity_")?;
            out.push((format!("validity_{d}"), validity(c, dir, d)?));
        }
        "viability" => out.push(("viability".into(), viability(c, dir)?)),
        kind if kind.starts_with("figure") => {
            let f = paper_figure(c, dir, kind)?;
            out.push((f.id.clone(), to_plot(&f)));
        }
        "basin" => {
            let d = dynamics_of(c, "basin_")?;
            out.push((format!("basin_{d}"), basin(c, dir, d)?));
        }
        _ => {
            let name = c
                .path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "stability".into());
            let settings = dir.join(fig::stability::FIGURE_SETTINGS);
            let fig = if settings.is_file() {
                stability_from_settings(c, dir)?
            } else {
                stability(c, &name)?
            };
            out.push((name, fig));
        }
    }
    Ok(out)
}

/// One of the paper's figures from its CSV (figure 3 with `figure3.json` beside it).
fn paper_figure(c: &Csv, dir: &Path, kind: &str) -> anyhow::Result<paper::Figure> {
    use paper::{
        AsymptoticErrorPoint, ErrorPoint, Figure2, Figure3, Figure4, Figure56, FigureAsymptotic,
        KStarPoint, StiffnessErrors, StiffnessPoint,
    };
    // The named columns, numbers (NaN where empty), in the order of `names`.
    let nums = |names: &[&str]| -> anyhow::Result<Vec<Vec<f64>>> {
        names.iter().map(|n| c.num(n)).collect()
    };
    let n = c.rows.len();
    Ok(match kind {
        "figure2" => {
            let [vy, sweep, vx, alpha, k, t] = paper::FIGURE2_COLUMNS;
            let sweep = c.text(sweep)?;
            let v = nums(&[vy, vx, alpha, k, t])?;
            let rows = (0..n)
                .map(|i| {
                    let p = KStarPoint {
                        vy: v[0][i],
                        vx: v[1][i],
                        alpha: v[2][i],
                        k_star: v[3][i],
                        t_star: v[4][i],
                    };
                    (p.vy, sweep[i].clone(), p)
                })
                .collect();
            Figure2::from_rows(rows)
                .map_err(|e| anyhow!("{}: {e}", c.path.display()))?
                .figure()
        }
        "figure3" => {
            let setting: paper::Figure3Setting = settings_of(dir, paper::FIGURE3_SETTING, "paper")?;
            let v = nums(&paper::FIGURE3_COLUMNS)?;
            let rows = (0..n).map(|i| std::array::from_fn(|j| v[j][i])).collect();
            Figure3::from_rows(&setting, rows).figure()
        }
        "figure4" => {
            // (the last column, eps^2, is the square of eps)
            let v = nums(&paper::FIGURE4_COLUMNS[..5])?;
            let points = (0..n)
                .map(|i| ErrorPoint {
                    k: v[0][i],
                    eps: v[1][i],
                    t_max: v[2][i],
                    err_theta: v[3][i],
                    err_l: v[4][i],
                })
                .collect();
            Figure4::from_points(points).figure()
        }
        "figure5" => {
            let [alpha, k, kt, kts, ka] = paper::FIGURE5_COLUMNS;
            let (v, kt, ka) = (nums(&[alpha, k, kts])?, c.opt(kt)?, c.opt(ka)?);
            let points = (0..n)
                .map(|i| StiffnessPoint {
                    alpha: v[0][i],
                    k_star: v[1][i],
                    k_tilde: kt[i],
                    k_tilde_star: v[2][i],
                    k_star_asymptotic: ka[i],
                })
                .collect();
            Figure56::from_points(points).figure5()
        }
        "figure6" => {
            let [alpha, kt, kts, ka] = paper::FIGURE6_COLUMNS;
            let (v, kt, ka) = (nums(&[alpha, kts])?, c.opt(kt)?, c.opt(ka)?);
            let errors: Vec<StiffnessErrors> = (0..n)
                .map(|i| StiffnessErrors {
                    alpha: v[0][i],
                    k_tilde: kt[i],
                    k_tilde_star: v[1][i],
                    k_star_asymptotic: ka[i],
                })
                .collect();
            Figure56::figure6_of(&errors)
        }
        _ => {
            let v = nums(&paper::FIGURE_ASYMPTOTIC_COLUMNS)?;
            let points = (0..n)
                .map(|i| AsymptoticErrorPoint {
                    k: v[0][i],
                    eps: v[1][i],
                    alpha: v[2][i],
                    t_c: v[3][i],
                    theta_lo: v[4][i],
                    err_t_c: v[5][i],
                    err_theta: v[6][i],
                    err_t_c_first: v[7][i],
                    err_theta_first: v[8][i],
                })
                .collect();
            FigureAsymptotic::from_points(points).figure()
        }
    })
}

/// The return map from `return_map.csv`, `cobweb.csv` and `return_map.json`.
fn return_map(c: &Csv, dir: &Path, zoom: Zoom) -> anyhow::Result<Figure> {
    let json_path = dir.join("return_map.json");
    let text = std::fs::read_to_string(&json_path).with_context(|| {
        format!(
            "the return map needs {} (written by return-map)",
            json_path.display()
        )
    })?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("{}: not JSON", json_path.display()))?;
    let num = |k: &str| {
        v[k].as_f64()
            .ok_or_else(|| anyhow!("{}: no number '{k}'", json_path.display()))
    };
    let meta = MapMeta {
        scenario: v["scenario"].as_str().unwrap_or_default().to_string(),
        k_kn_per_m: num("k_kn_per_m")?,
        alpha0_deg: num("alpha0_deg")?,
        energy: num("energy")?,
        energy_j: num("system_energy_j")?,
    };
    let web_path = dir.join("cobweb.csv");
    let web = Csv::read(&web_path).ok();
    let dyn_col = c.text("dynamics")?;
    let y = c.num("apex_height_m")?;
    let next = c.opt("next_apex_height_m")?;
    let results = v["results"].as_array().cloned().unwrap_or_default();
    let mut curves = Vec::new();
    for r in &results {
        let name = r["dynamics"].as_str().unwrap_or_default();
        let Ok(d) = name.parse::<Dynamics>() else {
            continue;
        };
        let cobweb = match &web {
            Some(w) => {
                let wd = w.text("dynamics")?;
                let h = w.opt("apex_height_m")?;
                wd.iter()
                    .zip(h)
                    .filter(|(x, _)| *x == name)
                    .filter_map(|(_, h)| h)
                    .collect()
            }
            None => Vec::new(),
        };
        let fixed = r["fixed_points"]
            .as_array()
            .map(|a| {
                a.iter()
                    .filter_map(|p| Some((p["apex_height_m"].as_f64()?, p["stable"].as_bool()?)))
                    .collect()
            })
            .unwrap_or_default();
        curves.push(MapCurve {
            dynamics: d,
            points: dyn_col
                .iter()
                .zip(y.iter().zip(&next))
                .filter(|(x, _)| *x == name)
                .map(|(_, (&y, &n))| (y, n))
                .collect(),
            cobweb,
            fixed,
        });
    }
    Ok(Figure::Lines(chart(&meta, &curves, zoom)))
}

/// Reads the JSON file `name` beside the CSV, written by `command`.
fn settings_of<T: serde::de::DeserializeOwned>(
    dir: &Path,
    name: &str,
    command: &str,
) -> anyhow::Result<T> {
    let path = dir.join(name);
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("the figure needs {} (written by {command})", path.display()))?;
    serde_json::from_str(&text)
        .with_context(|| format!("{}: not the settings of a {command} run", path.display()))
}

/// The dynamics `D` of a CSV named `PREFIXD.csv`.
fn dynamics_of(c: &Csv, prefix: &str) -> anyhow::Result<Dynamics> {
    let stem = c
        .path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    stem.strip_prefix(prefix)
        .unwrap_or(&stem)
        .parse()
        .map_err(|e| {
            anyhow!(
                "{}: expected a file named {prefix}D.csv with D a dynamics: {e}",
                c.path.display()
            )
        })
}

/// The chart of `basin_D.csv` with `basin_D_figure.json` beside it.
fn basin(c: &Csv, dir: &Path, d: Dynamics) -> anyhow::Result<Figure> {
    use fig::basin::{category, figure, figure_settings_name, FigureSettings};
    use hopsim::apex::basin::StartOutcome;
    use hopsim::model::Failure;
    let s: FigureSettings = settings_of(dir, &figure_settings_name(d), "basin")?;
    let outcome = c.text("outcome")?;
    let failure = c.text("failure")?;
    let cells = s.heights_m.count * s.speeds_m_s.count;
    if c.rows.len() != cells {
        return Err(anyhow!(
            "{}: {} rows, but {} gives a grid of {} x {} start apexes",
            c.path.display(),
            c.rows.len(),
            figure_settings_name(d),
            s.heights_m.count,
            s.speeds_m_s.count
        ));
    }
    let cats = outcome
        .iter()
        .zip(&failure)
        .enumerate()
        .map(|(i, (o, f))| {
            let row = |col: &str, e: String| {
                anyhow!("{}: row {}, column '{col}': {e}", c.path.display(), i + 2)
            };
            let o: StartOutcome = o.parse().map_err(|e| row("outcome", format!("{e}")))?;
            let f: Option<Failure> = match f.as_str() {
                "" => None,
                f => Some(f.parse().map_err(|e| row("failure", format!("{e}")))?),
            };
            Ok(category(o, f))
        })
        .collect::<anyhow::Result<Vec<usize>>>()?;
    Ok(Figure::Heat(figure(&s, &cats)))
}

/// The comparison of the stable regions from the `stability_D.csv` of every dynamics in the
/// folder (in the order of [`Dynamics::ALL`], as `stability --dynamics all` draws it) with
/// `stability_figure.json` beside them.
fn stability_compare(dir: &Path) -> anyhow::Result<Figure> {
    let s: fig::stability::FigureSettings =
        settings_of(dir, fig::stability::FIGURE_SETTINGS, "stability")?;
    let mut tables = Vec::new();
    for &d in Dynamics::ALL {
        let path = dir.join(format!("stability_{d}.csv"));
        if path.is_file() {
            let bytes =
                std::fs::read(&path).with_context(|| format!("cannot read {}", path.display()))?;
            tables.push((d, bytes));
        }
    }
    if tables.len() < 2 {
        return Err(anyhow!(
            "the comparison needs the stability CSVs of two or more dynamics in {}, found {}",
            dir.display(),
            tables.len()
        ));
    }
    Ok(Figure::Lines(s.compare_figure(&tables)?))
}

/// The heat maps of `validity_D.csv` with `validity_figure.json` beside it.
fn validity(c: &Csv, dir: &Path, d: Dynamics) -> anyhow::Result<Figure> {
    use fig::validity::{heat_maps, Cells, FigureSettings, FIGURE_SETTINGS};
    let s: FigureSettings = settings_of(dir, FIGURE_SETTINGS, "validity")?;
    let axes = hopsim::setting::Axes::new(&s.grid, &s.scenario.body);
    let cells = axes.k_axis.len() * axes.a_axis.len();
    if c.rows.len() != cells {
        return Err(anyhow!(
            "{}: {} rows, but {FIGURE_SETTINGS} gives a grid of {} x {} cells",
            c.path.display(),
            c.rows.len(),
            axes.k_axis.len(),
            axes.a_axis.len()
        ));
    }
    let truth = |name: &str| -> anyhow::Result<Vec<bool>> {
        Ok(c.text(name)?.iter().map(|v| v == "true").collect())
    };
    let r = Cells {
        numerical: truth("numerical_stable")?,
        model: truth("in_stable_region")?,
        max_rel_err_map: c.opt("max_rel_err_map")?,
        fixed_point_err_m: c.opt("fixed_point_err_m")?,
        slope_err: c.opt("slope_err")?,
    };
    Ok(Figure::Heats(heat_maps(&s.scenario, &axes, d, &r)))
}

/// The state-action space of `viability.csv` with `viability_figure.json` beside it.
fn viability(c: &Csv, dir: &Path) -> anyhow::Result<Figure> {
    use fig::viability::{figure, FigureSettings, FIGURE_SETTINGS};
    let s: FigureSettings = settings_of(dir, FIGURE_SETTINGS, "viability")?;
    let pairs = s.s.len() * s.alpha_deg.len();
    if c.rows.len() != pairs || s.failures.len() != pairs || s.measure.len() != s.s.len() {
        return Err(anyhow!(
            "{}: {} rows, but {FIGURE_SETTINGS} gives a grid of {} states x {} angles",
            c.path.display(),
            c.rows.len(),
            s.s.len(),
            s.alpha_deg.len()
        ));
    }
    let viable: Vec<bool> = c.text("viable")?.iter().map(|v| v == "true").collect();
    Ok(Figure::Heat(figure(&s, &viable)))
}

/// The bifurcation diagram from `continuation_figure.json` and the `continuation_D.csv` of
/// every dynamics it lists.
fn continuation(dir: &Path) -> anyhow::Result<Figure> {
    use fig::continuation::{FigureSettings, FIGURE_SETTINGS};
    use hopsim::apex::continuation::{Branch, BranchPoint, Continuation, Event, EventKind};
    let s: FigureSettings = settings_of(dir, FIGURE_SETTINGS, "continuation")?;
    let mut results = Vec::new();
    for &d in &s.dynamics {
        let c = Csv::read(&dir.join(format!("continuation_{d}.csv")))?;
        let branch = c.num("branch")?;
        let param = c.num("param")?;
        let height = c.num("apex_height")?;
        let slope = c.num("slope")?;
        let stable = c.text("stable")?;
        let event = c.text("event")?;
        let mut branches: Vec<Branch> = Vec::new();
        let mut events = Vec::new();
        for i in 0..c.rows.len() {
            let event = match event[i].as_str() {
                "" => None,
                e => Some(e.parse::<EventKind>().map_err(|err| {
                    anyhow!("{}: row {}, column 'event': {err}", c.path.display(), i + 2)
                })?),
            };
            let b = branch[i];
            if !(b.is_finite() && b >= 0.0 && b.fract() == 0.0) {
                return Err(anyhow!(
                    "{}: row {}, column 'branch': expected a branch number, got '{}'",
                    c.path.display(),
                    i + 2,
                    b
                ));
            }
            let b = b as usize;
            // As many branches as rows at most (numbered from 0).
            if b >= c.rows.len() {
                return Err(anyhow!(
                    "{}: row {}, column 'branch': expected a branch number below the number of rows ({}), got {b}",
                    c.path.display(),
                    i + 2,
                    c.rows.len()
                ));
            }
            if b >= branches.len() {
                branches.resize_with(b + 1, || Branch {
                    points: Vec::new(),
                    closed: false,
                });
            }
            let p = BranchPoint {
                param: param[i],
                apex_height: height[i],
                slope: slope[i],
                stable: stable[i] == "true",
                event,
            };
            if let Some(kind) = event {
                events.push(Event {
                    kind,
                    param: p.param,
                    apex_height: p.apex_height,
                    slope: p.slope,
                    branch: b,
                });
            }
            branches[b].points.push(p);
        }
        results.push((
            d,
            Continuation {
                param_range: (s.from, s.to),
                branches,
                events,
                evaluations: 0,
            },
        ));
    }
    Ok(Figure::Lines(fig::continuation::chart(&s, &results)))
}

/// The stability figure of `stability_D.csv` exactly as the command drew it, from the
/// settings it wrote beside the CSV (`stability_figure.json`: the grid, the criterion, the
/// scenario).
fn stability_from_settings(c: &Csv, dir: &Path) -> anyhow::Result<Figure> {
    let s: fig::stability::FigureSettings =
        settings_of(dir, fig::stability::FIGURE_SETTINGS, "stability")?;
    let d = dynamics_of(c, "stability_")?;
    let bytes =
        std::fs::read(&c.path).with_context(|| format!("cannot read {}", c.path.display()))?;
    let fig = s
        .figure(d, &bytes)
        .with_context(|| format!("cannot draw {}", c.path.display()))?;
    Ok(Figure::Heats(fig))
}

/// A stability figure from `stability_D.csv` alone (no settings beside it): steps survived and |slope| of the stable fixed
/// point (the maps whose columns are present), the stable region outlined.
fn stability(c: &Csv, name: &str) -> anyhow::Result<Figure> {
    let k = c.num("k_kn_per_m")?;
    let a = c.num("alpha0_deg")?;
    let uniq = |v: &[f64]| {
        let mut u: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
        u.sort_by(f64::total_cmp);
        u.dedup();
        u
    };
    let (xs, ys) = (uniq(&k), uniq(&a));
    if xs.len() * ys.len() != c.rows.len() {
        return Err(anyhow!(
            "{}: {} rows are not a grid of {} stiffness x {} angle values",
            c.path.display(),
            c.rows.len(),
            xs.len(),
            ys.len()
        ));
    }
    let cell = |i: usize| {
        let ix = xs.iter().position(|&x| x == k[i]).unwrap_or(0);
        let iy = ys.iter().position(|&y| y == a[i]).unwrap_or(0);
        iy * xs.len() + ix
    };
    let grid = |v: Vec<Option<f64>>| {
        let mut out = vec![None; xs.len() * ys.len()];
        for (i, v) in v.into_iter().enumerate() {
            out[cell(i)] = v;
        }
        out
    };
    let mut mask = vec![false; xs.len() * ys.len()];
    for (i, s) in c.text("in_stable_region")?.iter().enumerate() {
        mask[cell(i)] = s == "true";
    }
    let outline = mask_outline(&xs, &ys, &mask);
    let base = HeatMap {
        x_label: "leg stiffness k (kN/m)".into(),
        y_label: "angle of attack alpha0 (deg, from horizontal)".into(),
        x_values: xs.clone(),
        y_values: ys.clone(),
        overlay: Series::outline_with_halo("stable region", &outline).to_vec(),
        ..Default::default()
    };
    let mut maps = Vec::new();
    if c.has("steps") {
        let steps = c.opt("steps")?;
        let max = steps.iter().flatten().copied().fold(0.0, f64::max);
        maps.push(HeatMap {
            title: format!("steps survived from the start apex (of {max})"),
            values: grid(steps),
            colorbar_label: "steps survived".into(),
            value_range: Some((0.0, max.max(1.0))),
            missing_label: MISSING_RUN.into(),
            ..base.clone()
        });
    }
    if c.has("slope") && c.has("stable") {
        let slope = c.opt("slope")?;
        let stable = c.text("stable")?;
        let v = slope
            .into_iter()
            .zip(stable)
            .map(|(s, st)| if st == "true" { s.map(f64::abs) } else { None })
            .collect();
        maps.push(HeatMap {
            title: "stable fixed point of the apex map".into(),
            values: grid(v),
            colorbar_label: "|slope| of P_e at the stable fixed point".into(),
            value_range: Some((0.0, 1.0)),
            missing_label: MISSING_FIXED_POINT.into(),
            ..base.clone()
        });
    }
    if maps.is_empty() {
        return Err(anyhow!(
            "{}: neither 'steps' nor 'slope' and 'stable' columns: nothing to draw",
            c.path.display()
        ));
    }
    let d = name.strip_prefix("stability_").unwrap_or(name);
    Ok(Figure::Heats(Heatmaps {
        title: format!("Stability, {d} dynamics"),
        subtitle: String::new(),
        maps,
    }))
}
