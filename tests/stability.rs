//! Stability of the apex map: the athletes' gaits as fixed points, and the steps-survived
//! criterion against the fixed-point criterion on a coarse Seyfarth et al. (2002) grid.

use hopsim::apex::measure::{FixedPointsMeasure, StepsMeasure};
use hopsim::apex::{linspace, mask_iou, sweep, ApexMap, Grid};
use hopsim::apex::{FixedPointOptions, SweepOptions};
use hopsim::bvp;
use hopsim::model::{alpha_from_horizontal_deg, Leg, Touchdown};
use hopsim::stance::NumericalStance;

/// Table 3 of the paper: athlete, V_X, V_Y, alpha (from vertical, rad).
const ATHLETES: [(&str, f64, f64, f64); 8] = [
    ("1EO", 2.79, 0.25, 0.30),
    ("2AJ", 3.39, 0.23, 0.37),
    ("3KA", 3.08, 0.21, 0.33),
    ("4PM", 2.93, 0.22, 0.32),
    ("5AM", 1.41, 0.25, 0.26),
    ("6OW", 1.35, 0.27, 0.24),
    ("7KK", 1.73, 0.24, 0.27),
    ("8RM", 1.74, 0.24, 0.28),
];

#[test]
fn each_athlete_gait_at_its_k_star_is_a_fixed_point() {
    // Measured (K*, y*, slope of P_e at y*; every gait is a stable fixed point, and the search
    // also finds an unstable one higher up, slope > 1):
    //   1EO K* = 81.93  y* = 0.98659  slope -0.0689   (other: 2.979, slope 1.82)
    //   2AJ K* = 57.35  y* = 0.95878  slope -0.5478   (other: 4.528, slope 2.79)
    //   3KA K* = 66.29  y* = 0.96809  slope -0.4479   (other: 3.793, slope 2.30)
    //   4PM K* = 69.62  y* = 0.97344  slope -0.3176   (other: 3.397, slope 2.10)
    //   5AM K* = 54.36  y* = 0.99764  slope +0.7798   (other: 1.108, slope 1.16)
    //   6OW K* = 61.74  y* = 1.00779  slope +0.8848   (other: 1.067, slope 1.09)
    //   7KK K* = 62.49  y* = 0.99257  slope +0.4880   (other: 1.373, slope 1.33)
    //   8RM K* = 58.03  y* = 0.98986  slope +0.4570   (other: 1.384, slope 1.35)
    // slope_error 3e-6 to 9e-6; about 81 evaluations of P_e per search.
    let stance = NumericalStance::default();
    for (name, vx, vy, alpha) in ATHLETES {
        let td = Touchdown::new(vx, vy, alpha);
        let sol = bvp::solve(&td, &stance).unwrap();
        let y = alpha.cos() + 0.5 * vy * vy;
        let e = y + 0.5 * vx * vx;
        let leg = Leg {
            k: sol.k_star,
            alpha,
        };
        let map = ApexMap::new(stance, leg, e);
        let p = map.next_height(y).unwrap();
        assert!((p - y).abs() < 1e-9, "{name}: P_e(y*) - y* = {:e}", p - y);
        let r = map.fixed_points(&FixedPointOptions::default());
        let fp = r
            .fixed_points
            .iter()
            .find(|f| (f.apex_height - y).abs() < 1e-9)
            .unwrap_or_else(|| panic!("{name}: y* = {y} not found in {:?}", r.fixed_points));
        eprintln!(
            "{name}: K* = {:.4}, y* = {y:.6}, slope {:.5} +- {:.1e} ({}), {} evaluations, all: {:?}",
            sol.k_star,
            fp.slope,
            fp.slope_error,
            fp.loss_of_stability().unwrap_or("stable"),
            r.evaluations,
            r.fixed_points
                .iter()
                .map(|f| (f.apex_height, f.slope))
                .collect::<Vec<_>>()
        );
        assert!(fp.slope.is_finite() && fp.slope_error < 1e-4);
    }
}

#[test]
fn steps_and_fixed_point_criteria_agree_on_a_coarse_seyfarth_grid() {
    let setting = hopsim::reference::seyfarth2002();
    let (body, start) = (setting.body, setting.start);
    let ks: Vec<f64> = linspace(10.0, 40.0, 8)
        .into_iter()
        .map(|k| body.dimensionless_stiffness(1000.0 * k))
        .collect();
    let alphas: Vec<f64> = linspace(60.0, 75.0, 8)
        .into_iter()
        .map(alpha_from_horizontal_deg)
        .collect();
    let grid = Grid::new(ks.clone(), alphas.clone());
    let measure = (
        StepsMeasure { max_steps: 24 },
        FixedPointsMeasure::default(),
    );
    let r = sweep(
        NumericalStance::default(),
        &grid,
        &SweepOptions::new(start),
        &measure,
        &(),
    );
    let a: Vec<bool> = r.cells.iter().map(|c| c.output.0.survived).collect();
    let b: Vec<bool> = r
        .cells
        .iter()
        .map(|c| c.output.1.stable_apex_height.is_some())
        .collect();
    let nk = ks.len();
    let mut differ = 0;
    let mut differ_inside = 0;
    for i in 0..alphas.len() {
        let row: String = (0..nk)
            .map(|j| match (a[i * nk + j], b[i * nk + j]) {
                (true, true) => '#',
                (true, false) => 's',
                (false, true) => 'f',
                (false, false) => '.',
            })
            .collect();
        eprintln!("alpha0 {:5.2} deg: {row}", 90.0 - alphas[i].to_degrees());
        for j in 0..nk {
            let idx = i * nk + j;
            if a[idx] != b[idx] {
                differ += 1;
                // A cell is next to the boundary when a 4-neighbour has a different
                // fixed-point verdict.
                let nb = [(0, 1), (2, 1), (1, 0), (1, 2)]
                    .iter()
                    .filter_map(|(di, dj)| {
                        let (ii, jj) = ((i + di).checked_sub(1)?, (j + dj).checked_sub(1)?);
                        (ii < alphas.len() && jj < nk).then(|| b[ii * nk + jj])
                    })
                    .any(|v| v != b[idx]);
                if !nb {
                    differ_inside += 1;
                }
            }
        }
    }
    let iou = mask_iou(&a, &b);
    eprintln!("{differ} cells differ ({differ_inside} away from a boundary), IoU {iou:.3}");
    assert!(a.iter().any(|&x| x), "no cell survives 24 steps");
    assert!(b.iter().any(|&x| x), "no cell has a stable fixed point");
    // Measured: 1 of 64 cells differs (k = 40 kN/m, alpha0 = 72.9 deg: survives 24 steps, no
    // stable fixed point), next to the boundary; IoU 0.889. Cells that differ must sit next to
    // the fixed-point boundary, and at most 8 of 64 may differ.
    assert_eq!(differ_inside, 0);
    assert!(differ <= 8, "{differ} cells differ");
}

#[test]
fn seyfarth_fixed_points_at_default_settings_match_a_much_tighter_run_to_1e9() {
    // The map-speed configuration (native driver, rtol = atol = 1e-10) against ode_solvers'
    // driver at rtol = atol = 1e-13 with a 256-point scan.
    use hopsim::integrate::{Backend, Tolerances};
    let s = hopsim::reference::seyfarth2002();
    let fast = ApexMap::new(NumericalStance::default(), s.leg, s.energy());
    let tight = NumericalStance {
        tolerances: Tolerances {
            rtol: 1e-13,
            atol: 1e-13,
        },
        backend: Backend::OdeSolvers,
        ..NumericalStance::default()
    };
    let tight = ApexMap::new(tight, s.leg, s.energy());
    let fine = FixedPointOptions {
        scan_points: 256,
        ..FixedPointOptions::default()
    };
    let a = fast
        .fixed_points(&FixedPointOptions::default())
        .fixed_points;
    let b = tight.fixed_points(&fine).fixed_points;
    assert_eq!(a.len(), 2);
    assert_eq!(b.len(), 2);
    for (p, q) in a.iter().zip(&b) {
        let dy = (p.apex_height - q.apex_height).abs();
        eprintln!("y* = {:.12}: default vs tight {dy:.1e}", q.apex_height);
        assert!(dy < 1e-9, "{} vs {}", p.apex_height, q.apex_height);
        assert!((p.slope - q.slope).abs() < 1e-6);
        assert_eq!(p.stable, q.stable);
    }
}
