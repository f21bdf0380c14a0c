//! Arguments whose values are the names of a `dlcc` enumeration
//! ([`dlcc::names::Named`], e.g. `--controller`): clap's help lists the names
//! with each one's doc, and a bad value gets the enumeration's own error, the
//! one a configuration file and the Python binding give.

use std::ffi::OsStr;
use std::marker::PhantomData;

use clap::builder::{PossibleValue, TypedValueParser};
use dlcc::names::Named;

/// The `value_parser` of an argument naming a `T`.
pub fn named<T: Named + Send + Sync>() -> NamedParser<T> {
    NamedParser(PhantomData)
}

/// See [`named`].
#[derive(Clone)]
pub struct NamedParser<T>(PhantomData<T>);

impl<T: Named + Send + Sync> TypedValueParser for NamedParser<T> {
    type Value = T;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &OsStr,
    ) -> Result<T, clap::Error> {
        let parse = |name: &str| T::from_name(name);
        parse.parse_ref(cmd, arg, value)
    }

    fn possible_values(&self) -> Option<Box<dyn Iterator<Item = PossibleValue> + '_>> {
        Some(Box::new(T::NAMES.iter().zip(T::DOCS).map(|(name, doc)| {
            let help = doc.split_whitespace().collect::<Vec<_>>().join(" ");
            PossibleValue::new(*name).help(help)
        })))
    }
}
