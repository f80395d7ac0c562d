//! Where a figure's legend goes so that it covers no data.
//!
//! The legend box is estimated from its labels (about 7.5 px per character plus the sample line,
//! 19 px per row). The corner that hides the fewest data points is chosen; when every corner hides
//! some, the axis range is extended on that corner's side (more headroom above, or more room
//! below) until the data lies clear of the box.

use crate::point::Point;
use plotters::prelude::SeriesLabelPosition;

/// A legend placement: the corner and the (possibly extended) axis ranges.
#[derive(Debug, Clone)]
pub(crate) struct LegendPlacement {
    /// The corner the legend is drawn in.
    pub position: SeriesLabelPosition,
    /// The x range \[data units\] to draw.
    pub x: (f64, f64),
    /// The y range \[data units\] to draw.
    pub y: (f64, f64),
}

/// The data of one panel as the legend sees it.
pub(crate) struct LegendData<'a> {
    /// Line runs (data units).
    pub runs: &'a [&'a [Point]],
    /// Marker positions (data units); a marker counts as 50 points.
    pub markers: &'a [Point],
    /// Legend labels.
    pub labels: &'a [&'a str],
    /// The upper-left corner holds something else (the animation's time stamp).
    pub avoid_upper_left: bool,
}

/// A corner: (position, on the right side?, on the top side?).
type Corner = (SeriesLabelPosition, bool, bool);

const CORNERS: [Corner; 4] = [
    (SeriesLabelPosition::UpperRight, true, true),
    (SeriesLabelPosition::UpperLeft, false, true),
    (SeriesLabelPosition::LowerRight, true, false),
    (SeriesLabelPosition::LowerLeft, false, false),
];

/// Gap kept between the box and the data, as a fraction of the plot side.
const GAP: f64 = 0.03;

/// Legend box size as fractions `(fx, fy)` of the plot area `plot_px` \[px\].
fn box_fraction(labels: &[&str], plot_px: (f64, f64)) -> (f64, f64) {
    let chars = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0) as f64;
    let fx = ((chars * 7.5 + 50.0) / plot_px.0).min(1.0);
    let fy = ((labels.len() as f64 * 19.0 + 16.0) / plot_px.1).min(1.0);
    (fx, fy)
}

/// Number of data points (markers weigh 50) inside the legend box of `corner`.
fn hits(
    d: &LegendData<'_>,
    corner: &Corner,
    xr: (f64, f64),
    yr: (f64, f64),
    f: (f64, f64),
) -> usize {
    let (_, right, top) = *corner;
    let hit = |&Point { x, y }: &Point| {
        let u = (x - xr.0) / (xr.1 - xr.0);
        let v = (y - yr.0) / (yr.1 - yr.0);
        let inx = if right {
            u > 1.0 - f.0 - GAP
        } else {
            u < f.0 + GAP
        };
        let iny = if top {
            v > 1.0 - f.1 - GAP
        } else {
            v < f.1 + GAP
        };
        inx && iny
    };
    d.runs
        .iter()
        .map(|r| r.iter().filter(|p| hit(p)).count())
        .sum::<usize>()
        + 50 * d.markers.iter().filter(|p| hit(p)).count()
}

/// Places the legend of a panel drawn over `xr × yr` on a plot area of `plot_px` pixels: the
/// corner hiding the fewest points (upper right wins ties). If that corner still hides data, the
/// y range grows on the corner's side so that all data lies below (or above) the box; with
/// `equal_aspect` the x range grows by the same factor about its centre.
pub(crate) fn place_legend(
    d: &LegendData<'_>,
    xr: (f64, f64),
    yr: (f64, f64),
    plot_px: (f64, f64),
    equal_aspect: bool,
) -> LegendPlacement {
    let f = box_fraction(d.labels, plot_px);
    let mut best = (usize::MAX, &CORNERS[0]);
    for c in &CORNERS {
        if d.avoid_upper_left && c.0 == SeriesLabelPosition::UpperLeft {
            continue;
        }
        let n = hits(d, c, xr, yr, f);
        if n < best.0 {
            best = (n, c);
        }
    }
    let (n, corner) = best;
    let mut out = LegendPlacement {
        position: corner.0.clone(),
        x: xr,
        y: yr,
    };
    // Room left for the data along y; a box taller than 60 % of the plot is left as it is.
    let room = 1.0 - f.1 - 2.0 * GAP;
    if n == 0 || room < 0.4 {
        return out;
    }
    let (lo, hi) = data_y_range(d, yr);
    let span = yr.1 - yr.0;
    // Keep the data's own margin to the far edge; the near edge moves out.
    let new_span = if corner.2 {
        (hi - yr.0) / room
    } else {
        (yr.1 - lo) / room
    };
    if !(new_span.is_finite() && new_span > span) {
        return out;
    }
    out.y = if corner.2 {
        (yr.0, yr.0 + new_span)
    } else {
        (yr.1 - new_span, yr.1)
    };
    if equal_aspect {
        let k = new_span / span;
        let c = 0.5 * (xr.0 + xr.1);
        let h = 0.5 * (xr.1 - xr.0) * k;
        out.x = (c - h, c + h);
    }
    out
}

/// The y extent of the data (runs and markers), or `yr` when there is none.
fn data_y_range(d: &LegendData<'_>, yr: (f64, f64)) -> (f64, f64) {
    let ys = d
        .runs
        .iter()
        .flat_map(|r| r.iter())
        .chain(d.markers.iter())
        .map(|p| p.y);
    let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
        (a.min(y), b.max(y))
    });
    if lo <= hi {
        (lo, hi)
    } else {
        yr
    }
}

/// Data points (markers weigh 50) inside the box of `p`.
#[cfg(test)]
pub(crate) fn covered_points(
    d: &LegendData<'_>,
    p: &LegendPlacement,
    plot_px: (f64, f64),
) -> usize {
    let f = box_fraction(d.labels, plot_px);
    let corner = CORNERS
        .iter()
        .find(|c| c.0 == p.position)
        .unwrap_or(&CORNERS[0]);
    hits(d, corner, p.x, p.y, f)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Four lines reaching all four corners (like fig2's positions): the range must grow.
    #[test]
    fn legend_clears_data_in_every_corner_case() {
        let t: Vec<f64> = (0..=200).map(|i| i as f64 / 20.0).collect();
        let rising: Vec<Point> = t.iter().map(|&t| Point::new(t, t / 10.0)).collect();
        let falling: Vec<Point> = t.iter().map(|&t| Point::new(t, 1.0 - t / 10.0)).collect();
        let runs: Vec<&[Point]> = vec![&rising, &falling];
        let labels = ["rising line", "falling line", "goal", "start"];
        let d = LegendData {
            runs: &runs,
            markers: &[],
            labels: &labels,
            avoid_upper_left: false,
        };
        let (xr, yr, px) = ((-0.4, 10.4), (-0.04, 1.04), (700.0, 400.0));
        let before = CORNERS
            .iter()
            .map(|c| hits(&d, c, xr, yr, box_fraction(&labels, px)))
            .min();
        assert!(before > Some(0), "the test data must hit every corner");
        for eq in [false, true] {
            let p = place_legend(&d, xr, yr, px, eq);
            assert_eq!(covered_points(&d, &p, px), 0, "equal_aspect {eq}: {p:?}");
            assert!(p.y.1 - p.y.0 > yr.1 - yr.0);
            if eq {
                let k = (p.y.1 - p.y.0) / (yr.1 - yr.0);
                assert!(((p.x.1 - p.x.0) / (xr.1 - xr.0) - k).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn free_corner_keeps_the_range() {
        let line: Vec<Point> = (0..100).map(|i| Point::new(i as f64, 0.0)).collect();
        let runs: Vec<&[Point]> = vec![&line];
        let d = LegendData {
            runs: &runs,
            markers: &[],
            labels: &["flat"],
            avoid_upper_left: false,
        };
        let p = place_legend(&d, (0.0, 99.0), (-1.0, 1.0), (700.0, 400.0), false);
        assert_eq!(p.position, SeriesLabelPosition::UpperRight);
        assert_eq!(p.y, (-1.0, 1.0));
    }
}
