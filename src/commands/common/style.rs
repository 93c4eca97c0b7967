//! How figures look: the figure style from the figure options (size, font scale, title,
//! formats, resolution), and the colour of each stance dynamics in charts that compare them.

use super::error::CommandError;
use hopsim::stance::Dynamics;

/// How figures are sized and written; shared by every command that draws.
#[derive(Debug, Clone)]
pub struct FigureOptions {
    /// Figure width in mm (default: one journal column).
    pub width_mm: f64,
    /// Figure height in mm (default: the figure kind's own, grown for its title).
    pub height_mm: Option<f64>,
    /// Factor on all text sizes (1: tick labels of 8 pt; at least 0.868, for 7 pt).
    pub font_scale: f64,
    /// Draw no title or subtitle (they stay in the files' metadata).
    pub no_title: bool,
    /// Files written for each figure: a comma-separated list of png, svg and pdf.
    pub format: String,
    /// Resolution of the PNG in dots per inch.
    pub dpi: f64,
}

impl FigureOptions {
    /// The figure style, checked (an input error naming the option).
    pub fn style(&self) -> Result<hopsim::plot::Style, CommandError> {
        let formats = self
            .format
            .parse()
            .map_err(|e: String| CommandError::input(anyhow::anyhow!("--format: {e}")))?;
        let style = hopsim::plot::Style {
            width_mm: self.width_mm,
            height_mm: self.height_mm,
            font_scale: self.font_scale,
            titles: !self.no_title,
            dpi: self.dpi,
            formats,
        };
        style
            .validate()
            .map_err(|e| CommandError::input(anyhow::anyhow!(e)))?;
        Ok(style)
    }
}

/// The colour of each dynamics in charts that compare them.
/// (The colours of a qualitative palette, in the order the dynamics are declared.)
pub fn dynamics_color(d: Dynamics) -> (u8, u8, u8) {
    const PALETTE: [(u8, u8, u8); 8] = [
        (31, 119, 180),
        (255, 127, 14),
        (44, 160, 44),
        (214, 39, 40),
        (148, 103, 189),
        (140, 86, 75),
        (227, 119, 194),
        (127, 127, 127),
    ];
    let i = Dynamics::ALL.iter().position(|&x| x == d).unwrap_or(0);
    PALETTE[i % PALETTE.len()]
}
