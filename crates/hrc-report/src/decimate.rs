//! Decimation of long series for drawing: min–max buckets for curves against time, a stride for
//! paths in the plane, and the split of a series into runs of finite points.

use crate::error::{ReportError, Result};
use crate::input::NonFinitePolicy;
use crate::point::Point;

/// Splits `points` into runs of finite points, then decimates each run.
pub(crate) fn prepare_points(
    what: &str,
    points: &[Point],
    policy: NonFinitePolicy,
    max_points: usize,
) -> Result<Vec<Vec<Point>>> {
    let mut runs = Vec::new();
    let mut cur = Vec::new();
    for (i, &Point { x, y }) in points.iter().enumerate() {
        if x.is_finite() && y.is_finite() {
            cur.push(Point { x, y });
        } else {
            if policy == NonFinitePolicy::Error {
                return Err(ReportError::NonFinite {
                    what: what.to_string(),
                    index: i,
                    value: if x.is_finite() { y } else { x },
                });
            }
            if !cur.is_empty() {
                runs.push(std::mem::take(&mut cur));
            }
        }
    }
    if !cur.is_empty() {
        runs.push(cur);
    }
    let total: usize = runs.iter().map(Vec::len).sum();
    if max_points > 0 && total > max_points {
        let per = max_points as f64 / total as f64;
        runs = runs
            .into_iter()
            .map(|r| {
                let m = ((r.len() as f64 * per).ceil() as usize).max(4);
                decimate_min_max(&r, m)
            })
            .collect();
    }
    Ok(runs)
}

/// Min–max decimation: keeps the first and last point, and for each of `max_points / 2` buckets the
/// points of minimum and maximum `y`, in their original order. Peaks and the envelope survive.
pub fn decimate_min_max(points: &[Point], max_points: usize) -> Vec<Point> {
    if points.len() <= max_points.max(4) {
        return points.to_vec();
    }
    let buckets = (max_points.max(4) - 2) / 2;
    let inner = &points[1..points.len() - 1];
    let mut out = Vec::with_capacity(2 * buckets + 2);
    out.push(points[0]);
    for b in 0..buckets {
        let lo = b * inner.len() / buckets;
        let hi = ((b + 1) * inner.len() / buckets)
            .max(lo + 1)
            .min(inner.len());
        if lo >= hi {
            continue;
        }
        let chunk = &inner[lo..hi];
        let (mut imin, mut imax) = (0, 0);
        for (i, p) in chunk.iter().enumerate() {
            if p.y < chunk[imin].y {
                imin = i;
            }
            if p.y > chunk[imax].y {
                imax = i;
            }
        }
        let (a, c) = (imin.min(imax), imin.max(imax));
        out.push(chunk[a]);
        if c != a {
            out.push(chunk[c]);
        }
    }
    out.push(points[points.len() - 1]);
    out
}

/// Stride decimation of a path (keeps every k-th point and the last), for curves in the plane
/// where min–max on `y` has no meaning.
pub fn decimate_path(points: &[Point], max_points: usize) -> Vec<Point> {
    if max_points < 2 || points.len() <= max_points {
        return points.to_vec();
    }
    let stride = points.len().div_ceil(max_points - 1);
    let mut out: Vec<Point> = points.iter().step_by(stride).copied().collect();
    if let Some(&last) = points.last() {
        if out.last() != Some(&last) {
            out.push(last);
        }
    }
    out
}
