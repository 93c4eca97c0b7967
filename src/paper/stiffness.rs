//! The `K*` sweeps of figure 2 (against alpha and `V_X`) and figures 5-6 (`K*` against its
//! approximations `K~` (22) and `K~*` (24), and their relative errors).

use super::figures::{floats, linear_fit, linspace, panel, Figure, Scale, Series};
use super::{FIG_VX, FIG_VY};
use crate::apex::sweep::par_map;
use crate::bvp;
use crate::export::{csv_bytes, fmt_f64, fmt_opt, ExportError};
use crate::model::Touchdown;
use crate::stance::NumericalStance;
use serde::Serialize;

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
    let solved = solve_all(stance, &all);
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

    pub(super) fn csv(&self) -> Result<Vec<u8>, ExportError> {
        let rows: Vec<Vec<String>> = self
            .curves
            .iter()
            .flat_map(|c| {
                c.points.iter().map(move |p| {
                    let mut row = vec![fmt_f64(c.vy), c.sweep.to_string()];
                    row.extend(floats([p.vx, p.alpha, p.k_star, p.t_star]));
                    row
                })
            })
            .collect();
        csv_bytes(
            &[
                "vy_froude",
                "sweep",
                "vx_froude",
                "alpha_rad_from_vertical",
                "k_star",
                "t_star",
            ],
            &rows,
        )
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
            }),
            None => missing.push(td.alpha),
        }
    }
    Figure56 { points, missing }
}

impl Figure56 {
    /// `(alpha, f(point))` for the points where `f` is defined.
    fn series(&self, f: &dyn Fn(&StiffnessPoint) -> Option<f64>) -> Vec<(f64, f64)> {
        self.points
            .iter()
            .filter_map(|p| f(p).map(|y| (p.alpha, y)))
            .collect()
    }

    pub fn figure5(&self) -> Figure {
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
                        points: self.series(&|p| Some(p.k_star)),
                    },
                    Series {
                        label: "K~ (22)".into(),
                        points: self.series(&|p| p.k_tilde),
                    },
                    Series {
                        label: "K~* (24)".into(),
                        points: self.series(&|p| Some(p.k_tilde_star)),
                    },
                ],
            )],
        }
    }

    pub fn figure6(&self) -> Figure {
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
                        points: self.series(&|p| p.rel_err_k_tilde()),
                    },
                    Series {
                        label: "|K~* (24) - K*| / K*".into(),
                        points: self.series(&|p| Some(p.rel_err_k_tilde_star())),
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

    pub(super) fn csv5(&self) -> Result<Vec<u8>, ExportError> {
        let rows: Vec<Vec<String>> = self
            .points
            .iter()
            .map(|p| {
                vec![
                    fmt_f64(p.alpha),
                    fmt_f64(p.k_star),
                    fmt_opt(p.k_tilde),
                    fmt_f64(p.k_tilde_star),
                ]
            })
            .collect();
        csv_bytes(
            &[
                "alpha_rad_from_vertical",
                "k_star",
                "k_tilde_22",
                "k_tilde_star_24",
            ],
            &rows,
        )
    }

    pub(super) fn csv6(&self) -> Result<Vec<u8>, ExportError> {
        let rows: Vec<Vec<String>> = self
            .points
            .iter()
            .map(|p| {
                vec![
                    fmt_f64(p.alpha),
                    fmt_opt(p.rel_err_k_tilde()),
                    fmt_f64(p.rel_err_k_tilde_star()),
                ]
            })
            .collect();
        csv_bytes(
            &[
                "alpha_rad_from_vertical",
                "rel_err_k_tilde_22",
                "rel_err_k_tilde_star_24",
            ],
            &rows,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper::tests::outputs;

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
}
