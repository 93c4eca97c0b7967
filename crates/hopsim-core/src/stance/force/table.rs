//! A measured force-length curve: the leg force at given compressions, interpolated by a
//! monotone cubic (Fritsch & Carlson's piecewise cubic Hermite, the slopes of SciPy's
//! `PchipInterpolator`), so that an increasing table gives an increasing force without
//! overshoot. The stiffness `K` scales the curve: `F(c) = (K / K_t) F_t(c)`, with `K_t` the
//! table's own secant stiffness at 10 % compression, so that `K = K_t` is the table as
//! measured. The law is valid up to the table's last compression; a stance that compresses
//! the leg further is the failure [`Failure::BeyondForceTable`].
//!
//! The tables a process uses are kept once each (a law is a small copyable value that points
//! to its table), so the memory they take is that of the distinct tables read.

use super::LegForce;
use crate::model::Failure;
use std::sync::Mutex;

/// The compression at which the stiffness `K` is the leg's secant stiffness.
const SECANT_COMPRESSION: f64 = 0.1;

/// A leg whose force is a table of (compression, force) points, scaled by the stiffness.
#[derive(Debug, Clone, Copy)]
pub struct TableLeg {
    data: &'static TableData,
}

/// The interpolant: knots, normalised forces and slopes, and the potential at each knot.
#[derive(Debug, PartialEq)]
struct TableData {
    /// The points as given (compression, force), dimensionless.
    points: Vec<(f64, f64)>,
    /// Knot compressions.
    c: Vec<f64>,
    /// Forces at the knots divided by the table's secant stiffness `K_t`.
    f: Vec<f64>,
    /// Slopes `df/dc` at the knots.
    m: Vec<f64>,
    /// `integral of f from 0 to c_i`.
    u: Vec<f64>,
    /// The table's own secant stiffness at 10 % compression.
    own_stiffness: f64,
}

/// Why a force table is not one.
#[derive(Debug, Clone, PartialEq)]
pub enum TableError {
    /// Fewer than two points.
    TooShort(usize),
    /// A value is not a finite number (row, 0 compression / 1 force).
    NotFinite(usize),
    /// The first point is not zero force at zero compression.
    DoesNotStartAtZero(f64, f64),
    /// Row `.0`'s compression or force is not larger than the row before.
    NotIncreasing(usize),
    /// The last compression (the law's range) is short of 10 % or reaches the full leg.
    Range(f64),
}

impl std::fmt::Display for TableError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        use crate::text::fmt_num;
        match self {
            TableError::TooShort(n) => write!(
                f,
                "a force table needs at least two points, [0, 0] and one more; got {n}"
            ),
            TableError::NotFinite(row) => {
                write!(f, "point {} is not a pair of finite numbers", row + 1)
            }
            TableError::DoesNotStartAtZero(c, force) => write!(
                f,
                "the first point must be [0, 0] (no force at zero compression), got [{}, {}]",
                fmt_num(*c),
                fmt_num(*force)
            ),
            TableError::NotIncreasing(row) => write!(
                f,
                "point {} must have a larger compression and a larger force than point {}: \
                 the table must be increasing in both",
                row + 1,
                row
            ),
            TableError::Range(c) => write!(
                f,
                "the last compression must be at least 10 % of the leg length (where the \
                 table's secant stiffness is taken) and less than the whole leg; got {} leg \
                 lengths",
                fmt_num(*c)
            ),
        }
    }
}

impl std::error::Error for TableError {}

/// The tables in use, each once.
static TABLES: Mutex<Vec<&'static TableData>> = Mutex::new(Vec::new());

impl TableLeg {
    /// The law of the points `(compression, force)` in rest leg lengths and body weights:
    /// starting at `(0, 0)`, increasing in both, reaching at least 10 % compression and less
    /// than the whole leg.
    pub fn new(points: &[(f64, f64)]) -> Result<TableLeg, TableError> {
        let data = TableData::new(points)?;
        let mut tables = TABLES.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(&known) = tables.iter().find(|t| ***t == data) {
            return Ok(TableLeg { data: known });
        }
        let data: &'static TableData = Box::leak(Box::new(data));
        tables.push(data);
        Ok(TableLeg { data })
    }

    /// The points as given.
    #[inline]
    pub fn points(&self) -> &[(f64, f64)] {
        &self.data.points
    }

    /// The table's own secant stiffness at 10 % compression, `K_t = F_t(0.1) / 0.1`: the
    /// stiffness at which the law is the table as measured.
    #[inline]
    pub fn own_stiffness(&self) -> f64 {
        self.data.own_stiffness
    }

    /// The normalised force `F_t(c) / K_t` and its slope.
    #[inline(always)]
    fn shape(&self, c: f64) -> (f64, f64) {
        self.data.shape(c)
    }
}

/// `integral over [c_i, c_i + t h]` of the Hermite cubic of segment `i`.
#[inline]
fn segment_integral(d: &TableData, i: usize, t: f64) -> f64 {
    let h = d.c[i + 1] - d.c[i];
    let (t2, t3, t4) = (t * t, t * t * t, t * t * t * t);
    h * ((t - t3 + 0.5 * t4) * d.f[i]
        + (0.5 * t2 - 2.0 / 3.0 * t3 + 0.25 * t4) * h * d.m[i]
        + (t3 - 0.5 * t4) * d.f[i + 1]
        + (-t3 / 3.0 + 0.25 * t4) * h * d.m[i + 1])
}

/// Where a compression lies on a table.
enum Place {
    /// At or below zero compression, by `c` (the first slope continues the curve).
    Before(f64),
    /// Beyond the last point, by `e`.
    After(f64),
    /// In segment `i`, at the fraction `t` of its width `h`.
    Inside { i: usize, t: f64, h: f64 },
}

impl TableData {
    /// Where `c` lies: the one interval search of an evaluation.
    #[inline(always)]
    fn place(&self, c: f64) -> Place {
        let n = self.c.len();
        if c <= 0.0 {
            return Place::Before(c);
        }
        if c >= self.c[n - 1] {
            return Place::After(c - self.c[n - 1]);
        }
        let i = self.c.partition_point(|&x| x <= c) - 1;
        let h = self.c[i + 1] - self.c[i];
        Place::Inside {
            i,
            t: (c - self.c[i]) / h,
            h,
        }
    }

    /// The interpolated force at `c`, continued beyond the table by its end slopes.
    #[inline(always)]
    fn value(&self, c: f64) -> f64 {
        let d = self;
        let n = d.c.len();
        match d.place(c) {
            Place::Before(c) => d.m[0] * c,
            Place::After(e) => d.f[n - 1] + d.m[n - 1] * e,
            Place::Inside { i, t, h } => d.cubic(i, t, h),
        }
    }

    /// The Hermite cubic of segment `i` at the fraction `t` of its width `h`.
    #[inline(always)]
    fn cubic(&self, i: usize, t: f64, h: f64) -> f64 {
        let d = self;
        let (t2, t3) = (t * t, t * t * t);
        (2.0 * t3 - 3.0 * t2 + 1.0) * d.f[i]
            + (t3 - 2.0 * t2 + t) * h * d.m[i]
            + (-2.0 * t3 + 3.0 * t2) * d.f[i + 1]
            + (t3 - t2) * h * d.m[i + 1]
    }

    /// The interpolated force at `c` and its slope ([`value`](Self::value)).
    #[inline(always)]
    fn shape(&self, c: f64) -> (f64, f64) {
        let d = self;
        let n = d.c.len();
        match d.place(c) {
            Place::Before(c) => (d.m[0] * c, d.m[0]),
            Place::After(e) => (d.f[n - 1] + d.m[n - 1] * e, d.m[n - 1]),
            Place::Inside { i, t, h } => {
                let t2 = t * t;
                let slope = ((6.0 * t2 - 6.0 * t) * d.f[i] + (-6.0 * t2 + 6.0 * t) * d.f[i + 1])
                    / h
                    + (3.0 * t2 - 4.0 * t + 1.0) * d.m[i]
                    + (3.0 * t2 - 2.0 * t) * d.m[i + 1];
                (d.cubic(i, t, h), slope)
            }
        }
    }

    /// `integral of the force from 0 to c`.
    #[inline]
    fn integral(&self, c: f64) -> f64 {
        let d = self;
        let n = d.c.len();
        match d.place(c) {
            Place::Before(_) => 0.0,
            Place::After(e) => d.u[n - 1] + d.f[n - 1] * e + 0.5 * d.m[n - 1] * e * e,
            Place::Inside { i, t, .. } => d.u[i] + segment_integral(d, i, t),
        }
    }

    fn new(points: &[(f64, f64)]) -> Result<TableData, TableError> {
        if points.len() < 2 {
            return Err(TableError::TooShort(points.len()));
        }
        if let Some(row) = points
            .iter()
            .position(|(c, f)| !(c.is_finite() && f.is_finite()))
        {
            return Err(TableError::NotFinite(row));
        }
        let (c0, f0) = points[0];
        if c0 != 0.0 || f0 != 0.0 {
            return Err(TableError::DoesNotStartAtZero(c0, f0));
        }
        if let Some(row) = (1..points.len())
            .find(|&i| !(points[i].0 > points[i - 1].0 && points[i].1 > points[i - 1].1))
        {
            return Err(TableError::NotIncreasing(row));
        }
        let last = points[points.len() - 1].0;
        if !(SECANT_COMPRESSION..1.0).contains(&last) {
            return Err(TableError::Range(last));
        }
        let c: Vec<f64> = points.iter().map(|p| p.0).collect();
        let raw: Vec<f64> = points.iter().map(|p| p.1).collect();
        let m = pchip_slopes(&c, &raw);
        let mut data = TableData {
            points: points.to_vec(),
            c,
            f: raw,
            m,
            u: Vec::new(),
            own_stiffness: 1.0,
        };
        // Normalise by the secant stiffness of the raw interpolant at 10 %.
        let own = data.shape(SECANT_COMPRESSION).0 / SECANT_COMPRESSION;
        data.own_stiffness = own;
        for v in data.f.iter_mut().chain(data.m.iter_mut()) {
            *v /= own;
        }
        let mut u = vec![0.0; data.c.len()];
        for i in 1..u.len() {
            u[i] = u[i - 1] + segment_integral(&data, i - 1, 1.0);
        }
        data.u = u;
        Ok(data)
    }
}

/// The monotone cubic slopes of Fritsch & Carlson at the knots `(x, y)`, as SciPy's
/// `PchipInterpolator` takes them: a weighted harmonic mean of the neighbouring secants inside
/// (zero at a local extremum), a shape-preserving three-point formula at the ends.
fn pchip_slopes(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    let h: Vec<f64> = (0..n - 1).map(|i| x[i + 1] - x[i]).collect();
    let d: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
    if n == 2 {
        return vec![d[0], d[0]];
    }
    let mut m = vec![0.0; n];
    for k in 1..n - 1 {
        if d[k - 1] * d[k] > 0.0 {
            let w1 = 2.0 * h[k] + h[k - 1];
            let w2 = h[k] + 2.0 * h[k - 1];
            m[k] = (w1 + w2) / (w1 / d[k - 1] + w2 / d[k]);
        }
    }
    let edge = |h0: f64, h1: f64, d0: f64, d1: f64| {
        let e = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
        if e.signum() != d0.signum() {
            0.0
        } else if d0.signum() != d1.signum() && e.abs() > 3.0 * d0.abs() {
            3.0 * d0
        } else {
            e
        }
    };
    m[0] = edge(h[0], h[1], d[0], d[1]);
    m[n - 1] = edge(h[n - 2], h[n - 3], d[n - 2], d[n - 3]);
    m
}

impl serde::Serialize for TableLeg {
    /// The points as given.
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        serde::Serialize::serialize(&self.data.points, s)
    }
}

impl<'de> serde::Deserialize<'de> for TableLeg {
    /// A table from its points, checked as [`TableLeg::new`] checks them.
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let points: Vec<(f64, f64)> = serde::Deserialize::deserialize(d)?;
        TableLeg::new(&points).map_err(serde::de::Error::custom)
    }
}

impl PartialEq for TableLeg {
    /// The same table (tables are kept once each, so the same points are the same table).
    fn eq(&self, other: &Self) -> bool {
        std::ptr::eq(self.data, other.data) || self.data == other.data
    }
}

impl LegForce for TableLeg {
    fn name(&self) -> &'static str {
        "table"
    }

    #[inline]
    fn force(&self, k: f64, c: f64) -> f64 {
        if c > 0.0 {
            k * self.shape(c).0
        } else {
            0.0
        }
    }

    #[inline]
    fn stiffness(&self, k: f64, c: f64) -> f64 {
        if c > 0.0 {
            k * self.shape(c).1
        } else {
            0.0
        }
    }

    #[inline]
    fn potential(&self, k: f64, c: f64) -> f64 {
        k * self.data.integral(c)
    }

    #[inline]
    fn max_compression(&self) -> Option<f64> {
        self.data.c.last().copied()
    }

    #[inline(always)]
    fn limit(&self, l2: f64) -> Option<Failure> {
        let c_max = self.data.c[self.data.c.len() - 1];
        let l_min = 1.0 - c_max;
        (l2 < l_min * l_min).then_some(Failure::BeyondForceTable)
    }

    /// The interpolant continued by its end slopes (no slope computed: the hot path).
    #[inline(always)]
    fn force_at_length(&self, k: f64, l: f64) -> f64 {
        k * self.data.value(1.0 - l)
    }

    /// `dF/dL = -dF/dc`.
    #[inline(always)]
    fn force_and_slope_at_length(&self, k: f64, l: f64) -> (f64, f64) {
        let (f, slope) = self.shape(1.0 - l);
        (k * f, -(k * slope))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_of_a_linear_spring_is_that_spring() {
        let pts: Vec<(f64, f64)> = (0..=6).map(|i| (0.05 * i as f64, 2.0 * i as f64)).collect();
        let t = TableLeg::new(&pts).unwrap();
        assert!((t.own_stiffness() - 40.0).abs() < 1e-12);
        for c in [0.01, 0.1, 0.17, 0.29] {
            assert!((t.force(40.0, c) - 40.0 * c).abs() < 1e-12, "{c}");
            assert!((t.stiffness(40.0, c) - 40.0).abs() < 1e-10, "{c}");
            assert!((t.potential(40.0, c) - 20.0 * c * c).abs() < 1e-12, "{c}");
        }
        // The stiffness scales it; the same points are the same table.
        assert!((t.force(20.0, 0.2) - 4.0).abs() < 1e-12);
        assert_eq!(TableLeg::new(&pts).unwrap(), t);
        assert!(std::ptr::eq(TableLeg::new(&pts).unwrap().data, t.data));
        assert_eq!(t.limit(0.71 * 0.71), None);
        assert_eq!(t.limit(0.69 * 0.69), Some(Failure::BeyondForceTable));
    }

    #[test]
    fn a_curved_table_is_monotone_and_its_potential_is_its_integral() {
        // A stiffening curve with uneven knots.
        let pts = [
            (0.0, 0.0),
            (0.02, 0.3),
            (0.05, 1.0),
            (0.1, 2.6),
            (0.16, 5.5),
            (0.3, 16.0),
        ];
        let t = TableLeg::new(&pts).unwrap();
        let k = t.own_stiffness();
        assert!((k - 26.0).abs() < 1e-12, "{k}");
        for (c, f) in pts {
            assert!((t.force(k, c) - f).abs() < 1e-12, "{c}");
        }
        let mut prev = 0.0;
        for i in 1..=300 {
            let c = 0.001 * i as f64;
            let f = t.force(k, c);
            assert!(f > prev, "{c}");
            prev = f;
            // Simpson's rule on each piece between knots (exact for a cubic) against the
            // closed-form integral.
            let mut edges: Vec<f64> = pts.iter().map(|p| p.0).filter(|&x| x < c).collect();
            edges.push(c);
            let simpson: f64 = edges
                .windows(2)
                .map(|w| {
                    let (a, b) = (w[0], w[1]);
                    (b - a) / 6.0
                        * (t.force(k, a) + 4.0 * t.force(k, 0.5 * (a + b)) + t.force(k, b))
                })
                .sum();
            assert!((simpson - t.potential(k, c)).abs() < 1e-12, "{c}");
        }
    }

    #[test]
    fn bad_tables_say_what_is_wrong() {
        let e = |p: &[(f64, f64)]| TableLeg::new(p).unwrap_err();
        assert_eq!(e(&[(0.0, 0.0)]), TableError::TooShort(1));
        assert_eq!(
            e(&[(0.01, 0.0), (0.2, 1.0)]),
            TableError::DoesNotStartAtZero(0.01, 0.0)
        );
        assert_eq!(
            e(&[(0.0, 0.0), (0.1, 1.0), (0.1, 2.0)]),
            TableError::NotIncreasing(2)
        );
        assert_eq!(
            e(&[(0.0, 0.0), (0.1, 1.0), (0.2, 0.5)]),
            TableError::NotIncreasing(2)
        );
        assert_eq!(e(&[(0.0, 0.0), (0.05, 1.0)]), TableError::Range(0.05));
        assert_eq!(e(&[(0.0, 0.0), (1.2, 1.0)]), TableError::Range(1.2));
        assert_eq!(e(&[(0.0, 0.0), (f64::NAN, 1.0)]), TableError::NotFinite(1));
        assert!(e(&[(0.0, 0.0), (0.1, 1.0), (0.2, 0.5)])
            .to_string()
            .contains("point 3 must have a larger compression and a larger force than point 2"));
    }
}
