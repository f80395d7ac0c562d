//! The interactive 3-D arm viewer of `report.html`.
//!
//! The page stays one offline file: three.js 0.187 (MIT, bundled by `assets/three/build.sh` into
//! one classic script) and the viewer (`assets/viewer.js`) are inlined as `<script>` elements, and
//! the arm's motion as a JSON `<script type="application/json">` block. The viewer draws the links
//! as capsules between consecutive joint origins, the end-effector frame (x red, y green, z blue),
//! the planned path (dashed grey), the tip trace, the human force arrow and the goal, with orbit
//! controls, a time slider and play/pause. A planar run is shown in its plane (x–y, seen from +z);
//! a spatial run in 3-D. A URL fragment `#t=SECONDS` or `#t=end` opens it paused at that time.

use crate::error::{ReportError, Result};
use crate::figure::fmt_tick;
use crate::plane::nice_force_scale;

/// The three.js bundle (three 0.187.0, MIT; see `assets/three/`).
pub const THREE_JS: &str = include_str!("../assets/three/three-viewer.min.js");
/// The viewer script that draws an [`ArmTrace`] with three.js.
pub const VIEWER_JS: &str = include_str!("../assets/viewer.js");
/// Frames kept in the page at most (the trace is decimated evenly to this, first and last kept).
pub const MAX_VIEWER_FRAMES: usize = 500;
/// Path points kept in the page at most.
pub const MAX_VIEWER_PATH: usize = 2000;

/// One sample of the arm, in the world frame.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ArmFrame {
    /// Time \[s\].
    pub t: f64,
    /// Joint origins `p_0 … p_n` \[m\] from the base to the end-effector frame (≥ 2 points; the
    /// last one is the end-effector frame's origin). Links are drawn between consecutive points.
    pub joints: Vec<[f64; 3]>,
    /// End-effector orientation `R` (row-major; column `k` is the frame's `k`-th axis in world
    /// coordinates).
    pub ee_rotation: [[f64; 3]; 3],
    /// Human force `f_h` at the end effector \[N\] (zeros for none).
    pub force: [f64; 3],
}

/// The arm's motion for the viewer: frames, the planned path and the goal, in the world frame.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct ArmTrace {
    /// Samples in time order (≥ 1; all with the same number of joints).
    pub frames: Vec<ArmFrame>,
    /// Planned end-effector path \[m\] (may be empty).
    pub path: Vec<[f64; 3]>,
    /// Goal position \[m\].
    pub goal: [f64; 3],
    /// True for a planar arm (all points in the x–y plane): shown in its plane.
    pub planar: bool,
}

fn finite3(p: &[f64; 3]) -> bool {
    p.iter().all(|v| v.is_finite())
}

fn bad(what: String, index: usize, p: &[f64; 3]) -> ReportError {
    ReportError::NonFinite {
        what,
        index,
        value: p
            .iter()
            .copied()
            .find(|v| !v.is_finite())
            .unwrap_or(f64::NAN),
    }
}

/// At most `count` (≥ 2) indices spread evenly over `0..n`, first and last included: the samples
/// to keep when a run of `n` samples is shown as `count` frames.
pub fn frame_picks(n: usize, count: usize) -> Vec<usize> {
    let count = count.max(2);
    if n <= count {
        return (0..n).collect();
    }
    let mut v: Vec<usize> = (0..count)
        .map(|k| (k * (n - 1) + (count - 1) / 2) / (count - 1))
        .collect();
    v.dedup();
    v
}

impl ArmTrace {
    /// Checks: at least one frame, every frame with the same number (≥ 2) of joints, times
    /// finite and non-decreasing, and every coordinate finite; errors name the field and index.
    pub fn validate(&self) -> Result<()> {
        let first = self.frames.first().ok_or_else(|| ReportError::Empty {
            what: "ArmTrace::frames".into(),
        })?;
        let n = first.joints.len();
        if n < 2 {
            return Err(ReportError::DimensionMismatch {
                what: "ArmTrace::frames[0].joints (at least base and end effector)".into(),
                expected: 2,
                found: n,
            });
        }
        let mut last_t = f64::NEG_INFINITY;
        for (i, f) in self.frames.iter().enumerate() {
            if !f.t.is_finite() || f.t < last_t {
                return Err(ReportError::InvalidSetting {
                    field: "ArmTrace::frames[].t",
                    reason: format!(
                        "frame {i}: t = {} after {last_t} (finite, non-decreasing)",
                        f.t
                    ),
                });
            }
            last_t = f.t;
            if f.joints.len() != n {
                return Err(ReportError::DimensionMismatch {
                    what: format!("ArmTrace::frames[{i}].joints"),
                    expected: n,
                    found: f.joints.len(),
                });
            }
            if let Some(k) = f.joints.iter().position(|p| !finite3(p)) {
                return Err(bad(
                    format!("ArmTrace::frames[{i}].joints"),
                    k,
                    &f.joints[k],
                ));
            }
            if let Some(k) = f.ee_rotation.iter().position(|r| !finite3(r)) {
                return Err(bad(
                    format!("ArmTrace::frames[{i}].ee_rotation"),
                    k,
                    &f.ee_rotation[k],
                ));
            }
            if !finite3(&f.force) {
                return Err(bad(format!("ArmTrace::frames[{i}].force"), 0, &f.force));
            }
        }
        if let Some(k) = self.path.iter().position(|p| !finite3(p)) {
            return Err(bad("ArmTrace::path".into(), k, &self.path[k]));
        }
        if !finite3(&self.goal) {
            return Err(bad("ArmTrace::goal".into(), 0, &self.goal));
        }
        Ok(())
    }

    /// The trace with at most `max_frames` frames (≥ 2; picked evenly, first and last kept) and
    /// at most [`MAX_VIEWER_PATH`] path points.
    pub fn decimated(&self, max_frames: usize) -> ArmTrace {
        let max_frames = max_frames.max(2);
        let frames = frame_picks(self.frames.len(), max_frames)
            .into_iter()
            .map(|i| self.frames[i].clone())
            .collect();
        let path = frame_picks(self.path.len(), MAX_VIEWER_PATH)
            .into_iter()
            .map(|i| self.path[i])
            .collect();
        ArmTrace {
            frames,
            path,
            goal: self.goal,
            planar: self.planar,
        }
    }

    /// The largest distance \[m\] between two drawn points along any axis (joints, path, goal).
    fn extent(&self) -> f64 {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        let pts = self
            .frames
            .iter()
            .flat_map(|f| f.joints.iter())
            .chain(self.path.iter())
            .chain(std::iter::once(&self.goal));
        for p in pts {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max)
    }

    /// The force arrow's scale \[N per m of arrow\] ([`nice_force_scale`]), `None` without force.
    pub fn force_scale(&self) -> Option<f64> {
        let fmax = self
            .frames
            .iter()
            .map(|f| f.force.iter().map(|v| v * v).sum::<f64>().sqrt())
            .fold(0.0, f64::max);
        nice_force_scale(fmax, self.extent())
    }
}

/// Rounds to 0.01 mm (5 decimals), which keeps the embedded JSON small.
fn r5(v: f64) -> f64 {
    (v * 1e5).round() / 1e5
}

/// The JSON the viewer script reads: flat arrays, rounded.
fn viewer_json(tr: &ArmTrace, force_n_per_m: Option<f64>) -> Result<String> {
    let n = tr.frames.first().map_or(0, |f| f.joints.len());
    let flat = |it: &mut dyn Iterator<Item = f64>| it.map(r5).collect::<Vec<f64>>();
    let j = serde_json::json!({
        "n_joints": n,
        "planar": tr.planar,
        "t": flat(&mut tr.frames.iter().map(|f| f.t)),
        "joints": flat(&mut tr.frames.iter().flat_map(|f| f.joints.iter().flatten().copied())),
        "rot": tr.frames.iter().flat_map(|f| f.ee_rotation.iter().flatten().copied())
            .map(|v| (v * 1e4).round() / 1e4).collect::<Vec<f64>>(),
        "force": tr.frames.iter().flat_map(|f| f.force.iter().copied())
            .map(|v| (v * 1e4).round() / 1e4).collect::<Vec<f64>>(),
        "path": flat(&mut tr.path.iter().flatten().copied()),
        "goal": tr.goal.map(r5),
        "force_n_per_m": force_n_per_m,
    });
    let s = serde_json::to_string(&j).map_err(|e| ReportError::Encode(e.to_string()))?;
    // Nothing in numeric JSON can close the script element, but keep it so whatever comes.
    Ok(s.replace("</", "<\\/"))
}

/// The viewer's HTML section: heading, canvas, controls, caption, the data block and the two
/// inlined scripts. `trace` is validated and decimated to [`MAX_VIEWER_FRAMES`] frames.
pub fn viewer_section(trace: &ArmTrace) -> Result<String> {
    trace.validate()?;
    let tr = trace.decimated(MAX_VIEWER_FRAMES);
    let scale = tr.force_scale();
    let json = viewer_json(&tr, scale)?;
    let view = if tr.planar {
        "the arm's plane (x–y), seen from +z"
    } else {
        "3-D (z up)"
    };
    let force = match scale {
        Some(s) => format!(
            "; orange arrow: human force f_h at the end effector, 1 m = {} N",
            fmt_tick(s)
        ),
        None => String::new(),
    };
    let mut h = String::with_capacity(THREE_JS.len() + VIEWER_JS.len() + json.len() + 2048);
    h.push_str("<h2 id=\"viewer\">3-D viewer</h2>\n");
    h.push_str("<figure id=\"hrc-viewer\">\n<canvas id=\"hrc-viewer-canvas\" width=\"960\" height=\"540\"></canvas>\n");
    h.push_str("<div class=\"vctl\"><button id=\"hrc-viewer-play\" type=\"button\">play</button>");
    h.push_str("<input id=\"hrc-viewer-time\" type=\"range\" min=\"0\" max=\"0\" step=\"1\" value=\"0\" aria-label=\"time\">");
    h.push_str("<output id=\"hrc-viewer-t\">t = 0 s</output></div>\n");
    h.push_str(&format!(
        "<figcaption>The arm from the logged joint angles ({} frames), shown in {view}. Drag to orbit, \
         scroll to zoom. Links: blue capsules between joint origins; end-effector frame: x red, y green, \
         z blue; dashed grey: planned path; light blue: end-effector trace; red sphere: goal{force}.</figcaption>\n",
        tr.frames.len()
    ));
    h.push_str("<p id=\"hrc-viewer-msg\" class=\"warn\" hidden></p>\n</figure>\n");
    h.push_str("<script type=\"application/json\" id=\"hrc-arm-data\">");
    h.push_str(&json);
    h.push_str("</script>\n<script>");
    h.push_str(THREE_JS);
    h.push_str("</script>\n<script>");
    h.push_str(VIEWER_JS);
    h.push_str("</script>\n");
    Ok(h)
}

/// CSS of the viewer section.
pub(crate) const VIEWER_CSS: &str = "#hrc-viewer canvas{width:100%;height:auto;aspect-ratio:16/9;background:#fafafa;border:1px solid #ccc;display:block}\
.vctl{display:flex;gap:.8em;align-items:center;margin:.4em 0}.vctl input{flex:1}.vctl output{font-family:monospace;min-width:7em}";

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(t: f64) -> ArmFrame {
        ArmFrame {
            t,
            joints: vec![[0.0; 3], [t.cos(), t.sin(), 0.0]],
            ee_rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            force: [0.0, 2.0 * t, 0.0],
        }
    }

    #[test]
    fn decimation_keeps_ends_and_limit() {
        let tr = ArmTrace {
            frames: (0..2001).map(|i| frame(i as f64 * 0.005)).collect(),
            path: (0..5000).map(|i| [i as f64, 0.0, 0.0]).collect(),
            goal: [1.0, 0.0, 0.0],
            planar: true,
        };
        let d = tr.decimated(MAX_VIEWER_FRAMES);
        assert_eq!(d.frames.len(), MAX_VIEWER_FRAMES);
        assert_eq!(d.frames[0].t, 0.0);
        assert_eq!(d.frames.last().map(|f| f.t), Some(10.0));
        assert_eq!(d.path.len(), MAX_VIEWER_PATH);
        assert_eq!(d.path.last(), Some(&[4999.0, 0.0, 0.0]));
    }

    #[test]
    fn validation_names_the_field() {
        let mut tr = ArmTrace {
            frames: vec![frame(0.0), frame(1.0)],
            ..Default::default()
        };
        assert!(tr.validate().is_ok());
        tr.frames[1].joints[1][2] = f64::NAN;
        let e = tr.validate().unwrap_err().to_string();
        assert!(e.contains("frames[1].joints"), "{e}");
        tr.frames[1] = frame(-1.0);
        let e = tr.validate().unwrap_err().to_string();
        assert!(e.contains("non-decreasing"), "{e}");
        tr.frames[1].t = 2.0;
        tr.frames[1].joints.pop();
        assert!(tr.validate().is_err());
        assert!(ArmTrace::default().validate().is_err());
    }

    #[test]
    fn force_scale_is_round_and_bounds_the_arrow() {
        let tr = ArmTrace {
            frames: (0..11).map(|i| frame(i as f64 * 0.1)).collect(),
            ..Default::default()
        };
        // |f| ≤ 2 N; extent is about 1 m, so the raw scale is 8 N/m, rounded up to 10.
        let s = tr.force_scale().unwrap();
        assert_eq!(s, 10.0);
        assert!(2.0 / s <= 0.25 * tr.extent());
    }
}
