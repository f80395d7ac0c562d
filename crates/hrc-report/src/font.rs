//! The bundled font (DejaVu Sans, Bitstream Vera licence; see `assets/LICENSE-DejaVu.txt`).

use crate::error::{ReportError, Result};
use std::sync::OnceLock;

/// DejaVu Sans, embedded so that rendering needs no system font or font library.
pub const DEJAVU_SANS: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// Registers the bundled font with plotters as `"sans-serif"` (once per process).
pub(crate) fn ensure() -> Result<()> {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE.get_or_init(|| {
        plotters::style::register_font(
            "sans-serif",
            plotters::style::FontStyle::Normal,
            DEJAVU_SANS,
        )
        .is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(ReportError::Font)
    }
}
