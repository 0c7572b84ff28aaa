//! The TrueType font for figure text: plotters' `ab_glyph` renderer needs font bytes,
//! which we load from the system (no fontconfig needed): `BALANCE_FONT`, else the first
//! of the usual DejaVu / Liberation paths.

use crate::ReportError;
use plotters::style::FontStyle;

const CANDIDATES: [&str; 5] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/Library/Fonts/Arial.ttf",
];

/// Registers the font as `sans-serif`; an error names every path tried.
pub fn register() -> Result<(), ReportError> {
    let env = std::env::var("BALANCE_FONT").ok();
    let paths: Vec<String> = env
        .iter()
        .cloned()
        .chain(CANDIDATES.iter().map(|s| s.to_string()))
        .collect();
    for p in &paths {
        if let Ok(bytes) = std::fs::read(p) {
            let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
            if plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok() {
                return Ok(());
            }
        }
    }
    Err(ReportError::NoFont(paths.join(", ")))
}
