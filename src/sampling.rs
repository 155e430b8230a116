//! Deterministic sample positions: each is a pure function of the pixel, the
//! sample index and a named dimension, never of a global or entropy-seeded
//! random state, so a picture is bit-identical for any number of threads and
//! any order of work.
//!
//! Every random number a camera sample draws comes from its [`PixelSample`],
//! by [`Dimension`]: the pixel position, and for what needs more (a lens, an
//! area light, motion) dimensions of their own, so that adding one changes no
//! number another draws.

/// Mixes the bits of `x` thoroughly (the finaliser of SplitMix64).
#[must_use]
#[inline]
pub fn mix(mut x: u64) -> u64 {
    x ^= x >> 30;
    x = x.wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x ^= x >> 27;
    x = x.wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^ (x >> 31)
}

/// A hash of a pixel, a sample and a dimension.
#[must_use]
#[inline]
fn hash(x: u32, y: u32, sample: u32, dimension: u32) -> u64 {
    let key =
        (u64::from(x) << 32 | u64::from(y)) ^ mix(u64::from(sample) << 8 | u64::from(dimension));
    mix(key.wrapping_add(0x9e37_79b9_7f4a_7c15))
}

/// A number in [0, 1) from the top 53 bits of a hash.
#[must_use]
#[inline]
fn unit(h: u64) -> f64 {
    (h >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// What a random number of a camera sample is for. The pixel position's two
/// dimensions are drawn as they always were; each other dimension draws
/// numbers no other does.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum Dimension {
    /// The horizontal position in the pixel.
    PixelX = 0,
    /// The vertical position in the pixel.
    PixelY = 1,
    /// The first coordinate on the lens.
    LensU = 2,
    /// The second coordinate on the lens.
    LensV = 3,
    /// The first coordinate on a light's surface.
    LightU = 4,
    /// The second coordinate on a light's surface.
    LightV = 5,
    /// The time within the frame's shutter interval.
    Time = 6,
}

/// One camera sample: sample `index` of `count` in pixel `(x, y)`, the source
/// of every random number the sample's rays draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PixelSample {
    /// The pixel's column, from the left.
    pub x: u32,
    /// The pixel's row, from the top.
    pub y: u32,
    /// Which of the pixel's samples this is.
    pub index: u32,
    /// How many samples the pixel takes.
    pub count: u32,
}

impl PixelSample {
    /// Where in its pixel the sample lies ([`pixel_offset`]).
    #[must_use]
    #[inline]
    pub fn pixel_offset(&self) -> (f64, f64) {
        pixel_offset(self.x, self.y, self.index, self.count)
    }

    /// A number in [0, 1) for `dimension`, the `stream`-th of its kind in
    /// this sample (a light's cell, say): the same for the same arguments,
    /// unrelated for any other.
    ///
    /// ```
    /// use strahl::sampling::{Dimension, PixelSample};
    /// let s = PixelSample { x: 3, y: 4, index: 0, count: 4 };
    /// let u = s.unit(Dimension::LightU, 7);
    /// assert!((0.0..1.0).contains(&u));
    /// assert_eq!(u, s.unit(Dimension::LightU, 7));
    /// assert_ne!(u, s.unit(Dimension::LightV, 7));
    /// ```
    #[must_use]
    #[inline]
    pub fn unit(&self, dimension: Dimension, stream: u32) -> f64 {
        let base = hash(self.x, self.y, self.index, dimension as u32);
        unit(mix(base ^ mix(u64::from(stream) ^ STREAM_SALT)))
    }
}

/// Keeps stream 0 of a dimension apart from the dimension's plain hash.
const STREAM_SALT: u64 = 0x243f_6a88_85a3_08d3;

/// Where in pixel `(x, y)` sample `index` of `count` lies, as an offset in
/// [0, 1)² from the pixel's top-left corner.
///
/// One sample is the pixel centre. More are stratified: the pixel is cut into a
/// grid of about `count` cells (`rows = floor(sqrt(count))`, `cols = ceil(count /
/// rows)`), the samples take cells spread evenly over the grid, and each is
/// jittered inside its cell by a hash of pixel, sample and axis.
///
/// ```
/// use strahl::sampling::pixel_offset;
/// assert_eq!(pixel_offset(3, 4, 0, 1), (0.5, 0.5));
/// let (u, v) = pixel_offset(3, 4, 2, 4);
/// assert!((0.0..0.5).contains(&u) && (0.5..1.0).contains(&v));
/// ```
#[must_use]
#[inline]
pub fn pixel_offset(x: u32, y: u32, index: u32, count: u32) -> (f64, f64) {
    if count <= 1 {
        return (0.5, 0.5);
    }
    let rows = (f64::from(count).sqrt() as u32).max(1);
    let cols = count.div_ceil(rows);
    let cells = u64::from(rows) * u64::from(cols);
    let cell = (u64::from(index) * cells / u64::from(count)) as u32;
    let (col, row) = (cell % cols, cell / cols);
    let jx = unit(hash(x, y, index, Dimension::PixelX as u32));
    let jy = unit(hash(x, y, index, Dimension::PixelY as u32));
    (
        (f64::from(col) + jx) / f64::from(cols),
        (f64::from(row) + jy) / f64::from(rows),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_sample_is_in_its_own_cell() {
        for count in [2u32, 3, 4, 5, 9, 16, 17] {
            let rows = (f64::from(count).sqrt() as u32).max(1);
            let cols = count.div_ceil(rows);
            let mut cells = std::collections::HashSet::new();
            for i in 0..count {
                let (u, v) = pixel_offset(7, 9, i, count);
                assert!((0.0..1.0).contains(&u) && (0.0..1.0).contains(&v));
                let cell = ((v * f64::from(rows)) as u32, (u * f64::from(cols)) as u32);
                assert!(
                    cells.insert(cell),
                    "count {count}: two samples share cell {cell:?}"
                );
            }
        }
    }

    #[test]
    fn dimensions_and_streams_draw_unrelated_numbers() {
        let s = PixelSample {
            x: 5,
            y: 6,
            index: 2,
            count: 9,
        };
        let mut seen = std::collections::HashSet::new();
        for dimension in [Dimension::LensU, Dimension::LightU, Dimension::Time] {
            for stream in 0..100 {
                let u = s.unit(dimension, stream);
                assert!((0.0..1.0).contains(&u));
                assert!(seen.insert(u.to_bits()), "{dimension:?} {stream} repeats");
            }
        }
        // Spread over [0, 1): every tenth holds some of the 300 numbers.
        let mut tenths = [0; 10];
        for bits in &seen {
            tenths[(f64::from_bits(*bits) * 10.0) as usize] += 1;
        }
        assert!(tenths.iter().all(|n| *n >= 10), "{tenths:?}");
        assert_eq!(s.pixel_offset(), pixel_offset(5, 6, 2, 9));
    }

    #[test]
    fn samples_are_reproducible_and_differ_between_pixels() {
        assert_eq!(pixel_offset(1, 2, 3, 8), pixel_offset(1, 2, 3, 8));
        assert_ne!(pixel_offset(1, 2, 3, 8), pixel_offset(2, 1, 3, 8));
    }
}
