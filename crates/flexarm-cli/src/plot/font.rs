//! The font every chart uses, embedded in the binary: DejaVu Sans (from the
//! `dejavu` crate), which covers Greek letters, the minus sign and
//! superscript digits. plotters' `ab_glyph` text backend finds fonts only
//! through `register_font`; without a registered font it panics on the first
//! text it draws, so every render starts with [`ensure_registered`].

use anyhow::{Result, anyhow};
use plotters::style::{FontStyle, register_font};
use std::sync::OnceLock;

/// The family name charts ask for. Registering under the generic name also
/// makes SVG output say `sans-serif`, which any browser can honour.
pub(super) const FAMILY: &str = "sans-serif";

/// Registers DejaVu Sans (regular and bold) with plotters, once per process.
pub(super) fn ensure_registered() -> Result<()> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            let fonts = [
                (FontStyle::Normal, dejavu::sans::regular()),
                (FontStyle::Bold, dejavu::sans::bold()),
                (FontStyle::Oblique, dejavu::sans::oblique()),
                (FontStyle::Italic, dejavu::sans::oblique()),
            ];
            for (style, bytes) in fonts {
                register_font(FAMILY, style, bytes).map_err(|_| {
                    format!(
                        "the embedded DejaVu Sans font ({}) is not a valid font",
                        style.as_str()
                    )
                })?;
            }
            Ok(())
        })
        .clone()
        .map_err(|e| anyhow!(e))
}
