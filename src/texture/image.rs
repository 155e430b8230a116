//! Decoded textures with their mip levels, and the filtered lookups shading
//! makes in them.
//!
//! A [`Texture`] keeps its texels at the precision of the file they came from
//! (8-bit, 16-bit or 32-bit float) and turns them into linear light only when
//! they are read, through tables, so that an 8-bit texture costs one byte per
//! sample. Mip levels are built once, at load, by averaging in linear light.

use std::fmt;
use std::sync::LazyLock;

/// How a texture's stored values become linear light.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Encoding {
    /// Colour channels hold sRGB-encoded values (8- and 16-bit colour
    /// pictures); alpha is linear all the same.
    Srgb,
    /// Every channel holds its value as it is: data such as normal maps and
    /// roughness, and float pictures.
    Linear,
}

/// What a lookup does outside [0, 1] on one axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wrap {
    /// The texture repeats: 1.25 reads as 0.25.
    Repeat,
    /// The edge texels extend outwards: 1.25 reads as 1.
    Clamp,
    /// The texture repeats, every other copy mirrored (glTF's
    /// MIRRORED_REPEAT): 1.25 reads as 0.75.
    Mirror,
}

/// How a lookup combines texels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Filter {
    /// Bilinear between texel centres, and linear between the two nearest mip
    /// levels (trilinear).
    Bilinear,
    /// The one texel holding the point, on the nearest mip level.
    Nearest,
}

/// Texels as stored, kept at the file's precision: interleaved, `channels`
/// samples per texel, row by row from the top.
#[derive(Clone)]
enum Texels {
    U8(Vec<u8>),
    U16(Vec<u16>),
    F32(Vec<f32>),
}

impl Texels {
    fn bytes(&self) -> usize {
        match self {
            Texels::U8(v) => v.capacity(),
            Texels::U16(v) => v.capacity() * size_of::<u16>(),
            Texels::F32(v) => v.capacity() * size_of::<f32>(),
        }
    }
}

/// One mip level.
#[derive(Clone)]
struct Level {
    width: usize,
    height: usize,
    texels: Texels,
}

/// A decoded picture with its mip levels, ready for filtered lookups.
///
/// Level 0 is the picture itself; each further level is half the size of the
/// one before (rounding down, but at least 1 texel), down to 1 x 1.
#[derive(Clone)]
pub struct Texture {
    width: u32,
    height: u32,
    channels: u8,
    encoding: Encoding,
    /// How many leading channels are sRGB-encoded colour (0, 1 or 3); any
    /// after them are linear.
    srgb_channels: usize,
    levels: Vec<Level>,
}

impl fmt::Debug for Texture {
    // The texels themselves would flood any log, so only the shape is shown.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Texture")
            .field("width", &self.width)
            .field("height", &self.height)
            .field("channels", &self.channels)
            .field("encoding", &self.encoding)
            .field("levels", &self.levels.len())
            .finish()
    }
}

/// The exact sRGB decoding curve, on [0, 1].
fn srgb_to_linear(v: f64) -> f64 {
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// Linear values of the 256 8-bit sRGB codes.
static SRGB8: LazyLock<[f32; 256]> =
    LazyLock::new(|| std::array::from_fn(|i| srgb_to_linear(i as f64 / 255.0) as f32));

/// Linear values of the 65536 16-bit sRGB codes.
static SRGB16: LazyLock<Vec<f32>> = LazyLock::new(|| {
    (0..=u16::MAX)
        .map(|i| srgb_to_linear(f64::from(i) / 65535.0) as f32)
        .collect()
});

/// `steps[k]` is the linear value whose sRGB encoding lies half-way between
/// codes k and k + 1, so the number of steps at or below a value is its
/// encoding rounded to the nearest code.
fn srgb_steps(codes: u32) -> Vec<f32> {
    let top = f64::from(codes - 1);
    (0..codes - 1)
        .map(|k| srgb_to_linear((f64::from(k) + 0.5) / top) as f32)
        .collect()
}

/// Rounds linear values to sRGB codes without a power per texel: a table
/// over equal slices of [0, 1] gives the code at each slice's start, and a
/// short walk up the half-way steps finishes the count.
struct SrgbEncoder {
    steps: Vec<f32>,
    /// `starts[i]` is the code of linear `i / SLICES`.
    starts: Vec<u16>,
}

impl SrgbEncoder {
    // Fine enough that a slice spans at most one 8-bit code and about a dozen 16-bit ones.
    const SLICES: usize = 1 << 16;

    fn new(codes: u32) -> Self {
        let steps = srgb_steps(codes);
        let starts = (0..=Self::SLICES)
            .map(|i| {
                let x = (i as f64 / Self::SLICES as f64) as f32;
                steps.partition_point(|&step| step <= x) as u16
            })
            .collect();
        SrgbEncoder { steps, starts }
    }

    fn encode(&self, linear: f32) -> u16 {
        let top = self.steps.len() as u16;
        if linear.is_nan() || linear <= 0.0 {
            return 0;
        }
        if linear >= 1.0 {
            return top;
        }
        let slice = (f64::from(linear) * Self::SLICES as f64) as usize;
        let mut code = self.starts[slice.min(Self::SLICES)];
        while code < top && self.steps[usize::from(code)] <= linear {
            code += 1;
        }
        code
    }
}

static SRGB8_ENCODER: LazyLock<SrgbEncoder> = LazyLock::new(|| SrgbEncoder::new(256));
static SRGB16_ENCODER: LazyLock<SrgbEncoder> = LazyLock::new(|| SrgbEncoder::new(65536));

/// Checks a texture's shape against its number of samples.
fn check_shape(width: u32, height: u32, channels: u8, len: usize) -> Result<(), String> {
    if width == 0 || height == 0 {
        return Err(format!(
            "a texture of {width} x {height} texels has no texels: both sides must be at least 1"
        ));
    }
    if !(1..=4).contains(&channels) {
        return Err(format!(
            "a texture has 1 to 4 channels (grey, grey and alpha, RGB, RGBA), not {channels}"
        ));
    }
    let needed = (width as usize)
        .checked_mul(height as usize)
        .and_then(|n| n.checked_mul(usize::from(channels)));
    match needed {
        Some(n) if n == len => Ok(()),
        Some(n) => Err(format!(
            "a texture of {width} x {height} texels with {channels} channels needs {n} samples, \
             but {len} were given"
        )),
        None => Err(format!(
            "a texture of {width} x {height} texels with {channels} channels is too large to hold"
        )),
    }
}

/// The source rows (or columns) that destination row `i` of `dst` averages
/// from a level `src` long: two, except that the last one also takes the
/// odd one left over (and a side of 1 maps onto itself).
fn span(i: usize, dst: usize, src: usize) -> (usize, usize) {
    let start = 2 * i;
    let end = if i + 1 == dst { src } else { start + 2 };
    (start, end)
}

/// The next mip level of `src` (`sw` x `sh` texels of `CH` samples): each
/// texel the mean, in linear light, of the 2 x 2 texels above it, or of 3 on
/// an axis whose size is odd, at the last row or column, so that every
/// source texel counts.
fn downsample<T: Copy, const CH: usize>(
    src: &[T],
    sw: usize,
    sh: usize,
    decode: impl Fn(T, usize) -> f32,
    encode: impl Fn(f32, usize) -> T,
) -> (Vec<T>, usize, usize) {
    let dw = (sw / 2).max(1);
    let dh = (sh / 2).max(1);
    let mut out = Vec::with_capacity(dw * dh * CH);
    for y in 0..dh {
        let (y0, y1) = span(y, dh, sh);
        for x in 0..dw {
            let (x0, x1) = span(x, dw, sw);
            // Scaled before summing, so that huge finite floats cannot add up to infinity.
            let scale = 1.0 / ((y1 - y0) * (x1 - x0)) as f32;
            let mut mean = [0.0f32; CH];
            if x1 - x0 == 2 && y1 - y0 == 2 {
                // Nearly every box is 2 x 2; spelling it out lets it unroll.
                let upper = &src[(y0 * sw + x0) * CH..][..2 * CH];
                let lower = &src[((y0 + 1) * sw + x0) * CH..][..2 * CH];
                for c in 0..CH {
                    mean[c] = decode(upper[c], c) * scale
                        + decode(upper[CH + c], c) * scale
                        + decode(lower[c], c) * scale
                        + decode(lower[CH + c], c) * scale;
                }
            } else {
                for sy in y0..y1 {
                    let row = &src[(sy * sw + x0) * CH..(sy * sw + x1) * CH];
                    for texel in row.chunks_exact(CH) {
                        for c in 0..CH {
                            mean[c] += decode(texel[c], c) * scale;
                        }
                    }
                }
            }
            for (c, &m) in mean.iter().enumerate() {
                out.push(encode(m, c));
            }
        }
    }
    (out, dw, dh)
}

/// [`downsample`] for a channel count known only at run time.
/// An integer sample type of a texture: 8 or 16 bits.
trait Code: Copy {
    /// The top code, full scale.
    const TOP: f32;
    /// The code as an index (into the sRGB table).
    fn index(self) -> usize;
    /// The code nearest a value already scaled to 0..TOP (plus a half, so
    /// that the cast rounds; `as` saturates regardless).
    fn from_scaled(x: f32) -> Self;
    /// The encoder's code as this type (its top code is this type's top).
    fn from_encoded(code: u16) -> Self;
}

impl Code for u8 {
    const TOP: f32 = 255.0;
    fn index(self) -> usize {
        usize::from(self)
    }
    fn from_scaled(x: f32) -> Self {
        x as u8
    }
    fn from_encoded(code: u16) -> Self {
        code as u8
    }
}

impl Code for u16 {
    const TOP: f32 = 65535.0;
    fn index(self) -> usize {
        usize::from(self)
    }
    fn from_scaled(x: f32) -> Self {
        x as u16
    }
    fn from_encoded(code: u16) -> Self {
        code
    }
}

/// The next mip level of integer texels: the first `srgb_channels`
/// channels averaged in linear light through `table` and encoded back by
/// `encoder`, the others (alpha, linear data) as plain fractions of full
/// scale.
fn integer_level<T: Code>(
    src: &[T],
    w: usize,
    h: usize,
    ch: usize,
    srgb_channels: usize,
    table: &[f32],
    encoder: &SrgbEncoder,
) -> (Vec<T>, usize, usize) {
    downsample_any(
        src,
        w,
        h,
        ch,
        |q, c| {
            if c < srgb_channels {
                table[q.index()]
            } else {
                q.index() as f32 / T::TOP
            }
        },
        |x, c| {
            if c < srgb_channels {
                T::from_encoded(encoder.encode(x))
            } else {
                // Means of samples in [0, 1] stay there.
                T::from_scaled(x * T::TOP + 0.5)
            }
        },
    )
}

fn downsample_any<T: Copy>(
    src: &[T],
    sw: usize,
    sh: usize,
    ch: usize,
    decode: impl Fn(T, usize) -> f32,
    encode: impl Fn(f32, usize) -> T,
) -> (Vec<T>, usize, usize) {
    // Fixing the count lets the per-texel loops unroll.
    match ch {
        1 => downsample::<T, 1>(src, sw, sh, decode, encode),
        2 => downsample::<T, 2>(src, sw, sh, decode, encode),
        3 => downsample::<T, 3>(src, sw, sh, decode, encode),
        _ => downsample::<T, 4>(src, sw, sh, decode, encode),
    }
}

use crate::math::floor;

/// Where coordinate `u` falls once wrapped, kept in a small range so the
/// integer texel arithmetic below cannot overflow.
fn reduce(u: f64, wrap: Wrap) -> f64 {
    match wrap {
        // Floors rather than `rem_euclid`, which costs a library call.
        Wrap::Repeat => u - floor(u),
        Wrap::Clamp => u.clamp(0.0, 1.0),
        Wrap::Mirror => u - 2.0 * floor(0.5 * u),
    }
}

/// The texel index `i` refers to on an axis `n` texels long.
fn wrap_index(i: i64, n: usize, wrap: Wrap) -> usize {
    let n = n as i64;
    // Reduced coordinates mostly land inside already; skip the divisions then.
    if (0..n).contains(&i) {
        return i as usize;
    }
    let i = match wrap {
        Wrap::Repeat => i.rem_euclid(n),
        Wrap::Clamp => i.clamp(0, n - 1),
        Wrap::Mirror => {
            let m = i.rem_euclid(2 * n);
            if m < n { m } else { 2 * n - 1 - m }
        }
    };
    i as usize
}

/// The weighted sum of four texels of `samples` (`ch` samples each), each
/// sample made linear by `decode`; samples past `ch` are left at 0.
#[inline]
fn weigh<T: Copy>(
    samples: &[T],
    ch: usize,
    texels: [usize; 4],
    weights: [f32; 4],
    decode: impl Fn(T, usize) -> f32,
) -> [f32; 4] {
    // Fixing the count lets the per-sample loops unroll.
    match ch {
        1 => weigh_n::<T, 1>(samples, texels, weights, decode),
        2 => weigh_n::<T, 2>(samples, texels, weights, decode),
        3 => weigh_n::<T, 3>(samples, texels, weights, decode),
        _ => weigh_n::<T, 4>(samples, texels, weights, decode),
    }
}

/// [`weigh`] for texels of `CH` samples.
#[inline]
fn weigh_n<T: Copy, const CH: usize>(
    samples: &[T],
    texels: [usize; 4],
    weights: [f32; 4],
    decode: impl Fn(T, usize) -> f32,
) -> [f32; 4] {
    let mut out = [0.0f32; 4];
    for (&texel, &weight) in texels.iter().zip(&weights) {
        let start = texel * CH;
        let texel = &samples[start..start + CH];
        for c in 0..CH {
            out[c] += decode(texel[c], c) * weight;
        }
    }
    out
}

impl Texture {
    /// A texture from 8-bit samples, interleaved `channels` (1 to 4: grey,
    /// grey and alpha, RGB, RGBA) to a texel, row by row from the top.
    ///
    /// Errors for a side of 0, channels outside 1..=4, or a number of samples
    /// other than `width * height * channels`.
    pub fn from_u8(
        width: u32,
        height: u32,
        channels: u8,
        samples: Vec<u8>,
        encoding: Encoding,
    ) -> Result<Texture, String> {
        check_shape(width, height, channels, samples.len())?;
        Ok(Self::build(
            width,
            height,
            channels,
            Texels::U8(samples),
            encoding,
        ))
    }

    /// A texture from 16-bit samples, laid out as for [`Texture::from_u8`],
    /// with the same errors. The 16 bits are kept, mip levels included.
    pub fn from_u16(
        width: u32,
        height: u32,
        channels: u8,
        samples: Vec<u16>,
        encoding: Encoding,
    ) -> Result<Texture, String> {
        check_shape(width, height, channels, samples.len())?;
        Ok(Self::build(
            width,
            height,
            channels,
            Texels::U16(samples),
            encoding,
        ))
    }

    /// A texture from float samples, laid out as for [`Texture::from_u8`].
    ///
    /// Floats are held linear: with [`Encoding::Srgb`] the colour channels
    /// are decoded once here, and the texture reports [`Encoding::Linear`].
    /// Errors as [`Texture::from_u8`] does, and for a sample that is not a
    /// finite number.
    pub fn from_f32(
        width: u32,
        height: u32,
        channels: u8,
        mut samples: Vec<f32>,
        encoding: Encoding,
    ) -> Result<Texture, String> {
        check_shape(width, height, channels, samples.len())?;
        if let Some(i) = samples.iter().position(|v| !v.is_finite()) {
            let ch = usize::from(channels);
            let texel = i / ch;
            return Err(format!(
                "sample {} of texel ({}, {}) is {}, not a finite number",
                i % ch,
                texel % width as usize,
                texel / width as usize,
                samples[i]
            ));
        }
        if encoding == Encoding::Srgb {
            let colour = Self::colour_channels(channels);
            for texel in samples.chunks_exact_mut(usize::from(channels)) {
                for v in &mut texel[..colour] {
                    // The curve is odd-symmetric below 0, as scRGB extends it.
                    let x = f64::from(*v);
                    *v = (srgb_to_linear(x.abs()).copysign(x)) as f32;
                }
            }
        }
        Ok(Self::build(
            width,
            height,
            channels,
            Texels::F32(samples),
            Encoding::Linear,
        ))
    }

    /// How many leading channels hold colour rather than alpha.
    fn colour_channels(channels: u8) -> usize {
        if channels <= 2 { 1 } else { 3 }
    }

    /// The texture and all its mip levels, from checked level-0 texels.
    fn build(width: u32, height: u32, channels: u8, texels: Texels, encoding: Encoding) -> Self {
        let mut texels = texels;
        // A caller's spare capacity would otherwise be held for the texture's life.
        match &mut texels {
            Texels::U8(v) => v.shrink_to_fit(),
            Texels::U16(v) => v.shrink_to_fit(),
            Texels::F32(v) => v.shrink_to_fit(),
        }
        let srgb_channels = match (&texels, encoding) {
            (Texels::F32(_), _) | (_, Encoding::Linear) => 0,
            (_, Encoding::Srgb) => Self::colour_channels(channels),
        };
        let count = (32 - width.max(height).leading_zeros()) as usize;
        let mut levels = Vec::with_capacity(count);
        levels.push(Level {
            width: width as usize,
            height: height as usize,
            texels,
        });
        let ch = usize::from(channels);
        while let Some(last) = levels.last()
            && (last.width > 1 || last.height > 1)
        {
            let (w, h) = (last.width, last.height);
            let (texels, dw, dh) = match &last.texels {
                Texels::U8(v) => {
                    let (out, dw, dh) =
                        integer_level(v, w, h, ch, srgb_channels, &SRGB8[..], &SRGB8_ENCODER);
                    (Texels::U8(out), dw, dh)
                }
                Texels::U16(v) => {
                    let (out, dw, dh) =
                        integer_level(v, w, h, ch, srgb_channels, &SRGB16[..], &SRGB16_ENCODER);
                    (Texels::U16(out), dw, dh)
                }
                Texels::F32(v) => {
                    let (out, dw, dh) = downsample_any(v, w, h, ch, |q, _| q, |x, _| x);
                    (Texels::F32(out), dw, dh)
                }
            };
            levels.push(Level {
                width: dw,
                height: dh,
                texels,
            });
        }
        Texture {
            width,
            height,
            channels,
            encoding,
            srgb_channels,
            levels,
        }
    }

    /// Width of level 0, in texels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height of level 0, in texels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Samples per texel: 1 grey, 2 grey and alpha, 3 RGB, 4 RGBA.
    pub fn channels(&self) -> u8 {
        self.channels
    }

    /// How the stored values become linear light ([`Encoding::Linear`] for
    /// float textures whatever they were made with).
    pub fn encoding(&self) -> Encoding {
        self.encoding
    }

    /// Number of mip levels, level 0 included.
    pub fn levels(&self) -> usize {
        self.levels.len()
    }

    /// Bytes held, all levels.
    pub fn memory(&self) -> usize {
        size_of::<Self>()
            + self.levels.capacity() * size_of::<Level>()
            + self.levels.iter().map(|l| l.texels.bytes()).sum::<usize>()
    }

    /// The linear RGBA value at image coordinates (s, t).
    ///
    /// `s` runs from 0 at the left edge to 1 at the right, `t` from 0 at the
    /// top edge to 1 at the bottom; texel i covers [i/w, (i+1)/w], and
    /// bilinear weights run between texel centres. `width` is the diameter of
    /// the footprint in the same units (0 for a point): the level of detail
    /// is log2(width * max(w, h)), clamped to the levels there are, and
    /// [`Filter::Bilinear`] blends the two levels either side of it.
    /// [`Filter::Nearest`] takes the texel holding (s, t) on the nearest
    /// level. `wrap` applies to s and t in turn.
    ///
    /// Grey reads as (g, g, g, 1), grey and alpha as (g, g, g, a), RGB as
    /// (r, g, b, 1). A non-finite s or t reads the top-left texel of level 0.
    pub fn lookup(&self, s: f64, t: f64, width: f64, filter: Filter, wrap: [Wrap; 2]) -> [f32; 4] {
        let base = &self.levels[0];
        if !(s.is_finite() && t.is_finite()) {
            return self.expand(self.fetch(base, 0, 0));
        }
        let last = (self.levels.len() - 1) as f64;
        let size = base.width.max(base.height) as f64;
        // `width > 0` is false for NaN too, which then reads level 0.
        let lod = if width > 0.0 {
            (width * size).log2().clamp(0.0, last)
        } else {
            0.0
        };
        let raw = match filter {
            Filter::Nearest => self.nearest(&self.levels[floor(lod + 0.5) as usize], s, t, wrap),
            Filter::Bilinear => {
                let lower = floor(lod);
                let i = lower as usize;
                let a = self.bilinear(&self.levels[i], s, t, wrap);
                let f = (lod - lower) as f32;
                match self.levels.get(i + 1) {
                    Some(next) if f > 0.0 => {
                        let b = self.bilinear(next, s, t, wrap);
                        std::array::from_fn(|c| a[c] * (1.0 - f) + b[c] * f)
                    }
                    _ => a,
                }
            }
        };
        self.expand(raw)
    }

    /// The texel holding (s, t) on one level, in linear light.
    fn nearest(&self, level: &Level, s: f64, t: f64, wrap: [Wrap; 2]) -> [f32; 4] {
        let x = floor(reduce(s, wrap[0]) * level.width as f64) as i64;
        let y = floor(reduce(t, wrap[1]) * level.height as f64) as i64;
        self.fetch(
            level,
            wrap_index(x, level.width, wrap[0]),
            wrap_index(y, level.height, wrap[1]),
        )
    }

    /// The bilinear blend, in linear light, of the four texel centres around
    /// (s, t) on one level.
    fn bilinear(&self, level: &Level, s: f64, t: f64, wrap: [Wrap; 2]) -> [f32; 4] {
        let x = reduce(s, wrap[0]) * level.width as f64 - 0.5;
        let y = reduce(t, wrap[1]) * level.height as f64 - 0.5;
        let (x0, y0) = (floor(x), floor(y));
        let (fx, fy) = ((x - x0) as f32, (y - y0) as f32);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let xa = wrap_index(x0, level.width, wrap[0]);
        let xb = wrap_index(x0 + 1, level.width, wrap[0]);
        let ya = wrap_index(y0, level.height, wrap[1]) * level.width;
        let yb = wrap_index(y0 + 1, level.height, wrap[1]) * level.width;
        // Products of (1 - f) and f give a texel back exactly at f = 0 or 1.
        let weights = [
            (1.0 - fx) * (1.0 - fy),
            fx * (1.0 - fy),
            (1.0 - fx) * fy,
            fx * fy,
        ];
        self.blend(level, [ya + xa, ya + xb, yb + xa, yb + xb], weights)
    }

    /// One texel's samples in linear light; only the first `channels` are
    /// meaningful.
    fn fetch(&self, level: &Level, x: usize, y: usize) -> [f32; 4] {
        let i = y * level.width + x;
        self.blend(level, [i; 4], [1.0, 0.0, 0.0, 0.0])
    }

    /// The weighted sum, in linear light, of four texels given by their
    /// index in the level; only the first `channels` samples are meaningful.
    fn blend(&self, level: &Level, texels: [usize; 4], weights: [f32; 4]) -> [f32; 4] {
        let ch = usize::from(self.channels);
        let srgb = self.srgb_channels;
        // One match per lookup, not per sample, on how the level is stored.
        match &level.texels {
            Texels::U8(v) => {
                let table = &*SRGB8;
                weigh(v, ch, texels, weights, |q, c| {
                    if c < srgb {
                        table[usize::from(q)]
                    } else {
                        f32::from(q) / 255.0
                    }
                })
            }
            Texels::U16(v) => {
                let table = &*SRGB16;
                weigh(v, ch, texels, weights, |q, c| {
                    if c < srgb {
                        table[usize::from(q)]
                    } else {
                        f32::from(q) / 65535.0
                    }
                })
            }
            Texels::F32(v) => weigh(v, ch, texels, weights, |q, _| q),
        }
    }

    /// Samples of `channels` channels as RGBA.
    fn expand(&self, v: [f32; 4]) -> [f32; 4] {
        match self.channels {
            1 => [v[0], v[0], v[0], 1.0],
            2 => [v[0], v[0], v[0], v[1]],
            3 => [v[0], v[1], v[2], 1.0],
            _ => v,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const POINT: f64 = 0.0;

    /// The nearest 8-bit sRGB code of a linear value.
    fn encode_srgb8(linear: f32) -> u8 {
        // The 8-bit encoder's top code is 255.
        SRGB8_ENCODER.encode(linear) as u8
    }

    /// The nearest 16-bit sRGB code of a linear value.
    fn encode_srgb16(linear: f32) -> u16 {
        SRGB16_ENCODER.encode(linear)
    }
    const REPEAT: [Wrap; 2] = [Wrap::Repeat, Wrap::Repeat];

    fn close(a: [f32; 4], b: [f32; 4], tolerance: f32) -> bool {
        a.iter().zip(&b).all(|(x, y)| (x - y).abs() <= tolerance)
    }

    fn grey_u8(width: u32, height: u32, samples: Vec<u8>, encoding: Encoding) -> Texture {
        Texture::from_u8(width, height, 1, samples, encoding).unwrap()
    }

    #[test]
    fn srgb_tables_follow_the_formula() {
        assert_eq!(SRGB8[0], 0.0);
        assert_eq!(SRGB8[255], 1.0);
        let formula = ((128.0 / 255.0 + 0.055) / 1.055f64).powf(2.4) as f32;
        assert!((SRGB8[128] - formula).abs() < 1e-7);
        assert!((SRGB8[128] - 0.2158605).abs() < 1e-6);
        // The linear segment at the bottom.
        assert!((SRGB8[10] - (10.0 / 255.0 / 12.92) as f32).abs() < 1e-9);
        assert_eq!(SRGB16[0], 0.0);
        assert_eq!(SRGB16[65535], 1.0);
        let formula = ((32768.0 / 65535.0 + 0.055) / 1.055f64).powf(2.4) as f32;
        assert!((SRGB16[32768] - formula).abs() < 1e-7);
    }

    #[test]
    fn srgb_encoding_inverts_the_tables() {
        for code in 0..=255u8 {
            assert_eq!(encode_srgb8(SRGB8[usize::from(code)]), code);
        }
        for code in 0..=u16::MAX {
            assert_eq!(encode_srgb16(SRGB16[usize::from(code)]), code);
        }
        assert_eq!(encode_srgb8(-1.0), 0);
        assert_eq!(encode_srgb8(2.0), 255);
        // Linear 0.5 encodes to 0.7354, which rounds to code 188.
        assert_eq!(encode_srgb8(0.5), 188);
    }

    #[test]
    fn bad_shapes_are_refused() {
        assert!(Texture::from_u8(0, 1, 1, vec![], Encoding::Linear).is_err());
        assert!(Texture::from_u8(1, 0, 1, vec![], Encoding::Linear).is_err());
        assert!(Texture::from_u8(2, 2, 1, vec![0; 3], Encoding::Linear).is_err());
        assert!(Texture::from_u8(1, 1, 0, vec![], Encoding::Linear).is_err());
        assert!(Texture::from_u8(1, 1, 5, vec![0; 5], Encoding::Linear).is_err());
        assert!(Texture::from_u16(2, 1, 3, vec![0; 5], Encoding::Srgb).is_err());
        assert!(Texture::from_u8(u32::MAX, u32::MAX, 4, vec![], Encoding::Linear).is_err());
        let e = Texture::from_f32(2, 1, 1, vec![0.0, f32::NAN], Encoding::Linear).unwrap_err();
        assert!(e.contains("texel (1, 0)"), "{e}");
        assert!(Texture::from_f32(1, 1, 1, vec![f32::INFINITY], Encoding::Linear).is_err());
    }

    #[test]
    fn texel_centres_read_back_exactly() {
        let values = [10u8, 100, 200, 255];
        let tex = grey_u8(2, 2, values.to_vec(), Encoding::Srgb);
        for (i, &v) in values.iter().enumerate() {
            let s = (i % 2) as f64 * 0.5 + 0.25;
            let t = (i / 2) as f64 * 0.5 + 0.25;
            let g = SRGB8[usize::from(v)];
            for filter in [Filter::Bilinear, Filter::Nearest] {
                assert_eq!(tex.lookup(s, t, POINT, filter, REPEAT), [g, g, g, 1.0]);
            }
        }
        let rgba: Vec<f32> = (0..16).map(|i| i as f32 / 16.0).collect();
        let tex = Texture::from_f32(2, 2, 4, rgba.clone(), Encoding::Linear).unwrap();
        for i in 0..4 {
            let s = (i % 2) as f64 * 0.5 + 0.25;
            let t = (i / 2) as f64 * 0.5 + 0.25;
            let want: [f32; 4] = rgba[i * 4..i * 4 + 4].try_into().unwrap();
            for filter in [Filter::Bilinear, Filter::Nearest] {
                assert_eq!(tex.lookup(s, t, POINT, filter, REPEAT), want);
            }
        }
    }

    #[test]
    fn bilinear_half_way_is_the_linear_mean() {
        let tex = grey_u8(2, 1, vec![50, 220], Encoding::Srgb);
        let mean = (SRGB8[50] + SRGB8[220]) / 2.0;
        let v = tex.lookup(0.5, 0.5, POINT, Filter::Bilinear, [Wrap::Clamp; 2]);
        assert!((v[0] - mean).abs() < 1e-6, "{v:?} against {mean}");
        let linear = grey_u8(2, 1, vec![50, 220], Encoding::Linear);
        let v = linear.lookup(0.5, 0.5, POINT, Filter::Bilinear, [Wrap::Clamp; 2]);
        assert!((v[0] - 135.0 / 255.0).abs() < 1e-6);
    }

    #[test]
    fn wrap_modes_outside_the_unit_square() {
        // Texel 0 is 0.0, texel 1 is 1.0: s = 0.25 and 0.75 are their centres.
        let tex = Texture::from_f32(2, 1, 1, vec![0.0, 1.0], Encoding::Linear).unwrap();
        let read =
            |s: f64, wrap: Wrap, filter: Filter| tex.lookup(s, 0.5, POINT, filter, [wrap; 2])[0];
        for filter in [Filter::Bilinear, Filter::Nearest] {
            assert_eq!(read(-0.25, Wrap::Repeat, filter), 1.0);
            assert_eq!(read(1.25, Wrap::Repeat, filter), 0.0);
            assert_eq!(read(-0.25, Wrap::Clamp, filter), 0.0);
            assert_eq!(read(1.25, Wrap::Clamp, filter), 1.0);
            assert_eq!(read(-0.25, Wrap::Mirror, filter), 0.0);
            assert_eq!(read(1.25, Wrap::Mirror, filter), 1.0);
            assert_eq!(read(2.25, Wrap::Mirror, filter), 0.0);
            assert_eq!(read(-1.25, Wrap::Mirror, filter), 1.0);
        }
        // Across the seam, Repeat blends the two edges; Clamp and Mirror do not.
        assert_eq!(read(0.0, Wrap::Repeat, Filter::Bilinear), 0.5);
        assert_eq!(read(0.0, Wrap::Clamp, Filter::Bilinear), 0.0);
        assert_eq!(read(1.0, Wrap::Mirror, Filter::Bilinear), 1.0);
        // Wrap applies per axis.
        let column = Texture::from_f32(1, 2, 1, vec![0.0, 1.0], Encoding::Linear).unwrap();
        let v = column.lookup(
            7.3,
            1.25,
            POINT,
            Filter::Nearest,
            [Wrap::Clamp, Wrap::Repeat],
        );
        assert_eq!(v[0], 0.0);
        let v = column.lookup(
            7.3,
            1.25,
            POINT,
            Filter::Nearest,
            [Wrap::Repeat, Wrap::Clamp],
        );
        assert_eq!(v[0], 1.0);
    }

    #[test]
    fn t_zero_is_the_top_row() {
        let tex = grey_u8(1, 2, vec![0, 255], Encoding::Linear);
        assert_eq!(tex.lookup(0.5, 0.0, POINT, Filter::Nearest, REPEAT)[0], 0.0);
        assert_eq!(
            tex.lookup(0.5, 0.99, POINT, Filter::Nearest, REPEAT)[0],
            1.0
        );
        assert_eq!(
            tex.lookup(0.5, 0.25, POINT, Filter::Bilinear, REPEAT)[0],
            0.0
        );
    }

    #[test]
    fn channels_expand_to_rgba() {
        let la = Texture::from_u8(1, 1, 2, vec![255, 51], Encoding::Srgb).unwrap();
        assert_eq!(
            la.lookup(0.5, 0.5, POINT, Filter::Bilinear, REPEAT),
            [1.0, 1.0, 1.0, 0.2]
        );
        let rgb = Texture::from_u8(1, 1, 3, vec![255, 0, 255], Encoding::Srgb).unwrap();
        assert_eq!(
            rgb.lookup(0.5, 0.5, POINT, Filter::Bilinear, REPEAT),
            [1.0, 0.0, 1.0, 1.0]
        );
        // Alpha stays linear under sRGB.
        let rgba = Texture::from_u8(1, 1, 4, vec![128, 128, 128, 128], Encoding::Srgb).unwrap();
        let v = rgba.lookup(0.5, 0.5, POINT, Filter::Nearest, REPEAT);
        assert_eq!(v, [SRGB8[128], SRGB8[128], SRGB8[128], 128.0 / 255.0]);
    }

    #[test]
    fn level_sizes_halve_down_to_one() {
        let tex = grey_u8(5, 3, vec![0; 15], Encoding::Linear);
        let sizes: Vec<_> = tex.levels.iter().map(|l| (l.width, l.height)).collect();
        assert_eq!(sizes, [(5, 3), (2, 1), (1, 1)]);
        assert_eq!(tex.levels(), 3);
        let tex = grey_u8(1, 1, vec![0], Encoding::Linear);
        assert_eq!(tex.levels(), 1);
        let tex = grey_u8(1, 8, vec![0; 8], Encoding::Linear);
        let sizes: Vec<_> = tex.levels.iter().map(|l| (l.width, l.height)).collect();
        assert_eq!(sizes, [(1, 8), (1, 4), (1, 2), (1, 1)]);
    }

    #[test]
    fn odd_sizes_count_every_texel() {
        // 3 x 1: the one texel of level 1 is the mean of all three.
        let tex = Texture::from_f32(3, 1, 1, vec![0.0, 0.0, 3.0], Encoding::Linear).unwrap();
        match &tex.levels[1].texels {
            Texels::F32(v) => assert_eq!(v, &[1.0]),
            _ => unreachable!(),
        }
        // 5 x 3: level 1 texel 1 averages columns 2..5 of all three rows.
        let samples: Vec<f32> = (0..15).map(|i| (i % 5) as f32).collect();
        let tex = Texture::from_f32(5, 3, 1, samples, Encoding::Linear).unwrap();
        match &tex.levels[1].texels {
            Texels::F32(v) => assert_eq!(v, &[0.5, 3.0]),
            _ => unreachable!(),
        }
    }

    #[test]
    fn mip_of_a_constant_is_that_constant() {
        let tex = Texture::from_u8(
            37,
            20,
            4,
            [90, 160, 30, 200].repeat(37 * 20),
            Encoding::Srgb,
        )
        .unwrap();
        for level in &tex.levels {
            match &level.texels {
                Texels::U8(v) => assert!(v.chunks(4).all(|t| t == [90, 160, 30, 200])),
                _ => unreachable!(),
            }
        }
        let tex = Texture::from_u16(9, 9, 1, vec![40000; 81], Encoding::Srgb).unwrap();
        for level in &tex.levels {
            match &level.texels {
                Texels::U16(v) => assert!(v.iter().all(|&q| q == 40000)),
                _ => unreachable!(),
            }
        }
        let tex = Texture::from_f32(6, 3, 3, vec![0.3; 54], Encoding::Linear).unwrap();
        let want = [0.3, 0.3, 0.3, 1.0];
        assert!(close(
            tex.lookup(0.4, 0.6, 1.0, Filter::Bilinear, REPEAT),
            want,
            1e-6
        ));
    }

    #[test]
    fn huge_floats_average_without_overflow() {
        let tex = Texture::from_f32(2, 2, 1, vec![f32::MAX; 4], Encoding::Linear).unwrap();
        assert_eq!(
            tex.lookup(0.5, 0.5, 1.0, Filter::Bilinear, REPEAT)[0],
            f32::MAX
        );
    }

    #[test]
    fn checkerboard_from_afar_is_the_linear_mean() {
        let n = 256u32;
        let samples = (0..n * n)
            .map(|i| {
                if (i % n + i / n).is_multiple_of(2) {
                    0
                } else {
                    255
                }
            })
            .collect();
        let tex = grey_u8(n, n, samples, Encoding::Srgb);
        assert_eq!(tex.levels(), 9);
        for filter in [Filter::Bilinear, Filter::Nearest] {
            let v = tex.lookup(0.3, 0.7, 1.0, filter, REPEAT);
            assert!((v[0] - 0.5).abs() < 0.01, "{v:?}");
            // A footprint between levels blends two that are both grey.
            let v = tex.lookup(0.3, 0.7, 0.1, filter, REPEAT);
            assert!((v[0] - 0.5).abs() < 0.01, "{v:?}");
        }
        // A point reads a texel: black or white.
        let v = tex.lookup(0.5 / 256.0, 0.5 / 256.0, POINT, Filter::Bilinear, REPEAT);
        assert_eq!(v[0], 0.0);
    }

    #[test]
    fn trilinear_blends_neighbouring_levels() {
        // Level 0 is 0 and 1 in columns, level 1 its mean 0.5.
        let tex = Texture::from_f32(2, 1, 1, vec![0.0, 1.0], Encoding::Linear).unwrap();
        let at = |width: f64| tex.lookup(0.25, 0.5, width, Filter::Bilinear, REPEAT)[0];
        assert_eq!(at(0.0), 0.0);
        assert_eq!(at(0.5), 0.0); // lod 0
        assert!((at(2f64.powf(-0.5)) - 0.25).abs() < 1e-6); // lod 0.5
        assert_eq!(at(1.0), 0.5); // lod 1, the last level
        assert_eq!(at(1e300), 0.5);
        assert_eq!(at(f64::INFINITY), 0.5);
        assert_eq!(at(f64::NAN), 0.0);
        let near = |width: f64| tex.lookup(0.25, 0.5, width, Filter::Nearest, REPEAT)[0];
        assert_eq!(near(0.7), 0.0); // lod 0.49 rounds to 0
        assert_eq!(near(0.72), 0.5); // lod 0.53 rounds to 1
    }

    #[test]
    fn fast_floor_is_floor() {
        let values = [
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            2.999999,
            -2.000001,
            1e-300,
            -1e-300,
            1e15 + 0.5,
            -1e15 - 0.5,
            4503599627370495.5,
            -4503599627370495.5,
            9e15,
            -9e15,
            1e300,
            -1e300,
            f64::MAX,
            f64::MIN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for x in values {
            assert_eq!(floor(x), x.floor(), "{x}");
        }
        assert!(floor(f64::NAN).is_nan());
    }

    #[test]
    fn odd_coordinates_do_not_panic() {
        let tex = grey_u8(3, 2, vec![7, 1, 2, 3, 4, 5], Encoding::Linear);
        let first = [7.0 / 255.0, 7.0 / 255.0, 7.0 / 255.0, 1.0];
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for filter in [Filter::Bilinear, Filter::Nearest] {
                assert_eq!(tex.lookup(bad, 0.5, 0.0, filter, REPEAT), first);
                assert_eq!(tex.lookup(0.5, bad, 0.0, filter, REPEAT), first);
            }
        }
        for wrap in [Wrap::Repeat, Wrap::Clamp, Wrap::Mirror] {
            for s in [1e300, -1e300, -1e-300, 1.0, 2.0, -0.0, f64::MAX, f64::MIN] {
                for filter in [Filter::Bilinear, Filter::Nearest] {
                    let v = tex.lookup(s, -s, 1e-3, filter, [wrap; 2]);
                    assert!(v.iter().all(|x| (0.0..=1.0).contains(x)));
                }
            }
        }
    }

    #[test]
    fn memory_is_the_texels_and_a_third() {
        let tex =
            Texture::from_u8(1024, 1024, 4, vec![0; 1024 * 1024 * 4], Encoding::Srgb).unwrap();
        let texels = 4 * 1024 * 1024;
        assert!(tex.memory() >= texels);
        assert!(tex.memory() <= texels * 4 / 3 + 1024, "{}", tex.memory());
        let wide = Texture::from_u16(8, 2, 1, vec![0; 16], Encoding::Linear).unwrap();
        // 8x2, 4x1, 2x1, 1x1 texels of two bytes.
        assert_eq!(
            wide.memory() - size_of::<Texture>() - 4 * size_of::<Level>(),
            2 * 23
        );
    }

    #[test]
    fn sixteen_bits_are_kept() {
        for encoding in [Encoding::Srgb, Encoding::Linear] {
            let tex = Texture::from_u16(2, 1, 1, vec![30000, 30001], encoding).unwrap();
            let a = tex.lookup(0.25, 0.5, POINT, Filter::Nearest, REPEAT);
            let b = tex.lookup(0.75, 0.5, POINT, Filter::Nearest, REPEAT);
            assert!(b[0] > a[0], "{encoding:?}: {a:?} {b:?}");
            // Level 1 keeps 16 bits as well.
            let tex = Texture::from_u16(2, 1, 1, vec![1000, 1002], Encoding::Linear).unwrap();
            match &tex.levels[1].texels {
                Texels::U16(v) => assert_eq!(v, &[1001]),
                _ => unreachable!(),
            }
        }
    }

    #[test]
    fn srgb_floats_are_decoded_once() {
        let tex = Texture::from_f32(1, 1, 2, vec![0.5, 0.5], Encoding::Srgb).unwrap();
        assert_eq!(tex.encoding(), Encoding::Linear);
        let v = tex.lookup(0.5, 0.5, POINT, Filter::Nearest, REPEAT);
        assert!((v[0] - srgb_to_linear(0.5) as f32).abs() < 1e-7);
        assert_eq!(v[3], 0.5);
    }
}
