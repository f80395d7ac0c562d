//! Animated GIF of a planar arm following the plan (`arm.gif`).
//!
//! Each frame shows the desired path (dashed grey trace), the tip trace so far (light blue), the
//! links as thick lines from the base to the tip, the joints as dots, and the human force `f_h` at
//! the tip as a red arrow whose scale (newtons per metre of arrow) is stated in the legend. A 3-D
//! arm is drawn by projecting its joint positions onto a plane first ([`project`]); the axes are
//! labelled with that plane's axes ([`ArmFrames::plane`]). The legend goes where it covers no data.

use crate::error::{draw_err, ReportError, Result};
use crate::font;
use crate::input::NonFinitePolicy;
use crate::legend::{place_legend, LegendData};
use crate::plane::{force_legend, nice_force_scale, planar_chain, Plane};
use crate::point::Point;
use plotters::prelude::*;

/// Precomputed frames of a planar arm: for each sample, the chain of joint points base → tip.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ArmFrames {
    /// Time of each sample \[s\], length `N ≥ 1`.
    pub t: Vec<f64>,
    /// For each sample, the joint positions \[m\] in the plane from the base to the tip (≥ 2
    /// points).
    pub joints: Vec<Vec<Point>>,
    /// The desired tip path \[m\] in the plane (any length, may be empty).
    pub desired_path: Vec<Point>,
    /// Human force at the tip per sample, its components along the plane's axes `(f_x, f_y)` as
    /// `x` and `y` \[N\]; length `N`, or empty for none.
    pub tip_force: Vec<Point>,
    /// The plane the points lie in, which names the axes (x–y for a planar arm).
    #[serde(default)]
    pub plane: Plane,
}

/// Settings of [`arm_gif`].
#[derive(Debug, Clone, PartialEq)]
pub struct AnimationOptions {
    /// Width \[px\], 100–2048. Default 480.
    pub width: u32,
    /// Height \[px\], 100–2048. Default 480.
    pub height: u32,
    /// Number of frames (samples are picked evenly, first and last included), 2–1000. Default 100.
    pub max_frames: usize,
    /// Title drawn above the arm.
    pub title: String,
    /// Arrow length per newton \[m/N\]; `None` picks [`nice_force_scale`] (the largest force at
    /// most a quarter of the view).
    pub force_scale: Option<f64>,
    /// NaN / ±inf handling: an error, or the frame / path point is dropped. Default: error.
    pub non_finite: NonFinitePolicy,
}

impl Default for AnimationOptions {
    fn default() -> Self {
        Self {
            width: 480,
            height: 480,
            max_frames: 100,
            title: "Arm following the plan".to_string(),
            force_scale: None,
            non_finite: NonFinitePolicy::Error,
        }
    }
}

impl AnimationOptions {
    /// Checks every field's range; the error names the field.
    pub fn validate(&self) -> Result<()> {
        for (field, v) in [
            ("AnimationOptions::width", self.width),
            ("AnimationOptions::height", self.height),
        ] {
            if !(100..=2048).contains(&v) {
                return Err(ReportError::InvalidSetting {
                    field,
                    reason: format!("must be in 100..=2048 px, got {v}"),
                });
            }
        }
        if !(2..=1000).contains(&self.max_frames) {
            return Err(ReportError::InvalidSetting {
                field: "AnimationOptions::max_frames",
                reason: format!("must be in 2..=1000, got {}", self.max_frames),
            });
        }
        if let Some(s) = self.force_scale {
            if !(s.is_finite() && s >= 0.0) {
                return Err(ReportError::InvalidSetting {
                    field: "AnimationOptions::force_scale",
                    reason: format!("must be finite and ≥ 0 m/N, got {s}"),
                });
            }
        }
        Ok(())
    }
}

impl ArmFrames {
    /// Builds frames of a planar arm from joint-angle columns `q[j][i]` \[rad\] (joint `j`, sample
    /// `i`) with [`planar_chain`] from `base` \[m\]; `desired_path` \[m\]; `tip_force` is
    /// `(f_x, f_y)` \[N\] per sample or empty.
    pub fn from_planar(
        t: &[f64],
        q: &[Vec<f64>],
        link_lengths: &[f64],
        base: Point,
        desired_path: Vec<Point>,
        tip_force: Vec<Point>,
    ) -> Result<Self> {
        if q.len() != link_lengths.len() {
            return Err(ReportError::DimensionMismatch {
                what: "ArmFrames::from_planar q (joints)".to_string(),
                expected: link_lengths.len(),
                found: q.len(),
            });
        }
        for (j, c) in q.iter().enumerate() {
            if c.len() != t.len() {
                return Err(ReportError::DimensionMismatch {
                    what: format!("ArmFrames::from_planar q[{j}] (samples)"),
                    expected: t.len(),
                    found: c.len(),
                });
            }
        }
        let mut qi = vec![0.0; q.len()];
        let mut joints = Vec::with_capacity(t.len());
        for i in 0..t.len() {
            for (j, c) in q.iter().enumerate() {
                qi[j] = c[i];
            }
            joints.push(planar_chain(base, link_lengths, &qi)?);
        }
        Ok(Self {
            t: t.to_vec(),
            joints,
            desired_path,
            tip_force,
            plane: Plane::XY,
        })
    }

    fn validate(&self) -> Result<()> {
        if self.t.is_empty() {
            return Err(ReportError::Empty {
                what: "arm frames".to_string(),
            });
        }
        if self.joints.len() != self.t.len() {
            return Err(ReportError::DimensionMismatch {
                what: "ArmFrames::joints (frames)".to_string(),
                expected: self.t.len(),
                found: self.joints.len(),
            });
        }
        if !self.tip_force.is_empty() && self.tip_force.len() != self.t.len() {
            return Err(ReportError::DimensionMismatch {
                what: "ArmFrames::tip_force (frames)".to_string(),
                expected: self.t.len(),
                found: self.tip_force.len(),
            });
        }
        for (i, ch) in self.joints.iter().enumerate() {
            if ch.len() < 2 {
                return Err(ReportError::DimensionMismatch {
                    what: format!("ArmFrames::joints[{i}] (at least base and tip)"),
                    expected: 2,
                    found: ch.len(),
                });
            }
        }
        Ok(())
    }
}

fn nonfinite(what: &str, index: usize, p: Point) -> ReportError {
    ReportError::NonFinite {
        what: what.to_string(),
        index,
        value: if p.x.is_finite() { p.y } else { p.x },
    }
}

const PATH: RGBColor = RGBColor(153, 153, 153);
const TRACE: RGBColor = RGBColor(102, 153, 255);
const LINK: RGBColor = RGBColor(0, 51, 153);
const JOINT: RGBColor = RGBColor(0, 0, 0);
const FORCE: RGBColor = RGBColor(204, 0, 0);
const BASE: RGBColor = RGBColor(102, 102, 102);

/// One frame in pixels: joint points, force-arrow end (if any), time \[s\].
type PixelFrame = (Vec<(i32, i32)>, Option<(i32, i32)>, f64);

/// Margin, x-label area, y-label area and caption height of the picture \[px\].
const MARGIN: u32 = 10;
const X_LABEL_AREA: u32 = 40;
const Y_LABEL_AREA: u32 = 60;
const CAPTION: u32 = 30;

/// The view of an animation: the frames drawn, the data ranges, the arrow scale and the legend.
struct View {
    /// Indices of the samples drawn (finite ones, picked evenly).
    kept: Vec<usize>,
    /// The desired path, finite points, decimated.
    path: Vec<Point>,
    /// End of the force arrow per kept frame (data units).
    tips: Vec<Option<Point>>,
    /// Arrow length per newton \[m/N\].
    scale: f64,
    /// Data ranges drawn, equal scale on both axes, moved for the legend.
    xr: (f64, f64),
    yr: (f64, f64),
    /// The legend's corner.
    position: SeriesLabelPosition,
}

/// Renders the animation as an animated GIF (looping).
///
/// Errors: empty or mis-sized frames, a non-finite value under [`NonFinitePolicy::Error`], no
/// finite frame under [`NonFinitePolicy::Skip`], or invalid [`AnimationOptions`].
pub fn arm_gif(arm: &ArmFrames, o: &AnimationOptions) -> Result<Vec<u8>> {
    o.validate()?;
    arm.validate()?;
    font::ensure()?;
    let kept = kept_frames(arm, o)?;
    let path = finite_path(arm, o.non_finite)?;
    let view = view(arm, o, kept, path)?;
    let (bg, frames) = background(arm, o, &view)?;
    encode(&bg, &frames, o.width, o.height)
}

/// The samples to draw: at most `o.max_frames` picked evenly; a non-finite one is an error under
/// [`NonFinitePolicy::Error`] and dropped otherwise.
fn kept_frames(arm: &ArmFrames, o: &AnimationOptions) -> Result<Vec<usize>> {
    let n = arm.t.len();
    let count = n.min(o.max_frames);
    let mut picked: Vec<usize> = if count <= 1 {
        vec![0]
    } else {
        (0..count)
            .map(|k| (k * (n - 1) + (count - 1) / 2) / (count - 1))
            .collect()
    };
    picked.dedup();
    let mut kept = Vec::with_capacity(picked.len());
    for &i in &picked {
        let f = arm.tip_force.get(i).copied().unwrap_or_default();
        let bad = arm.joints[i].iter().position(|p| !p.is_finite());
        let bad_t = !arm.t[i].is_finite();
        if bad.is_some() || !f.is_finite() || bad_t {
            if o.non_finite == NonFinitePolicy::Error {
                return Err(if let Some(k) = bad {
                    nonfinite(&format!("ArmFrames::joints[{i}]"), k, arm.joints[i][k])
                } else if bad_t {
                    nonfinite("ArmFrames::t", i, Point::new(arm.t[i], 0.0))
                } else {
                    nonfinite("ArmFrames::tip_force", i, f)
                });
            }
            continue;
        }
        kept.push(i);
    }
    if kept.is_empty() {
        return Err(ReportError::NoFiniteData {
            what: "arm animation".to_string(),
        });
    }
    Ok(kept)
}

/// The finite points of the desired path (a non-finite one is an error under
/// [`NonFinitePolicy::Error`]), decimated to 1500.
fn finite_path(arm: &ArmFrames, policy: NonFinitePolicy) -> Result<Vec<Point>> {
    let mut path = Vec::with_capacity(arm.desired_path.len());
    for (i, &p) in arm.desired_path.iter().enumerate() {
        if p.is_finite() {
            path.push(p);
        } else if policy == NonFinitePolicy::Error {
            return Err(nonfinite("ArmFrames::desired_path", i, p));
        }
    }
    Ok(crate::decimate::decimate_path(&path, 1500))
}

/// Bounds of arm, path and arrows, the arrow scale, equal axis scales and the legend's corner.
fn view(arm: &ArmFrames, o: &AnimationOptions, kept: Vec<usize>, path: Vec<Point>) -> Result<View> {
    let mut bx = [f64::MAX, f64::MIN, f64::MAX, f64::MIN];
    let grow = |b: &mut [f64; 4], p: Point| {
        b[0] = b[0].min(p.x);
        b[1] = b[1].max(p.x);
        b[2] = b[2].min(p.y);
        b[3] = b[3].max(p.y);
    };
    for &i in &kept {
        arm.joints[i].iter().for_each(|&p| grow(&mut bx, p));
    }
    path.iter().for_each(|&p| grow(&mut bx, p));
    let extent = (bx[1] - bx[0]).max(bx[3] - bx[2]).max(1e-6);
    let fmax = kept
        .iter()
        .filter_map(|&i| arm.tip_force.get(i))
        .map(|f| f.x.hypot(f.y))
        .fold(0.0, f64::max);
    let scale = o
        .force_scale
        .unwrap_or_else(|| nice_force_scale(fmax, extent).map_or(0.0, |n_per_m| 1.0 / n_per_m));
    let tips: Vec<Option<Point>> = kept
        .iter()
        .map(|&i| {
            arm.tip_force.get(i).map(|f| {
                let tip = arm.joints[i].last().copied().unwrap_or_default();
                Point::new(tip.x + scale * f.x, tip.y + scale * f.y)
            })
        })
        .collect();
    tips.iter().flatten().for_each(|&p| grow(&mut bx, p));
    let pad = 0.08 * extent;
    let (mut xr, mut yr) = ((bx[0] - pad, bx[1] + pad), (bx[2] - pad, bx[3] + pad));
    // Equal scale on both axes.
    let (pw, ph) = plot_px(o);
    let upp = ((xr.1 - xr.0) / pw).max((yr.1 - yr.0) / ph);
    let (cx, cy) = (0.5 * (xr.0 + xr.1), 0.5 * (yr.0 + yr.1));
    xr = (cx - 0.5 * upp * pw, cx + 0.5 * upp * pw);
    yr = (cy - 0.5 * upp * ph, cy + 0.5 * upp * ph);
    // The legend goes where it hides no link, path or arrow (the time stamp holds the upper left).
    let force_label = force_legend(scale);
    let labels = legend_labels(arm, &force_label);
    let drawn = drawn_points(arm, &kept, &tips, &path);
    let placed = place_legend(
        &LegendData {
            runs: &[&drawn],
            markers: &[],
            labels: &labels,
            avoid_upper_left: true,
        },
        xr,
        yr,
        (pw, ph),
        true,
    );
    (xr, yr) = (placed.x, placed.y);
    if ![xr.0, xr.1, yr.0, yr.1, xr.1 - xr.0, yr.1 - yr.0, scale]
        .iter()
        .all(|v| v.is_finite())
    {
        return Err(ReportError::RangeOverflow {
            what: "arm animation".to_string(),
        });
    }
    Ok(View {
        kept,
        path,
        tips,
        scale,
        xr,
        yr,
        position: placed.position,
    })
}

/// The plot area \[px\] of a picture of `o.width` × `o.height`.
fn plot_px(o: &AnimationOptions) -> (f64, f64) {
    let pw = o.width.saturating_sub(Y_LABEL_AREA + 2 * MARGIN).max(10) as f64;
    let ph = o
        .height
        .saturating_sub(X_LABEL_AREA + 2 * MARGIN + CAPTION)
        .max(10) as f64;
    (pw, ph)
}

/// The legend's labels, in drawing order.
fn legend_labels<'a>(arm: &ArmFrames, force_label: &'a str) -> Vec<&'a str> {
    let mut labels = vec!["desired path", "arm links / joints", "tip trace"];
    if !arm.tip_force.is_empty() {
        labels.push(force_label);
    }
    labels
}

/// The static picture (axes labelled with the plane, desired path, legend) and every frame's
/// points in pixels.
fn background(
    arm: &ArmFrames,
    o: &AnimationOptions,
    v: &View,
) -> Result<(Vec<u8>, Vec<PixelFrame>)> {
    let (w, h) = (o.width, o.height);
    let force_label = force_legend(v.scale);
    let mut bg = vec![255u8; (w * h * 3) as usize];
    let frames = {
        let root = BitMapBackend::with_buffer(&mut bg, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let mut chart = ChartBuilder::on(&root)
            .margin(MARGIN)
            .x_label_area_size(X_LABEL_AREA)
            .y_label_area_size(Y_LABEL_AREA)
            .caption(&o.title, ("sans-serif", 17).into_font().color(&BLACK))
            .build_cartesian_2d(v.xr.0..v.xr.1, v.yr.0..v.yr.1)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_desc(format!("{} [m]", arm.plane.axis_names().horizontal))
            .y_desc(format!("{} [m]", arm.plane.axis_names().vertical))
            .x_labels(6)
            .y_labels(6)
            .label_style(("sans-serif", 12).into_font().color(&BLACK))
            .axis_desc_style(("sans-serif", 13).into_font().color(&BLACK))
            .bold_line_style(RGBColor(230, 230, 230))
            .light_line_style(WHITE)
            .draw()
            .map_err(draw_err)?;
        if v.path.len() >= 2 {
            chart
                .draw_series(DashedLineSeries::new(
                    v.path.iter().map(|&p| p.into()),
                    6,
                    4,
                    PATH.stroke_width(2),
                ))
                .map_err(draw_err)?
                .label("desired path")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], PATH.stroke_width(2)));
        }
        let mut entries = vec![("arm links / joints", LINK.stroke_width(4))];
        if !arm.tip_force.is_empty() {
            entries.push((force_label.as_str(), FORCE.stroke_width(3)));
        }
        entries.push(("tip trace", TRACE.stroke_width(2)));
        for (label, style) in entries {
            chart
                .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
                .map_err(draw_err)?
                .label(label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], style));
        }
        chart
            .configure_series_labels()
            .position(v.position.clone())
            .background_style(WHITE.mix(0.9))
            .border_style(RGBColor(153, 153, 153))
            .label_font(("sans-serif", 12).into_font().color(&BLACK))
            .draw()
            .map_err(draw_err)?;
        let px = |p: Point| chart.backend_coord(&p.into());
        let frames = v
            .kept
            .iter()
            .zip(&v.tips)
            .map(|(&i, tip)| {
                let pts: Vec<(i32, i32)> = arm.joints[i].iter().map(|&p| px(p)).collect();
                (pts, tip.map(px), arm.t[i])
            })
            .collect();
        root.present().map_err(draw_err)?;
        frames
    };
    Ok((bg, frames))
}

/// Draws frame `(pts, force_end, t)` with the tip `trace` so far onto `buf` (a copy of the
/// background).
fn draw_frame(
    buf: &mut [u8],
    (w, h): (u32, u32),
    (pts, force_end, t): &PixelFrame,
    trace: &[(i32, i32)],
) -> Result<()> {
    let root = BitMapBackend::with_buffer(buf, (w, h)).into_drawing_area();
    if trace.len() >= 2 {
        root.draw(&PathElement::new(trace.to_vec(), TRACE.stroke_width(2)))
            .map_err(draw_err)?;
    }
    let b = pts[0];
    root.draw(&Rectangle::new(
        [(b.0 - 9, b.1 - 4), (b.0 + 9, b.1 + 8)],
        BASE.filled(),
    ))
    .map_err(draw_err)?;
    root.draw(&PathElement::new(pts.clone(), LINK.stroke_width(5)))
        .map_err(draw_err)?;
    for &p in pts.iter() {
        root.draw(&Circle::new(p, 5, JOINT.filled()))
            .map_err(draw_err)?;
    }
    let tip = *pts.last().unwrap_or(&(0, 0));
    if let Some(e) = *force_end {
        draw_arrow(&root, tip, e)?;
    }
    root.draw(&Text::new(
        format!("t = {t:.2} s"),
        (
            Y_LABEL_AREA as i32 + MARGIN as i32 + 6,
            CAPTION as i32 + MARGIN as i32 + 4,
        ),
        ("sans-serif", 14).into_font().color(&BLACK),
    ))
    .map_err(draw_err)?;
    root.present().map_err(draw_err)
}

/// The looping GIF of `frames` drawn over `bg` ([`crate::gif_enc::encode_frames`]), with the
/// tip trace growing frame by frame; the frame delay is the frames' time step (0.04–0.5 s).
fn encode(bg: &[u8], frames: &[PixelFrame], w: u32, h: u32) -> Result<Vec<u8>> {
    let nf = frames.len();
    let dt = if nf > 1 {
        (frames[nf - 1].2 - frames[0].2) / (nf - 1) as f64
    } else {
        0.0
    };
    let delay = (dt * 100.0).round().clamp(4.0, 50.0) as u16;
    let mut trace: Vec<(i32, i32)> = Vec::new();
    crate::gif_enc::encode_frames(bg, (w, h), delay, nf, |k, buf| {
        let f = &frames[k];
        trace.push(*f.0.last().unwrap_or(&(0, 0)));
        draw_frame(buf, (w, h), f, &trace)
    })
}

/// Every point the animation draws over its frames: joints, points along the links and the force
/// arrows (8 per segment), the tip trace and the desired path.
fn drawn_points(
    arm: &ArmFrames,
    kept: &[usize],
    force_ends: &[Option<Point>],
    path: &[Point],
) -> Vec<Point> {
    let along = |a: Point, b: Point| {
        (0..=8).map(move |k| {
            let s = k as f64 / 8.0;
            Point::new(a.x + s * (b.x - a.x), a.y + s * (b.y - a.y))
        })
    };
    let mut out = path.to_vec();
    for (&i, end) in kept.iter().zip(force_ends) {
        let chain = &arm.joints[i];
        for w in chain.windows(2) {
            out.extend(along(w[0], w[1]));
        }
        if let (Some(e), Some(&tip)) = (end, chain.last()) {
            out.extend(along(tip, *e));
        }
    }
    out
}

fn draw_arrow<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    from: (i32, i32),
    to: (i32, i32),
) -> Result<()> {
    let (dx, dy) = ((to.0 - from.0) as f64, (to.1 - from.1) as f64);
    let len = dx.hypot(dy);
    if len < 2.0 {
        return Ok(());
    }
    let (ux, uy) = (dx / len, dy / len);
    let head = 12.0_f64.min(0.6 * len);
    let base = (to.0 as f64 - head * ux, to.1 as f64 - head * uy);
    root.draw(&PathElement::new(
        vec![from, (base.0.round() as i32, base.1.round() as i32)],
        FORCE.stroke_width(3),
    ))
    .map_err(draw_err)?;
    let side = 0.5 * head;
    let l = (
        (base.0 - side * uy).round() as i32,
        (base.1 + side * ux).round() as i32,
    );
    let r = (
        (base.0 + side * uy).round() as i32,
        (base.1 - side * ux).round() as i32,
    );
    root.draw(&Polygon::new(vec![to, l, r], FORCE.filled()))
        .map_err(draw_err)?;
    Ok(())
}
