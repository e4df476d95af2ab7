//! The options' names, as the CLI, JSON and technique settings spell them:
//! `Display` and `FromStr` for [`Precision`], [`Scheme`] and [`Method`],
//! from each type's own `name()` — one spelling, written once.

use std::fmt;
use std::str::FromStr;

use crate::volume::{Method, Precision, Scheme};

/// A name that is not one of an option's: what was parsed, what was given
/// and the names it takes.
///
/// ```
/// use shadow_volume::{ParseNameError, Precision};
/// let e: ParseNameError = "fastest".parse::<Precision>().unwrap_err();
/// assert_eq!(e.to_string(), "the precision takes fast, f64 or exact, not 'fastest'");
/// assert_eq!(e.got(), "fastest");
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParseNameError {
    what: &'static str,
    got: String,
    names: &'static [&'static str],
}

impl ParseNameError {
    /// The name given.
    #[must_use]
    pub fn got(&self) -> &str {
        &self.got
    }

    /// The names the option takes.
    #[must_use]
    pub fn names(&self) -> &'static [&'static str] {
        self.names
    }
}

impl fmt::Display for ParseNameError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} takes ", self.what)?;
        if let Some((last, rest)) = self.names.split_last() {
            if !rest.is_empty() {
                write!(f, "{} or ", rest.join(", "))?;
            }
            f.write_str(last)?;
        }
        write!(f, ", not '{}'", self.got)
    }
}

impl std::error::Error for ParseNameError {}

/// `Display` and `FromStr` for an option from its variants and `name()`.
macro_rules! names {
    ($ty:ty, $what:literal, [$($variant:expr),+ $(,)?]) => {
        impl fmt::Display for $ty {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.name())
            }
        }

        impl FromStr for $ty {
            type Err = ParseNameError;
            fn from_str(s: &str) -> Result<Self, ParseNameError> {
                const ALL: &[$ty] = &[$($variant),+];
                const NAMES: &[&str] = &[$($variant.name()),+];
                ALL.iter().copied().find(|v| v.name() == s).ok_or_else(|| ParseNameError {
                    what: $what,
                    got: s.to_owned(),
                    names: NAMES,
                })
            }
        }
    };
}

names!(
    Precision,
    "the precision",
    [Precision::Fast, Precision::F64, Precision::Exact]
);
names!(
    Scheme,
    "the scheme",
    [Scheme::Auto, Scheme::Closed, Scheme::Robust]
);
names!(
    Method,
    "the method",
    [Method::None, Method::ZPass, Method::ZFail]
);

#[cfg(test)]
mod tests {
    use super::*;

    /// Every variant's name parses back to it, and the error lists exactly
    /// the names that parse.
    fn round_trip<T: FromStr<Err = ParseNameError> + fmt::Display + PartialEq + fmt::Debug>(
        all: &[T],
    ) {
        for v in all {
            assert_eq!(v.to_string().parse::<T>().as_ref(), Ok(v));
        }
        let e = "?".parse::<T>().unwrap_err();
        let shown: Vec<String> = all.iter().map(ToString::to_string).collect();
        assert_eq!(e.names(), shown);
    }

    #[test]
    fn names_round_trip_and_errors_list_them() {
        round_trip(&[Precision::Fast, Precision::F64, Precision::Exact]);
        round_trip(&[Scheme::Auto, Scheme::Closed, Scheme::Robust]);
        round_trip(&[Method::None, Method::ZPass, Method::ZFail]);
        assert_eq!(
            "zfil".parse::<Method>().unwrap_err().to_string(),
            "the method takes none, zpass or zfail, not 'zfil'"
        );
    }
}
