//! The report as a set of named files (written by the caller).

use crate::error::Result;
use crate::figure::Figure;
use crate::html::{report_html, ReportInput};

/// One report file, written by the caller into the output folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReportFile {
    /// File name relative to the output folder, e.g. `fig1_xy.png` or `report.html`.
    pub name: String,
    /// The file's contents, exactly as they are to be written.
    pub bytes: Vec<u8>,
}

impl ReportFile {
    /// A file named `name` holding `bytes`.
    pub fn new(name: impl Into<String>, bytes: Vec<u8>) -> Self {
        Self {
            name: name.into(),
            bytes,
        }
    }
}

/// The report's files: `<fig>.png` and `<fig>.svg` for every figure,
/// `arm.gif` when there is an animation, and `report.html`.
pub fn report_files(input: &ReportInput) -> Result<Vec<ReportFile>> {
    let mut out = figure_files(&input.figures);
    if let Some(g) = &input.animation_gif {
        out.push(ReportFile::new("arm.gif", g.clone()));
    }
    out.push(ReportFile::new(
        "report.html",
        report_html(input)?.into_bytes(),
    ));
    Ok(out)
}

/// `<name>.png` and `<name>.svg` for each figure.
pub fn figure_files(figures: &[Figure]) -> Vec<ReportFile> {
    figures
        .iter()
        .flat_map(|f| {
            [
                ReportFile::new(format!("{}.png", f.name), f.png.clone()),
                ReportFile::new(format!("{}.svg", f.name), f.svg.clone().into_bytes()),
            ]
        })
        .collect()
}
