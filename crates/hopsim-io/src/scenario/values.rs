//! Checked values of scenario keys: newtypes whose deserialisation rejects values out of their
//! range, so that the error is raised where toml knows the key's position.
//!
//! A rejected value's typed [`ValueError`] is also handed to the scenario loader (through
//! [`capture`]) so that its message can use the key's own "expected ..." text from
//! [`super::KEYS`] instead of the generic one serde's error string carries.

use super::grid::{AxisError, RangeError};
use serde::de::Deserializer;
use serde::Deserialize;
use std::cell::RefCell;
use std::fmt;

/// Why a value is not admissible for its key.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ValueError {
    /// Not a finite number greater than zero.
    #[error("expected a positive finite number, got {}", crate::export::fmt_num(*got))]
    NotPositive {
        /// The value given.
        got: f64,
    },
    /// Outside an interval.
    #[error("expected a number in {interval}, got {}", crate::export::fmt_num(*got))]
    OutOfInterval {
        /// The value given.
        got: f64,
        /// The interval, e.g. `(0, pi/2)`.
        interval: &'static str,
    },
    /// An integer outside `min..=max`.
    #[error("expected an integer in {min}..={max}, got {got}")]
    OutOfCount {
        /// The value given.
        got: usize,
        /// Smallest admissible value.
        min: usize,
        /// Largest admissible value.
        max: usize,
    },
    /// Not a finite number (`inf` or `nan`).
    #[error("expected a finite number, got {got}")]
    NotFinite {
        /// The value given.
        got: f64,
    },
    /// A string other than `"symmetric"`.
    #[error(
        "expected the string \"symmetric\", got {:?}",
        crate::export::cut_text(got)
    )]
    NotSymmetric {
        /// The string given.
        got: String,
    },
    /// A range `A:B:N` that does not parse.
    #[error(transparent)]
    Range(RangeError),
    /// A range whose values are not admissible for its axis.
    #[error(transparent)]
    Axis(AxisError),
}

impl ValueError {
    /// The value given, as error messages quote it after "got" (`None` for range and axis
    /// errors, whose messages say it themselves).
    pub fn got(&self) -> Option<String> {
        match self {
            ValueError::NotPositive { got }
            | ValueError::OutOfInterval { got, .. }
            | ValueError::NotFinite { got } => Some(crate::export::fmt_num(*got)),
            ValueError::OutOfCount { got, .. } => Some(got.to_string()),
            ValueError::NotSymmetric { got } => Some(format!("{:?}", crate::export::cut_text(got))),
            ValueError::Range(_) | ValueError::Axis(_) => None,
        }
    }
}

thread_local! {
    /// `Some` while [`capture`] runs: the last value error raised by a checked newtype.
    static CAPTURED: RefCell<Option<Option<ValueError>>> = const { RefCell::new(None) };
}

/// Runs `f` (a deserialisation) and returns its result with the last [`ValueError`] a checked
/// newtype raised during it, if any.
pub(crate) fn capture<T>(f: impl FnOnce() -> T) -> (T, Option<ValueError>) {
    let outer = CAPTURED.with(|c| c.borrow_mut().replace(None));
    let out = f();
    let got = CAPTURED.with(|c| std::mem::replace(&mut *c.borrow_mut(), outer));
    (out, got.flatten())
}

/// The deserialisation error for `e` (its message is `e`'s), recording `e` for [`capture`].
pub(crate) fn reject<E: serde::de::Error>(e: ValueError) -> E {
    let err = E::custom(&e);
    CAPTURED.with(|c| {
        if let Some(slot) = c.borrow_mut().as_mut() {
            *slot = Some(e);
        }
    });
    err
}

fn deserialize_checked<'de, D, T>(
    d: D,
    check: fn(f64) -> Result<T, ValueError>,
) -> Result<T, D::Error>
where
    D: Deserializer<'de>,
{
    check(f64::deserialize(d)?).map_err(reject)
}

fn in_open(v: f64, lo: f64, hi: f64, interval: &'static str) -> Result<f64, ValueError> {
    if v > lo && v < hi {
        Ok(v)
    } else {
        Err(ValueError::OutOfInterval { got: v, interval })
    }
}

/// A finite number of any sign (integers are accepted; `inf` and `nan` are not).
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct Finite(f64);

impl Finite {
    /// `v`, if it is finite.
    pub fn new(v: f64) -> Result<Self, ValueError> {
        if v.is_finite() {
            Ok(Finite(v))
        } else {
            Err(ValueError::NotFinite { got: v })
        }
    }

    /// The number.
    pub fn get(self) -> f64 {
        self.0
    }
}

impl<'de> Deserialize<'de> for Finite {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        deserialize_checked(d, Finite::new)
    }
}

/// A finite number `>= 0`.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct NonNegative(f64);

impl NonNegative {
    /// `v`, if it is finite and `>= 0`.
    pub fn new(v: f64) -> Result<Self, ValueError> {
        if v.is_finite() && v >= 0.0 {
            Ok(NonNegative(v))
        } else {
            Err(ValueError::OutOfInterval {
                got: v,
                interval: "[0, inf)",
            })
        }
    }

    /// The number.
    pub fn get(self) -> f64 {
        self.0
    }
}

impl<'de> Deserialize<'de> for NonNegative {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        deserialize_checked(d, NonNegative::new)
    }
}

/// A finite number greater than zero (integers are accepted; `inf` and `nan` are not).
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct Positive(f64);

impl Positive {
    /// `v`, if it is finite and `> 0`.
    pub fn new(v: f64) -> Result<Self, ValueError> {
        if v.is_finite() && v > 0.0 {
            Ok(Positive(v))
        } else {
            Err(ValueError::NotPositive { got: v })
        }
    }

    /// The number.
    pub fn get(self) -> f64 {
        self.0
    }
}

impl<'de> Deserialize<'de> for Positive {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        deserialize_checked(d, Positive::new)
    }
}

/// An angle in radians strictly between 0 and pi/2.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct AngleRad(f64);

impl AngleRad {
    /// `v`, if `0 < v < pi/2`.
    pub fn new(v: f64) -> Result<Self, ValueError> {
        in_open(v, 0.0, std::f64::consts::FRAC_PI_2, "(0, pi/2)").map(AngleRad)
    }

    /// The angle in radians.
    pub fn get(self) -> f64 {
        self.0
    }
}

impl<'de> Deserialize<'de> for AngleRad {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        deserialize_checked(d, AngleRad::new)
    }
}

/// An angle in degrees strictly between 0 and 90.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct AngleDeg(f64);

impl AngleDeg {
    /// `v`, if `0 < v < 90`.
    pub fn new(v: f64) -> Result<Self, ValueError> {
        in_open(v, 0.0, 90.0, "(0, 90)").map(AngleDeg)
    }

    /// The angle in degrees.
    pub fn get(self) -> f64 {
        self.0
    }
}

impl<'de> Deserialize<'de> for AngleDeg {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        deserialize_checked(d, AngleDeg::new)
    }
}

/// An integration tolerance, strictly between 0 and [`super::MAX_TOLERANCE`].
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct Tolerance(f64);

impl Tolerance {
    /// `v`, if `0 < v < 1e-2`.
    pub fn new(v: f64) -> Result<Self, ValueError> {
        in_open(v, 0.0, super::MAX_TOLERANCE, "(0, 1e-2)").map(Tolerance)
    }

    /// The tolerance.
    pub fn get(self) -> f64 {
        self.0
    }
}

impl<'de> Deserialize<'de> for Tolerance {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        deserialize_checked(d, Tolerance::new)
    }
}

/// A sampling rate in Hz, `> 0` and at most [`super::MAX_SAMPLE_RATE_HZ`].
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct SampleRate(f64);

impl SampleRate {
    /// `v`, if `0 < v <= 1e6`.
    pub fn new(v: f64) -> Result<Self, ValueError> {
        if v > 0.0 && v <= super::MAX_SAMPLE_RATE_HZ {
            Ok(SampleRate(v))
        } else {
            Err(ValueError::OutOfInterval {
                got: v,
                interval: "(0, 1e6]",
            })
        }
    }

    /// The rate in Hz.
    pub fn get(self) -> f64 {
        self.0
    }
}

impl<'de> Deserialize<'de> for SampleRate {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        deserialize_checked(d, SampleRate::new)
    }
}

/// An integer count in `MIN..=MAX`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Count<const MIN: usize, const MAX: usize>(usize);

impl<const MIN: usize, const MAX: usize> Count<MIN, MAX> {
    /// `n`, if `MIN <= n <= MAX`.
    pub fn new(n: usize) -> Result<Self, ValueError> {
        if (MIN..=MAX).contains(&n) {
            Ok(Count(n))
        } else {
            Err(ValueError::OutOfCount {
                got: n,
                min: MIN,
                max: MAX,
            })
        }
    }

    /// The count.
    pub fn get(self) -> usize {
        self.0
    }
}

impl<'de, const MIN: usize, const MAX: usize> Deserialize<'de> for Count<MIN, MAX> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Count::new(usize::deserialize(d)?).map_err(reject)
    }
}

/// Number of steps of a simulation (`simulation.steps`).
pub type Steps = Count<1, { super::MAX_STEPS }>;
/// Number of steps of a stability run (`stability.steps`).
pub type StabilitySteps = Count<1, { super::MAX_STABILITY_STEPS }>;

/// The string `"symmetric"` (`leg.stiffness`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Symmetric;

impl Symmetric {
    /// `Symmetric`, if `text` is `symmetric`.
    pub fn new(text: &str) -> Result<Self, ValueError> {
        if text == "symmetric" {
            Ok(Symmetric)
        } else {
            Err(ValueError::NotSymmetric {
                got: text.to_string(),
            })
        }
    }
}

impl fmt::Display for Symmetric {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("symmetric")
    }
}

impl<'de> Deserialize<'de> for Symmetric {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Symmetric::new(&String::deserialize(d)?).map_err(reject)
    }
}

/// Deserialises a string and parses it with `parse`, rejecting with its error.
pub(crate) fn deserialize_parsed<'de, D, T>(
    d: D,
    parse: impl FnOnce(&str) -> Result<T, ValueError>,
) -> Result<T, D::Error>
where
    D: Deserializer<'de>,
{
    let text = String::deserialize(d)?;
    parse(&text).map_err(reject)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Deserialize)]
    struct One<T> {
        v: T,
    }

    fn toml_value<T: for<'de> Deserialize<'de>>(v: &str) -> Result<T, toml::de::Error> {
        toml::from_str::<One<T>>(&format!("v = {v}")).map(|o| o.v)
    }

    #[test]
    fn constructors_check_their_ranges() {
        assert_eq!(Positive::new(2.5).unwrap().get(), 2.5);
        for bad in [0.0, -1.0, f64::INFINITY, f64::NAN] {
            assert!(Positive::new(bad).is_err(), "{bad}");
        }
        assert_eq!(
            Positive::new(-1.0),
            Err(ValueError::NotPositive { got: -1.0 })
        );
        assert!(AngleRad::new(1.5).is_ok() && AngleRad::new(1.571).is_err());
        assert!(AngleRad::new(0.0).is_err() && AngleRad::new(f64::NAN).is_err());
        assert!(AngleDeg::new(89.9).is_ok() && AngleDeg::new(90.0).is_err());
        assert!(Tolerance::new(9.9e-3).is_ok() && Tolerance::new(1e-2).is_err());
        assert!(Tolerance::new(0.0).is_err());
        assert!(SampleRate::new(1e6).is_ok() && SampleRate::new(1e6 + 1.0).is_err());
        assert!(SampleRate::new(0.0).is_err() && SampleRate::new(f64::NAN).is_err());
        assert_eq!(Steps::new(1).unwrap().get(), 1);
        assert_eq!(
            Steps::new(0),
            Err(ValueError::OutOfCount {
                got: 0,
                min: 1,
                max: 100_000
            })
        );
        assert!(StabilitySteps::new(10_000).is_ok() && StabilitySteps::new(10_001).is_err());
        assert!(Symmetric::new("symmetric").is_ok());
        assert_eq!(
            Symmetric::new("Symmetric").unwrap_err().got().as_deref(),
            Some("\"Symmetric\"")
        );
    }

    #[test]
    fn deserialising_outside_a_scenario_gives_the_generic_message() {
        assert_eq!(toml_value::<Positive>("3").unwrap().get(), 3.0);
        let e = toml_value::<Positive>("-3").unwrap_err();
        assert_eq!(e.message(), "expected a positive finite number, got -3");
        assert_eq!(e.span(), Some(4..6));
        let e = toml_value::<AngleRad>("nan").unwrap_err();
        assert_eq!(e.message(), "expected a number in (0, pi/2), got NaN");
        let e = toml_value::<Steps>("0").unwrap_err();
        assert_eq!(e.message(), "expected an integer in 1..=100000, got 0");
        // A wrong type is serde's error, not ours.
        let e = toml_value::<Positive>("\"x\"").unwrap_err();
        assert!(e.message().contains("invalid type"), "{}", e.message());
    }

    #[test]
    fn capture_returns_the_last_value_error_only_inside() {
        let (r, got) = capture(|| toml_value::<Positive>("0"));
        assert!(r.is_err());
        assert_eq!(got, Some(ValueError::NotPositive { got: 0.0 }));
        let (r, got) = capture(|| toml_value::<Positive>("\"x\""));
        assert!(r.is_err());
        assert_eq!(got, None);
        // Outside `capture` nothing is kept, so a later capture starts empty.
        assert!(toml_value::<Positive>("0").is_err());
        let (r, got) = capture(|| toml_value::<Positive>("1"));
        assert!(r.is_ok());
        assert_eq!(got, None);
    }
}
