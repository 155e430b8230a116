//! Pictures read as heights, for heightfields: grey PNGs of 8 or 16 bits,
//! and OpenEXR files of floats. The `image` crate decodes PNG and the `exr`
//! crate OpenEXR; this module picks the samples and checks them.

use super::{ModelError, ModelOptions, read_model};
use crate::limits::MAX_HEIGHTFIELD_SAMPLES;
use std::io::Cursor;
use std::path::Path;

/// A grid of heights read from a picture, row by row from its top:
/// `heights[j * columns + i]` is the sample in column `i` of row `j`.
#[derive(Clone, Debug, PartialEq)]
pub struct Heights {
    /// Samples per row, at least 2.
    pub columns: u32,
    /// Rows, at least 2.
    pub rows: u32,
    /// The heights, each finite.
    pub heights: Vec<f64>,
}

/// Reads the heights of a `.png` or `.exr` file with the default
/// [`ModelOptions`].
pub fn load_heights(path: &Path) -> Result<Heights, ModelError> {
    load_heights_with(path, &ModelOptions::default())
}

/// Reads the heights of a picture as `options` say (its size is bounded as
/// any model file's is).
///
/// A PNG's grey levels are its heights, as stored (not decoded as sRGB):
/// 8-bit levels over 255 and 16-bit levels over 65535, so a 16-bit file
/// keeps all its steps. An alpha channel is not used. A colour PNG is read
/// only if every pixel is grey (red, green and blue equal, as some programs
/// save grey pictures); any other colour is refused, since no one rule turns
/// colours into heights.
///
/// An OpenEXR file's heights are the samples of its channel `Y`, else `R`,
/// else its only channel, in its first layer, as stored: not clamped, so
/// they may lie outside 0..1 (but must be finite).
///
/// Either must have at least 2 × 2 samples and at most
/// [`MAX_HEIGHTFIELD_SAMPLES`].
pub fn load_heights_with(path: &Path, options: &ModelOptions) -> Result<Heights, ModelError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    let fail = |message: String| ModelError::new(path, None, message);
    let read = match ext.as_str() {
        "png" => png_heights,
        "exr" => exr_heights,
        _ => {
            return Err(fail(format!(
                "unknown height picture format {ext:?}: expected .png or .exr"
            )));
        }
    };
    let bytes = read_model(path, options)?;
    read(&bytes).map_err(fail)
}

/// Checks a picture's size before its samples are decoded.
fn check_size(columns: u64, rows: u64) -> Result<(), String> {
    if columns < 2 || rows < 2 {
        return Err(format!(
            "a heightfield needs at least 2 x 2 samples, and this picture has {columns} x {rows}"
        ));
    }
    if columns.saturating_mul(rows) > MAX_HEIGHTFIELD_SAMPLES {
        return Err(format!(
            "the picture has {columns} x {rows} samples, more than the {MAX_HEIGHTFIELD_SAMPLES} \
             a heightfield may have"
        ));
    }
    Ok(())
}

fn png_heights(bytes: &[u8]) -> Result<Heights, String> {
    use image::ImageDecoder;
    use image::codecs::png::PngDecoder;
    let not_png = |e: image::ImageError| format!("not a PNG picture that can be read: {e}");
    let mut limits = image::Limits::default();
    // The samples themselves, 16-bit RGBA at most, and room for the
    // decoder's own buffers: nothing a file can make larger.
    limits.max_alloc = Some(MAX_HEIGHTFIELD_SAMPLES * 8 + (64 << 20));
    let decoder = PngDecoder::with_limits(Cursor::new(bytes), limits).map_err(not_png)?;
    let (columns, rows) = decoder.dimensions();
    check_size(u64::from(columns), u64::from(rows))?;
    let colour = decoder.color_type();
    // `usize` holds it: the size was checked.
    let mut buf = vec![0u8; decoder.total_bytes() as usize];
    decoder.read_image(&mut buf).map_err(not_png)?;
    // The picture's samples as numbers, and how many make a pixel.
    let (samples, channels, top): (Vec<u16>, usize, f64) =
        match colour.bytes_per_pixel() / colour.channel_count() {
            1 => (
                buf.iter().map(|&b| u16::from(b)).collect(),
                usize::from(colour.channel_count()),
                255.0,
            ),
            2 => (
                buf.chunks_exact(2)
                    .map(|b| u16::from_ne_bytes([b[0], b[1]]))
                    .collect(),
                usize::from(colour.channel_count()),
                65535.0,
            ),
            _ => {
                return Err(format!(
                    "its samples ({colour:?}) are not 8- or 16-bit levels"
                ));
            }
        };
    let pixels = samples.chunks_exact(channels);
    if colour.has_color()
        && let Some(k) = pixels.clone().position(|p| p[0] != p[1] || p[1] != p[2])
    {
        let (i, j) = (k % columns as usize, k / columns as usize);
        return Err(format!(
            "it is a colour picture (pixel {i}, {j} is not grey); a heightfield takes grey \
             levels, so save it in greyscale"
        ));
    }
    Ok(Heights {
        columns,
        rows,
        heights: pixels.map(|p| f64::from(p[0]) / top).collect(),
    })
}

fn exr_heights(bytes: &[u8]) -> Result<Heights, String> {
    let not_exr = |e: exr::error::Error| format!("not an OpenEXR picture that can be read: {e}");
    // Every layer's size before any samples are read: the reader takes the
    // first layer, and sizes its buffers from the header.
    let meta =
        exr::meta::MetaData::read_from_buffered(Cursor::new(bytes), false).map_err(not_exr)?;
    for header in meta.headers.iter() {
        let size = header.layer_size;
        check_size(size.0 as u64, size.1 as u64)?;
    }
    let image = crate::exr_file::first_flat_layer(bytes, false).map_err(not_exr)?;
    let layer = &image.layer_data;
    let list = &layer.channel_data.list;
    let named = |name: &str| list.iter().find(|c| c.name.eq(name));
    let channel = named("Y")
        .or_else(|| named("R"))
        .or(if list.len() == 1 { list.first() } else { None })
        .ok_or_else(|| {
            let names: Vec<String> = list.iter().map(|c| format!("`{}`", c.name)).collect();
            format!(
                "it has no channel `Y` or `R` to take heights from, only {}",
                names.join(", ")
            )
        })?;
    if channel.sampling != exr::math::Vec2(1, 1) {
        return Err(format!(
            "its channel `{}` is subsampled; a heightfield needs a sample at every pixel",
            channel.name
        ));
    }
    let (columns, rows) = (layer.size.0, layer.size.1);
    check_size(columns as u64, rows as u64)?;
    let heights: Vec<f64> = channel.sample_data.values_as_f32().map(f64::from).collect();
    if let Some(k) = heights.iter().position(|h| !h.is_finite()) {
        return Err(format!(
            "the sample at pixel {}, {} of channel `{}` is not a finite number",
            k % columns,
            k / columns,
            channel.name
        ));
    }
    Ok(Heights {
        // Both fit: their product was checked.
        columns: columns as u32,
        rows: rows as u32,
        heights,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn png(width: u32, height: u32, colour: image::ExtendedColorType, data: &[u8]) -> Vec<u8> {
        use image::ImageEncoder;
        let mut out = Vec::new();
        image::codecs::png::PngEncoder::new(&mut out)
            .write_image(data, width, height, colour)
            .unwrap();
        out
    }

    #[test]
    fn grey_levels_of_8_and_16_bits() {
        let eight = png(2, 2, image::ExtendedColorType::L8, &[0, 51, 255, 1]);
        let h = png_heights(&eight).unwrap();
        assert_eq!((h.columns, h.rows), (2, 2));
        assert_eq!(h.heights, [0.0, 0.2, 1.0, 1.0 / 255.0]);
        // 16-bit samples, native endian for the encoder.
        let levels: [u16; 4] = [0, 1, 65534, 65535];
        let data: Vec<u8> = levels.iter().flat_map(|v| v.to_ne_bytes()).collect();
        let sixteen = png(2, 2, image::ExtendedColorType::L16, &data);
        let h = png_heights(&sixteen).unwrap();
        assert_eq!(h.heights, [0.0, 1.0 / 65535.0, 65534.0 / 65535.0, 1.0]);
    }

    #[test]
    fn grey_in_colour_is_grey_and_colour_is_refused() {
        let grey = png(
            2,
            2,
            image::ExtendedColorType::Rgba8,
            &[9, 9, 9, 0, 0, 0, 0, 255, 255, 255, 255, 7, 51, 51, 51, 1],
        );
        let h = png_heights(&grey).unwrap();
        assert_eq!(h.heights, [9.0 / 255.0, 0.0, 1.0, 0.2]);
        let colour = png(
            2,
            2,
            image::ExtendedColorType::Rgb8,
            &[9, 9, 9, 0, 0, 0, 1, 2, 3, 4, 4, 4],
        );
        let e = png_heights(&colour).unwrap_err();
        assert!(e.contains("colour picture (pixel 0, 1 is not grey)"), "{e}");
    }

    #[test]
    fn too_small_too_large_and_not_pictures() {
        let line = png(5, 1, image::ExtendedColorType::L8, &[0; 5]);
        let e = png_heights(&line).unwrap_err();
        assert!(e.contains("at least 2 x 2 samples"), "{e}");
        assert!(
            check_size(4096, 1025)
                .unwrap_err()
                .contains("more than the 4194304")
        );
        assert!(check_size(2048, 2048).is_ok());
        let e = png_heights(b"P6 2 2 255 not a png").unwrap_err();
        assert!(e.starts_with("not a PNG picture"), "{e}");
        let e = exr_heights(b"\x89PNG").unwrap_err();
        assert!(e.starts_with("not an OpenEXR picture"), "{e}");
    }

    #[test]
    fn exr_heights_are_taken_as_stored() {
        use exr::prelude::*;
        let (w, h) = (3usize, 2usize);
        let values = [-0.5f32, 0.0, 0.25, 1.0, 2.5, 1e-3];
        let channels = AnyChannels::sort(SmallVec::from_vec(vec![
            AnyChannel::new("R", FlatSamples::F32(vec![7.0; 6])),
            AnyChannel::new("Y", FlatSamples::F32(values.to_vec())),
        ]));
        let layer = Layer::new(
            (w, h),
            LayerAttributes::named("heights"),
            Encoding::FAST_LOSSLESS,
            channels,
        );
        let mut bytes = Cursor::new(Vec::new());
        Image::from_layer(layer)
            .write()
            .to_buffered(&mut bytes)
            .unwrap();
        let read = exr_heights(bytes.get_ref()).unwrap();
        assert_eq!((read.columns, read.rows), (3, 2));
        let want: Vec<f64> = values.iter().map(|&v| f64::from(v)).collect();
        assert_eq!(read.heights, want);
    }
}
