//! Atomic writing of a set of report files.

use crate::error::{ReportError, Result};
use crate::figure::Figure;
use crate::html::{report_html, ReportInput};
use std::path::Path;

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

fn check_name(name: &str) -> Result<()> {
    hrc_io::check_file_name(name).map_err(|_| ReportError::InvalidFileName {
        name: name.to_string(),
    })
}

/// Writes `files` into `dir` (created if missing) as one result set through [`hrc_io::Staged`]:
/// staged under unique names, renamed into place together under the folder's lock, replacing the
/// folder's previous result set (see `hrc_io`). On an error the staging files are removed.
///
/// Names must be plain file names (no `/`, `\`, not starting with `.`); duplicates are an error.
pub fn write_report_files(dir: &Path, files: &[ReportFile]) -> Result<()> {
    for (i, (name, _)) in files.iter().enumerate() {
        check_name(name)?;
        if files[..i].iter().any(|(n, _)| n == name) {
            return Err(ReportError::InvalidFileName {
                name: format!("{name} (duplicate)"),
            });
        }
    }
    let io = |source| ReportError::Io {
        path: dir.to_path_buf(),
        source,
    };
    let mut staged = hrc_io::Staged::new(dir).map_err(io)?;
    for (name, bytes) in files {
        staged.write(name, bytes).map_err(io)?;
    }
    staged.commit().map_err(io)?;
    Ok(())
}
