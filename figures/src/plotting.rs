//! What every PNG figure of swarm shares: the bundled font, the PNG encoder and the error
//! a figure fails with. plotters draws into an RGB buffer that `png` encodes; text is set
//! in the bundled DejaVu Sans, so no system font is needed. Used by the sweep's heat maps
//! (`sweep/plot.rs`) and the figures of `swarm report` (`figures/`).

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::style::FontStyle;

/// The font family every figure names; [`register_font`] makes it DejaVu Sans.
pub const FONT: &str = "sans-serif";

/// A figure could not be written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// plotters failed to draw.
    #[error("cannot draw {}: {message}", path.display())]
    Draw { path: PathBuf, message: String },
    /// The image could not be encoded or written.
    #[error("cannot write {}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: png::EncodingError,
    },
}

/// An RGB image of `width` × `height` pixels, white, for plotters' `BitMapBackend`.
pub fn canvas(width: u32, height: u32) -> Vec<u8> {
    vec![255; (width * height * 3) as usize]
}

/// Draws a `width` × `height` figure with `draw` (into [`canvas`] pixels) and writes it to
/// `path` as a PNG.
pub fn draw_png(
    path: &Path,
    (width, height): (u32, u32),
    draw: impl FnOnce(&mut [u8]) -> Result<(), String>,
) -> Result<(), PlotError> {
    register_font();
    let mut pixels = canvas(width, height);
    draw(&mut pixels).map_err(|message| PlotError::Draw {
        path: path.to_owned(),
        message,
    })?;
    write_png(path, &pixels, (width, height)).map_err(|source| PlotError::Write {
        path: path.to_owned(),
        source,
    })
}

/// Makes the bundled DejaVu Sans the [`FONT`] of every figure.
pub fn register_font() {
    static FONT_REGISTERED: Once = Once::new();
    FONT_REGISTERED.call_once(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
            .unwrap_or_else(|_| panic!("the bundled DejaVu Sans is a valid font"));
    });
}

/// Writes RGB `pixels` of `width` × `height` as a PNG file.
pub fn write_png(
    path: &Path,
    pixels: &[u8],
    (width, height): (u32, u32),
) -> Result<(), png::EncodingError> {
    let file = std::io::BufWriter::new(std::fs::File::create(path)?);
    let mut encoder = png::Encoder::new(file, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.write_header()?.write_image_data(pixels)
}

/// A plotters error as the message of [`PlotError::Draw`].
pub fn message(error: impl std::fmt::Display) -> String {
    error.to_string()
}

/// A file a report or a sweep writes could not be written, or one of its figures drawn.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error("cannot write {}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error(transparent)]
    Plot(#[from] PlotError),
}
