//! [`Point`]: a point (or a 2-D vector) in the plane of a figure or of the arm animation.

/// A point, or a 2-D vector, in a drawing plane: `x` horizontal, `y` vertical.
///
/// The units are those of the field holding it: data units of the panel's axes for a figure's
/// [`Series::points`](crate::Series::points) and [`Marker::at`](crate::Marker::at) (e.g. `(t [s],
/// x [m])`); metres in the plane for the arm's joints and desired path
/// ([`ArmFrames`](crate::ArmFrames)); newtons for the tip force `(f_x, f_y)`
/// ([`ArmFrames::tip_force`](crate::ArmFrames::tip_force)).
///
/// Serialized as the two-element array `[x, y]`.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(from = "(f64, f64)", into = "(f64, f64)")]
pub struct Point {
    /// Horizontal coordinate.
    pub x: f64,
    /// Vertical coordinate.
    pub y: f64,
}

impl Point {
    /// The point `(x, y)`.
    pub const fn new(x: f64, y: f64) -> Self {
        Self { x, y }
    }

    /// Both coordinates finite.
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite()
    }
}

impl From<(f64, f64)> for Point {
    fn from((x, y): (f64, f64)) -> Self {
        Self { x, y }
    }
}

impl From<Point> for (f64, f64) {
    /// The `(x, y)` pair, as `plotters` takes coordinates.
    fn from(p: Point) -> Self {
        (p.x, p.y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn serializes_as_the_pair_it_replaces() {
        let p = Point::new(0.5, -2.0);
        let json = serde_json::to_string(&p).unwrap();
        assert_eq!(json, serde_json::to_string(&(0.5, -2.0)).unwrap());
        assert_eq!(json, "[0.5,-2.0]");
        assert_eq!(serde_json::from_str::<Point>(&json).unwrap(), p);
        assert_eq!(<(f64, f64)>::from(p), (0.5, -2.0));
        assert!(p.is_finite() && !Point::new(f64::NAN, 0.0).is_finite());
    }
}
