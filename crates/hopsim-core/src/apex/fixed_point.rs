//! Fixed points `y* = P_e(y*)` of the 1-D apex map on its admissible range: a scan for sign
//! changes of `P_e(y) - y`, Brent refinement, and the slope `P_e'(y*)` with an error estimate.

use super::map::ApexMap;
use crate::stance::StanceModel;
use serde::Serialize;

/// Settings of the fixed-point search.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FixedPointOptions {
    /// Points of the scan over the admissible range (default 64), evenly spaced in
    /// `sqrt(y - cos(alpha))` (the touchdown's vertical speed), at cell midpoints.
    pub scan_points: usize,
    /// Width of the final bracket of each root (default 1e-12).
    pub tolerance: f64,
    /// Largest step `h` of the slope's central differences (default 1e-3). Near the ends of
    /// the admissible range `P_e` has a square-root behaviour (`V_Y` or `V_X` goes to zero), so
    /// `h` is at most 2 % of the distance to the nearer end; it is shrunk further where `P_e`
    /// is undefined at a difference point.
    pub slope_step: f64,
    /// Assumed absolute error of one evaluation of `P_e` (default 1e-11, for the numerical
    /// stance at its default tolerances 1e-10); enters `slope_error` as `3 noise / h`.
    pub map_noise: f64,
    /// Look for pairs of fixed points between two scan points where `P_e(y) - y` comes close
    /// to zero without changing sign (one extra evaluation at the vertex of a parabola through
    /// three scan points; default true). Lets a coarse scan catch nearly merged pairs.
    pub refine_near_misses: bool,
    /// Bisection steps toward each end of the stretches where `P_e` is defined (default 10):
    /// between a scan point where `P_e` is defined and a neighbour where it is not (or the end
    /// of the range), the search bisects toward the edge and brackets any sign change of
    /// `P_e(y) - y` on the way. Strongly unstable fixed points sit there, just above the
    /// touchdown height or next to a failure boundary; those closer to the edge than
    /// `2^-edge_refinement` scan spacings are not found. 0 turns it off.
    pub edge_refinement: u32,
}

impl Default for FixedPointOptions {
    #[inline]
    fn default() -> Self {
        Self {
            scan_points: 64,
            tolerance: 1e-12,
            slope_step: 1e-3,
            map_noise: 1e-11,
            refine_near_misses: true,
            edge_refinement: 10,
        }
    }
}

/// A fixed point of `P_e` and its stability.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FixedPoint {
    /// Dimensionless apex height `y*`.
    pub apex_height: f64,
    /// `P_e'(y*)`, Richardson extrapolation of central differences at steps `h` and `h/2`.
    pub slope: f64,
    /// Error estimate of `slope`: `|D(h/2) - D(h)| / 3` (the truncation error of the better
    /// difference, which bounds the extrapolated one's) plus `3 noise / h` (evaluation noise).
    pub slope_error: f64,
    /// `|slope| < 1`.
    pub stable: bool,
    /// `P_e(y*) - y*` at the returned point.
    pub residual: f64,
}

impl FixedPoint {
    /// See [`loss_of_stability`].
    #[inline]
    pub fn loss_of_stability(&self) -> Option<&'static str> {
        loss_of_stability(self.slope)
    }
}

/// How a fixed point with this slope lost (or would lose) stability: `"saddle-node (slope
/// through +1)"` for `slope >= 1`, `"flip (slope through -1)"` for `slope <= -1`, `None` when it
/// is stable.
#[inline]
pub fn loss_of_stability(slope: f64) -> Option<&'static str> {
    if slope >= 1.0 {
        Some("saddle-node (slope through +1)")
    } else if slope <= -1.0 {
        Some("flip (slope through -1)")
    } else {
        None
    }
}

/// Everything one search finds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FixedPointSearch {
    /// The admissible range `(cos(alpha), e)` (`None` when empty: nothing was evaluated).
    pub range: Option<(f64, f64)>,
    /// Fixed points in increasing apex height.
    pub fixed_points: Vec<FixedPoint>,
    /// Evaluations of `P_e` used (scan, refinement and slopes).
    pub evaluations: usize,
    /// Scan points where `P_e` was defined (the runner did not fail).
    pub defined_points: usize,
}

impl FixedPointSearch {
    /// The stable fixed point closest to `y` (there is usually at most one).
    #[inline]
    pub fn stable_nearest(&self, y: f64) -> Option<&FixedPoint> {
        self.fixed_points
            .iter()
            .filter(|p| p.stable)
            .min_by(|a, b| {
                (a.apex_height - y)
                    .abs()
                    .total_cmp(&(b.apex_height - y).abs())
            })
    }

    /// Whether any fixed point is stable.
    #[inline]
    pub fn has_stable(&self) -> bool {
        self.fixed_points.iter().any(|p| p.stable)
    }
}

use crate::numeric::brent;

/// Slope of `p` at `y` by central differences at `h` and `h/2` (Richardson), `h` shrunk until
/// all four points are defined. Returns `(slope, error estimate)`.
#[inline]
fn slope(
    p: &mut impl FnMut(&[f64]) -> Vec<Option<f64>>,
    y: f64,
    (lo, hi): (f64, f64),
    opts: &FixedPointOptions,
) -> (f64, f64) {
    let mut h = opts.slope_step.min(0.02 * (y - lo)).min(0.02 * (hi - y));
    for _ in 0..6 {
        let vals = p(&[y + h, y - h, y + 0.5 * h, y - 0.5 * h]);
        if let [Some(a), Some(b), Some(c), Some(d)] = vals[..] {
            let d1 = (a - b) / (2.0 * h);
            let d2 = (c - d) / h;
            let s = (4.0 * d2 - d1) / 3.0;
            let err = (d2 - d1).abs() / 3.0 + 3.0 * opts.map_noise / h;
            return (s, err);
        }
        h /= 8.0;
    }
    (f64::NAN, f64::INFINITY)
}

/// All fixed points of the map's `P_e` found on its admissible range `(cos(alpha), e)`
/// (also [`ApexMap::fixed_points`]).
///
/// The range is scanned at `scan_points` points (evenly spaced in the touchdown's vertical
/// speed, so dense near the touchdown height); every sign change of `P_e(y) - y`
/// between consecutive points where `P_e` is defined is refined by Brent's method, reusing the
/// scan values as the bracket. Fixed points closer than the scan spacing to the edge of the
/// region where the runner survives one step, or two fixed points inside one scan cell that
/// the near-miss refinement does not separate, are not found.
#[inline]
pub fn search<M: StanceModel>(map: &ApexMap<M>, opts: &FixedPointOptions) -> FixedPointSearch {
    let mut evaluations = 0usize;
    let Some(range) = map.range() else {
        return FixedPointSearch {
            range: None,
            fixed_points: Vec::new(),
            evaluations,
            defined_points: 0,
        };
    };
    let count = std::cell::Cell::new(0usize);
    let mut p = |y: f64| {
        count.set(count.get() + 1);
        map.next_height(y).ok()
    };
    // Several points at once (the stances computed side by side): the same values.
    let mut p_many = |ys: &[f64]| {
        count.set(count.get() + ys.len());
        map.next_heights(ys)
            .into_iter()
            .map(|r| r.ok())
            .collect::<Vec<_>>()
    };
    let scan = Scan::new(range, opts.scan_points.max(2), &mut p_many);
    let defined_points = scan.gs.iter().filter(|g| g.is_some()).count();
    let (mut brackets, mut roots) = scan.brackets(opts.refine_near_misses, &mut p);
    scan.edges(opts.edge_refinement, &mut p_many, &mut brackets, &mut roots);
    for (a, b, ga, gb) in brackets {
        let mut g = |y: f64| p(y).map(|v| v - y);
        if let Some(r) = brent(&mut g, a, b, ga, gb, opts.tolerance) {
            // A sign change across a jump of P_e is not a fixed point.
            if r.1.abs() < 1e-8 {
                roots.push(r);
            }
        }
    }
    roots.sort_by(|a, b| a.0.total_cmp(&b.0));
    roots.dedup_by(|a, b| (a.0 - b.0).abs() < 10.0 * opts.tolerance);
    let fixed_points = roots
        .into_iter()
        .map(|(y, residual)| {
            let (s, err) = slope(&mut p_many, y, range, opts);
            FixedPoint {
                apex_height: y,
                slope: s,
                slope_error: err,
                stable: s.abs() < 1.0,
                residual,
            }
        })
        .collect();
    evaluations += count.get();
    FixedPointSearch {
        range: Some(range),
        fixed_points,
        evaluations,
        defined_points,
    }
}

/// A bracket `(a, b, g(a), g(b))` of `g(y) = P_e(y) - y` with a sign change.
type Bracket = (f64, f64, f64, f64);

/// The bracket between two points `(y, g(y))`, in increasing `y`.
#[inline]
fn ordered(a: (f64, f64), b: (f64, f64)) -> Bracket {
    if a.0 < b.0 {
        (a.0, b.0, a.1, b.1)
    } else {
        (b.0, a.0, b.1, a.1)
    }
}

/// The scan of `g(y) = P_e(y) - y` over the admissible range.
struct Scan {
    range: (f64, f64),
    /// Scan coordinates `u = sqrt((y - lo) / (hi - lo))`, at cell midpoints.
    us: Vec<f64>,
    ys: Vec<f64>,
    /// `g` at the scan points, `None` where `P_e` is undefined.
    gs: Vec<Option<f64>>,
}

impl Scan {
    /// `n` points uniform in `u`, i.e. in the touchdown's vertical speed: dense near the
    /// touchdown height, where running gaits (small `V_Y`) have their fixed points.
    #[inline]
    fn new(range: (f64, f64), n: usize, p: &mut impl FnMut(&[f64]) -> Vec<Option<f64>>) -> Scan {
        let us: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) / n as f64).collect();
        let mut scan = Scan {
            range,
            ys: Vec::new(),
            gs: Vec::new(),
            us,
        };
        scan.ys = scan.us.iter().map(|&u| scan.to_y(u)).collect();
        scan.gs = p(&scan.ys)
            .into_iter()
            .zip(&scan.ys)
            .map(|(v, &y)| v.map(|v| v - y))
            .collect();
        scan
    }

    #[inline]
    fn to_y(&self, u: f64) -> f64 {
        let (lo, hi) = self.range;
        lo + (hi - lo) * u * u
    }

    /// Brackets between consecutive defined points with a sign change, and exact zeros; with
    /// `near_misses`, also the brackets found by [`Scan::near_miss`].
    #[inline]
    fn brackets(
        &self,
        near_misses: bool,
        p: &mut impl FnMut(f64) -> Option<f64>,
    ) -> (Vec<Bracket>, Vec<(f64, f64)>) {
        let (ys, gs) = (&self.ys, &self.gs);
        let mut brackets = Vec::new();
        let mut roots = Vec::new();
        for i in 0..ys.len() {
            let Some(gi) = gs[i] else { continue };
            if gi == 0.0 {
                roots.push((ys[i], 0.0));
                continue;
            }
            let Some(Some(gj)) = gs.get(i + 1).copied() else {
                continue;
            };
            if gj != 0.0 && (gi > 0.0) != (gj > 0.0) {
                brackets.push((ys[i], ys[i + 1], gi, gj));
            } else if near_misses && i > 0 && gj != 0.0 {
                self.near_miss(i, p, &mut brackets, &mut roots);
            }
        }
        (brackets, roots)
    }

    /// The edges of the stretches where `P_e` is defined: between each defined scan point and
    /// an undefined neighbour, and between the first (last) scan point and a point
    /// `2^-steps` of the way to the lower (upper) end of the range, bisection in `u` toward
    /// the undefined side for `steps` steps, stopping at the first sign change of `g`, which
    /// becomes a bracket. The bisections of all edges run in lockstep, their midpoints
    /// evaluated together (each edge's evaluations are those of its bisection on its own).
    #[inline]
    fn edges(
        &self,
        steps: u32,
        p: &mut impl FnMut(&[f64]) -> Vec<Option<f64>>,
        brackets: &mut Vec<Bracket>,
        roots: &mut Vec<(f64, f64)>,
    ) {
        let n = self.us.len();
        if steps == 0 || n == 0 {
            return;
        }
        let shrink = 0.5f64.powi(steps as i32);
        // The points close to the ends of the range, next to defined end points of the scan.
        let mut ends = Vec::new();
        for (i, end) in [(0, 0.0), (n - 1, 1.0)] {
            if self.gs[i].is_some_and(|g| g != 0.0) {
                ends.push((i, end + (self.us[i] - end) * shrink));
            }
        }
        let end_ys: Vec<f64> = ends.iter().map(|&(_, u)| self.to_y(u)).collect();
        // An edge to bisect: the defined side (u, y, g) and the undefined side u.
        let mut tasks: Vec<(f64, f64, f64, f64)> = Vec::new();
        for ((&(i, u_end), &y), v) in ends.iter().zip(&end_ys).zip(p(&end_ys)) {
            let gi = self.gs[i].expect("a defined end point");
            match v.map(|v| v - y) {
                None => tasks.push((self.us[i], self.ys[i], gi, u_end)),
                Some(0.0) => roots.push((y, 0.0)),
                Some(g) if (g > 0.0) != (gi > 0.0) => {
                    brackets.push(ordered((y, g), (self.ys[i], gi)));
                }
                Some(_) => {}
            }
        }
        // Defined scan points next to undefined ones.
        for i in 0..n {
            let Some(gi) = self.gs[i] else { continue };
            if gi == 0.0 {
                continue;
            }
            for j in [i.wrapping_sub(1), i + 1] {
                if j < n && self.gs[j].is_none() {
                    tasks.push((self.us[i], self.ys[i], gi, self.us[j]));
                }
            }
        }
        for _ in 0..steps {
            if tasks.is_empty() {
                break;
            }
            let mids: Vec<f64> = tasks.iter().map(|t| 0.5 * (t.0 + t.3)).collect();
            let ys: Vec<f64> = mids.iter().map(|&u| self.to_y(u)).collect();
            let vals = p(&ys);
            let mut k = 0;
            tasks.retain_mut(|t| {
                let (m, y, v) = (mids[k], ys[k], vals[k]);
                k += 1;
                match v.map(|v| v - y) {
                    None => {
                        t.3 = m;
                        true
                    }
                    Some(0.0) => {
                        roots.push((y, 0.0));
                        false
                    }
                    Some(g) if (g > 0.0) != (t.2 > 0.0) => {
                        brackets.push(ordered((y, g), (t.1, t.2)));
                        false
                    }
                    Some(g) => {
                        (t.0, t.1, t.2) = (m, y, g);
                        true
                    }
                }
            });
        }
    }

    /// Three defined points of one sign around `i` with `|g|` smallest in the middle: the
    /// vertex of the parabola through them may dip through zero; one evaluation there splits
    /// the pair of roots into two brackets.
    #[inline]
    fn near_miss(
        &self,
        i: usize,
        p: &mut impl FnMut(f64) -> Option<f64>,
        brackets: &mut Vec<Bracket>,
        roots: &mut Vec<(f64, f64)>,
    ) {
        let (us, ys) = (&self.us, &self.ys);
        let (Some(gh), Some(gi), Some(gj)) = (self.gs[i - 1], self.gs[i], self.gs[i + 1]) else {
            return;
        };
        let same = (gh > 0.0) == (gi > 0.0) && (gi > 0.0) == (gj > 0.0);
        if !(same && gi.abs() < gh.abs() && gi.abs() < gj.abs()) {
            return;
        }
        // The parabola in u, where the scan points are evenly spaced.
        let du = us[i] - us[i - 1];
        let curv = gh - 2.0 * gi + gj;
        let v_off = 0.5 * du * (gh - gj) / curv;
        let g_vertex = gi - (gh - gj).powi(2) / (8.0 * curv);
        // Only worth an evaluation if the parabola reaches at least near zero.
        if !(g_vertex.abs() < 0.5 * gi.abs() || (g_vertex > 0.0) != (gi > 0.0)) {
            return;
        }
        let yv = self.to_y(us[i] + v_off.clamp(-0.9 * du, 0.9 * du));
        let Some(gv) = p(yv).map(|v| v - yv) else {
            return;
        };
        if gv == 0.0 {
            roots.push((yv, 0.0));
        } else if (gv > 0.0) != (gi > 0.0) {
            let (a, ga, b, gb) = if yv < ys[i] {
                (ys[i - 1], gh, ys[i], gi)
            } else {
                (ys[i], gi, ys[i + 1], gj)
            };
            brackets.push((a, yv, ga, gv));
            brackets.push((yv, b, gv, gb));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{alpha_from_horizontal_deg, Apex, Body};
    use crate::stance::{Dynamics, NumericalStance, Stance};

    use crate::model::Leg;

    struct Seyfarth {
        k: f64,
        alpha: f64,
        e: f64,
    }

    impl Seyfarth {
        fn map<M: StanceModel>(&self, model: M) -> ApexMap<M> {
            ApexMap::new(
                model,
                Leg {
                    k: self.k,
                    alpha: self.alpha,
                },
                self.e,
            )
        }
    }

    /// K = 20000 * 1 / (80 * 9.81), alpha = 22 deg from vertical, apex 1.0 at 5 m/s.
    fn seyfarth() -> Seyfarth {
        let body = Body::new(80.0, 1.0);
        let start = Apex {
            height: 1.0,
            speed: 5.0 / 9.81f64.sqrt(),
        };
        Seyfarth {
            k: body.dimensionless_stiffness(20_000.0),
            alpha: alpha_from_horizontal_deg(68.0),
            e: start.energy(),
        }
    }

    #[test]
    fn brent_finds_a_simple_root() {
        let mut n = 0;
        let mut f = |x: f64| {
            n += 1;
            Some(x * x * x - 2.0)
        };
        let (r, fr) = brent(&mut f, 0.0, 2.0, -2.0, 6.0, 1e-12).unwrap();
        assert!((r - 2f64.cbrt()).abs() < 1e-12 && fr.abs() < 1e-11);
        assert!(n < 20, "{n} evaluations");
    }

    #[test]
    fn loss_of_stability_names_the_boundary() {
        assert_eq!(loss_of_stability(0.3), None);
        assert_eq!(loss_of_stability(-0.99), None);
        assert_eq!(
            loss_of_stability(1.2),
            Some("saddle-node (slope through +1)")
        );
        assert_eq!(loss_of_stability(-1.0), Some("flip (slope through -1)"));
    }

    #[test]
    fn seyfarth_setting_has_a_stable_and_an_unstable_fixed_point_above_it() {
        // Measured (numerical, 64 scan points, 81 evaluations of P_e; range (0.92718, 2.27421)):
        //   y* = 0.940267144355, slope -0.16131 +- 1e-5 (stable),
        //   y* = 1.337686381429, slope +1.68697 +- 2e-7 (unstable, saddle-node side).
        let s = seyfarth();
        let map = s.map(NumericalStance::default());
        let r = map.fixed_points(&FixedPointOptions::default());
        let fp = &r.fixed_points;
        for p in fp {
            eprintln!("{p:?}");
        }
        eprintln!("{} evaluations", r.evaluations);
        let stable = fp.iter().find(|p| p.stable).expect("a stable fixed point");
        let above = fp
            .iter()
            .find(|p| p.apex_height > stable.apex_height)
            .expect("a fixed point above the stable one");
        assert!(!above.stable && above.slope > 1.0);
        for p in fp {
            assert!(p.residual.abs() < 1e-9);
            let again = map.next_height(p.apex_height).unwrap();
            assert!((again - p.apex_height).abs() < 1e-9);
        }
    }

    #[test]
    fn slope_agrees_with_a_central_difference_at_another_step() {
        let s = seyfarth();
        let map = s.map(NumericalStance::default());
        let r = map.fixed_points(&FixedPointOptions::default());
        let p = |y: f64| map.next_height(y).unwrap();
        for fp in &r.fixed_points {
            let y = fp.apex_height;
            // A plain central difference at a step 1/10 of the search's (which is 2 % of the
            // distance to the nearer end of the range, at most 1e-3).
            let h = 0.1 * 0.02 * (y - s.alpha.cos()).min(s.e - y).min(0.05);
            let d = (p(y + h) - p(y - h)) / (2.0 * h);
            let diff = (d - fp.slope).abs();
            eprintln!(
                "y* = {y}: slope {} +- {:.1e}, central difference at h = {h:.1e}: {d} (diff {diff:.1e})",
                fp.slope, fp.slope_error
            );
            // Stated accuracy: 1e-5. The difference at h carries its own truncation error,
            // 1/100 of the search's h^2 term (bounded by slope_error), and a noise error of
            // ~1e-11 / h < 1e-6.
            assert!(diff < 1e-5, "{diff}");
            assert!(
                diff <= 1.01 * fp.slope_error + 1e-11 / h,
                "{diff} > {}",
                fp.slope_error
            );
            assert!(fp.slope_error < 1e-5);
        }
    }

    #[test]
    fn search_works_for_every_dynamics() {
        let s = seyfarth();
        for &d in Dynamics::ALL {
            let map = s.map(Stance::new(d, NumericalStance::default()));
            let r = map.fixed_points(&FixedPointOptions::default());
            eprintln!("{d}: {:?} ({} evaluations)", r.fixed_points, r.evaluations);
            assert!(r.defined_points > 0, "{d}");
            for p in &r.fixed_points {
                assert!(p.residual.abs() < 1e-9, "{d}: {p:?}");
            }
        }
    }

    #[test]
    fn empty_range_does_nothing() {
        let leg = Leg {
            k: 20.0,
            alpha: 0.3,
        };
        let r = ApexMap::new(NumericalStance::default(), leg, 0.5)
            .fixed_points(&FixedPointOptions::default());
        assert_eq!(r.range, None);
        assert_eq!(r.evaluations, 0);
        assert!(r.fixed_points.is_empty());
    }
}

#[cfg(test)]
mod brute_force {
    use super::*;
    use crate::model::{alpha_from_horizontal_deg, Body, Leg};
    use crate::numeric::linspace;
    use crate::reference::seyfarth2002;
    use crate::stance::NumericalStance;
    use rayon::prelude::*;

    /// Roots of `P_e(y) - y` from a sign-change scan of `n` points uniform in
    /// `u = sqrt((y - lo) / (hi - lo))` and bisection, jumps (|g| > 1e-8 at the end) left out.
    pub(super) fn roots(map: &ApexMap<NumericalStance>, n: usize) -> Vec<f64> {
        let Some((lo, hi)) = map.range() else {
            return Vec::new();
        };
        let g = |u: f64| {
            let y = lo + (hi - lo) * u * u;
            map.next_height(y).ok().map(|p| p - y)
        };
        let mut out = Vec::new();
        let mut prev: Option<(f64, f64)> = None;
        for i in 0..n {
            let u = (i as f64 + 0.5) / n as f64;
            let gu = g(u);
            if let (Some((ua, ga)), Some(gb)) = (prev, gu) {
                if (ga > 0.0) != (gb > 0.0) {
                    let (mut a, mut b, mut fa) = (ua, u, ga);
                    let mut ok = true;
                    for _ in 0..60 {
                        let m = 0.5 * (a + b);
                        let Some(fm) = g(m) else {
                            ok = false;
                            break;
                        };
                        if (fm > 0.0) == (fa > 0.0) {
                            (a, fa) = (m, fm);
                        } else {
                            b = m;
                        }
                    }
                    let m = 0.5 * (a + b);
                    if ok && g(m).is_some_and(|v| v.abs() < 1e-8) {
                        out.push(lo + (hi - lo) * m * m);
                    }
                }
            }
            prev = gu.map(|v| (u, v));
        }
        out
    }

    pub(super) fn grid() -> Vec<Leg> {
        let body = Body::new(80.0, 1.0);
        let mut legs = Vec::new();
        for a0 in linspace(62.0, 80.0, 19) {
            for k in linspace(5.0, 45.0, 21) {
                legs.push(Leg {
                    k: body.dimensionless_stiffness(1e3 * k),
                    alpha: alpha_from_horizontal_deg(a0),
                });
            }
        }
        legs
    }

    /// Fixed points the search with `opts` misses or adds against the brute-force roots, on
    /// the grid, with the search's total evaluations: `(found, missed, extra, evaluations)`.
    fn compare(bf: &[(Leg, Vec<f64>)], opts: &FixedPointOptions) -> (usize, usize, usize, usize) {
        let e = seyfarth2002().energy();
        let (mut found, mut missed, mut extra, mut evals) = (0, 0, 0, 0);
        for (leg, roots) in bf {
            let map = ApexMap::new(NumericalStance::default(), *leg, e);
            let s = map.fixed_points(opts);
            found += s.fixed_points.len();
            evals += s.evaluations;
            for y in roots {
                if !s
                    .fixed_points
                    .iter()
                    .any(|p| (p.apex_height - y).abs() < 1e-9)
                {
                    missed += 1;
                    eprintln!(
                        "missed: K = {:.3}, alpha = {:.4}, y* = {y:.6}",
                        leg.k, leg.alpha
                    );
                }
            }
            for p in &s.fixed_points {
                if !roots.iter().any(|y| (p.apex_height - y).abs() < 1e-9) {
                    extra += 1;
                    eprintln!("extra: K = {:.3}, alpha = {:.4}, {p:?}", leg.k, leg.alpha);
                }
            }
        }
        (found, missed, extra, evals)
    }

    #[test]
    fn search_finds_every_root_of_a_dense_scan() {
        // Brute force: 20,000 points per cell, uniform in u (dense near the touchdown height),
        // each sign change bisected, on 21 x 19 cells (k 5-45 kN/m, alpha0 62-80 deg) at the
        // Seyfarth energy. Without the edge refinement the search missed 41 of 344 with 32
        // scan points and 28 with 64, all strongly unstable (|slope| 4.5 to 3000), just above
        // the touchdown height or next to a failure boundary.
        let e = seyfarth2002().energy();
        let bf: Vec<(Leg, Vec<f64>)> = grid()
            .par_iter()
            .map(|&leg| {
                (
                    leg,
                    roots(&ApexMap::new(NumericalStance::default(), leg, e), 20_000),
                )
            })
            .collect();
        let total: usize = bf.iter().map(|(_, r)| r.len()).sum();
        eprintln!("brute force: {total} roots");
        for scan_points in [32, 64] {
            let opts = FixedPointOptions {
                scan_points,
                ..Default::default()
            };
            let old = compare(
                &bf,
                &FixedPointOptions {
                    edge_refinement: 0,
                    ..opts
                },
            );
            let new = compare(&bf, &opts);
            eprintln!("{scan_points} scan points: without edges {old:?}, with {new:?}");
            // Without the edge refinement the search misses some (the defect this guards).
            assert!(old.1 > 0 && old.2 == 0, "{old:?}");
            assert_eq!(
                (new.0, new.1, new.2),
                (total, 0, 0),
                "{scan_points} scan points"
            );
        }
    }
}
