//! The report as a set of named files (written by the caller).

use crate::error::Result;
use crate::figure::Figure;
use crate::html::{report_html, ReportInput};

/// One report file: `(file name, contents)`.
pub type ReportFile = (String, Vec<u8>);

/// The report's files as `(file name, bytes)`: `<fig>.png` and `<fig>.svg` for every figure,
/// `arm.gif` when there is an animation, and `report.html`.
pub fn report_files(input: &ReportInput) -> Result<Vec<ReportFile>> {
    let mut out = figure_files(&input.figures);
    if let Some(g) = &input.animation_gif {
        out.push(("arm.gif".to_string(), g.clone()));
    }
    out.push(("report.html".to_string(), report_html(input)?.into_bytes()));
    Ok(out)
}

/// `<name>.png` and `<name>.svg` for each figure.
pub fn figure_files(figures: &[Figure]) -> Vec<ReportFile> {
    figures
        .iter()
        .flat_map(|f| {
            [
                (format!("{}.png", f.name), f.png.clone()),
                (format!("{}.svg", f.name), f.svg.clone().into_bytes()),
            ]
        })
        .collect()
}
