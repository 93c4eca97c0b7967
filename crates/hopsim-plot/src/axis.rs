//! Axis ranges, tick positions and tick labels (plotters' [`Ranged`] trait implemented for
//! [`Axis`], so that plotters draws our ticks), plus what plotters does not do for us: choosing
//! ranges, pen-up splitting and clipping of out-of-range data, shared by all figure kinds.

use std::ops::Range;

use plotters::coord::ranged1d::{KeyPointHint, NoDefaultFormatting, Ranged, ValueFormatter};

use super::Scale;

/// Upper bound on loop iterations when generating ticks (guards against pathological ranges).
const MAX_TICKS: usize = 200;

/// One axis: a finite range `lo < hi` (both positive for a log axis) with precomputed ticks.
#[derive(Clone, Debug)]
pub(crate) struct Axis {
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
    major: Vec<f64>,
    minor: Vec<f64>,
    /// Decimals used for linear tick labels (`None`: scientific/compact format).
    decimals: Option<usize>,
    /// All labels in scientific notation (used when some tick is outside `[1e-3, 1e5)`).
    sci: bool,
}

impl Axis {
    /// Builds an axis on `lo..hi` aiming at about `target` major ticks.
    /// The range must come from [`resolve_range`] (finite, ordered, positive if log).
    pub fn new(lo: f64, hi: f64, log: bool, target: usize) -> Axis {
        let mut axis = Axis {
            lo,
            hi,
            log,
            major: Vec::new(),
            minor: Vec::new(),
            decimals: None,
            sci: false,
        };
        if log {
            axis.log_ticks(target);
        } else {
            axis.linear_ticks(target);
        }
        if axis.decimals.is_none() {
            axis.sci = axis
                .major
                .iter()
                .any(|&t| t != 0.0 && !(1e-3..1e5).contains(&t.abs()));
        }
        axis
    }

    /// Axis coordinate ("u space"): the value itself, or its decimal logarithm on a log axis.
    pub fn to_u(&self, v: f64) -> f64 {
        if self.log {
            v.log10()
        } else {
            v
        }
    }

    /// The value whose axis coordinate is `u` (inverse of [`Axis::to_u`]).
    pub fn value_at_u(&self, u: f64) -> f64 {
        if self.log {
            10f64.powf(u)
        } else {
            u
        }
    }

    /// Whether the admissible value `v` lies on the axis, with a tolerance of a thousandth of
    /// its length.
    pub fn contains(&self, v: f64) -> bool {
        (-1e-3..=1.0 + 1e-3).contains(&self.frac_u(self.to_u(v)))
    }

    /// The range in u space.
    pub fn u_range(&self) -> (f64, f64) {
        (self.to_u(self.lo), self.to_u(self.hi))
    }

    /// Whether the value can be shown on this axis at all (finite, positive on a log axis).
    pub fn admits(&self, v: f64) -> bool {
        v.is_finite() && (!self.log || v > 0.0)
    }

    /// Position of `u` as a fraction of the axis (0 at `lo`, 1 at `hi`), in u space.
    pub fn frac_u(&self, u: f64) -> f64 {
        let (a, b) = self.u_range();
        let span = b - a;
        if !(span.is_finite() && span > 0.0) {
            return 0.5;
        }
        (u - a) / span
    }

    /// The labelled tick positions.
    pub fn major_ticks(&self) -> &[f64] {
        &self.major
    }

    /// Keeps only the labelled ticks `kept` (a subset of them); the others become minor ticks.
    pub fn keep_major(&mut self, kept: Vec<f64>) {
        let dropped = self.major.iter().filter(|t| !kept.contains(t));
        self.minor.extend(dropped);
        self.major = kept;
    }

    /// Formats a tick label.
    pub fn format(&self, v: f64) -> String {
        match self.decimals {
            Some(d) => {
                let s = format!("{:.*}", d, v);
                if s.trim_start_matches('-')
                    .chars()
                    .all(|c| c == '0' || c == '.')
                {
                    "0".to_string()
                } else {
                    s
                }
            }
            None if self.sci && v != 0.0 => {
                let rounded: f64 = format!("{:.5e}", v).parse().unwrap_or(v);
                format!("{rounded:e}")
            }
            None => format_compact(v),
        }
    }

    fn linear_ticks(&mut self, target: usize) {
        let span = self.hi - self.lo;
        let target = target.max(2) as f64;
        if !(span.is_finite() && span > 0.0) {
            self.major = vec![self.lo, self.hi];
            return;
        }
        let raw = span / target;
        let exp = raw.log10().floor();
        let base = 10f64.powf(exp);
        let mant = raw / base;
        let nice = if mant < 1.5 {
            1.0
        } else if mant < 3.5 {
            2.0
        } else if mant < 7.5 {
            5.0
        } else {
            10.0
        };
        let minor_div = 2.0;
        let step = nice * base;
        if !(step.is_finite() && step > 0.0) {
            self.major = vec![self.lo, self.hi];
            return;
        }
        let eps = step * 1e-9;
        self.major = multiples(self.lo - eps, self.hi + eps, step);
        let minor_step = step / minor_div;
        self.minor = multiples(self.lo - eps, self.hi + eps, minor_step)
            .into_iter()
            .filter(|m| self.major.iter().all(|t| (t - m).abs() > minor_step * 0.01))
            .collect();
        let max_abs = self.lo.abs().max(self.hi.abs());
        if (1e-3..1e5).contains(&max_abs) {
            // Integer-mantissa steps: -floor(log10(step)) decimals represent every tick exactly.
            let d = (-(step.log10().floor())).max(0.0) as usize;
            self.decimals = Some(d.min(12));
        } else {
            self.decimals = None;
        }
    }

    fn log_ticks(&mut self, target: usize) {
        let (ua, ub) = self.u_range();
        if !(ua.is_finite() && ub.is_finite() && ub > ua) {
            self.major = vec![self.lo, self.hi];
            return;
        }
        let (k0, k1) = (ua.ceil() as i64, ub.floor() as i64);
        if k1 - k0 + 1 >= 2 {
            self.decade_ticks(k0, k1, target);
        } else {
            self.sub_decade_ticks(ua.floor() as i64, ub.floor() as i64, target);
        }
    }

    /// Whether `v` lies in the range (with a relative tolerance for rounded powers of ten).
    fn holds(&self, v: f64) -> bool {
        v >= self.lo * (1.0 - 1e-9) && v <= self.hi * (1.0 + 1e-9)
    }

    /// Log ticks over the powers of ten `10^k0 ..= 10^k1` (at least two): every `stride`-th
    /// power labelled, and when every power is labelled, 2..9 times each power as minor ticks.
    fn decade_ticks(&mut self, k0: i64, k1: i64, target: usize) {
        let decades = k1 - k0 + 1;
        let stride = ((decades as f64) / (target.max(2) as f64)).ceil().max(1.0) as i64;
        let mut k = k0;
        while k <= k1 && self.major.len() + self.minor.len() < MAX_TICKS {
            if (k - k0) % stride == 0 {
                self.major.push(10f64.powi(k as i32));
            } else {
                self.minor.push(10f64.powi(k as i32));
            }
            k += 1;
        }
        if stride == 1 {
            for k in (k0 - 1)..=k1 {
                for m in 2..=9 {
                    let v = m as f64 * 10f64.powi(k as i32);
                    if self.holds(v) {
                        self.minor.push(v);
                    }
                }
            }
        }
    }

    /// Log ticks over less than two powers of ten (decades `k0 ..= k1` touched): 1-2-5 (or
    /// 1..9) multiples of powers of ten, or linear ticks for a very narrow range.
    fn sub_decade_ticks(&mut self, k0: i64, k1: i64, target: usize) {
        let multiples = |ms: &[f64]| -> Vec<f64> {
            (k0..=k1)
                .flat_map(|k| ms.iter().map(move |&m| m * 10f64.powi(k as i32)))
                .filter(|&v| self.holds(v))
                .collect()
        };
        let mults: [&[f64]; 2] = [
            &[1.0, 2.0, 5.0],
            &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0],
        ];
        if let Some(ticks) = mults.into_iter().map(multiples).find(|t| t.len() >= 3) {
            self.major = ticks;
        } else {
            // Very narrow range: plain linear ticks, still placed logarithmically.
            let mut lin = Axis::new(self.lo, self.hi, false, target);
            self.major = std::mem::take(&mut lin.major);
            self.decimals = lin.decimals;
            return;
        }
        for k in k0..=k1 {
            for m in 1..=9 {
                let v = m as f64 * 10f64.powi(k as i32);
                if self.holds(v) && !self.major.iter().any(|t| (t - v).abs() <= v * 1e-9) {
                    self.minor.push(v);
                }
            }
        }
    }
}

/// Multiples of `step` within `[a, b]` (at most [`MAX_TICKS`]).
fn multiples(a: f64, b: f64, step: f64) -> Vec<f64> {
    let first = (a / step).ceil();
    let last = (b / step).floor();
    if !(first.is_finite() && last.is_finite()) || last < first || last - first > MAX_TICKS as f64 {
        return Vec::new();
    }
    let mut out = Vec::new();
    let mut k = first;
    while k <= last {
        let v = k * step;
        out.push(if v == 0.0 { 0.0 } else { v });
        k += 1.0;
    }
    out
}

/// Compact number format: up to six significant digits, scientific outside `[1e-3, 1e5)`.
pub(crate) fn format_compact(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 {
        return "0".to_string();
    }
    let rounded: f64 = format!("{:.5e}", v).parse().unwrap_or(v);
    let a = rounded.abs();
    if (1e-3..1e5).contains(&a) {
        format!("{rounded}")
    } else {
        format!("{rounded:e}")
    }
}

/// A pixel coordinate from a real one: rounded, clamped far outside any figure, NaN far away.
fn to_pixel(p: f64) -> i32 {
    if p.is_nan() {
        -1_000_000
    } else {
        p.round().clamp(-1e6, 1e6) as i32
    }
}

impl Ranged for Axis {
    type FormatOption = NoDefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let t = self.frac_u(self.to_u(*value));
        to_pixel(limit.0 as f64 + t * (limit.1 - limit.0) as f64)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        let mut pts = self.major.clone();
        if hint.weight().allow_light_points() {
            pts.extend_from_slice(&self.minor);
        }
        pts
    }

    fn range(&self) -> Range<f64> {
        self.lo..self.hi
    }
}

impl ValueFormatter<f64> for Axis {
    fn format_ext(&self, value: &f64) -> String {
        self.format(*value)
    }
}

/// Chooses the displayed range of an axis.
///
/// `given` wins when it is usable (finite, and positive for a log axis; reversed bounds are
/// swapped, equal bounds padded). Otherwise the range spans the admissible `values` with a
/// 5 % margin; an empty or single-valued data set gets a padded default range.
pub(crate) fn resolve_range(
    values: impl Iterator<Item = f64>,
    scale: Scale,
    given: Option<(f64, f64)>,
) -> (f64, f64) {
    let log = scale == Scale::Log;
    let ok = |v: f64| v.is_finite() && (!log || v > 0.0);
    if let Some((a, b)) = given {
        if ok(a) && ok(b) {
            let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
            return if lo < hi {
                (lo, hi)
            } else {
                pad_degenerate(lo, log)
            };
        }
    }
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for v in values.filter(|&v| ok(v)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return if log { (1.0, 10.0) } else { (0.0, 1.0) };
    }
    if lo == hi {
        return pad_degenerate(lo, log);
    }
    if log {
        let (ua, ub) = (lo.log10(), hi.log10());
        let m = (ub - ua) * 0.05;
        (10f64.powf(ua - m), 10f64.powf(ub + m))
    } else {
        let m = (hi - lo) * 0.05;
        let (a, b) = (lo - m, hi + m);
        if a.is_finite() && b.is_finite() {
            (a, b)
        } else {
            (lo, hi)
        }
    }
}

/// The range shown for a series whose values `lo..=hi` are constant up to float noise (a
/// spread of at most a millionth of their magnitude): centred on them, with a half-height of
/// 1 % of the value or `floor`, whichever is larger (±1 around zero with no floor). `None` for
/// a series that really varies, or for no values.
pub(crate) fn near_constant_range(lo: f64, hi: f64, floor: f64) -> Option<(f64, f64)> {
    if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
        return None;
    }
    let mag = lo.abs().max(hi.abs());
    if hi - lo > 1e-6 * mag {
        return None;
    }
    let c = lo + (hi - lo) / 2.0;
    let mut half = (0.01 * c.abs()).max(if floor.is_finite() { floor } else { 0.0 });
    if half <= 0.0 {
        half = 1.0;
    }
    let (a, b) = (c - half, c + half);
    (a < b && a.is_finite() && b.is_finite()).then_some((a, b))
}

fn pad_degenerate(v: f64, log: bool) -> (f64, f64) {
    if log {
        (v / 2.0, v * 2.0)
    } else {
        let d = if v == 0.0 { 1.0 } else { v.abs() * 0.1 };
        let (a, b) = (v - d, v + d);
        if a < b {
            (a, b)
        } else {
            (v - 1.0, v + 1.0)
        }
    }
}

/// Widens one of the two u-space ranges so that a data unit has the same pixel length on both
/// axes (`px_w` × `px_h` being the plot size in pixels).
pub(crate) fn equalize(
    x: (f64, f64),
    y: (f64, f64),
    px_w: f64,
    px_h: f64,
) -> ((f64, f64), (f64, f64)) {
    let (sx, sy) = (x.1 - x.0, y.1 - y.0);
    if !(sx > 0.0 && sy > 0.0 && px_w > 0.0 && px_h > 0.0 && sx.is_finite() && sy.is_finite()) {
        return (x, y);
    }
    let (dx, dy) = (sx / px_w, sy / px_h); // data units per pixel
    if dx > dy {
        let half = dx * px_h / 2.0;
        let c = (y.0 + y.1) / 2.0;
        (x, (c - half, c + half))
    } else {
        let half = dy * px_w / 2.0;
        let c = (x.0 + x.1) / 2.0;
        ((c - half, c + half), y)
    }
}

/// Splits a point list at `(NaN, NaN)` separators ("pen up") and drops every other point that
/// cannot be shown (`admit` false). Returns the pieces in u space (see [`Axis::to_u`]).
pub(crate) fn split_pen_up(points: &[(f64, f64)], x: &Axis, y: &Axis) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut cur = Vec::new();
    for &(px, py) in points {
        if px.is_nan() && py.is_nan() {
            if !cur.is_empty() {
                out.push(std::mem::take(&mut cur));
            }
            continue;
        }
        if x.admits(px) && y.admits(py) {
            cur.push((x.to_u(px), y.to_u(py)));
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// The drawable pieces of a series on the axes `x` and `y`, in data coordinates: split at
/// pen-up points, points that cannot be shown dropped, clipped to the axis ranges (a piece
/// leaving and re-entering the plot becomes several).
pub(crate) fn visible_polylines(points: &[(f64, f64)], x: &Axis, y: &Axis) -> Vec<Vec<(f64, f64)>> {
    let (bx, by) = (x.u_range(), y.u_range());
    split_pen_up(points, x, y)
        .iter()
        .flat_map(|piece| clip_polyline(piece, bx, by))
        .map(|pl| {
            pl.into_iter()
                .map(|(u, v)| (x.value_at_u(u), y.value_at_u(v)))
                .collect()
        })
        .collect()
}

/// The points of a series that lie on the plot (for markers), in data coordinates.
pub(crate) fn visible_points(points: &[(f64, f64)], x: &Axis, y: &Axis) -> Vec<(f64, f64)> {
    points
        .iter()
        .copied()
        .filter(|&(px, py)| x.admits(px) && y.admits(py) && x.contains(px) && y.contains(py))
        .collect()
}

/// Clips a polyline (u space) to the rectangle `[x0, x1] × [y0, y1]`; the result may consist of
/// several pieces where the line leaves and re-enters the rectangle.
pub(crate) fn clip_polyline(
    line: &[(f64, f64)],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    for w in line.windows(2) {
        match clip_segment(w[0], w[1], (x0, x1), (y0, y1)) {
            Some((a, b)) => {
                if cur.last() != Some(&a) {
                    if cur.len() >= 2 {
                        out.push(std::mem::take(&mut cur));
                    }
                    cur.clear();
                    cur.push(a);
                }
                cur.push(b);
            }
            None => {
                if cur.len() >= 2 {
                    out.push(std::mem::take(&mut cur));
                }
                cur.clear();
            }
        }
    }
    if cur.len() >= 2 {
        out.push(cur);
    }
    out
}

/// Liang–Barsky segment clipping.
fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let mut t0 = 0.0f64;
    let mut t1 = 1.0f64;
    for (p, q) in [
        (-dx, a.0 - x0),
        (dx, x1 - a.0),
        (-dy, a.1 - y0),
        (dy, y1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
            if t0 > t1 {
                return None;
            }
        }
    }
    let pa = if t0 > 0.0 {
        (a.0 + t0 * dx, a.1 + t0 * dy)
    } else {
        a
    };
    let pb = if t1 < 1.0 {
        (a.0 + t1 * dx, a.1 + t1 * dy)
    } else {
        b
    };
    Some((pa, pb))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_handle_degenerate_and_odd_input() {
        assert_eq!(
            resolve_range(std::iter::empty(), Scale::Linear, None),
            (0.0, 1.0)
        );
        assert_eq!(
            resolve_range(std::iter::empty(), Scale::Log, None),
            (1.0, 10.0)
        );
        let (a, b) = resolve_range([2.0, 2.0, f64::NAN].into_iter(), Scale::Linear, None);
        assert!(a < 2.0 && b > 2.0);
        let (a, b) = resolve_range([0.0, -1.0, 10.0, 100.0].into_iter(), Scale::Log, None);
        assert!(a > 0.0 && a < 10.0 && b > 100.0);
        assert_eq!(
            resolve_range(std::iter::empty(), Scale::Linear, Some((3.0, 1.0))),
            (1.0, 3.0)
        );
        // unusable given range for a log axis falls back to the data
        let (a, _) = resolve_range([5.0, 50.0].into_iter(), Scale::Log, Some((-1.0, 10.0)));
        assert!(a > 0.0);
    }

    #[test]
    fn a_constant_series_gets_a_sensible_range_and_plain_ticks() {
        // an apex height repeated with 1e-11 m of float noise
        let (lo, hi) = (0.9405270671946185, 0.9405270671946185 + 1.3e-11);
        let (a, b) = near_constant_range(lo, hi, 1e-3).unwrap();
        assert!((a - (lo - 0.009405270671946185)).abs() < 1e-10, "{a}");
        assert!((b - (lo + 0.009405270671946185)).abs() < 1e-10, "{b}");
        let ax = Axis::new(a, b, false, 5);
        for &t in ax.major_ticks() {
            let label = ax.format(t);
            assert!(label.len() <= 5, "{label}");
        }
        // the floor wins for a small value: 0.05 m +- 1 mm
        let (a, b) = near_constant_range(0.05, 0.05, 1e-3).unwrap();
        assert!(
            (a - 0.049).abs() < 1e-15 && (b - 0.051).abs() < 1e-15,
            "{a} {b}"
        );
        // zero without a floor: +-1
        assert_eq!(near_constant_range(0.0, 0.0, 0.0), Some((-1.0, 1.0)));
        // a series that varies (1e-5 relative) is left alone, as is no data
        assert_eq!(near_constant_range(1.0, 1.00001, 1e-3), None);
        assert_eq!(
            near_constant_range(f64::INFINITY, f64::NEG_INFINITY, 1e-3),
            None
        );
    }

    #[test]
    fn linear_ticks_are_nice() {
        let ax = Axis::new(0.0, 1.0, false, 5);
        assert_eq!(
            ax.major_ticks(),
            &[0.0, 0.2, 0.4, 0.6000000000000001, 0.8, 1.0]
        );
        assert_eq!(ax.format(ax.major_ticks()[3]), "0.6");
        let ax = Axis::new(-3.0, 7.0, false, 5);
        assert!(ax.major_ticks().contains(&0.0));
        assert_eq!(ax.format(0.0), "0");
    }

    #[test]
    fn log_ticks_cover_narrow_and_wide_ranges() {
        let ax = Axis::new(1e-3, 1e3, true, 8);
        assert_eq!(ax.major_ticks().len(), 7);
        assert_eq!(ax.format(1e-3), "0.001");
        let ax = Axis::new(1e-4, 1e3, true, 8);
        assert_eq!(ax.format(1e-4), "1e-4");
        assert_eq!(ax.format(1e-3), "1e-3", "one format for the whole axis");
        assert_eq!(ax.format(10.0), "1e1");
        let ax = Axis::new(2.0, 8.0, true, 6);
        assert!(ax.major_ticks().len() >= 3, "{:?}", ax.major_ticks());
        let ax = Axis::new(2.1, 2.2, true, 6);
        assert!(ax.major_ticks().len() >= 2, "{:?}", ax.major_ticks());
    }

    #[test]
    fn compact_format() {
        assert_eq!(format_compact(1e-5), "1e-5");
        assert_eq!(format_compact(250000.0), "2.5e5");
        assert_eq!(format_compact(0.1 + 0.2), "0.3");
    }

    #[test]
    fn pen_up_and_clipping() {
        let ax = Axis::new(0.0, 10.0, false, 5);
        let pts = [
            (1.0, 1.0),
            (2.0, f64::INFINITY),
            (3.0, 3.0),
            (f64::NAN, f64::NAN),
            (4.0, 4.0),
        ];
        let parts = split_pen_up(&pts, &ax, &ax);
        assert_eq!(parts, vec![vec![(1.0, 1.0), (3.0, 3.0)], vec![(4.0, 4.0)]]);
        let clipped = clip_polyline(
            &[(-1.0, 0.5), (0.5, 0.5), (2.0, 0.5), (2.0, 0.8), (0.5, 0.8)],
            (0.0, 1.0),
            (0.0, 1.0),
        );
        assert_eq!(clipped.len(), 2, "{clipped:?}");
        let close =
            |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12;
        assert_eq!(clipped[0].len(), 3);
        assert!(close(clipped[0][0], (0.0, 0.5)) && close(clipped[0][2], (1.0, 0.5)));
        assert_eq!(clipped[1].len(), 2);
        assert!(close(clipped[1][0], (1.0, 0.8)) && close(clipped[1][1], (0.5, 0.8)));
    }
}
