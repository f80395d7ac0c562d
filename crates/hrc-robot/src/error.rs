//! The crate's single error type.

use thiserror::Error;

/// Every way a public function of `hrc-robot` can reject its input.
///
/// Numerical outcomes (an IK that did not converge within its iteration budget) are reported as a
/// status in the result ([`crate::IkStatus`]); [`RobotError::IkNotConverged`] is only produced when
/// the caller asks for it (e.g. [`crate::IkPath::ensure_converged`]).
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RobotError {
    /// A vector or matrix argument has the wrong size.
    #[error("dimension mismatch for `{what}`: expected {expected}, found {found}")]
    DimensionMismatch {
        /// Name of the offending argument (e.g. `"q"`, `"dq"`).
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Length that was passed.
        found: usize,
    },
    /// An input contains NaN or ±∞.
    #[error("non-finite value in `{what}`[{index}] = {value}")]
    NonFinite {
        /// Name of the offending argument.
        what: &'static str,
        /// Index of the first non-finite entry.
        index: usize,
        /// The value found.
        value: f64,
    },
    /// `load_robot` was given a name that is neither a built-in model nor a `.urdf` path.
    #[error("unknown robot `{name}`: valid names are {valid}, or a path to a .urdf file")]
    UnknownRobot {
        /// The name that was requested.
        name: String,
        /// Comma-separated list of valid built-in names.
        valid: String,
    },
    /// A frame name or id that the model does not have.
    #[error("unknown frame `{name}` (the model has {count} frames)")]
    UnknownFrame {
        /// The requested name (or the id, printed).
        name: String,
        /// How many frames the model has.
        count: usize,
    },
    /// The URDF could not be read or parsed.
    #[error("cannot load URDF from {path}: {message}")]
    Urdf {
        /// Path of the file, or `"<string>"` for in-memory text.
        path: String,
        /// The parser's message.
        message: String,
    },
    /// The URDF has a joint type that a serial chain of 1-DOF joints cannot represent.
    #[error("unsupported joint `{joint}` of type {kind} (supported: revolute, continuous, prismatic, fixed)")]
    UnsupportedJoint {
        /// Joint name.
        joint: String,
        /// Its URDF type.
        kind: String,
    },
    /// The URDF's moving joints do not form one serial chain.
    #[error("not a serial chain at link `{link}`: {reason}")]
    NotASerialChain {
        /// The link where the problem was found.
        link: String,
        /// What is wrong.
        reason: String,
    },
    /// A URDF link with unphysical inertial data (the physical checks of `validate.rs`, relative tolerance [`crate::TRIANGLE_TOL`]).
    #[error("invalid link `{link}`: {reason}")]
    InvalidLink {
        /// Link name.
        link: String,
        /// The rule it breaks.
        reason: String,
    },
    /// A joint with an invalid origin, axis or limits, or one that cannot be locked.
    #[error("invalid joint `{joint}`: {reason}")]
    InvalidJoint {
        /// Joint name.
        joint: String,
        /// The rule it breaks.
        reason: String,
    },
    /// Finite inputs whose result overflows `f64` (e.g. `q̇ = 1e200` squared in `C q̇`).
    #[error("numerical overflow: `{what}` is not finite for these inputs ({hint})")]
    Overflow {
        /// The result that overflowed.
        what: &'static str,
        /// What to change.
        hint: &'static str,
    },
    /// A model or settings parameter is out of its valid range.
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// Field name.
        name: &'static str,
        /// The value passed.
        value: f64,
        /// The rule it breaks.
        reason: &'static str,
    },
    /// An inverse-kinematics target outside the workspace annulus `min_reach ≤ ‖x‖ ≤ max_reach`.
    #[error("unreachable target {target:?}: distance {distance} m is outside the reach [{min_reach}, {max_reach}] m")]
    Unreachable {
        /// The target position (m).
        target: Vec<f64>,
        /// Its distance from the base (m).
        distance: f64,
        /// Smallest reachable distance `|L1 − L2|` (m).
        min_reach: f64,
        /// Largest reachable distance `L1 + L2` (m).
        max_reach: f64,
    },
    /// Numeric IK did not reach the tolerance.
    #[error("IK did not converge at target #{index}: residual {residual} m > tolerance {tolerance} m after {iterations} iterations ({status})")]
    IkNotConverged {
        /// Index of the target in the path (0 for a single solve).
        index: usize,
        /// Iterations used.
        iterations: usize,
        /// Final position error norm (m).
        residual: f64,
        /// Requested tolerance (m).
        tolerance: f64,
        /// Why it stopped (`"max iterations"` or `"stalled"`).
        status: &'static str,
    },
    /// `handover_poses`: no goal direction from the start pose is reachable by IK.
    #[error("no reachable goal {reach} m from the start pose was found")]
    NoHandoverGoal {
        /// The start-to-goal distance searched (m).
        reach: f64,
    },
}

/// `Result` with [`RobotError`].
pub type Result<T> = std::result::Result<T, RobotError>;

/// Checks the length of a slice.
pub(crate) fn check_len(what: &'static str, v: &[f64], expected: usize) -> Result<()> {
    if v.len() != expected {
        return Err(RobotError::DimensionMismatch {
            what,
            expected,
            found: v.len(),
        });
    }
    check_finite(what, v)
}

/// [`check_len`] of each `(name, slice)` in order (the first failure is the error), with one
/// pass over all the slices when everything is in order: the dynamics entry points check two or
/// three arguments of length `n` on every call.
#[inline(always)]
pub(crate) fn check_lens<const K: usize>(
    args: [(&'static str, &[f64]); K],
    n: usize,
) -> Result<()> {
    if args.iter().all(|(_, v)| v.len() == n) {
        let mut acc = 0;
        for i in 0..n {
            for (_, v) in &args {
                acc |= finite_bits(v[i]);
            }
        }
        if acc >> 63 == 0 {
            return Ok(());
        }
    }
    for (what, v) in args {
        check_len(what, v, n)?;
    }
    Ok(())
}

/// `|x|`'s bits plus the exponent's lowest bit: the sign bit is set exactly when the exponent
/// is all ones (±∞, NaN), so an OR of these over many numbers tells whether all are finite.
#[inline(always)]
fn finite_bits(x: f64) -> u64 {
    const ABS: u64 = !(1 << 63);
    const EXPONENT_LSB: u64 = 1 << 52;
    (x.to_bits() & ABS) + EXPONENT_LSB
}

/// Whether every entry is finite, without a branch per entry ([`finite_bits`]; an integer OR
/// is associative, so the compiler vectorizes the fold).
#[inline]
pub(crate) fn all_finite(v: &[f64]) -> bool {
    v.iter().fold(0, |acc, &x| acc | finite_bits(x)) >> 63 == 0
}

/// Checks that a slice has only finite entries.
pub(crate) fn check_finite(what: &'static str, v: &[f64]) -> Result<()> {
    // A branch-free pass first (every dynamics call checks its inputs), the index only when
    // something is not finite.
    if all_finite(v) {
        return Ok(());
    }
    for (index, &value) in v.iter().enumerate() {
        if !value.is_finite() {
            return Err(RobotError::NonFinite { what, index, value });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every class of number: the fast pass says "finite" exactly when `is_finite` does.
    #[test]
    fn the_bit_test_is_is_finite() {
        let specials = [
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE / 4.0, // subnormal
            f64::MAX,
            f64::MIN,
            1.0,
            -3.5e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
            f64::from_bits(0x7ff0_0000_0000_0001), // signalling NaN
            f64::from_bits(0xfff8_0000_0000_0001),
        ];
        for &x in &specials {
            assert_eq!(all_finite(&[x]), x.is_finite(), "{x:e}");
            for &y in &specials {
                let v = [1.0, x, 2.0, y, 3.0, 4.0, 5.0];
                let want = x.is_finite() && y.is_finite();
                assert_eq!(all_finite(&v), want, "{x:e} {y:e}");
                assert_eq!(check_lens([("a", &v[..])], 7).is_ok(), want);
            }
        }
    }

    /// The combined check reports what the checks one by one did, in the same order.
    #[test]
    fn check_lens_reports_the_first_failure_in_argument_order() {
        let good = [0.5; 3];
        let nan = [0.0, f64::NAN, 0.0];
        let short = [0.0; 2];
        assert_eq!(check_lens([("q", &good[..]), ("dq", &good)], 3), Ok(()));
        assert_eq!(check_lens::<0>([], 3), Ok(()));
        let one_by_one = |args: [(&'static str, &[f64]); 3]| {
            args.iter().try_for_each(|(what, v)| check_len(what, v, 3))
        };
        for args in [
            [("q", &good[..]), ("dq", &nan[..]), ("ddq", &good[..])],
            [("q", &nan[..]), ("dq", &short[..]), ("ddq", &good[..])],
            [("q", &short[..]), ("dq", &nan[..]), ("ddq", &good[..])],
            [("q", &good[..]), ("dq", &good[..]), ("ddq", &short[..])],
            [("q", &good[..]), ("dq", &good[..]), ("ddq", &nan[..])],
        ] {
            // (Compared as text: a NaN in the error is not equal to itself.)
            let e = check_lens(args, 3).unwrap_err();
            assert_eq!(e.to_string(), one_by_one(args).unwrap_err().to_string());
        }
        // Every argument too short (the one pass must not index past them).
        assert_eq!(
            check_lens([("q", &short[..]), ("dq", &short[..])], 3),
            Err(RobotError::DimensionMismatch {
                what: "q",
                expected: 3,
                found: 2
            })
        );
        assert!(matches!(
            check_lens([("q", &good[..]), ("dq", &nan[..])], 3),
            Err(RobotError::NonFinite {
                what: "dq",
                index: 1,
                ..
            })
        ));
    }
}
