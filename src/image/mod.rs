//! Rendered pictures and their files. The only place that knows gamma and file
//! encodings: `.png` (8-bit sRGB, clamped), `.exr` (linear 32-bit float, with
//! optional AOV channels) and `.ppm` (binary 8-bit sRGB).
//!
//! A frame may be a part of a picture (a [`Window`] of it, `--crop` or
//! `--tile`): an `.exr` part keeps the whole picture as its display window,
//! the part as its data window and the scene's fingerprint in its header, and
//! [`merge`] puts such parts back together into the picture a render in one
//! go makes, bit for bit.
//!
//! Files are written to a temporary file in the target folder and renamed into
//! place, so a failed write never leaves a truncated picture nor destroys an
//! existing one.

mod encode;
mod merge;
mod window;

pub use encode::{FINGERPRINT_ATTRIBUTE, ImageError, OutputFormat, save};
pub use merge::{MergeError, merge};
pub use window::Window;
// The transfer functions live with the other colour mathematics.
pub use crate::math::{linear_to_srgb, srgb_to_linear};

/// Which auxiliary outputs (AOVs) a render records besides colour.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AovSet {
    /// `N.X N.Y N.Z`: the first hit's shading normal.
    pub normal: bool,
    /// `Z`: distance to the first hit.
    pub depth: bool,
    /// `albedo.R albedo.G albedo.B`: the first hit's base colour.
    pub albedo: bool,
}

impl AovSet {
    /// The names accepted by [`AovSet::parse`].
    pub const NAMES: [&'static str; 3] = ["normal", "depth", "albedo"];

    /// Parses a comma-separated list such as `normal,depth`.
    pub fn parse(list: &str) -> Result<AovSet, String> {
        let mut set = AovSet::default();
        for name in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            match name {
                "normal" => set.normal = true,
                "depth" => set.depth = true,
                "albedo" => set.albedo = true,
                other => {
                    let hint = crate::text::closest(other, Self::NAMES)
                        .map(|s| format!(" (did you mean `{s}`?)"))
                        .unwrap_or_default();
                    return Err(format!(
                        "unknown AOV `{other}`, expected normal, depth or albedo{hint}"
                    ));
                }
            }
        }
        Ok(set)
    }

    /// Whether any AOV is asked for.
    #[must_use]
    pub fn any(&self) -> bool {
        self.normal || self.depth || self.albedo
    }
}

/// A rendered picture, or a part of one: linear RGB and the AOVs that were
/// asked for, row by row from the top-left pixel of the part.
///
/// `width` and `height` are those of `window`, the pixels held; `display` is
/// the size of the whole picture they are part of. A whole picture has
/// `window` = [`Window::full`] of `display`.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Width in pixels of what is held (the window's).
    pub width: u32,
    /// Height in pixels of what is held (the window's).
    pub height: u32,
    /// Where the pixels held sit in the whole picture (an EXR file's data
    /// window).
    pub window: Window,
    /// The whole picture's width and height (an EXR file's display window).
    pub display: (u32, u32),
    /// What the picture is made from (the scene's files and the settings,
    /// as the command line works it out), written into EXR files so that
    /// [`merge`] puts together only parts of one picture; `None` writes none.
    pub fingerprint: Option<u64>,
    /// Linear RGB per pixel.
    pub color: Vec<[f32; 3]>,
    /// World-space unit normal of the first hit, averaged over samples (0 where nothing is hit).
    pub normal: Option<Vec<[f32; 3]>>,
    /// Distance to the first hit, averaged over samples (+inf where nothing is hit).
    pub depth: Option<Vec<f32>>,
    /// Base colour of the first hit, averaged over samples (0 where nothing is hit).
    pub albedo: Option<Vec<[f32; 3]>>,
}

impl Frame {
    /// The colour of pixel `(x, y)` of those held, counted from the
    /// window's top-left corner (for a whole picture, the picture's).
    #[must_use]
    pub fn pixel(&self, x: u32, y: u32) -> [f32; 3] {
        self.color[(y * self.width + x) as usize]
    }

    /// The AOVs it holds.
    #[must_use]
    pub fn aovs(&self) -> AovSet {
        AovSet {
            normal: self.normal.is_some(),
            depth: self.depth.is_some(),
            albedo: self.albedo.is_some(),
        }
    }

    /// Whether it holds only a part of its picture.
    #[must_use]
    pub fn is_part(&self) -> bool {
        !self.window.is_full(self.display.0, self.display.1)
    }

    /// The colour as 8-bit sRGB, row by row, three bytes a pixel.
    ///
    /// Converted on all cores, a band of pixels at a time, so that no serial
    /// step follows the render.
    #[must_use]
    pub fn to_srgb8(&self) -> Vec<u8> {
        use rayon::prelude::*;
        const PIXELS_PER_BAND: usize = 16 * 1024;
        let mut bytes = vec![0; 3 * self.color.len()];
        bytes
            .par_chunks_mut(3 * PIXELS_PER_BAND)
            .zip(self.color.par_chunks(PIXELS_PER_BAND))
            .for_each(|(out, colors)| {
                for (out, rgb) in out.chunks_exact_mut(3).zip(colors) {
                    for (byte, c) in out.iter_mut().zip(rgb) {
                        *byte = encode_srgb8(f64::from(*c));
                    }
                }
            });
        bytes
    }
}

/// Linear light to the nearest 8-bit sRGB code, clamped to 0..255 (NaN becomes 0).
///
/// ```
/// use strahl::image::encode_srgb8;
/// assert_eq!((encode_srgb8(0.0), encode_srgb8(0.5), encode_srgb8(1.0)), (0, 188, 255));
/// assert_eq!((encode_srgb8(-1.0), encode_srgb8(7.0), encode_srgb8(f64::NAN)), (0, 255, 0));
/// ```
#[must_use]
pub fn encode_srgb8(c: f64) -> u8 {
    // Code k covers the linear values whose encoding rounds to k: those from
    // the decoded midpoint (k - 0.5) / 255 up. A binary search over these 255
    // boundaries is exact and avoids a power function per channel.
    static BOUNDARIES: std::sync::OnceLock<[f64; 255]> = std::sync::OnceLock::new();
    let boundaries = BOUNDARIES
        .get_or_init(|| std::array::from_fn(|i| srgb_to_linear((i as f64 + 0.5) / 255.0)));
    if c.is_nan() {
        return 0;
    }
    boundaries.partition_point(|b| *b <= c) as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_encoding_matches_the_transfer_function() {
        // Away from the rounding boundaries the table gives what the formula gives.
        for i in 0..=10_000 {
            let c = f64::from(i) / 10_000.0;
            let exact = linear_to_srgb(c) * 255.0;
            if (exact.fract() - 0.5).abs() < 1e-9 {
                continue;
            }
            assert_eq!(encode_srgb8(c), (exact + 0.5) as u8, "at {c}");
        }
    }

    #[test]
    fn frames_of_many_bands_convert_pixel_by_pixel_in_order() {
        // 301 x 173 pixels: three bands and a part, none ending on a row's end.
        let (width, height) = (301, 173);
        let color: Vec<[f32; 3]> = (0..width * height)
            .map(|i| {
                let v = |k: u32| ((i * 7 + k * 31) % 997) as f32 / 996.0;
                [v(0), v(1), v(2)]
            })
            .collect();
        let frame = Frame {
            width,
            height,
            window: Window::full(width, height).unwrap(),
            display: (width, height),
            fingerprint: None,
            color: color.clone(),
            normal: None,
            depth: None,
            albedo: None,
        };
        let expected: Vec<u8> = color
            .iter()
            .flat_map(|rgb| rgb.map(|c| encode_srgb8(f64::from(c))))
            .collect();
        assert_eq!(frame.to_srgb8(), expected);
    }
}
