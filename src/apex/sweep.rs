//! Stability charts over a (K, alpha) grid at one system energy: steps survived from a start
//! apex (Seyfarth et al. 2002) and/or the fixed points of `P_e`, computed in parallel.

use super::fixed_point::{fixed_points, FixedPoint, FixedPointOptions};
use super::return_map::full_map;
use crate::model::Apex;
use crate::sim::Leg;
use crate::stance::{Failure, StanceModel};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::sync::atomic::{AtomicUsize, Ordering};

/// What a sweep computes per cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Criterion {
    /// Steps survived from the start apex (the 24-step criterion).
    #[default]
    Steps,
    /// Fixed points of `P_e` and their stability.
    FixedPoints,
    /// Both.
    Both,
}

impl Criterion {
    pub const ALL: [Criterion; 3] = [Criterion::Steps, Criterion::FixedPoints, Criterion::Both];

    /// `steps`, `fixed-points` or `both`.
    pub fn name(&self) -> &'static str {
        match self {
            Criterion::Steps => "steps",
            Criterion::FixedPoints => "fixed-points",
            Criterion::Both => "both",
        }
    }

    pub fn compute_steps(&self) -> bool {
        matches!(self, Criterion::Steps | Criterion::Both)
    }

    pub fn compute_fixed_points(&self) -> bool {
        matches!(self, Criterion::FixedPoints | Criterion::Both)
    }

    /// The criterion that computes what the two flags ask for (`None` when neither).
    pub fn from_flags(steps: bool, fixed_points: bool) -> Option<Criterion> {
        match (steps, fixed_points) {
            (true, true) => Some(Criterion::Both),
            (true, false) => Some(Criterion::Steps),
            (false, true) => Some(Criterion::FixedPoints),
            (false, false) => None,
        }
    }
}

impl fmt::Display for Criterion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Criterion {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "steps" => Ok(Criterion::Steps),
            "fixed-points" => Ok(Criterion::FixedPoints),
            "both" => Ok(Criterion::Both),
            other => Err(format!(
                "unknown criterion '{other}': expected steps, fixed-points or both"
            )),
        }
    }
}

/// Settings of a sweep.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SweepOptions {
    /// The start apex (dimensionless); it fixes the system energy `e = Y_a + V_X^2 / 2`.
    pub start: Apex,
    /// Apex-to-apex maps to survive (default 24).
    pub max_steps: usize,
    pub criterion: Criterion,
    /// Settings of each cell's fixed-point search (default: 32 scan points with near-miss
    /// refinement; see [`SweepOptions::DEFAULT_SCAN_POINTS`]).
    pub fixed_points: FixedPointOptions,
}

impl SweepOptions {
    /// Scan points of a sweep's fixed-point search: coarser than a single search's 64, which
    /// the near-miss refinement makes up for in all but nearly merged pairs.
    pub const DEFAULT_SCAN_POINTS: usize = 32;

    /// Defaults (24 steps, steps criterion) from the start apex.
    pub fn new(start: Apex) -> Self {
        Self {
            start,
            max_steps: 24,
            criterion: Criterion::Steps,
            fixed_points: FixedPointOptions {
                scan_points: Self::DEFAULT_SCAN_POINTS,
                ..FixedPointOptions::default()
            },
        }
    }

    /// The system energy of the start apex.
    pub fn energy(&self) -> f64 {
        self.start.energy()
    }
}

/// One grid cell.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Cell {
    /// Dimensionless stiffness `K`.
    pub k: f64,
    /// Angle of attack from the vertical, rad.
    pub alpha_rad: f64,
    /// Apex-to-apex maps completed from the start apex (at most `max_steps`); `None` when
    /// not computed.
    pub steps: Option<usize>,
    /// The failure that ended the run (`None` if it survived or was not computed).
    pub failure: Option<Failure>,
    /// Fixed points of `P_e`, increasing in height (empty when none or not computed).
    pub fixed_points: Vec<FixedPoint>,
    /// The stable fixed point closest to the start apex height, and its slope.
    pub stable_apex_height: Option<f64>,
    pub slope: Option<f64>,
    /// Evaluations of `P_e` by the fixed-point search.
    pub evaluations: usize,
}

/// A sweep's results. Cells are row-major with one row per angle: the cell of
/// `alpha_values[i]` and `k_values[j]` is `cells[i * k_values.len() + j]`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepResult {
    /// Dimensionless stiffnesses (columns).
    pub k_values: Vec<f64>,
    /// Angles of attack from the vertical, rad (rows).
    pub alpha_values: Vec<f64>,
    /// System energy of the start apex.
    pub energy: f64,
    pub start: Apex,
    pub max_steps: usize,
    pub criterion: Criterion,
    pub cells: Vec<Cell>,
}

impl SweepResult {
    /// Index of the cell at row `i_alpha`, column `i_k`.
    pub fn index(&self, i_alpha: usize, i_k: usize) -> usize {
        i_alpha * self.k_values.len() + i_k
    }

    pub fn cell(&self, i_alpha: usize, i_k: usize) -> &Cell {
        &self.cells[self.index(i_alpha, i_k)]
    }

    /// Cells that survived all `max_steps` maps (all false when steps were not computed).
    pub fn steps_mask(&self) -> Vec<bool> {
        self.cells
            .iter()
            .map(|c| c.steps == Some(self.max_steps))
            .collect()
    }

    /// Cells with a stable fixed point.
    pub fn fixed_point_mask(&self) -> Vec<bool> {
        self.cells
            .iter()
            .map(|c| c.stable_apex_height.is_some())
            .collect()
    }

    /// Total evaluations of `P_e` by the fixed-point searches.
    pub fn evaluations(&self) -> usize {
        self.cells.iter().map(|c| c.evaluations).sum()
    }
}

/// `n` evenly spaced values from `a` to `b` inclusive (`[a]` when `n == 1`).
pub fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    match n {
        0 => Vec::new(),
        1 => vec![a],
        _ => (0..n)
            .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
            .collect(),
    }
}

/// Apex-to-apex maps completed from `start` with the full-state map (at most `max_steps`),
/// and the failure that ended the run (`None` if it survived).
pub fn survived_steps<M: StanceModel + ?Sized>(
    model: &M,
    leg: Leg,
    start: Apex,
    max_steps: usize,
) -> (usize, Option<Failure>) {
    let mut apex = start;
    for i in 0..max_steps {
        match full_map(model, leg, &apex) {
            Ok(next) => apex = next,
            Err(f) => return (i, Some(f)),
        }
    }
    (max_steps, None)
}

fn compute_cell<M: StanceModel + ?Sized>(model: &M, k: f64, alpha: f64, o: &SweepOptions) -> Cell {
    let mut cell = Cell {
        k,
        alpha_rad: alpha,
        steps: None,
        failure: None,
        fixed_points: Vec::new(),
        stable_apex_height: None,
        slope: None,
        evaluations: 0,
    };
    if o.criterion.compute_steps() {
        let (n, f) = survived_steps(model, Leg { k, alpha }, o.start, o.max_steps);
        cell.steps = Some(n);
        cell.failure = f;
    }
    if o.criterion.compute_fixed_points() {
        let r = fixed_points(model, k, alpha, o.energy(), &o.fixed_points);
        if let Some(p) = r.stable_nearest(o.start.height) {
            cell.stable_apex_height = Some(p.apex_height);
            cell.slope = Some(p.slope);
        }
        cell.evaluations = r.evaluations;
        cell.fixed_points = r.fixed_points;
    }
    cell
}

/// Maps `f` over `items` in parallel on the current rayon pool and returns the results in the
/// order of `items`. Each item is computed on its own, so the results do not depend on the
/// number of threads. `progress`, if given, is called after each finished item with the number
/// of items finished so far (in any order across threads).
pub fn par_map<T, R, F>(items: &[T], f: F, progress: Option<&(dyn Fn(usize) + Sync)>) -> Vec<R>
where
    T: Sync,
    R: Send,
    F: Fn(&T) -> R + Sync + Send,
{
    let done = AtomicUsize::new(0);
    items
        .par_iter()
        .map(|item| {
            let r = f(item);
            if let Some(p) = progress {
                p(done.fetch_add(1, Ordering::Relaxed) + 1);
            }
            r
        })
        .collect()
}

/// Sweeps the grid `alpha_values` (rows, from vertical, rad) × `k_values` (columns,
/// dimensionless) in parallel on the current rayon pool (with [`par_map`]). The results do not
/// depend on the number of threads (each cell is computed on its own and collected in cell
/// order). `progress`, if given, is called after each finished cell with the number of cells
/// finished so far (in any order across threads).
pub fn sweep<M: StanceModel + ?Sized>(
    model: &M,
    k_values: &[f64],
    alpha_values: &[f64],
    opts: &SweepOptions,
    progress: Option<&(dyn Fn(usize) + Sync)>,
) -> SweepResult {
    let grid: Vec<(f64, f64)> = alpha_values
        .iter()
        .flat_map(|&alpha| k_values.iter().map(move |&k| (k, alpha)))
        .collect();
    let cells = par_map(
        &grid,
        |&(k, alpha)| compute_cell(model, k, alpha, opts),
        progress,
    );
    SweepResult {
        k_values: k_values.to_vec(),
        alpha_values: alpha_values.to_vec(),
        energy: opts.energy(),
        start: opts.start,
        max_steps: opts.max_steps,
        criterion: opts.criterion,
        cells,
    }
}

/// Intersection over union of two masks of equal length: 1 when both are empty (they agree).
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
    use crate::model::{alpha_from_horizontal_deg, Body};
    use crate::stance::NumericalStance;

    fn seyfarth_start() -> Apex {
        Apex {
            height: 1.0,
            speed: Body::new(80.0, 1.0).froude(5.0),
        }
    }

    /// k in kN/m and alpha0 in degrees to the grid's K and alpha.
    fn grid(k_kn: (f64, f64, usize), a0: (f64, f64, usize)) -> (Vec<f64>, Vec<f64>) {
        let body = Body::new(80.0, 1.0);
        let ks = linspace(k_kn.0, k_kn.1, k_kn.2)
            .into_iter()
            .map(|k| body.dimensionless_stiffness(1000.0 * k))
            .collect();
        let alphas = linspace(a0.0, a0.1, a0.2)
            .into_iter()
            .map(alpha_from_horizontal_deg)
            .collect();
        (ks, alphas)
    }

    #[test]
    fn criterion_names_round_trip() {
        for c in Criterion::ALL {
            assert_eq!(c.name().parse::<Criterion>().unwrap(), c);
            assert_eq!(
                serde_json::to_string(&c).unwrap(),
                format!("\"{}\"", c.name())
            );
            assert_eq!(
                Criterion::from_flags(c.compute_steps(), c.compute_fixed_points()),
                Some(c)
            );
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
        let (ks, alphas) = grid((10.0, 40.0, 5), (60.0, 75.0, 4));
        let mut opts = SweepOptions::new(seyfarth_start());
        opts.criterion = Criterion::Both;
        opts.fixed_points.scan_points = 16;
        let model = NumericalStance::default().for_maps();
        let run = |n: usize| {
            let count = AtomicUsize::new(0);
            let tick = |_: usize| {
                count.fetch_add(1, Ordering::Relaxed);
            };
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .unwrap();
            let r = pool.install(|| sweep(&model, &ks, &alphas, &opts, Some(&tick)));
            assert_eq!(count.load(Ordering::Relaxed), ks.len() * alphas.len());
            r
        };
        let (a, b) = (run(1), run(2));
        // Bitwise: compare the serialised forms (floats round-trip) and the structs.
        assert_eq!(
            serde_json::to_string(&a).unwrap(),
            serde_json::to_string(&b).unwrap()
        );
        assert_eq!(a, b);
        assert!(a.cells.iter().any(|c| c.steps == Some(24)));
        assert!(a.cells.iter().any(|c| c.failure.is_some()));
    }

    #[test]
    fn par_map_keeps_order_on_one_and_two_threads() {
        let items: Vec<u64> = (0..257).collect();
        // Uneven work per item, so that threads finish out of order.
        let f =
            |&i: &u64| -> f64 { (0..(i % 7) * 1000).fold(i as f64, |x, j| (x + j as f64).sqrt()) };
        let expected: Vec<f64> = items.iter().map(f).collect();
        let run = |n: usize| {
            let count = AtomicUsize::new(0);
            let last = AtomicUsize::new(0);
            let tick = |done: usize| {
                count.fetch_add(1, Ordering::Relaxed);
                last.fetch_max(done, Ordering::Relaxed);
            };
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .unwrap();
            let r = pool.install(|| par_map(&items, f, Some(&tick)));
            assert_eq!(count.load(Ordering::Relaxed), items.len());
            assert_eq!(last.load(Ordering::Relaxed), items.len());
            r
        };
        let (a, b) = (run(1), run(2));
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a), bits(&expected));
        assert_eq!(bits(&b), bits(&expected));
        assert!(par_map(&[] as &[u64], f, None).is_empty());
    }

    #[test]
    fn row_major_layout_alpha_rows_k_columns() {
        let (ks, alphas) = grid((10.0, 30.0, 3), (65.0, 70.0, 2));
        let opts = SweepOptions::new(seyfarth_start());
        let r = sweep(
            &NumericalStance::default().for_maps(),
            &ks,
            &alphas,
            &opts,
            None,
        );
        assert_eq!(r.cells.len(), 6);
        for (i, a) in alphas.iter().enumerate() {
            for (j, k) in ks.iter().enumerate() {
                assert_eq!((r.cell(i, j).alpha_rad, r.cell(i, j).k), (*a, *k));
            }
        }
    }
}
