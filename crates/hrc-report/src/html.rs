//! The self-contained `report.html`: no external fonts, images, scripts or links. Its only
//! scripts are the inlined 3-D viewer ([`crate::viewer`]), present when there is an arm trace.

use crate::error::{ReportError, Result};
use crate::figure::Figure;
use crate::viewer::{viewer_section, ArmTrace, VIEWER_CSS};
use base64::Engine as _;

/// Everything the HTML report shows.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReportInput {
    /// Scenario name, used as the page title.
    pub scenario_name: String,
    /// The scenario file's text (shown verbatim, escaped).
    pub scenario_toml: String,
    /// Metrics as rows, in display order (see [`metrics_from_json`]).
    pub metrics: Vec<MetricRow>,
    /// The run's outcome, e.g. `"converged"` or `"diverged"`.
    pub status: String,
    /// Warnings to list (may be empty).
    pub warnings: Vec<String>,
    /// Rendered figures, in display order (inlined as SVG).
    pub figures: Vec<Figure>,
    /// The `arm.gif` bytes, inlined as a `data:image/gif;base64` URI (optional).
    pub animation_gif: Option<Vec<u8>>,
    /// The arm's motion for the inlined 3-D viewer (optional; see [`crate::ArmTrace`] and [`crate::viewer_section`]).
    pub arm_trace: Option<ArmTrace>,
    /// Configurations side by side, shown above the metrics (optional).
    pub side_by_side: Option<SideBySide>,
}

/// One row of the report's metrics table.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct MetricRow {
    /// The metric's name, e.g. a dotted summary key (`tracking.peak_torque`).
    pub name: String,
    /// Its value, formatted with its unit when it has one (e.g. `"85.92, 27.95 N·m"`).
    pub value: String,
}

impl MetricRow {
    /// The row `name`: `value`.
    pub fn new(name: impl Into<String>, value: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            value: value.into(),
        }
    }
}

/// A table of a few configurations side by side: one column per configuration, one row per
/// quantity (values already formatted with their units).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SideBySide {
    /// What the table compares (a sentence).
    pub caption: String,
    /// The configurations' names (column headers).
    pub columns: Vec<String>,
    /// The rows.
    pub rows: Vec<SideBySideRow>,
}

/// One quantity of a [`SideBySide`] table.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SideBySideRow {
    /// The quantity.
    pub label: String,
    /// One value per column.
    pub values: Vec<String>,
}

fn side_by_side_html(t: &SideBySide, h: &mut String) {
    let e = escape_html;
    h.push_str(&format!(
        "<h2 id=\"side-by-side\">Side by side</h2>\n<p>{}</p>\n<table>\n<tr><th></th>",
        e(&t.caption)
    ));
    for c in &t.columns {
        h.push_str(&format!("<th>{}</th>", e(c)));
    }
    h.push_str("</tr>\n");
    for r in &t.rows {
        h.push_str(&format!("<tr><td>{}</td>", e(&r.label)));
        for v in &r.values {
            h.push_str(&format!("<td class=\"v\">{}</td>", e(v)));
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</table>\n");
}

/// Escapes `&`, `<`, `>`, `"` and `'` for HTML text and attribute values.
pub fn escape_html(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&#39;"),
            _ => o.push(c),
        }
    }
    o
}

/// Flattens a JSON value into [`MetricRow`]s (name `dotted.key`) for the report's metrics table: objects
/// recurse with `a.b` keys, arrays of numbers become one row (`a, b, …`), other arrays recurse with
/// `a[0]` keys, strings are shown without quotes, `null` as `none`. Numbers are rounded to four
/// significant digits ([`round_sig4`]) and get the unit their key names (`…_m` m, `…_mm` mm, `…_s`
/// s, `…_rad` rad, `peak_torque` N·m, …; [`unit_by_suffix`]). A scalar at the top level becomes one row
/// named `value`.
pub fn metrics_from_json(v: &serde_json::Value) -> Vec<MetricRow> {
    fn walk(prefix: &str, v: &serde_json::Value, out: &mut Vec<MetricRow>) {
        use serde_json::Value;
        match v {
            Value::Object(m) => {
                for (k, x) in m {
                    let key = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    walk(&key, x, out);
                }
            }
            Value::Array(a) if !a.is_empty() && a.iter().all(Value::is_number) => {
                let vals: Vec<String> = a.iter().map(number).collect();
                out.push(MetricRow::new(
                    name(prefix),
                    with_unit(prefix, vals.join(", ")),
                ));
            }
            Value::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    walk(&format!("{prefix}[{i}]"), x, out);
                }
            }
            Value::String(s) => out.push(MetricRow::new(name(prefix), s.clone())),
            Value::Null => out.push(MetricRow::new(name(prefix), "none")),
            Value::Number(_) => {
                out.push(MetricRow::new(name(prefix), with_unit(prefix, number(v))))
            }
            other => out.push(MetricRow::new(name(prefix), other.to_string())),
        }
    }
    fn number(v: &serde_json::Value) -> String {
        match (v.as_i64(), v.as_u64(), v.as_f64()) {
            (Some(i), _, _) => i.to_string(),
            (_, Some(u), _) => u.to_string(),
            (_, _, Some(x)) => round_sig4(x),
            _ => v.to_string(),
        }
    }
    fn with_unit(key: &str, text: String) -> String {
        match unit_by_suffix(key) {
            Some(u) => format!("{text} {u}"),
            None => text,
        }
    }
    fn name(p: &str) -> String {
        if p.is_empty() {
            "value".to_string()
        } else {
            p.to_string()
        }
    }
    let mut out = Vec::new();
    walk("", v, &mut out);
    out
}

/// `x` with four significant digits and no trailing zeros (`117.5`, `0.5607`, `10`); scientific
/// notation outside `[1e-3, 1e6)` (`1.235e-5`).
pub fn round_sig4(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return if x == 0.0 { "0".into() } else { x.to_string() };
    }
    let a = x.abs();
    if !(1e-3..1e6).contains(&a) {
        return format!("{x:.3e}");
    }
    let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
    let s = format!("{x:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The unit a summary key names by its last segment: a `_m`, `_mm`, `_s`, `_rad`, `_kg`, `_hz`,
/// `_j` or `_n` suffix, or a known quantity (`peak_torque` N·m, `rms_error…`/`final_error` rad,
/// `dt`/`t0`/`tf`/`duration` s). `None` when it names none.
pub fn unit_by_suffix(key: &str) -> Option<&'static str> {
    let last = key.rsplit('.').next().unwrap_or(key);
    let last = last.split('[').next().unwrap_or(last);
    let by_suffix = [
        ("_mm", "mm"),
        ("_m", "m"),
        ("_s", "s"),
        ("_rad", "rad"),
        ("_kg", "kg"),
        ("_hz", "Hz"),
        ("_j", "J"),
        ("_n", "N"),
    ];
    if let Some((_, u)) = by_suffix.iter().find(|(s, _)| last.ends_with(s)) {
        return Some(u);
    }
    match last {
        "peak_torque" => Some("N·m"),
        "dt" | "t0" | "tf" | "duration" => Some("s"),
        l if l.starts_with("rms_error") || l == "final_error" => Some("rad"),
        _ => None,
    }
}

/// Makes a standalone SVG document suitable for inlining in HTML5: drops any XML prolog and the
/// `xmlns` attributes (HTML5 puts `<svg>` in the SVG namespace by itself), so the page holds no URL.
pub fn inline_svg(svg: &str) -> String {
    let body = match svg.find("<svg") {
        Some(i) => &svg[i..],
        None => svg,
    };
    body.replace(" xmlns=\"http://www.w3.org/2000/svg\"", "")
        .replace(" xmlns:xlink=\"http://www.w3.org/1999/xlink\"", "")
}

/// A `data:` URI with base64 payload.
pub fn data_uri(mime: &str, bytes: &[u8]) -> String {
    format!(
        "data:{mime};base64,{}",
        base64::engine::general_purpose::STANDARD.encode(bytes)
    )
}

const CSS: &str = "body{font-family:'DejaVu Sans',Verdana,Arial,sans-serif;margin:2em auto;max-width:1000px;color:#222;padding:0 1em}\
h1{font-size:1.6em}h2{font-size:1.25em;border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:1.6em}\
table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:.25em .6em;text-align:left}\
th{background:#f3f3f3}td.v{font-family:monospace}pre{background:#f6f6f6;padding:1em;overflow:auto;font-size:.85em}\
figure{margin:1em 0}figcaption{font-size:.9em;color:#555}figure svg{max-width:100%;height:auto}\
.status{display:inline-block;padding:.15em .6em;border-radius:.3em;background:#e8f4e8;border:1px solid #9c9}\
.warn{background:#fff4e0;border:1px solid #e0b060;padding:.5em 1em}nav a{margin-right:1em}";

/// Builds the report page as one self-contained HTML string: status, warnings, metrics table,
/// every figure (inline SVG), the animation (GIF data URI), the 3-D viewer (inlined three.js) and
/// the scenario text.
///
/// Errors: a figure with an empty SVG ([`ReportError::Empty`]); an invalid arm trace
/// ([`ArmTrace::validate`]).
pub fn report_html(input: &ReportInput) -> Result<String> {
    let e = escape_html;
    let viewer = input.arm_trace.as_ref().map(viewer_section).transpose()?;
    let mut h = String::with_capacity(
        64 * 1024
            + input.figures.iter().map(|f| f.svg.len()).sum::<usize>()
            + input
                .animation_gif
                .as_ref()
                .map_or(0, |g| g.len() * 4 / 3 + 64)
            + viewer.as_ref().map_or(0, String::len),
    );
    let title = if input.scenario_name.is_empty() {
        "hrc report".to_string()
    } else {
        format!("hrc report: {}", input.scenario_name)
    };
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    h.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    h.push_str(&format!(
        "<title>{}</title>\n<style>{CSS}{}</style>\n</head>\n<body>\n",
        e(&title),
        if viewer.is_some() { VIEWER_CSS } else { "" }
    ));
    h.push_str(&format!("<h1>{}</h1>\n", e(&title)));
    h.push_str("<nav><a href=\"#status\">Status</a><a href=\"#metrics\">Metrics</a><a href=\"#figures\">Figures</a>");
    if viewer.is_some() {
        h.push_str("<a href=\"#viewer\">3-D viewer</a>");
    }
    if input.animation_gif.is_some() {
        h.push_str("<a href=\"#animation\">Animation</a>");
    }
    h.push_str("<a href=\"#scenario\">Scenario</a></nav>\n");
    h.push_str(&format!(
        "<h2 id=\"status\">Status</h2>\n<p><span class=\"status\">{}</span></p>\n",
        e(if input.status.is_empty() {
            "unknown"
        } else {
            &input.status
        })
    ));
    if input.warnings.is_empty() {
        h.push_str("<p>No warnings.</p>\n");
    } else {
        h.push_str("<div class=\"warn\"><strong>Warnings</strong><ul>\n");
        for w in &input.warnings {
            h.push_str(&format!("<li>{}</li>\n", e(w)));
        }
        h.push_str("</ul></div>\n");
    }
    if let Some(t) = &input.side_by_side {
        side_by_side_html(t, &mut h);
    }
    h.push_str("<h2 id=\"metrics\">Metrics</h2>\n");
    if input.metrics.is_empty() {
        h.push_str("<p>No metrics.</p>\n");
    } else {
        h.push_str("<table>\n<tr><th>metric</th><th>value</th></tr>\n");
        for MetricRow { name, value } in &input.metrics {
            h.push_str(&format!(
                "<tr><td>{}</td><td class=\"v\">{}</td></tr>\n",
                e(name),
                e(value)
            ));
        }
        h.push_str("</table>\n");
    }
    if let Some(v) = &viewer {
        h.push_str(v);
    }
    h.push_str("<h2 id=\"figures\">Figures</h2>\n");
    if input.figures.is_empty() {
        h.push_str("<p>No figures.</p>\n");
    }
    for f in &input.figures {
        if f.svg.trim().is_empty() {
            return Err(ReportError::Empty {
                what: format!("SVG of figure {}", f.name),
            });
        }
        h.push_str(&format!("<figure id=\"{}\">\n", e(&f.name)));
        h.push_str(&inline_svg(&f.svg));
        h.push_str(&format!(
            "\n<figcaption><strong>{}</strong> ({}.svg / {}.png): {}</figcaption>\n</figure>\n",
            e(&f.title),
            e(&f.name),
            e(&f.name),
            e(&f.caption)
        ));
    }
    if let Some(gif) = &input.animation_gif {
        h.push_str("<h2 id=\"animation\">Animation</h2>\n<figure>\n");
        h.push_str(&format!(
            "<img alt=\"arm following the plan\" src=\"{}\">\n",
            data_uri("image/gif", gif)
        ));
        h.push_str("<figcaption>arm.gif: the arm following the plan; red arrow: human force f_h at the tip; dashed: desired path.</figcaption>\n</figure>\n");
    }
    h.push_str(&format!(
        "<h2 id=\"scenario\">Scenario</h2>\n<pre>{}</pre>\n",
        e(&input.scenario_toml)
    ));
    h.push_str("</body>\n</html>\n");
    Ok(h)
}
