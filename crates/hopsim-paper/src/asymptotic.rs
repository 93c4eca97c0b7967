//! The asymptotic stance's figure (`figure_asymptotic`): the errors of its lift-off angle and
//! contact time against the numerical stance as `eps = 1/sqrt(K)` falls, at second and at first
//! order, with fitted log-log slopes (the analogue of figure 4 for the second-order model).

use super::figures::{floats, log_log_slope, logspace, panel, series, Figure, Scale};
use super::{FIG4_K_MAX, FIG4_K_MIN, FIG4_POINTS};
use hopsim_analysis::apex::sweep::par_map;
use hopsim_core::integrate::Tolerances;
use hopsim_core::model::Touchdown;
use hopsim_core::stance::asymptotic::{first_order_lift_off, second_order_lift_off};
use hopsim_core::stance::{NumericalStance, StanceModel};
use hopsim_core::table::Value;
use hopsim_io::export::{csv_bytes, ExportError};
use serde::Serialize;

/// The columns of `figure_asymptotic.csv`.
pub const FIGURE_ASYMPTOTIC_COLUMNS: [&str; 9] = [
    "k",
    "eps",
    "alpha_rad_from_vertical",
    "t_c_numerical",
    "theta_lo_numerical_rad_from_vertical",
    "err_t_c_second_order",
    "err_theta_lo_second_order_rad",
    "err_t_c_first_order",
    "err_theta_lo_first_order_rad",
];

/// Touchdown `V_X` of the figure.
pub const FIG_ASYMPTOTIC_VX: f64 = 1.2;
/// Touchdown `V_Y` of the figure.
pub const FIG_ASYMPTOTIC_VY: f64 = 0.4;
/// The angle of attack of the figure is this multiple of `eps` (alpha of order eps).
pub const FIG_ASYMPTOTIC_ALPHA_PER_EPS: f64 = 1.8;
/// Tolerances of the reference integration (far below the errors measured: at `K = 1e5` the
/// second-order errors are about 1e-7).
pub const FIG_ASYMPTOTIC_TOLERANCE: f64 = 1e-12;

/// One stiffness of the figure: the lift-off of each order minus the numerical one.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AsymptoticErrorPoint {
    /// Stiffness `K`.
    pub k: f64,
    /// `eps = 1/sqrt(K)`.
    pub eps: f64,
    /// Angle of attack from the vertical, `1.8 eps`.
    pub alpha: f64,
    /// Numerical contact time.
    pub t_c: f64,
    /// Numerical lift-off angle (rad, from the vertical).
    pub theta_lo: f64,
    /// Second-order contact time minus the numerical one.
    pub err_t_c: f64,
    /// Second-order lift-off angle minus the numerical one.
    pub err_theta: f64,
    /// First-order contact time `pi eps` minus the numerical one.
    pub err_t_c_first: f64,
    /// First-order lift-off angle `-alpha + pi eps Omega` minus the numerical one.
    pub err_theta_first: f64,
}

/// The figure's data and fitted log-log slopes of `|error|` against `eps`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FigureAsymptotic {
    /// The stiffnesses, increasing.
    pub points: Vec<AsymptoticErrorPoint>,
    /// Slope of the second-order contact time's error.
    pub slope_t_c: f64,
    /// Slope of the second-order lift-off angle's error.
    pub slope_theta: f64,
    /// Slope of the first-order contact time's error.
    pub slope_t_c_first: f64,
    /// Slope of the first-order lift-off angle's error (it changes sign inside the range,
    /// near `K = 700`, so the fit is poor there).
    pub slope_theta_first: f64,
}

/// Computes the figure: `FIG4_POINTS` stiffnesses from `1e2` to `1e5` (log-spaced),
/// `V_X = 1.2`, `V_Y = 0.4`, `alpha = 1.8 eps`, against `stance` at tolerances 1e-12.
pub fn figure_asymptotic_data(stance: &NumericalStance) -> FigureAsymptotic {
    let reference = NumericalStance {
        tolerances: Tolerances {
            rtol: FIG_ASYMPTOTIC_TOLERANCE,
            atol: FIG_ASYMPTOTIC_TOLERANCE,
        },
        ..*stance
    };
    let ks = logspace(FIG4_K_MIN, FIG4_K_MAX, FIG4_POINTS);
    let points: Vec<AsymptoticErrorPoint> = par_map(
        &ks,
        |&k| {
            let eps = 1.0 / k.sqrt();
            let alpha = FIG_ASYMPTOTIC_ALPHA_PER_EPS * eps;
            let td = Touchdown::new(FIG_ASYMPTOTIC_VX, FIG_ASYMPTOTIC_VY, alpha);
            let n = reference.rest_length_return(k, &td).ok()?;
            let (t2, th2) = second_order_lift_off(k, &td);
            let (t1, th1) = first_order_lift_off(k, &td);
            let theta_lo = n.state.leg_angle();
            Some(AsymptoticErrorPoint {
                k,
                eps,
                alpha,
                t_c: n.duration,
                theta_lo,
                err_t_c: t2 - n.duration,
                err_theta: th2 - theta_lo,
                err_t_c_first: t1 - n.duration,
                err_theta_first: th1 - theta_lo,
            })
        },
        &(),
    )
    .into_iter()
    .flatten()
    .collect();
    FigureAsymptotic::from_points(points)
}

impl FigureAsymptotic {
    /// The figure from its points (those of its CSV), with the fitted slopes.
    pub fn from_points(points: Vec<AsymptoticErrorPoint>) -> FigureAsymptotic {
        let slope = |f: &dyn Fn(&AsymptoticErrorPoint) -> f64| {
            let pts: Vec<(f64, f64)> = points.iter().map(|p| (p.eps, f(p).abs())).collect();
            log_log_slope(&pts)
        };
        FigureAsymptotic {
            slope_t_c: slope(&|p| p.err_t_c),
            slope_theta: slope(&|p| p.err_theta),
            slope_t_c_first: slope(&|p| p.err_t_c_first),
            slope_theta_first: slope(&|p| p.err_theta_first),
            points,
        }
    }

    /// One log-log panel: the four `|error|` curves against `eps`, slopes in the legend.
    pub fn figure(&self) -> Figure {
        let curve = |label: &str, slope: f64, f: &dyn Fn(&AsymptoticErrorPoint) -> f64| {
            series(
                &format!("{label} (fitted slope {slope:.2})"),
                self.points.iter().map(|p| (p.eps, f(p).abs())).collect(),
            )
        };
        Figure {
            id: "figure_asymptotic".into(),
            caption: format!(
                "Lift-off of the asymptotic stance against the numerical one (rtol \
                 {FIG_ASYMPTOTIC_TOLERANCE:e}); V_X = {FIG_ASYMPTOTIC_VX}, V_Y = \
                 {FIG_ASYMPTOTIC_VY}, alpha = {FIG_ASYMPTOTIC_ALPHA_PER_EPS} eps, K = \
                 {FIG4_K_MIN:e}..{FIG4_K_MAX:e}. The first-order angle error changes sign near \
                 K = 700."
            ),
            panels: vec![panel(
                "asymptotic stance: lift-off errors",
                "eps = 1/sqrt(K)",
                "|error| (time in sqrt(l0/g), angle in rad)",
                Scale::Log,
                Scale::Log,
                vec![
                    curve("theta_lo, second order", self.slope_theta, &|p| p.err_theta),
                    curve("T_c, second order", self.slope_t_c, &|p| p.err_t_c),
                    curve("theta_lo, first order", self.slope_theta_first, &|p| {
                        p.err_theta_first
                    }),
                    curve("T_c, first order", self.slope_t_c_first, &|p| {
                        p.err_t_c_first
                    }),
                ],
            )],
        }
    }

    pub(super) fn csv(&self) -> Result<Vec<u8>, ExportError> {
        let rows: Vec<Vec<Value>> = self
            .points
            .iter()
            .map(|p| {
                floats([
                    p.k,
                    p.eps,
                    p.alpha,
                    p.t_c,
                    p.theta_lo,
                    p.err_t_c,
                    p.err_theta,
                    p.err_t_c_first,
                    p.err_theta_first,
                ])
            })
            .collect();
        csv_bytes(&FIGURE_ASYMPTOTIC_COLUMNS, &rows)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::outputs;

    #[test]
    fn second_order_errors_fall_as_eps_cubed_and_first_order_as_eps_squared() {
        let f = &outputs().1.data.figure_asymptotic;
        assert_eq!(f.points.len(), FIG4_POINTS);
        println!(
            "slopes: theta_lo {:.3}, T_c {:.3}; first order: theta_lo {:.3}, T_c {:.3}",
            f.slope_theta, f.slope_t_c, f.slope_theta_first, f.slope_t_c_first
        );
        assert!((f.slope_theta - 3.0).abs() < 0.15, "{}", f.slope_theta);
        assert!((f.slope_t_c - 3.0).abs() < 0.15, "{}", f.slope_t_c);
        // Measured 2.92, 2.93 and 1.87 (the first order still sees its eps^3 terms at K = 1e2).
        assert!(
            (f.slope_t_c_first - 2.0).abs() < 0.2,
            "{}",
            f.slope_t_c_first
        );
        // Independently of the fit: from the softest to the stiffest leg (eps 31.6 times
        // smaller) the second-order errors shrink by about 31.6^3 = 3.2e4, the first-order
        // contact time's by about 31.6^2 = 1e3.
        let (a, b) = (f.points[0], f.points[FIG4_POINTS - 1]);
        let shrink = |x: f64, y: f64| (x / y).abs();
        assert!(shrink(a.err_t_c, b.err_t_c) > 1e4, "{a:?} {b:?}");
        assert!(shrink(a.err_theta, b.err_theta) > 1e4, "{a:?} {b:?}");
        let first = shrink(a.err_t_c_first, b.err_t_c_first);
        assert!(first > 3e2 && first < 3e3, "{first}");
        // The second-order lift-off is the better one at every stiffest point of the range.
        assert!(b.err_theta.abs() < 0.1 * b.err_theta_first.abs());
        assert!(b.err_t_c.abs() < 0.1 * b.err_t_c_first.abs());
        let fig = f.figure();
        assert_eq!(fig.panels[0].series.len(), 4);
        assert!(fig.panels[0].series[0].label.contains("fitted slope"));
    }

    /// `(eps, |T_c error|, |theta_lo error|)` of a closed-form stance model against the
    /// reference integration, in the figure's setting, at 10 stiffnesses from 1e2 to 1e5.
    fn lift_off_errors(model: &dyn Fn(f64, &Touchdown) -> (f64, f64)) -> Vec<(f64, f64, f64)> {
        let reference = NumericalStance {
            tolerances: Tolerances {
                rtol: FIG_ASYMPTOTIC_TOLERANCE,
                atol: FIG_ASYMPTOTIC_TOLERANCE,
            },
            ..NumericalStance::default()
        };
        logspace(FIG4_K_MIN, FIG4_K_MAX, 10)
            .into_iter()
            .map(|k| {
                let eps = 1.0 / k.sqrt();
                let td = Touchdown::new(
                    FIG_ASYMPTOTIC_VX,
                    FIG_ASYMPTOTIC_VY,
                    FIG_ASYMPTOTIC_ALPHA_PER_EPS * eps,
                );
                let n = reference.rest_length_return(k, &td).unwrap();
                let (t, th) = model(k, &td);
                (
                    eps,
                    (t - n.duration).abs(),
                    (th - n.state.leg_angle()).abs(),
                )
            })
            .collect()
    }

    #[test]
    fn lift_off_error_orders_of_the_closed_form_models() {
        use hopsim_core::stance::{ApproximateStance, AsymptoticStance, GeyerStance};
        let of = |m: &dyn StanceModel| {
            let e = lift_off_errors(&|k, td| {
                let lo = m.rest_length_return(k, td).unwrap();
                (lo.duration, lo.state.leg_angle())
            });
            let t: Vec<(f64, f64)> = e.iter().map(|p| (p.0, p.1)).collect();
            let th: Vec<(f64, f64)> = e.iter().map(|p| (p.0, p.2)).collect();
            (log_log_slope(&t), log_log_slope(&th), e[e.len() - 1])
        };
        let (lin_t, lin_th, lin) = of(&ApproximateStance);
        let (gey_t, gey_th, gey) = of(&GeyerStance);
        let (asy_t, asy_th, asy) = of(&AsymptoticStance);
        println!(
            "fitted orders (T_c, theta_lo): approximate {lin_t:.3} {lin_th:.3}, geyer \
             {gey_t:.3} {gey_th:.3}, asymptotic {asy_t:.3} {asy_th:.3}; at K = 1e5: {lin:?} \
             {gey:?} {asy:?}"
        );
        // Measured: approximate 1.88 and 1.75 (eps^2, as figure 4's (18) and (20)); Geyer
        // 3.74 and 2.84 (its contact time keeps the centrifugal stiffening, an eps^3 term);
        // asymptotic 2.93 and 2.91.
        assert!((lin_t - 2.0).abs() < 0.3 && (lin_th - 2.0).abs() < 0.3);
        assert!((asy_t - 3.0).abs() < 0.15 && (asy_th - 3.0).abs() < 0.15);
        assert!(gey_t > 3.4, "{gey_t}");
        assert!((gey_th - 3.0).abs() < 0.3, "{gey_th}");
        // At K = 1e5 Geyer's lift-off is the closest of the three, the linearised one the
        // farthest (angle errors 5.5e-8, 4.1e-7 and 6.5e-5 rad).
        assert!(gey.2 < asy.2 && asy.2 < lin.2);
        assert!(gey.1 < asy.1 && asy.1 < lin.1);
        // The asymptotic stance's lift-off is that of the figure's second order.
        let e = lift_off_errors(&second_order_lift_off);
        assert_eq!(e[9], asy);
    }
}
