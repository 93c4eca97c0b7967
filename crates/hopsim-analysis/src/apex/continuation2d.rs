//! Continuation of the fixed points of a two-dimensional map `N(x; p)` in a parameter (the
//! full-state apex map of a leg that changes the energy, or any map given as [`Map2`]): the
//! branch of `F(x, p) = N(x; p) - x = 0` through a fixed point, followed by pseudo-arclength
//! continuation in `u = (x, q)`, `q = (p - a) / (b - a)`, with the eigenvalues of the Jacobian
//! `J = dN/dx` along it and its events: `fold` (an eigenvalue passes +1: `det(J - I)` changes
//! sign), `flip` (one passes -1: `det(J + I)`), `neimark_sacker` (a complex pair crosses the
//! unit circle: `det J - 1` changes sign while the eigenvalues are complex) and `boundary`
//! (the map becomes undefined on the branch).
//!
//! Each step predicts along the tangent (the null vector of the 2 x 3 Jacobian of `F`, the
//! cross product of its rows) and corrects with Newton's method on `F(u) = 0,
//! t . (u - u_pred) = 0`; derivatives are central differences. An event between two points
//! of the branch is located by the Illinois variant of regula falsi on its test function at
//! points corrected onto the branch from the chord between them.

use super::continuation::{EventKind, Family};
use hopsim_core::model::Apex;
use hopsim_core::stance::StanceModel;
use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};
use serde::Serialize;

/// A map of the plane with a parameter.
pub trait Map2: Sync {
    /// `N(x; p)`, or `None` where the map is not defined (a failed step).
    fn eval(&self, x: [f64; 2], p: f64) -> Option<[f64; 2]>;
}

/// Settings of the continuation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Options2 {
    /// First step, in the scaled arclength of `u = (x, q)` (default 0.01).
    pub step: f64,
    /// Largest step (default 0.05).
    pub max_step: f64,
    /// Smallest step; below it the branch ends at a `boundary` (default 1e-6).
    pub min_step: f64,
    /// Step of the central differences (default 1e-5, relative to `1 + |x|`).
    pub diff_step: f64,
    /// Newton stops when `|F| <= tolerance` (default 1e-10).
    pub tolerance: f64,
    /// Most points on the branch (default 2000).
    pub max_points: usize,
}

impl Default for Options2 {
    fn default() -> Self {
        Options2 {
            step: 0.01,
            max_step: 0.05,
            min_step: 1e-6,
            diff_step: 1e-5,
            tolerance: 1e-10,
            max_points: 2000,
        }
    }
}

/// A point of a branch.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Point2 {
    /// The fixed point.
    pub x: [f64; 2],
    /// The parameter.
    pub param: f64,
    /// The eigenvalues of `J` as `[re, im]`, largest modulus first.
    pub eigenvalues: [[f64; 2]; 2],
    /// Both eigenvalues inside the unit circle.
    pub stable: bool,
}

/// An event on a branch.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Event2 {
    /// Its kind.
    pub kind: EventKind,
    /// Where it is.
    pub point: Point2,
}

/// A branch followed from a fixed point in both directions (points in increasing arclength).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Branch2 {
    /// The points.
    pub points: Vec<Point2>,
    /// The events, in the order of the branch.
    pub events: Vec<Event2>,
    /// Evaluations of the map.
    pub evaluations: usize,
}

struct Tracer<'a, F: Map2> {
    map: &'a F,
    a: f64,
    b: f64,
    opts: Options2,
    evaluations: usize,
}

/// A node: the point on the branch, its Jacobian and the test functions.
#[derive(Debug, Clone, Copy)]
struct Node {
    u: Vector3<f64>,
    j: Matrix2<f64>,
}

impl Node {
    /// The test functions of the events: fold, flip, Neimark-Sacker (the last `None` while
    /// the eigenvalues are real).
    fn tests(&self) -> [Option<f64>; 3] {
        let (tr, det) = (self.j.trace(), self.j.determinant());
        let complex = tr * tr < 4.0 * det;
        [
            Some(det - tr + 1.0),
            Some(det + tr + 1.0),
            complex.then_some(det - 1.0),
        ]
    }
}

impl<F: Map2> Tracer<'_, F> {
    fn param(&self, q: f64) -> f64 {
        self.a + q * (self.b - self.a)
    }

    fn n(&mut self, x: Vector2<f64>, q: f64) -> Option<Vector2<f64>> {
        self.evaluations += 1;
        let y = self.map.eval([x[0], x[1]], self.param(q))?;
        (y[0].is_finite() && y[1].is_finite()).then(|| Vector2::new(y[0], y[1]))
    }

    fn f(&mut self, u: &Vector3<f64>) -> Option<Vector2<f64>> {
        let x = Vector2::new(u[0], u[1]);
        Some(self.n(x, u[2])? - x)
    }

    /// `dF/du` (2 x 3) by central differences, and `J = dN/dx`.
    fn jacobian(&mut self, u: &Vector3<f64>) -> Option<(nalgebra::Matrix2x3<f64>, Matrix2<f64>)> {
        let mut d = nalgebra::Matrix2x3::zeros();
        for c in 0..3 {
            let h = self.opts.diff_step * (1.0 + u[c].abs());
            let mut up = *u;
            let mut dn = *u;
            up[c] += h;
            dn[c] -= h;
            let col = (self.f(&up)? - self.f(&dn)?) / (2.0 * h);
            d.set_column(c, &col);
        }
        let j = Matrix2::new(d[(0, 0)] + 1.0, d[(0, 1)], d[(1, 0)], d[(1, 1)] + 1.0);
        Some((d, j))
    }

    /// The unit tangent of the branch at `u` (the null vector of `dF/du`).
    fn tangent(d: &nalgebra::Matrix2x3<f64>) -> Option<Vector3<f64>> {
        let r0 = Vector3::new(d[(0, 0)], d[(0, 1)], d[(0, 2)]);
        let r1 = Vector3::new(d[(1, 0)], d[(1, 1)], d[(1, 2)]);
        let t = r0.cross(&r1);
        let n = t.norm();
        (n > 0.0 && n.is_finite()).then(|| t / n)
    }

    /// Newton from `guess` onto the branch, on the hyperplane `normal . (u - through) = 0`.
    fn correct(
        &mut self,
        guess: Vector3<f64>,
        normal: &Vector3<f64>,
        through: &Vector3<f64>,
    ) -> Option<Node> {
        let mut u = guess;
        // (Next to a branch point Newton converges only linearly, the residual falling by
        // about 4 per iteration: hence more iterations than the usual handful.)
        for _ in 0..40 {
            let f = self.f(&u)?;
            let h = normal.dot(&(u - through));
            if f.amax() <= self.opts.tolerance && h.abs() <= 1e-12 {
                let (_, j) = self.jacobian(&u)?;
                return Some(Node { u, j });
            }
            let (d, _) = self.jacobian(&u)?;
            let m = Matrix3::new(
                d[(0, 0)],
                d[(0, 1)],
                d[(0, 2)],
                d[(1, 0)],
                d[(1, 1)],
                d[(1, 2)],
                normal[0],
                normal[1],
                normal[2],
            );
            let mut step = m.lu().solve(&Vector3::new(-f[0], -f[1], -h))?;
            // No longer than the largest step of the branch (Newton's step is long where
            // J - I is nearly singular, next to a branch point).
            let len = step.norm();
            if len > self.opts.max_step {
                step *= self.opts.max_step / len;
            }
            u += step;
            if !(u.iter().all(|v| v.is_finite())) {
                return None;
            }
        }
        None
    }

    fn point(&self, n: &Node) -> Point2 {
        let ev = n.j.complex_eigenvalues();
        let mut eig = [[ev[0].re, ev[0].im], [ev[1].re, ev[1].im]];
        let modulus = |e: &[f64; 2]| e[0].hypot(e[1]);
        eig.sort_by(|x, y| {
            modulus(y)
                .total_cmp(&modulus(x))
                .then(y[1].total_cmp(&x[1]))
        });
        Point2 {
            x: [n.u[0], n.u[1]],
            param: self.param(n.u[2]),
            eigenvalues: eig,
            stable: modulus(&eig[0]) < 1.0,
        }
    }

    /// Follows the branch from `start` in the direction `dir` until it leaves `q` in [0, 1],
    /// the map is undefined ahead, or the points run out.
    fn trace(&mut self, start: Node, dir: f64) -> (Vec<Node>, bool) {
        let mut out = vec![start];
        let mut cur = start;
        let mut ds = self.opts.step;
        let Some((d, _)) = self.jacobian(&cur.u) else {
            return (out, true);
        };
        let Some(mut t) = Self::tangent(&d) else {
            return (out, true);
        };
        if t[2] * dir < 0.0 {
            t = -t;
        }
        while out.len() < self.opts.max_points {
            let pred = cur.u + ds * t;
            match self.correct(pred, &t, &pred) {
                Some(next) => {
                    let Some((d, _)) = self.jacobian(&next.u) else {
                        return (out, true);
                    };
                    let Some(mut tn) = Self::tangent(&d) else {
                        return (out, true);
                    };
                    if tn.dot(&t) < 0.0 {
                        tn = -tn;
                    }
                    if !(0.0..=1.0).contains(&next.u[2]) {
                        // The end of the interval: the branch's point there, on q = 0 or 1.
                        let end = if next.u[2] > 1.0 { 1.0 } else { 0.0 };
                        let mut at =
                            cur.u + (end - cur.u[2]) / (next.u[2] - cur.u[2]) * (next.u - cur.u);
                        at[2] = end;
                        let q = Vector3::new(0.0, 0.0, 1.0);
                        if let Some(last) = self.correct(at, &q, &at) {
                            out.push(last);
                        }
                        return (out, false);
                    }
                    // Back on the branch's earlier points: it has closed or turned back onto
                    // itself (past a fold it would leave them).
                    let near = 0.25 * self.opts.step;
                    let back = out.len().saturating_sub(5);
                    if out[..back].iter().any(|n| (n.u - next.u).norm() < near) {
                        return (out, false);
                    }
                    out.push(next);
                    cur = next;
                    t = tn;
                    ds = (ds * 1.5).min(self.opts.max_step);
                }
                None => {
                    ds *= 0.5;
                    if ds < self.opts.min_step {
                        return (out, true);
                    }
                }
            }
        }
        (out, false)
    }

    /// The point between `a` and `b` where test function `k` is zero: located on the branch,
    /// or, where the correction onto the branch fails next to the crossing (at a branch
    /// point, where `dF/du` loses rank), the chord's point where the test function
    /// interpolates to zero within the bracket so far, with the Jacobian there.
    fn locate(&mut self, a: &Node, b: &Node, k: usize) -> Option<Node> {
        match self.locate_on_branch(a, b, k) {
            (Some(n), _) => Some(n),
            (None, s) => {
                let u = a.u + s * (b.u - a.u);
                let (_, j) = self.jacobian(&u)?;
                Some(Node { u, j })
            }
        }
    }

    /// [`locate`](Self::locate) on the branch: the point, if the corrections succeed, else
    /// the chord's fraction of the estimate of the crossing where they stopped.
    fn locate_on_branch(&mut self, a: &Node, b: &Node, k: usize) -> (Option<Node>, f64) {
        let chord = b.u - a.u;
        let at = |tr: &mut Self, s: f64| -> Option<(Node, f64)> {
            let through = a.u + s * chord;
            // Onto the branch across the chord, or else at the chord point's parameter
            // (which converges next to a branch point, where the first does not).
            let n = tr.correct(through, &chord, &through).or_else(|| {
                let q = Vector3::new(0.0, 0.0, 1.0);
                tr.correct(through, &q, &through)
            })?;
            Some((n, n.tests()[k]?))
        };
        let (Some(ga), Some(gb)) = (a.tests()[k], b.tests()[k]) else {
            return (None, 0.5);
        };
        let (mut s0, mut g0) = (0.0, ga);
        let (mut s1, mut g1) = (1.0, gb);
        let mut best = None;
        let mut side = 0;
        for _ in 0..60 {
            let s = (s0 * g1 - s1 * g0) / (g1 - g0);
            let s = if s.is_finite() && s > s0 && s < s1 {
                s
            } else {
                0.5 * (s0 + s1)
            };
            let Some((n, g)) = at(self, s) else {
                // The estimate from the bracket so far.
                return (None, s);
            };
            best = Some(n);
            if g == 0.0 || (s1 - s0) < 1e-12 {
                break;
            }
            if (g < 0.0) == (g0 < 0.0) {
                (s0, g0) = (s, g);
                if side == -1 {
                    g1 *= 0.5;
                }
                side = -1;
            } else {
                (s1, g1) = (s, g);
                if side == 1 {
                    g0 *= 0.5;
                }
                side = 1;
            }
            if g.abs() < 1e-12 {
                break;
            }
        }
        (best, 0.5)
    }
}

/// The branch of fixed points of `map` through the fixed point `x0` at the parameter `p0`,
/// followed both ways for parameters in `[a, b]`, with its events.
pub fn continue_fixed_point<F: Map2>(
    map: &F,
    x0: [f64; 2],
    p0: f64,
    (a, b): (f64, f64),
    opts: &Options2,
) -> Option<Branch2> {
    let mut tr = Tracer {
        map,
        a,
        b,
        opts: *opts,
        evaluations: 0,
    };
    let q0 = (p0 - a) / (b - a);
    let u0 = Vector3::new(x0[0], x0[1], q0);
    // Onto the branch at q0 exactly.
    let start = tr.correct(u0, &Vector3::new(0.0, 0.0, 1.0), &u0)?;
    let (mut down, down_bounded) = tr.trace(start, -1.0);
    let (up, up_bounded) = tr.trace(start, 1.0);
    down.reverse();
    down.pop();
    let nodes: Vec<Node> = down.into_iter().chain(up).collect();
    let mut events = Vec::new();
    if down_bounded {
        events.push(Event2 {
            kind: EventKind::Boundary,
            point: tr.point(&nodes[0]),
        });
    }
    // The nodes with the located events inserted between the nodes that bracket them.
    let mut with_events: Vec<Node> = Vec::with_capacity(nodes.len());
    for w in nodes.windows(2) {
        with_events.push(w[0]);
        let before = events.len();
        let mut located: Vec<(Node, usize)> = Vec::new();
        let (ta, tb) = (w[0].tests(), w[1].tests());
        for (k, kind) in [EventKind::Fold, EventKind::Flip, EventKind::NeimarkSacker]
            .into_iter()
            .enumerate()
        {
            if let (Some(x), Some(y)) = (ta[k], tb[k]) {
                if (x < 0.0) != (y < 0.0) {
                    if let Some(n) = tr.locate(&w[0], &w[1], k) {
                        events.push(Event2 {
                            kind,
                            point: tr.point(&n),
                        });
                        located.push((n, events.len() - 1));
                    }
                }
            }
        }
        // In the order of the chord.
        let chord = w[1].u - w[0].u;
        located.sort_by(|x, y| {
            chord
                .dot(&(x.0.u - w[0].u))
                .total_cmp(&chord.dot(&(y.0.u - w[0].u)))
        });
        let order: Vec<usize> = located.iter().map(|x| x.1).collect();
        let mut sorted: Vec<Event2> = order.iter().map(|&i| events[i]).collect();
        events.truncate(before);
        events.append(&mut sorted);
        with_events.extend(located.drain(..).map(|x| x.0));
    }
    if let Some(last) = nodes.last() {
        with_events.push(*last);
    }
    let nodes = with_events;
    if up_bounded {
        events.push(Event2 {
            kind: EventKind::Boundary,
            point: tr.point(nodes.last().expect("a start")),
        });
    }
    let points = nodes
        .iter()
        .filter(|n| (0.0..=1.0).contains(&n.u[2]))
        .map(|n| tr.point(n))
        .collect();
    events.retain(|e| e.point.param >= a.min(b) - 1e-9 && e.point.param <= a.max(b) + 1e-9);
    // An event met twice where the branch turned back onto itself is one event.
    let same = |x: &Event2, y: &Event2| {
        let close = |p: f64, q: f64| (p - q).abs() <= 1e-9 * (1.0 + p.abs());
        x.kind == y.kind
            && close(x.point.param, y.point.param)
            && close(x.point.x[0], y.point.x[0])
            && close(x.point.x[1], y.point.x[1])
    };
    let mut unique: Vec<Event2> = Vec::with_capacity(events.len());
    for e in events {
        if !unique.iter().any(|u| same(u, &e)) {
            unique.push(e);
        }
    }
    let events = unique;
    Some(Branch2 {
        points,
        events,
        evaluations: tr.evaluations,
    })
}

/// The full-state apex map of a family of apex maps ([`Family`]): `x` is the apex (height,
/// speed), the parameter the family's.
pub struct FullStateFamily<M>(pub Family<M>);

impl<M: StanceModel + Copy> Map2 for FullStateFamily<M> {
    fn eval(&self, x: [f64; 2], p: f64) -> Option<[f64; 2]> {
        let map = self.0.map_at(p)?;
        let next = map
            .next_apex(&Apex {
                height: x[0],
                speed: x[1],
            })
            .ok()?;
        Some([next.height, next.speed])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A map with a Neimark-Sacker bifurcation at `p = 0.3`: the fixed point `(p, p^2)` with
    /// the Jacobian `(1 + p - 0.3) R(0.7)`, whose complex pair crosses the unit circle there,
    /// and a cubic term that does not change the Jacobian at the fixed point.
    struct Rotation;

    impl Map2 for Rotation {
        fn eval(&self, x: [f64; 2], p: f64) -> Option<[f64; 2]> {
            let c = [p, p * p];
            let d = [x[0] - c[0], x[1] - c[1]];
            let r = 1.0 + p - 0.3;
            let (s, co) = 0.7f64.sin_cos();
            let n2 = d[0] * d[0] + d[1] * d[1];
            Some([
                c[0] + r * (co * d[0] - s * d[1]) - n2 * d[0],
                c[1] + r * (s * d[0] + co * d[1]) - n2 * d[1],
            ])
        }
    }

    #[test]
    fn a_neimark_sacker_crossing_is_located_to_1e4() {
        let b = continue_fixed_point(
            &Rotation,
            [0.1, 0.01],
            0.1,
            (0.0, 0.6),
            &Options2::default(),
        )
        .unwrap();
        let ns: Vec<_> = b
            .events
            .iter()
            .filter(|e| e.kind == EventKind::NeimarkSacker)
            .collect();
        assert_eq!(ns.len(), 1, "{:?}", b.events);
        let e = ns[0];
        assert!((e.point.param - 0.3).abs() < 1e-4, "{:?}", e.point);
        // On the circle, a complex pair.
        let [re, im] = e.point.eigenvalues[0];
        assert!((re.hypot(im) - 1.0).abs() < 1e-4 && im.abs() > 0.5);
        // The branch is the known one, stable below 0.3 and not above.
        for p in &b.points {
            assert!((p.x[0] - p.param).abs() < 1e-8 && (p.x[1] - p.param * p.param).abs() < 1e-8);
            if (p.param - 0.3).abs() > 1e-3 {
                assert_eq!(p.stable, p.param < 0.3, "{p:?}");
            }
        }
        assert!(
            b.points.first().unwrap().param <= 1e-9 && b.points.last().unwrap().param >= 0.6 - 1e-9
        );
        // No fold or flip on it.
        assert!(b.events.iter().all(|e| e.kind == EventKind::NeimarkSacker));
    }

    /// A fold: `N(x; p) = (x0 + x0^2 - p, 0.5 x1)`, fixed points `x0 = +-sqrt(p)`, the two
    /// branches meeting at `p = 0` where the eigenvalue `1 + 2 x0` passes 1.
    struct Fold;

    impl Map2 for Fold {
        fn eval(&self, x: [f64; 2], p: f64) -> Option<[f64; 2]> {
            Some([x[0] + x[0] * x[0] - p, 0.5 * x[1]])
        }
    }

    #[test]
    fn a_fold_is_located_where_the_branch_turns() {
        let b = continue_fixed_point(&Fold, [-0.5, 0.0], 0.25, (-0.2, 0.5), &Options2::default())
            .unwrap();
        let folds: Vec<_> = b
            .events
            .iter()
            .filter(|e| e.kind == EventKind::Fold)
            .collect();
        assert_eq!(folds.len(), 1, "{:?}", b.events);
        assert!(folds[0].point.param.abs() < 1e-6, "{:?}", folds[0]);
        assert!(folds[0].point.x[0].abs() < 1e-3);
    }
}
