//! Sweeps over a (K, alpha) grid at one system energy: any [`Measure`] per cell (steps
//! survived from a start apex, fixed points of `P_e`, ...), computed in parallel with results
//! that do not depend on the number of threads.

use super::map::ApexMap;
use super::measure::Measure;
use hopsim_core::leg::LegPolicy;
use hopsim_core::model::{Apex, Body, Leg};
use hopsim_core::stance::StanceModel;
use hopsim_core::table::{Table, Value};
use rayon::prelude::*;
use serde::Serialize;

pub use super::measure::Criterion;

/// The grid of a sweep: angles of attack (rows, from the vertical, rad) by dimensionless
/// stiffnesses (columns). Cells are row-major: the cell of `alpha_values[i]` and
/// `k_values[j]` is number `i * k_values.len() + j`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Grid {
    /// Dimensionless stiffnesses `K` (columns).
    pub k_values: Vec<f64>,
    /// Angles of attack from the vertical, rad (rows).
    pub alpha_values: Vec<f64>,
}

impl Grid {
    /// The grid of `alpha_values` rows by `k_values` columns.
    #[inline]
    pub fn new(k_values: Vec<f64>, alpha_values: Vec<f64>) -> Self {
        Grid {
            k_values,
            alpha_values,
        }
    }

    /// Number of cells.
    #[inline]
    pub fn len(&self) -> usize {
        self.k_values.len() * self.alpha_values.len()
    }

    /// Whether the grid has no cell.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The legs of the cells, row-major.
    #[inline]
    pub fn legs(&self) -> Vec<Leg> {
        self.alpha_values
            .iter()
            .flat_map(|&alpha| self.k_values.iter().map(move |&k| Leg { k, alpha }))
            .collect()
    }
}

/// Settings of a sweep that do not depend on the measure.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SweepOptions {
    /// The start apex (dimensionless); it fixes the system energy `e = Y_a + V_X^2 / 2`.
    pub start: Apex,
    /// The leg-placement policy of every cell (default: fixed).
    pub policy: LegPolicy,
}

impl SweepOptions {
    /// A sweep from the start apex `start` with the fixed leg-placement policy.
    #[inline]
    pub fn new(start: Apex) -> Self {
        Self {
            start,
            policy: LegPolicy::Fixed,
        }
    }

    /// The same options with the leg-placement policy `policy`.
    #[inline]
    pub fn with_policy(self, policy: LegPolicy) -> Self {
        Self { policy, ..self }
    }

    /// The system energy of the start apex.
    #[inline]
    pub fn energy(&self) -> f64 {
        self.start.energy()
    }
}

/// Observes a sweep's progress (called from the worker threads). `()` observes nothing.
pub trait Progress: Sync {
    /// The sweep starts with `cells` cells.
    #[inline]
    fn start(&self, _cells: usize) {}
    /// One more cell is done (in any order across threads).
    #[inline]
    fn cell_done(&self) {}
    /// The sweep is over.
    #[inline]
    fn finish(&self) {}
}

impl Progress for () {}

/// One grid cell and its measure.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Cell<O> {
    /// Dimensionless stiffness `K`.
    pub k: f64,
    /// Angle of attack from the vertical, rad.
    pub alpha_rad: f64,
    /// What the measure gave.
    pub output: O,
}

/// A sweep's results, cells row-major as in [`Grid`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepResult<O> {
    /// The grid.
    pub grid: Grid,
    /// System energy of the start apex.
    pub energy: f64,
    /// The start apex.
    pub start: Apex,
    /// The cells.
    pub cells: Vec<Cell<O>>,
}

impl<O> SweepResult<O> {
    /// Index of the cell at row `i_alpha`, column `i_k`.
    #[inline]
    pub fn index(&self, i_alpha: usize, i_k: usize) -> usize {
        i_alpha * self.grid.k_values.len() + i_k
    }

    /// The cell at row `i_alpha`, column `i_k`.
    #[inline]
    pub fn cell(&self, i_alpha: usize, i_k: usize) -> &Cell<O> {
        &self.cells[self.index(i_alpha, i_k)]
    }

    /// The stable region by the measure's rule (false where it has none).
    #[inline]
    pub fn stable_mask<X: Measure<Output = O>>(&self, measure: &X) -> Vec<bool> {
        self.cells
            .iter()
            .map(|c| measure.stable(&c.output).unwrap_or(false))
            .collect()
    }

    /// The table of the sweep: `K`, `alpha_rad`, then the measure's columns.
    #[inline]
    pub fn table<X: Measure<Output = O>>(&self, measure: &X, body: &Body) -> Table {
        let mut t = Table::new(["K", "alpha_rad"].into_iter().chain(measure.columns()));
        for c in &self.cells {
            let mut row = vec![Value::Float(c.k), Value::Float(c.alpha_rad)];
            measure.values(&c.output, body, &mut row);
            t.rows.push(row);
        }
        t
    }
}

pub use hopsim_core::numeric::linspace;

/// Maps `f` over `items` in parallel on the current rayon pool and returns the results in the
/// order of `items`. Each item is computed on its own, so the results do not depend on the
/// number of threads. `progress` is told of each finished item (in any order across threads).
#[inline]
pub fn par_map<T, R, F>(items: &[T], f: F, progress: &dyn Progress) -> Vec<R>
where
    T: Sync,
    R: Send,
    F: Fn(&T) -> R + Sync + Send,
{
    progress.start(items.len());
    let out = items
        .par_iter()
        .map(|item| {
            let r = f(item);
            progress.cell_done();
            r
        })
        .collect();
    progress.finish();
    out
}

/// Sweeps `grid` with `measure` at the energy of the start apex, in parallel on the current
/// rayon pool, in chunks of consecutive cells ([`Measure::compute_many`]). The results do not
/// depend on the number of threads (each cell's result is that of the cell on its own,
/// collected in cell order).
///
/// ```
/// use hopsim_analysis::apex::{sweep, Grid, StepsMeasure, SweepOptions};
/// use hopsim_core::reference::seyfarth2002;
/// use hopsim_core::stance::NumericalStance;
///
/// let s = seyfarth2002();
/// let grid = Grid::new(vec![20.0, 25.48, 30.0], vec![0.35, 0.384]);
/// let measure = StepsMeasure { max_steps: 24 };
/// let r = sweep(NumericalStance::default(), &grid, &SweepOptions::new(s.start), &measure, &());
/// let mask = r.stable_mask(&measure);
/// assert_eq!(mask.len(), 6);
/// assert!(mask[4]); // K = 25.48, alpha = 22 deg: the Seyfarth runner survives
/// ```
#[inline]
pub fn sweep<M, X>(
    model: M,
    grid: &Grid,
    opts: &SweepOptions,
    measure: &X,
    progress: &dyn Progress,
) -> SweepResult<X::Output>
where
    M: StanceModel + Copy,
    X: Measure,
{
    let policies = vec![opts.policy; grid.k_values.len()];
    sweep_policies(model, grid, &policies, opts, measure, progress)
}

/// [`sweep()`] with a leg-placement policy per column of the grid (`policies[j]` for the
/// cells of `k_values[j]`; `opts.policy` is not used): a chart over a control parameter, such
/// as the retraction rate, in place of the stiffness (give the one stiffness in every column).
///
/// # Panics
/// When `policies` has not one policy per column.
#[inline]
pub fn sweep_policies<M, X>(
    model: M,
    grid: &Grid,
    policies: &[LegPolicy],
    opts: &SweepOptions,
    measure: &X,
    progress: &dyn Progress,
) -> SweepResult<X::Output>
where
    M: StanceModel + Copy,
    X: Measure,
{
    assert_eq!(policies.len(), grid.k_values.len(), "one policy per column");
    let cells = sweep_range_policies(
        model,
        grid,
        policies,
        opts,
        measure,
        0..grid.len(),
        progress,
    );
    SweepResult {
        grid: grid.clone(),
        energy: opts.energy(),
        start: opts.start,
        cells,
    }
}

/// The cells `cells` (row-major numbers, as in [`Grid`]) of the sweep of `grid`: what
/// [`sweep()`] gives for them, cell for cell (a shard of a sweep). Computed in parallel on the
/// current rayon pool, in chunks of consecutive cells ([`Measure::compute_many`], whose results
/// are those of the cells one by one, so the chunking changes no result), in cell order.
#[inline]
pub fn sweep_range<M, X>(
    model: M,
    grid: &Grid,
    opts: &SweepOptions,
    measure: &X,
    cells: std::ops::Range<usize>,
    progress: &dyn Progress,
) -> Vec<Cell<X::Output>>
where
    M: StanceModel + Copy,
    X: Measure,
{
    let policies = vec![opts.policy; grid.k_values.len()];
    sweep_range_policies(model, grid, &policies, opts, measure, cells, progress)
}

/// [`sweep_range`] with a leg-placement policy per column (as [`sweep_policies`]).
#[allow(clippy::too_many_arguments)]
#[inline]
fn sweep_range_policies<M, X>(
    model: M,
    grid: &Grid,
    policies: &[LegPolicy],
    opts: &SweepOptions,
    measure: &X,
    cells: std::ops::Range<usize>,
    progress: &dyn Progress,
) -> Vec<Cell<X::Output>>
where
    M: StanceModel + Copy,
    X: Measure,
{
    let nk = grid.k_values.len();
    let map = ApexMap::new(model, Leg { k: 0.0, alpha: 0.0 }, opts.energy());
    let first = cells.start;
    let legs = &grid.legs()[cells];
    let chunk = (legs.len() / (8 * rayon::current_num_threads())).clamp(1, 64);
    progress.start(legs.len());
    let chunks: Vec<Vec<Cell<X::Output>>> = legs
        .par_chunks(chunk)
        .enumerate()
        .map(|(c, legs)| {
            let maps: Vec<ApexMap<M>> = legs
                .iter()
                .enumerate()
                .map(|(j, &leg)| {
                    let i = first + c * chunk + j;
                    map.with_leg(leg).with_policy(policies[i % nk])
                })
                .collect();
            let outputs = measure.compute_many(&maps, opts.start);
            legs.iter()
                .zip(outputs)
                .map(|(leg, output)| {
                    progress.cell_done();
                    Cell {
                        k: leg.k,
                        alpha_rad: leg.alpha,
                        output,
                    }
                })
                .collect()
        })
        .collect();
    progress.finish();
    chunks.into_iter().flatten().collect()
}

/// Intersection over union of two masks of equal length: 1 when both are empty (they agree).
#[inline]
pub fn mask_iou(a: &[bool], b: &[bool]) -> f64 {
    assert_eq!(a.len(), b.len(), "masks of different sizes");
    let inter = a.iter().zip(b).filter(|(x, y)| **x && **y).count();
    let union = a.iter().zip(b).filter(|(x, y)| **x || **y).count();
    if union == 0 {
        1.0
    } else {
        inter as f64 / union as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::apex::measure::{CriterionMeasure, FixedPointsMeasure, StepsMeasure};
    use hopsim_core::model::alpha_from_horizontal_deg;
    use hopsim_core::stance::NumericalStance;
    use std::sync::atomic::{AtomicUsize, Ordering};

    fn seyfarth_start() -> Apex {
        Apex {
            height: 1.0,
            speed: Body::new(80.0, 1.0).froude(5.0),
        }
    }

    /// k in kN/m and alpha0 in degrees to the grid's K and alpha.
    fn grid(k_kn: (f64, f64, usize), a0: (f64, f64, usize)) -> Grid {
        let body = Body::new(80.0, 1.0);
        let ks = linspace(k_kn.0, k_kn.1, k_kn.2)
            .into_iter()
            .map(|k| body.dimensionless_stiffness(1000.0 * k))
            .collect();
        let alphas = linspace(a0.0, a0.1, a0.2)
            .into_iter()
            .map(alpha_from_horizontal_deg)
            .collect();
        Grid::new(ks, alphas)
    }

    /// Counts the cells it is told of.
    #[derive(Default)]
    struct Count {
        started: AtomicUsize,
        done: AtomicUsize,
        finished: AtomicUsize,
    }

    impl Progress for Count {
        fn start(&self, cells: usize) {
            self.started.store(cells, Ordering::Relaxed);
        }
        fn cell_done(&self) {
            self.done.fetch_add(1, Ordering::Relaxed);
        }
        fn finish(&self) {
            self.finished.fetch_add(1, Ordering::Relaxed);
        }
    }

    #[test]
    fn criterion_names_round_trip() {
        for &c in Criterion::ALL {
            assert_eq!(c.name().parse::<Criterion>().unwrap(), c);
            assert_eq!(
                serde_json::to_string(&c).unwrap(),
                format!("\"{}\"", c.name())
            );
            // The flags describe the criteria made of steps and fixed points only.
            if matches!(
                c,
                Criterion::Steps | Criterion::FixedPoints | Criterion::Both
            ) {
                assert_eq!(
                    Criterion::from_flags(c.compute_steps(), c.compute_fixed_points()),
                    Some(c)
                );
            }
        }
        assert!("stable".parse::<Criterion>().is_err());
    }

    #[test]
    fn iou_of_masks() {
        assert_eq!(mask_iou(&[true, true, false], &[true, false, false]), 0.5);
        assert_eq!(mask_iou(&[false, false], &[false, false]), 1.0);
        assert_eq!(mask_iou(&[true], &[false]), 0.0);
    }

    #[test]
    fn results_are_identical_on_one_and_two_threads() {
        let g = grid((10.0, 40.0, 5), (60.0, 75.0, 4));
        let opts = SweepOptions::new(seyfarth_start());
        let mut measure = CriterionMeasure::new(Criterion::Both, 24);
        measure.fixed_points.options.scan_points = 16;
        let model = NumericalStance::default();
        let run = |n: usize| {
            let count = Count::default();
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .unwrap();
            let r = pool.install(|| sweep(model, &g, &opts, &measure, &count));
            assert_eq!(count.started.load(Ordering::Relaxed), g.len());
            assert_eq!(count.done.load(Ordering::Relaxed), g.len());
            assert_eq!(count.finished.load(Ordering::Relaxed), 1);
            r
        };
        let (a, b) = (run(1), run(2));
        // Bitwise: compare the serialised forms (floats round-trip) and the structs.
        assert_eq!(
            serde_json::to_string(&a).unwrap(),
            serde_json::to_string(&b).unwrap()
        );
        assert_eq!(a, b);
        let steps = |c: &Cell<<CriterionMeasure as Measure>::Output>| c.output.steps.unwrap();
        assert!(a.cells.iter().any(|c| steps(c).steps == 24));
        assert!(a.cells.iter().any(|c| steps(c).failure.is_some()));
    }

    #[test]
    fn par_map_keeps_order_on_one_and_two_threads() {
        let items: Vec<u64> = (0..257).collect();
        // Uneven work per item, so that threads finish out of order.
        let f =
            |&i: &u64| -> f64 { (0..(i % 7) * 1000).fold(i as f64, |x, j| (x + j as f64).sqrt()) };
        let expected: Vec<f64> = items.iter().map(f).collect();
        let run = |n: usize| {
            let count = Count::default();
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .unwrap();
            let r = pool.install(|| par_map(&items, f, &count));
            assert_eq!(count.done.load(Ordering::Relaxed), items.len());
            r
        };
        let (a, b) = (run(1), run(2));
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a), bits(&expected));
        assert_eq!(bits(&b), bits(&expected));
        assert!(par_map(&[] as &[u64], f, &()).is_empty());
    }

    #[test]
    fn row_major_layout_alpha_rows_k_columns() {
        let g = grid((10.0, 30.0, 3), (65.0, 70.0, 2));
        let opts = SweepOptions::new(seyfarth_start());
        let m = StepsMeasure::default();
        let r = sweep(NumericalStance::default(), &g, &opts, &m, &());
        assert_eq!(r.cells.len(), 6);
        for (i, a) in g.alpha_values.iter().enumerate() {
            for (j, k) in g.k_values.iter().enumerate() {
                assert_eq!((r.cell(i, j).alpha_rad, r.cell(i, j).k), (*a, *k));
            }
        }
        let t = r.table(&m, &Body::new(80.0, 1.0));
        assert_eq!(
            t.columns,
            ["K", "alpha_rad", "steps", "survived", "failure"]
        );
        assert_eq!(t.rows.len(), 6);
    }

    /// The tally read from the table by column name counts what the typed outputs hold.
    #[test]
    fn the_tally_by_column_name_counts_the_outputs() {
        use crate::apex::measure::CriterionMeasure;
        let g = grid((10.0, 40.0, 4), (60.0, 75.0, 4));
        let opts = SweepOptions::new(seyfarth_start());
        let m = CriterionMeasure::new(Criterion::Both, 24);
        let r = sweep(NumericalStance::default(), &g, &opts, &m, &());
        let tally = m.tally(&r.table(&m, &Body::new(80.0, 1.0)));
        let survived = r
            .cells
            .iter()
            .filter(|c| c.output.steps.unwrap().survived)
            .count();
        let fixed = r
            .cells
            .iter()
            .filter(|c| {
                c.output
                    .fixed_points
                    .as_ref()
                    .unwrap()
                    .stable_apex_height
                    .is_some()
            })
            .count();
        assert_eq!(tally.survived_cells, Some(survived));
        assert_eq!(tally.fixed_point_cells, Some(fixed));
        assert!(
            survived > 0 && survived < 16 && fixed > 0,
            "{survived} {fixed}"
        );
        assert_eq!((tally.min_speed, tally.full_state_cells), (None, None));
        // Without the steps, no count of them.
        let m = CriterionMeasure::new(Criterion::FixedPoints, 24);
        let r = sweep(NumericalStance::default(), &g, &opts, &m, &());
        let tally = m.tally(&r.table(&m, &Body::new(80.0, 1.0)));
        assert_eq!(
            (tally.survived_cells, tally.fixed_point_cells),
            (None, Some(fixed))
        );
    }

    /// Slices of the cell list, swept on their own and put end to end, are the sweep.
    #[test]
    fn ranges_put_together_are_the_sweep() {
        let g = grid((10.0, 40.0, 4), (60.0, 75.0, 3));
        let opts = SweepOptions::new(seyfarth_start());
        let m = StepsMeasure::default();
        let model = NumericalStance::default();
        let whole = sweep(model, &g, &opts, &m, &());
        let mut parts = Vec::new();
        for r in [0..5, 5..5, 5..12] {
            parts.extend(sweep_range(model, &g, &opts, &m, r, &()));
        }
        assert_eq!(parts, whole.cells);
    }

    #[test]
    fn a_sweep_cell_is_the_measure_of_its_map() {
        let g = grid((20.0, 20.0, 1), (68.0, 68.0, 1));
        let start = seyfarth_start();
        let m = FixedPointsMeasure::default();
        let r = sweep(
            NumericalStance::default(),
            &g,
            &SweepOptions::new(start),
            &m,
            &(),
        );
        let leg = g.legs()[0];
        let map = ApexMap::new(NumericalStance::default(), leg, start.energy());
        assert_eq!(r.cells[0].output, m.compute(&map, start));
    }
}
