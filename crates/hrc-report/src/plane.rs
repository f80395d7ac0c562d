//! Planes and plane geometry of the arm pictures: projection of 3-D points, a planar chain's
//! forward kinematics, and the round scale of the force arrow.

use crate::error::{ReportError, Result};
use crate::point::Point;

/// The task-axis indices (0 = x, 1 = y, 2 = z) of a [`Plane`]'s two picture axes ([`Plane::axes`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct PlaneAxes {
    /// The task axis drawn horizontally.
    pub horizontal: usize,
    /// The task axis drawn vertically.
    pub vertical: usize,
}

/// The names (`"x"`, `"y"` or `"z"`) of a [`Plane`]'s two picture axes ([`Plane::axis_names`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct PlaneAxisNames {
    /// The name of the horizontal axis.
    pub horizontal: &'static str,
    /// The name of the vertical axis.
    pub vertical: &'static str,
}

/// A projection plane for a 3-D arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Plane {
    /// Drop z (default).
    #[default]
    XY,
    /// Drop y.
    XZ,
    /// Drop x.
    YZ,
}

impl Plane {
    /// The plane spanned by task axes `a` and `b` (0 = x, 1 = y, 2 = z, in either order), or
    /// `None` when they are equal or out of range.
    pub fn from_axes(a: usize, b: usize) -> Option<Plane> {
        match (a.min(b), a.max(b)) {
            (0, 1) => Some(Plane::XY),
            (0, 2) => Some(Plane::XZ),
            (1, 2) => Some(Plane::YZ),
            _ => None,
        }
    }

    /// The task-axis indices (0 = x, 1 = y, 2 = z) of the horizontal and vertical axes.
    pub fn axes(self) -> PlaneAxes {
        let (horizontal, vertical) = match self {
            Plane::XY => (0, 1),
            Plane::XZ => (0, 2),
            Plane::YZ => (1, 2),
        };
        PlaneAxes {
            horizontal,
            vertical,
        }
    }

    /// The plane of the two axes along which `points` \[m\] spread most (range `max − min`;
    /// ties go to the earlier axis), x–y for fewer than two points.
    pub fn widest(points: &[[f64; 3]]) -> Plane {
        let range = |k: usize| {
            let (lo, hi) = points
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                    (a.min(p[k]), b.max(p[k]))
                });
            if hi >= lo {
                hi - lo
            } else {
                0.0
            }
        };
        let mut axes = [0, 1, 2];
        axes.sort_by(|&a, &b| range(b).total_cmp(&range(a)));
        Plane::from_axes(axes[0], axes[1]).unwrap_or_default()
    }

    /// The names of the horizontal and vertical axes of a picture of this plane.
    pub fn axis_names(self) -> PlaneAxisNames {
        const NAMES: [&str; 3] = ["x", "y", "z"];
        let a = self.axes();
        PlaneAxisNames {
            horizontal: NAMES[a.horizontal],
            vertical: NAMES[a.vertical],
        }
    }
}

/// A round arrow scale for forces up to `max_force` \[N\] in a view `extent` \[m\] wide: the
/// smallest `s ∈ {1, 2, 5}·10^k` \[N per m of arrow\] with `max_force / s ≤ extent / 4`, so the
/// longest arrow is at most a quarter of the view. `None` when there is no force or no extent.
pub fn nice_force_scale(max_force: f64, extent: f64) -> Option<f64> {
    if !(max_force > 0.0 && extent > 0.0 && max_force.is_finite() && extent.is_finite()) {
        return None;
    }
    let raw = max_force / (0.25 * extent);
    let decade = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * decade)
        .find(|&s| s >= raw * (1.0 - 1e-12))
        .filter(|s| s.is_finite() && *s > 0.0)
}

/// The legend text of the force arrow for a scale of `m_per_n` \[m/N\]: `"human force f_h (1 m
/// = 5 N)"`, or without the scale when it is zero.
pub fn force_legend(m_per_n: f64) -> String {
    if m_per_n > 0.0 && m_per_n.is_finite() {
        format!(
            "human force f_h (1 m = {} N)",
            crate::figure::fmt_tick(1.0 / m_per_n)
        )
    } else {
        "human force f_h".to_string()
    }
}

/// Orthogonal projection of 3-D points `[x, y, z]` onto `plane`: each point's coordinates along
/// the plane's horizontal and vertical axes ([`Plane::axes`]), in the input's units (m for
/// positions, N for forces).
pub fn project(points: &[[f64; 3]], plane: Plane) -> Vec<Point> {
    points
        .iter()
        .map(|p| match plane {
            Plane::XY => Point::new(p[0], p[1]),
            Plane::XZ => Point::new(p[0], p[2]),
            Plane::YZ => Point::new(p[1], p[2]),
        })
        .collect()
}

/// Forward kinematics of a planar serial arm with revolute joints: joint points base → tip,
/// `p_0 = base`, `p_k = p_{k−1} + l_k (cos φ_k, sin φ_k)` with `φ_k = q_1 + … + q_k` \[rad\]
/// (relative angles, measured from the x axis). `base` and the returned points are in metres;
/// `link_lengths` \[m\] and `q` must have the same length `n ≥ 1`.
pub fn planar_chain(base: Point, link_lengths: &[f64], q: &[f64]) -> Result<Vec<Point>> {
    if link_lengths.is_empty() {
        return Err(ReportError::Empty {
            what: "planar_chain link_lengths".to_string(),
        });
    }
    if q.len() != link_lengths.len() {
        return Err(ReportError::DimensionMismatch {
            what: "planar_chain q".to_string(),
            expected: link_lengths.len(),
            found: q.len(),
        });
    }
    let mut pts = Vec::with_capacity(q.len() + 1);
    let (mut x, mut y, mut phi) = (base.x, base.y, 0.0);
    pts.push(Point::new(x, y));
    for (l, qi) in link_lengths.iter().zip(q) {
        phi += qi;
        x += l * phi.cos();
        y += l * phi.sin();
        pts.push(Point::new(x, y));
    }
    Ok(pts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_of_two_axes_names_its_axes() {
        assert_eq!(Plane::from_axes(2, 1), Some(Plane::YZ));
        let names = |p: Plane| {
            let n = p.axis_names();
            (n.horizontal, n.vertical)
        };
        assert_eq!(names(Plane::YZ), ("y", "z"));
        assert_eq!(Plane::from_axes(0, 2).map(names), Some(("x", "z")));
        assert_eq!(names(Plane::XY), ("x", "y"));
        assert_eq!(Plane::from_axes(0, 1), Some(Plane::XY));
        assert_eq!(Plane::from_axes(1, 1), None);
        assert_eq!(Plane::from_axes(0, 3), None);
        for p in [Plane::XY, Plane::XZ, Plane::YZ] {
            let a = p.axes();
            assert_eq!(Plane::from_axes(a.horizontal, a.vertical), Some(p));
        }
        // Spread 0.1 m in x, 0.5 m in y, 0.2 m in z: the y–z plane.
        let pts = [[0.4, -0.25, 0.35], [0.5, 0.25, 0.15]];
        assert_eq!(Plane::widest(&pts), Plane::YZ);
        assert_eq!(
            Plane::widest(&[[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]]),
            Plane::XZ
        );
        assert_eq!(Plane::widest(&[]), Plane::XY);
    }

    #[test]
    fn force_scale_is_the_smallest_round_value_keeping_a_quarter_view() {
        // 0.18 N in a 2.6 m view (the paper run): raw 0.277 N/m → 0.5 N/m.
        assert_eq!(nice_force_scale(0.18, 2.6), Some(0.5));
        // Exactly round stays: 5 N in 1 m → 20 N/m.
        assert_eq!(nice_force_scale(5.0, 1.0), Some(20.0));
        for (f, e) in [(8.5, 0.6), (1e-4, 3.0), (250.0, 0.01), (0.7, 1.0)] {
            let s = nice_force_scale(f, e).unwrap();
            assert!(f / s <= 0.25 * e * (1.0 + 1e-12), "{f} N in {e} m: {s}");
            assert!(
                f / s > 0.25 * e * 0.2 - 1e-15,
                "not more than 5× shorter: {f}, {e}, {s}"
            );
            let m = s / 10f64.powf(s.log10().floor());
            assert!([1.0, 2.0, 5.0].iter().any(|r| (m - r).abs() < 1e-9), "{s}");
        }
        assert_eq!(nice_force_scale(0.0, 1.0), None);
        assert_eq!(nice_force_scale(1.0, 0.0), None);
        assert_eq!(force_legend(1.0 / 0.5), "human force f_h (1 m = 0.5 N)");
        assert_eq!(force_legend(0.0), "human force f_h");
    }
}
