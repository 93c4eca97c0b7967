//! Registration of the bundled DejaVu Sans font, so that no system fonts are needed.

use std::sync::OnceLock;

/// Font family name used for all text in the figures.
pub(crate) const FAMILY: &str = "sans-serif";

/// The family name of the bundled font, as the PNG and PDF renderers know it.
pub(crate) const PDF_FAMILY: &str = "DejaVu Sans";

static REGISTERED: OnceLock<bool> = OnceLock::new();

/// Registers DejaVu Sans (regular and bold) as `sans-serif` exactly once.
///
/// Returns `false` if the bundled font could not be parsed (should not happen).
pub(crate) fn ensure_registered() -> bool {
    *REGISTERED.get_or_init(|| {
        use plotters::style::{register_font, FontStyle};
        let regular = register_font(FAMILY, FontStyle::Normal, dejavu::sans::regular()).is_ok();
        let bold = register_font(FAMILY, FontStyle::Bold, dejavu::sans::bold()).is_ok();
        regular && bold
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn font_registers_and_is_idempotent() {
        assert!(ensure_registered());
        assert!(ensure_registered());
    }
}
