//! Atomic writing of a set of report files.

use crate::error::{ReportError, Result};
use crate::figure::Figure;
use crate::html::{report_html, ReportInput};
use std::fs;
use std::io::Write;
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
    let bad = name.is_empty()
        || name == "."
        || name == ".."
        || name.contains(['/', '\\', '\0'])
        || name.starts_with('.');
    if bad {
        Err(ReportError::InvalidFileName {
            name: name.to_string(),
        })
    } else {
        Ok(())
    }
}

/// Writes `files` into `dir` (created if missing) so that no half-written file ever carries a
/// final name: every file is first written and synced as `.<name>.tmp-<pid>`, and only when all
/// of them are written are they renamed into place (a rename is atomic on one file system). On
/// an error the temporary files are removed and files already renamed stay complete.
///
/// Names must be plain file names (no `/`, `\`, not starting with `.`); duplicates are an error.
pub fn write_report_files(dir: &Path, files: &[ReportFile]) -> Result<()> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| ReportError::Io { path, source }
    };
    for (i, (name, _)) in files.iter().enumerate() {
        check_name(name)?;
        if files[..i].iter().any(|(n, _)| n == name) {
            return Err(ReportError::InvalidFileName {
                name: format!("{name} (duplicate)"),
            });
        }
    }
    fs::create_dir_all(dir).map_err(io(dir))?;
    let pid = std::process::id();
    let mut temps = Vec::with_capacity(files.len());
    let result = (|| -> Result<()> {
        for (name, bytes) in files {
            let tmp = dir.join(format!(".{name}.tmp-{pid}"));
            temps.push(tmp.clone());
            let mut f = fs::File::create(&tmp).map_err(io(&tmp))?;
            f.write_all(bytes).map_err(io(&tmp))?;
            f.sync_all().map_err(io(&tmp))?;
        }
        for ((name, _), tmp) in files.iter().zip(&temps) {
            let dst = dir.join(name);
            fs::rename(tmp, &dst).map_err(io(&dst))?;
        }
        Ok(())
    })();
    if result.is_err() {
        for t in &temps {
            let _ = fs::remove_file(t);
        }
    } else if let Ok(d) = fs::File::open(dir) {
        let _ = d.sync_all();
    }
    result
}
