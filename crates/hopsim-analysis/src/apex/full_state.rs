//! Fixed points of the full-state apex map `(Y_a, V_X) -> (Y_a', V_X')` ([`ApexMap::next_apex`])
//! and their stability by the eigenvalues of its Jacobian: the 2-D view that models which do
//! not conserve energy (approximate, geyer) need, where the next apex may lie on another energy
//! level.
//!
//! Newton's method on `F(a) = N(a) - a` starts from the fixed points of the 1-D map `P_e` at the
//! map's energy (on the energy level `e`, at `V_X = sqrt(2 (e - y*))`). The Jacobian `J` of `N`
//! is a central difference (Richardson-extrapolated from steps `h` and `h/2`) with an error
//! estimate; the Newton step solves `(J - I) d = -F` by a singular-value decomposition that
//! drops the singular values below the Jacobian's error (an energy-conserving stance has a
//! whole curve of fixed points, one per energy level, and `J - I` is singular along it), with
//! a backtracking line search. The eigenvalues are nalgebra's `complex_eigenvalues` of `J`.
//!
//! With an energy-conserving stance (numerical, asymptotic) one eigenvalue is 1 (a change of
//! energy is neither damped nor amplified) and the other is the slope `P_e'(y*)` of the 1-D map
//! (in the coordinates `(y, e)` the Jacobian is triangular with diagonal `P_e'`, 1). An
//! eigenvalue within its error of 1 is *neutral*; a fixed point is stable when every other
//! eigenvalue has `|lambda| < 1`, so that for those models the rule is the 1-D one.

use super::fixed_point::FixedPointOptions;
use super::map::ApexMap;
use hopsim_core::model::Apex;
use hopsim_core::stance::StanceModel;
use nalgebra::{Matrix2, Vector2};
use serde::Serialize;

/// Settings of the full-state search.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FullStateOptions {
    /// The 1-D fixed-point search whose fixed points start Newton's method.
    pub seed_search: FixedPointOptions,
    /// Largest step `h` of the Jacobian's differences (default 1e-4), shrunk to 2 % of the
    /// distance to the touchdown height (in `Y_a`) and of the speed (in `V_X`).
    pub step: f64,
    /// Assumed absolute error of one evaluation of the map (default 1e-11); enters the
    /// Jacobian's error as `3 noise / h`.
    pub map_noise: f64,
    /// Newton stops when `|N(a) - a| <= tolerance (1 + |J - I|)` (max norms; default 1e-10).
    pub tolerance: f64,
    /// Largest number of Newton iterations (default 40).
    pub max_iterations: usize,
    /// Smallest tolerance of "an eigenvalue is 1" (default 1e-6): the tolerance is the larger
    /// of this and ten times the Jacobian's error estimate.
    pub neutral_tolerance: f64,
}

impl Default for FullStateOptions {
    fn default() -> Self {
        FullStateOptions {
            seed_search: FixedPointOptions::default(),
            step: 1e-4,
            map_noise: 1e-11,
            tolerance: 1e-10,
            max_iterations: 40,
            neutral_tolerance: 1e-6,
        }
    }
}

/// A fixed point of the full-state map and its stability.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FullStateFixedPoint {
    /// The apex (dimensionless height and forward speed).
    pub apex: Apex,
    /// The Jacobian of the map at the fixed point, rows `(Y_a', V_X')`, columns `(Y_a, V_X)`.
    pub jacobian: [[f64; 2]; 2],
    /// Error estimate of the Jacobian's entries (the largest).
    pub jacobian_error: f64,
    /// The eigenvalues as `[re, im]`, largest modulus first.
    pub eigenvalues: [[f64; 2]; 2],
    /// Which eigenvalue is neutral (within its tolerance of 1), if one is.
    pub neutral: Option<usize>,
    /// The largest modulus of the eigenvalues that are not neutral (0 when both are).
    pub spectral_radius: f64,
    /// Every eigenvalue that is not neutral has modulus below 1 (and one is not neutral).
    pub stable: bool,
    /// `|N(a) - a|` (max norm) at the returned point.
    pub residual: f64,
    /// Newton iterations taken.
    pub iterations: usize,
}

/// Everything one full-state search finds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FullStateSearch {
    /// The fixed points, increasing in height.
    pub fixed_points: Vec<FullStateFixedPoint>,
    /// Evaluations of the map (1-D search included).
    pub evaluations: usize,
}

impl FullStateSearch {
    /// The stable fixed point closest to `apex` (in the plane of height and speed).
    pub fn stable_nearest(&self, apex: &Apex) -> Option<&FullStateFixedPoint> {
        let d = |p: &FullStateFixedPoint| {
            (p.apex.height - apex.height).hypot(p.apex.speed - apex.speed)
        };
        self.fixed_points
            .iter()
            .filter(|p| p.stable)
            .min_by(|a, b| d(a).total_cmp(&d(b)))
    }
}

/// Steps of the orbit from a start apex whose end seeds Newton's method ([`search_from`]).
pub const ORBIT_SEED_STEPS: usize = 30;

/// Counts the evaluations of the full-state map.
struct Counted<'a, M> {
    map: &'a ApexMap<M>,
    evaluations: usize,
}

impl<M: StanceModel> Counted<'_, M> {
    fn n(&mut self, a: Vector2<f64>) -> Option<Vector2<f64>> {
        self.evaluations += 1;
        let next = self
            .map
            .next_apex(&Apex {
                height: a[0],
                speed: a[1],
            })
            .ok()?;
        Some(Vector2::new(next.height, next.speed))
    }

    /// The Jacobian of the map at `a` and the error estimate of its entries.
    fn jacobian(
        &mut self,
        a: Vector2<f64>,
        opts: &FullStateOptions,
    ) -> Option<(Matrix2<f64>, f64)> {
        let lo = self.map.leg().alpha.cos();
        let mut hs = [
            opts.step.min(0.02 * (a[0] - lo)),
            opts.step.min(0.02 * a[1]),
        ];
        if !(hs[0] > 0.0 && hs[1] > 0.0) {
            return None;
        }
        let mut j = Matrix2::zeros();
        let mut err = 0.0f64;
        for (col, h) in hs.iter_mut().enumerate() {
            let mut done = false;
            for _ in 0..6 {
                let e = Vector2::from_fn(|i, _| if i == col { 1.0 } else { 0.0 });
                let vals = (|| {
                    Some([
                        self.n(a + *h * e)?,
                        self.n(a - *h * e)?,
                        self.n(a + 0.5 * *h * e)?,
                        self.n(a - 0.5 * *h * e)?,
                    ])
                })();
                if let Some([p, m, p2, m2]) = vals {
                    let d1 = (p - m) / (2.0 * *h);
                    let d2 = (p2 - m2) / *h;
                    j.set_column(col, &((4.0 * d2 - d1) / 3.0));
                    err = err.max((d2 - d1).amax() / 3.0 + 3.0 * opts.map_noise / *h);
                    done = true;
                    break;
                }
                *h /= 8.0;
            }
            if !done {
                return None;
            }
        }
        Some((j, err))
    }
}

/// Newton's method for a fixed point of the full-state map from `seed`; `None` when it does
/// not converge or the map is undefined on the way.
pub fn newton<M: StanceModel>(
    map: &ApexMap<M>,
    seed: Apex,
    opts: &FullStateOptions,
) -> (Option<FullStateFixedPoint>, usize) {
    let mut c = Counted {
        map,
        evaluations: 0,
    };
    let r = newton_counted(&mut c, seed, opts);
    (r, c.evaluations)
}

fn newton_counted<M: StanceModel>(
    c: &mut Counted<'_, M>,
    seed: Apex,
    opts: &FullStateOptions,
) -> Option<FullStateFixedPoint> {
    let mut a = Vector2::new(seed.height, seed.speed);
    let mut f = c.n(a)? - a;
    for it in 0..=opts.max_iterations {
        let (j, err) = c.jacobian(a, opts)?;
        let jf = j - Matrix2::identity();
        let tol = opts.tolerance * (1.0 + jf.amax());
        if f.amax() <= tol {
            return Some(assess(a, f.amax(), j, err, it, opts));
        }
        if it == opts.max_iterations {
            break;
        }
        let svd = jf.svd(true, true);
        let step = svd.solve(&(-f), 10.0 * err + 1e-14).ok()?;
        // Backtracking: accept the first fraction of the step that lowers the residual.
        let mut lambda = 1.0;
        let mut accepted = false;
        for _ in 0..12 {
            let trial = a + lambda * step;
            if let Some(nt) = c.n(trial) {
                let ft = nt - trial;
                if ft.amax() < f.amax() {
                    a = trial;
                    f = ft;
                    accepted = true;
                    break;
                }
            }
            lambda *= 0.5;
        }
        if !accepted {
            return None;
        }
    }
    None
}

/// The eigenvalues and stability of the fixed point `a` with Jacobian `j`.
fn assess(
    a: Vector2<f64>,
    residual: f64,
    j: Matrix2<f64>,
    err: f64,
    iterations: usize,
    opts: &FullStateOptions,
) -> FullStateFixedPoint {
    let ev = j.complex_eigenvalues();
    let mut eig = [[ev[0].re, ev[0].im], [ev[1].re, ev[1].im]];
    let modulus = |e: &[f64; 2]| e[0].hypot(e[1]);
    eig.sort_by(|x, y| {
        modulus(y)
            .total_cmp(&modulus(x))
            .then(y[0].total_cmp(&x[0]))
            .then(y[1].total_cmp(&x[1]))
    });
    let tol = opts.neutral_tolerance.max(10.0 * err);
    let neutral = (0..2)
        .filter(|&i| (eig[i][0] - 1.0).hypot(eig[i][1]) <= tol)
        .min_by(|&x, &y| {
            let d = |i: usize| (eig[i][0] - 1.0).hypot(eig[i][1]);
            d(x).total_cmp(&d(y))
        });
    let others: Vec<f64> = (0..2)
        .filter(|&i| Some(i) != neutral)
        .map(|i| modulus(&eig[i]))
        .collect();
    let spectral_radius = others.iter().copied().fold(0.0, f64::max);
    FullStateFixedPoint {
        apex: Apex {
            height: a[0],
            speed: a[1],
        },
        jacobian: [[j[(0, 0)], j[(0, 1)]], [j[(1, 0)], j[(1, 1)]]],
        jacobian_error: err,
        eigenvalues: eig,
        neutral,
        spectral_radius,
        stable: !others.is_empty() && spectral_radius < 1.0,
        residual,
        iterations,
    }
}

/// The fixed points of the full-state map reached by Newton's method from the fixed points of
/// `P_e` at the map's energy (duplicates, closer than 1e-7, dropped).
///
/// ```
/// use hopsim_analysis::apex::full_state::{search, FullStateOptions};
/// use hopsim_core::apex::ApexMap;
/// use hopsim_core::reference::seyfarth2002;
/// use hopsim_core::stance::NumericalStance;
///
/// let s = seyfarth2002();
/// let map = ApexMap::new(NumericalStance::default(), s.leg, s.energy());
/// let r = search(&map, &FullStateOptions::default());
/// let stable = r.fixed_points.iter().find(|p| p.stable).unwrap();
/// assert!((stable.apex.height - 0.9403).abs() < 1e-4);
/// // Energy is conserved: one eigenvalue is 1.
/// assert!(stable.neutral.is_some());
/// ```
pub fn search<M: StanceModel>(map: &ApexMap<M>, opts: &FullStateOptions) -> FullStateSearch {
    search_from(map, &[], opts)
}

/// [`search`] with more seeds: each of `starts`, and where the map takes it after
/// [`ORBIT_SEED_STEPS`] steps (an orbit that settles on a stable fixed point of a map that
/// changes the energy ends next to it, whatever the energy it started at).
pub fn search_from<M: StanceModel>(
    map: &ApexMap<M>,
    starts: &[Apex],
    opts: &FullStateOptions,
) -> FullStateSearch {
    let seeds = map.fixed_points(&opts.seed_search);
    let mut c = Counted {
        map,
        evaluations: seeds.evaluations,
    };
    let mut all: Vec<Apex> = seeds
        .fixed_points
        .iter()
        .filter_map(|fp| Apex::at_energy(fp.apex_height, map.energy()))
        .collect();
    for start in starts {
        all.push(*start);
        let mut a = *start;
        let mut steps = 0;
        while steps < ORBIT_SEED_STEPS {
            match map.next_apex(&a) {
                Ok(next) => a = next,
                Err(_) => break,
            }
            steps += 1;
        }
        c.evaluations += steps;
        if steps == ORBIT_SEED_STEPS {
            all.push(a);
        }
    }
    let mut out: Vec<FullStateFixedPoint> = Vec::new();
    for seed in all {
        if let Some(p) = newton_counted(&mut c, seed, opts) {
            let dup = out
                .iter()
                .any(|q| (q.apex.height - p.apex.height).hypot(q.apex.speed - p.apex.speed) < 1e-7);
            if !dup {
                out.push(p);
            }
        }
    }
    out.sort_by(|a, b| a.apex.height.total_cmp(&b.apex.height));
    FullStateSearch {
        fixed_points: out,
        evaluations: c.evaluations,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hopsim_core::reference::seyfarth2002;
    use hopsim_core::stance::{Dynamics, NumericalStance, Stance};

    #[test]
    fn numerical_eigenvalues_are_one_and_the_slope_of_p_e() {
        // Energy conservation gives an eigenvalue 1; the other is P_e'(y*) (the Jacobian is
        // triangular in (y, e)). Tolerances: 1e-6 for the unit eigenvalue, 1e-5 for the slope
        // (both slopes carry errors of about 1e-7 from the differences at h = 1e-4 and 1e-3).
        let s = seyfarth2002();
        let map = ApexMap::new(NumericalStance::default(), s.leg, s.energy());
        let one_d = map.fixed_points(&FixedPointOptions::default());
        let r = search(&map, &FullStateOptions::default());
        assert_eq!(r.fixed_points.len(), one_d.fixed_points.len());
        for (p, q) in r.fixed_points.iter().zip(&one_d.fixed_points) {
            eprintln!("{p:?}\n  1-D slope {}", q.slope);
            assert!((p.apex.height - q.apex_height).abs() < 1e-9);
            assert!((p.apex.energy() - s.energy()).abs() < 1e-9);
            let i = p.neutral.expect("an eigenvalue 1");
            assert!((p.eigenvalues[i][0] - 1.0).abs() < 1e-6 && p.eigenvalues[i][1] == 0.0);
            let other = p.eigenvalues[1 - i];
            assert!(
                (other[0] - q.slope).abs() < 1e-5,
                "{other:?} vs {}",
                q.slope
            );
            assert_eq!(other[1], 0.0);
            assert_eq!(p.stable, q.stable);
            assert!(p.jacobian_error < 1e-5);
        }
    }

    #[test]
    fn newton_converges_from_off_the_fixed_point() {
        // From an apex 0.01 off in height and speed, Newton's method reaches a fixed point of
        // the full map; for the energy-conserving stance it lies on the curve of fixed points
        // (one per energy), next to the start.
        let s = seyfarth2002();
        for d in [Dynamics::Numerical, Dynamics::Geyer] {
            let map = ApexMap::new(
                Stance::new(d, NumericalStance::default()),
                s.leg,
                s.energy(),
            );
            let seed = Apex {
                height: 0.95,
                speed: 1.62,
            };
            let (p, evaluations) = newton(&map, seed, &FullStateOptions::default());
            let p = p.unwrap_or_else(|| panic!("{d}: no convergence"));
            eprintln!("{d}: {p:?}, {evaluations} evaluations");
            assert!(p.iterations > 0);
            let next = map.next_apex(&p.apex).unwrap();
            assert!((next.height - p.apex.height).abs() < 1e-9, "{d}");
            assert!((next.speed - p.apex.speed).abs() < 1e-9, "{d}");
            assert!((p.apex.height - seed.height).abs() < 0.05, "{d}");
            assert!(p.stable, "{d}");
        }
    }

    #[test]
    fn fixed_points_are_fixed_for_every_dynamics() {
        let s = seyfarth2002();
        for &d in Dynamics::ALL {
            let map = ApexMap::new(
                Stance::new(d, NumericalStance::default()),
                s.leg,
                s.energy(),
            );
            let r = search(&map, &FullStateOptions::default());
            eprintln!("{d}: {:?}", r.fixed_points);
            for p in &r.fixed_points {
                let next = map.next_apex(&p.apex).unwrap();
                assert!((next.height - p.apex.height).abs() < 1e-8, "{d}");
                assert!((next.speed - p.apex.speed).abs() < 1e-8, "{d}");
                // The eigenvalues are those of the Jacobian: their sum is its trace.
                let tr = p.jacobian[0][0] + p.jacobian[1][1];
                assert!((p.eigenvalues[0][0] + p.eigenvalues[1][0] - tr).abs() < 1e-9);
            }
        }
    }
}
