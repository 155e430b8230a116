use super::Frame;
use std::io::Write;
use std::path::Path;

/// The EXR header attribute that holds a frame's fingerprint, as 16
/// lower-case hexadecimal digits; [`super::merge`] takes only parts that
/// have it, and the same.
pub const FINGERPRINT_ATTRIBUTE: &str = "strahlFingerprint";

/// The file formats a frame can be saved in, chosen by the file's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputFormat {
    /// `.png`: 8-bit sRGB, clamped.
    Png,
    /// `.exr`: linear 32-bit float, unclamped, with any AOVs.
    Exr,
    /// `.ppm`: binary portable pixmap, 8-bit sRGB.
    Ppm,
}

/// Why a picture could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ImageError {
    /// The extension names no supported format.
    #[error("{path}: unknown image format {ext:?}; use .png, .exr or .ppm")]
    UnknownFormat {
        /// The path given.
        path: String,
        /// Its extension, if any.
        ext: String,
    },
    /// AOVs were asked for a format that cannot hold them.
    #[error("{path}: AOVs can only be written to an .exr file")]
    AovsNeedExr {
        /// The path given.
        path: String,
    },
    /// The file system refused.
    #[error("{path}: {source}")]
    Io {
        /// The path being written.
        path: String,
        /// What the system said.
        source: std::io::Error,
    },
    /// An encoder failed.
    #[error("{path}: {message}")]
    Encode {
        /// The path being written.
        path: String,
        /// What the encoder said.
        message: String,
    },
}

impl OutputFormat {
    /// The format named by the path's extension (case-insensitive).
    pub fn from_path(path: &Path) -> Result<OutputFormat, ImageError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .unwrap_or_default();
        match ext.as_str() {
            "png" => Ok(OutputFormat::Png),
            "exr" => Ok(OutputFormat::Exr),
            "ppm" => Ok(OutputFormat::Ppm),
            _ => Err(ImageError::UnknownFormat {
                path: path.display().to_string(),
                ext,
            }),
        }
    }
}

/// Writes the frame to `path` in the format its extension names, atomically:
/// into a temporary file beside it, then renamed over it.
///
/// A part of a picture is written as its pixels alone to PNG and PPM; an
/// EXR file keeps the whole picture as its display window and the part as
/// its data window. An EXR file holds the frame's fingerprint, if it has
/// one, in the attribute [`FINGERPRINT_ATTRIBUTE`].
pub fn save(frame: &Frame, path: &Path) -> Result<(), ImageError> {
    let format = OutputFormat::from_path(path)?;
    let has_aovs = frame.normal.is_some() || frame.depth.is_some() || frame.albedo.is_some();
    if has_aovs && format != OutputFormat::Exr {
        return Err(ImageError::AovsNeedExr {
            path: path.display().to_string(),
        });
    }
    let shown = path.display().to_string();
    // The encoders report their own errors; keep them apart from I/O errors.
    let mut encode_error = None;
    let written = crate::atomic::write_atomically(path, |out| {
        let encoded = match format {
            OutputFormat::Png => write_png(frame, out, &shown),
            OutputFormat::Ppm => return write_ppm(frame, out),
            OutputFormat::Exr => write_exr(frame, out, &shown),
        };
        encoded.map_err(|e| {
            encode_error = Some(e);
            std::io::Error::other("encoding failed")
        })
    });
    match (written, encode_error) {
        (Ok(()), _) => Ok(()),
        (Err(_), Some(e)) => Err(e),
        (Err(source), None) => Err(ImageError::Io {
            path: shown,
            source,
        }),
    }
}

fn write_png(frame: &Frame, out: &mut impl Write, shown: &str) -> Result<(), ImageError> {
    use image::ImageEncoder;
    // Fast compression: slightly larger files for much less time in the one
    // step of a render that runs on one core.
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    PngEncoder::new_with_quality(out, CompressionType::Fast, FilterType::Adaptive)
        .write_image(
            &frame.to_srgb8(),
            frame.width,
            frame.height,
            image::ExtendedColorType::Rgb8,
        )
        .map_err(|e| ImageError::Encode {
            path: shown.to_owned(),
            message: e.to_string(),
        })
}

fn write_ppm(frame: &Frame, out: &mut impl Write) -> std::io::Result<()> {
    write!(out, "P6\n{} {}\n255\n", frame.width, frame.height)?;
    out.write_all(&frame.to_srgb8())
}

fn write_exr(
    frame: &Frame,
    out: &mut (impl Write + std::io::Seek),
    shown: &str,
) -> Result<(), ImageError> {
    use exr::prelude::*;
    let plane = |values: Vec<f32>| FlatSamples::F32(values);
    let component = |pixels: &[[f32; 3]], i: usize| plane(pixels.iter().map(|p| p[i]).collect());
    let mut channels = vec![
        AnyChannel::new("R", component(&frame.color, 0)),
        AnyChannel::new("G", component(&frame.color, 1)),
        AnyChannel::new("B", component(&frame.color, 2)),
    ];
    if let Some(n) = &frame.normal {
        channels.push(AnyChannel::new("N.X", component(n, 0)));
        channels.push(AnyChannel::new("N.Y", component(n, 1)));
        channels.push(AnyChannel::new("N.Z", component(n, 2)));
    }
    if let Some(z) = &frame.depth {
        channels.push(AnyChannel::new("Z", plane(z.clone())));
    }
    if let Some(a) = &frame.albedo {
        channels.push(AnyChannel::new("albedo.R", component(a, 0)));
        channels.push(AnyChannel::new("albedo.G", component(a, 1)));
        channels.push(AnyChannel::new("albedo.B", component(a, 2)));
    }
    let size = (frame.width as usize, frame.height as usize);
    let mut attributes = LayerAttributes::named("strahl");
    // Sides are at most `MAX_IMAGE_SIDE`, far inside `i32`.
    let corner = |x: u32| i32::try_from(x).unwrap_or(i32::MAX);
    attributes.layer_position = Vec2(corner(frame.window.x0), corner(frame.window.y0));
    // One custom attribute only: the crate keeps them in a hash map, and
    // more than one would come out in an order that differs between runs.
    if let Some(print) = frame.fingerprint {
        attributes.other.insert(
            Text::from(FINGERPRINT_ATTRIBUTE),
            AttributeValue::Text(Text::from(format!("{print:016x}").as_str())),
        );
    }
    let layer = Layer::new(
        size,
        attributes,
        Encoding::SMALL_LOSSLESS,
        AnyChannels::sort(SmallVec::from_vec(channels)),
    );
    let (width, height) = frame.display;
    let display = IntegerBounds::new(Vec2(0, 0), Vec2(width as usize, height as usize));
    Image::new(ImageAttributes::new(display), layer)
        .write()
        .to_buffered(out)
        .map_err(|e| ImageError::Encode {
            path: shown.to_owned(),
            message: e.to_string(),
        })
}
