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

impl PixelSample {
    /// A point in [0, 1)² for the pair of dimensions starting at `first`
    /// (`LensU` for the lens, `LightU` for a light's cell), stratified over
    /// the pixel's samples: the pixel's `count` samples take the cells of a
    /// grid of about `count` cells, one each, in an order shuffled by
    /// `stream` and the pixel, so that it is unrelated to the order the pixel
    /// positions take (a lens sample's cell does not follow the pixel
    /// sample's); each is jittered inside its cell. At one sample per pixel
    /// the sixteen pixels of each 4 × 4 block share out the cells of a 4 × 4
    /// grid instead, so that neighbours draw different points and a soft
    /// shadow or a blur looks dithered rather than grainy.
    ///
    /// ```
    /// use strahl::sampling::{Dimension, PixelSample};
    /// let s = PixelSample { x: 3, y: 4, index: 1, count: 4 };
    /// let (u, v) = s.stratified(Dimension::LensU, 0);
    /// assert!((0.0..1.0).contains(&u) && (0.0..1.0).contains(&v));
    /// ```
    #[must_use]
    #[inline]
    pub fn stratified(&self, first: Dimension, stream: u64) -> (f64, f64) {
        let salt = mix(stream ^ STREAM_SALT);
        let own = hash(self.x, self.y, first as u32, 0x5354) ^ salt;
        let jx = unit(mix(own ^ u64::from(self.index)));
        let jy = unit(mix(own.rotate_left(17) ^ u64::from(self.index)));
        let (index, count, key) = if self.count <= 1 {
            let block = hash(self.x >> 2, self.y >> 2, first as u32, 0x424c) ^ salt;
            ((self.x & 3) + 4 * (self.y & 3), 16, block)
        } else {
            (self.index, self.count, own)
        };
        let cell = permute(index, count, key);
        let (cols, rows, col, row) = grid_cell(cell, count);
        (
            (f64::from(col) + jx) / f64::from(cols),
            (f64::from(row) + jy) / f64::from(rows),
        )
    }
}

/// The grid of about `count` cells that `count` samples spread over
/// (`rows = floor(sqrt(count))`, `cols = ceil(count / rows)`), and the column
/// and row of the cell that sample `index` takes: the samples take cells
/// spread evenly over the grid.
#[inline]
fn grid_cell(index: u32, count: u32) -> (u32, u32, u32, u32) {
    let rows = (f64::from(count).sqrt() as u32).max(1);
    let cols = count.div_ceil(rows);
    let cells = u64::from(rows) * u64::from(cols);
    let cell = (u64::from(index) * cells / u64::from(count)) as u32;
    (cols, rows, cell % cols, cell / cols)
}

/// A permutation of `0..n` chosen by `key`: `index`'s place in it. An
/// invertible scramble of the bits below `n`'s next power of two, repeated
/// until it lands below `n` (cycle walking), so it is a bijection for any
/// `n` and costs no table.
#[must_use]
#[inline]
pub fn permute(index: u32, n: u32, key: u64) -> u32 {
    if n <= 1 {
        return 0;
    }
    let mask = n.checked_next_power_of_two().map_or(u32::MAX, |p| p - 1);
    let (k0, k1) = (key as u32, (key >> 32) as u32);
    let mut x = index;
    loop {
        // Each step is a bijection of the masked bits: xor with a constant,
        // multiplication by an odd number, and xor with a right shift.
        x ^= k0;
        x &= mask;
        x = x.wrapping_mul(0x9e37_79b1 | 1) & mask;
        x ^= x >> 3;
        x = (x ^ k1).wrapping_mul(0x85eb_ca6b | 1) & mask;
        x ^= x >> 5;
        x = x.wrapping_add(k0 >> 7) & mask;
        x ^= x >> 2;
        if x < n {
            return x;
        }
    }
}

/// Adaptive sampling: every pixel takes `min` samples, then more, `min` at a
/// time up to the image's `samples`, while its samples disagree: while the
/// mean's error, estimated from their spread, could exceed `threshold`.
/// What a pixel takes depends on its own samples only, never on its
/// neighbours', so tiles and threads do not change the picture.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Adaptive {
    /// The error of a pixel's mean (per channel, of values clamped to
    /// [0, 1] and encoded as shown, sRGB) below which it takes no more
    /// samples.
    pub threshold: f64,
    /// The samples every pixel takes, and the size of each further batch.
    pub min: u32,
}

impl Adaptive {
    /// `min` where the scene does not say.
    pub const DEFAULT_MIN: u32 = 4;

    /// The normal quantile for 95% confidence: the mean's error is taken as
    /// this many standard errors.
    const Z: f64 = 1.96;

    /// Whether a pixel whose `n` samples (values in [0, 1]) sum to `sum`
    /// with squares summing to `squares`, per channel, needs more.
    #[must_use]
    pub fn wants_more(&self, n: u32, sum: [f64; 3], squares: [f64; 3]) -> bool {
        if n < 2 {
            return true;
        }
        let n = f64::from(n);
        sum.iter().zip(squares).any(|(s, q)| {
            let variance = ((q - s * s / n) / (n - 1.0)).max(0.0);
            Self::Z * (variance / n).sqrt() >= self.threshold
        })
    }
}

/// The order in which a pixel takes its `count` samples under adaptive
/// sampling: their indices ordered so that every prefix spreads over the
/// pixel. Each cell of [`pixel_offset`]'s grid is named by its Morton code,
/// whose base-4 digits say which quarter, quarter of that, and so on, it lies
/// in; the code's digits are scrambled per pixel (each by a hash of the pixel
/// and the digits above it, Owen's scrambling) and the cells taken in the
/// order of the scrambled code read from its finest digit up. So the first
/// four of sixteen take one cell in each quarter, at places within their
/// quarters that differ from quarter to quarter and from pixel to pixel: no
/// prefix leans to a side of the pixel.
///
/// The order is worked out sample by sample, digit by digit, from a cursor
/// over the codes of the square of a power of two a side around the grid
/// (codes outside the grid or naming no sample are passed over), so a pixel
/// that stops early pays for the samples it takes only.
#[derive(Clone, Debug)]
pub struct ProgressiveOrder {
    count: u32,
    levels: u32,
    cols: u32,
    rows: u32,
    pixel: u64,
    /// The next scrambled code, read finest digit first, to look at.
    cursor: u64,
}

impl ProgressiveOrder {
    /// The order of `count` samples (at least 1), for [`ProgressiveOrder::start`].
    #[must_use]
    pub fn new(count: u32) -> ProgressiveOrder {
        let count = count.max(1);
        let (cols, rows, _, _) = grid_cell(0, count);
        let levels = 32 - (cols.max(rows) - 1).leading_zeros();
        ProgressiveOrder {
            count,
            levels,
            cols,
            rows,
            pixel: 0,
            cursor: 0,
        }
    }

    /// Starts the order of pixel `(x, y)`.
    pub fn start(&mut self, x: u32, y: u32) {
        self.pixel = hash(x, y, self.count, 0x4f57);
        self.cursor = 0;
    }

    /// The index of the pixel's next sample; `None` once all are taken.
    #[inline]
    pub fn next_index(&mut self) -> Option<u32> {
        if self.count == 1 {
            self.cursor += 1;
            return (self.cursor == 1).then_some(0);
        }
        let cells = u64::from(self.cols) * u64::from(self.rows);
        let count = u64::from(self.count);
        while self.cursor < 1 << (2 * self.levels) {
            let k = self.cursor;
            self.cursor += 1;
            // The cell's scrambled code has k's digits in reverse; undo the
            // scramble from the coarsest digit down, each flip being known
            // once the digits above it are.
            let mut code = 0u64;
            for level in (0..self.levels).rev() {
                let scrambled = (k >> (2 * (self.levels - 1 - level))) & 3;
                code |= (scrambled ^ self.flip(code >> (2 * level + 2), level)) << (2 * level);
            }
            let (mut col, mut row) = (0u64, 0u64);
            for b in 0..self.levels {
                col |= ((code >> (2 * b)) & 1) << b;
                row |= ((code >> (2 * b + 1)) & 1) << b;
            }
            if col >= u64::from(self.cols) || row >= u64::from(self.rows) {
                continue;
            }
            // The sample whose cell this is, if one is (`grid_cell` spreads
            // the samples over the cells: cell = index · cells / count).
            let cell = row * u64::from(self.cols) + col;
            let index = (cell * count).div_ceil(cells);
            if index < count && index * cells / count == cell {
                return Some(index as u32);
            }
        }
        None
    }

    /// The scramble of the digit at `level` of a code whose digits above it
    /// are `above`.
    #[inline]
    fn flip(&self, above: u64, level: u32) -> u64 {
        mix(self.pixel ^ mix(above << 6 | u64::from(level))) & 3
    }
}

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
    let (cols, rows, col, row) = grid_cell(index, count);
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
    fn stratified_pairs_take_every_cell_once() {
        for count in [2u32, 4, 5, 9, 16] {
            let (cols, rows, _, _) = grid_cell(0, count);
            let mut cells = std::collections::HashSet::new();
            for index in 0..count {
                let s = PixelSample {
                    x: 2,
                    y: 9,
                    index,
                    count,
                };
                let (u, v) = s.stratified(Dimension::LensU, 77);
                assert!((0.0..1.0).contains(&u) && (0.0..1.0).contains(&v));
                let cell = ((u * f64::from(cols)) as u32, (v * f64::from(rows)) as u32);
                assert!(cells.insert(cell), "count {count}: cell {cell:?} twice");
            }
        }
    }

    #[test]
    fn permutations_are_bijections_that_vary_with_the_key() {
        for n in [1u32, 2, 3, 7, 16, 100, 1000] {
            let mut seen = vec![false; n as usize];
            for i in 0..n {
                let p = permute(i, n, 0xdead_beef_1234);
                assert!(!seen[p as usize], "n {n}: {p} twice");
                seen[p as usize] = true;
            }
        }
        let a: Vec<u32> = (0..16).map(|i| permute(i, 16, 1)).collect();
        let b: Vec<u32> = (0..16).map(|i| permute(i, 16, 0x9876_5432_10fe)).collect();
        assert_ne!(a, b);
    }

    /// The order of pixel `(x, y)`'s samples as a list.
    fn order_of(x: u32, y: u32, count: u32) -> Vec<u32> {
        let mut order = ProgressiveOrder::new(count);
        order.start(x, y);
        std::iter::from_fn(|| order.next_index()).collect()
    }

    /// The same order by brute force: every sample's cell's scrambled code,
    /// read finest digit first, sorted.
    fn sorted_order(x: u32, y: u32, count: u32) -> Vec<u32> {
        let mut order = ProgressiveOrder::new(count);
        order.start(x, y);
        let key = |index: u32| {
            let (_, _, col, row) = grid_cell(index, count);
            let mut code = 0u64;
            for b in 0..order.levels {
                code |= u64::from((col >> b) & 1) << (2 * b);
                code |= u64::from((row >> b) & 1) << (2 * b + 1);
            }
            let mut reversed = 0u64;
            for level in (0..order.levels).rev() {
                let digit =
                    ((code >> (2 * level)) & 3) ^ order.flip(code >> (2 * level + 2), level);
                reversed |= digit << (2 * (order.levels - 1 - level));
            }
            reversed
        };
        let mut all: Vec<u32> = (0..count).collect();
        all.sort_by_key(|&i| key(i));
        all
    }

    #[test]
    fn progressive_prefixes_spread_over_the_pixel() {
        let mut mean = (0.0, 0.0);
        let pixels = 200;
        for p in 0..pixels {
            let order = order_of(p, 3 * p, 16);
            let mut sorted = order.clone();
            sorted.sort_unstable();
            assert_eq!(sorted, (0..16).collect::<Vec<_>>());
            // The first four take one cell in each quarter of the 4 x 4 grid.
            let mut quarters: Vec<(u32, u32)> = order[..4]
                .iter()
                .map(|&i| {
                    let (_, _, col, row) = grid_cell(i, 16);
                    mean.0 += f64::from(col) + 0.5;
                    mean.1 += f64::from(row) + 0.5;
                    (col / 2, row / 2)
                })
                .collect();
            quarters.sort_unstable();
            assert_eq!(quarters, vec![(0, 0), (0, 1), (1, 0), (1, 1)]);
        }
        // Over many pixels the first four lean to no side: their mean cell
        // is the grid's centre.
        let n = f64::from(4 * pixels);
        assert!(
            (mean.0 / n - 2.0).abs() < 0.1 && (mean.1 / n - 2.0).abs() < 0.1,
            "{mean:?}"
        );
        assert_eq!(order_of(0, 0, 1), vec![0]);
        let mut seven = order_of(5, 5, 7);
        seven.sort_unstable();
        assert_eq!(seven, (0..7).collect::<Vec<_>>());
    }

    #[test]
    fn the_order_worked_out_sample_by_sample_is_the_sorted_one() {
        for count in [2u32, 3, 5, 7, 16, 32, 64, 100, 256, 1000] {
            for (x, y) in [(0, 0), (7, 3), (1000, 2000)] {
                assert_eq!(
                    order_of(x, y, count),
                    sorted_order(x, y, count),
                    "{count} samples, pixel ({x}, {y})"
                );
            }
        }
    }

    #[test]
    fn adaptive_sampling_stops_where_samples_agree() {
        let a = Adaptive {
            threshold: 0.05,
            min: 4,
        };
        // Four equal samples: no spread.
        assert!(!a.wants_more(4, [2.0; 3], [1.0; 3]));
        // Two black, two white in red: a spread of 0.58, error 0.57.
        assert!(a.wants_more(4, [2.0, 0.0, 0.0], [2.0, 0.0, 0.0]));
        assert!(a.wants_more(1, [0.5; 3], [0.25; 3]));
    }

    #[test]
    fn samples_are_reproducible_and_differ_between_pixels() {
        assert_eq!(pixel_offset(1, 2, 3, 8), pixel_offset(1, 2, 3, 8));
        assert_ne!(pixel_offset(1, 2, 3, 8), pixel_offset(2, 1, 3, 8));
    }
}
