//! A small figure description ([`FigureSpec`]) and its renderer to PNG and SVG ([`render`]).
//!
//! Drawing uses `plotters` with the bitmap and SVG backends only and the bundled DejaVu Sans font
//! (through `ab_glyph`), so no system font library is needed. The PNG is encoded with the `png`
//! crate from the RGB buffer.

use crate::decimate::prepare_points;
use crate::error::{draw_err, ReportError, Result};
use crate::font;
use crate::input::NonFinitePolicy;
use crate::legend::{place_legend, LegendData};
use crate::point::Point;
use plotters::coord::Shift;
use plotters::prelude::*;

/// An sRGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgb(pub u8, pub u8, pub u8);

/// The figure palette: ten distinct colours (the "tab10" set), used in order for series.
pub const PALETTE: [Rgb; 10] = [
    Rgb(31, 119, 180),
    Rgb(214, 39, 40),
    Rgb(44, 160, 44),
    Rgb(255, 127, 14),
    Rgb(148, 103, 189),
    Rgb(140, 86, 75),
    Rgb(227, 119, 194),
    Rgb(127, 127, 127),
    Rgb(188, 189, 34),
    Rgb(23, 190, 207),
];

/// The `i`-th palette colour (wraps around).
pub fn palette(i: usize) -> Rgb {
    PALETTE[i % PALETTE.len()]
}

impl From<Rgb> for RGBColor {
    fn from(c: Rgb) -> Self {
        RGBColor(c.0, c.1, c.2)
    }
}

/// How a series' line is stroked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LineStyle {
    /// A solid line (default).
    #[default]
    Solid,
    /// A dashed line (used for desired / reference signals).
    Dashed,
}

/// One line in a panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Points in data units of the panel's axes, in drawing order.
    pub points: Vec<Point>,
    /// Line colour.
    pub color: Rgb,
    /// Solid or dashed.
    pub style: LineStyle,
}

/// The shape of a [`Marker`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MarkerShape {
    /// A filled circle.
    Circle,
    /// A cross (×).
    Cross,
    /// A filled triangle.
    Triangle,
}

/// A single labelled point (e.g. start and goal of a path).
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// Legend text.
    pub label: String,
    /// Position in data units of the panel's axes.
    pub at: Point,
    /// Colour.
    pub color: Rgb,
    /// Shape.
    pub shape: MarkerShape,
}

/// One set of axes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Panel title; for a one-panel figure the figure title is used when this is empty.
    pub title: String,
    /// Horizontal axis label, with units, e.g. `"t [s]"`.
    pub x_label: String,
    /// Vertical axis label, with units.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
    /// The labelled points.
    pub markers: Vec<Marker>,
    /// Same data scale on both axes (for paths in the plane).
    pub equal_aspect: bool,
}

/// How several panels share the canvas.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PanelLayout {
    /// Side by side (default).
    #[default]
    Columns,
    /// Stacked top to bottom.
    Rows,
}

/// A figure to render: a title and one or more panels.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureSpec {
    /// File stem, e.g. `"fig1_xy"` (the files are `fig1_xy.png` and `fig1_xy.svg`).
    pub name: String,
    /// Title drawn on the figure.
    pub title: String,
    /// One-sentence caption for the HTML report (which paper figure it reproduces).
    pub caption: String,
    /// Width \[px\], 100–8192.
    pub width: u32,
    /// Height \[px\], 100–8192.
    pub height: u32,
    /// Panel arrangement.
    pub layout: PanelLayout,
    /// The panels, at least one.
    pub panels: Vec<Panel>,
    /// Non-finite points: an error, or dropped (the line breaks there).
    pub non_finite: NonFinitePolicy,
    /// Each series is decimated to at most this many points (≥ 4) by keeping the minimum and
    /// maximum of each bucket, so peaks survive; `0` draws every point.
    pub max_points: usize,
}

/// A rendered figure: the same picture as PNG bytes and SVG text.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// File stem, e.g. `"fig1_xy"`.
    pub name: String,
    /// Title.
    pub title: String,
    /// Caption for the report.
    pub caption: String,
    /// Width \[px\].
    pub width: u32,
    /// Height \[px\].
    pub height: u32,
    /// PNG file contents (8-bit RGB).
    pub png: Vec<u8>,
    /// SVG document text.
    pub svg: String,
}

struct PreparedSeries<'a> {
    src: &'a Series,
    runs: Vec<Vec<Point>>,
}

struct PreparedPanel<'a> {
    src: &'a Panel,
    title: String,
    series: Vec<PreparedSeries<'a>>,
    markers: Vec<&'a Marker>,
    x: (f64, f64),
    y: (f64, f64),
    legend: SeriesLabelPosition,
}

fn pad_range(lo: f64, hi: f64) -> (f64, f64) {
    let span = hi - lo;
    let scale = lo.abs().max(hi.abs());
    if span <= 1e-12 * scale.max(1e-300) || span < 1e-300 {
        let d = if scale > 0.0 { 0.1 * scale } else { 0.5 };
        (lo - d, hi + d)
    } else {
        (lo - 0.04 * span, hi + 0.04 * span)
    }
}

const MARGIN: u32 = 12;
const X_LABEL_AREA: u32 = 48;
const Y_LABEL_AREA: u32 = 78;

fn caption_height(title: &str) -> u32 {
    if title.is_empty() {
        0
    } else {
        30
    }
}

/// Checks a figure size (100–8192 px per side) and a decimation limit (0 or ≥ 4 points); `fields`
/// names the width, height and max_points settings in the error.
pub(crate) fn validate_size(
    fields: [&'static str; 3],
    width: u32,
    height: u32,
    max_points: usize,
) -> Result<()> {
    for (field, v) in [(fields[0], width), (fields[1], height)] {
        if !(100..=8192).contains(&v) {
            return Err(ReportError::InvalidSetting {
                field,
                reason: format!("must be in 100..=8192 px, got {v}"),
            });
        }
    }
    if max_points != 0 && max_points < 4 {
        return Err(ReportError::InvalidSetting {
            field: fields[2],
            reason: format!("must be 0 (no decimation) or ≥ 4, got {max_points}"),
        });
    }
    Ok(())
}

impl FigureSpec {
    fn validate(&self) -> Result<()> {
        validate_size(
            [
                "FigureSpec::width",
                "FigureSpec::height",
                "FigureSpec::max_points",
            ],
            self.width,
            self.height,
            self.max_points,
        )?;
        if self.panels.is_empty() {
            return Err(ReportError::Empty {
                what: format!("figure {} (panels)", self.name),
            });
        }
        Ok(())
    }

    /// Pixel size of each panel's cell.
    fn cell_size(&self) -> (u32, u32) {
        let top = caption_height(if self.panels.len() > 1 {
            &self.title
        } else {
            ""
        });
        let n = self.panels.len() as u32;
        match self.layout {
            PanelLayout::Columns => (self.width / n, self.height - top),
            PanelLayout::Rows => (self.width, (self.height - top) / n),
        }
    }

    fn prepare(&self) -> Result<Vec<PreparedPanel<'_>>> {
        self.validate()?;
        let (cw, ch) = self.cell_size();
        let mut out = Vec::with_capacity(self.panels.len());
        for (pi, panel) in self.panels.iter().enumerate() {
            let title = if panel.title.is_empty() && self.panels.len() == 1 {
                self.title.clone()
            } else {
                panel.title.clone()
            };
            let pname = format!("figure {} panel {}", self.name, pi + 1);
            if panel.series.is_empty() && panel.markers.is_empty() {
                return Err(ReportError::Empty { what: pname });
            }
            let mut series = Vec::with_capacity(panel.series.len());
            let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
            for s in &panel.series {
                let what = format!("{pname} series \"{}\"", s.label);
                if s.points.is_empty() {
                    return Err(ReportError::Empty { what });
                }
                let runs = prepare_points(&what, &s.points, self.non_finite, self.max_points)?;
                if runs.is_empty() {
                    return Err(ReportError::NoFiniteData { what });
                }
                for &Point { x, y } in runs.iter().flatten() {
                    x0 = x0.min(x);
                    x1 = x1.max(x);
                    y0 = y0.min(y);
                    y1 = y1.max(y);
                }
                series.push(PreparedSeries { src: s, runs });
            }
            let mut markers = Vec::new();
            for m in &panel.markers {
                let Point { x, y } = m.at;
                if !(x.is_finite() && y.is_finite()) {
                    if self.non_finite == NonFinitePolicy::Error {
                        return Err(ReportError::NonFinite {
                            what: format!("{pname} marker \"{}\"", m.label),
                            index: 0,
                            value: if x.is_finite() { y } else { x },
                        });
                    }
                    continue;
                }
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
                markers.push(m);
            }
            if x0 > x1 {
                return Err(ReportError::NoFiniteData { what: pname });
            }
            let (mut xr, mut yr) = (pad_range(x0, x1), pad_range(y0, y1));
            let pw = cw.saturating_sub(Y_LABEL_AREA + 2 * MARGIN).max(10) as f64;
            let ph = ch
                .saturating_sub(X_LABEL_AREA + 2 * MARGIN + caption_height(&title))
                .max(10) as f64;
            if panel.equal_aspect {
                let upp = ((xr.1 - xr.0) / pw).max((yr.1 - yr.0) / ph);
                let (cx, cy) = (0.5 * (xr.0 + xr.1), 0.5 * (yr.0 + yr.1));
                xr = (cx - 0.5 * upp * pw, cx + 0.5 * upp * pw);
                yr = (cy - 0.5 * upp * ph, cy + 0.5 * upp * ph);
            }
            if ![xr.0, xr.1, yr.0, yr.1, xr.1 - xr.0, yr.1 - yr.0]
                .iter()
                .all(|v| v.is_finite())
            {
                return Err(ReportError::RangeOverflow { what: pname });
            }
            let runs: Vec<&[Point]> = series
                .iter()
                .flat_map(|s| s.runs.iter().map(Vec::as_slice))
                .collect();
            let mpts: Vec<Point> = markers.iter().map(|m| m.at).collect();
            let labels: Vec<&str> = panel
                .series
                .iter()
                .map(|s| s.label.as_str())
                .chain(markers.iter().map(|m| m.label.as_str()))
                .collect();
            let data = LegendData {
                runs: &runs,
                markers: &mpts,
                labels: &labels,
                avoid_upper_left: false,
            };
            let placed = place_legend(&data, xr, yr, (pw, ph), panel.equal_aspect);
            out.push(PreparedPanel {
                src: panel,
                title,
                series,
                markers,
                x: placed.x,
                y: placed.y,
                legend: placed.position,
            });
        }
        Ok(out)
    }
}

fn draw_figure<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    spec: &FigureSpec,
    panels: &[PreparedPanel<'_>],
) -> Result<()> {
    root.fill(&WHITE).map_err(draw_err)?;
    let area = if panels.len() > 1 && !spec.title.is_empty() {
        root.titled(&spec.title, ("sans-serif", 20).into_font().color(&BLACK))
            .map_err(draw_err)?
    } else {
        root.clone()
    };
    let cells = match spec.layout {
        PanelLayout::Columns => area.split_evenly((1, panels.len())),
        PanelLayout::Rows => area.split_evenly((panels.len(), 1)),
    };
    for (cell, p) in cells.iter().zip(panels) {
        draw_panel(cell, p)?;
    }
    root.present().map_err(draw_err)?;
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &PreparedPanel<'_>,
) -> Result<()> {
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA);
    if !p.title.is_empty() {
        builder.caption(&p.title, ("sans-serif", 18).into_font().color(&BLACK));
    }
    let mut chart = builder
        .build_cartesian_2d(p.x.0..p.x.1, p.y.0..p.y.1)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc(p.src.x_label.as_str())
        .y_desc(p.src.y_label.as_str())
        .x_labels(8)
        .y_labels(7)
        .label_style(("sans-serif", 13).into_font().color(&BLACK))
        .axis_desc_style(("sans-serif", 15).into_font().color(&BLACK))
        .bold_line_style(RGBColor(225, 225, 225))
        .light_line_style(RGBColor(245, 245, 245))
        .x_label_formatter(&|v| fmt_tick(*v))
        .y_label_formatter(&|v| fmt_tick(*v))
        .draw()
        .map_err(draw_err)?;
    for s in &p.series {
        let color: RGBColor = s.src.color.into();
        let style = color.stroke_width(2);
        let mut labelled = false;
        for run in &s.runs {
            let anno = match s.src.style {
                LineStyle::Solid => chart
                    .draw_series(LineSeries::new(run.iter().map(|&p| p.into()), style))
                    .map_err(draw_err)?,
                LineStyle::Dashed => chart
                    .draw_series(DashedLineSeries::new(
                        run.iter().map(|&p| p.into()),
                        8,
                        5,
                        style,
                    ))
                    .map_err(draw_err)?,
            };
            if !labelled {
                labelled = true;
                let dashed = s.src.style == LineStyle::Dashed;
                anno.label(s.src.label.as_str()).legend(move |(x, y)| {
                    if dashed {
                        PathElement::new(vec![(x, y), (x + 7, y)], style)
                    } else {
                        PathElement::new(vec![(x, y), (x + 18, y)], style)
                    }
                });
            }
        }
    }
    for m in &p.markers {
        let color: RGBColor = m.color.into();
        let shape = m.shape;
        let at: (f64, f64) = m.at.into();
        let anno = match shape {
            MarkerShape::Circle => chart
                .draw_series(std::iter::once(Circle::new(at, 6, color.filled())))
                .map_err(draw_err)?,
            MarkerShape::Cross => chart
                .draw_series(std::iter::once(Cross::new(at, 7, color.stroke_width(3))))
                .map_err(draw_err)?,
            MarkerShape::Triangle => chart
                .draw_series(std::iter::once(TriangleMarker::new(at, 7, color.filled())))
                .map_err(draw_err)?,
        };
        anno.label(m.label.as_str())
            .legend(move |(x, y)| -> DynElement<'static, DB, (i32, i32)> {
                match shape {
                    MarkerShape::Circle => Circle::new((x + 9, y), 5, color.filled()).into_dyn(),
                    MarkerShape::Cross => {
                        Cross::new((x + 9, y), 5, color.stroke_width(3)).into_dyn()
                    }
                    MarkerShape::Triangle => {
                        TriangleMarker::new((x + 9, y), 6, color.filled()).into_dyn()
                    }
                }
            });
    }
    chart
        .configure_series_labels()
        .position(p.legend.clone())
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font(("sans-serif", 13).into_font().color(&BLACK))
        .draw()
        .map_err(draw_err)?;
    Ok(())
}

/// Tick label: up to 4 significant digits, scientific for very small or large numbers.
pub(crate) fn fmt_tick(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || (1e-3..1e5).contains(&a) {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" {
            "0".to_string()
        } else {
            s.to_string()
        }
    } else if a < 1e-12 {
        "0".to_string()
    } else {
        format!("{v:.2e}")
    }
}

/// Encodes an 8-bit RGB buffer (`width × height × 3` bytes) as PNG.
pub(crate) fn encode_png(rgb: &[u8], width: u32, height: u32) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, width, height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Fast);
        let mut w = enc
            .write_header()
            .map_err(|e| ReportError::Encode(e.to_string()))?;
        w.write_image_data(rgb)
            .map_err(|e| ReportError::Encode(e.to_string()))?;
        w.finish().map_err(|e| ReportError::Encode(e.to_string()))?;
    }
    Ok(out)
}

/// Renders a figure to PNG bytes and SVG text (the same drawing on both backends).
///
/// Errors: invalid size or decimation setting, an empty panel or series, a non-finite point under
/// [`NonFinitePolicy::Error`], or no finite point at all under [`NonFinitePolicy::Skip`].
pub fn render(spec: &FigureSpec) -> Result<Figure> {
    font::ensure()?;
    let panels = spec.prepare()?;
    let (w, h) = (spec.width, spec.height);
    let mut rgb = vec![255u8; w as usize * h as usize * 3];
    draw_figure(
        BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area(),
        spec,
        &panels,
    )?;
    let png = encode_png(&rgb, w, h)?;
    let mut svg = String::new();
    draw_figure(
        SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area(),
        spec,
        &panels,
    )?;
    Ok(Figure {
        name: spec.name.clone(),
        title: spec.title.clone(),
        caption: spec.caption.clone(),
        width: w,
        height: h,
        png,
        svg,
    })
}

/// Renders several figures, spread over up to two threads.
pub fn render_all(specs: &[FigureSpec]) -> Result<Vec<Figure>> {
    font::ensure()?;
    if specs.len() < 2 {
        return specs.iter().map(render).collect();
    }
    let mid = specs.len().div_ceil(2);
    let (a, b) = specs.split_at(mid);
    let (ra, rb) = std::thread::scope(|s| {
        let hb = s.spawn(|| b.iter().map(render).collect::<Result<Vec<_>>>());
        let ra = a.iter().map(render).collect::<Result<Vec<_>>>();
        let rb = hb
            .join()
            .unwrap_or_else(|_| Err(ReportError::Draw("render thread panicked".to_string())));
        (ra, rb)
    });
    let mut out = ra?;
    out.extend(rb?);
    Ok(out)
}
