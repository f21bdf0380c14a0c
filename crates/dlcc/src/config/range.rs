//! The ranges a configuration key may take. Each range says what it requires
//! (the text the template prints under the key and the error repeats) and
//! checks it; a key's definition in `types.rs` names its ranges, so the
//! template, the check and the error cannot disagree.

use crate::error::{invalid, Result};

/// What a range requires, whatever the type it checks.
pub trait Requirement {
    /// What a value must be, e.g. "> 0" or "in [0, 1)".
    fn requirement(&self) -> String;
}

/// A range of values of type `T`.
pub trait Range<T: ?Sized>: Requirement {
    /// `Ok` when `value` is inside; else an error naming `key`.
    fn check(&self, key: &str, value: &T) -> Result<()>;
}

/// A finite number > 0 (an unset optional value passes).
pub struct Positive;

impl Requirement for Positive {
    fn requirement(&self) -> String {
        "> 0".into()
    }
}

impl Range<f64> for Positive {
    fn check(&self, key: &str, x: &f64) -> Result<()> {
        if x.is_finite() && *x > 0.0 {
            Ok(())
        } else {
            Err(invalid(key, self.requirement(), x))
        }
    }
}

impl Range<Option<f64>> for Positive {
    fn check(&self, key: &str, x: &Option<f64>) -> Result<()> {
        x.as_ref()
            .map_or(Ok(()), |x| Range::<f64>::check(self, key, x))
    }
}

/// A finite number >= 0.
pub struct NonNegative;

impl Requirement for NonNegative {
    fn requirement(&self) -> String {
        ">= 0".into()
    }
}

impl Range<f64> for NonNegative {
    fn check(&self, key: &str, x: &f64) -> Result<()> {
        if x.is_finite() && *x >= 0.0 {
            Ok(())
        } else {
            Err(invalid(key, self.requirement(), x))
        }
    }
}

/// At most the bound (with its unit, for the message).
pub struct AtMost(pub f64, pub &'static str);

impl Requirement for AtMost {
    fn requirement(&self) -> String {
        format!("<= {} {}", self.0, self.1)
    }
}

impl Range<f64> for AtMost {
    fn check(&self, key: &str, x: &f64) -> Result<()> {
        if *x <= self.0 {
            Ok(())
        } else {
            Err(invalid(key, self.requirement(), x))
        }
    }
}

/// A relative deviation in `[from, 1)`.
pub struct Fraction {
    /// The smallest value allowed.
    pub from: f64,
}

impl Requirement for Fraction {
    fn requirement(&self) -> String {
        format!("in [{}, 1)", self.from)
    }
}

impl Range<f64> for Fraction {
    fn check(&self, key: &str, x: &f64) -> Result<()> {
        if x.is_finite() && *x >= self.from && *x < 1.0 {
            Ok(())
        } else {
            Err(invalid(key, self.requirement(), x))
        }
    }
}

/// A whole number in `lo..=hi`.
pub struct Between(pub usize, pub usize);

impl Requirement for Between {
    fn requirement(&self) -> String {
        format!("in {}..={}", self.0, self.1)
    }
}

impl Range<usize> for Between {
    fn check(&self, key: &str, n: &usize) -> Result<()> {
        if (self.0..=self.1).contains(n) {
            Ok(())
        } else {
            Err(invalid(key, self.requirement(), n))
        }
    }
}

/// A step (s) that fits a whole number of times into a period.
pub struct WholeFraction {
    /// The period (s).
    pub of: f64,
    /// What the period is, for the message: "gain period".
    pub what: &'static str,
}

impl Requirement for WholeFraction {
    fn requirement(&self) -> String {
        format!("a whole fraction of the {} ms {}", self.of * 1e3, self.what)
    }
}

impl Range<f64> for WholeFraction {
    fn check(&self, key: &str, step: &f64) -> Result<()> {
        let per = self.of / step;
        if (per - per.round()).abs() > 1e-6 || per.round() < 1.0 {
            Err(invalid(key, self.requirement(), step))
        } else {
            Ok(())
        }
    }
}

/// Every number finite.
pub struct Finite;

impl Requirement for Finite {
    fn requirement(&self) -> String {
        "finite".into()
    }
}

impl<const N: usize> Range<[f64; N]> for Finite {
    fn check(&self, key: &str, v: &[f64; N]) -> Result<()> {
        if v.iter().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(invalid(key, self.requirement(), format!("{v:?}")))
        }
    }
}

impl<const R: usize, const C: usize> Range<[[f64; C]; R]> for Finite {
    fn check(&self, key: &str, rows: &[[f64; C]; R]) -> Result<()> {
        if rows.iter().flatten().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(invalid(key, self.requirement(), format!("{rows:?}")))
        }
    }
}

impl<const N: usize> Range<Vec<[f64; N]>> for Finite {
    fn check(&self, key: &str, rows: &Vec<[f64; N]>) -> Result<()> {
        if rows.iter().flatten().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(invalid(key, self.requirement(), format!("{rows:?}")))
        }
    }
}

impl Range<Option<Vec<f64>>> for Finite {
    fn check(&self, key: &str, v: &Option<Vec<f64>>) -> Result<()> {
        match v {
            Some(list) if !list.iter().all(|x| x.is_finite()) => {
                Err(invalid(key, self.requirement(), format!("{list:?}")))
            }
            _ => Ok(()),
        }
    }
}

/// A bound on each number of a list.
#[derive(Clone, Copy)]
pub enum Each {
    /// Each > 0.
    Positive,
    /// Each >= 0.
    NonNegative,
}

impl Each {
    fn text(self) -> &'static str {
        match self {
            Each::Positive => "> 0",
            Each::NonNegative => ">= 0",
        }
    }

    fn holds(self, x: f64) -> bool {
        x.is_finite()
            && match self {
                Each::Positive => x > 0.0,
                Each::NonNegative => x >= 0.0,
            }
    }
}

/// A list of exactly `len` finite numbers, each within `each`.
pub struct List {
    /// The number of values.
    pub len: usize,
    /// The bound on each.
    pub each: Each,
}

impl Requirement for List {
    fn requirement(&self) -> String {
        format!("a list of {} numbers {}", self.len, self.each.text())
    }
}

impl Range<Vec<f64>> for List {
    fn check(&self, key: &str, v: &Vec<f64>) -> Result<()> {
        if v.len() != self.len {
            return Err(invalid(
                key,
                format!("a list of {} numbers", self.len),
                format!("{} numbers", v.len()),
            ));
        }
        match v.iter().find(|x| !self.each.holds(**x)) {
            Some(x) => Err(invalid(
                key,
                format!("a list of numbers {}", self.each.text()),
                format!("{v:?}, with {x}"),
            )),
            None => Ok(()),
        }
    }
}

/// A per-joint list of `[controller]`: one number for every joint (or
/// state), or one per joint, each within `each`. Its length is checked
/// against the loaded robot ([`super::ControllerConfig::weights`]).
pub struct PerJoint {
    /// The lengths it takes, e.g. "one number for every joint or one per
    /// joint of the robot".
    pub lengths: &'static str,
    /// The bound on each.
    pub each: Each,
}

impl Requirement for PerJoint {
    fn requirement(&self) -> String {
        format!("{}, each {}", self.lengths, self.each.text())
    }
}

impl Range<Vec<f64>> for PerJoint {
    fn check(&self, key: &str, v: &Vec<f64>) -> Result<()> {
        if v.is_empty() {
            return Err(invalid(key, self.requirement(), "[]"));
        }
        match v.iter().find(|x| !self.each.holds(**x)) {
            Some(x) => Err(invalid(
                key,
                format!("a list of numbers {}", self.each.text()),
                format!("{v:?}, with {x}"),
            )),
            None => Ok(()),
        }
    }
}

/// Each list of a list of lists (one per end effector); unset passes.
impl Range<Option<Vec<Vec<f64>>>> for PerJoint {
    fn check(&self, key: &str, v: &Option<Vec<Vec<f64>>>) -> Result<()> {
        match v {
            Some(lists)
                if lists
                    .iter()
                    .any(|l| Range::<Vec<f64>>::check(self, key, l).is_err()) =>
            {
                Err(invalid(key, self.requirement(), format!("{lists:?}")))
            }
            _ => Ok(()),
        }
    }
}

/// Exactly `len` names.
pub struct Names {
    /// The fewest names.
    pub min: usize,
    /// What they name, e.g. "link names, one per arm".
    pub what: &'static str,
}

impl Requirement for Names {
    fn requirement(&self) -> String {
        format!("at least {} {}", self.min, self.what)
    }
}

impl Range<Vec<String>> for Names {
    fn check(&self, key: &str, v: &Vec<String>) -> Result<()> {
        if v.len() >= self.min {
            Ok(())
        } else {
            Err(invalid(key, self.requirement(), format!("{v:?}")))
        }
    }
}

/// `[[robot.arms]]` tables: each prefix used once, mount poses finite, locks
/// in the form of [`super::parse_lock`]. The error names the arm's key, e.g.
/// `robot.arms[1].prefix`.
pub struct Arms;

impl Requirement for Arms {
    fn requirement(&self) -> String {
        "arm tables with distinct prefixes, finite xyz and rpy, and locks JOINT or \
         JOINT=POSITION"
            .into()
    }
}

impl Range<Vec<super::ArmConfig>> for Arms {
    fn check(&self, key: &str, arms: &Vec<super::ArmConfig>) -> Result<()> {
        for (i, arm) in arms.iter().enumerate() {
            let field = |name: &str| format!("{key}[{i}].{name}");
            if let Some(first) = arms[..i].iter().position(|a| a.prefix == arm.prefix) {
                return Err(invalid(
                    field("prefix"),
                    format!("distinct from {key}[{first}].prefix"),
                    format!("{:?}", arm.prefix),
                ));
            }
            for (name, v) in [("xyz", arm.xyz), ("rpy", arm.rpy)] {
                if !v.iter().all(|x| x.is_finite()) {
                    return Err(invalid(field(name), "finite", format!("{v:?}")));
                }
            }
            for (name, v) in [("urdf", &arm.urdf), ("end_effector", &arm.end_effector)] {
                if v.trim().is_empty() {
                    return Err(invalid(field(name), "not empty", format!("{v:?}")));
                }
            }
            for lock in &arm.lock {
                super::parse_lock(lock).map_err(|requirement| {
                    invalid(field("lock"), requirement, format!("{lock:?}"))
                })?;
            }
        }
        Ok(())
    }
}

/// The inertia of a rigid body about its centre (`scout_dyn::Payload::new`).
pub struct RigidBodyInertia;

impl Requirement for RigidBodyInertia {
    fn requirement(&self) -> String {
        "a rigid body's inertia: finite, symmetric, positive semi-definite, each principal \
         moment at most the sum of the other two"
            .into()
    }
}

impl Range<[[f64; 3]; 3]> for RigidBodyInertia {
    fn check(&self, key: &str, rows: &[[f64; 3]; 3]) -> Result<()> {
        let i = nalgebra::Matrix3::from_fn(|r, c| rows[r][c]);
        match scout_dyn::Payload::new(0.0, i) {
            Ok(_) => Ok(()),
            Err(e) => Err(invalid(
                key,
                format!("{} ({e})", self.requirement()),
                format!("{rows:?}"),
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The message of `range` refusing `value` for key "k".
    fn refusal<T: ?Sized>(range: &impl Range<T>, value: &T) -> String {
        range.check("k", value).expect_err("refused").to_string()
    }

    #[test]
    fn each_range_refuses_what_it_says_and_names_the_key() {
        for x in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(Positive.check("k", &x).is_err(), "{x}");
        }
        assert!(Positive.check("k", &f64::MIN_POSITIVE).is_ok());
        assert!(Positive.check("k", &None::<f64>).is_ok());
        assert_eq!(refusal(&Positive, &Some(-2.0)), "k must be > 0 (got -2)");
        assert_eq!(refusal(&NonNegative, &-0.5), "k must be >= 0 (got -0.5)");
        assert!(NonNegative.check("k", &0.0).is_ok());
        assert_eq!(
            refusal(&AtMost(0.01, "s"), &0.02),
            "k must be <= 0.01 s (got 0.02)"
        );
        let f = Fraction { from: -0.9 };
        assert!(f.check("k", &-0.9).is_ok() && f.check("k", &0.999).is_ok());
        assert_eq!(refusal(&f, &1.0), "k must be in [-0.9, 1) (got 1)");
        assert_eq!(refusal(&f, &-0.91), "k must be in [-0.9, 1) (got -0.91)");
        assert_eq!(refusal(&Between(1, 32), &0), "k must be in 1..=32 (got 0)");
        assert!(Between(1, 32).check("k", &32).is_ok());
        let ms = WholeFraction {
            of: 1e-3,
            what: "period",
        };
        assert!(ms.check("k", &2.5e-4).is_ok() && ms.check("k", &1e-3).is_ok());
        assert_eq!(
            refusal(&ms, &3e-4),
            "k must be a whole fraction of the 1 ms period (got 0.0003)"
        );
        assert!(ms.check("k", &2e-3).is_err());
        assert_eq!(
            refusal(&Finite, &[0.0, f64::NAN, 1.0]),
            "k must be finite (got [0.0, NaN, 1.0])"
        );
        assert!(Finite.check("k", &[[0.0; 3]; 2]).is_ok());
        assert!(Finite.check("k", &[[0.0, 0.0, f64::INFINITY]; 2]).is_err());
        let six = List {
            len: 6,
            each: Each::Positive,
        };
        assert_eq!(
            refusal(&six, &vec![1.0; 5]),
            "k must be a list of 6 numbers (got 5 numbers)"
        );
        assert!(refusal(&six, &vec![1.0, 1.0, 1.0, 1.0, 1.0, 0.0])
            .starts_with("k must be a list of numbers > 0 (got "));
        let names = Names {
            min: 1,
            what: "names",
        };
        assert!(names.check("k", &vec!["a".to_string()]).is_ok());
        assert_eq!(
            refusal(&names, &Vec::new()),
            "k must be at least 1 names (got [])"
        );
        let rod = [[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        assert!(RigidBodyInertia.check("k", &rod).is_ok());
        let no_body = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 3.0]];
        assert!(refusal(&RigidBodyInertia, &no_body).starts_with("k must be a rigid body's"));
    }
}
