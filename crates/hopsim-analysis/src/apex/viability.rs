//! Viability kernels of the apex map at fixed energy, after Heim & Badri-Sproewitz (2019),
//! "Beyond basins of attraction: quantifying robustness of natural dynamics" (the `vibly`
//! tool): the angle of attack is chosen anew at each apex, and a state is viable when some
//! choice keeps the runner out of the failure set for ever.
//!
//! The state is the normalised apex height `s = y / e` at the system energy `e` (the forward
//! speed is `sqrt(2 e (1 - s))`); the action is the angle of attack `alpha` from the vertical
//! (negative: the foot lands behind the hip). On a grid of states and angles every pair's
//! transition (the next apex's `s' = y' / e'`, or its failure) is computed in parallel; the
//! viable set is then found by iterated pruning: a pair stays viable while the grid interval
//! `[s_k, s_k+1]` that its next state falls in has viable states at both of its ends (a next
//! state outside the grid is not viable), a state is viable while any of its pairs is, until
//! nothing changes. The result is the largest set with that property (the order of pruning
//! does not matter). The measure of a state is the fraction of its angles that are viable.

use super::map::ApexMap;
use super::sweep::{par_map, Progress};
use hopsim_core::flight::{apex_after, touchdown_after};
use hopsim_core::model::{Apex, Failure, Touchdown};
use hopsim_core::stance::StanceModel;
use serde::{Serialize, Serializer};

hopsim_core::choice! {
    /// Which rules define the failure set (default: hopsim's).
    #[derive(Default)]
    pub enum FailureSet: "failure set" {
        /// hopsim's named failures (`stumble`, `fall`, `no_flight`, `bounce_backwards`, ...).
        #[default]
        Hopsim = "hopsim": "hopsim's named failures (stumble, fall, no_flight, bounce_backwards, ...)",
        /// vibly's rules: the body reaches the ground, the forward speed reverses, the foot
        /// would be below the ground at the apex.
        Vibly = "vibly": "vibly's rules: the body reaches the ground, the forward speed reverses, the foot is below the ground at the apex",
    }
}

hopsim_core::choice! {
    /// The failures of vibly's SLIP model.
    pub enum ViblyFailure: "vibly failure" {
        /// With the leg at the angle of attack the foot would be below the ground at the apex
        /// (`y < cos(alpha)`; at equality the touchdown is immediate).
        FootBelowGround = "foot_below_ground": "the foot would be below the ground at the apex",
        /// The body reaches the ground: in stance, or after a lift-off moving down.
        BodyOnGround = "body_on_ground": "the body reaches the ground (in stance, or falling after a lift-off moving down)",
        /// The forward speed reverses.
        SpeedReversal = "speed_reversal": "the forward speed reverses",
    }
}

/// Why a state-action pair fails, in the terms of its failure set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PairFailure {
    /// One of hopsim's failures (also, with vibly's rules, those vibly has no rule for:
    /// `no_lift_off`, `integration_failed`).
    Hopsim(Failure),
    /// One of vibly's failures.
    Vibly(ViblyFailure),
}

impl PairFailure {
    /// The failure's name.
    pub fn name(&self) -> &'static str {
        match self {
            PairFailure::Hopsim(f) => f.name(),
            PairFailure::Vibly(f) => f.name(),
        }
    }

    /// A hopsim failure in the terms of `set`.
    pub fn of(f: Failure, set: FailureSet) -> PairFailure {
        match (set, f) {
            (FailureSet::Hopsim, f) => PairFailure::Hopsim(f),
            (FailureSet::Vibly, Failure::Stumble) => {
                PairFailure::Vibly(ViblyFailure::FootBelowGround)
            }
            (FailureSet::Vibly, Failure::Fall | Failure::NoFlight) => {
                PairFailure::Vibly(ViblyFailure::BodyOnGround)
            }
            (FailureSet::Vibly, Failure::BounceBackwards) => {
                PairFailure::Vibly(ViblyFailure::SpeedReversal)
            }
            (FailureSet::Vibly, f) => PairFailure::Hopsim(f),
        }
    }
}

impl Serialize for PairFailure {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

/// The transition of one state-action pair.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Transition {
    /// The next apex's normalised height `y' / e'` (`None` when the step fails).
    pub next_s: Option<f64>,
    /// Why the step fails.
    pub failure: Option<PairFailure>,
}

impl Transition {
    fn failed(f: PairFailure) -> Transition {
        Transition {
            next_s: None,
            failure: Some(f),
        }
    }
}

/// The step from the apex of normalised height `s` at the map's energy with the angle of
/// attack `alpha` (rad from the vertical, negative allowed) and the map's stiffness. A model
/// that cannot compute the step reports its failure; a non-finite next apex is
/// `integration_failed`.
pub fn transition<M: StanceModel>(
    map: &ApexMap<M>,
    s: f64,
    alpha: f64,
    set: FailureSet,
) -> Transition {
    let e = map.energy();
    let Some(apex) = Apex::at_energy(s * e, e) else {
        return Transition::failed(PairFailure::of(Failure::BounceBackwards, set));
    };
    match step(map, &apex, alpha, set) {
        Ok(next) => Transition {
            next_s: Some(next.height / next.energy()),
            failure: None,
        },
        Err(f) => Transition::failed(f),
    }
}

/// The next apex after `apex` with the angle of attack `alpha` (rad from the vertical,
/// negative allowed) and the map's stiffness, or the failure in the terms of `set`: the step
/// of every viability computation. A non-finite next apex is `integration_failed`.
pub fn step<M: StanceModel>(
    map: &ApexMap<M>,
    apex: &Apex,
    alpha: f64,
    set: FailureSet,
) -> Result<Apex, PairFailure> {
    let fail = |f: Failure| PairFailure::of(f, set);
    let td = match set {
        FailureSet::Hopsim => touchdown_after(apex, alpha).map_err(fail)?,
        FailureSet::Vibly => {
            let drop = apex.height - alpha.cos();
            if drop < 0.0 {
                return Err(fail(Failure::Stumble));
            }
            Touchdown::new(apex.speed, (2.0 * drop).sqrt(), alpha)
        }
    };
    let lo = map.model().stance(map.leg().k, &td).map_err(fail)?;
    let next = apex_after(&lo.state);
    if !(next.height.is_finite() && next.speed.is_finite() && next.energy() > 0.0) {
        return Err(fail(Failure::IntegrationFailed));
    }
    Ok(next)
}

/// The grid of a viability computation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ViabilityGrid {
    /// Normalised apex heights `s = y / e`, ascending, in (0, 1).
    pub s: Vec<f64>,
    /// Angles of attack from the vertical, rad, ascending.
    pub alpha: Vec<f64>,
}

impl ViabilityGrid {
    /// Number of state-action pairs.
    pub fn pairs(&self) -> usize {
        self.s.len() * self.alpha.len()
    }
}

/// The viable set found by pruning.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Kernel {
    /// Per pair (state-major: pair `i * n_alpha + j` is state `i`, angle `j`): viable.
    pub viable_pairs: Vec<bool>,
    /// Per state: viable (some pair of it is).
    pub viable_states: Vec<bool>,
    /// Per state: the fraction of its angles that are viable.
    pub measure: Vec<f64>,
    /// Pruning passes until nothing changed.
    pub iterations: usize,
}

/// The ends `(k, k + 1)` of the grid interval `[s_k, s_k+1)` that `x` falls in (the last
/// interval closed), or `None` outside the grid. A grid of one state has the interval `[s_0,
/// s_0]`.
pub fn interval(s: &[f64], x: f64) -> Option<(usize, usize)> {
    let n = s.len();
    if n == 0 || !(x >= s[0] && x <= s[n - 1]) {
        return None;
    }
    if n == 1 {
        return Some((0, 0));
    }
    let k = (s.partition_point(|&g| g <= x) - 1).min(n - 2);
    Some((k, k + 1))
}

/// Whether the transition `t` stays viable with the viable states `states` (on the grid `s`):
/// it does not fail and both ends of its next state's interval are viable.
pub fn stays_viable(s: &[f64], states: &[bool], t: &Transition) -> bool {
    t.next_s
        .and_then(|x| interval(s, x))
        .is_some_and(|(a, b)| states[a] && states[b])
}

/// The viable set of the transitions `transitions` (state-major, `n_alpha` per state) on the
/// state grid `s`, by iterated pruning from the pairs that do not fail.
pub fn kernel(s: &[f64], n_alpha: usize, transitions: &[Transition]) -> Kernel {
    let n = s.len();
    assert_eq!(transitions.len(), n * n_alpha, "one transition per pair");
    let ends: Vec<Option<[usize; 2]>> = transitions
        .iter()
        .map(|t| t.next_s.and_then(|x| interval(s, x)).map(|(a, b)| [a, b]))
        .collect();
    prune(&ends, n, n_alpha)
}

/// The viable set of `n` states with `n_action` pairs each (state-major) by iterated pruning:
/// pair `p` stays viable while every state of `needs[p]` (the grid points around its next
/// state) is viable; `None` (the step fails or leaves the grid) is never viable. A state is
/// viable while any of its pairs is; its measure is the fraction of its pairs that are.
pub(crate) fn prune<const C: usize>(
    needs: &[Option<[usize; C]>],
    n: usize,
    n_action: usize,
) -> Kernel {
    let mut pairs: Vec<bool> = needs.iter().map(Option::is_some).collect();
    let project = |pairs: &[bool]| -> Vec<bool> {
        (0..n)
            .map(|i| pairs[i * n_action..(i + 1) * n_action].iter().any(|&v| v))
            .collect()
    };
    let mut states = project(&pairs);
    let mut iterations = 0;
    loop {
        iterations += 1;
        let mut changed = false;
        for (p, c) in pairs.iter_mut().zip(needs) {
            if *p && !c.is_some_and(|c| c.iter().all(|&i| states[i])) {
                *p = false;
                changed = true;
            }
        }
        if !changed {
            break;
        }
        states = project(&pairs);
    }
    let measure = (0..n)
        .map(|i| {
            let row = &pairs[i * n_action..(i + 1) * n_action];
            row.iter().filter(|&&v| v).count() as f64 / n_action.max(1) as f64
        })
        .collect();
    Kernel {
        viable_pairs: pairs,
        viable_states: states,
        measure,
        iterations,
    }
}

/// A viability computation: the transitions of every pair and the viable set.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Viability {
    /// The grid.
    pub grid: ViabilityGrid,
    /// The system energy `e` (dimensionless).
    pub energy: f64,
    /// The failure rules.
    pub failure_set: FailureSet,
    /// Per pair, state-major.
    pub transitions: Vec<Transition>,
    /// The viable set.
    pub kernel: Kernel,
}

impl Viability {
    /// The transitions of every angle of the grid from the state `s` (on or off the grid) and
    /// which of them stay viable.
    pub fn row<M: StanceModel>(&self, map: &ApexMap<M>, s: f64) -> Vec<(Transition, bool)> {
        self.grid
            .alpha
            .iter()
            .map(|&a| {
                let t = transition(map, s, a, self.failure_set);
                (
                    t,
                    stays_viable(&self.grid.s, &self.kernel.viable_states, &t),
                )
            })
            .collect()
    }
}

/// The transitions of every pair of `grid` (in parallel; the results do not depend on the
/// number of threads) of the map's model and stiffness at the map's energy, and the viable set.
///
/// ```
/// use hopsim_analysis::apex::viability::{viability, FailureSet, ViabilityGrid};
/// use hopsim_analysis::apex::{linspace, ApexMap};
/// use hopsim_core::reference::seyfarth2002;
/// use hopsim_core::stance::NumericalStance;
///
/// let s = seyfarth2002();
/// let map = ApexMap::new(NumericalStance::default(), s.leg, s.energy());
/// let grid = ViabilityGrid {
///     s: linspace(0.3, 0.7, 21),
///     alpha: linspace(0.2, 0.6, 21),
/// };
/// let v = viability(&map, &grid, FailureSet::Hopsim, &());
/// assert!(v.kernel.viable_pairs.iter().any(|&p| p));
/// ```
pub fn viability<M: StanceModel + Copy>(
    map: &ApexMap<M>,
    grid: &ViabilityGrid,
    set: FailureSet,
    progress: &dyn Progress,
) -> Viability {
    let na = grid.alpha.len();
    let pairs: Vec<(f64, f64)> = grid
        .s
        .iter()
        .flat_map(|&s| grid.alpha.iter().map(move |&a| (s, a)))
        .collect();
    let transitions = par_map(&pairs, |&(s, a)| transition(map, s, a, set), progress);
    let kernel = kernel(&grid.s, na, &transitions);
    Viability {
        grid: grid.clone(),
        energy: map.energy(),
        failure_set: set,
        transitions,
        kernel,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::apex::linspace;
    use hopsim_core::model::{Body, Leg};
    use hopsim_core::stance::{Dynamics, NumericalStance, Stance};

    /// vibly's SLIP demo: 80 kg, l0 1 m, k 8.2 kN/m, apex 0.85 m at 5.5 m/s.
    fn vibly_map(alpha: f64) -> ApexMap<NumericalStance> {
        let body = Body::new(80.0, 1.0);
        let start = Apex {
            height: 0.85,
            speed: body.froude(5.5),
        };
        let leg = Leg {
            k: body.dimensionless_stiffness(8200.0),
            alpha,
        };
        ApexMap::new(NumericalStance::default(), leg, start.energy())
    }

    fn small_grid() -> ViabilityGrid {
        ViabilityGrid {
            s: linspace(0.1, 0.995, 60),
            alpha: linspace(-10f64.to_radians(), 70f64.to_radians(), 41),
        }
    }

    #[test]
    fn intervals_of_the_grid() {
        let s = [0.1, 0.2, 0.3];
        assert_eq!(interval(&s, 0.1), Some((0, 1)));
        assert_eq!(interval(&s, 0.15), Some((0, 1)));
        assert_eq!(interval(&s, 0.2), Some((1, 2)));
        assert_eq!(interval(&s, 0.3), Some((1, 2)));
        assert_eq!(interval(&s, 0.31), None);
        assert_eq!(interval(&s, 0.05), None);
        assert_eq!(interval(&s, f64::NAN), None);
        assert_eq!(interval(&[0.5], 0.5), Some((0, 0)));
    }

    #[test]
    fn pruning_by_hand() {
        // Three states, one angle: 0 -> 0.15 (between 0 and 1), 1 -> 0.25 (1 and 2), 2 fails.
        let s = [0.1, 0.2, 0.3];
        let t = |x: Option<f64>| Transition {
            next_s: x,
            failure: x.is_none().then_some(PairFailure::Hopsim(Failure::Fall)),
        };
        let k = kernel(&s, 1, &[t(Some(0.15)), t(Some(0.25)), t(None)]);
        // State 2 fails, so 1 leads next to a failing state, and then 0 does.
        assert_eq!(k.viable_states, vec![false, false, false]);
        // With 2 -> 0.2 (1 and 2) every state is viable.
        let k = kernel(&s, 1, &[t(Some(0.15)), t(Some(0.25)), t(Some(0.2))]);
        assert_eq!(k.viable_states, vec![true, true, true]);
        assert_eq!(k.measure, vec![1.0, 1.0, 1.0]);
        // Out of the grid is not viable.
        let k = kernel(&s, 1, &[t(Some(0.15)), t(Some(0.25)), t(Some(0.35))]);
        assert_eq!(k.viable_states, vec![false, false, false]);
    }

    #[test]
    fn the_kernel_is_a_fixed_point_of_its_pruning() {
        let map = vibly_map(36f64.to_radians());
        let grid = small_grid();
        let v = viability(&map, &grid, FailureSet::Hopsim, &());
        let k = &v.kernel;
        let na = grid.alpha.len();
        let viable = k.viable_pairs.iter().filter(|&&p| p).count();
        eprintln!(
            "{viable} viable pairs of {}, {} viable states, {} iterations",
            grid.pairs(),
            k.viable_states.iter().filter(|&&x| x).count(),
            k.iterations
        );
        assert!(viable > 0 && viable < grid.pairs());
        for (i, t) in v.transitions.iter().enumerate() {
            // Every viable pair's next state is viable in the interval sense, and every pair
            // whose next state is viable so, and does not fail, is in the set (nothing more
            // would be pruned, nothing was pruned wrongly).
            let stays = stays_viable(&grid.s, &k.viable_states, t);
            assert_eq!(k.viable_pairs[i], stays, "pair {i}: {t:?}");
            if t.failure.is_some() {
                assert!(!k.viable_pairs[i] && t.next_s.is_none());
            }
        }
        for (i, &st) in k.viable_states.iter().enumerate() {
            let row = &k.viable_pairs[i * na..(i + 1) * na];
            assert_eq!(st, row.contains(&true));
            let m = row.iter().filter(|&&p| p).count() as f64 / na as f64;
            assert_eq!(k.measure[i], m);
        }
    }

    #[test]
    fn transitions_are_identical_on_one_and_two_threads() {
        let map = vibly_map(0.6);
        let grid = small_grid();
        let run = |n: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .unwrap()
                .install(|| viability(&map, &grid, FailureSet::Vibly, &()))
        };
        let (a, b) = (run(1), run(2));
        assert_eq!(a, b);
        assert_eq!(
            serde_json::to_string(&a).unwrap(),
            serde_json::to_string(&b).unwrap()
        );
    }

    #[test]
    fn negative_angles_put_the_foot_behind_and_every_model_copes() {
        let map = vibly_map(0.6);
        let e = map.energy();
        // At alpha = 0 (leg vertical) and below, from a high apex: the touchdown height is
        // cos(alpha), the foot behind the hip for alpha < 0.
        let td = Touchdown::new(1.0, 0.5, -0.2);
        let st = td.state();
        assert!(st.x > 0.0, "the mass is ahead of the foot");
        for &d in Dynamics::ALL {
            let model = Stance::new(d, NumericalStance::default());
            let m = ApexMap::new(model, map.leg(), e);
            for a in linspace(-1.5, 1.5, 31) {
                for s in [0.2, 0.5, 0.8, 0.99] {
                    let t = transition(&m, s, a, FailureSet::Hopsim);
                    assert_eq!(t.next_s.is_some(), t.failure.is_none(), "{d} {s} {a}");
                    if let Some(x) = t.next_s {
                        assert!(x.is_finite() && x > 0.0 && x < 1.0, "{d} {s} {a}: {x}");
                    }
                }
            }
        }
        // The numerical stance with the foot behind: the mass stays ahead of the foot, so the
        // leg pushes it forward throughout the stance.
        let apex = Apex::at_energy(0.5 * e, e).unwrap();
        let td = touchdown_after(&apex, -0.1).unwrap();
        let stance = NumericalStance::default();
        let lo = stance.rest_length_return(map.leg().k, &td).unwrap();
        assert!(lo.state.vx > td.vx + 1e-3, "{} vs {}", lo.state.vx, td.vx);
        assert!(lo.state.x > 0.1f64.sin());
        // The transition is that stance's: here the body leaves the ground moving down.
        assert!(lo.state.vy <= 0.0);
        let t = transition(&map, 0.5, -0.1, FailureSet::Hopsim);
        assert_eq!(t.failure, Some(PairFailure::Hopsim(Failure::NoFlight)));
        // Some pairs with the foot behind succeed, and then the next state is the stance's.
        let ok = linspace(0.3, 0.99, 70)
            .into_iter()
            .flat_map(|s| linspace(-0.3, -0.01, 30).into_iter().map(move |a| (s, a)))
            .find(|&(s, a)| transition(&map, s, a, FailureSet::Hopsim).next_s.is_some());
        let (s_ok, a_ok) = ok.expect("a successful step with the foot behind");
        let apex = Apex::at_energy(s_ok * e, e).unwrap();
        let lo = stance
            .stance(map.leg().k, &touchdown_after(&apex, a_ok).unwrap())
            .unwrap();
        let next = apex_after(&lo.state);
        let t = transition(&map, s_ok, a_ok, FailureSet::Hopsim);
        assert_eq!(t.next_s, Some(next.height / next.energy()));
    }

    #[test]
    fn the_two_failure_sets_name_the_same_failures_differently() {
        let map = vibly_map(0.6);
        let low = transition(&map, 0.1, 0.3, FailureSet::Hopsim);
        assert_eq!(low.failure, Some(PairFailure::Hopsim(Failure::Stumble)));
        let low = transition(&map, 0.1, 0.3, FailureSet::Vibly);
        assert_eq!(
            low.failure,
            Some(PairFailure::Vibly(ViblyFailure::FootBelowGround))
        );
        assert_eq!(low.failure.unwrap().name(), "foot_below_ground");
        for f in Failure::ALL {
            let v = PairFailure::of(*f, FailureSet::Vibly);
            let expected = match f {
                Failure::Stumble => "foot_below_ground",
                Failure::Fall | Failure::NoFlight => "body_on_ground",
                Failure::BounceBackwards => "speed_reversal",
                f => f.name(),
            };
            assert_eq!(v.name(), expected);
            assert_eq!(PairFailure::of(*f, FailureSet::Hopsim).name(), f.name());
        }
        // Away from the boundaries the two sets give the same transitions.
        let grid = small_grid();
        let a = viability(&map, &grid, FailureSet::Hopsim, &());
        let b = viability(&map, &grid, FailureSet::Vibly, &());
        for (x, y) in a.transitions.iter().zip(&b.transitions) {
            assert_eq!(x.next_s, y.next_s);
        }
        assert_eq!(a.kernel, b.kernel);
    }
}
