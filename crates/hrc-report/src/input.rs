//! Plain input types: the report knows nothing of the other `hrc` crates, only these columns.

use crate::error::{ReportError, Result};

/// What to do with NaN or infinite samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NonFinitePolicy {
    /// Reject the input with [`ReportError::NonFinite`] naming the series and the index (default).
    #[default]
    Error,
    /// Drop the sample; the line is broken there. A series with no finite sample left is an error
    /// ([`ReportError::NoFiniteData`]). Use this to still draw a run that diverged.
    Skip,
}

/// A planned task-space trajectory, as columns (one `Vec` per axis, each `t.len()` long).
///
/// Axes are `x, y, z` in that order (the first `n_e`). The paper's interaction state is
/// `X = [x_imp; ẋ_imp; f_h]` with input `u` (see `docs/NOTATION.md`).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlanSeries {
    /// Time samples \[s\], length `N ≥ 1`.
    pub t: Vec<f64>,
    /// Task-space dimension `n_e` (1, 2 or 3).
    pub n_e: usize,
    /// Positions `x_imp` \[m\]: `n_e` vectors of length `N`.
    pub x: Vec<Vec<f64>>,
    /// Velocities `ẋ_imp` \[m/s\]: `n_e` vectors of length `N` (may be empty: not plotted).
    pub v: Vec<Vec<f64>>,
    /// Human force `f_h` \[N\]: `n_e` vectors of length `N`.
    pub f: Vec<Vec<f64>>,
    /// Optimized input `u` \[m/s²\]: `n_e` vectors of length `N` (may be empty: not plotted).
    pub u: Vec<Vec<f64>>,
    /// Start position \[m\], length `n_e`.
    pub start: Vec<f64>,
    /// Goal position \[m\], length `n_e`.
    pub goal: Vec<f64>,
}

/// A joint-space tracking run of one controller, as columns (one `Vec` per joint, each `t.len()`
/// long).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrackingSeries {
    /// Time samples \[s\], length `N ≥ 1`.
    pub t: Vec<f64>,
    /// Actual joint angles `q` \[rad\]: `n` vectors of length `N`, `n ≥ 1`.
    pub q: Vec<Vec<f64>>,
    /// Desired joint angles `q_d` \[rad\]: `n` vectors of length `N`.
    pub q_d: Vec<Vec<f64>>,
    /// Tracking error `e = q_d − q` \[rad\]: `n` vectors of length `N`.
    pub e: Vec<Vec<f64>>,
    /// Commutative error `e_c = 2ζe + ζ²∫e + ė` \[rad/s\] (eq. `eq:E1`): `n` vectors of length `N`.
    pub e_c: Vec<Vec<f64>>,
    /// Joint torques `τ` \[N·m\]: `n` vectors of length `N`.
    pub tau: Vec<Vec<f64>>,
    /// Adaptive gain `k_R` \[N·m·s/rad\], length `N`, or empty when the controller has none.
    pub k_r: Vec<f64>,
}

/// A tracking run with the name it is shown under, e.g. the controller (`"neuro-PID"`): one run of
/// the [`compare_tracking`](crate::compare_tracking) figure, its legend entry and colour.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NamedTracking {
    /// The legend label of the run.
    pub name: String,
    /// The run.
    pub series: TrackingSeries,
}

impl NamedTracking {
    /// The run `series` shown as `name`.
    pub fn new(name: impl Into<String>, series: TrackingSeries) -> Self {
        Self {
            name: name.into(),
            series,
        }
    }
}

pub(crate) fn check_finite(what: &str, data: &[f64], policy: NonFinitePolicy) -> Result<()> {
    if policy == NonFinitePolicy::Error {
        if let Some((index, &value)) = data.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(ReportError::NonFinite {
                what: what.to_string(),
                index,
                value,
            });
        }
    }
    Ok(())
}

fn check_time(what: &str, t: &[f64], policy: NonFinitePolicy) -> Result<()> {
    if t.is_empty() {
        return Err(ReportError::Empty {
            what: what.to_string(),
        });
    }
    check_finite(what, t, policy)
}

/// Checks `cols` has `count` columns of `len` samples each, all finite under `policy`.
fn check_columns(
    what: &str,
    cols: &[Vec<f64>],
    count: usize,
    len: usize,
    policy: NonFinitePolicy,
) -> Result<()> {
    if cols.len() != count {
        return Err(ReportError::DimensionMismatch {
            what: format!("{what} (columns)"),
            expected: count,
            found: cols.len(),
        });
    }
    for (i, c) in cols.iter().enumerate() {
        if c.len() != len {
            return Err(ReportError::DimensionMismatch {
                what: format!("{what}[{i}] (samples)"),
                expected: len,
                found: c.len(),
            });
        }
        check_finite(&format!("{what}[{i}]"), c, policy)?;
    }
    Ok(())
}

impl PlanSeries {
    /// Checks sizes (`1 ≤ n_e ≤ 3`, every column `t.len()` long, `start`/`goal` of length `n_e`)
    /// and, under [`NonFinitePolicy::Error`], that every value is finite. `v` and `u` may be empty.
    pub fn validate(&self, policy: NonFinitePolicy) -> Result<()> {
        check_time("plan.t", &self.t, policy)?;
        if !(1..=3).contains(&self.n_e) {
            return Err(ReportError::InvalidSetting {
                field: "PlanSeries::n_e",
                reason: format!("must be 1, 2 or 3, got {}", self.n_e),
            });
        }
        let (n, len) = (self.n_e, self.t.len());
        check_columns("plan.x", &self.x, n, len, policy)?;
        check_columns("plan.f", &self.f, n, len, policy)?;
        if !self.v.is_empty() {
            check_columns("plan.v", &self.v, n, len, policy)?;
        }
        if !self.u.is_empty() {
            check_columns("plan.u", &self.u, n, len, policy)?;
        }
        for (what, p) in [("plan.start", &self.start), ("plan.goal", &self.goal)] {
            if p.len() != n {
                return Err(ReportError::DimensionMismatch {
                    what: what.to_string(),
                    expected: n,
                    found: p.len(),
                });
            }
            check_finite(what, p, policy)?;
        }
        Ok(())
    }
}

impl TrackingSeries {
    /// Number of joints `n` (the number of `q` columns).
    pub fn joints(&self) -> usize {
        self.q.len()
    }

    /// Checks sizes (`n ≥ 1` joints, every column `t.len()` long, `k_r` empty or `t.len()` long)
    /// and, under [`NonFinitePolicy::Error`], that every value is finite.
    pub fn validate(&self, policy: NonFinitePolicy) -> Result<()> {
        check_time("tracking.t", &self.t, policy)?;
        let n = self.q.len();
        if n == 0 {
            return Err(ReportError::Empty {
                what: "tracking.q (joints)".to_string(),
            });
        }
        let len = self.t.len();
        check_columns("tracking.q", &self.q, n, len, policy)?;
        check_columns("tracking.q_d", &self.q_d, n, len, policy)?;
        check_columns("tracking.e", &self.e, n, len, policy)?;
        check_columns("tracking.e_c", &self.e_c, n, len, policy)?;
        check_columns("tracking.tau", &self.tau, n, len, policy)?;
        if !self.k_r.is_empty() {
            if self.k_r.len() != len {
                return Err(ReportError::DimensionMismatch {
                    what: "tracking.k_r (samples)".to_string(),
                    expected: len,
                    found: self.k_r.len(),
                });
            }
            check_finite("tracking.k_r", &self.k_r, policy)?;
        }
        Ok(())
    }
}
