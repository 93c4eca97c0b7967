//! Viability kernels in two dimensions, as vibly computes them for legs that lose and gain
//! energy (Heim, Millard, Le Mouel & Badri-Sproewitz 2020): the state is the apex (height,
//! forward speed), no longer tied to one energy level; the action is the angle of attack,
//! chosen anew at each apex. On a grid of heights x speeds x angles every triple's transition
//! (the next apex, or its failure) is computed in parallel; the viable set is then found by
//! iterated pruning: a pair stays viable while the grid cell that its next state falls in
//! has viable states at all four corners (a next state outside the grid is not viable; vibly
//! judges one beyond an edge by the edge's states), a state is viable while any of its pairs
//! is, until nothing changes. The measure of a state is the fraction of its angles that are
//! viable.

use super::map::ApexMap;
use super::sweep::{par_map, Progress};
use super::viability::{interval, prune, step, FailureSet, Kernel, PairFailure};
use hopsim_core::model::Apex;
use hopsim_core::stance::StanceModel;
use serde::Serialize;

/// The grid of a two-dimensional viability computation (dimensionless: heights in leg
/// lengths, speeds in `sqrt(g l0)`, angles in rad from the vertical; each ascending).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Grid2 {
    /// Apex heights.
    pub heights: Vec<f64>,
    /// Apex forward speeds.
    pub speeds: Vec<f64>,
    /// Angles of attack.
    pub alpha: Vec<f64>,
}

impl Grid2 {
    /// Number of states (height-major: state `i * n_speeds + j` is height `i`, speed `j`).
    pub fn states(&self) -> usize {
        self.heights.len() * self.speeds.len()
    }

    /// Number of state-action triples.
    pub fn pairs(&self) -> usize {
        self.states() * self.alpha.len()
    }

    /// The apex of state `i`.
    pub fn apex(&self, i: usize) -> Apex {
        let n = self.speeds.len();
        Apex {
            height: self.heights[i / n],
            speed: self.speeds[i % n],
        }
    }
}

/// The transition of one state-action pair.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Transition2 {
    /// The next apex (`None` when the step fails).
    pub next: Option<Apex>,
    /// Why the step fails.
    pub failure: Option<PairFailure>,
}

/// The step from `apex` with the angle `alpha`, as a transition.
pub fn transition2<M: StanceModel>(
    map: &ApexMap<M>,
    apex: &Apex,
    alpha: f64,
    set: FailureSet,
) -> Transition2 {
    match step(map, apex, alpha, set) {
        Ok(next) => Transition2 {
            next: Some(next),
            failure: None,
        },
        Err(f) => Transition2 {
            next: None,
            failure: Some(f),
        },
    }
}

/// The four corners (state indices) of the grid cell that `next` falls in, `None` outside
/// the grid (an axis of one value has the cell of that value alone).
pub fn cell(grid: &Grid2, next: &Apex) -> Option<[usize; 4]> {
    let (a, b) = interval(&grid.heights, next.height)?;
    let (c, d) = interval(&grid.speeds, next.speed)?;
    let n = grid.speeds.len();
    Some([a * n + c, a * n + d, b * n + c, b * n + d])
}

/// Whether the transition `t` stays viable with the viable states `states`: it does not fail
/// and all corners of its next state's cell are viable.
pub fn stays_viable2(grid: &Grid2, states: &[bool], t: &Transition2) -> bool {
    t.next
        .and_then(|x| cell(grid, &x))
        .is_some_and(|c| c.iter().all(|&i| states[i]))
}

/// The viable set of the transitions `transitions` (state-major, `grid.alpha.len()` per
/// state) on `grid`, by iterated pruning from the pairs that do not fail.
pub fn kernel2(grid: &Grid2, transitions: &[Transition2]) -> Kernel {
    let (n, na) = (grid.states(), grid.alpha.len());
    assert_eq!(transitions.len(), n * na, "one transition per pair");
    let corners: Vec<Option<[usize; 4]>> = transitions
        .iter()
        .map(|t| t.next.and_then(|x| cell(grid, &x)))
        .collect();
    prune(&corners, n, na)
}

/// A two-dimensional viability computation: the transitions of every pair and the viable set.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Viability2 {
    /// The grid.
    pub grid: Grid2,
    /// The failure rules.
    pub failure_set: FailureSet,
    /// Per pair, state-major.
    pub transitions: Vec<Transition2>,
    /// The viable set.
    pub kernel: Kernel,
}

impl Viability2 {
    /// The mean measure over the viable states (0 when none is): the number vibly's damping
    /// study plots against the damping.
    pub fn mean_measure(&self) -> f64 {
        let viable: Vec<f64> = self
            .kernel
            .measure
            .iter()
            .copied()
            .filter(|&m| m > 0.0)
            .collect();
        if viable.is_empty() {
            0.0
        } else {
            viable.iter().sum::<f64>() / viable.len() as f64
        }
    }

    /// The transitions of every angle of the grid from `apex` (on or off the grid) and which
    /// of them stay viable.
    pub fn row<M: StanceModel>(&self, map: &ApexMap<M>, apex: &Apex) -> Vec<(Transition2, bool)> {
        self.grid
            .alpha
            .iter()
            .map(|&a| {
                let t = transition2(map, apex, a, self.failure_set);
                (t, stays_viable2(&self.grid, &self.kernel.viable_states, &t))
            })
            .collect()
    }
}

/// The transitions of every pair of `grid` (in parallel; the results do not depend on the
/// number of threads) with the map's model and stiffness, and the viable set. The map's
/// energy is not used: each state has its own.
pub fn viability2<M: StanceModel + Copy>(
    map: &ApexMap<M>,
    grid: &Grid2,
    set: FailureSet,
    progress: &dyn Progress,
) -> Viability2 {
    let pairs: Vec<(Apex, f64)> = (0..grid.states())
        .flat_map(|i| grid.alpha.iter().map(move |&a| (grid.apex(i), a)))
        .collect();
    let transitions = par_map(
        &pairs,
        |(apex, a)| transition2(map, apex, *a, set),
        progress,
    );
    let kernel = kernel2(grid, &transitions);
    Viability2 {
        grid: grid.clone(),
        failure_set: set,
        transitions,
        kernel,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::apex::linspace;
    use hopsim_core::model::{Failure, Leg};
    use hopsim_core::reference::{guineafowl, guineafowl_daslip};
    use hopsim_core::stance::NumericalStance;

    /// vibly's daslip with its first guinea-fowl fit, D = 0.1 s.
    fn daslip_map() -> ApexMap<NumericalStance> {
        let s = guineafowl();
        ApexMap::new(guineafowl_daslip(0.1), s.leg, s.energy())
    }

    /// A coarse part of the damping study's grid around the nominal gait.
    fn grid() -> Grid2 {
        let (l0, g): (f64, f64) = (0.215689, 9.81);
        let v = (g * l0).sqrt();
        Grid2 {
            heights: linspace(0.15 / l0, 0.35 / l0, 17),
            speeds: linspace(1.0 / v, 5.0 / v, 17),
            alpha: linspace(0.2, 1.0, 17),
        }
    }

    #[test]
    fn cells_of_the_grid() {
        let g = Grid2 {
            heights: vec![1.0, 2.0, 3.0],
            speeds: vec![0.0, 1.0],
            alpha: vec![0.1],
        };
        let at = |h, v| {
            cell(
                &g,
                &Apex {
                    height: h,
                    speed: v,
                },
            )
        };
        assert_eq!(at(1.5, 0.5), Some([0, 1, 2, 3]));
        assert_eq!(at(2.5, 1.0), Some([2, 3, 4, 5]));
        assert_eq!(at(3.5, 0.5), None);
        assert_eq!(at(1.5, -0.1), None);
    }

    #[test]
    fn pruning_by_hand() {
        // Two heights x two speeds, one angle: every state goes to the middle of the one
        // cell, until state 3 fails; then every pair leads to a cell with a failed corner.
        let g = Grid2 {
            heights: vec![1.0, 2.0],
            speeds: vec![0.0, 1.0],
            alpha: vec![0.1],
        };
        let to = |x: Option<(f64, f64)>| Transition2 {
            next: x.map(|(h, v)| Apex {
                height: h,
                speed: v,
            }),
            failure: x.is_none().then_some(PairFailure::Hopsim(Failure::Fall)),
        };
        let mid = Some((1.5, 0.5));
        let k = kernel2(&g, &[to(mid), to(mid), to(mid), to(mid)]);
        assert_eq!(k.viable_states, vec![true; 4]);
        let k = kernel2(&g, &[to(mid), to(mid), to(mid), to(None)]);
        assert_eq!(k.viable_states, vec![false; 4]);
        assert_eq!(k.iterations, 2);
    }

    #[test]
    fn the_kernel_is_a_fixed_point_of_its_pruning_and_the_same_on_any_threads() {
        let map = daslip_map();
        let g = grid();
        let run = |n: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .unwrap()
                .install(|| viability2(&map, &g, FailureSet::Hopsim, &()))
        };
        let (v, w) = (run(1), run(2));
        assert_eq!(v, w);
        assert_eq!(
            serde_json::to_string(&v).unwrap(),
            serde_json::to_string(&w).unwrap()
        );
        let k = &v.kernel;
        let viable = k.viable_pairs.iter().filter(|&&p| p).count();
        eprintln!(
            "{viable} viable pairs of {}, {} iterations",
            g.pairs(),
            k.iterations
        );
        assert!(viable > 0 && viable < g.pairs(), "{viable}");
        let na = g.alpha.len();
        for (i, t) in v.transitions.iter().enumerate() {
            assert_eq!(
                k.viable_pairs[i],
                stays_viable2(&g, &k.viable_states, t),
                "pair {i}: {t:?}"
            );
            // The transition is the map's own step.
            let (apex, a) = (g.apex(i / na), g.alpha[i % na]);
            let direct = map
                .with_leg(Leg {
                    alpha: a,
                    ..map.leg()
                })
                .next_apex(&apex);
            assert_eq!(t.next, direct.ok());
        }
        for (i, &st) in k.viable_states.iter().enumerate() {
            let row = &k.viable_pairs[i * na..(i + 1) * na];
            assert_eq!(st, row.contains(&true));
            assert_eq!(
                k.measure[i],
                row.iter().filter(|&&p| p).count() as f64 / na as f64
            );
        }
        assert!(v.mean_measure() > 0.0 && v.mean_measure() <= 1.0);
    }
}
