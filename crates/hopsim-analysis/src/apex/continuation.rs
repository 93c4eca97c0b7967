//! Continuation of the fixed points of `P_e` in a parameter (start apex speed, angle of attack,
//! stiffness): every branch of `g(y, p) = P_e(y; p) - y = 0` followed by pseudo-arclength
//! continuation, with the slope `P_e'(y*)` and stability along it and its events located on the
//! branch (`fold`, `flip`, `boundary`).
//!
//! The branches start from fixed-point searches ([`ApexMap::fixed_points`]) at both ends of the
//! parameter interval and at a few values in between (to catch closed branches, isolas, that
//! reach neither end); a search result that lies on a branch already traced is not traced again.
//! Along a branch, each step predicts along the tangent and corrects with Newton's method
//! (chord form: the Jacobian of the last point) on the augmented system
//! `g(u) = 0, t . (u - u_pred) = 0`, `u = (y, q)` with `q = (p - a) / (b - a)`; the 2x2 linear
//! solves use nalgebra. Derivatives are central differences of [`ApexMap::next_height`]: the
//! slope in `y` Richardson-extrapolated (as in the fixed-point search), the one in `p` plain.
//!
//! Events are located on the branch between two of its points by the Illinois variant of regula
//! falsi on a test function of the points obtained by correcting onto the hyperplanes
//! orthogonal to the chord: `slope - 1` for a fold (saddle-node: the branch turns in `p`),
//! `slope + 1` for a flip (period doubling). A `boundary` is where the map becomes undefined
//! on the branch (the edge of the admissible range or a failure region): the last point on the
//! branch before the corrector meets an undefined map, found by bisection of the step to
//! `min_step` (in units of the scaled arclength).

use super::fixed_point::FixedPointOptions;
use super::map::ApexMap;
use hopsim_core::model::{Body, Leg};
use hopsim_core::stance::StanceModel;
use nalgebra::{Matrix2, Vector2};
use serde::Serialize;

hopsim_core::choice! {
    /// The parameter of a continuation, in the unit its name says.
    pub enum Param: "parameter" {
        /// The start apex speed in m/s at the start apex height: the system energy.
        ApexSpeed = "apex-speed": "start apex speed in m/s at the scenario's start apex height (the system energy)",
        /// The angle of attack in degrees from the horizontal.
        Alpha0Deg = "alpha0-deg": "angle of attack alpha0 in degrees from the HORIZONTAL",
        /// The angle of attack in radians from the vertical.
        AlphaRad = "alpha-rad": "angle of attack alpha in radians from the VERTICAL",
        /// The leg stiffness in kN/m.
        KKn = "k-kn": "leg stiffness k in kN/m",
        /// The dimensionless leg stiffness.
        BigK = "K": "dimensionless leg stiffness K = k l0 / (m g)",
        /// The system energy in J.
        EnergyJ = "energy-j": "system energy E in J",
    }
}

impl Param {
    /// The axis label of the parameter, with its unit.
    pub fn label(&self) -> &'static str {
        match self {
            Param::ApexSpeed => "start apex speed (m/s)",
            Param::Alpha0Deg => "angle of attack alpha0 (deg, from horizontal)",
            Param::AlphaRad => "angle of attack alpha (rad, from vertical)",
            Param::KKn => "leg stiffness k (kN/m)",
            Param::BigK => "dimensionless stiffness K = k l0 / (m g)",
            Param::EnergyJ => "system energy E (J)",
        }
    }

    /// The open interval of admissible values, in the parameter's unit.
    pub fn domain(&self) -> (f64, f64) {
        match self {
            Param::ApexSpeed | Param::KKn | Param::BigK | Param::EnergyJ => (0.0, f64::INFINITY),
            Param::Alpha0Deg => (0.0, 90.0),
            Param::AlphaRad => (0.0, std::f64::consts::FRAC_PI_2),
        }
    }
}

hopsim_core::choice! {
    /// What happens at a point of a branch.
    pub enum EventKind: "event" {
        /// Saddle-node: the slope passes +1 and the branch turns in the parameter.
        Fold = "fold": "saddle-node: the slope passes +1, the branch turns in the parameter",
        /// Period doubling: the slope passes -1.
        Flip = "flip": "period doubling: the slope passes -1",
        /// The map becomes undefined on the branch (admissible range or failure region).
        Boundary = "boundary": "the branch reaches the edge of the admissible range or a failure region",
        /// A complex pair of eigenvalues of a two-dimensional map crosses the unit circle.
        NeimarkSacker = "neimark_sacker": "a complex pair of eigenvalues of the full-state map crosses the unit circle (torus bifurcation)",
    }
}

/// What a family's parameter sets, in dimensionless form.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Axis {
    /// The apex speed (Froude) at a fixed apex height: the energy `height + V^2 / 2`.
    ApexSpeed { height: f64 },
    /// The angle of attack from the vertical, rad.
    Alpha,
    /// The dimensionless stiffness.
    K,
    /// The dimensionless system energy.
    Energy,
}

/// A one-parameter family of apex maps: a base map whose energy, angle of attack or stiffness
/// is set by the parameter `p` (dimensionless value `scale p + offset`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Family<M> {
    base: ApexMap<M>,
    axis: Axis,
    scale: f64,
    offset: f64,
}

impl<M: StanceModel + Copy> Family<M> {
    /// The family of `base` in `param` (in the parameter's own unit) for the runner `body`;
    /// `start_height` is the dimensionless start apex height at which `apex-speed` sets the
    /// energy.
    pub fn new(base: ApexMap<M>, param: Param, body: &Body, start_height: f64) -> Self {
        let (axis, scale, offset) = match param {
            Param::ApexSpeed => (
                Axis::ApexSpeed {
                    height: start_height,
                },
                1.0 / body.speed_scale(),
                0.0,
            ),
            Param::Alpha0Deg => (
                Axis::Alpha,
                -std::f64::consts::PI / 180.0,
                std::f64::consts::FRAC_PI_2,
            ),
            Param::AlphaRad => (Axis::Alpha, 1.0, 0.0),
            Param::KKn => (Axis::K, body.dimensionless_stiffness(1000.0), 0.0),
            Param::BigK => (Axis::K, 1.0, 0.0),
            Param::EnergyJ => (Axis::Energy, 1.0 / body.energy_scale(), 0.0),
        };
        Family {
            base,
            axis,
            scale,
            offset,
        }
    }

    /// The family of `base` in the start apex speed, in units of `speed_unit` times the
    /// speed unit `sqrt(g l0)` (1 for Froude numbers; `sqrt(g l0)` in m/s for speeds in m/s), at
    /// the dimensionless start apex height `start_height`.
    pub fn apex_speed(base: ApexMap<M>, start_height: f64, speed_unit: f64) -> Self {
        Family {
            base,
            axis: Axis::ApexSpeed {
                height: start_height,
            },
            scale: 1.0 / speed_unit,
            offset: 0.0,
        }
    }

    /// The map at parameter value `p`; `None` outside the parameter's domain (a speed, a
    /// stiffness not positive, an angle outside (0, pi/2)).
    pub fn map_at(&self, p: f64) -> Option<ApexMap<M>> {
        let x = self.scale * p + self.offset;
        if !x.is_finite() {
            return None;
        }
        let leg = self.base.leg();
        match self.axis {
            Axis::ApexSpeed { height } => {
                (x > 0.0).then(|| self.base.at_energy(height + 0.5 * x * x))
            }
            Axis::Alpha => (x > 0.0 && x < std::f64::consts::FRAC_PI_2)
                .then(|| self.base.with_leg(Leg { alpha: x, ..leg })),
            Axis::K => (x > 0.0).then(|| self.base.with_leg(Leg { k: x, ..leg })),
            Axis::Energy => (x > leg.alpha.cos()).then(|| self.base.at_energy(x)),
        }
    }

    /// The dimensionless system energy at parameter value `p`.
    pub fn energy_at(&self, p: f64) -> f64 {
        match self.axis {
            Axis::ApexSpeed { height } => {
                let x = self.scale * p + self.offset;
                height + 0.5 * x * x
            }
            Axis::Energy => self.scale * p + self.offset,
            _ => self.base.energy(),
        }
    }
}

/// Settings of a continuation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ContinuationOptions {
    /// Parameter values strictly inside the interval, evenly spaced, at which fixed points are
    /// searched for as starts of branches besides the two ends (default 5).
    pub interior_seeds: usize,
    /// The fixed-point search at each seed value (default: that of [`ApexMap::fixed_points`]).
    pub seed_search: FixedPointOptions,
    /// First step along a branch, in the scaled arclength of `(y, q)` (default 0.02).
    pub initial_step: f64,
    /// Largest step (default 0.1).
    pub max_step: f64,
    /// Smallest step: a branch ends when a step this short fails; also the resolution of a
    /// boundary (default 1e-8).
    pub min_step: f64,
    /// A failed step is halved down to this length; then the farthest step that succeeds is
    /// found by bisection (default 1e-4).
    pub boundary_step: f64,
    /// Largest angle between the tangents of two consecutive points, rad (default 0.3); a step
    /// that turns more is retaken shorter.
    pub max_turn: f64,
    /// Largest number of points of one branch (default 20000).
    pub max_points: usize,
    /// A branch is followed while the steepness `|P_e'(y) - 1| sqrt(y - cos(alpha))` (half the
    /// derivative of `g` in the touchdown's vertical speed over `sqrt(2)`) stays below
    /// `max_steepness` (default 1e4). Beyond, its fixed points are violently unstable and
    /// `P_e` is so steep (near a singular edge of the map, where the body comes close to the
    /// foot or the ground) that the corrector needs very short steps. A slope that diverges
    /// only because the touchdown grazes (`y -> cos(alpha)`) keeps a finite steepness.
    pub max_steepness: f64,
    /// The corrector stops when `|g| <= tolerance` (default 1e-10).
    pub tolerance: f64,
    /// Width of the final bracket of an event in the scaled arclength (default 1e-9).
    pub event_tolerance: f64,
    /// Step in `q` of the central difference `dg/dq` (default 1e-4).
    pub param_step: f64,
}

impl Default for ContinuationOptions {
    fn default() -> Self {
        ContinuationOptions {
            interior_seeds: 5,
            seed_search: FixedPointOptions::default(),
            initial_step: 0.02,
            max_step: 0.1,
            min_step: 1e-8,
            boundary_step: 1e-4,
            max_turn: 0.3,
            max_points: 20_000,
            max_steepness: 1e4,
            tolerance: 1e-10,
            event_tolerance: 1e-9,
            param_step: 1e-4,
        }
    }
}

/// A point of a branch.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BranchPoint {
    /// The parameter value, in the parameter's unit.
    pub param: f64,
    /// The dimensionless apex height `y*` of the fixed point.
    pub apex_height: f64,
    /// `P_e'(y*)`; NaN where it cannot be told (its error estimate is above 1e-3 of its
    /// size: close to the edge of the admissible range, where the difference steps shrink).
    pub slope: f64,
    /// `|slope| < 1` (false where the slope cannot be told).
    pub stable: bool,
    /// The event located at this point, if any.
    pub event: Option<EventKind>,
}

/// A branch of fixed points, its points in order along it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Branch {
    /// The points, including the located events.
    pub points: Vec<BranchPoint>,
    /// Whether the branch is a closed curve (the last point is the first one again).
    pub closed: bool,
}

/// An event on a branch.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Event {
    /// What happens.
    pub kind: EventKind,
    /// Where, in the parameter's unit.
    pub param: f64,
    /// The dimensionless apex height of the fixed point there.
    pub apex_height: f64,
    /// The slope there (+1 at a fold, -1 at a flip).
    pub slope: f64,
    /// Index of the branch.
    pub branch: usize,
}

/// Everything a continuation finds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Continuation {
    /// The parameter interval `(a, b)`.
    pub param_range: (f64, f64),
    /// The branches, in the order they were found.
    pub branches: Vec<Branch>,
    /// The events, branch by branch in order along each.
    pub events: Vec<Event>,
    /// Evaluations of `P_e` (searches, continuation, derivatives, events).
    pub evaluations: usize,
}

impl Continuation {
    /// The smallest and largest parameter values at which some branch has a stable fixed
    /// point (the ends of stable stretches are the located events), or `None` when no point
    /// of any branch is stable.
    pub fn stable_param_range(&self) -> Option<(f64, f64)> {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for b in &self.branches {
            let pts = &b.points;
            for (i, p) in pts.iter().enumerate() {
                let next_to_stable = p.event.is_some()
                    && (i > 0 && pts[i - 1].stable || pts.get(i + 1).is_some_and(|q| q.stable));
                if p.stable || next_to_stable {
                    lo = lo.min(p.param);
                    hi = hi.max(p.param);
                }
            }
        }
        (lo <= hi).then_some((lo, hi))
    }
}

/// Derivatives of `G(w, q) = g(cos(alpha) + w^2, q)` at a point of a branch.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Jet {
    /// `dG/dw`.
    gw: f64,
    /// `dG/dq`.
    gq: f64,
    /// `P_e'(y) = 1 + G_w / (2 w)`.
    slope: f64,
    /// Error estimate of `slope`: evaluation noise (`3 noise / h`, over `2 w`), plus the
    /// truncation error of the Richardson step where it was taken.
    slope_error: f64,
}

impl Jet {
    /// The unit tangent `(-G_q, G_w) / |grad G|`.
    fn tangent(&self) -> Vector2<f64> {
        Vector2::new(-self.gq, self.gw).normalize()
    }

    /// Whether the slope is known well enough to judge stability (near the edge of the
    /// admissible range the difference steps shrink and the noise takes over).
    fn reliable(&self) -> bool {
        self.slope_error <= 1e-3 * self.slope.abs().max(1.0)
    }
}

/// A point of a branch while tracing: `u = (w, q)`, the derivatives there and its event.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Node {
    u: Vector2<f64>,
    jet: Jet,
    event: Option<EventKind>,
}

/// Why a corrector failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Fail {
    /// The map is undefined at an iterate (or it left the admissible range).
    Undefined,
    /// The iteration does not converge.
    NoConvergence,
}

/// How one direction of a branch ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum End {
    /// At an end of the parameter interval.
    Interval,
    /// Back at its start: a closed branch.
    Closed,
    /// The map becomes undefined: a boundary event at the last point.
    Boundary,
    /// The map becomes undefined right beyond the start: the start is the boundary.
    StartBoundary,
    /// Steps down to `min_step` fail with the map defined, too many points, or the branch
    /// steeper than `max_steepness`.
    Stall,
}

/// The continuation's state: the family on `[a, b]` in the coordinates `u = (w, q)`,
/// `y = cos(alpha(q)) + w^2` (`w` is the touchdown's vertical speed over `sqrt(2)`: the map is
/// smooth in it up to a grazing touchdown, where it has a square root in `y`), and
/// `q = (p - a) / (b - a)`.
struct Tracer<'a, M> {
    family: &'a Family<M>,
    a: f64,
    b: f64,
    opts: &'a ContinuationOptions,
    evaluations: usize,
}

impl<M: StanceModel + Copy> Tracer<'_, M> {
    fn param(&self, q: f64) -> f64 {
        self.a + q * (self.b - self.a)
    }

    /// The map at `q` and its admissible range.
    fn map(&self, q: f64) -> Option<(ApexMap<M>, (f64, f64))> {
        let m = self.family.map_at(self.param(q))?;
        let r = m.range()?;
        Some((m, r))
    }

    /// The apex height of `u`.
    fn height(&self, u: &Vector2<f64>) -> f64 {
        self.map(u[1])
            .map_or(f64::NAN, |(_, (lo, _))| lo + u[0] * u[0])
    }

    /// `G(u)`: `P_e(y) - y` at `y = cos(alpha) + w^2`, `None` for `w <= 0` or outside the range.
    fn g(&mut self, u: &Vector2<f64>) -> Option<f64> {
        let (w, q) = (u[0], u[1]);
        if w.is_nan() || w <= 0.0 {
            return None;
        }
        let (map, (lo, hi)) = self.map(q)?;
        let y = lo + w * w;
        if y >= hi {
            return None;
        }
        self.evaluations += 1;
        map.next_height(y).ok().map(|v| v - y)
    }

    /// The derivatives of `G` at `u` (a point where it is defined): central differences, in
    /// `w` Richardson-extrapolated when `precise`.
    fn jet(&mut self, u: &Vector2<f64>, precise: bool) -> Option<Jet> {
        let (gw, slope, slope_error) = self.slope(u, precise)?;
        let (w, q) = (u[0], u[1]);
        let mut hq = self.opts.param_step;
        for _ in 0..6 {
            let vals = (|| {
                Some([
                    self.g(&Vector2::new(w, q + hq))?,
                    self.g(&Vector2::new(w, q - hq))?,
                ])
            })();
            if let Some([a, b]) = vals {
                return Some(Jet {
                    gw,
                    gq: (a - b) / (2.0 * hq),
                    slope,
                    slope_error,
                });
            }
            hq /= 8.0;
        }
        None
    }

    /// `(G_w, slope, slope error)` at `u`, by central differences in `w` (Richardson-
    /// extrapolated when `precise`).
    fn slope(&mut self, u: &Vector2<f64>, precise: bool) -> Option<(f64, f64, f64)> {
        let (w, q) = (u[0], u[1]);
        let (_, (lo, hi)) = self.map(q)?;
        let w_max = (hi - lo).sqrt();
        let noise = self.opts.seed_search.map_noise;
        let mut h = self
            .opts
            .seed_search
            .slope_step
            .min(0.5 * w)
            .min(0.5 * (w_max - w));
        let mut gw = None;
        for _ in 0..6 {
            let at = |d: f64| Vector2::new(w + d, q);
            let vals = if precise {
                (|| {
                    Some([
                        self.g(&at(h))?,
                        self.g(&at(-h))?,
                        self.g(&at(0.5 * h))?,
                        self.g(&at(-0.5 * h))?,
                    ])
                })()
            } else {
                (|| Some([self.g(&at(h))?, self.g(&at(-h))?, 0.0, 0.0]))()
            };
            if let Some([a, b, c, d]) = vals {
                let d1 = (a - b) / (2.0 * h);
                gw = Some(if precise {
                    let d2 = (c - d) / h;
                    (
                        (4.0 * d2 - d1) / 3.0,
                        (d2 - d1).abs() / 3.0 + 3.0 * noise / h,
                    )
                } else {
                    (d1, 3.0 * noise / h)
                });
                break;
            }
            h /= 8.0;
        }
        let (gw, gw_error) = gw?;
        Some((gw, 1.0 + gw / (2.0 * w), gw_error / (2.0 * w)))
    }

    /// Newton (chord) iteration from `pred` for `G(u) = 0` on the hyperplane through `pred`
    /// orthogonal to `n`, with the derivatives `jet` (of a nearby point). Returns the point and
    /// the number of iterations.
    fn correct(
        &mut self,
        pred: Vector2<f64>,
        n: Vector2<f64>,
        jet: &Jet,
    ) -> Result<(Vector2<f64>, usize), Fail> {
        // The first row (the derivatives of G) gets Broyden's rank-one updates from the
        // iterates; the second row (the hyperplane) is exact.
        let mut grad = Vector2::new(jet.gw, jet.gq);
        // |G| / |grad G| is the distance to the branch: where P_e is steep, the noise of its
        // evaluations is amplified by the slope.
        let tol = self.opts.tolerance * (1.0 + grad.norm());
        let mut u = pred;
        let mut last: Option<(Vector2<f64>, f64)> = None;
        let mut last_size = f64::INFINITY;
        for it in 0..12 {
            let g = self.g(&u).ok_or(Fail::Undefined)?;
            if let Some((du, g_before)) = last {
                let d2 = du.norm_squared();
                if d2 > 0.0 {
                    grad += du * ((g - g_before - grad.dot(&du)) / d2);
                }
            }
            let m = Matrix2::new(grad[0], grad[1], n[0], n[1]);
            let r = Vector2::new(g, n.dot(&(u - pred)));
            let step = m.lu().solve(&r).ok_or(Fail::NoConvergence)?;
            let size = step.amax();
            if g.abs() <= tol && (size < 1e-9 || g.abs() <= 0.01 * tol) {
                return Ok((u, it));
            }
            if !size.is_finite() || it > 1 && size > 0.7 * last_size {
                return Err(Fail::NoConvergence);
            }
            last_size = size;
            last = Some((-step, g));
            u -= step;
        }
        Err(Fail::NoConvergence)
    }

    /// The fixed point at `q` near `w` (Newton in `w` with the derivative `gw`).
    fn land(&mut self, mut w: f64, q: f64, gw: f64) -> Option<Vector2<f64>> {
        let tol = self.opts.tolerance * (1.0 + gw.abs());
        for _ in 0..20 {
            let u = Vector2::new(w, q);
            let g = self.g(&u)?;
            if g.abs() <= tol {
                return Some(u);
            }
            w -= g / gw;
        }
        None
    }

    /// A node at `u` (where `G(u) = 0`), or `None` where the derivatives are undefined.
    fn node(&mut self, u: Vector2<f64>, precise: bool) -> Option<Node> {
        Some(Node {
            u,
            jet: self.jet(&u, precise)?,
            event: None,
        })
    }

    /// One direction of the branch from `start` along `dir` (a unit tangent). Returns the new
    /// nodes in order and how the direction ended.
    fn trace(&mut self, start: &Node, dir: Vector2<f64>) -> (Vec<Node>, End) {
        let opts = *self.opts;
        let mut out: Vec<Node> = Vec::new();
        let mut cur = *start;
        let mut t = dir;
        let mut h = opts.initial_step;
        let mut arc = 0.0;
        let mut failed_before = false;
        let inside = |q: f64| (0.0..=1.0).contains(&q);
        loop {
            if out.len() >= opts.max_points {
                return (out, End::Stall);
            }
            let at_end = cur.u[1].abs() < 1e-12 || (cur.u[1] - 1.0).abs() < 1e-12;
            if at_end && !inside(cur.u[1] + h * t[1]) {
                return (out, End::Interval);
            }
            let step = |tr: &mut Self, h: f64| -> Option<(Node, usize)> {
                let (u, its) = tr.correct(cur.u + h * t, t, &cur.jet).ok()?;
                Some((tr.node(u, false)?, its))
            };
            let (n, its) = match step(self, h) {
                Some(ok) => ok,
                None if h > opts.boundary_step => {
                    // A long step into a failure region next to the branch, or one the
                    // corrector cannot follow: shorter.
                    h *= 0.5;
                    failed_before = true;
                    continue;
                }
                None => {
                    // Bisect the step for the farthest point the corrector reaches.
                    let (mut lo, mut hi) = (0.0, h);
                    let mut best: Option<Node> = None;
                    while hi - lo > opts.min_step {
                        let mid = 0.5 * (lo + hi);
                        match step(self, mid) {
                            Some((n, _)) => {
                                lo = mid;
                                best = Some(n);
                            }
                            None => hi = mid,
                        }
                    }
                    let Some(n) = best.filter(|_| lo >= 2.0 * opts.min_step) else {
                        // No step beyond the current point: a boundary when the map is
                        // undefined right ahead.
                        if !self.undefined_ahead(&cur, t) {
                            return (out, End::Stall);
                        }
                        match out.last_mut() {
                            Some(last) => last.event = Some(EventKind::Boundary),
                            None => return (out, End::StartBoundary),
                        }
                        return (out, End::Boundary);
                    };
                    if !inside(n.u[1]) {
                        return self.finish_at_end(out, &cur, n);
                    }
                    // Keep going from there, with short steps: the boundary is near or the
                    // failure region is close to the branch.
                    t = oriented(n.jet.tangent(), t);
                    arc += (n.u - cur.u).norm();
                    out.push(n);
                    cur = n;
                    h = 0.5 * lo;
                    failed_before = true;
                    continue;
                }
            };
            let tn = oriented(n.jet.tangent(), t);
            if tn.dot(&t) < opts.max_turn.cos() && h > 4.0 * opts.min_step {
                h *= 0.5;
                failed_before = true;
                continue;
            }
            if !inside(n.u[1]) {
                return self.finish_at_end(out, &cur, n);
            }
            // Back at the start of a closed branch?
            let seg = n.u - cur.u;
            arc += seg.norm();
            if arc > 4.0 * opts.max_step.max(h)
                && distance_to_segment(&start.u, &cur.u, &n.u) < 0.1 * seg.norm() + 1e-9
            {
                out.push(n);
                out.push(*start);
                return (out, End::Closed);
            }
            out.push(n);
            if 0.5 * n.jet.gw.abs() > opts.max_steepness {
                return (out, End::Stall);
            }
            cur = n;
            t = tn;
            if its <= 4 && !failed_before {
                h = (1.5 * h).min(opts.max_step);
            }
            failed_before = false;
        }
    }

    /// Whether the map is undefined a few `min_step` ahead of `cur` along `t`.
    fn undefined_ahead(&mut self, cur: &Node, t: Vector2<f64>) -> bool {
        [16.0, 256.0]
            .iter()
            .any(|k| self.g(&(cur.u + k * self.opts.min_step * t)).is_none())
    }

    /// The last step left the interval: the point at the end it crossed.
    fn finish_at_end(&mut self, mut out: Vec<Node>, cur: &Node, next: Node) -> (Vec<Node>, End) {
        let q_end = if next.u[1] > 1.0 { 1.0 } else { 0.0 };
        let s = (q_end - cur.u[1]) / (next.u[1] - cur.u[1]);
        let w0 = cur.u[0] + s * (next.u[0] - cur.u[0]);
        let gw = 0.5 * (cur.jet.gw + next.jet.gw);
        if let Some(n) = self.land(w0, q_end, gw).and_then(|u| self.node(u, false)) {
            out.push(n);
        }
        (out, End::Interval)
    }

    /// The events between consecutive nodes, each located on the branch.
    fn locate_events(&mut self, nodes: &[Node]) -> Vec<Node> {
        let mut out = Vec::with_capacity(nodes.len());
        for (i, n) in nodes.iter().enumerate() {
            out.push(*n);
            let Some(m) = nodes.get(i + 1) else { break };
            let (sa, sb) = (n.jet.slope, m.jet.slope);
            if !(n.jet.reliable() && m.jet.reliable()) {
                // Next to a grazing touchdown the slope diverges: no event to tell.
                continue;
            }
            let mut found = Vec::new();
            for (kind, level) in [(EventKind::Fold, 1.0), (EventKind::Flip, -1.0)] {
                if (sa - level) * (sb - level) < 0.0 {
                    if let Some((s, node)) = self.locate(n, m, level) {
                        let event = Some(kind);
                        found.push((s, Node { event, ..node }));
                    }
                }
            }
            found.sort_by(|a, b| a.0.total_cmp(&b.0));
            out.extend(found.into_iter().map(|f| f.1));
        }
        out
    }

    /// The point between nodes `a` and `b` where the slope is `level`: Illinois on the
    /// fraction `s` of the chord, each trial corrected onto the branch orthogonally to it,
    /// with Richardson-extrapolated slopes.
    fn locate(&mut self, a: &Node, b: &Node, level: f64) -> Option<(f64, Node)> {
        let chord = b.u - a.u;
        let len = chord.norm();
        if len == 0.0 {
            return None;
        }
        let n = chord / len;
        let (mut s0, mut f0) = (0.0, self.slope(&a.u, true)?.1 - level);
        let (mut s1, mut f1) = (1.0, self.slope(&b.u, true)?.1 - level);
        if f0 * f1 >= 0.0 {
            // The sign change of the plain differences was noise.
            return None;
        }
        let mut best: Option<(f64, Node, f64)> = None;
        let mut side = 0i8;
        for _ in 0..100 {
            if (s1 - s0) * len <= self.opts.event_tolerance {
                break;
            }
            let mut s = s1 - f1 * (s1 - s0) / (f1 - f0);
            if !(s > s0 && s < s1) {
                s = 0.5 * (s0 + s1);
            }
            let jet = Jet {
                gw: a.jet.gw + s * (b.jet.gw - a.jet.gw),
                gq: a.jet.gq + s * (b.jet.gq - a.jet.gq),
                ..a.jet
            };
            let (u, _) = self.correct(a.u + s * chord, n, &jet).ok()?;
            let (gw, slope, slope_error) = self.slope(&u, true)?;
            let node = Node {
                u,
                jet: Jet {
                    gw,
                    slope,
                    slope_error,
                    ..jet
                },
                event: None,
            };
            let f = slope - level;
            if best.as_ref().is_none_or(|b| f.abs() < b.2.abs()) {
                best = Some((s, node, f));
            }
            if f == 0.0 {
                break;
            }
            if (f > 0.0) == (f0 > 0.0) {
                s0 = s;
                f0 = f;
                if side == -1 {
                    f1 *= 0.5;
                }
                side = -1;
            } else {
                s1 = s;
                f1 = f;
                if side == 1 {
                    f0 *= 0.5;
                }
                side = 1;
            }
        }
        // A located event has its slope at the level, and known well.
        best.filter(|b| b.2.abs() < 1e-6 && b.1.jet.reliable())
            .map(|(s, node, _)| (s, node))
    }
}

/// `t` turned to point along `prev`.
fn oriented(t: Vector2<f64>, prev: Vector2<f64>) -> Vector2<f64> {
    if t.dot(&prev) < 0.0 {
        -t
    } else {
        t
    }
}

/// Distance from `p` to the segment `[a, b]`.
fn distance_to_segment(p: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    let ab = b - a;
    let l2 = ab.norm_squared();
    let s = if l2 > 0.0 {
        ((p - a).dot(&ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + s * ab - p).norm()
}

/// Follows every branch of fixed points of `P_e` in the family's parameter over `[a, b]`
/// (`a < b`, in the parameter's unit); see the module documentation.
///
/// ```
/// use hopsim_analysis::apex::continuation::{continuation, ContinuationOptions, EventKind, Family, Param};
/// use hopsim_core::apex::ApexMap;
/// use hopsim_core::reference::seyfarth2002;
/// use hopsim_core::stance::NumericalStance;
///
/// // The Seyfarth et al. (2002) runner from a 1 m apex at 3 to 8 m/s.
/// let s = seyfarth2002();
/// let map = ApexMap::new(NumericalStance::default(), s.leg, s.energy());
/// let family = Family::new(map, Param::ApexSpeed, &s.body, s.start.height);
/// let c = continuation(&family, (3.0, 8.0), &ContinuationOptions::default());
/// let (lo, hi) = c.stable_param_range().unwrap();
/// assert!(lo < 5.0 && 5.0 < hi);
/// assert!(c.events.iter().any(|e| e.kind == EventKind::Fold));
/// assert!(c.events.iter().any(|e| e.kind == EventKind::Flip));
/// ```
pub fn continuation<M: StanceModel + Copy>(
    family: &Family<M>,
    (a, b): (f64, f64),
    opts: &ContinuationOptions,
) -> Continuation {
    let mut tr = Tracer {
        family,
        a,
        b,
        opts,
        evaluations: 0,
    };
    let mut branches: Vec<Vec<Node>> = Vec::new();
    let mut closed: Vec<bool> = Vec::new();
    if !a.is_finite() || !b.is_finite() || a >= b {
        return Continuation {
            param_range: (a, b),
            branches: Vec::new(),
            events: Vec::new(),
            evaluations: 0,
        };
    }
    let n_seeds = opts.interior_seeds + 2;
    let mut qs: Vec<f64> = vec![0.0, 1.0];
    qs.extend((1..n_seeds - 1).map(|i| i as f64 / (n_seeds - 1) as f64));
    for q in qs {
        let Some((map, _)) = tr.map(q) else { continue };
        let search = map.fixed_points(&opts.seed_search);
        tr.evaluations += search.evaluations;
        let Some((lo, _)) = search.range else {
            continue;
        };
        for fp in &search.fixed_points {
            let u = Vector2::new((fp.apex_height - lo).sqrt(), q);
            if branches.iter().any(|br| on_branch(&mut tr, br, &u)) {
                continue;
            }
            let Some(mut seed) = tr.node(u, false) else {
                continue;
            };
            let t = seed.jet.tangent();
            let (fwd, end) = tr.trace(&seed, t);
            let mut nodes: Vec<Node> = Vec::new();
            let is_closed = end == End::Closed;
            let mut start_boundary = end == End::StartBoundary;
            if !is_closed {
                let (back, end) = tr.trace(&seed, -t);
                start_boundary |= end == End::StartBoundary;
                nodes.extend(back.into_iter().rev());
            }
            if start_boundary {
                seed.event = Some(EventKind::Boundary);
            }
            nodes.push(seed);
            nodes.extend(fwd);
            let nodes = tr.locate_events(&nodes);
            branches.push(nodes);
            closed.push(is_closed);
        }
    }
    let mut events = Vec::new();
    let out: Vec<Branch> = branches
        .iter()
        .zip(&closed)
        .enumerate()
        .map(|(i, (nodes, &closed))| {
            let points: Vec<BranchPoint> = nodes
                .iter()
                .map(|n| {
                    let slope = if n.jet.reliable() {
                        n.jet.slope
                    } else {
                        f64::NAN
                    };
                    BranchPoint {
                        param: tr.param(n.u[1]),
                        apex_height: tr.height(&n.u),
                        slope,
                        stable: slope.abs() < 1.0,
                        event: n.event,
                    }
                })
                .collect();
            for p in &points {
                if let Some(kind) = p.event {
                    events.push(Event {
                        kind,
                        param: p.param,
                        apex_height: p.apex_height,
                        slope: p.slope,
                        branch: i,
                    });
                }
            }
            Branch { points, closed }
        })
        .collect();
    Continuation {
        param_range: (a, b),
        branches: out,
        events,
        evaluations: tr.evaluations,
    }
}

/// Whether the fixed point `u` lies on the traced branch `nodes`: near one of its chords, and
/// the corrector from its projection on the chord, on the hyperplane through `u` orthogonal to
/// the chord, converges to `u`.
fn on_branch<M: StanceModel + Copy>(
    tr: &mut Tracer<'_, M>,
    nodes: &[Node],
    u: &Vector2<f64>,
) -> bool {
    for w in nodes.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let ab = b.u - a.u;
        let len = ab.norm();
        if len == 0.0 {
            if (a.u - u).norm() < 1e-7 {
                return true;
            }
            continue;
        }
        let s = (u - a.u).dot(&ab) / (len * len);
        if !(-0.1..=1.1).contains(&s) {
            continue;
        }
        let proj = a.u + s * ab;
        if (proj - u).norm() > 0.5 * len + 1e-6 {
            continue;
        }
        let jet = if s < 0.5 { a.jet } else { b.jet };
        if let Ok((c, _)) = tr.correct(proj, ab / len, &jet) {
            if (c - u).norm() < 1e-6 {
                return true;
            }
        }
    }
    false
}
