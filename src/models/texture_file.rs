//! Texture pictures from PNG, JPEG and OpenEXR files, decoded into a
//! [`Texture`].
//!
//! The picture's size is checked against a bound from its header before any
//! samples are decoded, and every way a file can be broken ends in an
//! `Err(String)` that says so.

use crate::texture::image::{Encoding, Texture};
use image::codecs::jpeg::JpegDecoder;
use image::codecs::png::PngDecoder;
use image::{ColorType, ImageDecoder, ImageError, Limits};
use std::io::Cursor;

/// The eight bytes every PNG file starts with.
const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];
/// JPEG's start-of-image marker and the first byte of the next marker.
const JPEG_START: [u8; 3] = [0xff, 0xd8, 0xff];
/// OpenEXR's magic number.
const EXR_MAGIC: [u8; 4] = [0x76, 0x2f, 0x31, 0x01];

/// Decodes an image file's bytes into a texture.
///
/// `kind` is the file's extension or MIME type: `png`, `jpg`, `jpeg`, `exr`,
/// `image/png`, `image/jpeg` or `image/x-exr` (case and a leading dot do not
/// matter); anything else is an error naming the formats accepted.
/// `encoding` says how 8- and 16-bit samples become linear light; OpenEXR
/// files hold linear floats whatever it says. `max_pixels` bounds
/// width × height, checked from the header before any samples are decoded.
///
/// PNG and JPEG keep their channel count (grey, grey and alpha, RGB, RGBA)
/// and bit depth; palette PNGs come out as RGB or RGBA. From OpenEXR the first
/// layer's R, G, B (and A) channels are read, or else Y (and A) as grey, or
/// else its only channel as grey.
pub fn decode_texture(
    bytes: &[u8],
    kind: &str,
    encoding: Encoding,
    max_pixels: u64,
) -> Result<Texture, String> {
    decode_samples(bytes, kind, encoding, max_pixels)?.into_texture()
}

/// The samples of an image file's bytes, as [`decode_texture`] reads them,
/// not yet a texture: a caller that owns the bytes can drop them before the
/// mip-maps are built.
pub fn decode_samples(
    bytes: &[u8],
    kind: &str,
    encoding: Encoding,
    max_pixels: u64,
) -> Result<Decoded, String> {
    let lowered = kind.trim().to_ascii_lowercase();
    match lowered.trim_start_matches('.') {
        "png" | "image/png" => decode_png(bytes, encoding, max_pixels),
        "jpg" | "jpeg" | "image/jpeg" | "image/jpg" => decode_jpeg(bytes, encoding, max_pixels),
        "exr" | "image/x-exr" | "image/exr" => decode_exr(bytes, max_pixels),
        _ => Err(format!(
            "cannot read a texture picture of kind {kind:?}: the formats accepted are \
             PNG (png, image/png), JPEG (jpg, jpeg, image/jpeg) and OpenEXR (exr, image/x-exr)"
        )),
    }
}

/// Guesses a picture's kind from its first bytes, for embedded images that
/// come without a MIME type: `"png"`, `"jpeg"` or `"exr"`, or `None`.
pub fn sniff_kind(bytes: &[u8]) -> Option<&'static str> {
    if bytes.starts_with(&PNG_SIGNATURE) {
        Some("png")
    } else if bytes.starts_with(&JPEG_START) {
        Some("jpeg")
    } else if bytes.starts_with(&EXR_MAGIC) {
        Some("exr")
    } else {
        None
    }
}

/// Refuses a picture of more than `max_pixels` pixels.
fn check_pixels(width: u64, height: u64, max_pixels: u64) -> Result<(), String> {
    if width.saturating_mul(height) > max_pixels {
        return Err(format!(
            "the picture has {width} x {height} pixels, more than the {max_pixels} a texture \
             may have (--max-texture-pixels)"
        ));
    }
    Ok(())
}

/// What the `image` decoders may allocate: the decoded samples at up to 8
/// bytes a pixel, and room for their working buffers.
fn limits(max_pixels: u64) -> Limits {
    let mut limits = Limits::no_limits();
    limits.max_alloc = Some(max_pixels.saturating_mul(8).saturating_add(64 << 20));
    limits
}

/// A zeroed buffer of `len` values, or an error rather than an abort when
/// memory runs short.
fn buffer<T: Clone + Default>(len: u64, what: &str) -> Result<Vec<T>, String> {
    let too_large = || format!("the {what} picture is too large to hold in memory");
    let len = usize::try_from(len).map_err(|_| too_large())?;
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| too_large())?;
    v.resize(len, T::default());
    Ok(v)
}

/// Samples per pixel and whether they take 16 bits, for the colour types
/// the PNG and JPEG decoders give.
fn layout(color: ColorType) -> Option<(u8, bool)> {
    match color {
        ColorType::L8 => Some((1, false)),
        ColorType::La8 => Some((2, false)),
        ColorType::Rgb8 => Some((3, false)),
        ColorType::Rgba8 => Some((4, false)),
        ColorType::L16 => Some((1, true)),
        ColorType::La16 => Some((2, true)),
        ColorType::Rgb16 => Some((3, true)),
        ColorType::Rgba16 => Some((4, true)),
        _ => None,
    }
}

/// Reads the decoder's samples into a texture, the size already checked.
fn read_samples(
    decoder: impl ImageDecoder,
    what: &str,
    encoding: Encoding,
    not_readable: impl Fn(ImageError) -> String,
) -> Result<Decoded, String> {
    let (width, height) = decoder.dimensions();
    let color = decoder.color_type();
    let Some((channels, sixteen)) = layout(color) else {
        return Err(format!(
            "the {what} picture has samples of type {color:?}, which a texture cannot hold"
        ));
    };
    let mut bytes: Vec<u8> = buffer(decoder.total_bytes(), what)?;
    decoder.read_image(&mut bytes).map_err(not_readable)?;
    let samples = if sixteen {
        // The decoder gives 16-bit samples as native-endian byte pairs.
        let mut samples = Vec::new();
        samples
            .try_reserve_exact(bytes.len() / 2)
            .map_err(|_| format!("the {what} picture is too large to hold in memory"))?;
        samples.extend(
            bytes
                .chunks_exact(2)
                .map(|pair| u16::from_ne_bytes([pair[0], pair[1]])),
        );
        drop(bytes);
        Samples::U16(samples)
    } else {
        Samples::U8(bytes)
    };
    Ok(Decoded {
        width,
        height,
        channels,
        samples,
        encoding,
        what: what.to_owned(),
    })
}

/// A picture's samples as decoded, before they become a texture (whose
/// mip-maps are built then, once the file's bytes can be let go).
pub struct Decoded {
    width: u32,
    height: u32,
    channels: u8,
    samples: Samples,
    encoding: Encoding,
    what: String,
}

enum Samples {
    U8(Vec<u8>),
    U16(Vec<u16>),
    F32(Vec<f32>),
}

impl Decoded {
    /// The texture of these samples, its mip-maps built.
    pub fn into_texture(self) -> Result<Texture, String> {
        let Decoded {
            width: w,
            height: h,
            channels: c,
            encoding,
            what,
            ..
        } = self;
        match self.samples {
            Samples::U8(s) => Texture::from_u8(w, h, c, s, encoding),
            Samples::U16(s) => Texture::from_u16(w, h, c, s, encoding),
            Samples::F32(s) => Texture::from_f32(w, h, c, s, encoding),
        }
        .map_err(|e| format!("the {what} picture cannot be a texture: {e}"))
    }
}

/// A PNG file's texture.
fn decode_png(bytes: &[u8], encoding: Encoding, max_pixels: u64) -> Result<Decoded, String> {
    let not_png = |e: ImageError| format!("not a PNG picture that can be read: {e}");
    // IHDR must come first, so its size can be checked before the decoder
    // sizes any buffer by it.
    if bytes.len() >= 24 && bytes.starts_with(&PNG_SIGNATURE) && &bytes[12..16] == b"IHDR" {
        let width = u32::from_be_bytes([bytes[16], bytes[17], bytes[18], bytes[19]]);
        let height = u32::from_be_bytes([bytes[20], bytes[21], bytes[22], bytes[23]]);
        check_pixels(width.into(), height.into(), max_pixels)?;
    }
    let decoder =
        PngDecoder::with_limits(Cursor::new(bytes), limits(max_pixels)).map_err(not_png)?;
    let (width, height) = decoder.dimensions();
    check_pixels(width.into(), height.into(), max_pixels)?;
    read_samples(decoder, "PNG", encoding, not_png)
}

/// A JPEG file's texture.
fn decode_jpeg(bytes: &[u8], encoding: Encoding, max_pixels: u64) -> Result<Decoded, String> {
    let not_jpeg = |e: ImageError| format!("not a JPEG picture that can be read: {e}");
    // Reads the headers only; the samples are decoded by `read_image`.
    let mut decoder = JpegDecoder::new(Cursor::new(bytes)).map_err(not_jpeg)?;
    let (width, height) = decoder.dimensions();
    check_pixels(width.into(), height.into(), max_pixels)?;
    decoder.set_limits(limits(max_pixels)).map_err(not_jpeg)?;
    read_samples(decoder, "JPEG", encoding, not_jpeg)
}

/// An OpenEXR file's texture, from its first layer.
fn decode_exr(bytes: &[u8], max_pixels: u64) -> Result<Decoded, String> {
    use exr::prelude::FlatSamples;
    let not_exr = |e: exr::error::Error| format!("not an OpenEXR picture that can be read: {e}");

    let meta =
        exr::meta::MetaData::read_from_buffered(Cursor::new(bytes), false).map_err(not_exr)?;
    for header in &meta.headers {
        let size = header.layer_size;
        check_pixels(size.0 as u64, size.1 as u64, max_pixels)?;
    }
    let Some(first) = meta.headers.first() else {
        return Err("the OpenEXR picture has no layers".to_string());
    };
    if first.deep {
        return Err("the OpenEXR picture's first layer holds deep data, not a flat picture".into());
    }

    let layer = crate::exr_file::first_flat_layer(bytes, false)
        .map_err(not_exr)?
        .layer_data;
    let list = &layer.channel_data.list;
    let find = |name: &str| list.iter().position(|c| c.name.eq(name));
    let picked: Vec<usize> = match (find("R"), find("G"), find("B"), find("Y"), find("A")) {
        (Some(r), Some(g), Some(b), _, alpha) => [r, g, b].into_iter().chain(alpha).collect(),
        (_, _, _, Some(y), alpha) => [y].into_iter().chain(alpha).collect(),
        _ if list.len() == 1 => vec![0],
        _ => {
            let names: Vec<String> = list
                .iter()
                .map(|c| format!("{:?}", c.name.to_string()))
                .collect();
            return Err(format!(
                "the OpenEXR picture's first layer has the channels {}; a texture needs R, G \
                 and B (and perhaps A), or Y (and perhaps A), or a single channel",
                names.join(", ")
            ));
        }
    };

    let (width, height) = (layer.size.0, layer.size.1);
    let pixels = width.saturating_mul(height);
    let ch = picked.len();
    let mut samples: Vec<f32> = buffer(pixels as u64 * ch as u64, "OpenEXR")?;
    for (c, &index) in picked.iter().enumerate() {
        let channel = &list[index];
        let name = channel.name.to_string();
        if channel.sampling != exr::math::Vec2(1, 1) {
            return Err(format!(
                "the OpenEXR picture's channel {name:?} is subsampled, which a texture does not \
                 support"
            ));
        }
        if channel.sample_data.len() != pixels {
            return Err(format!(
                "the OpenEXR picture's channel {name:?} has {} samples for {width} x {height} \
                 pixels",
                channel.sample_data.len()
            ));
        }
        let slots = samples.iter_mut().skip(c).step_by(ch);
        // Matched once per channel rather than once per sample.
        match &channel.sample_data {
            FlatSamples::F16(v) => slots.zip(v).for_each(|(o, h)| *o = h.to_f32()),
            FlatSamples::F32(v) => slots.zip(v).for_each(|(o, &f)| *o = f),
            FlatSamples::U32(v) => slots.zip(v).for_each(|(o, &u)| *o = u as f32),
        }
    }
    let (Ok(w), Ok(h)) = (u32::try_from(width), u32::try_from(height)) else {
        return Err(format!(
            "the OpenEXR picture has {width} x {height} pixels, too many for a texture"
        ));
    };
    Ok(Decoded {
        width: w,
        height: h,
        channels: ch as u8,
        samples: Samples::F32(samples),
        encoding: Encoding::Linear,
        what: "OpenEXR".to_owned(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::texture::image::{Filter, Wrap};
    use image::{ExtendedColorType, ImageEncoder};

    const MANY: u64 = 1 << 26;
    const CLAMP: [Wrap; 2] = [Wrap::Clamp, Wrap::Clamp];

    /// The texel at (x, y) of a level-0 lookup.
    fn texel(tex: &Texture, x: u32, y: u32) -> [f32; 4] {
        let s = (f64::from(x) + 0.5) / f64::from(tex.width());
        let t = (f64::from(y) + 0.5) / f64::from(tex.height());
        tex.lookup(s, t, 0.0, Filter::Nearest, CLAMP)
    }

    fn srgb(v: u8) -> f32 {
        let v = f64::from(v) / 255.0;
        (if v <= 0.04045 {
            v / 12.92
        } else {
            ((v + 0.055) / 1.055).powf(2.4)
        }) as f32
    }

    fn png(data: &[u8], width: u32, height: u32, color: ExtendedColorType) -> Vec<u8> {
        let mut out = Vec::new();
        image::codecs::png::PngEncoder::new(&mut out)
            .write_image(data, width, height, color)
            .unwrap();
        out
    }

    /// A PNG chunk with its length and CRC.
    fn chunk(kind: &[u8], data: &[u8]) -> Vec<u8> {
        let mut out = (data.len() as u32).to_be_bytes().to_vec();
        out.extend_from_slice(kind);
        out.extend_from_slice(data);
        let mut crc = crc32fast::Hasher::new();
        crc.update(kind);
        crc.update(data);
        out.extend_from_slice(&crc.finalize().to_be_bytes());
        out
    }

    /// `data` as a zlib stream of one stored (uncompressed) deflate block.
    fn zlib_stored(data: &[u8]) -> Vec<u8> {
        let len = data.len() as u16;
        let mut out = vec![0x78, 0x01, 0x01];
        out.extend_from_slice(&len.to_le_bytes());
        out.extend_from_slice(&(!len).to_le_bytes());
        out.extend_from_slice(data);
        let (mut a, mut b) = (1u32, 0u32);
        for &byte in data {
            a = (a + u32::from(byte)) % 65521;
            b = (b + a) % 65521;
        }
        out.extend_from_slice(&((b << 16) | a).to_be_bytes());
        out
    }

    fn rgb_samples(width: u32, height: u32) -> Vec<u8> {
        (0..width * height * 3)
            .map(|i| (i * 37 % 256) as u8)
            .collect()
    }

    fn jpeg(width: u32, height: u32) -> Vec<u8> {
        // Smooth ramps survive lossy compression well enough to compare.
        let data: Vec<u8> = (0..height)
            .flat_map(|y| (0..width).flat_map(move |x| [(x * 8) as u8, (y * 8) as u8, 128]))
            .collect();
        let mut out = Vec::new();
        image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, 95)
            .write_image(&data, width, height, ExtendedColorType::Rgb8)
            .unwrap();
        out
    }

    fn exr(width: usize, height: usize) -> Vec<u8> {
        use exr::prelude::{Image, SpecificChannels, Vec2, WritableImage};
        let pixels =
            SpecificChannels::rgb(|p: Vec2<usize>| (p.0 as f32 * 0.25, p.1 as f32 * 2.0, -1.5f32));
        let mut out = Cursor::new(Vec::new());
        Image::from_channels((width, height), pixels)
            .write()
            .to_buffered(&mut out)
            .unwrap();
        out.into_inner()
    }

    #[test]
    fn png_rgb8_round_trips() {
        let data = rgb_samples(5, 3);
        let file = png(&data, 5, 3, ExtendedColorType::Rgb8);
        let tex = decode_texture(&file, "png", Encoding::Srgb, MANY).unwrap();
        assert_eq!((tex.width(), tex.height(), tex.channels()), (5, 3, 3));
        let data_tex = decode_texture(&file, "image/png", Encoding::Linear, MANY).unwrap();
        for y in 0..3 {
            for x in 0..5 {
                let i = ((y * 5 + x) * 3) as usize;
                let want = [srgb(data[i]), srgb(data[i + 1]), srgb(data[i + 2]), 1.0];
                let got = texel(&tex, x, y);
                assert!(got.iter().zip(&want).all(|(a, b)| (a - b).abs() < 1e-6));
                let want = [0, 1, 2].map(|c| f32::from(data[i + c]) / 255.0);
                assert_eq!(&texel(&data_tex, x, y)[..3], &want);
            }
        }
    }

    #[test]
    fn png_grey16_keeps_sixteen_bits() {
        let values: [u16; 4] = [0, 30000, 30001, 65535];
        let data: Vec<u8> = values.iter().flat_map(|v| v.to_ne_bytes()).collect();
        let file = png(&data, 2, 2, ExtendedColorType::L16);
        let tex = decode_texture(&file, "PNG", Encoding::Linear, MANY).unwrap();
        assert_eq!(tex.channels(), 1);
        for (i, &v) in values.iter().enumerate() {
            let got = texel(&tex, i as u32 % 2, i as u32 / 2);
            let g = f32::from(v) / 65535.0;
            assert_eq!(got, [g, g, g, 1.0]);
        }
        assert!(texel(&tex, 0, 1)[0] < texel(&tex, 1, 1)[0]);
    }

    #[test]
    fn png_grey_alpha_and_palette() {
        let file = png(&[10, 200, 20, 100], 2, 1, ExtendedColorType::La8);
        let tex = decode_texture(&file, "png", Encoding::Linear, MANY).unwrap();
        assert_eq!(tex.channels(), 2);
        assert_eq!(
            texel(&tex, 1, 0),
            [20.0 / 255.0, 20.0 / 255.0, 20.0 / 255.0, 100.0 / 255.0]
        );

        // 3 x 1 texels of palette entries 1, 0, 2, made by hand as no encoder writes palettes.
        let mut ihdr = 3u32.to_be_bytes().to_vec();
        ihdr.extend_from_slice(&1u32.to_be_bytes());
        ihdr.extend_from_slice(&[8, 3, 0, 0, 0]);
        let mut file = PNG_SIGNATURE.to_vec();
        file.extend(chunk(b"IHDR", &ihdr));
        file.extend(chunk(b"PLTE", &[255, 0, 0, 0, 0, 255, 0, 255, 0]));
        file.extend(chunk(b"IDAT", &zlib_stored(&[0, 1, 0, 2])));
        file.extend(chunk(b"IEND", &[]));
        let tex = decode_texture(&file, "png", Encoding::Srgb, MANY).unwrap();
        assert_eq!(tex.channels(), 3);
        assert_eq!(texel(&tex, 0, 0), [0.0, 0.0, 1.0, 1.0]);
        assert_eq!(texel(&tex, 1, 0), [1.0, 0.0, 0.0, 1.0]);
        assert_eq!(texel(&tex, 2, 0), [0.0, 1.0, 0.0, 1.0]);
    }

    #[test]
    fn jpeg_round_trips_approximately() {
        let file = jpeg(32, 16);
        for kind in ["jpg", "jpeg", "image/jpeg"] {
            let tex = decode_texture(&file, kind, Encoding::Linear, MANY).unwrap();
            assert_eq!((tex.width(), tex.height(), tex.channels()), (32, 16, 3));
            for (x, y) in [(0, 0), (5, 9), (31, 15), (17, 3)] {
                let got = texel(&tex, x, y);
                let want = [
                    (x * 8) as f32 / 255.0,
                    (y * 8) as f32 / 255.0,
                    128.0 / 255.0,
                    1.0,
                ];
                assert!(
                    got.iter().zip(&want).all(|(a, b)| (a - b).abs() < 0.04),
                    "({x}, {y}): {got:?} against {want:?}"
                );
            }
        }
        // Grey JPEGs stay one channel.
        let mut grey = Vec::new();
        image::codecs::jpeg::JpegEncoder::new_with_quality(&mut grey, 90)
            .write_image(&[100; 64], 8, 8, ExtendedColorType::L8)
            .unwrap();
        let tex = decode_texture(&grey, "jpeg", Encoding::Srgb, MANY).unwrap();
        assert_eq!(tex.channels(), 1);
        assert!((texel(&tex, 3, 3)[0] - srgb(100)).abs() < 0.01);
    }

    #[test]
    fn exr_round_trips_as_linear() {
        let file = exr(4, 3);
        // Srgb is ignored: the floats are linear already.
        let tex = decode_texture(&file, "exr", Encoding::Srgb, MANY).unwrap();
        assert_eq!((tex.width(), tex.height(), tex.channels()), (4, 3, 3));
        for y in 0..3 {
            for x in 0..4 {
                let want = [x as f32 * 0.25, y as f32 * 2.0, -1.5, 1.0];
                assert_eq!(texel(&tex, x, y), want);
            }
        }
    }

    #[test]
    fn exr_channels_are_chosen_by_name() {
        use exr::prelude::{AnyChannel, AnyChannels, FlatSamples, Image, Layer, SmallVec};
        use exr::prelude::{LayerAttributes, WritableImage};
        let write = |names: &[&str], value: f32| {
            let list: SmallVec<[AnyChannel<FlatSamples>; 4]> = names
                .iter()
                .enumerate()
                .map(|(i, &n)| AnyChannel::new(n, FlatSamples::F32(vec![value + i as f32; 2])))
                .collect();
            let layer = Layer::new(
                (2, 1),
                LayerAttributes::default(),
                exr::prelude::Encoding::FAST_LOSSLESS,
                AnyChannels::sort(list),
            );
            let mut out = Cursor::new(Vec::new());
            Image::from_layer(layer)
                .write()
                .to_buffered(&mut out)
                .unwrap();
            out.into_inner()
        };
        let tex = decode_texture(&write(&["Y", "A"], 0.5), "exr", Encoding::Linear, MANY).unwrap();
        assert_eq!(tex.channels(), 2);
        assert_eq!(texel(&tex, 0, 0), [0.5, 0.5, 0.5, 1.5]);
        let tex = decode_texture(&write(&["Z"], 3.0), "exr", Encoding::Linear, MANY).unwrap();
        assert_eq!(texel(&tex, 1, 0), [3.0, 3.0, 3.0, 1.0]);
        let tex = decode_texture(
            &write(&["R", "G", "B", "A"], 0.0),
            "exr",
            Encoding::Linear,
            MANY,
        )
        .unwrap();
        assert_eq!(texel(&tex, 1, 0), [0.0, 1.0, 2.0, 3.0]);
        let e =
            decode_texture(&write(&["U", "V"], 0.0), "exr", Encoding::Linear, MANY).unwrap_err();
        assert!(e.contains("\"U\", \"V\""), "{e}");
        let e =
            decode_texture(&write(&["Y"], f32::NAN), "exr", Encoding::Linear, MANY).unwrap_err();
        assert!(e.contains("not a finite number"), "{e}");
    }

    #[test]
    fn the_pixel_bound_is_checked_first() {
        let file = png(&rgb_samples(64, 64), 64, 64, ExtendedColorType::Rgb8);
        let e = decode_texture(&file, "png", Encoding::Srgb, 1000).unwrap_err();
        assert_eq!(
            e,
            "the picture has 64 x 64 pixels, more than the 1000 a texture may have \
             (--max-texture-pixels)"
        );
        assert!(decode_texture(&file, "png", Encoding::Srgb, 4096).is_ok());
        let e = decode_texture(&jpeg(32, 16), "jpeg", Encoding::Srgb, 511).unwrap_err();
        assert!(
            e.starts_with("the picture has 32 x 16 pixels, more than the 511"),
            "{e}"
        );
        let e = decode_texture(&exr(4, 3), "exr", Encoding::Srgb, 11).unwrap_err();
        assert!(
            e.starts_with("the picture has 4 x 3 pixels, more than the 11"),
            "{e}"
        );

        // A header claiming 100000 x 100000 pixels, and no real samples behind it.
        let mut ihdr = Vec::new();
        ihdr.extend_from_slice(&100_000u32.to_be_bytes());
        ihdr.extend_from_slice(&100_000u32.to_be_bytes());
        ihdr.extend_from_slice(&[8, 2, 0, 0, 0]);
        let mut file = PNG_SIGNATURE.to_vec();
        file.extend(chunk(b"IHDR", &ihdr));
        file.extend(chunk(b"IDAT", &[0x78, 0x9c, 0x03, 0x00]));
        file.extend(chunk(b"IEND", &[]));
        let e = decode_texture(&file, "png", Encoding::Srgb, MANY).unwrap_err();
        assert_eq!(
            e,
            format!(
                "the picture has 100000 x 100000 pixels, more than the {MANY} a texture may \
                 have (--max-texture-pixels)"
            )
        );
    }

    #[test]
    fn broken_files_are_errors_not_panics() {
        let files = [
            (
                "png",
                png(&rgb_samples(37, 21), 37, 21, ExtendedColorType::Rgb8),
            ),
            ("png", {
                let data: Vec<u8> = (0..40u32 * 9 * 8).map(|i| (i % 253) as u8).collect();
                png(&data, 40, 9, ExtendedColorType::Rgba16)
            }),
            ("jpeg", jpeg(40, 24)),
            ("exr", exr(23, 17)),
        ];
        for (kind, file) in &files {
            assert!(decode_texture(file, kind, Encoding::Srgb, MANY).is_ok());
            let e = decode_texture(&file[..1], kind, Encoding::Srgb, MANY).unwrap_err();
            assert!(e.starts_with("not a"), "{kind}: {e}");
            assert!(decode_texture(&[], kind, Encoding::Srgb, MANY).is_err());
            // Cut short at every length near the start and at many beyond.
            let step = (file.len() / 97).max(1);
            let lengths = (0..file.len().min(128)).chain((128..file.len()).step_by(step));
            for len in lengths {
                // Ok or Err are both fine; only a panic would fail the test.
                let _ = decode_texture(&file[..len], kind, Encoding::Srgb, MANY);
            }
            // Bytes flipped here and there.
            for at in (0..file.len()).step_by(step) {
                let mut broken = file.clone();
                broken[at] ^= 0x5a;
                let _ = decode_texture(&broken, kind, Encoding::Srgb, MANY);
            }
        }
        // A file of the wrong kind is an error for each decoder.
        let e = decode_texture(&files[2].1, "png", Encoding::Srgb, MANY).unwrap_err();
        assert!(e.starts_with("not a PNG picture that can be read: "), "{e}");
        let e = decode_texture(&files[0].1, "exr", Encoding::Srgb, MANY).unwrap_err();
        assert!(
            e.starts_with("not an OpenEXR picture that can be read: "),
            "{e}"
        );
        let e = decode_texture(&files[3].1, "jpeg", Encoding::Srgb, MANY).unwrap_err();
        assert!(
            e.starts_with("not a JPEG picture that can be read: "),
            "{e}"
        );
    }

    #[test]
    fn unknown_kinds_name_the_formats() {
        let e = decode_texture(b"GIF89a", "gif", Encoding::Srgb, MANY).unwrap_err();
        assert!(
            e.contains("\"gif\"") && e.contains("PNG") && e.contains("JPEG"),
            "{e}"
        );
        assert!(e.contains("OpenEXR"), "{e}");
        assert!(decode_texture(&exr(1, 1), ".EXR", Encoding::Srgb, MANY).is_ok());
    }

    #[test]
    fn kinds_are_sniffed() {
        let rgb = png(&[1, 2, 3], 1, 1, ExtendedColorType::Rgb8);
        assert_eq!(sniff_kind(&rgb), Some("png"));
        assert_eq!(sniff_kind(&jpeg(8, 8)), Some("jpeg"));
        assert_eq!(sniff_kind(&exr(2, 2)), Some("exr"));
        assert_eq!(sniff_kind(b"GIF89a"), None);
        assert_eq!(sniff_kind(&[0x89, b'P']), None);
        assert_eq!(sniff_kind(&[]), None);
        for file in [rgb, jpeg(8, 8), exr(2, 2)] {
            let kind = sniff_kind(&file).unwrap();
            assert!(decode_texture(&file, kind, Encoding::Srgb, MANY).is_ok());
        }
    }
}
