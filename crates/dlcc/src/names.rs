//! Enumerations chosen by name: the configuration's (`kind = "z"`), the
//! CLI's (`--controller osmc`) and the Python binding's (`controller="osmc"`).
//!
//! [`named_enum!`](crate::named_enum) writes an enum with one name per variant and derives from
//! that list everything that reads or writes a name: [`std::str::FromStr`],
//! [`std::fmt::Display`], serde, and [`Named`] (the list itself, for a CLI's
//! possible values and the configuration template). One parsing rule, so a bad
//! name gives the same [`UnknownName`] message wherever it was written.

use thiserror::Error;

#[doc(hidden)]
pub use serde;

/// A name that is none of an enumeration's names.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{what} must be one of {} (got '{got}')", quoted(accepted))]
pub struct UnknownName {
    /// What the name chooses, e.g. "controller".
    pub what: &'static str,
    /// The name given.
    pub got: String,
    /// Every accepted name.
    pub accepted: &'static [&'static str],
}

/// `'a', 'b', 'c'`.
fn quoted(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("'{n}'"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// An enumeration whose variants are chosen by name (see [`named_enum!`](crate::named_enum)).
pub trait Named: Sized + Copy + std::fmt::Debug + 'static {
    /// What the name chooses, for messages: "controller", "path kind".
    const WHAT: &'static str;
    /// Every variant, in the order of [`Named::NAMES`].
    const ALL: &'static [Self];
    /// The accepted names, one per variant.
    const NAMES: &'static [&'static str];
    /// Each variant's doc comment, in the order of [`Named::NAMES`].
    const DOCS: &'static [&'static str];

    /// This variant's name.
    fn name(self) -> &'static str;

    /// The variant called `name`: exactly one of [`Named::NAMES`].
    fn from_name(name: &str) -> Result<Self, UnknownName> {
        Self::NAMES
            .iter()
            .position(|n| *n == name)
            .map(|k| Self::ALL[k])
            .ok_or_else(|| UnknownName {
                what: Self::WHAT,
                got: name.to_string(),
                accepted: Self::NAMES,
            })
    }
}

/// The text of the `#[doc = ...]` attributes among `attrs`, a line each.
#[doc(hidden)]
#[macro_export]
macro_rules! doc_text {
    () => { "" };
    (#[doc = $line:literal] $($rest:tt)*) => {
        concat!($line, "\n", $crate::doc_text!($($rest)*))
    };
    (#[$($other:tt)*] $($rest:tt)*) => { $crate::doc_text!($($rest)*) };
}

/// An enum chosen by name:
///
/// ```
/// dlcc::named_enum! {
///     /// The colour of a thing.
///     #[derive(Default)]
///     pub enum Colour: "colour" {
///         /// Red.
///         #[default]
///         Red = "red",
///         /// Light blue.
///         LightBlue = "light_blue",
///     }
/// }
/// use dlcc::names::Named;
/// assert_eq!("light_blue".parse::<Colour>(), Ok(Colour::LightBlue));
/// assert_eq!(Colour::NAMES, ["red", "light_blue"]);
/// assert_eq!(
///     "blue".parse::<Colour>().unwrap_err().to_string(),
///     "colour must be one of 'red', 'light_blue' (got 'blue')"
/// );
/// ```
///
/// The enum derives `Debug, Clone, Copy, PartialEq, Eq`, has `NAMES` and
/// `name()` of its own, and implements [`Named`], `FromStr` (through
/// [`Named::from_name`]), `Display`, and serde's `Serialize` / `Deserialize`
/// as the name (so a configuration file refuses a bad name with the same
/// message).
#[macro_export]
macro_rules! named_enum {
    (
        $(#[$attr:meta])*
        $vis:vis enum $name:ident : $what:literal {
            $( $(#[$($vattr:tt)*])* $variant:ident = $text:literal ),+ $(,)?
        }
    ) => {
        $(#[$attr])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        $vis enum $name {
            $( $(#[$($vattr)*])* $variant ),+
        }

        impl $name {
            #[doc = concat!("The accepted names: ", $("`", $text, "` "),+)]
            $vis const NAMES: &'static [&'static str] = &[$($text),+];

            /// This variant's name.
            $vis fn name(self) -> &'static str {
                match self {
                    $(Self::$variant => $text),+
                }
            }
        }

        impl $crate::names::Named for $name {
            const WHAT: &'static str = $what;
            const ALL: &'static [Self] = &[$(Self::$variant),+];
            const NAMES: &'static [&'static str] = $name::NAMES;
            const DOCS: &'static [&'static str] =
                &[$($crate::doc_text!($(#[$($vattr)*])*)),+];

            fn name(self) -> &'static str {
                $name::name(self)
            }
        }

        impl ::std::str::FromStr for $name {
            type Err = $crate::names::UnknownName;

            fn from_str(s: &str) -> ::std::result::Result<Self, Self::Err> {
                <Self as $crate::names::Named>::from_name(s)
            }
        }

        impl ::std::fmt::Display for $name {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.write_str(self.name())
            }
        }

        impl $crate::names::serde::Serialize for $name {
            fn serialize<S: $crate::names::serde::Serializer>(
                &self,
                serializer: S,
            ) -> ::std::result::Result<S::Ok, S::Error> {
                serializer.serialize_str(self.name())
            }
        }

        impl<'de> $crate::names::serde::Deserialize<'de> for $name {
            fn deserialize<D: $crate::names::serde::Deserializer<'de>>(
                deserializer: D,
            ) -> ::std::result::Result<Self, D::Error> {
                let text = <::std::string::String as $crate::names::serde::Deserialize>::deserialize(
                    deserializer,
                )?;
                <Self as $crate::names::Named>::from_name(&text)
                    .map_err(<D::Error as $crate::names::serde::de::Error>::custom)
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    crate::named_enum! {
        /// A test enumeration.
        enum Shape: "shape" {
            /// Round.
            /// Very.
            Circle = "circle",
            /// Four sides.
            #[allow(dead_code)]
            Square = "square",
        }
    }

    #[test]
    fn every_name_parses_to_its_variant_and_prints_back() {
        assert_eq!(Shape::NAMES, ["circle", "square"]);
        for (v, n) in Shape::ALL.iter().zip(Shape::NAMES) {
            assert_eq!(n.parse::<Shape>(), Ok(*v));
            assert_eq!(v.to_string(), *n);
        }
        assert_eq!(Shape::DOCS, [" Round.\n Very.\n", " Four sides.\n"]);
    }

    #[test]
    fn a_bad_name_lists_the_accepted_ones() {
        for bad in ["Circle", "circle ", "", "triangle"] {
            let e = bad.parse::<Shape>().expect_err(bad);
            assert_eq!(e.got, bad);
            assert_eq!(
                e.to_string(),
                format!("shape must be one of 'circle', 'square' (got '{bad}')")
            );
        }
    }

    #[test]
    fn serde_reads_and_writes_the_name() {
        #[derive(serde::Serialize, serde::Deserialize, PartialEq, Debug)]
        struct T {
            s: Shape,
        }
        let text = toml::to_string(&T { s: Shape::Square }).expect("serialise");
        assert_eq!(text.trim(), "s = \"square\"");
        assert_eq!(toml::from_str::<T>(&text).expect("parse").s, Shape::Square);
        let msg = toml::from_str::<T>("s = \"oval\"")
            .expect_err("bad")
            .to_string();
        assert!(
            msg.contains("shape must be one of 'circle', 'square' (got 'oval')"),
            "{msg}"
        );
    }
}
