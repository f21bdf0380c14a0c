//! How a configuration section is defined: one list per section gives each
//! key's doc comment, type, default and ranges, and `section!` writes from
//! it the struct, its `Default`, its range checks and the [`Schema`] that the
//! template prints. Nothing about a key is written twice.

use crate::error::Result;
use crate::names::Named;

/// One key of a section, as its definition gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct Key {
    /// The key, e.g. `error_tolerance`.
    pub name: &'static str,
    /// Its doc comment, a line each (as `///` gives it: a leading space).
    pub doc: &'static str,
    /// What its value must be, one text per range (`> 0`).
    pub ranges: Vec<String>,
    /// The names it accepts, for a named enumeration; else empty.
    pub names: &'static [&'static str],
    /// The doc comment of each name.
    pub name_docs: &'static [&'static str],
}

/// A section: its doc comment, its keys and its subsections, in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct Schema {
    /// The section struct's doc comment.
    pub doc: &'static str,
    /// Its keys.
    pub keys: Vec<Key>,
    /// Its subsections (`[path.z]` in `[path]`) by key.
    pub sections: Vec<(&'static str, Schema)>,
}

/// A struct written by `section!`.
pub trait Section {
    /// The definitions of its keys and subsections.
    fn schema() -> Schema;
    /// Checks every key against its ranges, subsections included; `prefix`
    /// is the section's dotted name with a trailing dot (`"path.z."`), for
    /// the error.
    fn check_ranges(&self, prefix: &str) -> Result<()>;
}

/// What the template says about a key's type beyond its ranges: the names
/// a named enumeration accepts.
pub trait KeyType {
    /// The accepted names, empty for other types.
    const NAMES: &'static [&'static str] = &[];
    /// The doc comment of each name.
    const DOCS: &'static [&'static str] = &[];
}

impl<T: Named> KeyType for T {
    const NAMES: &'static [&'static str] = T::NAMES;
    const DOCS: &'static [&'static str] = T::DOCS;
}

macro_rules! plain_key_types {
    ($($t:ty),*) => { $(impl KeyType for $t {})* };
}

plain_key_types!(
    f64,
    usize,
    String,
    Option<f64>,
    Option<String>,
    Option<Vec<f64>>,
    Option<Vec<Vec<f64>>>,
    Vec<f64>,
    Vec<String>,
    Vec<[f64; 3]>,
    [f64; 3],
    [[f64; 3]; 2],
    [[f64; 3]; 3]
);

/// A configuration section: its keys, each with its doc comment, type,
/// default and (optionally) ranges checked in order, then its subsections.
///
/// ```ignore
/// section! {
///     /// `[dlcc]`: the search of Fig. 8.
///     pub struct DlccConfig {
///         /// Payload increment of the coarse search (kg).
///         step: f64 = 0.1, range Positive;
///     }
///     sections {
///         /// `[dlcc.more]`.
///         more: MoreConfig;
///     }
/// }
/// ```
///
/// Every field is public; extra attributes (serde's) may follow a key's doc
/// comment. The struct denies unknown keys and takes every missing key from
/// its default.
macro_rules! section {
    (
        $(#[$($attr:tt)*])*
        pub struct $name:ident {
            $(
                $(#[$($fattr:tt)*])*
                $field:ident : $ty:ty = $default:expr $(, range $($range:expr),+)? ;
            )*
        }
        $(sections {
            $(
                $(#[$($sattr:tt)*])*
                $sub:ident : $subty:ty ;
            )*
        })?
    ) => {
        $(#[$($attr)*])*
        #[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
        #[serde(deny_unknown_fields, default)]
        pub struct $name {
            $(
                $(#[$($fattr)*])*
                #[doc = ""]
                #[doc = concat!("Default: `", stringify!($default), "`.")]
                $(#[doc = concat!("Range: ", $("`", stringify!($range), "` "),+)])?
                pub $field: $ty,
            )*
            $($(
                $(#[$($sattr)*])*
                pub $sub: $subty,
            )*)?
        }

        impl Default for $name {
            fn default() -> Self {
                Self {
                    $($field: $default,)*
                    $($($sub: <$subty>::default(),)*)?
                }
            }
        }

        impl $crate::config::schema::Section for $name {
            fn schema() -> $crate::config::schema::Schema {
                $crate::config::schema::Schema {
                    doc: $crate::doc_text!($(#[$($attr)*])*),
                    keys: vec![$($crate::config::schema::Key {
                        name: stringify!($field),
                        doc: $crate::doc_text!($(#[$($fattr)*])*),
                        ranges: vec![$($(
                            $crate::config::range::Requirement::requirement(&$range)
                        ),+)?],
                        names: <$ty as $crate::config::schema::KeyType>::NAMES,
                        name_docs: <$ty as $crate::config::schema::KeyType>::DOCS,
                    }),*],
                    sections: vec![$($(
                        (
                            stringify!($sub),
                            <$subty as $crate::config::schema::Section>::schema(),
                        )
                    ),*)?],
                }
            }

            fn check_ranges(&self, prefix: &str) -> $crate::error::Result<()> {
                let _ = prefix;
                $($($(
                    $crate::config::range::Range::<$ty>::check(
                        &$range,
                        &format!("{prefix}{}", stringify!($field)),
                        &self.$field,
                    )?;
                )+)?)*
                $($(
                    $crate::config::schema::Section::check_ranges(
                        &self.$sub,
                        &format!("{prefix}{}.", stringify!($sub)),
                    )?;
                )*)?
                Ok(())
            }
        }
    };
}

pub(crate) use section;
