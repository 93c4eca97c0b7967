//! The apex return map: the 1-D map `P_e(y)` at fixed system energy `e` (forward speed rebuilt
//! from the energy) and the full-state map on `(Y_a, V_X)` (which is [`crate::sim::hop`]).

use crate::model::Apex;
use crate::sim::{hop, Leg};
use crate::stance::{Failure, StanceModel};

/// `P_e(y)`: the next apex height from the apex at height `y` on the energy level `e`
/// (`V_X = sqrt(2 (e - y))`), with stiffness `k` and angle of attack `alpha` (from vertical,
/// rad). An apex without forward speed (`y >= e`) is `bounce_backwards`; one at or below the
/// touchdown height is `stumble`. The next apex is taken from the lift-off state, so with an
/// approximate stance that does not conserve energy it may lie on another energy level.
pub fn return_map<M: StanceModel + ?Sized>(
    model: &M,
    k: f64,
    alpha: f64,
    e: f64,
    y: f64,
) -> Result<f64, Failure> {
    let apex = Apex::at_energy(y, e).ok_or(Failure::BounceBackwards)?;
    Ok(hop(model, Leg { k, alpha }, &apex)?.apex.height)
}

/// The full-state apex map `(Y_a, V_X) -> (Y_a', V_X')`; the same as [`crate::sim::hop`]
/// without the touchdown and lift-off details. Multi-step iteration must use this one.
pub fn full_map<M: StanceModel + ?Sized>(
    model: &M,
    leg: Leg,
    apex: &Apex,
) -> Result<Apex, Failure> {
    Ok(hop(model, leg, apex)?.apex)
}

/// The apex heights on which `P_e` can be defined at energy `e`: `(cos(alpha), e)`, above the
/// touchdown height and with forward speed left. `None` when that interval is empty.
pub fn admissible_range(alpha: f64, e: f64) -> Option<(f64, f64)> {
    let lo = alpha.cos();
    (lo < e).then_some((lo, e))
}

/// The apexes of a multi-step run with the full-state map: `apexes[0]` is the start, then one
/// apex per completed step (at most `steps`), and the failure that ended the run early.
#[derive(Debug, Clone, PartialEq)]
pub struct Orbit {
    pub apexes: Vec<Apex>,
    pub failure: Option<Failure>,
}

impl Orbit {
    /// The apex heights, start included.
    pub fn heights(&self) -> Vec<f64> {
        self.apexes.iter().map(|a| a.height).collect()
    }
}

/// Iterates [`full_map`] from `start` for at most `steps` steps (the iterates of a cobweb).
pub fn orbit<M: StanceModel + ?Sized>(model: &M, leg: Leg, start: Apex, steps: usize) -> Orbit {
    let mut apexes = Vec::with_capacity(steps + 1);
    apexes.push(start);
    let mut failure = None;
    for _ in 0..steps {
        let last = apexes[apexes.len() - 1];
        match full_map(model, leg, &last) {
            Ok(next) => apexes.push(next),
            Err(f) => {
                failure = Some(f);
                break;
            }
        }
    }
    Orbit { apexes, failure }
}

/// The staircase of a cobweb diagram through the iterates `y_0, y_1, ...`: from `(y_0, y_0)`
/// on the diagonal up (or down) to the map at `(y_0, y_1)`, across to the diagonal at
/// `(y_1, y_1)`, to `(y_1, y_2)`, and so on. Empty for no iterates.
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

    #[test]
    fn one_d_map_agrees_with_the_full_map_on_the_energy_level() {
        let body = Body::new(80.0, 1.0);
        let k = body.dimensionless_stiffness(20_000.0);
        let alpha = alpha_from_horizontal_deg(68.0);
        let start = Apex {
            height: 1.0,
            speed: body.froude(5.0),
        };
        let e = start.energy();
        let s = NumericalStance::default().for_maps();
        let y1 = return_map(&s, k, alpha, e, 1.0).unwrap();
        let a1 = full_map(&s, Leg { k, alpha }, &start).unwrap();
        assert!((y1 - a1.height).abs() < 1e-13);
        // Energy is conserved by the numerical stance: the next apex is on the same level.
        assert!((a1.energy() - e).abs() < 1e-9);
        assert_eq!(return_map(&s, k, alpha, e, 0.9), Err(Failure::Stumble));
        assert_eq!(
            return_map(&s, k, alpha, e, e + 0.1),
            Err(Failure::BounceBackwards)
        );
        let (lo, hi) = admissible_range(alpha, e).unwrap();
        assert_eq!((lo, hi), (alpha.cos(), e));
        assert_eq!(admissible_range(0.1, 0.5), None);
    }

    #[test]
    fn orbit_follows_the_full_map_and_stops_at_a_failure() {
        let body = Body::new(80.0, 1.0);
        let k = body.dimensionless_stiffness(20_000.0);
        let alpha = alpha_from_horizontal_deg(68.0);
        let leg = Leg { k, alpha };
        let start = Apex {
            height: 1.0,
            speed: body.froude(5.0),
        };
        let s = NumericalStance::default().for_maps();
        let o = orbit(&s, leg, start, 5);
        assert_eq!(o.apexes.len(), 6);
        assert_eq!(o.failure, None);
        assert_eq!(o.apexes[0], start);
        for w in o.apexes.windows(2) {
            assert_eq!(full_map(&s, leg, &w[0]).unwrap(), w[1]);
        }
        // Too low to place the leg: no step.
        let low = Apex {
            height: 0.5,
            speed: 1.0,
        };
        let o = orbit(&s, leg, low, 5);
        assert_eq!(o.heights(), vec![0.5]);
        assert_eq!(o.failure, Some(Failure::Stumble));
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
