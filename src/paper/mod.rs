//! Reproduction of the paper's figures 2-6 (as plain data series), its Tables 4-5 for the
//! athletes of section 5, and a Markdown report comparing every published number with ours.

use crate::bvp::{self, BvpError};
use crate::model::{Touchdown, STANDARD_GRAVITY};
use crate::stance::{NumericalStance, StanceModel};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Gravity used for the athletes' conversions, in m/s^2 (the paper's value).
pub const G: f64 = STANDARD_GRAVITY;

/// A difference above this relative size is flagged in the report.
pub const FLAG_THRESHOLD: f64 = 0.01;

/// Where the paper's athlete data lives, relative to the crate root.
pub const DEFAULT_ATHLETES_PATH: &str = "scenarios/athletes.toml";

/// Section 4's example (McMahon & Cheng's runner): inputs and published results.
pub const EXAMPLE_VX: f64 = 1.60;
pub const EXAMPLE_VY: f64 = 0.245;
pub const EXAMPLE_ALPHA: f64 = 0.50;
pub const EXAMPLE_K_STAR: f64 = 15.493;
pub const EXAMPLE_T_STAR: f64 = 0.622;

/// Touchdown state of figures 3-6: `alpha = 0.1` for figures 3-4, `V_X = 1`, `V_Y = 0.1`.
pub const FIG_VX: f64 = 1.0;
pub const FIG_VY: f64 = 0.1;
pub const FIG34_ALPHA: f64 = 0.1;

/// Everything that can go wrong.
#[derive(Debug, thiserror::Error)]
pub enum PaperError {
    #[error("{path}: {message}")]
    Athletes { path: PathBuf, message: String },
    #[error("{context}: {source}")]
    Bvp {
        context: String,
        #[source]
        source: BvpError,
    },
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("writing {name}: {message}")]
    Csv { name: String, message: String },
    #[error(transparent)]
    Export(crate::export::ExportError),
}

// ---------------------------------------------------------------------------------------------
// Figure data: plain series, ready for a thin plotting layer.

/// Axis scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Scale {
    Linear,
    Log,
}

/// One curve: `(x, y)` points in drawing order.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
}

/// A marked value on the x axis (drawn as a vertical line).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Marker {
    pub label: String,
    pub x: f64,
}

/// One set of axes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x_scale: Scale,
    pub y_scale: Scale,
    pub series: Vec<Series>,
    pub markers: Vec<Marker>,
}

/// A figure: its file stem (`figure2`, ...), caption and panels.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Figure {
    pub id: String,
    pub caption: String,
    pub panels: Vec<Panel>,
}

fn panel(title: &str, x: &str, y: &str, xs: Scale, ys: Scale, series: Vec<Series>) -> Panel {
    Panel {
        title: title.into(),
        x_label: x.into(),
        y_label: y.into(),
        x_scale: xs,
        y_scale: ys,
        series,
        markers: Vec::new(),
    }
}

fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect()
}

fn logspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    linspace(a.ln(), b.ln(), n)
        .into_iter()
        .map(f64::exp)
        .collect()
}

/// Least-squares slope and intercept of `y` against `x`, and the coefficient of determination.
pub fn linear_fit(pts: &[(f64, f64)]) -> (f64, f64, f64) {
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let syy: f64 = pts.iter().map(|p| (p.1 - my).powi(2)).sum();
    let slope = sxy / sxx;
    let r2 = if syy > 0.0 {
        sxy * sxy / (sxx * syy)
    } else {
        1.0
    };
    (slope, my - slope * mx, r2)
}

/// Slope of `log y` against `log x`.
pub fn log_log_slope(pts: &[(f64, f64)]) -> f64 {
    let l: Vec<(f64, f64)> = pts.iter().map(|p| (p.0.ln(), p.1.ln())).collect();
    linear_fit(&l).0
}

// ---------------------------------------------------------------------------------------------
// Figure 2: K* against alpha and V_X.

/// One `K*` sweep point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct KStarPoint {
    pub vx: f64,
    pub vy: f64,
    pub alpha: f64,
    pub k_star: f64,
    pub t_star: f64,
}

/// A curve of figure 2: `K*` along alpha (fixed `V_X`) or along `V_X` (fixed alpha).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KStarCurve {
    pub vy: f64,
    /// `"alpha"` (sweep over alpha at fixed `V_X`) or `"vx"` (over `V_X` at fixed alpha).
    pub sweep: &'static str,
    /// The fixed parameter's value.
    pub fixed: f64,
    pub points: Vec<KStarPoint>,
    /// Grid points where the problem has no solution (left out of `points`).
    pub missing: usize,
}

/// Figure 2's data and checks.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Figure2 {
    pub curves: Vec<KStarCurve>,
    /// Every curve is monotone (K* falls with alpha, rises with V_X).
    pub monotone: bool,
    /// For `V_Y = 0.2`: slope and `R^2` of a straight-line fit of `K*` against `V_X` on
    /// `[1.6, 4]`, per alpha: `(alpha, slope, r2)`.
    pub linear_fits_vy02: Vec<(f64, f64, f64)>,
}

pub const FIG2_VX_VALUES: [f64; 5] = [0.8, 1.5, 2.2, 3.0, 3.8];
pub const FIG2_ALPHA_VALUES: [f64; 5] = [0.1, 0.2, 0.3, 0.5, 0.8];
pub const FIG2_POINTS: usize = 40;

fn sweep(stance: &NumericalStance, tds: &[Touchdown]) -> Vec<Option<(f64, f64)>> {
    tds.par_iter()
        .map(|td| bvp::solve(td, stance).ok().map(|s| (s.k_star, s.t_star)))
        .collect()
}

/// Computes figure 2: `K*` for alpha in `[0.1, 0.8]` at several `V_X`, and for `V_X` in
/// `[0.8, 3.8]` (`V_Y = 0.1`) or `[0.8, 4.0]` (`V_Y = 0.2`) at several alpha.
pub fn figure2_data(stance: &NumericalStance) -> Figure2 {
    let mut specs: Vec<(f64, &'static str, f64, Vec<Touchdown>)> = Vec::new();
    for vy in [0.1, 0.2] {
        for vx in FIG2_VX_VALUES {
            let tds = linspace(0.1, 0.8, FIG2_POINTS)
                .into_iter()
                .map(|a| Touchdown::new(vx, vy, a))
                .collect();
            specs.push((vy, "alpha", vx, tds));
        }
        let vx_max = if vy == 0.1 { 3.8 } else { 4.0 };
        for a in FIG2_ALPHA_VALUES {
            let tds = linspace(0.8, vx_max, FIG2_POINTS)
                .into_iter()
                .map(|vx| Touchdown::new(vx, vy, a))
                .collect();
            specs.push((vy, "vx", a, tds));
        }
    }
    let all: Vec<Touchdown> = specs.iter().flat_map(|s| s.3.iter().copied()).collect();
    let solved = sweep(stance, &all);
    let mut it = solved.into_iter();
    let mut curves = Vec::new();
    for (vy, kind, fixed, tds) in specs {
        let mut points = Vec::new();
        let mut missing = 0;
        for td in tds {
            match it.next().flatten() {
                Some((k_star, t_star)) => points.push(KStarPoint {
                    vx: td.vx,
                    vy: td.vy,
                    alpha: td.alpha,
                    k_star,
                    t_star,
                }),
                None => missing += 1,
            }
        }
        curves.push(KStarCurve {
            vy,
            sweep: kind,
            fixed,
            points,
            missing,
        });
    }
    let monotone = curves.iter().all(|c| {
        c.points.windows(2).all(|w| {
            if c.sweep == "alpha" {
                w[1].k_star < w[0].k_star
            } else {
                w[1].k_star > w[0].k_star
            }
        })
    });
    let linear_fits_vy02 = curves
        .iter()
        .filter(|c| c.vy == 0.2 && c.sweep == "vx")
        .map(|c| {
            let pts: Vec<(f64, f64)> = c
                .points
                .iter()
                .filter(|p| p.vx >= 1.6 - 1e-12)
                .map(|p| (p.vx, p.k_star))
                .collect();
            let (s, _, r2) = linear_fit(&pts);
            (c.fixed, s, r2)
        })
        .collect();
    Figure2 {
        curves,
        monotone,
        linear_fits_vy02,
    }
}

impl Figure2 {
    /// The four panels: (a) `V_Y = 0.1`, (b) `V_Y = 0.2`; left against alpha, right against `V_X`.
    pub fn figure(&self) -> Figure {
        let mut panels = Vec::new();
        for (tag, vy) in [("a", 0.1), ("b", 0.2)] {
            for kind in ["alpha", "vx"] {
                let series = self
                    .curves
                    .iter()
                    .filter(|c| c.vy == vy && c.sweep == kind)
                    .map(|c| Series {
                        label: if kind == "alpha" {
                            format!("V_X = {}", c.fixed)
                        } else {
                            format!("alpha = {} rad", c.fixed)
                        },
                        points: c
                            .points
                            .iter()
                            .map(|p| (if kind == "alpha" { p.alpha } else { p.vx }, p.k_star))
                            .collect(),
                    })
                    .collect();
                let x = if kind == "alpha" {
                    "alpha (rad, from vertical)"
                } else {
                    "V_X"
                };
                panels.push(panel(
                    &format!("({tag}) V_Y = {vy}"),
                    x,
                    "K*",
                    Scale::Linear,
                    Scale::Log,
                    series,
                ));
            }
        }
        Figure {
            id: "figure2".into(),
            caption: "Numerical solution K* of problem (15) against alpha for several V_X and \
                      against V_X for several alpha; (a) V_Y = 0.1, (b) V_Y = 0.2."
                .into(),
            panels,
        }
    }

    fn csv(&self) -> Result<Vec<u8>, String> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record([
            "vy_froude",
            "sweep",
            "vx_froude",
            "alpha_rad_from_vertical",
            "k_star",
            "t_star",
        ])
        .map_err(|e| e.to_string())?;
        for c in &self.curves {
            for p in &c.points {
                w.write_record([
                    c.vy.to_string(),
                    c.sweep.to_string(),
                    p.vx.to_string(),
                    p.alpha.to_string(),
                    p.k_star.to_string(),
                    p.t_star.to_string(),
                ])
                .map_err(|e| e.to_string())?;
            }
        }
        w.into_inner().map_err(|e| e.to_string())
    }
}

// ---------------------------------------------------------------------------------------------
// Figure 3: theta and L against (18) and (20) over the contact phase.

/// Figure 3's data: numerical and approximate angle and length over the stance at `K*`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Figure3 {
    pub td: Touchdown,
    pub k_star: f64,
    pub t_star: f64,
    pub t_c_tilde: f64,
    /// `K~` (22), the stiffness of the self-consistent approximation.
    pub k_tilde: f64,
    /// Rows `(T, theta, theta~ (18), L, L~ (20) at K = K*, L~ (20) at K = K~)`.
    pub rows: Vec<[f64; 6]>,
    /// Largest `|theta - theta~|` and `|L - L~|` over `[0, T*]`.
    pub max_err_theta: f64,
    pub max_err_l: f64,
}

/// Computes figure 3 at `alpha = 0.1`, `V_X = 1`, `V_Y = 0.1`; the approximation (20) uses
/// `K = K*`. The numerical curve ends at lift-off `T*`, the approximate ones at `max(T*, T~c)`.
pub fn figure3_data(stance: &NumericalStance) -> Result<Figure3, PaperError> {
    let td = Touchdown::new(FIG_VX, FIG_VY, FIG34_ALPHA);
    let sol = bvp::solve(&td, stance).map_err(|source| PaperError::Bvp {
        context: "figure 3".into(),
        source,
    })?;
    let tc = bvp::t_c_tilde(&td).unwrap_or(sol.t_star);
    let k_tilde = bvp::k_tilde(&td).unwrap_or(f64::NAN);
    let t_end = sol.t_star.max(tc);
    let times = linspace(0.0, t_end, 201);
    let inside: Vec<f64> = times.iter().map(|&t| t.min(sol.t_star)).collect::<Vec<_>>();
    let states = stance.sample(sol.k_star, &td, &inside);
    let mut rows = Vec::new();
    let (mut et, mut el) = (0.0f64, 0.0f64);
    for (i, &t) in times.iter().enumerate() {
        let (th, l) = if t <= sol.t_star {
            (states[i].leg_angle(), states[i].leg_length())
        } else {
            (f64::NAN, f64::NAN)
        };
        let tht = bvp::theta_tilde(&td, t);
        let lt = bvp::l_tilde(&td, sol.k_star, t);
        if th.is_finite() {
            et = et.max((th - tht).abs());
            el = el.max((l - lt).abs());
        }
        rows.push([t, th, tht, l, lt, bvp::l_tilde(&td, k_tilde, t)]);
    }
    Ok(Figure3 {
        td,
        k_star: sol.k_star,
        t_star: sol.t_star,
        t_c_tilde: tc,
        k_tilde,
        rows,
        max_err_theta: et,
        max_err_l: el,
    })
}

impl Figure3 {
    pub fn figure(&self) -> Figure {
        let col = |j: usize| -> Vec<(f64, f64)> {
            self.rows
                .iter()
                .filter(|r| r[j].is_finite())
                .map(|r| (r[0], r[j]))
                .collect()
        };
        let markers = vec![
            Marker {
                label: "T*".into(),
                x: self.t_star,
            },
            Marker {
                label: "T~c (19)".into(),
                x: self.t_c_tilde,
            },
        ];
        let mut p1 = panel(
            "leg angle",
            "T",
            "theta (rad, from vertical)",
            Scale::Linear,
            Scale::Linear,
            vec![
                Series {
                    label: "numerical".into(),
                    points: col(1),
                },
                Series {
                    label: "theta~ (18)".into(),
                    points: col(2),
                },
            ],
        );
        p1.markers = markers.clone();
        let mut p2 = panel(
            "leg length",
            "T",
            "L",
            Scale::Linear,
            Scale::Linear,
            vec![
                Series {
                    label: "numerical".into(),
                    points: col(3),
                },
                Series {
                    label: "L~ (20) at K = K*".into(),
                    points: col(4),
                },
                Series {
                    label: "L~ (20) at K = K~ (22)".into(),
                    points: col(5),
                },
            ],
        );
        p2.markers = markers;
        Figure {
            id: "figure3".into(),
            caption: format!(
                "theta and L from the numerical solution at K* = {:.3} against (18) and (20) \
                 (at K = K* and at K = K~ = {:.3}); alpha = 0.1, V_X = 1, V_Y = 0.1; \
                 T* = {:.4}, T~c = {:.4}.",
                self.k_star, self.k_tilde, self.t_star, self.t_c_tilde
            ),
            panels: vec![p1, p2],
        }
    }

    fn csv(&self) -> Result<Vec<u8>, String> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record([
            "t_dimensionless",
            "theta_numerical_rad_from_vertical",
            "theta_tilde_18_rad_from_vertical",
            "l_numerical",
            "l_tilde_20_at_k_star",
            "l_tilde_20_at_k_tilde",
        ])
        .map_err(|e| e.to_string())?;
        for r in &self.rows {
            w.write_record(r.iter().map(|v| {
                if v.is_finite() {
                    v.to_string()
                } else {
                    String::new()
                }
            }))
            .map_err(|e| e.to_string())?;
        }
        w.into_inner().map_err(|e| e.to_string())
    }
}

// ---------------------------------------------------------------------------------------------
// Figure 4: errors of (18) and (20) on [0, eps pi], eps = 1/sqrt(K).

/// One stiffness of figure 4.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ErrorPoint {
    pub k: f64,
    pub eps: f64,
    /// End of the compared interval: `min(eps pi, numerical lift-off)`.
    pub t_max: f64,
    pub err_theta: f64,
    pub err_l: f64,
}

/// Figure 4's data and fitted log-log slopes (against `eps`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Figure4 {
    pub points: Vec<ErrorPoint>,
    pub slope_theta: f64,
    pub slope_l: f64,
    /// Stiffnesses whose numerical stance lifted off before `eps pi`.
    pub restricted: usize,
}

pub const FIG4_K_MIN: f64 = 1e2;
pub const FIG4_K_MAX: f64 = 1e5;
pub const FIG4_POINTS: usize = 25;
/// Samples per interval `[0, eps pi]`.
pub const FIG4_SAMPLES: usize = 400;

/// Computes figure 4 at `alpha = 0.1`, `V_X = 1`, `V_Y = 0.1`.
pub fn figure4_data(stance: &NumericalStance) -> Figure4 {
    let td = Touchdown::new(FIG_VX, FIG_VY, FIG34_ALPHA);
    let ks = logspace(FIG4_K_MIN, FIG4_K_MAX, FIG4_POINTS);
    let pts: Vec<Option<(ErrorPoint, bool)>> = ks
        .par_iter()
        .map(|&k| {
            let eps = 1.0 / k.sqrt();
            let lo = stance.to_rest_length(k, &td, None).ok()?;
            let t_max = (eps * PI).min(lo.duration);
            let times = linspace(0.0, t_max, FIG4_SAMPLES + 1);
            let states = stance.sample(k, &td, &times);
            if states.len() != times.len() {
                return None;
            }
            let (mut et, mut el) = (0.0f64, 0.0f64);
            for (s, &t) in states.iter().zip(&times) {
                et = et.max((s.leg_angle() - bvp::theta_tilde(&td, t)).abs());
                el = el.max((s.leg_length() - bvp::l_tilde(&td, k, t)).abs());
            }
            Some((
                ErrorPoint {
                    k,
                    eps,
                    t_max,
                    err_theta: et,
                    err_l: el,
                },
                lo.duration < eps * PI,
            ))
        })
        .collect();
    let restricted = pts.iter().flatten().filter(|p| p.1).count();
    let points: Vec<ErrorPoint> = pts.into_iter().flatten().map(|p| p.0).collect();
    let th: Vec<(f64, f64)> = points.iter().map(|p| (p.eps, p.err_theta)).collect();
    let l: Vec<(f64, f64)> = points.iter().map(|p| (p.eps, p.err_l)).collect();
    Figure4 {
        slope_theta: log_log_slope(&th),
        slope_l: log_log_slope(&l),
        points,
        restricted,
    }
}

impl Figure4 {
    pub fn figure(&self) -> Figure {
        let s = |f: &dyn Fn(&ErrorPoint) -> f64| -> Vec<(f64, f64)> {
            self.points.iter().map(|p| (p.eps, f(p))).collect()
        };
        Figure {
            id: "figure4".into(),
            caption: format!(
                "Maximum absolute error of (18) and (20) against the numerical solution over \
                 T in [0, eps pi], eps = 1/sqrt(K), K = 1e2..1e5; alpha = 0.1, V_X = 1, V_Y = 0.1. \
                 Fitted log-log slopes: theta {:.3}, L {:.3}.",
                self.slope_theta, self.slope_l
            ),
            panels: vec![panel(
                "errors of the approximations",
                "eps = 1/sqrt(K)",
                "max absolute error",
                Scale::Log,
                Scale::Log,
                vec![
                    Series {
                        label: "|theta - theta~ (18)|".into(),
                        points: s(&|p| p.err_theta),
                    },
                    Series {
                        label: "|L - L~ (20)|".into(),
                        points: s(&|p| p.err_l),
                    },
                    Series {
                        label: "eps^2".into(),
                        points: s(&|p| p.eps * p.eps),
                    },
                ],
            )],
        }
    }

    fn csv(&self) -> Result<Vec<u8>, String> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record([
            "k",
            "eps",
            "t_max_dimensionless",
            "max_err_theta_rad",
            "max_err_l",
            "eps_squared",
        ])
        .map_err(|e| e.to_string())?;
        for p in &self.points {
            w.write_record(
                [p.k, p.eps, p.t_max, p.err_theta, p.err_l, p.eps * p.eps].map(|v| v.to_string()),
            )
            .map_err(|e| e.to_string())?;
        }
        w.into_inner().map_err(|e| e.to_string())
    }
}

// ---------------------------------------------------------------------------------------------
// Figures 5 and 6: K*, K~ (22), K~* (24) against alpha.

/// One alpha of figures 5-6.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StiffnessPoint {
    pub alpha: f64,
    pub k_star: f64,
    /// `None` where (19) is undefined (`theta_d <= alpha`).
    pub k_tilde: Option<f64>,
    pub k_tilde_star: f64,
}

impl StiffnessPoint {
    pub fn rel_err_k_tilde(&self) -> Option<f64> {
        self.k_tilde.map(|k| (k - self.k_star).abs() / self.k_star)
    }
    pub fn rel_err_k_tilde_star(&self) -> f64 {
        (self.k_tilde_star - self.k_star).abs() / self.k_star
    }
}

/// Figures 5-6's data.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Figure56 {
    pub points: Vec<StiffnessPoint>,
    /// Alphas where `K*` does not exist.
    pub missing: Vec<f64>,
}

/// alpha = 0.02, 0.04, ..., 0.80 (40 values).
pub fn figure56_alphas() -> Vec<f64> {
    (1..=40).map(|i| 0.02 * i as f64).collect()
}

/// Computes figures 5-6 at `V_X = 1`, `V_Y = 0.1`.
pub fn figure56_data(stance: &NumericalStance) -> Figure56 {
    let alphas = figure56_alphas();
    let tds: Vec<Touchdown> = alphas
        .iter()
        .map(|&a| Touchdown::new(FIG_VX, FIG_VY, a))
        .collect();
    let solved = sweep(stance, &tds);
    let mut points = Vec::new();
    let mut missing = Vec::new();
    for (td, s) in tds.iter().zip(solved) {
        match s {
            Some((k_star, _)) => points.push(StiffnessPoint {
                alpha: td.alpha,
                k_star,
                k_tilde: bvp::k_tilde(td),
                k_tilde_star: bvp::k_tilde_star(td),
            }),
            None => missing.push(td.alpha),
        }
    }
    Figure56 { points, missing }
}

impl Figure56 {
    pub fn figure5(&self) -> Figure {
        let s = |f: &dyn Fn(&StiffnessPoint) -> Option<f64>| -> Vec<(f64, f64)> {
            self.points
                .iter()
                .filter_map(|p| f(p).map(|y| (p.alpha, y)))
                .collect()
        };
        Figure {
            id: "figure5".into(),
            caption: "K* against its approximations K~ (22) and K~* (24); V_X = 1, V_Y = 0.1."
                .into(),
            panels: vec![panel(
                "stiffness",
                "alpha (rad, from vertical)",
                "K",
                Scale::Linear,
                Scale::Log,
                vec![
                    Series {
                        label: "K* (numerical)".into(),
                        points: s(&|p| Some(p.k_star)),
                    },
                    Series {
                        label: "K~ (22)".into(),
                        points: s(&|p| p.k_tilde),
                    },
                    Series {
                        label: "K~* (24)".into(),
                        points: s(&|p| Some(p.k_tilde_star)),
                    },
                ],
            )],
        }
    }

    pub fn figure6(&self) -> Figure {
        let s = |f: &dyn Fn(&StiffnessPoint) -> Option<f64>| -> Vec<(f64, f64)> {
            self.points
                .iter()
                .filter_map(|p| f(p).map(|y| (p.alpha, y)))
                .collect()
        };
        Figure {
            id: "figure6".into(),
            caption: "Relative errors |K~ - K*|/K* and |K~* - K*|/K*; V_X = 1, V_Y = 0.1.".into(),
            panels: vec![panel(
                "relative error",
                "alpha (rad, from vertical)",
                "relative error",
                Scale::Linear,
                Scale::Log,
                vec![
                    Series {
                        label: "|K~ (22) - K*| / K*".into(),
                        points: s(&|p| p.rel_err_k_tilde()),
                    },
                    Series {
                        label: "|K~* (24) - K*| / K*".into(),
                        points: s(&|p| Some(p.rel_err_k_tilde_star())),
                    },
                ],
            )],
        }
    }

    /// The point at (the grid value closest to) `alpha`.
    pub fn at(&self, alpha: f64) -> Option<&StiffnessPoint> {
        self.points
            .iter()
            .min_by(|a, b| (a.alpha - alpha).abs().total_cmp(&(b.alpha - alpha).abs()))
    }

    fn csv5(&self) -> Result<Vec<u8>, String> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record([
            "alpha_rad_from_vertical",
            "k_star",
            "k_tilde_22",
            "k_tilde_star_24",
        ])
        .map_err(|e| e.to_string())?;
        for p in &self.points {
            w.write_record([
                p.alpha.to_string(),
                p.k_star.to_string(),
                p.k_tilde.map(|v| v.to_string()).unwrap_or_default(),
                p.k_tilde_star.to_string(),
            ])
            .map_err(|e| e.to_string())?;
        }
        w.into_inner().map_err(|e| e.to_string())
    }

    fn csv6(&self) -> Result<Vec<u8>, String> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record([
            "alpha_rad_from_vertical",
            "rel_err_k_tilde_22",
            "rel_err_k_tilde_star_24",
        ])
        .map_err(|e| e.to_string())?;
        for p in &self.points {
            w.write_record([
                p.alpha.to_string(),
                p.rel_err_k_tilde()
                    .map(|v| v.to_string())
                    .unwrap_or_default(),
                p.rel_err_k_tilde_star().to_string(),
            ])
            .map_err(|e| e.to_string())?;
        }
        w.into_inner().map_err(|e| e.to_string())
    }
}

// ---------------------------------------------------------------------------------------------
// Section 5: the athletes (Tables 2-5).

/// The two groups of runners.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Group {
    Sprint,
    LongDistance,
}

impl Group {
    pub fn name(&self) -> &'static str {
        match self {
            Group::Sprint => "sprint",
            Group::LongDistance => "long_distance",
        }
    }
}

/// Model columns of Table 4 (any may be absent).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelValues {
    pub k_star: Option<f64>,
    pub t_star: Option<f64>,
    pub t_c_s: Option<f64>,
    pub t_a_s: Option<f64>,
    pub t_s_s: Option<f64>,
    pub l_s_m: Option<f64>,
}

/// Video columns of Table 4 (any may be absent).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VideoValues {
    pub t_c_s: Option<f64>,
    pub t_a_s: Option<f64>,
    pub t_s_s: Option<f64>,
    pub l_s_m: Option<f64>,
}

/// Relative errors (42) of Table 5 (any may be absent).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Errors {
    pub t_c: Option<f64>,
    pub t_a: Option<f64>,
    pub t_s: Option<f64>,
    pub l_s: Option<f64>,
}

impl Errors {
    fn get(&self, i: usize) -> Option<f64> {
        [self.t_c, self.t_a, self.t_s, self.l_s][i]
    }
}

/// One athlete: Table 2's measurements, Table 3's dimensionless inputs, Table 4's video
/// columns and, optionally, the published model values and errors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Athlete {
    pub id: String,
    pub group: Group,
    pub sex: Option<String>,
    pub mass_kg: Option<f64>,
    pub l0_m: f64,
    pub vx_m_s: f64,
    pub vy_m_s: f64,
    /// Table 3's horizontal Froude number.
    #[serde(rename = "VX")]
    pub vx_froude: Option<f64>,
    /// Table 3's vertical Froude number.
    #[serde(rename = "VY")]
    pub vy_froude: Option<f64>,
    pub alpha_rad_from_vertical: f64,
    pub video: Option<VideoValues>,
    pub published: Option<ModelValues>,
    pub published_errors: Option<Errors>,
}

/// A group's published summary rows (Table 4's EX and SD rows, Table 5's mean errors).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroupStats {
    pub group: Group,
    pub published_mean: Option<ModelValues>,
    pub published_sd: Option<ModelValues>,
    pub video_mean: Option<VideoValues>,
    pub video_sd: Option<VideoValues>,
    pub published_mean_errors: Option<Errors>,
}

/// The contents of an athletes file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AthleteFile {
    #[serde(default)]
    pub athlete: Vec<Athlete>,
    #[serde(default)]
    pub group: Vec<GroupStats>,
}

impl AthleteFile {
    /// Parses and checks an athletes file; errors name the file and the offending key.
    pub fn parse(text: &str, path: &Path) -> Result<Self, PaperError> {
        let err = |message: String| PaperError::Athletes {
            path: path.to_path_buf(),
            message,
        };
        let file: AthleteFile = toml::from_str(text).map_err(|e| err(e.to_string()))?;
        if file.athlete.is_empty() {
            return Err(err("no [[athlete]] entries".into()));
        }
        let mut seen = BTreeSet::new();
        for a in &file.athlete {
            if !seen.insert(a.id.clone()) {
                return Err(err(format!("athlete id {:?} appears twice", a.id)));
            }
            let pos = |key: &str, v: f64| {
                if v.is_finite() && v > 0.0 {
                    Ok(())
                } else {
                    Err(err(format!(
                        "athlete {:?}: {key} must be a positive number, got {v}",
                        a.id
                    )))
                }
            };
            pos("l0_m", a.l0_m)?;
            pos("vx_m_s", a.vx_m_s)?;
            pos("vy_m_s", a.vy_m_s)?;
            if let Some(v) = a.vx_froude {
                pos("VX", v)?;
            }
            if let Some(v) = a.vy_froude {
                pos("VY", v)?;
            }
            let al = a.alpha_rad_from_vertical;
            if !(al > 0.0 && al < PI / 2.0) {
                return Err(err(format!(
                    "athlete {:?}: alpha_rad_from_vertical must be in (0, pi/2), got {al} \
                     (is it in degrees, or measured from the horizontal?)",
                    a.id
                )));
            }
        }
        Ok(file)
    }

    /// Reads and parses a file.
    pub fn load(path: &Path) -> Result<Self, PaperError> {
        let text = std::fs::read_to_string(path).map_err(|source| PaperError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }
}

/// The model's values for one athlete (one set of inputs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ModelResult {
    pub vx_froude: f64,
    pub vy_froude: f64,
    pub alpha: f64,
    pub k_star: f64,
    pub t_star: f64,
    /// `t_c* = sqrt(l0/g) T*` (40), s.
    pub t_c_s: f64,
    /// `t_a = 2 v_y / g` (5), s.
    pub t_a_s: f64,
    /// `t_s = t_c* + 2 t_a`, s.
    pub t_s_s: f64,
    /// `l_s = 2 l0 sin(alpha) + v_x t_a` (41), m.
    pub l_s_m: f64,
}

impl ModelResult {
    fn get(&self, i: usize) -> f64 {
        [
            self.k_star,
            self.t_star,
            self.t_c_s,
            self.t_a_s,
            self.t_s_s,
            self.l_s_m,
        ][i]
    }

    /// Relative errors (42) against the video.
    pub fn errors(&self, video: &VideoValues) -> Errors {
        let e = |m: f64, v: Option<f64>| v.map(|v| ((m - v) / v).abs());
        Errors {
            t_c: e(self.t_c_s, video.t_c_s),
            t_a: e(self.t_a_s, video.t_a_s),
            t_s: e(self.t_s_s, video.t_s_s),
            l_s: e(self.l_s_m, video.l_s_m),
        }
    }
}

impl ModelValues {
    fn get(&self, i: usize) -> Option<f64> {
        [
            self.k_star,
            self.t_star,
            self.t_c_s,
            self.t_a_s,
            self.t_s_s,
            self.l_s_m,
        ][i]
    }
}

/// The model for dimensionless inputs `(V_X, V_Y, alpha)`, with the flight quantities from the
/// measured speeds `v_x`, `v_y` (m/s).
pub fn athlete_model(
    stance: &NumericalStance,
    l0_m: f64,
    td: Touchdown,
    vx_m_s: f64,
    vy_m_s: f64,
) -> Result<ModelResult, BvpError> {
    let s = bvp::solve(&td, stance)?;
    let t_c = (l0_m / G).sqrt() * s.t_star;
    let t_a = 2.0 * vy_m_s / G;
    Ok(ModelResult {
        vx_froude: td.vx,
        vy_froude: td.vy,
        alpha: td.alpha,
        k_star: s.k_star,
        t_star: s.t_star,
        t_c_s: t_c,
        t_a_s: t_a,
        t_s_s: t_c + 2.0 * t_a,
        l_s_m: 2.0 * l0_m * td.alpha.sin() + vx_m_s * t_a,
    })
}

/// Everything computed for one athlete.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AthleteResult {
    pub athlete: Athlete,
    /// (a) from Table 3's `V_X`, `V_Y`, alpha (the paper's way); flight times from Table 2.
    pub from_table3: Option<ModelResult>,
    /// (b) from Table 2: `V_X = v_x/sqrt(g l0)`, `V_Y = v_y/sqrt(g l0)`, alpha from Table 3.
    pub from_table2: ModelResult,
    pub errors_a: Option<Errors>,
    pub errors_b: Option<Errors>,
    /// Errors (42) recomputed from the published model and video columns of Table 4.
    pub errors_from_published: Option<Errors>,
    /// `t_a = 2 V_Y sqrt(l0/g)` from Table 3's `V_Y` (an alternative to Table 2's `v_y`).
    pub t_a_from_vy_froude: Option<f64>,
    /// `l_s` with Table 3's Froude numbers turned back into speeds.
    pub l_s_from_froude: Option<f64>,
    /// The alpha (with Table 3's `V_X`, `V_Y`) whose `K*` is the published one.
    pub alpha_for_published_k: Option<f64>,
    /// The alpha (with Table 3's `V_X`, `V_Y`) whose `T*` is the published one.
    pub alpha_for_published_t: Option<f64>,
}

/// Group means (and sample standard deviations of the published rows).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GroupResult {
    pub group: Group,
    pub ids: Vec<String>,
    pub mean_a: Option<[f64; 6]>,
    pub mean_b: [f64; 6],
    /// Mean and sample SD of the published per-athlete values (None where some are absent).
    pub mean_of_published: [Option<f64>; 6],
    pub sd_of_published: [Option<f64>; 6],
    pub mean_of_video: [Option<f64>; 4],
    pub sd_of_video: [Option<f64>; 4],
    /// Mean errors (42) of (a), (b), of the published per-athlete errors, and recomputed
    /// from the published Table 4 columns.
    pub mean_errors_a: [Option<f64>; 4],
    pub mean_errors_b: [Option<f64>; 4],
    pub mean_of_published_errors: [Option<f64>; 4],
    pub mean_errors_from_published: [Option<f64>; 4],
    pub published: Option<GroupStats>,
}

fn mean_sd(v: &[Option<f64>]) -> (Option<f64>, Option<f64>) {
    if v.is_empty() || v.iter().any(|x| x.is_none()) {
        return (None, None);
    }
    let x: Vec<f64> = v.iter().flatten().copied().collect();
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let sd =
        (x.len() > 1).then(|| (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt());
    (Some(m), sd)
}

/// The alpha in `[0.6 alpha0, 1.4 alpha0]` at which `K*` (`use_t = false`) or `T*` equals
/// `target`, by bisection (`K*` falls and `T*` grows with alpha).
fn alpha_for(
    stance: &NumericalStance,
    vx: f64,
    vy: f64,
    alpha0: f64,
    target: f64,
    use_t: bool,
) -> Option<f64> {
    let f = |a: f64| {
        bvp::solve(&Touchdown::new(vx, vy, a), stance).map(|s| {
            if use_t {
                target - s.t_star
            } else {
                s.k_star - target
            }
        })
    };
    let (mut lo, mut hi) = (0.6 * alpha0, 1.4 * alpha0);
    if !(f(lo).ok()? > 0.0 && f(hi).ok()? < 0.0) {
        return None;
    }
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if f(mid).ok()? > 0.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    Some(0.5 * (lo + hi))
}

fn athlete_result(stance: &NumericalStance, a: &Athlete) -> Result<AthleteResult, PaperError> {
    let bvp_err = |way: &str| {
        let id = a.id.clone();
        let way = way.to_string();
        move |source| PaperError::Bvp {
            context: format!("athlete {id} ({way})"),
            source,
        }
    };
    let scale = (G * a.l0_m).sqrt();
    let alpha = a.alpha_rad_from_vertical;
    let td_a = match (a.vx_froude, a.vy_froude) {
        (Some(vx), Some(vy)) => Some(Touchdown::new(vx, vy, alpha)),
        _ => None,
    };
    let from_table3 = td_a
        .map(|td| athlete_model(stance, a.l0_m, td, a.vx_m_s, a.vy_m_s))
        .transpose()
        .map_err(bvp_err("Table 3 inputs"))?;
    let td_b = Touchdown::new(a.vx_m_s / scale, a.vy_m_s / scale, alpha);
    let from_table2 = athlete_model(stance, a.l0_m, td_b, a.vx_m_s, a.vy_m_s)
        .map_err(bvp_err("Table 2 inputs"))?;
    let errors_a = a
        .video
        .as_ref()
        .and_then(|v| from_table3.map(|m| m.errors(v)));
    let errors_b = a.video.as_ref().map(|v| from_table2.errors(v));
    let errors_from_published = match (&a.published, &a.video) {
        (Some(p), Some(v)) => {
            let e = |m: Option<f64>, v: Option<f64>| Some(((m? - v?) / v?).abs());
            Some(Errors {
                t_c: e(p.t_c_s, v.t_c_s),
                t_a: e(p.t_a_s, v.t_a_s),
                t_s: e(p.t_s_s, v.t_s_s),
                l_s: e(p.l_s_m, v.l_s_m),
            })
        }
        _ => None,
    };
    let t_a_from_vy_froude = a.vy_froude.map(|vy| 2.0 * vy * (a.l0_m / G).sqrt());
    let l_s_from_froude = match (a.vx_froude, t_a_from_vy_froude) {
        (Some(vx), Some(ta)) => Some(2.0 * a.l0_m * alpha.sin() + vx * scale * ta),
        _ => None,
    };
    let implied = |v: Option<f64>, use_t: bool| match (td_a, v) {
        (Some(td), Some(v)) => alpha_for(stance, td.vx, td.vy, alpha, v, use_t),
        _ => None,
    };
    let alpha_for_published_k = implied(a.published.and_then(|p| p.k_star), false);
    let alpha_for_published_t = implied(a.published.and_then(|p| p.t_star), true);
    Ok(AthleteResult {
        athlete: a.clone(),
        from_table3,
        from_table2,
        errors_a,
        errors_b,
        errors_from_published,
        t_a_from_vy_froude,
        l_s_from_froude,
        alpha_for_published_k,
        alpha_for_published_t,
    })
}

fn group_results(file: &AthleteFile, rows: &[AthleteResult]) -> Vec<GroupResult> {
    let groups: BTreeSet<Group> = rows.iter().map(|r| r.athlete.group).collect();
    groups
        .into_iter()
        .map(|g| {
            let rs: Vec<&AthleteResult> = rows.iter().filter(|r| r.athlete.group == g).collect();
            let col6 = |f: &dyn Fn(&AthleteResult) -> Option<f64>| -> (Option<f64>, Option<f64>) {
                mean_sd(&rs.iter().map(|r| f(r)).collect::<Vec<_>>())
            };
            let mean_a = if rs.iter().all(|r| r.from_table3.is_some()) {
                Some(std::array::from_fn(|i| {
                    col6(&|r| r.from_table3.map(|m| m.get(i)))
                        .0
                        .unwrap_or(f64::NAN)
                }))
            } else {
                None
            };
            let mean_b = std::array::from_fn(|i| {
                col6(&|r| Some(r.from_table2.get(i))).0.unwrap_or(f64::NAN)
            });
            let pubm: [(Option<f64>, Option<f64>); 6] =
                std::array::from_fn(|i| col6(&|r| r.athlete.published.and_then(|p| p.get(i))));
            let vid: [(Option<f64>, Option<f64>); 4] = std::array::from_fn(|i| {
                col6(&|r| {
                    r.athlete
                        .video
                        .and_then(|v| [v.t_c_s, v.t_a_s, v.t_s_s, v.l_s_m][i])
                })
            });
            GroupResult {
                group: g,
                ids: rs.iter().map(|r| r.athlete.id.clone()).collect(),
                mean_a,
                mean_b,
                mean_of_published: pubm.map(|p| p.0),
                sd_of_published: pubm.map(|p| p.1),
                mean_of_video: vid.map(|p| p.0),
                sd_of_video: vid.map(|p| p.1),
                mean_errors_a: std::array::from_fn(|i| {
                    col6(&|r| r.errors_a.and_then(|e| e.get(i))).0
                }),
                mean_errors_b: std::array::from_fn(|i| {
                    col6(&|r| r.errors_b.and_then(|e| e.get(i))).0
                }),
                mean_of_published_errors: std::array::from_fn(|i| {
                    col6(&|r| r.athlete.published_errors.and_then(|e| e.get(i))).0
                }),
                mean_errors_from_published: std::array::from_fn(|i| {
                    col6(&|r| r.errors_from_published.and_then(|e| e.get(i))).0
                }),
                published: file.group.iter().find(|s| s.group == g).cloned(),
            }
        })
        .collect()
}

/// Section 5 recomputed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AthleteTables {
    pub rows: Vec<AthleteResult>,
    pub groups: Vec<GroupResult>,
}

/// Computes Tables 4-5 for every athlete of `file` (in parallel, in file order).
pub fn athlete_tables(
    stance: &NumericalStance,
    file: &AthleteFile,
) -> Result<AthleteTables, PaperError> {
    let rows = file
        .athlete
        .par_iter()
        .map(|a| athlete_result(stance, a))
        .collect::<Result<Vec<_>, _>>()?;
    let groups = group_results(file, &rows);
    Ok(AthleteTables { rows, groups })
}

// ---------------------------------------------------------------------------------------------
// Comparison of published and recomputed numbers.

/// One published number against its recomputations.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check {
    /// Where the number is printed (`"Section 4"`, `"Table 4"`, `"Table 5"`).
    pub table: String,
    /// Athlete id, `"mean sprint"`, `"SD long_distance"`, or the example's name.
    pub item: String,
    /// `"K*"`, `"T*"`, `"t_c* (s)"`, ...
    pub quantity: String,
    pub published: f64,
    /// Recomputed values `(how, value)`; the first one decides the flag.
    pub recomputed: Vec<(String, f64)>,
    /// A difference up to this absolute size also counts as agreement (the printed precision).
    pub abs_tol: f64,
    /// The first recomputation differs from the published value by more than 1 % (and more
    /// than `abs_tol`).
    pub flagged: bool,
    /// Why it differs (or what reproduces it), where it can be told.
    pub why: String,
}

impl Check {
    /// Whether `v` agrees with the published value.
    pub fn agrees(&self, v: f64) -> bool {
        close(v, self.published) || (v - self.published).abs() <= self.abs_tol
    }

    /// Relative difference `(recomputed - published) / published` of the `i`-th recomputation.
    pub fn rel_diff(&self, i: usize) -> f64 {
        (self.recomputed[i].1 - self.published) / self.published
    }
}

/// Relative difference, `(x - p) / p`.
fn rd(x: f64, p: f64) -> f64 {
    (x - p) / p
}

fn close(x: f64, p: f64) -> bool {
    rd(x, p).abs() <= FLAG_THRESHOLD
}

/// Errors (42) are small numbers computed from 3-digit columns: a difference counts when it
/// is above 1 % relative AND above half a percentage point (0.005) absolute.
const ERR_ABS_TOL: f64 = 0.005;
/// Standard deviations are printed with 3 decimals.
const SD_ABS_TOL: f64 = 0.0005 + 1e-12;

fn close_err(x: f64, p: f64) -> bool {
    close(x, p) || (x - p).abs() <= ERR_ABS_TOL
}

/// The two numbers, printed with 3 decimals, differ in exactly one digit.
fn one_digit_apart(a: f64, b: f64) -> bool {
    let (x, y) = (format!("{a:.3}"), format!("{b:.3}"));
    x.len() == y.len() && x.chars().zip(y.chars()).filter(|(p, q)| p != q).count() == 1
}

const QUANTITIES: [&str; 6] = ["K*", "T*", "t_c* (s)", "t_a (s)", "t_s (s)", "l_s (m)"];
const ERR_QUANTITIES: [&str; 4] = ["error t_c", "error t_a", "error t_s", "error l_s"];

fn fmt_alts(alts: &[(&str, f64)], p: f64) -> String {
    alts.iter()
        .map(|(name, v)| format!("{name} = {v:.4} ({:+.1} %)", 100.0 * rd(*v, p)))
        .collect::<Vec<_>>()
        .join("; ")
}

fn athlete_checks(r: &AthleteResult, all: &[AthleteResult]) -> Vec<Check> {
    let a = &r.athlete;
    let Some(p) = a.published else {
        return Vec::new();
    };
    let mut out = Vec::new();
    let scale = (G * a.l0_m).sqrt();
    let tscale = (a.l0_m / G).sqrt();
    let ma = r.from_table3;
    let mb = r.from_table2;
    for (i, q) in QUANTITIES.iter().enumerate() {
        let Some(pv) = p.get(i) else { continue };
        let mut rec = Vec::new();
        if let Some(m) = ma {
            rec.push(("(a) Table 3 inputs".to_string(), m.get(i)));
        }
        rec.push(("(b) Table 2 inputs".to_string(), mb.get(i)));
        let flagged = !close(rec[0].1, pv);
        let b_ok = close(mb.get(i), pv);
        let mut why = Vec::<String>::new();
        match i {
            0 | 1 => {
                let implied = if i == 0 {
                    r.alpha_for_published_k
                } else {
                    r.alpha_for_published_t
                };
                let other = if i == 0 {
                    r.alpha_for_published_t
                } else {
                    r.alpha_for_published_k
                };
                let al = a.alpha_rad_from_vertical;
                if let (Some(vx3), Some(vy3)) = (a.vx_froude, a.vy_froude) {
                    let (vx2, vy2) = (a.vx_m_s / scale, a.vy_m_s / scale);
                    let inputs_differ = (vx2 - vx3).abs() > 0.005 || (vy2 - vy3).abs() > 0.005;
                    if !flagged && !b_ok {
                        why.push(format!(
                            "the paper used Table 3's inputs: Table 2 gives V_X = v_x/sqrt(g l0) = \
                             {vx2:.3}, V_Y = {vy2:.3} (Table 3: {vx3}, {vy3})"
                        ));
                    } else if flagged && b_ok {
                        why.push(format!(
                            "Table 3's V_X = {vx3}, V_Y = {vy3} are rounded; from Table 2's \
                             v_x/sqrt(g l0) = {vx2:.3}, v_y/sqrt(g l0) = {vy2:.3} the published \
                             value is reproduced"
                        ));
                    } else if flagged && inputs_differ {
                        why.push(format!(
                            "Table 2 gives V_X = {vx2:.3}, V_Y = {vy2:.3} (Table 3: {vx3}, {vy3}); \
                             neither reproduces it"
                        ));
                    }
                }
                if flagged && i == 1 {
                    if let (Some(tc), Some(m)) = (p.t_c_s, ma) {
                        let ours = tscale * m.t_star;
                        let printed = tscale * pv;
                        if close(ours, tc) && !close(printed, tc) {
                            why.push(format!(
                                "the row's own t_c* = {tc} agrees with sqrt(l0/g) x our T* \
                                 ({ours:.4}), not with the printed T* ({printed:.4}): the printed \
                                 T* looks like a typo"
                            ));
                        }
                    }
                }
                if flagged {
                    let same: Vec<&str> = all
                        .iter()
                        .filter(|o| {
                            o.athlete.id != a.id
                                && o.athlete.published.and_then(|op| op.get(i)) == Some(pv)
                        })
                        .map(|o| o.athlete.id.as_str())
                        .collect();
                    if !same.is_empty() {
                        why.push(format!("the same printed value as {}'s", same.join(", ")));
                    }
                }
                if flagged {
                    if let Some(ia) = implied {
                        let mut s = format!(
                            "with Table 3's V_X, V_Y the published {q} needs alpha = {ia:.4} \
                             (Table 3: {al})"
                        );
                        if (ia * 100.0).round() / 100.0 == al {
                            s.push_str(", which Table 3 rounds to its value: alpha is rounded");
                        } else if let Some(o) = other {
                            if (o - ia).abs() < 0.005 {
                                let name = if i == 0 { "T*" } else { "K*" };
                                s.push_str(&format!(
                                    "; the published {name} needs alpha = {o:.4} too: both \
                                     were computed with alpha ~ {:.2}, not Table 3's {al}",
                                    0.5 * (o + ia)
                                ));
                            } else {
                                let name = if i == 0 { "T*" } else { "K*" };
                                s.push_str(&format!(
                                    "; but the published {name} needs alpha = {o:.4}: no single \
                                     alpha explains both"
                                ));
                            }
                        }
                        why.push(s);
                    }
                }
            }
            2 => {
                if let Some(t) = p.t_star {
                    let v = tscale * t;
                    rec.push(("sqrt(l0/g) x published T*".into(), v));
                    if close(v, pv) {
                        if flagged {
                            why.push(format!(
                                "consistent with the published T* (sqrt(l0/g) T* = {v:.4}): \
                                 the difference comes from T*"
                            ));
                        }
                    } else {
                        why.push(format!(
                            "inconsistent with the published T* = {t}: sqrt(l0/g) T* = {v:.4}"
                        ));
                    }
                }
            }
            3 => {
                if let Some(ta3) = r.t_a_from_vy_froude {
                    rec.push(("2 V_Y sqrt(l0/g) (Table 3's V_Y)".into(), ta3));
                    let vy_implied = G * pv / 2.0;
                    if flagged && close(ta3, pv) {
                        why.push(format!(
                            "computed from Table 3's V_Y (2 V_Y sqrt(l0/g) = {ta3:.4}), not from \
                             Table 2's v_y = {} m/s (which would need v_y = {vy_implied:.3})",
                            a.vy_m_s
                        ));
                    } else if flagged {
                        why.push(format!(
                            "neither Table 2's v_y nor Table 3's V_Y reproduces it; it implies \
                             v_y = g t_a / 2 = {vy_implied:.3} m/s (Table 2: {})",
                            a.vy_m_s
                        ));
                    } else {
                        why.push("= 2 v_y / g from Table 2's v_y".into());
                    }
                }
            }
            4 => {
                if let (Some(tc), Some(ta)) = (p.t_c_s, p.t_a_s) {
                    let v = tc + 2.0 * ta;
                    rec.push(("published t_c* + 2 t_a".into(), v));
                    if !close(v, pv) {
                        why.push(format!(
                            "inconsistent with its own row: t_c* + 2 t_a = {tc} + 2 x {ta} = {v:.3}"
                        ));
                    } else if flagged {
                        why.push(format!(
                            "= published t_c* + 2 t_a ({v:.3}): follows the row's t_c* and t_a"
                        ));
                    }
                }
            }
            5 => {
                let two_l_sin = 2.0 * a.l0_m * a.alpha_rad_from_vertical.sin();
                let mut alts = Vec::new();
                if let Some(v) = r.l_s_from_froude {
                    alts.push(("Table 3's V_X, V_Y as speeds", v));
                }
                if let Some(ta) = p.t_a_s {
                    alts.push((
                        "Table 2's v_x with the published t_a",
                        two_l_sin + a.vx_m_s * ta,
                    ));
                }
                for (n, v) in &alts {
                    rec.push((n.to_string(), *v));
                }
                if flagged {
                    let ok: Vec<&str> = alts
                        .iter()
                        .filter(|(_, v)| close(*v, pv))
                        .map(|(n, _)| *n)
                        .collect();
                    if ok.is_empty() {
                        why.push(format!(
                            "not reproduced by any variant of (41): {}",
                            fmt_alts(&alts, pv)
                        ));
                    } else {
                        why.push(format!("reproduced with {}", ok.join(" and ")));
                    }
                }
            }
            _ => {}
        }
        out.push(Check {
            table: "Table 4".into(),
            item: a.id.clone(),
            quantity: q.to_string(),
            published: pv,
            recomputed: rec,
            abs_tol: 0.0,
            flagged,
            why: why.join("; "),
        });
    }
    if let Some(pe) = a.published_errors {
        for (i, q) in ERR_QUANTITIES.iter().enumerate() {
            let Some(pv) = pe.get(i) else { continue };
            let mut rec = Vec::new();
            if let Some(e) = r.errors_a.and_then(|e| e.get(i)) {
                rec.push(("(a) Table 3 inputs".to_string(), e));
            }
            if let Some(e) = r.errors_b.and_then(|e| e.get(i)) {
                rec.push(("(b) Table 2 inputs".to_string(), e));
            }
            let from_pub = r.errors_from_published.and_then(|e| e.get(i));
            if let Some(e) = from_pub {
                rec.push(("from the published Table 4 columns".to_string(), e));
            }
            if rec.is_empty() {
                continue;
            }
            let flagged = !close_err(rec[0].1, pv);
            let mut why = String::new();
            if let Some(e) = from_pub {
                if !close_err(e, pv) {
                    why = format!(
                        "inconsistent with Table 4's own model and video columns, which give \
                         {e:.4}"
                    );
                    if (e - 10.0 * pv).abs() < 0.001 || (pv - 10.0 * e).abs() < 0.001 {
                        why.push_str(" (a factor of 10: a misplaced digit)");
                    }
                } else if flagged {
                    why = format!(
                        "follows Table 4's published columns ({e:.4}); the difference comes \
                         from the model values"
                    );
                }
            }
            out.push(Check {
                table: "Table 5".into(),
                item: a.id.clone(),
                quantity: q.to_string(),
                published: pv,
                recomputed: rec,
                abs_tol: ERR_ABS_TOL,
                flagged,
                why,
            });
        }
    }
    out
}

fn group_checks(g: &GroupResult) -> Vec<Check> {
    let mut out = Vec::new();
    let Some(ps) = &g.published else {
        return out;
    };
    let gname = g.group.name();
    // Every column's mean and SD from the published rows, to spot values in the wrong column.
    let names: Vec<&str> = QUANTITIES
        .iter()
        .copied()
        .chain([
            "video t_c (s)",
            "video t_a (s)",
            "video t_s (s)",
            "video l_s (m)",
        ])
        .collect();
    let row_means: Vec<Option<f64>> = g
        .mean_of_published
        .iter()
        .chain(g.mean_of_video.iter())
        .copied()
        .collect();
    let row_sds: Vec<Option<f64>> = g
        .sd_of_published
        .iter()
        .chain(g.sd_of_video.iter())
        .copied()
        .collect();
    let vid = |v: &VideoValues, i: usize| [v.t_c_s, v.t_a_s, v.t_s_s, v.l_s_m][i];
    for (i, q) in names.iter().enumerate() {
        for sd in [false, true] {
            let pv = match (i < 6, sd) {
                (true, false) => ps.published_mean.and_then(|m| m.get(i)),
                (true, true) => ps.published_sd.and_then(|m| m.get(i)),
                (false, false) => ps.video_mean.as_ref().and_then(|v| vid(v, i - 6)),
                (false, true) => ps.video_sd.as_ref().and_then(|v| vid(v, i - 6)),
            };
            let cols = if sd { &row_sds } else { &row_means };
            let (Some(pv), Some(rows)) = (pv, cols[i]) else {
                continue;
            };
            let mut rec = vec![(
                if sd {
                    "sample SD of the published rows"
                } else {
                    "mean of the published rows"
                }
                .to_string(),
                rows,
            )];
            if !sd && i < 6 {
                if let Some(m) = g.mean_a {
                    rec.push(("(a) Table 3 inputs".into(), m[i]));
                }
                rec.push(("(b) Table 2 inputs".into(), g.mean_b[i]));
            }
            let abs_tol = if sd { SD_ABS_TOL } else { 0.0 };
            let ok = close(rows, pv) || (rows - pv).abs() <= abs_tol;
            let mut why = String::new();
            if !ok {
                why = format!(
                    "inconsistent with the column: the published rows give {}",
                    num(rows)
                );
                let other: Vec<&str> = cols
                    .iter()
                    .enumerate()
                    .filter(|(j, v)| {
                        *j != i && v.is_some_and(|v| close(v, pv) || (v - pv).abs() <= abs_tol)
                    })
                    .map(|(j, _)| names[j])
                    .collect();
                if !other.is_empty() {
                    why.push_str(&format!(
                        "; it is the {} of the {} column: printed in the wrong column",
                        if sd { "SD" } else { "mean" },
                        other.join(" / ")
                    ));
                } else if one_digit_apart(pv, rows) {
                    why.push_str(" (one digit apart: a typo)");
                }
            }
            out.push(Check {
                table: "Table 4".into(),
                item: format!("{} {gname}", if sd { "SD" } else { "mean" }),
                quantity: q.to_string(),
                published: pv,
                recomputed: rec,
                abs_tol,
                flagged: !ok,
                why,
            });
        }
    }
    for (i, q) in ERR_QUANTITIES.iter().enumerate() {
        let (Some(pv), Some(rows)) = (
            ps.published_mean_errors.and_then(|e| e.get(i)),
            g.mean_of_published_errors[i],
        ) else {
            continue;
        };
        let mut rec = vec![("mean of the published rows".to_string(), rows)];
        for (n, v) in [
            ("(a) Table 3 inputs", g.mean_errors_a[i]),
            ("(b) Table 2 inputs", g.mean_errors_b[i]),
            (
                "from the published Table 4 columns",
                g.mean_errors_from_published[i],
            ),
        ] {
            if let Some(v) = v {
                rec.push((n.to_string(), v));
            }
        }
        let ok = close_err(rows, pv);
        let mut why = String::new();
        if !ok {
            why = format!(
                "inconsistent with the column: the published rows give {}",
                num(rows)
            );
            if let Some(v) = g.mean_errors_from_published[i] {
                if close_err(v, pv) {
                    why.push_str(&format!(
                        "; it is the mean of the errors recomputed from Table 4's columns ({})",
                        num(v)
                    ));
                }
            }
        }
        out.push(Check {
            table: "Table 5".into(),
            item: format!("mean {gname}"),
            quantity: q.to_string(),
            published: pv,
            recomputed: rec,
            abs_tol: ERR_ABS_TOL,
            flagged: !ok,
            why,
        });
    }
    out
}

/// Every comparison of a published number: section 4's example, Tables 4 and 5.
pub fn checks(example: &bvp::BvpSolution, tables: &AthleteTables) -> Vec<Check> {
    let mut out = vec![
        Check {
            table: "Section 4".into(),
            item: "example (V_X 1.60, V_Y 0.245, alpha 0.50)".into(),
            quantity: "K*".into(),
            published: EXAMPLE_K_STAR,
            recomputed: vec![("numerical shooting".into(), example.k_star)],
            abs_tol: 0.0,
            flagged: !close(example.k_star, EXAMPLE_K_STAR),
            why: String::new(),
        },
        Check {
            table: "Section 4".into(),
            item: "example (V_X 1.60, V_Y 0.245, alpha 0.50)".into(),
            quantity: "T*".into(),
            published: EXAMPLE_T_STAR,
            recomputed: vec![("numerical shooting".into(), example.t_star)],
            abs_tol: 0.0,
            flagged: !close(example.t_star, EXAMPLE_T_STAR),
            why: String::new(),
        },
    ];
    for r in &tables.rows {
        out.extend(athlete_checks(r, &tables.rows));
    }
    for g in &tables.groups {
        out.extend(group_checks(g));
    }
    out
}

// ---------------------------------------------------------------------------------------------
// Everything together: computation, report, files.

/// All the paper's reproduced data.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PaperData {
    pub figure2: Figure2,
    pub figure3: Figure3,
    pub figure4: Figure4,
    pub figure56: Figure56,
    /// Section 4's example recomputed: `(K*, T*)`.
    pub example: (f64, f64),
    pub tables: AthleteTables,
    pub checks: Vec<Check>,
}

impl PaperData {
    /// Figures 2-6 as plain series.
    pub fn figures(&self) -> Vec<Figure> {
        vec![
            self.figure2.figure(),
            self.figure3.figure(),
            self.figure4.figure(),
            self.figure56.figure5(),
            self.figure56.figure6(),
        ]
    }

    /// Ids of the athletes whose published `K*` is flagged.
    pub fn flagged_k_star_ids(&self) -> Vec<String> {
        self.checks
            .iter()
            .filter(|c| c.table == "Table 4" && c.quantity == "K*" && c.flagged)
            .filter(|c| self.tables.rows.iter().any(|r| r.athlete.id == c.item))
            .map(|c| c.item.clone())
            .collect()
    }
}

/// Computes every figure and table (sweeps in parallel).
pub fn compute(athletes: &AthleteFile) -> Result<PaperData, PaperError> {
    let stance = NumericalStance::default();
    let ex = bvp::solve(
        &Touchdown::new(EXAMPLE_VX, EXAMPLE_VY, EXAMPLE_ALPHA),
        &stance,
    )
    .map_err(|source| PaperError::Bvp {
        context: "section 4's example".into(),
        source,
    })?;
    let figure2 = figure2_data(&stance);
    let figure3 = figure3_data(&stance)?;
    let figure4 = figure4_data(&stance);
    let figure56 = figure56_data(&stance);
    let tables = athlete_tables(&stance, athletes)?;
    let checks = checks(&ex, &tables);
    Ok(PaperData {
        figure2,
        figure3,
        figure4,
        figure56,
        example: (ex.k_star, ex.t_star),
        tables,
        checks,
    })
}

fn num(v: f64) -> String {
    if !v.is_finite() {
        "-".into()
    } else if v.abs() >= 10.0 {
        format!("{v:.3}")
    } else {
        format!("{v:.4}")
    }
}

fn pct(d: f64, flag: bool) -> String {
    let s = format!("{:+.2} %", 100.0 * d);
    if flag {
        format!("**{s}**")
    } else {
        s
    }
}

fn checks_table(out: &mut String, checks: &[&Check]) {
    out.push_str("| Item | Published | Recomputed (relative difference) | Status | Why |\n");
    out.push_str("|---|---:|---|---|---|\n");
    for c in checks {
        let rec = c
            .recomputed
            .iter()
            .enumerate()
            .map(|(i, (how, v))| {
                let ok = c.agrees(*v);
                format!("{how}: {} ({})", num(*v), pct(c.rel_diff(i), !ok))
            })
            .collect::<Vec<_>>()
            .join("<br>");
        let status = if c.flagged { "**FLAGGED**" } else { "ok" };
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} |",
            c.item,
            num(c.published),
            rec,
            status,
            c.why
        );
    }
    out.push('\n');
}

/// The Markdown report: every published number against its recomputation(s), differences
/// above 1 % flagged with the reason where it can be told, and the figures' key checks.
pub fn report_markdown(data: &PaperData, athletes_path: &Path) -> String {
    let mut o = String::new();
    let flagged: Vec<&Check> = data.checks.iter().filter(|c| c.flagged).collect();
    o.push_str("# Reproduction of the paper's published numbers\n\n");
    let _ = writeln!(
        o,
        "Generated by `hopsim` from `{}`. Conventions: alpha in radians from the vertical; \
         g = {G} m/s^2; dimensionless stiffness K = k l0 / (m g), time in sqrt(l0/g). \
         Relative difference = (recomputed - published) / published; a difference above \
         {:.0} % is **bold**, and a published number is **FLAGGED** when its first recomputation \
         (for Table 4 rows: (a), the paper's way) differs by more. For Table 5's errors, which \
         are small numbers computed from 3-digit columns, a difference also has to exceed 0.005 \
         absolute.\n",
        athletes_path.display(),
        100.0 * FLAG_THRESHOLD
    );
    o.push_str(
        "Recomputations of Table 4: **(a)** K*, T* from Table 3's dimensionless V_X, V_Y, \
         alpha (as the paper does); **(b)** from Table 2: V_X = v_x / sqrt(g l0), \
         V_Y = v_y / sqrt(g l0), alpha from Table 3. In both, t_c* = sqrt(l0/g) T* (40), \
         t_a = 2 v_y / g (5) with Table 2's v_y, t_s = t_c* + 2 t_a, l_s = 2 l0 sin(alpha) + \
         v_x t_a (41) with Table 2's v_x; the relative errors (42) compare these with the video.\n\n",
    );
    let _ = writeln!(
        o,
        "**{} of {} published numbers are flagged.**\n",
        flagged.len(),
        data.checks.len()
    );

    // Section 4.
    o.push_str("## Section 4's example\n\n");
    let s4: Vec<&Check> = data
        .checks
        .iter()
        .filter(|c| c.table == "Section 4")
        .collect();
    checks_table(&mut o, &s4);

    // Figures.
    o.push_str("## Figures: key checks\n\n");
    let f2 = &data.figure2;
    let f3 = &data.figure3;
    let f4 = &data.figure4;
    let f56 = &data.figure56;
    let missing2: usize = f2.curves.iter().map(|c| c.missing).sum();
    let _ = writeln!(
        o,
        "- Figure 2 ({} curves of {FIG2_POINTS} points, {missing2} without a solution): K* \
         {} monotone (falling with alpha, rising with V_X).",
        f2.curves.len(),
        if f2.monotone { "is" } else { "is NOT" }
    );
    for (a, s, r2) in &f2.linear_fits_vy02 {
        let _ = writeln!(
            o,
            "  - V_Y = 0.2, alpha = {a}: straight-line fit of K* against V_X on [1.6, 4]: \
             slope {s:.3}, R^2 = {r2:.5}"
        );
    }
    let _ = writeln!(
        o,
        "- Figure 3 (alpha = 0.1, V_X = 1, V_Y = 0.1; L~ (20) evaluated at K = K*): K* = {:.3}, \
         T* = {:.4}, T~c (19) = {:.4} ({:+.2} % from T*); largest |theta - theta~| = {:.2e} rad, \
         |L - L~| = {:.2e} over [0, T*].",
        f3.k_star,
        f3.t_star,
        f3.t_c_tilde,
        100.0 * rd(f3.t_c_tilde, f3.t_star),
        f3.max_err_theta,
        f3.max_err_l
    );
    let _ = writeln!(
        o,
        "- Figure 4 (K = {FIG4_K_MIN:e}..{FIG4_K_MAX:e}, {} values; T in [0, eps pi], \
         {} intervals cut at an earlier numerical lift-off): fitted log-log slopes against \
         eps = 1/sqrt(K): theta {:.3}, L {:.3} (Theorem 2: 2). At K = {:.0}: errors {:.2e} and \
         {:.2e}, i.e. {:.3} eps^2 and {:.3} eps^2.",
        f4.points.len(),
        f4.restricted,
        f4.slope_theta,
        f4.slope_l,
        f4.points.last().map_or(f64::NAN, |p| p.k),
        f4.points.last().map_or(f64::NAN, |p| p.err_theta),
        f4.points.last().map_or(f64::NAN, |p| p.err_l),
        f4.points
            .last()
            .map_or(f64::NAN, |p| p.err_theta / (p.eps * p.eps)),
        f4.points
            .last()
            .map_or(f64::NAN, |p| p.err_l / (p.eps * p.eps)),
    );
    if let Some(p) = f56.at(0.02) {
        let _ = writeln!(
            o,
            "- Figures 5-6 (V_X = 1, V_Y = 0.1, alpha = 0.02..0.80): at alpha = {:.2}: K* = {:.3}, \
             K~* (24) = {:.3} (K~*/K* = {:.4}, relative error {:.2} %), K~ (22) = {} (relative \
             error {}).",
            p.alpha,
            p.k_star,
            p.k_tilde_star,
            p.k_tilde_star / p.k_star,
            100.0 * p.rel_err_k_tilde_star(),
            p.k_tilde.map_or("-".into(), num),
            p.rel_err_k_tilde()
                .map_or("-".into(), |e| format!("{:.2} %", 100.0 * e))
        );
    }
    let crossover = f56
        .points
        .iter()
        .find(|p| {
            p.rel_err_k_tilde()
                .is_some_and(|e| e < p.rel_err_k_tilde_star())
        })
        .map(|p| p.alpha);
    let under = f56
        .points
        .iter()
        .find(|p| p.k_tilde.is_some_and(|k| k < p.k_star))
        .map(|p| p.alpha);
    let undefined: Vec<f64> = f56
        .points
        .iter()
        .filter(|p| p.k_tilde.is_none())
        .map(|p| p.alpha)
        .collect();
    let _ = writeln!(
        o,
        "  - K~* is the closer approximation for alpha < {}; K~ approaches K* only slowly \
         (relative error {:.1} % at alpha = 0.1) and is undefined (theta_d <= alpha in (19)) \
         for alpha >= {}. K~ overestimates K* below alpha = {} and underestimates it from \
         there on; K~* underestimates K* throughout.\n",
        crossover.map_or("all alpha".into(), |a| format!("{a:.2}")),
        f56.at(0.1)
            .and_then(|p| p.rel_err_k_tilde())
            .map_or(f64::NAN, |e| 100.0 * e),
        undefined.first().map_or("-".into(), |a| format!("{a:.2}")),
        under.map_or("-".into(), |a| format!("{a:.2}"))
    );

    // Athletes.
    o.push_str("## Section 5: the athletes (Table 4)\n\n");
    let k_rows: Vec<&Check> = data
        .checks
        .iter()
        .filter(|c| c.table == "Table 4" && c.quantity == "K*" && !c.item.contains(' '))
        .collect();
    let n_a = k_rows.iter().filter(|c| !c.flagged).count();
    let n_b = k_rows
        .iter()
        .filter(|c| c.recomputed.len() > 1 && close(c.recomputed[1].1, c.published))
        .count();
    let _ = writeln!(
        o,
        "The published K* is reproduced within 1 % by (a), Table 3's inputs, for {n_a} of {} \
         athletes, and by (b), Table 2's, for {n_b}: the paper computed from Table 3. Flagged \
         K*: {}.\n",
        k_rows.len(),
        data.flagged_k_star_ids().join(", ")
    );
    let ta_rows: Vec<&Check> = data
        .checks
        .iter()
        .filter(|c| c.table == "Table 4" && c.quantity == "t_a (s)" && !c.item.contains(' '))
        .collect();
    let by = |i: usize| -> Vec<&str> {
        ta_rows
            .iter()
            .filter(|c| c.recomputed.len() > i && c.agrees(c.recomputed[i].1))
            .map(|c| c.item.as_str())
            .collect()
    };
    let last = ta_rows
        .first()
        .map_or(0, |c| c.recomputed.len().saturating_sub(1));
    let _ = writeln!(
        o,
        "The published t_a = 2 v_y / g follows Table 2's v_y for {} ({} of {}) and Table 3's \
         V_Y (t_a = 2 V_Y sqrt(l0/g)) for {}: this report uses Table 2's v_x, v_y for t_a and \
         l_s in both (a) and (b), as section 5 describes.\n",
        by(0).join(", "),
        by(0).len(),
        ta_rows.len(),
        by(last).join(", ")
    );
    let rows = |table: &str, q: &str, means: bool| -> Vec<&Check> {
        data.checks
            .iter()
            .filter(|c| c.table == table && c.quantity == q && c.item.contains(' ') == means)
            .collect()
    };
    for q in QUANTITIES {
        let _ = writeln!(o, "### {q}\n");
        checks_table(&mut o, &rows("Table 4", q, false));
    }
    o.push_str("### Group means and standard deviations (Table 4's EX and SD rows)\n\n");
    o.push_str(
        "Each published EX / SD value is compared with the mean / sample SD of the published \
         rows above it (and the means with ours).\n\n",
    );
    let group_rows: Vec<&Check> = data
        .checks
        .iter()
        .filter(|c| c.table == "Table 4" && c.item.contains(' '))
        .collect();
    let mut labelled: Vec<Check> = group_rows
        .iter()
        .map(|c| Check {
            item: format!("{}: {}", c.item, c.quantity),
            ..(*c).clone()
        })
        .collect();
    labelled.sort_by(|a, b| a.item.cmp(&b.item));
    checks_table(&mut o, &labelled.iter().collect::<Vec<_>>());

    o.push_str("## Section 5: relative errors against the video (Table 5)\n\n");
    o.push_str(
        "Published errors against ours ((a), (b)) and against the errors recomputed from the \
         published model and video columns of Table 4 (their internal consistency).\n\n",
    );
    for q in ERR_QUANTITIES {
        let _ = writeln!(o, "### {q}\n");
        let mut r = rows("Table 5", q, false);
        r.extend(rows("Table 5", q, true));
        checks_table(&mut o, &r);
    }

    o.push_str("## All flagged numbers\n\n");
    for c in &flagged {
        let _ = writeln!(
            o,
            "- {} {} {}: published {}, recomputed {} ({}){}",
            c.table,
            c.item,
            c.quantity,
            num(c.published),
            num(c.recomputed[0].1),
            pct(c.rel_diff(0), false),
            if c.why.is_empty() {
                String::new()
            } else {
                format!(" - {}", c.why)
            }
        );
    }
    o
}

fn table4_csv(t: &AthleteTables) -> Result<Vec<u8>, String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "id",
        "group",
        "source",
        "vx_froude",
        "vy_froude",
        "alpha_rad_from_vertical",
        "k_star",
        "t_star",
        "t_c_s",
        "t_a_s",
        "t_s_s",
        "l_s_m",
    ])
    .map_err(|e| e.to_string())?;
    let f = |v: Option<f64>| v.map(|v| v.to_string()).unwrap_or_default();
    for r in &t.rows {
        let a = &r.athlete;
        let g = a.group.name();
        let al = Some(a.alpha_rad_from_vertical);
        if let Some(p) = a.published {
            let mut rec = vec![a.id.clone(), g.into(), "published".into()];
            rec.extend([a.vx_froude, a.vy_froude, al].map(f));
            rec.extend((0..6).map(|i| f(p.get(i))));
            w.write_record(rec).map_err(|e| e.to_string())?;
        }
        for (src, m) in [
            ("model_a_table3_inputs", r.from_table3),
            ("model_b_table2_inputs", Some(r.from_table2)),
        ] {
            if let Some(m) = m {
                let mut rec = vec![a.id.clone(), g.into(), src.into()];
                rec.extend([m.vx_froude, m.vy_froude, m.alpha].map(|v| f(Some(v))));
                rec.extend((0..6).map(|i| f(Some(m.get(i)))));
                w.write_record(rec).map_err(|e| e.to_string())?;
            }
        }
        if let Some(v) = a.video {
            let mut rec = vec![a.id.clone(), g.into(), "video".into()];
            rec.extend(["", "", "", "", ""].map(String::from));
            rec.extend([v.t_c_s, v.t_a_s, v.t_s_s, v.l_s_m].map(f));
            w.write_record(rec).map_err(|e| e.to_string())?;
        }
    }
    for g in &t.groups {
        let name = g.group.name();
        let mut put = |src: &str, vals: [Option<f64>; 6]| -> Result<(), String> {
            let mut rec = vec!["mean".to_string(), name.into(), src.into()];
            rec.extend(["", "", ""].map(String::from));
            rec.extend(vals.map(f));
            w.write_record(rec).map_err(|e| e.to_string())
        };
        if let Some(m) = g.published.as_ref().and_then(|p| p.published_mean) {
            put("published", std::array::from_fn(|i| m.get(i)))?;
        }
        if let Some(m) = g.mean_a {
            put("model_a_table3_inputs", m.map(Some))?;
        }
        put("model_b_table2_inputs", g.mean_b.map(Some))?;
        let v = g.mean_of_video;
        put("video", [None, None, v[0], v[1], v[2], v[3]])?;
    }
    w.into_inner().map_err(|e| e.to_string())
}

fn table5_csv(t: &AthleteTables) -> Result<Vec<u8>, String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "id", "group", "source", "err_t_c", "err_t_a", "err_t_s", "err_l_s",
    ])
    .map_err(|e| e.to_string())?;
    let f = |v: Option<f64>| v.map(|v| v.to_string()).unwrap_or_default();
    for r in &t.rows {
        let a = &r.athlete;
        for (src, e) in [
            ("published", a.published_errors),
            ("model_a_table3_inputs", r.errors_a),
            ("model_b_table2_inputs", r.errors_b),
            ("from_published_table4", r.errors_from_published),
        ] {
            if let Some(e) = e {
                let mut rec = vec![a.id.clone(), a.group.name().into(), src.into()];
                rec.extend((0..4).map(|i| f(e.get(i))));
                w.write_record(rec).map_err(|e| e.to_string())?;
            }
        }
    }
    for g in &t.groups {
        let published = g
            .published
            .as_ref()
            .and_then(|p| p.published_mean_errors)
            .map(|e| std::array::from_fn(|i| e.get(i)));
        for (src, e) in [
            ("published", published),
            ("model_a_table3_inputs", Some(g.mean_errors_a)),
            ("model_b_table2_inputs", Some(g.mean_errors_b)),
            ("from_published_table4", Some(g.mean_errors_from_published)),
        ] {
            if let Some(e) = e {
                let mut rec = vec!["mean".to_string(), g.group.name().into(), src.into()];
                rec.extend(e.map(f));
                w.write_record(rec).map_err(|e| e.to_string())?;
            }
        }
    }
    w.into_inner().map_err(|e| e.to_string())
}

fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), PaperError> {
    crate::export::write_atomic(path, bytes).map_err(PaperError::Export)
}

/// What [`generate`] produced.
#[derive(Debug, Clone)]
pub struct PaperOutputs {
    pub data: PaperData,
    pub report: String,
    /// Files written, in order.
    pub files: Vec<PathBuf>,
}

/// Computes everything and writes `figure2.csv` ... `figure6.csv`, `table4.csv`, `table5.csv`
/// and `REPORT.md` into `out_dir` (created if needed).
pub fn generate(out_dir: &Path, athletes_path: &Path) -> Result<PaperOutputs, PaperError> {
    let athletes = AthleteFile::load(athletes_path)?;
    let data = compute(&athletes)?;
    std::fs::create_dir_all(out_dir).map_err(|source| PaperError::Io {
        path: out_dir.to_path_buf(),
        source,
    })?;
    let report = report_markdown(&data, athletes_path);
    let csvs: Vec<(&str, Result<Vec<u8>, String>)> = vec![
        ("figure2.csv", data.figure2.csv()),
        ("figure3.csv", data.figure3.csv()),
        ("figure4.csv", data.figure4.csv()),
        ("figure5.csv", data.figure56.csv5()),
        ("figure6.csv", data.figure56.csv6()),
        ("table4.csv", table4_csv(&data.tables)),
        ("table5.csv", table5_csv(&data.tables)),
    ];
    let mut files = Vec::new();
    for (name, bytes) in csvs {
        let bytes = bytes.map_err(|message| PaperError::Csv {
            name: name.into(),
            message,
        })?;
        let path = out_dir.join(name);
        write_atomic(&path, &bytes)?;
        files.push(path);
    }
    let path = out_dir.join("REPORT.md");
    write_atomic(&path, report.as_bytes())?;
    files.push(path);
    Ok(PaperOutputs {
        data,
        report,
        files,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::OnceLock;

    fn athletes_path() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join(DEFAULT_ATHLETES_PATH)
    }

    /// Generated once into a temporary directory and shared by the tests.
    fn outputs() -> &'static (tempfile::TempDir, PaperOutputs) {
        static OUT: OnceLock<(tempfile::TempDir, PaperOutputs)> = OnceLock::new();
        OUT.get_or_init(|| {
            let dir = tempfile::tempdir().unwrap();
            let out = generate(dir.path(), &athletes_path()).unwrap();
            (dir, out)
        })
    }

    #[test]
    fn theorem_2_errors_are_of_order_eps_squared() {
        let f4 = &outputs().1.data.figure4;
        assert_eq!(f4.points.len(), FIG4_POINTS);
        assert!(
            (f4.slope_theta - 2.0).abs() < 0.2,
            "theta slope {}",
            f4.slope_theta
        );
        assert!((f4.slope_l - 2.0).abs() < 0.2, "L slope {}", f4.slope_l);
        // The errors sit at a fixed multiple of eps^2 (below 3 eps^2 everywhere).
        for p in &f4.points {
            assert!(p.err_theta < 3.0 * p.eps * p.eps && p.err_l < 3.0 * p.eps * p.eps);
        }
    }

    #[test]
    fn theorem_1_k_tilde_star_approaches_k_star_as_alpha_vanishes() {
        let f = &outputs().1.data.figure56;
        assert!(f.missing.is_empty());
        let p = f.at(0.02).unwrap();
        assert!((p.alpha - 0.02).abs() < 1e-12);
        assert!(
            p.rel_err_k_tilde_star() < 0.01,
            "{}",
            p.rel_err_k_tilde_star()
        );
        // K~ approaches K* only slowly: still more than 10 % off at alpha = 0.02.
        assert!(p.rel_err_k_tilde().unwrap() > 0.1);
        // K~* is the closer approximation for alpha up to 0.3.
        for p in f.points.iter().filter(|p| p.alpha <= 0.3 + 1e-12) {
            assert!(
                p.rel_err_k_tilde_star() < p.rel_err_k_tilde().unwrap(),
                "{p:?}"
            );
        }
        // The error of K~* shrinks as alpha decreases.
        assert!(f
            .points
            .windows(2)
            .all(|w| w[0].rel_err_k_tilde_star() < w[1].rel_err_k_tilde_star()));
    }

    #[test]
    fn figure_2_k_star_grows_as_alpha_falls_and_v_x_rises() {
        let f2 = &outputs().1.data.figure2;
        assert_eq!(f2.curves.len(), 20);
        assert!(f2.curves.iter().all(|c| c.points.len() == FIG2_POINTS));
        assert!(f2.monotone);
        // Panel (b): K* is close to linear in V_X on [1.6, 4].
        assert!(f2.linear_fits_vy02.iter().all(|(_, _, r2)| *r2 > 0.995));
        let fig = f2.figure();
        assert_eq!(fig.panels.len(), 4);
        assert_eq!(fig.panels[0].series.len(), FIG2_VX_VALUES.len());
    }

    #[test]
    fn figure_3_approximations_follow_the_numerical_stance() {
        let f3 = &outputs().1.data.figure3;
        assert!((f3.t_c_tilde - f3.t_star).abs() / f3.t_star < 0.02);
        assert!(f3.max_err_theta < 5e-3 && f3.max_err_l < 1e-2);
        let fig = f3.figure();
        assert_eq!(fig.panels[0].markers.len(), 2);
    }

    #[test]
    fn published_k_star_is_reproduced_except_three_rows() {
        let data = &outputs().1.data;
        let (k, t) = data.example;
        assert!((k - EXAMPLE_K_STAR).abs() / EXAMPLE_K_STAR < 0.015);
        assert!((t - EXAMPLE_T_STAR).abs() / EXAMPLE_T_STAR < 0.015);
        let close: Vec<&str> = data
            .tables
            .rows
            .iter()
            .filter(|r| {
                let p = r.athlete.published.unwrap().k_star.unwrap();
                (r.from_table3.unwrap().k_star - p).abs() / p < 0.015
            })
            .map(|r| r.athlete.id.as_str())
            .collect();
        assert_eq!(close, ["1EO", "3KA", "4PM", "5AM", "6OW"]);
        assert_eq!(data.flagged_k_star_ids(), ["2AJ", "7KK", "8RM"]);
        // 2AJ and 7KK: both published K* and T* follow from another alpha.
        let r = |id: &str| {
            data.tables
                .rows
                .iter()
                .find(|r| r.athlete.id == id)
                .unwrap()
        };
        let a2 = r("2AJ").alpha_for_published_k.unwrap();
        assert!((a2 - 0.35).abs() < 0.005, "{a2}");
        assert!((r("2AJ").alpha_for_published_t.unwrap() - a2).abs() < 0.005);
        let a7 = r("7KK").alpha_for_published_k.unwrap();
        assert!((a7 - 0.29).abs() < 0.005, "{a7}");
        // 8RM: an alpha that rounds to Table 3's 0.28 reproduces it.
        assert_eq!(
            (r("8RM").alpha_for_published_k.unwrap() * 100.0).round(),
            28.0
        );
    }

    #[test]
    fn report_flags_and_explains() {
        let out = &outputs().1;
        let rep = &out.report;
        for id in ["2AJ", "7KK", "8RM"] {
            let line = rep
                .lines()
                .find(|l| l.starts_with(&format!("| {id} | ")))
                .unwrap();
            assert!(line.contains("**FLAGGED**"), "{line}");
        }
        assert!(rep.contains("| 1EO | 81.579 |"));
        assert!(rep.contains("both were computed with alpha ~ 0.35, not Table 3's 0.37"));
        assert!(rep.contains("alpha is rounded"));
        assert!(rep.contains("the published rows give 0.1140"));
        assert!(rep.contains("fitted log-log slopes"));
        assert!(rep.contains("K~*/K* = 0.99"));
        // Every flagged check is listed at the end.
        let n = out.data.checks.iter().filter(|c| c.flagged).count();
        assert!(n > 0);
        assert!(rep.contains(&format!(
            "**{n} of {} published numbers are flagged.**",
            out.data.checks.len()
        )));
    }

    #[test]
    fn every_file_is_written_with_its_header() {
        let (dir, out) = outputs();
        let expect = [
            ("figure2.csv", "vy_froude,sweep,vx_froude,alpha_rad_from_vertical,k_star,t_star"),
            ("figure3.csv", "t_dimensionless,theta_numerical_rad_from_vertical,theta_tilde_18_rad_from_vertical,l_numerical,l_tilde_20_at_k_star,l_tilde_20_at_k_tilde"),
            ("figure4.csv", "k,eps,t_max_dimensionless,max_err_theta_rad,max_err_l,eps_squared"),
            ("figure5.csv", "alpha_rad_from_vertical,k_star,k_tilde_22,k_tilde_star_24"),
            ("figure6.csv", "alpha_rad_from_vertical,rel_err_k_tilde_22,rel_err_k_tilde_star_24"),
            ("table4.csv", "id,group,source,vx_froude,vy_froude,alpha_rad_from_vertical,k_star,t_star,t_c_s,t_a_s,t_s_s,l_s_m"),
            ("table5.csv", "id,group,source,err_t_c,err_t_a,err_t_s,err_l_s"),
        ];
        assert_eq!(out.files.len(), expect.len() + 1);
        for (name, header) in expect {
            let text = std::fs::read_to_string(dir.path().join(name)).unwrap();
            assert_eq!(text.lines().next(), Some(header), "{name}");
            assert!(text.lines().count() > 10, "{name}");
        }
        let t4 = std::fs::read_to_string(dir.path().join("table4.csv")).unwrap();
        assert!(t4.contains("1EO,sprint,published,2.79,0.25,0.3,81.579,0.214,"));
        assert!(t4.contains("2AJ,sprint,model_a_table3_inputs,"));
        assert!(t4.contains("mean,long_distance,published,"));
        let t5 = std::fs::read_to_string(dir.path().join("table5.csv")).unwrap();
        assert!(t5.contains("8RM,long_distance,published,0.25,0.0063,0.0861,0.0045"));
        let rep = std::fs::read_to_string(dir.path().join("REPORT.md")).unwrap();
        assert_eq!(rep, out.report);
        // No temporary files are left behind.
        let names: Vec<String> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert!(names.iter().all(|n| !n.starts_with('.')), "{names:?}");
    }

    #[test]
    fn athletes_file_errors_name_the_file_and_key() {
        let path = Path::new("my_athletes.toml");
        let base = "[[athlete]]\nid = \"X\"\ngroup = \"sprint\"\nl0_m = 1.0\nvx_m_s = 5.0\n\
                    vy_m_s = 0.8\nalpha_rad_from_vertical = 0.3\n";
        let e = AthleteFile::parse(&format!("{base}alpha_deg = 17\n"), path)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("my_athletes.toml") && e.contains("alpha_deg"),
            "{e}"
        );
        let e = AthleteFile::parse(&base.replace("0.3\n", "17.0\n"), path)
            .unwrap_err()
            .to_string();
        assert!(e.contains("alpha_rad_from_vertical"), "{e}");
        let e = AthleteFile::parse(&base.replace("l0_m = 1.0\n", ""), path)
            .unwrap_err()
            .to_string();
        assert!(e.contains("l0_m"), "{e}");
        let e = AthleteFile::parse(&base.replace("sprint", "marathon"), path)
            .unwrap_err()
            .to_string();
        assert!(e.contains("marathon"), "{e}");
    }

    #[test]
    fn a_user_file_without_published_columns_is_computed_not_compared() {
        let text = "[[athlete]]\nid = \"me\"\ngroup = \"long_distance\"\nl0_m = 0.95\n\
                    vx_m_s = 4.5\nvy_m_s = 0.8\nalpha_rad_from_vertical = 0.26\n\
                    video = { t_c_s = 0.12 }\n";
        let file = AthleteFile::parse(text, Path::new("me.toml")).unwrap();
        let t = athlete_tables(&NumericalStance::default(), &file).unwrap();
        let r = &t.rows[0];
        assert!(r.from_table3.is_none());
        assert!(r.from_table2.k_star > 10.0);
        let e = r.errors_b.unwrap();
        assert!(e.t_c.is_some() && e.t_a.is_none());
        let ex = bvp::solve(
            &Touchdown::new(1.6, 0.245, 0.5),
            &NumericalStance::default(),
        )
        .unwrap();
        let c = checks(&ex, &t);
        assert_eq!(c.len(), 2, "only section 4's example is compared");
    }
}
