//! The apex return map as an object: a stance model, a leg and a system energy give the 1-D
//! map `P_e(y)` (forward speed rebuilt from the energy), the full-state map on `(Y_a, V_X)`,
//! an iterator of hops, orbits and cobwebs. Every multi-step loop of the crate (runs, orbits,
//! sweeps) goes through [`Hops`].

use super::fixed_point::{self, FixedPointOptions, FixedPointSearch};
use crate::flight::apex_after;
use crate::leg::{FlightState, LegPolicy, Placement};
use crate::model::{Apex, Failure, Leg, State, Touchdown};
use crate::stance::{LiftOff, StanceModel};

/// One apex-to-apex map: the touchdown, the stance and the next apex.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hop {
    /// The touchdown that follows the apex.
    pub touchdown: Touchdown,
    /// The stance that follows the touchdown.
    pub lift_off: LiftOff,
    /// The apex after the lift-off.
    pub apex: Apex,
    /// Deadbeat placement: whether the touchdown angle reached the target apex (see
    /// [`Placement::target_reached`]); `None` for the other policies.
    pub target_reached: Option<bool>,
}

/// The apex map of a stance model with a leg at a system energy.
///
/// ```
/// use hopsim_core::apex::ApexMap;
/// use hopsim_core::model::{Apex, Leg};
/// use hopsim_core::stance::NumericalStance;
///
/// // Seyfarth et al. (2002): K = 25.48, alpha = 22 deg from vertical, apex 1 m at 5 m/s.
/// let start = Apex { height: 1.0, speed: 5.0 / 9.81f64.sqrt() };
/// let leg = Leg { k: 25.484, alpha: 22f64.to_radians() };
/// let map = ApexMap::new(NumericalStance::default(), leg, start.energy());
/// let y1 = map.next_height(1.0).unwrap();
/// assert!((y1 - map.next_apex(&start).unwrap().height).abs() < 1e-13);
/// let stable = map.fixed_points(&Default::default());
/// assert!(stable.fixed_points.iter().any(|p| p.stable && (p.apex_height - 0.9403).abs() < 1e-4));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ApexMap<M> {
    model: M,
    leg: Leg,
    energy: f64,
    policy: LegPolicy,
}

impl<M: StanceModel> ApexMap<M> {
    /// The map of `model` in its map configuration ([`StanceModel::for_maps`]: only the
    /// lift-off state is computed precisely), with `leg`, on the energy level `energy`, and
    /// the fixed leg-placement policy (see [`ApexMap::with_policy`]).
    #[inline]
    pub fn new(model: M, leg: Leg, energy: f64) -> Self {
        Self {
            model: model.for_maps(),
            leg,
            energy,
            policy: LegPolicy::Fixed,
        }
    }

    /// The same map with the leg-placement policy `policy` (the leg's `alpha` is its angle at
    /// the apex).
    #[inline]
    pub fn with_policy(self, policy: LegPolicy) -> Self {
        Self { policy, ..self }
    }

    /// The leg-placement policy.
    #[inline]
    pub fn policy(&self) -> LegPolicy {
        self.policy
    }

    /// The map of `model` exactly as configured, for runs that record every stance measure
    /// (the largest compression, say). `energy` is used by the 1-D map only.
    #[inline]
    pub fn with_model_as_given(model: M, leg: Leg, energy: f64) -> Self {
        Self {
            model,
            leg,
            energy,
            policy: LegPolicy::Fixed,
        }
    }

    /// The stance model.
    #[inline]
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The leg.
    #[inline]
    pub fn leg(&self) -> Leg {
        self.leg
    }

    /// The system energy `e` of the 1-D map.
    #[inline]
    pub fn energy(&self) -> f64 {
        self.energy
    }

    /// The same map on another energy level.
    #[inline]
    pub fn at_energy(&self, energy: f64) -> Self
    where
        M: Copy,
    {
        Self { energy, ..*self }
    }

    /// The same map with another leg.
    #[inline]
    pub fn with_leg(&self, leg: Leg) -> Self
    where
        M: Copy,
    {
        Self { leg, ..*self }
    }

    /// The apex heights on which `P_e` can be defined: `(cos(alpha), e)`, above the touchdown
    /// height and with forward speed left (`(0, e)` for the deadbeat policy, which may choose
    /// any angle; see [`LegPolicy::lowest_apex`]). `None` when that interval is empty.
    #[inline]
    pub fn range(&self) -> Option<(f64, f64)> {
        match self.policy {
            LegPolicy::Deadbeat { .. } => (0.0 < self.energy).then_some((0.0, self.energy)),
            _ => admissible_range(self.leg.alpha, self.energy),
        }
    }

    /// The touchdown that the leg-placement policy gives after `apex` (no previous step).
    #[inline]
    pub fn place(&self, apex: &Apex) -> Result<Placement, Failure> {
        self.place_after(apex, None)
    }

    /// The touchdown that the leg-placement policy gives after `apex`, the previous step
    /// having touched down with `previous`.
    #[inline]
    pub fn place_after(
        &self,
        apex: &Apex,
        previous: Option<&Touchdown>,
    ) -> Result<Placement, Failure> {
        self.policy
            .place(&self.model, self.leg, &FlightState { apex, previous })
    }

    /// One apex-to-apex map from `apex`: touchdown, stance, next apex.
    #[inline]
    pub fn hop(&self, apex: &Apex) -> Result<Hop, Failure> {
        let placed = self.place(apex)?;
        let lift_off = self.model.stance(self.leg.k, &placed.touchdown)?;
        Ok(Hop {
            touchdown: placed.touchdown,
            lift_off,
            apex: apex_after(&lift_off.state),
            target_reached: placed.target_reached,
        })
    }

    /// The full-state map `(Y_a, V_X) -> (Y_a', V_X')`. Multi-step iteration must use this one
    /// (or [`ApexMap::hops`]).
    #[inline]
    pub fn next_apex(&self, apex: &Apex) -> Result<Apex, Failure> {
        Ok(self.hop(apex)?.apex)
    }

    /// `P_e(y)`: the next apex height from the apex at height `y` on the energy level `e`
    /// (`V_X = sqrt(2 (e - y))`). An apex without forward speed (`y >= e`) is
    /// `bounce_backwards`; one at or below the touchdown height is `stumble`. The next apex
    /// is taken from the lift-off state, so with an approximate stance that does not conserve
    /// energy it may lie on another energy level.
    #[inline]
    pub fn next_height(&self, y: f64) -> Result<f64, Failure> {
        let apex = Apex::at_energy(y, self.energy).ok_or(Failure::BounceBackwards)?;
        Ok(self.next_apex(&apex)?.height)
    }

    /// [`next_height`](Self::next_height) at each of `ys`, in their order, with the stances
    /// computed together ([`StanceModel::stances`]); the same results as one by one.
    #[inline]
    pub fn next_heights(&self, ys: &[f64]) -> Vec<Result<f64, Failure>> {
        let mut out = Vec::with_capacity(ys.len());
        let mut items = Vec::with_capacity(ys.len());
        for &y in ys {
            let td = Apex::at_energy(y, self.energy)
                .ok_or(Failure::BounceBackwards)
                .and_then(|apex| self.place(&apex).map(|p| p.touchdown));
            match td {
                Ok(td) => {
                    items.push((self.leg.k, td));
                    // A placeholder until the stances are done.
                    out.push(Ok(f64::NAN));
                }
                Err(f) => out.push(Err(f)),
            }
        }
        let mut stances = self.model.stances(&items).into_iter();
        for r in out.iter_mut().filter(|r| r.is_ok()) {
            let lo = stances.next().expect("one stance per touchdown");
            *r = lo.map(|lo| apex_after(&lo.state).height);
        }
        out
    }

    /// [`survived_steps`](Self::survived_steps) of each of `maps` from `start`, in their
    /// order, with the stances of each round of steps computed together
    /// ([`StanceModel::stances`]); the same results as one by one. The maps are those of one
    /// stance model with other legs (as in a sweep): the first map's model computes every
    /// stance.
    #[inline]
    pub fn survived_steps_many(
        maps: &[ApexMap<M>],
        start: Apex,
        max_steps: usize,
    ) -> Vec<(usize, Option<Failure>)> {
        let mut out: Vec<(usize, Option<Failure>)> = vec![(0, None); maps.len()];
        let mut apexes = vec![start; maps.len()];
        let mut alive: Vec<usize> = (0..maps.len()).collect();
        let Some(model) = maps.first().map(|m| &m.model) else {
            return out;
        };
        let mut items = Vec::with_capacity(maps.len());
        let mut stepping = Vec::with_capacity(maps.len());
        for _ in 0..max_steps {
            items.clear();
            stepping.clear();
            for &i in &alive {
                match maps[i].place(&apexes[i]).map(|p| p.touchdown) {
                    Ok(td) => {
                        items.push((maps[i].leg.k, td));
                        stepping.push(i);
                    }
                    Err(f) => out[i].1 = Some(f),
                }
            }
            if items.is_empty() {
                break;
            }
            alive.clear();
            for (&i, lo) in stepping.iter().zip(model.stances(&items)) {
                match lo {
                    Ok(lo) => {
                        apexes[i] = apex_after(&lo.state);
                        out[i].0 += 1;
                        alive.push(i);
                    }
                    Err(f) => out[i].1 = Some(f),
                }
            }
        }
        out
    }

    /// The hops from `start`, one per apex-to-apex map, ending after the first failure.
    #[inline]
    pub fn hops(&self, start: Apex) -> Hops<'_, M> {
        Hops {
            map: self,
            apex: start,
            ended: false,
            pending: None,
            previous: None,
        }
    }

    /// The apexes of at most `steps` hops from `start` (the iterates of a cobweb).
    #[inline]
    pub fn orbit(&self, start: Apex, steps: usize) -> Orbit {
        let mut apexes = Vec::with_capacity(steps + 1);
        apexes.push(start);
        let mut failure = None;
        for hop in self.hops(start).take(steps) {
            match hop {
                Ok(h) => apexes.push(h.apex),
                Err(f) => failure = Some(f),
            }
        }
        Orbit { apexes, failure }
    }

    /// Apex-to-apex maps completed from `start` (at most `max_steps`), and the failure that
    /// ended the run (`None` if it survived).
    #[inline]
    pub fn survived_steps(&self, start: Apex, max_steps: usize) -> (usize, Option<Failure>) {
        let mut done = 0;
        for hop in self.hops(start).take(max_steps) {
            if let Err(f) = hop {
                return (done, Some(f));
            }
            done += 1;
        }
        (done, None)
    }

    /// The fixed points of `P_e` on the admissible range (see [`fixed_point::search`]).
    #[inline]
    pub fn fixed_points(&self, opts: &FixedPointOptions) -> FixedPointSearch {
        fixed_point::search(self, opts)
    }
}

/// The hops of a multi-step run: each item is one apex-to-apex map, or the failure that ends
/// the run (the last item). [`Hops::next_sampled`] also returns states inside the stance.
#[derive(Debug, Clone)]
pub struct Hops<'a, M> {
    map: &'a ApexMap<M>,
    apex: Apex,
    ended: bool,
    /// The placement of the next hop, once asked for.
    pending: Option<Result<Placement, Failure>>,
    /// The touchdown of the last hop.
    previous: Option<Touchdown>,
}

impl<M: StanceModel> Hops<'_, M> {
    /// The apex the next hop starts from.
    #[inline]
    pub fn apex(&self) -> Apex {
        self.apex
    }

    /// The ground changes by `dy` (units of `l0`, positive up) at the next touchdown: the apex
    /// the next hop starts from is `dy` lower above the new ground.
    #[inline]
    pub fn change_ground(&mut self, dy: f64) {
        self.apex.height -= dy;
        self.pending = None;
    }

    /// The touchdown the next hop will start with (the policy's placement after the current
    /// apex), computed once.
    #[inline]
    pub fn placement(&mut self) -> Result<Placement, Failure> {
        let (map, apex, previous) = (self.map, self.apex, self.previous);
        *self
            .pending
            .get_or_insert_with(|| map.place_after(&apex, previous.as_ref()))
    }

    /// The next hop with the stance's states at `times(duration)` since touchdown.
    #[inline]
    pub fn next_sampled(
        &mut self,
        times: &dyn Fn(f64) -> Vec<f64>,
    ) -> Option<Result<(Hop, Vec<State>), Failure>> {
        let (model, k) = (&self.map.model, self.map.leg.k);
        self.advance(|td| model.stance_sampled(k, td, times))
    }

    /// [`next_sampled`](Self::next_sampled) with the leg force at each state
    /// ([`StanceModel::stance_traced`]).
    #[inline]
    pub fn next_traced(
        &mut self,
        times: &dyn Fn(f64) -> Vec<f64>,
    ) -> Option<Result<(Hop, crate::stance::force::Trace), Failure>> {
        let (model, k) = (&self.map.model, self.map.leg.k);
        self.advance(|td| model.stance_traced(k, td, times))
    }

    #[inline]
    fn advance<T>(
        &mut self,
        stance: impl FnOnce(&Touchdown) -> Result<(LiftOff, T), Failure>,
    ) -> Option<Result<(Hop, T), Failure>> {
        if self.ended {
            return None;
        }
        let placed = match self.pending.take() {
            Some(p) => p,
            None => self.map.place_after(&self.apex, self.previous.as_ref()),
        };
        let step = placed.and_then(|placed| {
            let (lift_off, extra) = stance(&placed.touchdown)?;
            let hop = Hop {
                touchdown: placed.touchdown,
                lift_off,
                apex: apex_after(&lift_off.state),
                target_reached: placed.target_reached,
            };
            Ok((hop, extra))
        });
        match &step {
            Ok((hop, _)) => {
                self.apex = hop.apex;
                self.previous = Some(hop.touchdown);
            }
            Err(_) => self.ended = true,
        }
        Some(step)
    }
}

impl<M: StanceModel> Iterator for Hops<'_, M> {
    type Item = Result<Hop, Failure>;

    #[inline]
    fn next(&mut self) -> Option<Self::Item> {
        let (model, k) = (&self.map.model, self.map.leg.k);
        self.advance(|td| Ok((model.stance(k, td)?, ())))
            .map(|r| r.map(|(hop, ())| hop))
    }
}

/// The apex heights on which `P_e` can be defined at energy `e`: `(cos(alpha), e)`, above the
/// touchdown height and with forward speed left. `None` when that interval is empty.
#[inline]
pub fn admissible_range(alpha: f64, e: f64) -> Option<(f64, f64)> {
    let lo = alpha.cos();
    (lo < e).then_some((lo, e))
}

/// The apexes of a multi-step run with the full-state map: `apexes[0]` is the start, then one
/// apex per completed step (at most `steps`), and the failure that ended the run early.
#[derive(Debug, Clone, PartialEq)]
pub struct Orbit {
    /// The start apex and one apex per completed step.
    pub apexes: Vec<Apex>,
    /// The failure that ended the run early, if any.
    pub failure: Option<Failure>,
}

impl Orbit {
    /// The apex heights, start included.
    #[inline]
    pub fn heights(&self) -> Vec<f64> {
        self.apexes.iter().map(|a| a.height).collect()
    }
}

/// The staircase of a cobweb diagram through the iterates `y_0, y_1, ...`: from `(y_0, y_0)`
/// on the diagonal up (or down) to the map at `(y_0, y_1)`, across to the diagonal at
/// `(y_1, y_1)`, to `(y_1, y_2)`, and so on. Empty for no iterates.
#[inline]
pub fn cobweb(heights: &[f64]) -> Vec<(f64, f64)> {
    let mut pts = Vec::with_capacity(2 * heights.len());
    if let Some(&y0) = heights.first() {
        pts.push((y0, y0));
    }
    for w in heights.windows(2) {
        pts.push((w[0], w[1]));
        pts.push((w[1], w[1]));
    }
    pts
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{alpha_from_horizontal_deg, Body};
    use crate::stance::NumericalStance;

    fn seyfarth() -> (Leg, Apex) {
        let body = Body::new(80.0, 1.0);
        let leg = Leg {
            k: body.dimensionless_stiffness(20_000.0),
            alpha: alpha_from_horizontal_deg(68.0),
        };
        let start = Apex {
            height: 1.0,
            speed: body.froude(5.0),
        };
        (leg, start)
    }

    #[test]
    fn one_d_map_agrees_with_the_full_map_on_the_energy_level() {
        let (leg, start) = seyfarth();
        let e = start.energy();
        let map = ApexMap::new(NumericalStance::default(), leg, e);
        let y1 = map.next_height(1.0).unwrap();
        let a1 = map.next_apex(&start).unwrap();
        assert!((y1 - a1.height).abs() < 1e-13);
        // Energy is conserved by the numerical stance: the next apex is on the same level.
        assert!((a1.energy() - e).abs() < 1e-9);
        assert_eq!(map.next_height(0.9), Err(Failure::Stumble));
        assert_eq!(map.next_height(e + 0.1), Err(Failure::BounceBackwards));
        assert_eq!(map.range(), Some((leg.alpha.cos(), e)));
        assert_eq!(admissible_range(0.1, 0.5), None);
    }

    #[test]
    fn the_map_applies_the_map_configuration_once() {
        let (leg, start) = seyfarth();
        let map = ApexMap::new(NumericalStance::default(), leg, start.energy());
        assert!(!map.model().locate_max_compression);
        let exact = ApexMap::with_model_as_given(NumericalStance::default(), leg, 0.0);
        assert!(exact.model().locate_max_compression);
        // The lift-off does not depend on it, bit for bit.
        assert_eq!(
            map.next_apex(&start).unwrap(),
            exact.next_apex(&start).unwrap()
        );
    }

    #[test]
    fn hops_follow_the_full_map_and_stop_after_a_failure() {
        let (leg, start) = seyfarth();
        let map = ApexMap::new(NumericalStance::default(), leg, start.energy());
        let o = map.orbit(start, 5);
        assert_eq!(o.apexes.len(), 6);
        assert_eq!(o.failure, None);
        assert_eq!(o.apexes[0], start);
        for w in o.apexes.windows(2) {
            assert_eq!(map.next_apex(&w[0]).unwrap(), w[1]);
        }
        assert_eq!(map.survived_steps(start, 5), (5, None));
        // Too low to place the leg: no step, and the iterator ends after the failure.
        let low = Apex {
            height: 0.5,
            speed: 1.0,
        };
        let o = map.orbit(low, 5);
        assert_eq!(o.heights(), vec![0.5]);
        assert_eq!(o.failure, Some(Failure::Stumble));
        let mut hops = map.hops(low);
        assert_eq!(hops.next().map(|h| h.err()), Some(Some(Failure::Stumble)));
        assert!(hops.next().is_none());
        assert_eq!(map.survived_steps(low, 5), (0, Some(Failure::Stumble)));
    }

    #[test]
    fn sampled_hops_are_the_same_hops() {
        let (leg, start) = seyfarth();
        let map = ApexMap::with_model_as_given(NumericalStance::default(), leg, start.energy());
        let mut plain = map.hops(start);
        let mut sampled = map.hops(start);
        for _ in 0..3 {
            let a = plain.next().unwrap().unwrap();
            let (b, states) = sampled
                .next_sampled(&|d| vec![0.0, 0.5 * d])
                .unwrap()
                .unwrap();
            assert_eq!(a, b);
            assert_eq!(states.len(), 2);
            assert!((states[0].leg_length() - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn maps_computed_together_are_the_maps_one_by_one() {
        // Bit for bit (Debug prints every float exactly), for every dynamics, over heights
        // that fail in several ways and legs that survive or fail after a few steps.
        let (leg, start) = seyfarth();
        let e = start.energy();
        let ys: Vec<f64> = (0..41).map(|i| 0.85 + 0.04 * i as f64).collect();
        for &d in crate::stance::Dynamics::ALL {
            let model = crate::stance::Stance::new(d, NumericalStance::default());
            let map = ApexMap::new(model, leg, e);
            let one: Vec<_> = ys.iter().map(|&y| map.next_height(y)).collect();
            assert_eq!(
                format!("{:?}", map.next_heights(&ys)),
                format!("{one:?}"),
                "{d}"
            );
            let maps: Vec<_> = (0..13)
                .map(|i| {
                    map.with_leg(Leg {
                        k: 8.0 + 3.0 * i as f64,
                        alpha: leg.alpha + 0.01 * (i as f64 - 6.0),
                    })
                })
                .collect();
            let many = ApexMap::survived_steps_many(&maps, start, 24);
            let one: Vec<_> = maps.iter().map(|m| m.survived_steps(start, 24)).collect();
            assert_eq!(many, one, "{d}");
            if d.integrates() {
                assert!(one.iter().any(|r| r.0 == 24) && one.iter().any(|r| r.0 < 24));
                let failed = map.next_heights(&ys).iter().filter(|r| r.is_err()).count();
                assert!(failed >= 3, "{failed}");
            }
        }
        assert!(ApexMap::<NumericalStance>::survived_steps_many(&[], start, 24).is_empty());
    }

    #[test]
    fn cobweb_is_a_staircase_between_map_and_diagonal() {
        assert!(cobweb(&[]).is_empty());
        assert_eq!(cobweb(&[1.0]), vec![(1.0, 1.0)]);
        assert_eq!(
            cobweb(&[1.0, 0.9, 0.95]),
            vec![
                (1.0, 1.0),
                (1.0, 0.9),
                (0.9, 0.9),
                (0.9, 0.95),
                (0.95, 0.95)
            ]
        );
    }
}
