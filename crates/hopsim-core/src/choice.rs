//! Named choices (dynamics, criteria, failures, phases, integrators): one definition gives each
//! its names, parsing, serde form, the list of its values and the text of its errors.
//!
//! A choice is declared once with [`choice!`](crate::choice!); everything else (the command
//! line's possible values, scenario keys, CSV and JSON fields) reads it from the [`Choice`]
//! trait.

use std::fmt;

/// A closed set of named values.
pub trait Choice: Copy + Eq + fmt::Debug + fmt::Display + Send + Sync + 'static {
    /// What the choice is called in messages (`dynamics`, `criterion`, ...).
    const WHAT: &'static str;
    /// Every value, in the order of their definition.
    const ALL: &'static [Self];
    /// The name of each value (as written in scenarios, on the command line and in outputs),
    /// in the order of [`Choice::ALL`].
    const NAMES: &'static [&'static str];

    /// The name of this value.
    fn name(self) -> &'static str;

    /// One line saying what this value means.
    fn describe(self) -> &'static str;

    /// The value called `name`, or an error listing the names.
    #[inline]
    fn parse_name(name: &str) -> Result<Self, UnknownChoice> {
        Self::ALL
            .iter()
            .copied()
            .find(|v| v.name() == name)
            .ok_or_else(|| UnknownChoice {
                what: Self::WHAT,
                got: name.to_string(),
                expected: Self::NAMES,
            })
    }
}

/// A name that is none of a choice's values.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownChoice {
    /// What the choice is called (`dynamics`).
    pub what: &'static str,
    /// The name given.
    pub got: String,
    /// The valid names.
    pub expected: &'static [&'static str],
}

pub use crate::text::list_or;

impl fmt::Display for UnknownChoice {
    #[inline]
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "unknown {} '{}': expected {}",
            self.what,
            crate::text::cut_text(&self.got),
            list_or(self.expected)
        )
    }
}

impl std::error::Error for UnknownChoice {}

/// Declares a [`Choice`]: an enum whose variants each have a name and a description.
///
/// ```
/// hopsim_core::choice! {
///     /// A colour.
///     pub enum Colour: "colour" {
///         /// Red light.
///         Red = "red": "long wavelengths",
///         /// Blue light.
///         Blue = "blue": "short wavelengths",
///     }
/// }
/// use hopsim_core::choice::Choice;
/// assert_eq!("blue".parse::<Colour>(), Ok(Colour::Blue));
/// assert_eq!(Colour::Red.to_string(), "red");
/// assert_eq!(
///     "green".parse::<Colour>().unwrap_err().to_string(),
///     "unknown colour 'green': expected red or blue"
/// );
/// assert_eq!(serde_json::to_string(&Colour::Red).unwrap(), "\"red\"");
/// ```
#[macro_export]
macro_rules! choice {
    (
        $(#[$meta:meta])*
        $vis:vis enum $ty:ident : $what:literal {
            $( $(#[$vmeta:meta])* $variant:ident = $name:literal : $describe:literal ),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        $vis enum $ty {
            $( $(#[$vmeta])* $variant ),+
        }

        impl $crate::choice::Choice for $ty {
            const WHAT: &'static str = $what;
            const ALL: &'static [Self] = &[$($ty::$variant),+];
            const NAMES: &'static [&'static str] = &[$($name),+];

            #[inline]
            fn name(self) -> &'static str {
                match self {
                    $($ty::$variant => $name),+
                }
            }

            #[inline]
            fn describe(self) -> &'static str {
                match self {
                    $($ty::$variant => $describe),+
                }
            }
        }

        impl $ty {
            /// Every value, in the order of their definition.
            pub const ALL: &'static [$ty] = <$ty as $crate::choice::Choice>::ALL;

            /// The name used in scenarios, on the command line and in outputs.
            #[inline]
            pub fn name(&self) -> &'static str {
                $crate::choice::Choice::name(*self)
            }

            /// One line saying what this value means.
            #[inline]
            pub fn describe(&self) -> &'static str {
                $crate::choice::Choice::describe(*self)
            }
        }

        impl ::std::fmt::Display for $ty {
            #[inline]
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.write_str(self.name())
            }
        }

        impl ::std::str::FromStr for $ty {
            type Err = $crate::choice::UnknownChoice;
            #[inline]
            fn from_str(s: &str) -> Result<Self, Self::Err> {
                <$ty as $crate::choice::Choice>::parse_name(s)
            }
        }

        impl ::serde::Serialize for $ty {
            #[inline]
            fn serialize<S: ::serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.serialize_str(self.name())
            }
        }

        impl<'de> ::serde::Deserialize<'de> for $ty {
            #[inline]
            fn deserialize<D: ::serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                struct V;
                impl ::serde::de::Visitor<'_> for V {
                    type Value = $ty;
                    #[inline]
                    fn expecting(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                        write!(f, "one of {}", $crate::choice::list_or(
                            <$ty as $crate::choice::Choice>::NAMES))
                    }
                    #[inline]
                    fn visit_str<E: ::serde::de::Error>(self, v: &str) -> Result<$ty, E> {
                        <$ty as $crate::choice::Choice>::parse_name(v).map_err(|_| {
                            E::unknown_variant(v, <$ty as $crate::choice::Choice>::NAMES)
                        })
                    }
                }
                d.deserialize_str(V)
            }
        }
    };
}
