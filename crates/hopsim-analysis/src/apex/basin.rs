//! Basins of attraction of the stable fixed points of the 1-D apex map `P_e` (with the energy
//! conserved the map is one-dimensional, so a basin at fixed energy is an interval of apex
//! heights, whose ends are located exactly), and charts of what runs from many start apexes
//! (across energies) do.
//!
//! # The basin of a stable fixed point
//!
//! The basin `(a, b)` of a stable fixed point `y*` is the connected interval around `y*` of the
//! apex heights whose orbit under `P_e` converges to `y*` (the immediate basin). It is the
//! largest interval around `y*` that `P_e` maps into itself and that holds no other fixed point
//! and no 2-cycle (a continuous map of an interval without points of period 2 has every orbit
//! converging to a fixed point). Its ends are therefore of four kinds ([`BoundKind`]):
//!
//! - another fixed point (in SLIP usually the unstable one above `y*`);
//! - a point of an unstable 2-cycle around `y*` (`P_e` maps each end onto the other);
//! - a failure edge: beyond it the step fails (the runner stumbles, falls, bounces back...),
//!   or the end of the admissible range `(cos(alpha), e)`;
//! - a preimage: `P_e` maps the end onto the other end (onto the unstable fixed point or onto
//!   the failure edge). Left of `y*` the map lies above the diagonal, right of it below, so a
//!   point left of `y*` can only leave the basin over its upper end and a point right of it
//!   below its lower end: in the flip case (negative slope at `y*`) the basin is bounded by the
//!   unstable fixed point and its preimage on the other side of `y*`.
//!
//! The ends are found without iterating any orbit: `P_e` is scanned (64 points over the
//! admissible range, evenly spaced in the touchdown's vertical speed, and 32 more on each side
//! of `y*` inside the first bounds), `P_e(P_e(y)) - y` is scanned for 2-cycles, and then the
//! interval is shrunk until `P_e` maps it into itself: walking out from `y*` over the scan, the
//! first sample whose image leaves the interval (or where `P_e` is undefined) brackets the new
//! end, located by Brent's method on `P_e(y) - level` (the level being the other end) or by
//! bisection on the defined/undefined edge. Like the fixed-point search, features narrower
//! than the scan spacing (a 2-cycle within one cell of `y*`, a hole of failures between two
//! samples) are not resolved.

use super::fixed_point::{FixedPoint, FixedPointSearch};
use super::map::ApexMap;
use super::sweep::{par_map, Progress};
use hopsim_core::model::{Apex, Failure, Leg};
use hopsim_core::numeric::brent;
use hopsim_core::stance::StanceModel;
use serde::Serialize;

hopsim_core::choice! {
    /// What bounds a basin at one of its ends.
    pub enum BoundKind: "basin bound" {
        /// Another fixed point of `P_e`: `P_e(end) = end`.
        FixedPoint = "fixed_point": "a fixed point of P_e (P_e(end) = end)",
        /// A point of a 2-cycle of `P_e` around the stable fixed point.
        TwoCycle = "two_cycle": "a point of a 2-cycle of P_e (P_e(P_e(end)) = end)",
        /// The edge of the apex heights from which one step succeeds, or of the admissible
        /// range: beyond it the step fails.
        FailureEdge = "failure_edge": "the edge of the apex heights from which a step succeeds (it fails beyond)",
        /// `P_e` maps the end onto the basin's other end.
        Preimage = "preimage": "P_e maps the end onto the other end of the basin",
    }
}

/// Settings of the basin computation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BasinOptions {
    /// Points of the scan over the admissible range (default 64), as in the fixed-point search.
    pub scan_points: usize,
    /// Further points on each side of the fixed point, between it and its first bounds
    /// (default 32).
    pub local_points: usize,
    /// Width of the final bracket of each end (default 1e-12).
    pub tolerance: f64,
    /// How far an image may lie outside the interval and still count as inside (default
    /// 1e-10, above the noise of one evaluation of `P_e`).
    pub slack: f64,
    /// Largest number of shrinking rounds (default 50; the ends settle in two or three).
    pub max_rounds: usize,
}

impl Default for BasinOptions {
    fn default() -> Self {
        BasinOptions {
            scan_points: 64,
            local_points: 32,
            tolerance: 1e-12,
            slack: 1e-10,
            max_rounds: 50,
        }
    }
}

/// One end of a basin.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BasinBound {
    /// The end's apex height (dimensionless, units of `l0`).
    pub height: f64,
    /// What bounds the basin there.
    pub kind: BoundKind,
    /// `P_e` at the end; at a failure edge, at the last height inside from which the step
    /// succeeds (`None` when even that step fails: the end of the admissible range).
    pub image: Option<f64>,
    /// At a failure edge, the failure just beyond it.
    pub failure: Option<Failure>,
}

/// The basin of attraction of a stable fixed point of `P_e`: the open interval `(low, high)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Basin {
    /// The stable fixed point `y*` (dimensionless).
    pub fixed_point: f64,
    /// The lower end.
    pub low: BasinBound,
    /// The upper end.
    pub high: BasinBound,
    /// Shrinking rounds until `P_e` mapped the interval into itself.
    pub rounds: usize,
    /// Evaluations of `P_e`.
    pub evaluations: usize,
}

impl Basin {
    /// `high - low` (dimensionless).
    pub fn width(&self) -> f64 {
        self.high.height - self.low.height
    }

    /// Whether `y` lies inside the (open) basin.
    pub fn contains(&self, y: f64) -> bool {
        self.low.height < y && y < self.high.height
    }

    /// The width over that of the admissible range `(lo, hi)`.
    pub fn fraction(&self, (lo, hi): (f64, f64)) -> f64 {
        self.width() / (hi - lo)
    }
}

/// A sample of `P_e`.
type Sample = (f64, Result<f64, Failure>);

/// An end of the current interval with the point inside it whose image stands for the end's.
#[derive(Debug, Clone, Copy)]
struct End {
    bound: BasinBound,
    /// The point where the image was taken (the end itself, or just inside a failure edge).
    inside: f64,
    /// `P_e(inside)`.
    value: Result<f64, Failure>,
}

/// `P_e` with an evaluation count.
struct Eval<'a, M> {
    map: &'a ApexMap<M>,
    count: usize,
}

impl<M: StanceModel> Eval<'_, M> {
    fn p(&mut self, y: f64) -> Result<f64, Failure> {
        self.count += 1;
        let v = self.map.next_height(y)?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(Failure::IntegrationFailed)
        }
    }
}

/// The basin of the stable fixed point `y_star` of the map's `P_e`; `fixed_points` are all
/// fixed points known (those of a [`FixedPointSearch`]: the others bound the basin). `None`
/// when the admissible range is empty or `y_star` is not inside it.
///
/// ```
/// use hopsim_analysis::apex::basin::basin;
/// use hopsim_analysis::apex::{ApexMap, BasinOptions, BoundKind};
/// use hopsim_core::reference::seyfarth2002;
/// use hopsim_core::stance::NumericalStance;
///
/// let s = seyfarth2002();
/// let map = ApexMap::new(NumericalStance::default(), s.leg, s.energy());
/// let search = map.fixed_points(&Default::default());
/// let stable = search.fixed_points.iter().find(|p| p.stable).unwrap();
/// let b = basin(&map, &search.fixed_points, stable.apex_height, &BasinOptions::default()).unwrap();
/// // From the touchdown height (below it the leg cannot be placed) up to the unstable
/// // fixed point at 1.3377.
/// assert_eq!(b.low.kind, BoundKind::FailureEdge);
/// assert_eq!(b.high.kind, BoundKind::FixedPoint);
/// assert!((b.high.height - 1.337686).abs() < 1e-6);
/// ```
pub fn basin<M: StanceModel>(
    map: &ApexMap<M>,
    fixed_points: &[FixedPoint],
    y_star: f64,
    opts: &BasinOptions,
) -> Option<Basin> {
    let (lo, hi) = map.range()?;
    if !(lo < y_star && y_star < hi) {
        return None;
    }
    let mut f = Finder {
        eval: Eval { map, count: 0 },
        opts: *opts,
        y_star,
    };
    let mut samples = f.scan(lo, hi);
    let mut cycles = f.two_cycles(&samples);
    let (mut low, mut high) = f.first_bounds(fixed_points, &cycles, (lo, hi));

    // More samples on each side, inside the first bounds, and 2-cycles among them (a 2-cycle
    // close to y* falls inside one cell of the scan).
    let m = opts.local_points;
    let mut local = Vec::with_capacity(2 * m + 1);
    for (a, b) in [(low.inside, y_star), (y_star, high.inside)] {
        for i in 1..=m {
            let y = a + (b - a) * i as f64 / (m + 1) as f64;
            local.push((y, f.eval.p(y)));
        }
    }
    local.push((y_star, Ok(y_star)));
    local.sort_by(|a, b| a.0.total_cmp(&b.0));
    let near = f.two_cycles(&local);
    if !near.is_empty() {
        cycles.extend(near);
        (low, high) = f.first_bounds(fixed_points, &cycles, (lo, hi));
    }
    samples.extend(local);
    samples.sort_by(|a, b| a.0.total_cmp(&b.0));

    let mut rounds = 0;
    while rounds < opts.max_rounds {
        rounds += 1;
        let levels = (low.bound.height, high.bound.height);
        let left: Vec<Sample> = samples
            .iter()
            .rev()
            .filter(|s| low.inside < s.0 && s.0 < y_star)
            .copied()
            .collect();
        let right: Vec<Sample> = samples
            .iter()
            .filter(|s| y_star < s.0 && s.0 < high.inside)
            .copied()
            .collect();
        let new_low = f.first_exit(&left, &low, levels);
        let new_high = f.first_exit(&right, &high, levels);
        if new_low.is_none() && new_high.is_none() {
            break;
        }
        if let Some(e) = new_low {
            low = e;
        }
        if let Some(e) = new_high {
            high = e;
        }
        // Ends that keep moving each other converge to a 2-cycle the scans missed (next to a
        // failure edge, where P_e(P_e(y)) - y is undefined on one side): solve for it.
        let preimage = [low.bound.kind, high.bound.kind].contains(&BoundKind::Preimage);
        if rounds >= 3 && preimage {
            if let Some((p, q)) = f.cycle_between(low.bound.height, high.bound.height) {
                low = f.point_end(p, BoundKind::TwoCycle);
                high = f.point_end(q, BoundKind::TwoCycle);
            }
        }
    }
    Some(Basin {
        fixed_point: y_star,
        low: low.bound,
        high: high.bound,
        rounds,
        evaluations: f.eval.count,
    })
}

/// The basins of the stable fixed points of a search, one per fixed point (`None` for an
/// unstable one).
pub fn basins<M: StanceModel>(
    map: &ApexMap<M>,
    search: &FixedPointSearch,
    opts: &BasinOptions,
) -> Vec<Option<Basin>> {
    search
        .fixed_points
        .iter()
        .map(|p| {
            if p.stable {
                basin(map, &search.fixed_points, p.apex_height, opts)
            } else {
                None
            }
        })
        .collect()
}

/// The state of one basin computation.
struct Finder<'a, M> {
    eval: Eval<'a, M>,
    opts: BasinOptions,
    y_star: f64,
}

impl<M: StanceModel> Finder<'_, M> {
    /// `P_e` at `n` points of `(lo, hi)`, evenly spaced in `sqrt(y - lo)`, at cell midpoints.
    fn scan(&mut self, lo: f64, hi: f64) -> Vec<Sample> {
        let n = self.opts.scan_points.max(2);
        (0..n)
            .map(|i| {
                let u = (i as f64 + 0.5) / n as f64;
                let y = lo + (hi - lo) * u * u;
                (y, self.eval.p(y))
            })
            .collect()
    }

    /// The points of 2-cycles of `P_e` bracketed by the samples: sign changes of
    /// `P_e(P_e(y)) - y` between neighbouring samples, refined by Brent's method, that are
    /// not fixed points.
    fn two_cycles(&mut self, samples: &[Sample]) -> Vec<f64> {
        let tol = self.opts.tolerance;
        let h: Vec<Option<f64>> = samples
            .iter()
            .map(|(y, v)| {
                let v = (*v).ok()?;
                Some(self.eval.p(v).ok()? - y)
            })
            .collect();
        let mut out = Vec::new();
        for i in 0..samples.len().saturating_sub(1) {
            let (Some(ha), Some(hb)) = (h[i], h[i + 1]) else {
                continue;
            };
            if ha == 0.0 || hb == 0.0 || (ha > 0.0) == (hb > 0.0) {
                continue;
            }
            let eval = &mut self.eval;
            let mut g = |y: f64| {
                let v = eval.p(y).ok()?;
                Some(eval.p(v).ok()? - y)
            };
            let Some((r, hr)) = brent(&mut g, samples[i].0, samples[i + 1].0, ha, hb, tol) else {
                continue;
            };
            let Ok(pr) = self.eval.p(r) else { continue };
            // A sign change at a fixed point is no 2-cycle.
            if hr.abs() < 1e-8 && (pr - r).abs() > 1e-7 {
                out.push(r);
            }
        }
        out
    }

    /// The first bounds of the basin: the nearest fixed point, 2-cycle point or end of the
    /// admissible range `(lo, hi)` on each side of `y*`.
    fn first_bounds(
        &mut self,
        fixed_points: &[FixedPoint],
        cycles: &[f64],
        (lo, hi): (f64, f64),
    ) -> (End, End) {
        let (y_star, tol) = (self.y_star, self.opts.tolerance);
        let others = fixed_points
            .iter()
            .map(|p| (p.apex_height, BoundKind::FixedPoint))
            .chain(cycles.iter().map(|&c| (c, BoundKind::TwoCycle)))
            .filter(|(y, _)| (y - y_star).abs() > 10.0 * tol && lo < *y && *y < hi);
        let below = others
            .clone()
            .filter(|(y, _)| *y < y_star)
            .max_by(|a, b| a.0.total_cmp(&b.0));
        let above = others
            .filter(|(y, _)| *y > y_star)
            .min_by(|a, b| a.0.total_cmp(&b.0));
        let d = tol.max(1e-15 * hi);
        let low = match below {
            Some((y, kind)) => self.point_end(y, kind),
            None => self.range_end(lo, lo + d, Failure::Stumble),
        };
        let high = match above {
            Some((y, kind)) => self.point_end(y, kind),
            None => self.range_end(hi, hi - d, Failure::BounceBackwards),
        };
        (low, high)
    }

    /// The 2-cycle `(p, q)` with `a <= p < y* < q <= b`, when `P_e(P_e(y)) - y` changes sign
    /// between `a` and `y*` (just below it, where it is positive for a stable `y*`).
    fn cycle_between(&mut self, a: f64, b: f64) -> Option<(f64, f64)> {
        let y_star = self.y_star;
        let tol = self.opts.tolerance;
        let eval = &mut self.eval;
        let mut h = |y: f64| {
            let v = eval.p(y).ok()?;
            Some(eval.p(v).ok()? - y)
        };
        let near = y_star - 1e-3 * (y_star - a);
        let (ha, hn) = (h(a)?, h(near)?);
        if !(ha < 0.0 && hn > 0.0) {
            return None;
        }
        let (p, _) = brent(&mut h, a, near, ha, hn, tol)?;
        let q = self.eval.p(p).ok()?;
        (y_star < q && q <= b + self.opts.slack).then_some((p, q))
    }

    /// The end at a fixed point or 2-cycle point `y`.
    fn point_end(&mut self, y: f64, kind: BoundKind) -> End {
        let value = self.eval.p(y);
        End {
            bound: BasinBound {
                height: y,
                kind,
                image: value.ok(),
                failure: None,
            },
            inside: y,
            value,
        }
    }

    /// The end of the admissible range at `y`, represented by the point `inside` next to it.
    fn range_end(&mut self, y: f64, inside: f64, failure: Failure) -> End {
        let value = self.eval.p(inside);
        End {
            bound: BasinBound {
                height: y,
                kind: BoundKind::FailureEdge,
                image: value.ok(),
                failure: Some(failure),
            },
            inside,
            value,
        }
    }

    /// Whether `v` lies in `[a, b]`, with the slack.
    fn inside(&self, v: &Result<f64, Failure>, (a, b): (f64, f64)) -> bool {
        matches!(*v, Ok(v) if a - self.opts.slack <= v && v <= b + self.opts.slack)
    }

    /// Walking `path` (samples from next to `y*` out towards `end`), the new end where `P_e`
    /// first leaves `levels`; `None` when it stays inside up to the end.
    fn first_exit(&mut self, path: &[Sample], end: &End, levels: (f64, f64)) -> Option<End> {
        let mut prev = self.y_star;
        for s in path.iter().chain(std::iter::once(&(end.inside, end.value))) {
            if self.inside(&s.1, levels) {
                prev = s.0;
                continue;
            }
            return Some(self.locate(prev, *s, levels));
        }
        None
    }

    /// The end between `inside` (whose image lies in `levels`) and the sample `out` (whose
    /// image does not, or which fails).
    fn locate(&mut self, inside: f64, out: Sample, levels: (f64, f64)) -> End {
        let tol = self.opts.tolerance;
        match out.1 {
            Err(_) => {
                // The defined/undefined edge, by bisection.
                let (mut a, mut b) = (inside, out.0);
                let (mut va, mut fb) = (self.eval.p(a), out.1);
                while (b - a).abs() > tol {
                    let m = 0.5 * (a + b);
                    match self.eval.p(m) {
                        Ok(v) => {
                            a = m;
                            va = Ok(v);
                        }
                        Err(f) => {
                            b = m;
                            fb = Err(f);
                        }
                    }
                }
                let failure = fb.err();
                if va.is_ok() && !self.inside(&va, levels) {
                    // Just inside the edge the image is already out: the end is further in.
                    return self.locate(inside, (a, va), levels);
                }
                End {
                    bound: BasinBound {
                        height: a,
                        kind: BoundKind::FailureEdge,
                        image: va.ok(),
                        failure,
                    },
                    inside: a,
                    value: va,
                }
            }
            Ok(v) => {
                let level = if v > levels.1 { levels.1 } else { levels.0 };
                let v_in = self.eval.p(inside);
                let root = match v_in {
                    Ok(w) if (w - level == 0.0) || ((w > level) == (v > level)) => {
                        // The image at `inside` is already at the level (within the slack).
                        Some(inside)
                    }
                    Ok(w) => {
                        let eval = &mut self.eval;
                        let mut g = |y: f64| eval.p(y).ok().map(|p| p - level);
                        brent(&mut g, inside, out.0, w - level, v - level, tol).map(|r| r.0)
                    }
                    Err(_) => None,
                };
                let root = root.unwrap_or_else(|| self.bisect_inside(inside, out.0, levels));
                let value = self.eval.p(root);
                End {
                    bound: BasinBound {
                        height: root,
                        kind: BoundKind::Preimage,
                        image: value.ok(),
                        failure: None,
                    },
                    inside: root,
                    value,
                }
            }
        }
    }

    /// Bisection on "the image lies in `levels`" between `a` (it does) and `b` (it does not);
    /// the last point where it does.
    fn bisect_inside(&mut self, mut a: f64, mut b: f64, levels: (f64, f64)) -> f64 {
        while (b - a).abs() > self.opts.tolerance {
            let m = 0.5 * (a + b);
            let v = self.eval.p(m);
            if self.inside(&v, levels) {
                a = m;
            } else {
                b = m;
            }
        }
        a
    }
}

hopsim_core::choice! {
    /// What a run from a start apex does within its steps.
    pub enum StartOutcome: "outcome" {
        /// The apex repeats within the tolerance: the run reached a periodic gait.
        Converged = "converged": "the apex repeats within the tolerance: the run reached a periodic gait",
        /// All steps without failure, but the apex still changes.
        Survived = "survived": "every step without failure, but the apex still changes",
        /// A step failed.
        Failed = "failed": "a step failed",
    }
}

/// Settings of a chart of start apexes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ChartOptions {
    /// Apex-to-apex maps of each run (at most).
    pub steps: usize,
    /// A run has converged when one step changes the apex height by less than this (units of
    /// `l0`) and the forward speed by less than this (units of `sqrt(g l0)`); default 1e-6.
    pub tolerance: f64,
}

impl Default for ChartOptions {
    fn default() -> Self {
        ChartOptions {
            steps: 100,
            tolerance: 1e-6,
        }
    }
}

/// What the run from one start apex did.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ChartCell {
    /// The start apex (dimensionless).
    pub start: Apex,
    /// Converged, survived or failed.
    pub outcome: StartOutcome,
    /// Maps completed: until the apex repeated, all of them, or until the failure.
    pub steps: usize,
    /// The failure, when the run failed.
    pub failure: Option<Failure>,
}

/// The run of at most `opts.steps` maps from `start` with the full-state map, and what it did.
pub fn run_outcome<M: StanceModel>(
    map: &ApexMap<M>,
    start: Apex,
    opts: &ChartOptions,
) -> ChartCell {
    let mut prev = start;
    let mut done = 0;
    for hop in map.hops(start).take(opts.steps) {
        match hop {
            Err(f) => {
                return ChartCell {
                    start,
                    outcome: StartOutcome::Failed,
                    steps: done,
                    failure: Some(f),
                }
            }
            Ok(h) => {
                done += 1;
                let a = h.apex;
                if !(a.height.is_finite() && a.speed.is_finite()) {
                    return ChartCell {
                        start,
                        outcome: StartOutcome::Failed,
                        steps: done - 1,
                        failure: Some(Failure::IntegrationFailed),
                    };
                }
                if (a.height - prev.height).abs() < opts.tolerance
                    && (a.speed - prev.speed).abs() < opts.tolerance
                {
                    return ChartCell {
                        start,
                        outcome: StartOutcome::Converged,
                        steps: done,
                        failure: None,
                    };
                }
                prev = a;
            }
        }
    }
    ChartCell {
        start,
        outcome: StartOutcome::Survived,
        steps: done,
        failure: None,
    }
}

/// What runs from every start apex of `heights` x `speeds` (dimensionless) do, in parallel:
/// cells row-major by speed (the cell of `speeds[i]` and `heights[j]` is number
/// `i * heights.len() + j`). Each start is on its own energy level; the results do not
/// depend on the number of threads.
pub fn chart<M: StanceModel + Copy>(
    model: M,
    leg: Leg,
    heights: &[f64],
    speeds: &[f64],
    opts: &ChartOptions,
    progress: &dyn Progress,
) -> Vec<ChartCell> {
    let starts: Vec<Apex> = speeds
        .iter()
        .flat_map(|&speed| heights.iter().map(move |&height| Apex { height, speed }))
        .collect();
    let map = ApexMap::new(model, leg, 0.0);
    par_map(
        &starts,
        |&start| run_outcome(&map.at_energy(start.energy()), start, opts),
        progress,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use hopsim_core::integrate::Stats;
    use hopsim_core::model::{State, Touchdown};
    use hopsim_core::stance::{LiftOff, NumericalStance};

    /// A stance model that realises a given 1-D map `f` of apex heights on the energy level of
    /// the touchdown: `f(y)` is the next apex height from the apex at `y` (`None`: the step
    /// fails with `fall`).
    #[derive(Clone, Copy)]
    struct Synthetic(fn(f64) -> Option<f64>);

    impl StanceModel for Synthetic {
        fn name(&self) -> &'static str {
            "synthetic"
        }

        fn rest_length_return(&self, _k: f64, td: &Touchdown) -> Result<LiftOff, Failure> {
            let y = td.alpha.cos() + 0.5 * td.vy * td.vy;
            let e = y + 0.5 * td.vx * td.vx;
            let next = (self.0)(y).ok_or(Failure::Fall)?;
            if !(next > 0.0 && next < e) {
                return Err(Failure::Fall);
            }
            // A lift-off half-way up to the next apex, on the same energy level.
            let state = State {
                x: td.alpha.sin(),
                y: 0.5 * next,
                vx: (2.0 * (e - next)).sqrt(),
                vy: next.sqrt(),
            };
            Ok(LiftOff {
                duration: 1.0,
                state,
                max_compression: 0.0,
                energy_drift: 0.0,
                stats: Stats::default(),
                work: None,
            })
        }

        fn sample(&self, _k: f64, _td: &Touchdown, _times: &[f64]) -> Vec<State> {
            Vec::new()
        }
    }

    /// The map of `f` with the touchdown height `cos(alpha)` and energy `e`.
    fn synthetic(f: fn(f64) -> Option<f64>, alpha: f64, e: f64) -> ApexMap<Synthetic> {
        ApexMap::new(Synthetic(f), Leg { k: 1.0, alpha }, e)
    }

    fn fixed(y: f64, slope: f64) -> FixedPoint {
        FixedPoint {
            apex_height: y,
            slope,
            slope_error: 0.0,
            stable: slope.abs() < 1.0,
            residual: 0.0,
        }
    }

    /// Iterates `P_e` from `y` for `n` steps: the last height, or `None` after a failure.
    fn iterate<M: StanceModel>(map: &ApexMap<M>, mut y: f64, n: usize) -> Option<f64> {
        for _ in 0..n {
            y = map.next_height(y).ok()?;
        }
        Some(y)
    }

    /// The independent check of a basin: points just inside both ends converge to `y*` under
    /// `P_e`, points just outside do not (they fail or end elsewhere).
    fn check_by_iteration<M: StanceModel>(map: &ApexMap<M>, b: &Basin, delta: f64, n: usize) {
        let y_star = b.fixed_point;
        for y in [b.low.height + delta, b.high.height - delta] {
            let end = iterate(map, y, n);
            assert!(
                end.is_some_and(|e| (e - y_star).abs() < 1e-8),
                "from {y} (inside): {end:?}, y* = {y_star}"
            );
        }
        for y in [b.low.height - delta, b.high.height + delta] {
            let end = iterate(map, y, n);
            assert!(
                end.is_none_or(|e| (e - y_star).abs() > 1e-3),
                "from {y} (outside): {end:?}, y* = {y_star}"
            );
        }
    }

    #[test]
    fn logistic_flip_basin_is_the_unstable_point_and_its_preimage() {
        // x -> 2.5 x (1 - x) on y = 1 + x: stable fixed point x* = 0.6 (slope -0.5), unstable
        // x = 0 (slope 2.5); the basin of x* is (0, 1): the unstable point and its preimage.
        fn f(y: f64) -> Option<f64> {
            let x = y - 1.0;
            Some(1.0 + 2.5 * x * (1.0 - x))
        }
        let map = synthetic(f, 0.5, 3.0);
        let fps = [fixed(1.0, 2.5), fixed(1.6, -0.5)];
        let b = basin(&map, &fps, 1.6, &BasinOptions::default()).unwrap();
        eprintln!("{b:?}");
        assert_eq!(b.low.kind, BoundKind::FixedPoint);
        assert_eq!(b.high.kind, BoundKind::Preimage);
        assert!((b.low.height - 1.0).abs() < 1e-12);
        assert!((b.high.height - 2.0).abs() < 1e-9, "{}", b.high.height);
        // The preimage end maps onto the unstable fixed point.
        assert!((map.next_height(b.high.height).unwrap() - b.low.height).abs() < 1e-9);
        check_by_iteration(&map, &b, 1e-6, 400);
    }

    #[test]
    fn a_two_cycle_bounds_the_basin_of_a_subcritical_flip() {
        // d -> -0.5 d - 4 d^3 around c = 1.5: a 2-cycle at d = +-sqrt(1/8) bounds the basin.
        fn f(y: f64) -> Option<f64> {
            let d = y - 1.5;
            Some(1.5 - 0.5 * d - 4.0 * d * d * d)
        }
        let map = synthetic(f, 0.3, 3.0);
        let b = basin(&map, &[fixed(1.5, -0.5)], 1.5, &BasinOptions::default()).unwrap();
        eprintln!("{b:?}");
        let p = 0.125f64.sqrt();
        assert_eq!(
            (b.low.kind, b.high.kind),
            (BoundKind::TwoCycle, BoundKind::TwoCycle)
        );
        assert!((b.low.height - (1.5 - p)).abs() < 1e-9, "{}", b.low.height);
        assert!(
            (b.high.height - (1.5 + p)).abs() < 1e-9,
            "{}",
            b.high.height
        );
        // Each end maps onto the other.
        assert!((map.next_height(b.low.height).unwrap() - b.high.height).abs() < 1e-9);
        check_by_iteration(&map, &b, 1e-5, 2000);
    }

    #[test]
    fn failure_edges_and_their_preimages_bound_a_basin() {
        // y -> c - 0.8 (y - c), c = 1.5, defined below 1.8 only: the upper end is that edge,
        // the lower one its preimage 1.5 - 0.3 / 0.8 = 1.125.
        fn f(y: f64) -> Option<f64> {
            (y < 1.8).then_some(1.5 - 0.8 * (y - 1.5))
        }
        let map = synthetic(f, 0.5, 3.0);
        let b = basin(&map, &[fixed(1.5, -0.8)], 1.5, &BasinOptions::default()).unwrap();
        eprintln!("{b:?}");
        assert_eq!(b.high.kind, BoundKind::FailureEdge);
        assert_eq!(b.high.failure, Some(Failure::Fall));
        assert!((b.high.height - 1.8).abs() < 1e-9);
        assert_eq!(b.low.kind, BoundKind::Preimage);
        assert!((b.low.height - 1.125).abs() < 1e-9, "{}", b.low.height);
        assert!((map.next_height(b.low.height).unwrap() - b.high.height).abs() < 1e-9);
        check_by_iteration(&map, &b, 1e-6, 400);

        // A contraction defined everywhere: the basin is the admissible range.
        fn g(y: f64) -> Option<f64> {
            Some(1.5 + 0.5 * (y - 1.5))
        }
        let map = synthetic(g, 0.5, 3.0);
        let b = basin(&map, &[fixed(1.5, 0.5)], 1.5, &BasinOptions::default()).unwrap();
        assert_eq!(b.low.kind, BoundKind::FailureEdge);
        assert_eq!(b.low.failure, Some(Failure::Stumble));
        assert_eq!(b.low.height, 0.5f64.cos());
        assert!((b.high.height - 3.0).abs() < 1e-9);
        assert!((b.fraction(map.range().unwrap()) - 1.0).abs() < 1e-9);
    }

    #[test]
    fn seyfarth_basin_runs_from_the_touchdown_height_to_the_unstable_point() {
        // Measured: (0.927184, 1.337686): from the touchdown height (apexes lower stumble) up
        // to the unstable fixed point; P_e stays above the touchdown height (its minimum is
        // 0.9398) and below the unstable point on the left (P_e(0.9273) = 0.951).
        let s = hopsim_core::reference::seyfarth2002();
        let map = ApexMap::new(NumericalStance::default(), s.leg, s.energy());
        let search = map.fixed_points(&Default::default());
        let all = basins(&map, &search, &BasinOptions::default());
        assert_eq!(all.len(), 2);
        assert!(all[1].is_none(), "the unstable point has no basin");
        let b = all[0].unwrap();
        eprintln!("{b:?}");
        let (lo, hi) = map.range().unwrap();
        assert_eq!(b.low.kind, BoundKind::FailureEdge);
        assert_eq!(b.low.failure, Some(Failure::Stumble));
        assert_eq!(b.low.height, lo);
        assert_eq!(b.high.kind, BoundKind::FixedPoint);
        let y_u = search.fixed_points[1].apex_height;
        assert_eq!(b.high.height, y_u);
        assert!((map.next_height(b.high.height).unwrap() - y_u).abs() < 1e-9);
        // Just above the touchdown height the step succeeds, at it the leg cannot be placed.
        assert!(map.next_height(lo + 1e-9).is_ok());
        assert_eq!(map.next_height(lo), Err(Failure::Stumble));
        check_by_iteration(&map, &b, 1e-6, 300);
        assert!((b.fraction((lo, hi)) - (y_u - lo) / (hi - lo)).abs() < 1e-15);
        assert!(b.rounds <= 2 && b.evaluations < 400, "{b:?}");
    }

    /// The Seyfarth runner (80 kg, l0 1 m) at another speed and leg: `K` from `k` in kN/m,
    /// `alpha0` in degrees, apex 1 m at `v` m/s.
    fn runner(k_kn: f64, alpha0: f64, v: f64) -> ApexMap<NumericalStance> {
        let body = hopsim_core::model::Body::new(80.0, 1.0);
        let leg = Leg {
            k: body.dimensionless_stiffness(1000.0 * k_kn),
            alpha: hopsim_core::model::alpha_from_horizontal_deg(alpha0),
        };
        let start = Apex {
            height: 1.0,
            speed: body.froude(v),
        };
        ApexMap::new(NumericalStance::default(), leg, start.energy())
    }

    fn stable_basin(map: &ApexMap<NumericalStance>) -> Basin {
        let search = map.fixed_points(&Default::default());
        let p = search.fixed_points.iter().find(|p| p.stable).unwrap();
        basin(
            map,
            &search.fixed_points,
            p.apex_height,
            &Default::default(),
        )
        .unwrap()
    }

    #[test]
    fn flip_side_slip_basin_ends_at_the_preimage_of_the_touchdown_height() {
        // k 20 kN/m, alpha0 65 deg, apex 1 m at 7 m/s: y* = 0.919 with slope -0.77. Measured:
        // (0.906308, 0.956091): the touchdown height (below it the leg cannot be placed) and
        // above y* the height P_e maps onto it (from higher apexes the next one is too low).
        let map = runner(20.0, 65.0, 7.0);
        let b = stable_basin(&map);
        eprintln!("{b:?}");
        let (lo, _) = map.range().unwrap();
        assert_eq!(b.low.kind, BoundKind::FailureEdge);
        assert_eq!(b.low.height, lo);
        assert_eq!(b.high.kind, BoundKind::Preimage);
        assert!((map.next_height(b.high.height).unwrap() - lo).abs() < 1e-9);
        assert!(b.fixed_point - b.low.height < b.high.height - b.fixed_point);
        check_by_iteration(&map, &b, 1e-6, 400);
        // Just above the upper end the next apex is below the touchdown height: a stumble.
        let next = map.next_height(b.high.height + 1e-6).unwrap();
        assert_eq!(map.next_height(next), Err(Failure::Stumble));
    }

    #[test]
    fn a_slip_two_cycle_next_to_the_touchdown_height_bounds_the_basin() {
        // k 16 kN/m, alpha0 62 deg, apex 1 m at 7 m/s: slope -0.85 at y* = 0.9015; the
        // unstable 2-cycle (0.883105, 0.933397) lies within one scan cell of the touchdown
        // height 0.882948, where P_e(P_e(y)) - y is undefined.
        let map = runner(16.0, 62.0, 7.0);
        let b = stable_basin(&map);
        eprintln!("{b:?}");
        assert_eq!(
            (b.low.kind, b.high.kind),
            (BoundKind::TwoCycle, BoundKind::TwoCycle)
        );
        let p = |y: f64| map.next_height(y).unwrap();
        assert!((p(b.low.height) - b.high.height).abs() < 1e-9);
        assert!((p(b.high.height) - b.low.height).abs() < 1e-9);
        assert!(b.rounds < 10, "{b:?}");
        check_by_iteration(&map, &b, 1e-6, 2000);
    }

    #[test]
    fn chart_outcomes_agree_with_the_basin_on_the_energy_level() {
        let s = hopsim_core::reference::seyfarth2002();
        let model = NumericalStance::default();
        let map = ApexMap::new(model, s.leg, s.energy());
        let search = map.fixed_points(&Default::default());
        let b = basin(
            &map,
            &search.fixed_points,
            search.fixed_points[0].apex_height,
            &Default::default(),
        )
        .unwrap();
        let e = s.energy();
        let opts = ChartOptions::default();
        let at = |y: f64| run_outcome(&map, Apex::at_energy(y, e).unwrap(), &opts);
        assert_eq!(at(b.low.height + 1e-3).outcome, StartOutcome::Converged);
        assert_eq!(at(b.high.height - 1e-3).outcome, StartOutcome::Converged);
        let above = at(b.high.height + 1e-3);
        assert_eq!(above.outcome, StartOutcome::Failed, "{above:?}");
        let below = at(b.low.height - 1e-3);
        assert_eq!(below.failure, Some(Failure::Stumble));
        assert_eq!(below.steps, 0);
        // The chart is the same on one and two threads.
        let heights = [0.9, 1.0, 1.2, 1.4];
        let speeds = [1.2, 1.6, 2.0];
        let run = |n: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .unwrap()
                .install(|| chart(model, s.leg, &heights, &speeds, &opts, &()))
        };
        let (a, c) = (run(1), run(2));
        assert_eq!(a, c);
        assert_eq!(a.len(), 12);
        assert_eq!(
            a[4].start,
            Apex {
                height: 0.9,
                speed: 1.6
            }
        );
        assert!(a.iter().any(|c| c.outcome == StartOutcome::Converged));
        assert!(a.iter().any(|c| c.outcome == StartOutcome::Failed));
    }
}
