//! Figures 3 and 4: the approximations (18) of the leg angle and (20) of the leg length
//! against the numerical stance, and their errors as the stiffness grows (Theorem 2).

use super::figures::{
    floats, linspace, log_log_slope, logspace, panel, series, Figure, Marker, Scale,
};
use super::{bvp_error, PaperError, FIG34_ALPHA, FIG_VX, FIG_VY};
use hopsim_analysis::apex::sweep::par_map;
use hopsim_core::bvp;
use hopsim_core::model::Touchdown;
use hopsim_core::stance::{NumericalStance, StanceModel};
use hopsim_core::table::Value;
use hopsim_io::export::{csv_bytes, ExportError};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The columns of `figure3.csv`.
pub const FIGURE3_COLUMNS: [&str; 6] = [
    "t_dimensionless",
    "theta_numerical_rad_from_vertical",
    "theta_tilde_18_rad_from_vertical",
    "l_numerical",
    "l_tilde_20_at_k_star",
    "l_tilde_20_at_k_tilde",
];

/// The columns of `figure4.csv`.
pub const FIGURE4_COLUMNS: [&str; 6] = [
    "k",
    "eps",
    "t_max_dimensionless",
    "max_err_theta_rad",
    "max_err_l",
    "eps_squared",
];

// ---------------------------------------------------------------------------------------------
// Figure 3: theta and L against (18) and (20) over the contact phase.

/// Figure 3's data: numerical and approximate angle and length over the stance at `K*`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Figure3 {
    /// The touchdown state.
    pub td: Touchdown,
    /// Its numerical `K*`.
    pub k_star: f64,
    /// Its numerical `T*` (lift-off).
    pub t_star: f64,
    /// `T~c` (19), the approximate contact time.
    pub t_c_tilde: f64,
    /// `K~` (22), the stiffness of the self-consistent approximation.
    pub k_tilde: f64,
    /// Rows `(T, theta, theta~ (18), L, L~ (20) at K = K*, L~ (20) at K = K~)`.
    pub rows: Vec<[f64; 6]>,
    /// Largest `|theta - theta~|` over `[0, T*]`.
    pub max_err_theta: f64,
    /// Largest `|L - L~|` over `[0, T*]`.
    pub max_err_l: f64,
}

/// Computes figure 3 at `alpha = 0.1`, `V_X = 1`, `V_Y = 0.1`; the approximation (20) uses
/// `K = K*`. The numerical curve ends at lift-off `T*`, the approximate ones at `max(T*, T~c)`.
pub fn figure3_data(stance: &NumericalStance) -> Result<Figure3, PaperError> {
    let td = Touchdown::new(FIG_VX, FIG_VY, FIG34_ALPHA);
    let sol = bvp::solve(&td, stance).map_err(bvp_error("figure 3"))?;
    let tc = bvp::t_c_tilde(&td).unwrap_or(sol.t_star);
    let k_tilde = bvp::k_tilde(&td).unwrap_or(f64::NAN);
    let t_end = sol.t_star.max(tc);
    let times = linspace(0.0, t_end, 201);
    let inside: Vec<f64> = times.iter().map(|&t| t.min(sol.t_star)).collect::<Vec<_>>();
    let states = stance.sample(sol.k_star, &td, &inside);
    let mut rows = Vec::new();
    for (i, &t) in times.iter().enumerate() {
        let (th, l) = if t <= sol.t_star {
            (states[i].leg_angle(), states[i].leg_length())
        } else {
            (f64::NAN, f64::NAN)
        };
        let tht = bvp::theta_tilde(&td, t);
        let lt = bvp::l_tilde(&td, sol.k_star, t);
        rows.push([t, th, tht, l, lt, bvp::l_tilde(&td, k_tilde, t)]);
    }
    let setting = Figure3Setting {
        td,
        k_star: sol.k_star,
        t_star: sol.t_star,
        t_c_tilde: tc,
        k_tilde: k_tilde.is_finite().then_some(k_tilde),
    };
    Ok(Figure3::from_rows(&setting, rows))
}

/// What figure 3 marks beside the curves of its CSV, written as `figure3.json`: the touchdown
/// state, its numerical `K*` and `T*`, and the approximations' `T~c` (19) and `K~` (22).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Figure3Setting {
    /// The touchdown state.
    pub td: Touchdown,
    /// Its numerical `K*`.
    pub k_star: f64,
    /// Its numerical `T*` (lift-off).
    pub t_star: f64,
    /// `T~c` (19).
    pub t_c_tilde: f64,
    /// `K~` (22); `None` where (19) is undefined.
    pub k_tilde: Option<f64>,
}

impl Figure3 {
    /// Figure 3 from its setting and the rows of its CSV (as [`Figure3::csv`] wrote them); the
    /// largest errors are those of the rows where the numerical stance is defined.
    pub fn from_rows(setting: &Figure3Setting, rows: Vec<[f64; 6]>) -> Figure3 {
        let (mut et, mut el) = (0.0f64, 0.0f64);
        for r in rows.iter().filter(|r| r[1].is_finite()) {
            et = et.max((r[1] - r[2]).abs());
            el = el.max((r[3] - r[4]).abs());
        }
        Figure3 {
            td: setting.td,
            k_star: setting.k_star,
            t_star: setting.t_star,
            t_c_tilde: setting.t_c_tilde,
            k_tilde: setting.k_tilde.unwrap_or(f64::NAN),
            rows,
            max_err_theta: et,
            max_err_l: el,
        }
    }

    /// What the figure marks beside its CSV's curves (`figure3.json`).
    pub fn setting(&self) -> Figure3Setting {
        Figure3Setting {
            td: self.td,
            k_star: self.k_star,
            t_star: self.t_star,
            t_c_tilde: self.t_c_tilde,
            k_tilde: self.k_tilde.is_finite().then_some(self.k_tilde),
        }
    }

    /// Two panels, leg angle and leg length, with `T*` and `T~c` marked.
    pub fn figure(&self) -> Figure {
        let mut angle = panel(
            "leg angle",
            "T",
            "theta (rad, from vertical)",
            Scale::Linear,
            Scale::Linear,
            vec![
                series("numerical", self.column(1)),
                series("theta~ (18)", self.column(2)),
            ],
        );
        angle.markers = self.markers();
        let mut length = panel(
            "leg length",
            "T",
            "L",
            Scale::Linear,
            Scale::Linear,
            vec![
                series("numerical", self.column(3)),
                series("L~ (20) at K = K*", self.column(4)),
                series("L~ (20) at K = K~ (22)", self.column(5)),
            ],
        );
        length.markers = self.markers();
        Figure {
            id: "figure3".into(),
            caption: format!(
                "theta and L from the numerical solution at K* = {:.3} against (18) and (20) \
                 (at K = K* and at K = K~ = {:.3}); alpha = 0.1, V_X = 1, V_Y = 0.1; \
                 T* = {:.4}, T~c = {:.4}.",
                self.k_star, self.k_tilde, self.t_star, self.t_c_tilde
            ),
            panels: vec![angle, length],
        }
    }

    /// `(T, column j)` of the rows where column `j` is defined.
    fn column(&self, j: usize) -> Vec<(f64, f64)> {
        self.rows
            .iter()
            .filter(|r| r[j].is_finite())
            .map(|r| (r[0], r[j]))
            .collect()
    }

    /// The numerical and approximate contact times.
    fn markers(&self) -> Vec<Marker> {
        vec![
            Marker {
                label: "T*".into(),
                x: self.t_star,
            },
            Marker {
                label: "T~c (19)".into(),
                x: self.t_c_tilde,
            },
        ]
    }

    pub(super) fn csv(&self) -> Result<Vec<u8>, ExportError> {
        let rows: Vec<Vec<Value>> = self.rows.iter().map(|r| floats(*r)).collect();
        csv_bytes(&FIGURE3_COLUMNS, &rows)
    }
}

// ---------------------------------------------------------------------------------------------
// Figure 4: errors of (18) and (20) on [0, eps pi], eps = 1/sqrt(K).

/// One stiffness of figure 4.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ErrorPoint {
    /// Stiffness `K`.
    pub k: f64,
    /// `eps = 1/sqrt(K)`.
    pub eps: f64,
    /// End of the compared interval: `min(eps pi, numerical lift-off)`.
    pub t_max: f64,
    /// Largest `|theta - theta~ (18)|` on `[0, t_max]`.
    pub err_theta: f64,
    /// Largest `|L - L~ (20)|` on `[0, t_max]`.
    pub err_l: f64,
}

/// Figure 4's data and fitted log-log slopes (against `eps`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Figure4 {
    /// The stiffnesses whose stance could be integrated, in increasing `K`.
    pub points: Vec<ErrorPoint>,
    /// Fitted slope of `log err_theta` against `log eps`.
    pub slope_theta: f64,
    /// Fitted slope of `log err_l` against `log eps`.
    pub slope_l: f64,
    /// Stiffnesses whose numerical stance lifted off before `eps pi`.
    pub restricted: usize,
}

/// Smallest stiffness of figure 4.
pub const FIG4_K_MIN: f64 = 1e2;
/// Largest stiffness of figure 4.
pub const FIG4_K_MAX: f64 = 1e5;
/// Stiffnesses of figure 4 (logarithmically spaced).
pub const FIG4_POINTS: usize = 25;
/// Samples per interval `[0, eps pi]`.
pub const FIG4_SAMPLES: usize = 400;

/// Computes figure 4 at `alpha = 0.1`, `V_X = 1`, `V_Y = 0.1`.
pub fn figure4_data(stance: &NumericalStance) -> Figure4 {
    let td = Touchdown::new(FIG_VX, FIG_VY, FIG34_ALPHA);
    let ks = logspace(FIG4_K_MIN, FIG4_K_MAX, FIG4_POINTS);
    let pts: Vec<Option<(ErrorPoint, bool)>> = par_map(&ks, |&k| error_point(stance, &td, k), &());
    Figure4::from_points(pts.into_iter().flatten().map(|p| p.0).collect())
}

/// The errors of (18) and (20) at stiffness `k` over `[0, eps pi]`, cut at an earlier
/// lift-off (then also `true`); `None` when the stance cannot be integrated.
fn error_point(stance: &NumericalStance, td: &Touchdown, k: f64) -> Option<(ErrorPoint, bool)> {
    let eps = 1.0 / k.sqrt();
    let lo = stance.to_rest_length(k, td, None).ok()?;
    let t_max = (eps * PI).min(lo.duration);
    let times = linspace(0.0, t_max, FIG4_SAMPLES + 1);
    let states = stance.sample(k, td, &times);
    if states.len() != times.len() {
        return None;
    }
    let (mut et, mut el) = (0.0f64, 0.0f64);
    for (s, &t) in states.iter().zip(&times) {
        et = et.max((s.leg_angle() - bvp::theta_tilde(td, t)).abs());
        el = el.max((s.leg_length() - bvp::l_tilde(td, k, t)).abs());
    }
    let point = ErrorPoint {
        k,
        eps,
        t_max,
        err_theta: et,
        err_l: el,
    };
    Some((point, lo.duration < eps * PI))
}

impl Figure4 {
    /// Figure 4 from its points (those of its CSV): the fitted slopes, and the stiffnesses
    /// whose stance lifted off before `eps pi` (`t_max < eps pi`).
    pub fn from_points(points: Vec<ErrorPoint>) -> Figure4 {
        let th: Vec<(f64, f64)> = points.iter().map(|p| (p.eps, p.err_theta)).collect();
        let l: Vec<(f64, f64)> = points.iter().map(|p| (p.eps, p.err_l)).collect();
        Figure4 {
            slope_theta: log_log_slope(&th),
            slope_l: log_log_slope(&l),
            restricted: points.iter().filter(|p| p.t_max < p.eps * PI).count(),
            points,
        }
    }

    /// One log-log panel: both errors and `eps^2` against `eps`.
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
                    series("|theta - theta~ (18)|", s(&|p| p.err_theta)),
                    series("|L - L~ (20)|", s(&|p| p.err_l)),
                    series("eps^2", s(&|p| p.eps * p.eps)),
                ],
            )],
        }
    }

    pub(super) fn csv(&self) -> Result<Vec<u8>, ExportError> {
        let rows: Vec<Vec<Value>> = self
            .points
            .iter()
            .map(|p| floats([p.k, p.eps, p.t_max, p.err_theta, p.err_l, p.eps * p.eps]))
            .collect();
        csv_bytes(&FIGURE4_COLUMNS, &rows)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::outputs;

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
    fn figure_3_approximations_follow_the_numerical_stance() {
        let f3 = &outputs().1.data.figure3;
        assert!((f3.t_c_tilde - f3.t_star).abs() / f3.t_star < 0.02);
        assert!(f3.max_err_theta < 5e-3 && f3.max_err_l < 1e-2);
        let fig = f3.figure();
        assert_eq!(fig.panels[0].markers.len(), 2);
    }
}
