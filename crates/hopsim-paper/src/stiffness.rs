//! The `K*` sweeps of figure 2 (against alpha and `V_X`) and figures 5-6 (`K*` against its
//! approximations `K~` (22) and `K~*` (24), and their relative errors).

use super::figures::{floats, linear_fit, linspace, panel, series, Figure, Panel, Scale};
use super::{FIG_VX, FIG_VY};
use hopsim_analysis::apex::sweep::par_map;
use hopsim_core::bvp;
use hopsim_core::model::Touchdown;
use hopsim_core::stance::asymptotic::symmetric_stiffness;
use hopsim_core::stance::NumericalStance;
use hopsim_core::table::Value;
use hopsim_io::export::{csv_bytes, ExportError};
use serde::Serialize;

/// The columns of `figure2.csv`.
pub const FIGURE2_COLUMNS: [&str; 6] = [
    "vy_froude",
    "sweep",
    "vx_froude",
    "alpha_rad_from_vertical",
    "k_star",
    "t_star",
];

/// The columns of `figure5.csv`.
pub const FIGURE5_COLUMNS: [&str; 5] = [
    "alpha_rad_from_vertical",
    "k_star",
    "k_tilde_22",
    "k_tilde_star_24",
    "k_star_asymptotic",
];

/// The columns of `figure6.csv`.
pub const FIGURE6_COLUMNS: [&str; 4] = [
    "alpha_rad_from_vertical",
    "rel_err_k_tilde_22",
    "rel_err_k_tilde_star_24",
    "rel_err_k_star_asymptotic",
];

// ---------------------------------------------------------------------------------------------
// Figure 2: K* against alpha and V_X.

/// One `K*` sweep point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct KStarPoint {
    /// Touchdown `V_X`.
    pub vx: f64,
    /// Touchdown `V_Y`.
    pub vy: f64,
    /// Touchdown alpha, rad from the vertical.
    pub alpha: f64,
    /// Stiffness `K*` of the symmetric stance.
    pub k_star: f64,
    /// Its contact time `T*`.
    pub t_star: f64,
}

/// A curve of figure 2: `K*` along alpha (fixed `V_X`) or along `V_X` (fixed alpha).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KStarCurve {
    /// Touchdown `V_Y` of the whole curve.
    pub vy: f64,
    /// `"alpha"` (sweep over alpha at fixed `V_X`) or `"vx"` (over `V_X` at fixed alpha).
    pub sweep: &'static str,
    /// The fixed parameter's value.
    pub fixed: f64,
    /// The solved grid points, in sweep order.
    pub points: Vec<KStarPoint>,
    /// Grid points where the problem has no solution (left out of `points`).
    pub missing: usize,
}

/// Figure 2's data and checks.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Figure2 {
    /// Ten curves per `V_Y` (0.1, then 0.2): along alpha, then along `V_X`.
    pub curves: Vec<KStarCurve>,
    /// Every curve is monotone (K* falls with alpha, rises with V_X).
    pub monotone: bool,
    /// For `V_Y = 0.2`: slope and `R^2` of a straight-line fit of `K*` against `V_X` on
    /// `[1.6, 4]`, per alpha: `(alpha, slope, r2)`.
    pub linear_fits_vy02: Vec<(f64, f64, f64)>,
}

/// The `V_X` of figure 2's sweeps along alpha.
pub const FIG2_VX_VALUES: [f64; 5] = [0.8, 1.5, 2.2, 3.0, 3.8];
/// The alphas of figure 2's sweeps along `V_X`.
pub const FIG2_ALPHA_VALUES: [f64; 5] = [0.1, 0.2, 0.3, 0.5, 0.8];
/// Grid points per curve of figure 2.
pub const FIG2_POINTS: usize = 40;

/// `(K*, T*)` at each touchdown state (`None` where the problem has no solution), in parallel,
/// in order.
fn solve_all(stance: &NumericalStance, tds: &[Touchdown]) -> Vec<Option<(f64, f64)>> {
    par_map(
        tds,
        |td| bvp::solve(td, stance).ok().map(|s| (s.k_star, s.t_star)),
        &(),
    )
}

/// Computes figure 2: `K*` for alpha in `[0.1, 0.8]` at several `V_X`, and for `V_X` in
/// `[0.8, 3.8]` (`V_Y = 0.1`) or `[0.8, 4.0]` (`V_Y = 0.2`) at several alpha.
pub fn figure2_data(stance: &NumericalStance) -> Figure2 {
    let grids = figure2_grids();
    let all: Vec<Touchdown> = grids.iter().flat_map(|g| g.tds.iter().copied()).collect();
    let mut solved = solve_all(stance, &all).into_iter();
    let curves: Vec<KStarCurve> = grids.into_iter().map(|g| g.curve(&mut solved)).collect();
    Figure2::from_curves(curves)
}

/// One row of `figure2.csv`: `V_Y`, the sweep (`alpha` or `vx`) and the solved point.
pub type Figure2Row = (f64, String, KStarPoint);

impl Figure2 {
    /// Figure 2 with its checks, from its curves.
    fn from_curves(curves: Vec<KStarCurve>) -> Figure2 {
        let monotone = curves.iter().all(KStarCurve::is_monotone);
        let linear_fits_vy02 = curves
            .iter()
            .filter(|c| c.vy == 0.2 && c.sweep == "vx")
            .map(|c| {
                let (s, _, r2) = c.linear_fit_from_vx(1.6);
                (c.fixed, s, r2)
            })
            .collect();
        Figure2 {
            curves,
            monotone,
            linear_fits_vy02,
        }
    }

    /// Figure 2 from the rows of its CSV (as [`Figure2::csv`] wrote them): each point goes to
    /// the curve of figure 2's grid with its `V_Y`, sweep and fixed value (`V_X` along alpha,
    /// alpha along `V_X`). Errors name the first row (1-based, after the header) on no curve.
    pub fn from_rows(rows: Vec<Figure2Row>) -> Result<Figure2, String> {
        let mut curves: Vec<KStarCurve> = figure2_grids()
            .into_iter()
            .map(|g| KStarCurve {
                vy: g.vy,
                sweep: g.sweep,
                fixed: g.fixed,
                missing: g.tds.len(),
                points: Vec::new(),
            })
            .collect();
        for (i, (vy, sweep, p)) in rows.into_iter().enumerate() {
            let fixed = if sweep == "alpha" { p.vx } else { p.alpha };
            let curve = curves
                .iter_mut()
                .find(|c| c.vy == vy && c.sweep == sweep && c.fixed == fixed)
                .ok_or_else(|| {
                    format!(
                        "row {}: V_Y = {vy}, sweep '{}', {} = {fixed} is not a curve of figure 2",
                        i + 1,
                        hopsim_io::export::cut_text(&sweep),
                        if sweep == "alpha" { "V_X" } else { "alpha" }
                    )
                })?;
            curve.points.push(p);
            curve.missing = curve.missing.saturating_sub(1);
        }
        Ok(Figure2::from_curves(curves))
    }
}

/// One curve of figure 2 before it is solved: what it sweeps, and its touchdown states.
struct CurveGrid {
    vy: f64,
    sweep: &'static str,
    fixed: f64,
    tds: Vec<Touchdown>,
}

/// Figure 2's curves, in order: per `V_Y`, the sweeps along alpha, then along `V_X`.
fn figure2_grids() -> Vec<CurveGrid> {
    let mut grids = Vec::new();
    for vy in [0.1, 0.2] {
        for vx in FIG2_VX_VALUES {
            let tds = linspace(0.1, 0.8, FIG2_POINTS)
                .into_iter()
                .map(|a| Touchdown::new(vx, vy, a))
                .collect();
            grids.push(CurveGrid {
                vy,
                sweep: "alpha",
                fixed: vx,
                tds,
            });
        }
        let vx_max = if vy == 0.1 { 3.8 } else { 4.0 };
        for a in FIG2_ALPHA_VALUES {
            let tds = linspace(0.8, vx_max, FIG2_POINTS)
                .into_iter()
                .map(|vx| Touchdown::new(vx, vy, a))
                .collect();
            grids.push(CurveGrid {
                vy,
                sweep: "vx",
                fixed: a,
                tds,
            });
        }
    }
    grids
}

impl CurveGrid {
    /// The curve, its `(K*, T*)` taken in order from `solved` (`None`: no solution there).
    fn curve(self, solved: &mut impl Iterator<Item = Option<(f64, f64)>>) -> KStarCurve {
        let mut points = Vec::new();
        let mut missing = 0;
        for td in self.tds {
            match solved.next().flatten() {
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
        KStarCurve {
            vy: self.vy,
            sweep: self.sweep,
            fixed: self.fixed,
            points,
            missing,
        }
    }
}

impl KStarCurve {
    /// `K*` falls along an alpha sweep, rises along a `V_X` sweep.
    fn is_monotone(&self) -> bool {
        self.points.windows(2).all(|w| {
            if self.sweep == "alpha" {
                w[1].k_star < w[0].k_star
            } else {
                w[1].k_star > w[0].k_star
            }
        })
    }

    /// [`linear_fit`] of `K*` against `V_X` over the points from `vx_min` on.
    fn linear_fit_from_vx(&self, vx_min: f64) -> (f64, f64, f64) {
        let pts: Vec<(f64, f64)> = self
            .points
            .iter()
            .filter(|p| p.vx >= vx_min - 1e-12)
            .map(|p| (p.vx, p.k_star))
            .collect();
        linear_fit(&pts)
    }
}

impl Figure2 {
    /// The four panels: (a) `V_Y = 0.1`, (b) `V_Y = 0.2`; left against alpha, right against `V_X`.
    pub fn figure(&self) -> Figure {
        let mut panels = Vec::new();
        for (tag, vy) in [("a", 0.1), ("b", 0.2)] {
            for sweep in ["alpha", "vx"] {
                panels.push(self.panel(tag, vy, sweep));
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

    /// The panel of the curves at `vy` along `sweep`.
    fn panel(&self, tag: &str, vy: f64, sweep: &str) -> Panel {
        let along_alpha = sweep == "alpha";
        let curves = self
            .curves
            .iter()
            .filter(|c| c.vy == vy && c.sweep == sweep)
            .map(|c| {
                let label = if along_alpha {
                    format!("V_X = {}", c.fixed)
                } else {
                    format!("alpha = {} rad", c.fixed)
                };
                let points = c
                    .points
                    .iter()
                    .map(|p| (if along_alpha { p.alpha } else { p.vx }, p.k_star))
                    .collect();
                series(&label, points)
            })
            .collect();
        let x = if along_alpha {
            "alpha (rad, from vertical)"
        } else {
            "V_X"
        };
        panel(
            &format!("({tag}) V_Y = {vy}"),
            x,
            "K*",
            Scale::Linear,
            Scale::Log,
            curves,
        )
    }

    pub(super) fn csv(&self) -> Result<Vec<u8>, ExportError> {
        let rows: Vec<Vec<Value>> = self
            .curves
            .iter()
            .flat_map(|c| {
                c.points.iter().map(move |p| {
                    let mut row = vec![Value::from(c.vy), Value::from(c.sweep.to_string())];
                    row.extend(floats([p.vx, p.alpha, p.k_star, p.t_star]));
                    row
                })
            })
            .collect();
        csv_bytes(&FIGURE2_COLUMNS, &rows)
    }
}

// ---------------------------------------------------------------------------------------------
// Figures 5 and 6: K*, K~ (22), K~* (24) against alpha.

/// One alpha of figures 5-6.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StiffnessPoint {
    /// Touchdown alpha, rad from the vertical.
    pub alpha: f64,
    /// The numerical `K*`.
    pub k_star: f64,
    /// `K~` (22); `None` where (19) is undefined (`theta_d <= alpha`).
    pub k_tilde: Option<f64>,
    /// `K~*` (24).
    pub k_tilde_star: f64,
    /// The second-order asymptotic stance's own symmetric stiffness
    /// ([`symmetric_stiffness`]); `None` where it has none.
    pub k_star_asymptotic: Option<f64>,
}

impl StiffnessPoint {
    /// `|K~ - K*| / K*`, where `K~` is defined.
    pub fn rel_err_k_tilde(&self) -> Option<f64> {
        self.k_tilde.map(|k| (k - self.k_star).abs() / self.k_star)
    }

    /// `|K~* - K*| / K*`.
    pub fn rel_err_k_tilde_star(&self) -> f64 {
        (self.k_tilde_star - self.k_star).abs() / self.k_star
    }

    /// `|K*_asymptotic - K*| / K*`, where the asymptotic stance has a symmetric stiffness.
    pub fn rel_err_k_star_asymptotic(&self) -> Option<f64> {
        self.k_star_asymptotic
            .map(|k| (k - self.k_star).abs() / self.k_star)
    }
}

/// The relative errors figure 6 draws at one alpha.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StiffnessErrors {
    /// Touchdown alpha, rad from the vertical.
    pub alpha: f64,
    /// `|K~ - K*| / K*`, where `K~` is defined.
    pub k_tilde: Option<f64>,
    /// `|K~* - K*| / K*`.
    pub k_tilde_star: f64,
    /// `|K*_asymptotic - K*| / K*`, where the asymptotic stance has a symmetric stiffness.
    pub k_star_asymptotic: Option<f64>,
}

/// Figures 5-6's data.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Figure56 {
    /// The alphas where `K*` exists, in order.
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
    let solved = solve_all(stance, &tds);
    let mut points = Vec::new();
    let mut missing = Vec::new();
    for (td, s) in tds.iter().zip(solved) {
        match s {
            Some((k_star, _)) => points.push(StiffnessPoint {
                alpha: td.alpha,
                k_star,
                k_tilde: bvp::k_tilde(td),
                k_tilde_star: bvp::k_tilde_star(td),
                k_star_asymptotic: symmetric_stiffness(td),
            }),
            None => missing.push(td.alpha),
        }
    }
    Figure56 { points, missing }
}

impl Figure56 {
    /// `(alpha, f(point))` for the points where `f` is defined.
    fn points_of(&self, f: &dyn Fn(&StiffnessPoint) -> Option<f64>) -> Vec<(f64, f64)> {
        self.points
            .iter()
            .filter_map(|p| f(p).map(|y| (p.alpha, y)))
            .collect()
    }

    /// Figure 5: `K*`, `K~`, `K~*` and the asymptotic stance's symmetric stiffness against
    /// alpha.
    pub fn figure5(&self) -> Figure {
        Figure {
            id: "figure5".into(),
            caption: "K* against its approximations K~ (22) and K~* (24), and the symmetric \
                      stiffness of the second-order asymptotic stance; V_X = 1, V_Y = 0.1."
                .into(),
            panels: vec![panel(
                "stiffness",
                "alpha (rad, from vertical)",
                "K",
                Scale::Linear,
                Scale::Log,
                vec![
                    series("K* (numerical)", self.points_of(&|p| Some(p.k_star))),
                    series("K~ (22)", self.points_of(&|p| p.k_tilde)),
                    series("K~* (24)", self.points_of(&|p| Some(p.k_tilde_star))),
                    series(
                        "K* of the asymptotic stance",
                        self.points_of(&|p| p.k_star_asymptotic),
                    ),
                ],
            )],
        }
    }

    /// Figure 6: the relative errors of `K~`, `K~*` and the asymptotic stance's symmetric
    /// stiffness against alpha.
    pub fn figure6(&self) -> Figure {
        Figure56::figure6_of(&self.errors())
    }

    /// The relative errors at each point (what figure 6 and `figure6.csv` show).
    pub fn errors(&self) -> Vec<StiffnessErrors> {
        self.points
            .iter()
            .map(|p| StiffnessErrors {
                alpha: p.alpha,
                k_tilde: p.rel_err_k_tilde(),
                k_tilde_star: p.rel_err_k_tilde_star(),
                k_star_asymptotic: p.rel_err_k_star_asymptotic(),
            })
            .collect()
    }

    /// Figure 6 from the relative errors (those of its CSV).
    pub fn figure6_of(errors: &[StiffnessErrors]) -> Figure {
        let points_of = |f: &dyn Fn(&StiffnessErrors) -> Option<f64>| -> Vec<(f64, f64)> {
            errors
                .iter()
                .filter_map(|e| f(e).map(|y| (e.alpha, y)))
                .collect()
        };
        Figure {
            id: "figure6".into(),
            caption: "Relative errors |K~ - K*|/K*, |K~* - K*|/K* and that of the asymptotic \
                      stance's symmetric stiffness; V_X = 1, V_Y = 0.1."
                .into(),
            panels: vec![panel(
                "relative error",
                "alpha (rad, from vertical)",
                "relative error",
                Scale::Linear,
                Scale::Log,
                vec![
                    series("|K~ (22) - K*| / K*", points_of(&|e| e.k_tilde)),
                    series("|K~* (24) - K*| / K*", points_of(&|e| Some(e.k_tilde_star))),
                    series(
                        "asymptotic stance: |K*_a - K*| / K*",
                        points_of(&|e| e.k_star_asymptotic),
                    ),
                ],
            )],
        }
    }

    /// Figures 5-6 from their points (those of `figure5.csv`); the grid's other alphas are
    /// the missing ones.
    pub fn from_points(points: Vec<StiffnessPoint>) -> Figure56 {
        let missing = figure56_alphas()
            .into_iter()
            .filter(|a| points.iter().all(|p| p.alpha != *a))
            .collect();
        Figure56 { points, missing }
    }

    /// The point at (the grid value closest to) `alpha`.
    pub fn at(&self, alpha: f64) -> Option<&StiffnessPoint> {
        self.points
            .iter()
            .min_by(|a, b| (a.alpha - alpha).abs().total_cmp(&(b.alpha - alpha).abs()))
    }

    pub(super) fn csv5(&self) -> Result<Vec<u8>, ExportError> {
        let rows: Vec<Vec<Value>> = self
            .points
            .iter()
            .map(|p| {
                vec![
                    Value::from(p.alpha),
                    Value::from(p.k_star),
                    Value::from(p.k_tilde),
                    Value::from(p.k_tilde_star),
                    Value::from(p.k_star_asymptotic),
                ]
            })
            .collect();
        csv_bytes(&FIGURE5_COLUMNS, &rows)
    }

    pub(super) fn csv6(&self) -> Result<Vec<u8>, ExportError> {
        let rows: Vec<Vec<Value>> = self
            .errors()
            .iter()
            .map(|e| {
                vec![
                    Value::from(e.alpha),
                    Value::from(e.k_tilde),
                    Value::from(e.k_tilde_star),
                    Value::from(e.k_star_asymptotic),
                ]
            })
            .collect();
        csv_bytes(&FIGURE6_COLUMNS, &rows)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::outputs;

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
    fn the_asymptotic_symmetric_stiffness_converges_at_least_as_fast_as_k_tilde_star() {
        let f = &outputs().1.data.figure56;
        let small: Vec<&StiffnessPoint> =
            f.points.iter().filter(|p| p.alpha <= 0.1 + 1e-12).collect();
        assert_eq!(small.len(), 5);
        for p in &small {
            // The closed form is the root of the model's own boundary-value problem.
            let td = Touchdown::new(FIG_VX, FIG_VY, p.alpha);
            let k_bvp = bvp::solve(&td, &hopsim_core::stance::AsymptoticStance)
                .unwrap()
                .k_star;
            let k = p.k_star_asymptotic.unwrap();
            assert!(
                (k_bvp - k).abs() < 1e-8 * k,
                "alpha {}: {k_bvp} vs {k}",
                p.alpha
            );
        }
        // Fitted orders in alpha of the two relative errors on alpha = 0.02..0.10.
        let order = |f: &dyn Fn(&StiffnessPoint) -> f64| {
            let pts: Vec<(f64, f64)> = small.iter().map(|p| (p.alpha, f(p))).collect();
            super::super::figures::log_log_slope(&pts)
        };
        let asym = order(&|p| p.rel_err_k_star_asymptotic().unwrap());
        let k24 = order(&|p| p.rel_err_k_tilde_star());
        println!("orders in alpha: asymptotic {asym:.3}, K~* (24) {k24:.3}");
        assert!(asym >= k24 - 0.05, "asymptotic {asym} vs K~* {k24}");
        // And halving alpha from 0.04 to 0.02 shrinks it at least as much.
        let (a, b) = (f.at(0.04).unwrap(), f.at(0.02).unwrap());
        let r_asym =
            a.rel_err_k_star_asymptotic().unwrap() / b.rel_err_k_star_asymptotic().unwrap();
        let r_24 = a.rel_err_k_tilde_star() / b.rel_err_k_tilde_star();
        println!("error ratios alpha 0.04 / 0.02: asymptotic {r_asym:.3}, K~* (24) {r_24:.3}");
        // Measured: orders 1.90 (asymptotic, second order: alpha^2 expected) and 1.25 (K~*);
        // ratios 3.81 and 2.27; relative errors 7.0e-4 and 3.8e-3 at alpha = 0.02.
        assert!(asym > 1.7, "{asym}");
        // Closer to K* than K~* at every alpha of the figure (0.02 to 0.80).
        assert_eq!(f.points.len(), 40);
        for p in &f.points {
            assert!(
                p.rel_err_k_star_asymptotic().unwrap() < p.rel_err_k_tilde_star(),
                "{p:?}"
            );
        }
        assert!(r_asym >= 0.97 * r_24, "{r_asym} vs {r_24}");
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
}
