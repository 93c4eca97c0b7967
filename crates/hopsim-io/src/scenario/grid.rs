//! Stability grids: ranges `A:B:N`, the stiffness and angle axes built from them, and the
//! validated [`StabilityGrid`] of a sweep; each check has its typed error.

use super::values::{deserialize_parsed, ValueError};
use super::{MAX_GRID_CELLS, MAX_RANGE_COUNT, MAX_STABILITY_STEPS};
use hopsim_core::model::{alpha_from_horizontal_deg, Body};
use serde::{Deserialize, Deserializer, Serialize};
use std::f64::consts::FRAC_PI_2;
use std::fmt;
use std::str::FromStr;

/// What the stability sweep computes and which runs count as stable (shared with the sweep).
pub use hopsim_analysis::apex::Criterion;

/// `count` evenly spaced values from `from` to `to`, both included; written `A:B:N`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Range {
    /// First value `A`.
    pub from: f64,
    /// Last value `B`.
    pub to: f64,
    /// Number of values `N`.
    pub count: usize,
}

impl Range {
    /// The values: `[from]` when `count == 1`, otherwise `count` values whose first is exactly
    /// `from` and last exactly `to`.
    pub fn values(&self) -> Vec<f64> {
        match self.count {
            0 => Vec::new(),
            1 => vec![self.from],
            n => {
                let last = n - 1;
                (0..n)
                    .map(|i| {
                        if i == last {
                            self.to
                        } else {
                            self.from + (self.to - self.from) * (i as f64) / (last as f64)
                        }
                    })
                    .collect()
            }
        }
    }

    /// Number of values.
    pub fn len(&self) -> usize {
        self.count
    }

    /// Whether there are no values (never true for a parsed range).
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.from, self.to, self.count)
    }
}

/// Why a text is not a range `A:B:N`; every message quotes the text.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RangeError {
    /// Not three fields separated by `:`.
    #[error("expected A:B:N with N >= 1, got '{text}'")]
    Fields {
        /// The text given.
        text: String,
    },
    /// `A` or `B` is not a number.
    #[error("expected A:B:N with numbers A and B, got '{text}' ('{field}' is not a number)")]
    NotANumber {
        /// The text given.
        text: String,
        /// The field that is not a number.
        field: String,
    },
    /// `N` is not a non-negative integer.
    #[error("expected A:B:N with an integer N >= 1, got '{text}' ('{field}' is not an integer)")]
    NotAnInteger {
        /// The text given.
        text: String,
        /// The field that is not an integer.
        field: String,
    },
    /// `A` or `B` is infinite or NaN.
    #[error("expected A:B:N with finite A and B, got '{text}'")]
    NotFinite {
        /// The text given.
        text: String,
    },
    /// `N = 0`.
    #[error("expected A:B:N with N >= 1, got '{text}'")]
    NoValues {
        /// The text given.
        text: String,
    },
    /// `N` above [`MAX_RANGE_COUNT`].
    #[error("expected A:B:N with N <= {MAX_RANGE_COUNT}, got '{text}'")]
    TooManyValues {
        /// The text given.
        text: String,
    },
    /// `A > B`.
    #[error("expected A:B:N with A <= B, got '{text}'")]
    Descending {
        /// The text given.
        text: String,
    },
    /// `A == B` with `N != 1`.
    #[error("expected A:B:N with N = 1 when A == B, got '{text}'")]
    RepeatedValue {
        /// The text given.
        text: String,
    },
    /// `A < B` whose `N` values are not told apart: neighbours that collide after rounding or
    /// lie closer than `1e-9` of the larger magnitude (a chart could not draw them).
    #[error("expected A:B:N whose N values are distinct (neighbours at least 1e-9 of |A| or |B| apart), got '{text}', whose values collide after rounding")]
    Indistinct {
        /// The text given.
        text: String,
    },
    /// `A < B` with `N == 1`.
    #[error(
        "expected A:B:N with N >= 2 when A < B (write A:A:1 for a single value), got '{text}'"
    )]
    SingleValue {
        /// The text given.
        text: String,
    },
}

impl FromStr for Range {
    type Err = RangeError;

    /// Parses `A:B:N`: finite numbers `A <= B`, an integer `1 <= N <= 2001`; `A == B` needs
    /// `N == 1` and `A < B` needs `N >= 2`.
    fn from_str(text: &str) -> Result<Self, RangeError> {
        // The text as messages quote it (cut when long).
        let t = || crate::export::cut_text(text).into_owned();
        let fields: Vec<&str> = text.split(':').map(str::trim).collect();
        let [a, b, n] = fields[..] else {
            return Err(RangeError::Fields { text: t() });
        };
        let number = |s: &str| {
            s.parse::<f64>().map_err(|_| RangeError::NotANumber {
                text: t(),
                field: crate::export::cut_text(s).into_owned(),
            })
        };
        let from = number(a)?;
        let to = number(b)?;
        let count: usize = n.parse().map_err(|_| RangeError::NotAnInteger {
            text: t(),
            field: crate::export::cut_text(n).into_owned(),
        })?;
        if !from.is_finite() || !to.is_finite() {
            return Err(RangeError::NotFinite { text: t() });
        }
        if count == 0 {
            return Err(RangeError::NoValues { text: t() });
        }
        if count > MAX_RANGE_COUNT {
            return Err(RangeError::TooManyValues { text: t() });
        }
        if from > to {
            return Err(RangeError::Descending { text: t() });
        }
        if from == to && count != 1 {
            return Err(RangeError::RepeatedValue { text: t() });
        }
        if from < to && count == 1 {
            return Err(RangeError::SingleValue { text: t() });
        }
        let range = Range { from, to, count };
        if count >= 2 {
            let v = range.values();
            let scale = from.abs().max(to.abs());
            let step = (to - from) / (count - 1) as f64;
            let increasing = v.windows(2).all(|w| w[0] < w[1]);
            if !increasing || !(step >= 1e-9 * scale) {
                return Err(RangeError::Indistinct { text: t() });
            }
        }
        Ok(range)
    }
}

/// A [`RangeError`] for a named input (a TOML key or a command-line flag).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{name}: {error}")]
pub struct NamedRangeError {
    /// The key or flag, e.g. `--k-kn`.
    pub name: String,
    /// What is wrong with the range.
    pub error: RangeError,
}

/// Parses a range `A:B:N` given for `name` (a TOML key or a command-line flag); the error's
/// message names it, e.g. `--k-kn: expected A:B:N with N >= 1, got '5:50'`.
pub fn parse_range(name: &str, text: &str) -> Result<Range, NamedRangeError> {
    text.parse::<Range>().map_err(|error| NamedRangeError {
        name: name.to_string(),
        error,
    })
}

/// Why a range is not admissible for its axis.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum AxisError {
    /// A stiffness axis that starts at or below zero.
    #[error("expected stiffnesses > 0, got a range starting at {}{}", crate::export::fmt_num(*from), if *.physical { " kN/m" } else { "" })]
    NonPositiveStiffness {
        /// The first value.
        from: f64,
        /// Whether the axis is in kN/m (rather than dimensionless).
        physical: bool,
    },
    /// An `alpha0_deg` axis not inside (0, 90) degrees.
    #[error("expected angles from the horizontal in (0, 90) degrees, got {}..{}", crate::export::fmt_num(*from), crate::export::fmt_num(*to))]
    Alpha0Deg {
        /// The first value.
        from: f64,
        /// The last value.
        to: f64,
    },
    /// An `alpha_rad` axis not inside (0, pi/2) radians.
    #[error("expected angles from the vertical in (0, pi/2) radians, got {}..{}", crate::export::fmt_num(*from), crate::export::fmt_num(*to))]
    AlphaRad {
        /// The first value.
        from: f64,
        /// The last value.
        to: f64,
    },
    /// A normalised apex height axis `s` not inside (0, 1).
    #[error("expected normalised apex heights s = y / e in (0, 1), got {}..{}", crate::export::fmt_num(*from), crate::export::fmt_num(*to))]
    NormalisedHeight {
        /// The first value.
        from: f64,
        /// The last value.
        to: f64,
    },
    /// A signed angle axis (degrees from the vertical) not inside [-90, 90].
    #[error("expected angles of attack from the vertical in [-90, 90] degrees, got {}..{}", crate::export::fmt_num(*from), crate::export::fmt_num(*to))]
    SignedAlphaDeg {
        /// The first value.
        from: f64,
        /// The last value.
        to: f64,
    },
    /// An apex height axis (m) that starts at or below zero.
    #[error("expected apex heights > 0 m, got a range starting at {} m", crate::export::fmt_num(*from))]
    ApexHeight {
        /// The first value.
        from: f64,
    },
    /// An apex speed axis (m/s) that starts below zero.
    #[error("expected forward apex speeds >= 0 m/s, got a range starting at {} m/s", crate::export::fmt_num(*from))]
    ApexSpeed {
        /// The first value.
        from: f64,
    },
}

/// The stiffness axis of a stability grid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StiffnessAxis {
    /// Physical stiffness in kN/m.
    KknPerM(Range),
    /// Dimensionless stiffness `K = k l0 / (m g)`.
    K(Range),
}

impl StiffnessAxis {
    /// The range as given (in its own unit).
    pub fn range(&self) -> &Range {
        match self {
            StiffnessAxis::KknPerM(r) | StiffnessAxis::K(r) => r,
        }
    }

    /// The dimensionless stiffnesses `K` of the axis, for `body`, in axis order.
    pub fn dimensionless_values(&self, body: &Body) -> Vec<f64> {
        match self {
            StiffnessAxis::KknPerM(r) => r
                .values()
                .into_iter()
                .map(|k| body.dimensionless_stiffness(k * 1000.0))
                .collect(),
            StiffnessAxis::K(r) => r.values(),
        }
    }

    /// Checks that every stiffness is positive.
    pub fn validate(&self) -> Result<(), AxisError> {
        let r = self.range();
        if r.from > 0.0 {
            Ok(())
        } else {
            Err(AxisError::NonPositiveStiffness {
                from: r.from,
                physical: matches!(self, StiffnessAxis::KknPerM(_)),
            })
        }
    }
}

/// The angle-of-attack axis of a stability grid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AngleAxis {
    /// `alpha0` from the horizontal, in degrees.
    Alpha0Deg(Range),
    /// `alpha` from the vertical, in radians.
    AlphaRad(Range),
}

impl AngleAxis {
    /// The range as given (in its own unit and reference).
    pub fn range(&self) -> &Range {
        match self {
            AngleAxis::Alpha0Deg(r) | AngleAxis::AlphaRad(r) => r,
        }
    }

    /// The angles of attack from the vertical, in radians, in axis order (an ascending
    /// `alpha0_deg` axis gives descending `alpha`).
    pub fn alpha_values(&self) -> Vec<f64> {
        match self {
            AngleAxis::Alpha0Deg(r) => r
                .values()
                .into_iter()
                .map(alpha_from_horizontal_deg)
                .collect(),
            AngleAxis::AlphaRad(r) => r.values(),
        }
    }

    /// Checks that every angle lies strictly between 0 and 90 degrees.
    pub fn validate(&self) -> Result<(), AxisError> {
        let &Range { from, to, .. } = self.range();
        match self {
            AngleAxis::Alpha0Deg(_) if !(from > 0.0 && to < 90.0) => {
                Err(AxisError::Alpha0Deg { from, to })
            }
            AngleAxis::AlphaRad(_) if !(from > 0.0 && to < FRAC_PI_2) => {
                Err(AxisError::AlphaRad { from, to })
            }
            _ => Ok(()),
        }
    }
}

/// An axis of a viability grid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ViabilityAxis {
    /// Normalised apex heights `s = y / e`, in (0, 1).
    S(Range),
    /// Angles of attack from the vertical in degrees, in [-90, 90] (negative: foot behind).
    AlphaDeg(Range),
    /// Apex heights in m, > 0 (the two-dimensional kernel).
    HeightM(Range),
    /// Forward apex speeds in m/s, >= 0 (the two-dimensional kernel).
    SpeedMS(Range),
}

impl ViabilityAxis {
    /// The range as given.
    pub fn range(&self) -> &Range {
        match self {
            ViabilityAxis::S(r)
            | ViabilityAxis::AlphaDeg(r)
            | ViabilityAxis::HeightM(r)
            | ViabilityAxis::SpeedMS(r) => r,
        }
    }

    /// Checks that the values lie inside the axis's open interval.
    pub fn validate(&self) -> Result<(), AxisError> {
        let &Range { from, to, .. } = self.range();
        match self {
            ViabilityAxis::S(_) if !(from > 0.0 && to < 1.0) => {
                Err(AxisError::NormalisedHeight { from, to })
            }
            ViabilityAxis::AlphaDeg(_) if !(from >= -90.0 && to <= 90.0) => {
                Err(AxisError::SignedAlphaDeg { from, to })
            }
            ViabilityAxis::HeightM(_) if !(from > 0.0) => Err(AxisError::ApexHeight { from }),
            ViabilityAxis::SpeedMS(_) if !(from >= 0.0) => Err(AxisError::ApexSpeed { from }),
            _ => Ok(()),
        }
    }
}

macro_rules! axis_range {
    ($(#[$doc:meta])* $name:ident => $axis:ident :: $variant:ident) => {
        $(#[$doc])*
        ///
        /// Deserialised from a string `"A:B:N"`; the range must parse and suit the axis.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct $name(Range);

        impl $name {
            /// `range`, if it suits the axis.
            pub fn new(range: Range) -> Result<Self, AxisError> {
                $axis::$variant(range).validate()?;
                Ok($name(range))
            }

            /// The range.
            pub fn range(&self) -> Range {
                self.0
            }

            /// The axis.
            pub fn axis(&self) -> $axis {
                $axis::$variant(self.0)
            }
        }

        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                deserialize_parsed(d, |text| {
                    let range = text.parse::<Range>().map_err(ValueError::Range)?;
                    $name::new(range).map_err(ValueError::Axis)
                })
            }
        }
    };
}

axis_range!(
    /// A stiffness axis in kN/m (`stability.k_kn_per_m`): stiffnesses `> 0`.
    KnPerMRange => StiffnessAxis::KknPerM
);
axis_range!(
    /// A dimensionless stiffness axis (`stability.K`): stiffnesses `> 0`.
    KRange => StiffnessAxis::K
);
axis_range!(
    /// An angle axis from the horizontal in degrees (`stability.alpha0_deg`): in (0, 90).
    Alpha0DegRange => AngleAxis::Alpha0Deg
);
axis_range!(
    /// An angle axis from the vertical in radians (`stability.alpha_rad`): in (0, pi/2).
    AlphaRadRange => AngleAxis::AlphaRad
);

axis_range!(
    /// A normalised apex height axis (`viability.s`): in (0, 1).
    SRange => ViabilityAxis::S
);
axis_range!(
    /// A signed angle axis from the vertical in degrees (`viability.alpha_deg`): in [-90, 90].
    SignedAlphaDegRange => ViabilityAxis::AlphaDeg
);
axis_range!(
    /// An apex height axis in m (`viability.heights_m`): heights `> 0`.
    HeightMRange => ViabilityAxis::HeightM
);
axis_range!(
    /// A forward apex speed axis in m/s (`viability.speeds_m_s`): speeds `>= 0`.
    SpeedMSRange => ViabilityAxis::SpeedMS
);

/// Why a stability grid is not admissible.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum GridError {
    /// One of the axes.
    #[error(transparent)]
    Axis(AxisError),
    /// The number of steps a run must survive.
    #[error("expected a number of steps in 1..={MAX_STABILITY_STEPS}, got {steps}")]
    Steps {
        /// The number given.
        steps: usize,
    },
    /// More than [`MAX_GRID_CELLS`] cells.
    #[error(
        "expected a grid of at most {MAX_GRID_CELLS} cells, got {stiffnesses} x {angles} = {cells}"
    )]
    Cells {
        /// Values of the stiffness axis.
        stiffnesses: usize,
        /// Values of the angle axis.
        angles: usize,
        /// Their product (saturating).
        cells: usize,
    },
}

/// The grid and settings of a stability sweep.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StabilityGrid {
    /// The stiffness axis.
    pub stiffness: StiffnessAxis,
    /// The angle-of-attack axis.
    pub angle: AngleAxis,
    /// Steps a run must survive to count as stable.
    pub steps: usize,
    /// What each cell computes.
    pub criterion: Criterion,
}

impl StabilityGrid {
    /// A validated grid: positive stiffnesses, angles in (0, 90) degrees, `1 <= steps <= 10000`
    /// and at most [`MAX_GRID_CELLS`] cells.
    pub fn new(
        stiffness: StiffnessAxis,
        angle: AngleAxis,
        steps: usize,
        criterion: Criterion,
    ) -> Result<Self, GridError> {
        stiffness.validate().map_err(GridError::Axis)?;
        angle.validate().map_err(GridError::Axis)?;
        if !(1..=MAX_STABILITY_STEPS).contains(&steps) {
            return Err(GridError::Steps { steps });
        }
        let grid = StabilityGrid {
            stiffness,
            angle,
            steps,
            criterion,
        };
        if grid.cells() > MAX_GRID_CELLS {
            return Err(GridError::Cells {
                stiffnesses: stiffness.range().count,
                angles: angle.range().count,
                cells: grid.cells(),
            });
        }
        Ok(grid)
    }

    /// Number of cells, `n_K * n_alpha` (saturating).
    pub fn cells(&self) -> usize {
        self.stiffness
            .range()
            .count
            .saturating_mul(self.angle.range().count)
    }
}

/// The grid and failure rules of a viability computation (`[viability]`): the normalised
/// apex heights of the kernel at the start energy, and, for the two-dimensional kernel, apex
/// heights and speeds and a sweep of a scenario key.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ViabilitySpec {
    /// Normalised apex heights `s = y / e` (the kernel at the start energy).
    pub s: Option<Range>,
    /// Angles of attack from the vertical, degrees.
    pub alpha_deg: Range,
    /// Which failure rules.
    pub failure_set: hopsim_analysis::apex::viability::FailureSet,
    /// Apex heights in m (the two-dimensional kernel).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heights_m: Option<Range>,
    /// Forward apex speeds in m/s (the two-dimensional kernel).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speeds_m_s: Option<Range>,
    /// A sweep of the two-dimensional kernel over a scenario key, `KEY=LIST`
    /// (`leg.damping_s=0.001,0.005,0.01:0.19:19`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sweep: Option<String>,
}

impl ViabilitySpec {
    /// A validated grid: `s` in (0, 1), angles in (-90, 90) degrees, at most
    /// [`MAX_GRID_CELLS`] pairs.
    pub fn new(
        s: Range,
        alpha_deg: Range,
        failure_set: hopsim_analysis::apex::viability::FailureSet,
    ) -> Result<Self, GridError> {
        ViabilityAxis::S(s).validate().map_err(GridError::Axis)?;
        ViabilityAxis::AlphaDeg(alpha_deg)
            .validate()
            .map_err(GridError::Axis)?;
        let cells = s.count.saturating_mul(alpha_deg.count);
        if cells > MAX_GRID_CELLS {
            return Err(GridError::Cells {
                stiffnesses: s.count,
                angles: alpha_deg.count,
                cells,
            });
        }
        Ok(ViabilitySpec {
            s: Some(s),
            alpha_deg,
            failure_set,
            heights_m: None,
            speeds_m_s: None,
            sweep: None,
        })
    }
}
