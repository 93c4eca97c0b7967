//! Validity maps: how far an approximate stance model's apex map is from the numerical one, per
//! sweep cell. [`ValidityMeasure`] holds the approximate model; the map a sweep hands it is the
//! reference (sweep with the numerical stance), and it builds the approximate model's map on
//! the same leg and energy. Per cell it gives the largest relative difference of `P_e` over
//! the admissible range, the points where exactly one of the two maps fails, the difference of
//! the stable fixed points (height and slope) and whether the two agree on stability; plus the
//! paper's own validity conditions (33)-(34) at the start apex's touchdown.
//! [`ValiditySummary`] reduces a sweep of it to the numbers a report needs (the IoU of the
//! stable regions, the largest map error inside the numerical stable region, ...).

use super::fixed_point::FixedPointSearch;
use super::map::ApexMap;
use super::measure::{FixedPointsMeasure, Measure};
use super::sweep::{mask_iou, SweepResult};
use hopsim_core::model::{Apex, Body, Leg};
use hopsim_core::stance::StanceModel;
use hopsim_core::table::Value;
use serde::Serialize;
use std::f64::consts::PI;

/// Points of `P_e` compared per cell: as many as the sweep's fixed-point scan.
pub const DEFAULT_MAP_POINTS: usize = FixedPointsMeasure::DEFAULT_SCAN_POINTS;

/// The apex heights at which a map is compared on the admissible range `(lo, hi)`: `n` points
/// evenly spaced in `sqrt(y - lo)` (the touchdown's vertical speed), at cell midpoints, the
/// points of the fixed-point scan ([`hopsim_core::apex::fixed_point::search`]).
pub fn comparison_heights((lo, hi): (f64, f64), n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            let u = (i as f64 + 0.5) / n as f64;
            lo + (hi - lo) * u * u
        })
        .collect()
}

/// The largest relative difference of two maps `P~` (the model) and `P` (the reference) at the
/// heights `ys`, `|P~(y) - P(y)| / P(y)`, over the points where both are defined.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MapComparison {
    /// Points compared (where both maps are defined).
    pub compared: usize,
    /// Points where exactly one of the two maps fails.
    pub disagree: usize,
    /// Points evaluated.
    pub points: usize,
    /// The largest relative difference over the compared points (`None` when there is none).
    pub max_rel_err: Option<f64>,
}

impl MapComparison {
    /// Compares `model` against `reference` at `points` heights of the reference's admissible
    /// range ([`comparison_heights`]); points where both fail are skipped (the maps agree that
    /// there is no next apex), points where exactly one fails are counted in `disagree`.
    pub fn of<R: StanceModel, A: StanceModel>(
        reference: &ApexMap<R>,
        model: &ApexMap<A>,
        points: usize,
    ) -> MapComparison {
        let mut c = MapComparison {
            compared: 0,
            disagree: 0,
            points: 0,
            max_rel_err: None,
        };
        let Some(range) = reference.range() else {
            return c;
        };
        for y in comparison_heights(range, points) {
            c.points += 1;
            match (reference.next_height(y), model.next_height(y)) {
                (Ok(p), Ok(q)) => {
                    c.compared += 1;
                    let e = (q - p).abs() / p.abs();
                    c.max_rel_err = Some(c.max_rel_err.map_or(e, |m: f64| m.max(e)));
                }
                (Err(_), Err(_)) => {}
                _ => c.disagree += 1,
            }
        }
        c
    }

    /// `disagree / points` (0 when no point was evaluated).
    pub fn disagree_fraction(&self) -> f64 {
        if self.points == 0 {
            0.0
        } else {
            self.disagree as f64 / self.points as f64
        }
    }
}

/// A stable fixed point of `P_e`: its height (dimensionless) and slope.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StablePoint {
    /// Apex height `y*` (units of `l0`).
    pub apex_height: f64,
    /// `P_e'(y*)`, in (-1, 1).
    pub slope: f64,
}

impl StablePoint {
    /// The stable fixed point of a search closest to `y`.
    fn nearest(search: &FixedPointSearch, y: f64) -> Option<StablePoint> {
        search.stable_nearest(y).map(|p| StablePoint {
            apex_height: p.apex_height,
            slope: p.slope,
        })
    }
}

/// The paper's validity conditions at a touchdown with forward and downward Froude numbers
/// `V_X`, `V_Y`, stiffness `K` and angle `alpha` (from the vertical):
///
/// - (33): `V_X^2 / sqrt(K) << V_Y << sqrt(K)` (with `K >> 1`): both sides are lower bounds
///   on `K`, and the left one, `K >> V_X^4 / V_Y^2`, is the stronger whenever `V_Y <= V_X`;
/// - (34): `(2 V_X / pi) alpha << V_Y << pi V_X / (2 alpha)`: (33) with `K = K~*` (24) inserted,
///   a condition on the touchdown alone.
///
/// Each is reported as a ratio, the smaller of its two sides' quotients: above 1 where both
/// inequalities hold as plain inequalities, much larger than 1 where they hold as the paper
/// asks ("<<").
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PaperCondition {
    /// Forward Froude number at touchdown.
    pub vx: f64,
    /// Downward Froude number at touchdown.
    pub vy: f64,
    /// Dimensionless stiffness.
    pub k: f64,
    /// Angle of attack from the vertical, rad.
    pub alpha: f64,
}

impl PaperCondition {
    /// The condition at the touchdown that follows `start` with the leg `leg` (`None` when the
    /// start apex is not above the touchdown height).
    pub fn at(start: Apex, leg: Leg) -> Option<PaperCondition> {
        let drop = start.height - leg.alpha.cos();
        (drop > 0.0).then(|| PaperCondition {
            vx: start.speed,
            vy: (2.0 * drop).sqrt(),
            k: leg.k,
            alpha: leg.alpha,
        })
    }

    /// (33) as a ratio: `min(V_Y sqrt(K) / V_X^2, sqrt(K) / V_Y)`.
    pub fn ratio_33(&self) -> f64 {
        let s = self.k.sqrt();
        (self.vy * s / (self.vx * self.vx)).min(s / self.vy)
    }

    /// (34) as a ratio: `min(pi V_Y / (2 V_X alpha), pi V_X / (2 alpha V_Y))`.
    pub fn ratio_34(&self) -> f64 {
        let a = 2.0 * self.alpha;
        (PI * self.vy / (a * self.vx)).min(PI * self.vx / (a * self.vy))
    }

    /// The stiffness above which (33) holds as a plain inequality at this touchdown:
    /// `max(V_X^4 / V_Y^2, V_Y^2)`.
    pub fn k_boundary_33(vx: f64, vy: f64) -> f64 {
        (vx.powi(4) / (vy * vy)).max(vy * vy)
    }
}

/// The boundary of (33) on a (K, alpha) grid at the start apex `start`: for each angle of
/// `alphas` (from the vertical), the stiffness [`PaperCondition::k_boundary_33`] of the
/// touchdown that follows `start` (`None` where the start apex is not above the touchdown
/// height). (33) holds as a plain inequality at stiffer legs.
pub fn paper_33_boundary(start: Apex, alphas: &[f64]) -> Vec<Option<f64>> {
    alphas
        .iter()
        .map(|&alpha| {
            PaperCondition::at(start, Leg { k: 1.0, alpha })
                .map(|p| PaperCondition::k_boundary_33(p.vx, p.vy))
        })
        .collect()
}

/// The angles in `[lo, hi]` (from the vertical, rad) where (34) changes between holding and
/// failing as a plain inequality at the start apex `start` (its ratio crosses 1): a scan of
/// `scan` points refined by bisection to 1e-12 rad. (34) does not depend on the stiffness.
pub fn paper_34_crossings(start: Apex, (lo, hi): (f64, f64), scan: usize) -> Vec<f64> {
    let g =
        |alpha: f64| PaperCondition::at(start, Leg { k: 1.0, alpha }).map(|p| p.ratio_34() - 1.0);
    let n = scan.max(2);
    let xs: Vec<f64> = (0..n)
        .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
        .collect();
    let mut out = Vec::new();
    for w in xs.windows(2) {
        let (Some(ga), Some(gb)) = (g(w[0]), g(w[1])) else {
            continue;
        };
        if (ga > 0.0) == (gb > 0.0) {
            continue;
        }
        let (mut a, mut b, mut fa) = (w[0], w[1], ga);
        while b - a > 1e-12 {
            let m = 0.5 * (a + b);
            match g(m) {
                Some(fm) if (fm > 0.0) == (fa > 0.0) => (a, fa) = (m, fm),
                Some(_) => b = m,
                None => break,
            }
        }
        out.push(0.5 * (a + b));
    }
    out
}

/// What [`ValidityMeasure`] gives for one cell.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ValidityOutput {
    /// `P_e` of the model against the reference's.
    pub map: MapComparison,
    /// The reference's stable fixed point closest to the start apex height.
    pub numerical: Option<StablePoint>,
    /// The model's stable fixed point closest to the reference's (or to the start apex height
    /// when the reference has none).
    pub model: Option<StablePoint>,
    /// The paper's conditions at the start apex's touchdown.
    pub paper: Option<PaperCondition>,
}

impl ValidityOutput {
    /// The model's stable fixed-point height minus the reference's (dimensionless), where both
    /// exist.
    pub fn fixed_point_err(&self) -> Option<f64> {
        Some(self.model?.apex_height - self.numerical?.apex_height)
    }

    /// The model's stable fixed point's slope minus the reference's, where both exist.
    pub fn slope_err(&self) -> Option<f64> {
        Some(self.model?.slope - self.numerical?.slope)
    }

    /// Whether one of the two maps has a stable fixed point and the other has none.
    pub fn stability_disagrees(&self) -> bool {
        self.numerical.is_some() != self.model.is_some()
    }
}

/// The validity of an approximate stance model's apex map against the reference map of the
/// sweep (the numerical one), per cell.
///
/// ```
/// use hopsim_analysis::apex::validity::ValidityMeasure;
/// use hopsim_analysis::apex::{sweep, Grid, SweepOptions};
/// use hopsim_core::reference::seyfarth2002;
/// use hopsim_core::stance::{GeyerStance, NumericalStance};
///
/// let s = seyfarth2002();
/// let grid = Grid::new(vec![s.leg.k], vec![s.leg.alpha]);
/// let measure = ValidityMeasure::new(GeyerStance);
/// let r = sweep(NumericalStance::default(), &grid, &SweepOptions::new(s.start), &measure, &());
/// let out = &r.cells[0].output;
/// // Both maps have a stable fixed point near 0.94 m; Geyer's is 1.4 mm lower.
/// assert!(!out.stability_disagrees());
/// assert!(out.fixed_point_err().unwrap().abs() < 0.01);
/// assert!(out.map.max_rel_err.unwrap() < 0.1);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ValidityMeasure<A> {
    /// The approximate stance model.
    pub model: A,
    /// Points of `P_e` compared over the admissible range (default [`DEFAULT_MAP_POINTS`]).
    pub map_points: usize,
    /// The fixed-point search of both maps (default: that of a stability sweep).
    pub fixed_points: FixedPointsMeasure,
}

impl<A> ValidityMeasure<A> {
    /// The measure of `model` with the default settings.
    pub fn new(model: A) -> Self {
        ValidityMeasure {
            model,
            map_points: DEFAULT_MAP_POINTS,
            fixed_points: FixedPointsMeasure::default(),
        }
    }
}

impl<A: StanceModel + Copy> Measure for ValidityMeasure<A> {
    type Output = ValidityOutput;

    /// `map` is the reference; the model's map has the same leg and energy.
    fn compute<M: StanceModel + Copy>(&self, map: &ApexMap<M>, start: Apex) -> ValidityOutput {
        let model = ApexMap::new(self.model, map.leg(), map.energy());
        let opts = &self.fixed_points.options;
        let numerical = StablePoint::nearest(&map.fixed_points(opts), start.height);
        let near = numerical.map_or(start.height, |p| p.apex_height);
        ValidityOutput {
            map: MapComparison::of(map, &model, self.map_points),
            numerical,
            model: StablePoint::nearest(&model.fixed_points(opts), near),
            paper: PaperCondition::at(start, map.leg()),
        }
    }

    /// The model's stable region: its map has a stable fixed point.
    fn stable(&self, out: &ValidityOutput) -> Option<bool> {
        Some(out.model.is_some())
    }

    fn columns(&self) -> Vec<&'static str> {
        vec![
            "max_rel_err_map",
            "map_points_compared",
            "map_disagree_fraction",
            "numerical_stable_apex_height_m",
            "numerical_slope",
            "stable_apex_height_m",
            "slope",
            "fixed_point_err_m",
            "slope_err",
            "numerical_stable",
            "stability_disagrees",
            "paper_33_ratio",
            "paper_34_ratio",
        ]
    }

    fn values(&self, out: &ValidityOutput, body: &Body, row: &mut Vec<Value>) {
        let m = |y: Option<f64>| y.map(|y| y * body.leg_length_m);
        row.push(out.map.max_rel_err.into());
        row.push(out.map.compared.into());
        row.push(out.map.disagree_fraction().into());
        row.push(m(out.numerical.map(|p| p.apex_height)).into());
        row.push(out.numerical.map(|p| p.slope).into());
        row.push(m(out.model.map(|p| p.apex_height)).into());
        row.push(out.model.map(|p| p.slope).into());
        row.push(m(out.fixed_point_err()).into());
        row.push(out.slope_err().into());
        row.push(out.numerical.is_some().into());
        row.push(out.stability_disagrees().into());
        row.push(out.paper.map(|p| p.ratio_33()).into());
        row.push(out.paper.map(|p| p.ratio_34()).into());
    }
}

/// A sweep of [`ValidityMeasure`] reduced to its headline numbers (lengths dimensionless).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ValiditySummary {
    /// Cells of the grid.
    pub cells: usize,
    /// Cells where the reference map has a stable fixed point.
    pub numerical_stable_cells: usize,
    /// Cells where the model's map has one.
    pub stable_cells: usize,
    /// Cells where exactly one of the two has one.
    pub stability_disagree_cells: usize,
    /// Intersection over union of the two stable regions (1 when both are empty).
    pub iou_with_numerical: f64,
    /// The largest `max_rel_err_map` of the grid.
    pub max_rel_err_map: Option<f64>,
    /// The largest `max_rel_err_map` of the cells in the reference's stable region.
    pub max_rel_err_map_in_numerical_stable_region: Option<f64>,
    /// The largest `|fixed_point_err|` where both have a stable fixed point.
    pub max_abs_fixed_point_err: Option<f64>,
    /// The largest `|slope_err|` where both have a stable fixed point.
    pub max_abs_slope_err: Option<f64>,
    /// Cells where the paper's (33) holds as a plain inequality (ratio above 1).
    pub paper_33_cells: usize,
    /// The largest `max_rel_err_map` of those cells.
    pub max_rel_err_map_where_paper_33_holds: Option<f64>,
    /// Cells where the paper's (34) holds as a plain inequality.
    pub paper_34_cells: usize,
}

/// The larger of two optional values.
fn max_opt(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(x), Some(y)) => Some(x.max(y)),
        (x, None) => x,
        (None, y) => y,
    }
}

impl ValiditySummary {
    /// The summary of a validity sweep.
    pub fn of(r: &SweepResult<ValidityOutput>) -> ValiditySummary {
        let outs: Vec<&ValidityOutput> = r.cells.iter().map(|c| &c.output).collect();
        let numerical: Vec<bool> = outs.iter().map(|o| o.numerical.is_some()).collect();
        let model: Vec<bool> = outs.iter().map(|o| o.model.is_some()).collect();
        let count = |f: &dyn Fn(&ValidityOutput) -> bool| outs.iter().filter(|o| f(o)).count();
        let max_of = |f: &dyn Fn(&ValidityOutput) -> Option<f64>| {
            outs.iter().map(|o| f(o)).fold(None, max_opt)
        };
        let holds = |r: Option<f64>| r.is_some_and(|r| r > 1.0);
        ValiditySummary {
            cells: outs.len(),
            numerical_stable_cells: count(&|o| o.numerical.is_some()),
            stable_cells: count(&|o| o.model.is_some()),
            stability_disagree_cells: count(&|o| o.stability_disagrees()),
            iou_with_numerical: mask_iou(&numerical, &model),
            max_rel_err_map: max_of(&|o| o.map.max_rel_err),
            max_rel_err_map_in_numerical_stable_region: max_of(&|o| {
                o.map.max_rel_err.filter(|_| o.numerical.is_some())
            }),
            max_abs_fixed_point_err: max_of(&|o| o.fixed_point_err().map(f64::abs)),
            max_abs_slope_err: max_of(&|o| o.slope_err().map(f64::abs)),
            paper_33_cells: count(&|o| holds(o.paper.map(|p| p.ratio_33()))),
            max_rel_err_map_where_paper_33_holds: max_of(&|o| {
                o.map
                    .max_rel_err
                    .filter(|_| holds(o.paper.map(|p| p.ratio_33())))
            }),
            paper_34_cells: count(&|o| holds(o.paper.map(|p| p.ratio_34()))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::apex::sweep::{sweep, Grid, SweepOptions};
    use crate::apex::CriterionMeasure;
    use hopsim_core::model::alpha_from_horizontal_deg;
    use hopsim_core::reference::seyfarth2002;
    use hopsim_core::stance::{
        ApproximateStance, AsymptoticStance, Dynamics, GeyerStance, NumericalStance, Stance,
    };
    use hopsim_core::table::Value;

    /// k 10..40 kN/m by alpha0 60..76 deg at the Seyfarth start (80 kg, 1 m).
    fn coarse_grid() -> Grid {
        let body = Body::new(80.0, 1.0);
        Grid::new(
            (0..7)
                .map(|i| body.dimensionless_stiffness(1000.0 * (10.0 + 5.0 * i as f64)))
                .collect(),
            (0..9)
                .map(|i| alpha_from_horizontal_deg(60.0 + 2.0 * i as f64))
                .collect(),
        )
    }

    #[test]
    fn comparison_heights_are_the_fixed_point_scan_points() {
        let ys = comparison_heights((0.9, 1.9), 4);
        let expect = [
            0.9 + 1.0 / 64.0,
            0.9 + 9.0 / 64.0,
            0.9 + 25.0 / 64.0,
            0.9 + 49.0 / 64.0,
        ];
        for (y, e) in ys.iter().zip(expect) {
            assert!((y - e).abs() < 1e-15, "{ys:?}");
        }
        // Evenly spaced in sqrt(y - lo).
        let s: Vec<f64> = comparison_heights((0.5, 2.5), 32)
            .iter()
            .map(|y| (y - 0.5).sqrt())
            .collect();
        let d = s[1] - s[0];
        assert!(s.windows(2).all(|w| (w[1] - w[0] - d).abs() < 1e-12));
    }

    #[test]
    fn the_numerical_model_against_itself_is_exact() {
        let s = seyfarth2002();
        let m = ValidityMeasure::new(NumericalStance::default());
        let r = sweep(
            NumericalStance::default(),
            &coarse_grid(),
            &SweepOptions::new(s.start),
            &m,
            &(),
        );
        for c in &r.cells {
            let o = &c.output;
            assert_eq!(o.map.disagree, 0);
            assert!(o.map.max_rel_err.is_none_or(|e| e == 0.0), "{o:?}");
            assert!(!o.stability_disagrees());
            assert!(o.fixed_point_err().is_none_or(|e| e == 0.0));
        }
        let sum = ValiditySummary::of(&r);
        assert_eq!(sum.iou_with_numerical, 1.0);
        assert!(sum.numerical_stable_cells > 5, "{sum:?}");
        assert_eq!(sum.max_rel_err_map, Some(0.0));
    }

    #[test]
    fn map_errors_are_those_of_independent_evaluations() {
        // At the Seyfarth setting, recompute the largest relative difference of the Geyer map
        // from the numerical one point by point with the maps on their own.
        let s = seyfarth2002();
        let e = s.start.energy();
        let num = ApexMap::new(NumericalStance::default(), s.leg, e);
        let gey = ApexMap::new(GeyerStance, s.leg, e);
        let (lo, hi) = (s.leg.alpha.cos(), e);
        let mut worst: f64 = 0.0;
        let mut n = 0;
        for i in 0..32 {
            let u = (i as f64 + 0.5) / 32.0;
            let y = lo + (hi - lo) * u * u;
            if let (Ok(p), Ok(q)) = (num.next_height(y), gey.next_height(y)) {
                worst = worst.max((q / p - 1.0).abs());
                n += 1;
            }
        }
        let c = MapComparison::of(&num, &gey, 32);
        assert_eq!(c.points, 32);
        assert_eq!(c.compared, n);
        assert!(
            (c.max_rel_err.unwrap() - worst).abs() < 1e-14,
            "{c:?} {worst}"
        );
        // Measured: 3.4 % (at the high apexes, about 1.44 m), 0.13 % at the gait's 0.94 m.
        assert!(worst > 0.03 && worst < 0.04, "{worst}");
        let y = 0.9403;
        let near = (gey.next_height(y).unwrap() / num.next_height(y).unwrap() - 1.0).abs();
        assert!(near < 2e-3, "{near}");
    }

    #[test]
    fn stable_regions_match_the_stability_sweep() {
        // The validity measure's two stable regions are those `hopsim stability` finds with the
        // fixed-point criterion for each dynamics on its own.
        let s = seyfarth2002();
        let g = coarse_grid();
        let opts = SweepOptions::new(s.start);
        let crit = CriterionMeasure::new(crate::apex::Criterion::FixedPoints, 24);
        let num_mask = sweep(NumericalStance::default(), &g, &opts, &crit, &()).stable_mask(&crit);
        for d in [Dynamics::Approximate, Dynamics::Geyer, Dynamics::Asymptotic] {
            let model = Stance::new(d, NumericalStance::default());
            let m = ValidityMeasure::new(model);
            let r = sweep(NumericalStance::default(), &g, &opts, &m, &());
            let own = sweep(model, &g, &opts, &crit, &()).stable_mask(&crit);
            let numerical: Vec<bool> = r
                .cells
                .iter()
                .map(|c| c.output.numerical.is_some())
                .collect();
            assert_eq!(numerical, num_mask, "{d}");
            assert_eq!(r.stable_mask(&m), own, "{d}");
            let sum = ValiditySummary::of(&r);
            assert_eq!(sum.iou_with_numerical, mask_iou(&num_mask, &own), "{d}");
            let disagree = num_mask.iter().zip(&own).filter(|(a, b)| a != b).count();
            assert_eq!(sum.stability_disagree_cells, disagree, "{d}");
        }
    }

    #[test]
    fn geyer_is_closer_than_the_linearised_stance_at_the_seyfarth_setting() {
        let s = seyfarth2002();
        let grid = Grid::new(vec![s.leg.k], vec![s.leg.alpha]);
        let run = |m: Stance| {
            let v = ValidityMeasure::new(m);
            sweep(
                NumericalStance::default(),
                &grid,
                &SweepOptions::new(s.start),
                &v,
                &(),
            )
            .cells[0]
                .output
        };
        let geyer = run(Stance::Geyer(GeyerStance));
        let lin = run(Stance::Approximate(ApproximateStance));
        let asy = run(Stance::Asymptotic(AsymptoticStance));
        // Numerical stable fixed point 0.9403 m (tests/cli_maps.rs); Geyer's 0.9389 m.
        let y = geyer.numerical.unwrap().apex_height;
        assert!((y - 0.9403).abs() < 1e-4);
        assert!(
            (geyer.fixed_point_err().unwrap() + 0.0014).abs() < 2e-4,
            "{geyer:?}"
        );
        // The linearised stance has no stable fixed point here.
        assert!(lin.model.is_none() && lin.stability_disagrees());
        assert!(
            geyer.map.max_rel_err < lin.map.max_rel_err,
            "{geyer:?} {lin:?}"
        );
        // The asymptotic stance's stable band lies at steeper angles for this stiffness: none
        // here (its map is still closer than the linearised one's).
        assert!(asy.model.is_none() && asy.stability_disagrees(), "{asy:?}");
        assert!(asy.map.max_rel_err < lin.map.max_rel_err, "{asy:?} {lin:?}");
    }

    #[test]
    fn paper_conditions_follow_their_formulas() {
        // Seyfarth start: apex 1 m at 5 m/s, alpha0 = 68 deg: V_X = 1.596, V_Y = 2 sin(11 deg).
        let s = seyfarth2002();
        let p = PaperCondition::at(s.start, s.leg).unwrap();
        let vy = 2.0 * (11f64.to_radians()).sin();
        assert!((p.vy - vy).abs() < 1e-12);
        assert!((p.vx - 5.0 / 9.81f64.sqrt()).abs() < 1e-12);
        let r33 = vy * s.leg.k.sqrt() / (p.vx * p.vx);
        assert!((p.ratio_33() - r33).abs() < 1e-12);
        // (33) fails at the Seyfarth setting (0.76), and holds above K = V_X^4 / V_Y^2.
        assert!((r33 - 0.756).abs() < 1e-3, "{r33}");
        let kb = PaperCondition::k_boundary_33(p.vx, p.vy);
        let at = |k: f64| PaperCondition { k, ..p }.ratio_33();
        assert!((at(kb) - 1.0).abs() < 1e-12);
        assert!(at(1.01 * kb) > 1.0 && at(0.99 * kb) < 1.0);
        // (34): with the start at l0, V_Y = 2 sin(alpha / 2) < alpha, so its left side fails.
        let r34 = PI * vy / (2.0 * p.vx * s.leg.alpha);
        assert!((p.ratio_34() - r34).abs() < 1e-12 && r34 < 1.0);
        // No touchdown below the leg's height.
        let low = Apex {
            height: 0.5,
            speed: 1.0,
        };
        assert_eq!(PaperCondition::at(low, s.leg), None);
    }

    #[test]
    fn the_paper_lines_are_where_the_ratios_are_one() {
        let s = seyfarth2002();
        let alphas = [0.2, 0.3, 0.4];
        for (alpha, kb) in alphas.iter().zip(paper_33_boundary(s.start, &alphas)) {
            let p = PaperCondition::at(
                s.start,
                Leg {
                    k: kb.unwrap(),
                    alpha: *alpha,
                },
            )
            .unwrap();
            assert!((p.ratio_33() - 1.0).abs() < 1e-12);
        }
        // Below the touchdown height there is no touchdown, and no boundary.
        let low = Apex {
            height: 0.5,
            speed: 1.6,
        };
        assert_eq!(paper_33_boundary(low, &[0.3]), vec![None]);
        // A start high above the leg: V_Y large, (34)'s left side holds at small angles and
        // fails at large ones; the crossing is where pi V_Y = 2 V_X alpha.
        let high = Apex {
            height: 1.02,
            speed: 1.6,
        };
        let x = paper_34_crossings(high, (0.05, 1.2), 200);
        assert_eq!(x.len(), 1, "{x:?}");
        let p = PaperCondition::at(
            high,
            Leg {
                k: 1.0,
                alpha: x[0],
            },
        )
        .unwrap();
        assert!((PI * p.vy - 2.0 * p.vx * x[0]).abs() < 1e-9, "{p:?}");
        // The Seyfarth start (apex at l0): (34) fails at every angle.
        assert!(paper_34_crossings(s.start, (0.05, 1.2), 200).is_empty());
    }

    #[test]
    fn columns_and_values_line_up() {
        let s = seyfarth2002();
        let grid = Grid::new(vec![s.leg.k], vec![s.leg.alpha]);
        let m = ValidityMeasure::new(GeyerStance);
        let r = sweep(
            NumericalStance::default(),
            &grid,
            &SweepOptions::new(s.start),
            &m,
            &(),
        );
        let body = Body::new(80.0, 2.0);
        let mut row = Vec::new();
        m.values(&r.cells[0].output, &body, &mut row);
        assert_eq!(row.len(), m.columns().len());
        let col = |name: &str| &row[m.columns().iter().position(|c| *c == name).unwrap()];
        let o = r.cells[0].output;
        // Lengths in metres with l0 = 2 m.
        assert_eq!(
            col("fixed_point_err_m").as_f64(),
            Some(2.0 * o.fixed_point_err().unwrap())
        );
        assert_eq!(col("stability_disagrees"), &Value::Bool(false));
        assert_eq!(col("numerical_stable"), &Value::Bool(true));
        assert_eq!(
            col("map_disagree_fraction").as_f64(),
            Some(o.map.disagree_fraction())
        );
    }
}
