//! The part of a picture a render makes: a rectangle of pixels of the full
//! image, chosen by `--crop` or `--tile`, checked against the image's size.

use std::fmt;

/// A rectangle of pixels of the full image, half-open: columns `x0..x1` and
/// rows `y0..y1`, (0, 0) the top-left pixel.
///
/// The constructors check it against the image ([`Window::full`],
/// [`Window::crop`], [`Window::tile`]); their errors are messages for the
/// user. A window built by hand is checked again where it is used.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Window {
    /// The first column.
    pub x0: u32,
    /// The first row.
    pub y0: u32,
    /// The column after the last.
    pub x1: u32,
    /// The row after the last.
    pub y1: u32,
}

impl Window {
    /// The whole of a `width` × `height` image.
    pub fn full(width: u32, height: u32) -> Result<Window, String> {
        if width == 0 || height == 0 {
            return Err(format!(
                "a {width}x{height} image has no pixels: it needs a width and a height of at least 1"
            ));
        }
        Ok(Window {
            x0: 0,
            y0: 0,
            x1: width,
            y1: height,
        })
    }

    /// Columns `x0..x1` and rows `y0..y1` of a `width` × `height` image: not
    /// empty, and inside the image.
    pub fn crop(
        x0: u32,
        y0: u32,
        x1: u32,
        y1: u32,
        width: u32,
        height: u32,
    ) -> Result<Window, String> {
        let window = Window { x0, y0, x1, y1 };
        window.check(width, height).map_err(|e| match e {
            Refusal::Empty => format!(
                "the crop {window} is empty: X1 must be greater than X0, and Y1 than Y0 \
                 (the crop is X0,Y0,X1,Y1, the right and bottom edges excluded)"
            ),
            Refusal::Outside => {
                format!("the crop {window} reaches past the {width}x{height} image")
            }
        })?;
        Ok(window)
    }

    /// The `index`-th (from 0) of `count` bands of rows that split a `width`
    /// × `height` image as evenly as whole rows allow: band `i` holds rows
    /// `floor(i h / n) .. floor((i + 1) h / n)`, so sizes differ by a row
    /// at most and the bands cover the image with no overlap.
    pub fn tile(index: u32, count: u32, width: u32, height: u32) -> Result<Window, String> {
        if count == 0 {
            return Err(format!(
                "tile {index}/0 does not exist: the image is split into at least 1 tile"
            ));
        }
        if index >= count {
            return Err(format!(
                "tile {index}/{count} does not exist: tiles are numbered 0 to {}",
                count - 1
            ));
        }
        if count > height {
            return Err(format!(
                "the {height} rows of the image cannot make {count} tiles: a tile is at least \
                 one row, so at most {height} tiles"
            ));
        }
        let edge = |i: u32| (u64::from(i) * u64::from(height) / u64::from(count)) as u32;
        let window = Window {
            x0: 0,
            y0: edge(index),
            x1: width,
            y1: edge(index + 1),
        };
        window.check(width, height).map_err(|_| {
            format!("a {width}x{height} image has no pixels: it needs a width and a height of at least 1")
        })?;
        Ok(window)
    }

    /// The four numbers of a crop written `X0,Y0,X1,Y1`, for
    /// [`Window::crop`].
    pub fn parse_crop(text: &str) -> Result<[u32; 4], String> {
        let shown = crate::text::for_terminal(text, 40);
        let expected = "expected X0,Y0,X1,Y1: four whole numbers, pixels of the full image \
                        with the right and bottom edges excluded, such as 0,0,400,300";
        let pieces: Vec<&str> = text.split(',').map(str::trim).collect();
        if pieces.len() != 4 {
            return Err(format!(
                "`{shown}` is no crop: it has {} number{}, {expected}",
                pieces.len(),
                if pieces.len() == 1 { "" } else { "s" }
            ));
        }
        let mut numbers = [0; 4];
        for ((number, piece), name) in numbers
            .iter_mut()
            .zip(&pieces)
            .zip(["X0", "Y0", "X1", "Y1"])
        {
            *number = whole(piece)
                .map_err(|why| format!("`{shown}` is no crop: its {name} {why}; {expected}"))?;
        }
        Ok(numbers)
    }

    /// The index and count of a tile written `I/N`, for [`Window::tile`].
    pub fn parse_tile(text: &str) -> Result<(u32, u32), String> {
        let shown = crate::text::for_terminal(text, 40);
        let Some((index, count)) = text.split_once('/') else {
            return Err(format!(
                "`{shown}` is no tile: expected I/N, the I-th (from 0) of N bands of rows, \
                 such as 0/4 for the first of four"
            ));
        };
        let (index, count) = (index.trim(), count.trim());
        // What an unset variable in `--tile $TASK/16` leaves.
        if index.is_empty() {
            return Err(format!(
                "the tile index is missing before `/{}` (is $SLURM_ARRAY_TASK_ID or \
                 $JOB_COMPLETION_INDEX set?)",
                crate::text::for_terminal(count, 40)
            ));
        }
        if count.is_empty() {
            return Err(format!(
                "the tile count is missing after `{}/`: expected I/N, such as 0/4 for the \
                 first of four bands of rows",
                crate::text::for_terminal(index, 40)
            ));
        }
        let index = whole(index)
            .map_err(|why| format!("`{shown}` is no tile: its index {why}; expected I/N"))?;
        let count = whole(count)
            .map_err(|why| format!("`{shown}` is no tile: its count {why}; expected I/N"))?;
        Ok((index, count))
    }

    /// Its width in pixels.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.x1.saturating_sub(self.x0)
    }

    /// Its height in pixels.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.y1.saturating_sub(self.y0)
    }

    /// How many pixels it holds.
    #[must_use]
    pub fn pixels(&self) -> u64 {
        u64::from(self.width()) * u64::from(self.height())
    }

    /// Whether it is the whole of a `width` × `height` image.
    #[must_use]
    pub fn is_full(&self, width: u32, height: u32) -> bool {
        *self
            == Window {
                x0: 0,
                y0: 0,
                x1: width,
                y1: height,
            }
    }

    /// The pixels it shares with `other`, if any.
    #[must_use]
    pub fn intersection(&self, other: &Window) -> Option<Window> {
        let w = Window {
            x0: self.x0.max(other.x0),
            y0: self.y0.max(other.y0),
            x1: self.x1.min(other.x1),
            y1: self.y1.min(other.y1),
        };
        (w.x0 < w.x1 && w.y0 < w.y1).then_some(w)
    }

    /// Where it lies, for a message: `columns 0..800, rows 100..150`.
    #[must_use]
    pub fn describe(&self) -> String {
        format!(
            "columns {}..{}, rows {}..{}",
            self.x0, self.x1, self.y0, self.y1
        )
    }

    /// Checks that it holds pixels and lies inside a `width` × `height`
    /// image; the message says how it fails, for windows not made by the
    /// constructors.
    pub fn check_inside(&self, width: u32, height: u32) -> Result<(), String> {
        self.check(width, height).map_err(|e| match e {
            Refusal::Empty => format!("the window {self} holds no pixels"),
            Refusal::Outside => {
                format!("the window {self} reaches past the {width}x{height} image")
            }
        })
    }

    fn check(&self, width: u32, height: u32) -> Result<(), Refusal> {
        if self.x0 >= self.x1 || self.y0 >= self.y1 {
            return Err(Refusal::Empty);
        }
        if self.x1 > width || self.y1 > height {
            return Err(Refusal::Outside);
        }
        Ok(())
    }
}

/// Why a window does not fit an image.
enum Refusal {
    Empty,
    Outside,
}

/// `X0,Y0,X1,Y1`, the form `--crop` takes.
impl fmt::Display for Window {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{},{},{},{}", self.x0, self.y0, self.x1, self.y1)
    }
}

/// A whole number from 0 to `u32::MAX`, or what is wrong with the text.
fn whole(text: &str) -> Result<u32, String> {
    if text.is_empty() {
        return Err("is missing".into());
    }
    if !text.bytes().all(|b| b.is_ascii_digit()) {
        return Err(format!(
            "`{}` is not a whole number",
            crate::text::for_terminal(text, 40)
        ));
    }
    text.parse()
        .map_err(|_| format!("{} is too large", crate::text::for_terminal(text, 40)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiles_split_the_rows_evenly_and_cover_them_once() {
        for (height, count) in [(23, 1), (23, 2), (23, 3), (23, 7), (23, 23), (600, 7)] {
            let mut next = 0;
            for i in 0..count {
                let w = Window::tile(i, count, 37, height).unwrap();
                assert_eq!((w.x0, w.x1, w.y0), (0, 37, next));
                let rows = w.height();
                assert!(rows == height / count || rows == height / count + 1);
                next = w.y1;
            }
            assert_eq!(next, height);
        }
        assert_eq!(
            Window::tile(2, 3, 10, 10).unwrap(),
            Window {
                x0: 0,
                y0: 6,
                x1: 10,
                y1: 10
            }
        );
    }

    #[test]
    fn tiles_that_do_not_exist_are_refused() {
        let e = Window::tile(4, 4, 800, 600).unwrap_err();
        assert_eq!(e, "tile 4/4 does not exist: tiles are numbered 0 to 3");
        let e = Window::tile(0, 0, 800, 600).unwrap_err();
        assert!(e.contains("at least 1 tile"), "{e}");
        let e = Window::tile(0, 601, 800, 600).unwrap_err();
        assert!(e.contains("600 rows") && e.contains("601 tiles"), "{e}");
        assert!(Window::tile(0, 600, 800, 600).is_ok());
    }

    #[test]
    fn crops_must_hold_pixels_inside_the_image() {
        let w = Window::crop(10, 20, 30, 50, 800, 600).unwrap();
        assert_eq!((w.width(), w.height(), w.pixels()), (20, 30, 600));
        assert!(!w.is_full(800, 600));
        let e = Window::crop(0, 0, 900, 100, 800, 600).unwrap_err();
        assert_eq!(e, "the crop 0,0,900,100 reaches past the 800x600 image");
        let e = Window::crop(0, 0, 800, 601, 800, 600).unwrap_err();
        assert!(e.contains("reaches past the 800x600 image"), "{e}");
        for (x0, y0, x1, y1) in [(5, 0, 5, 10), (6, 0, 5, 10), (0, 3, 10, 3)] {
            let e = Window::crop(x0, y0, x1, y1, 800, 600).unwrap_err();
            assert!(e.contains("is empty"), "{e}");
        }
        assert!(
            Window::crop(0, 0, 800, 600, 800, 600)
                .unwrap()
                .is_full(800, 600)
        );
        assert!(Window::full(0, 5).is_err());
    }

    #[test]
    fn crop_text_is_four_whole_numbers() {
        assert_eq!(Window::parse_crop("0,10, 400 ,300"), Ok([0, 10, 400, 300]));
        let e = Window::parse_crop("0,0,400").unwrap_err();
        assert!(
            e.contains("has 3 numbers") && e.contains("X0,Y0,X1,Y1"),
            "{e}"
        );
        let e = Window::parse_crop("0,-1,400,300").unwrap_err();
        assert!(e.contains("its Y0 `-1` is not a whole number"), "{e}");
        let e = Window::parse_crop("0,,400,300").unwrap_err();
        assert!(e.contains("its Y0 is missing"), "{e}");
        let e = Window::parse_crop("0,0,99999999999,1").unwrap_err();
        assert!(e.contains("too large"), "{e}");
        let e = Window::parse_crop("0,0,1,\x1b[2J").unwrap_err();
        assert!(!e.contains('\x1b'), "{e}");
    }

    #[test]
    fn tile_text_is_index_slash_count() {
        assert_eq!(Window::parse_tile("3/16"), Ok((3, 16)));
        assert_eq!(Window::parse_tile(" 0 / 1 "), Ok((0, 1)));
        assert_eq!(
            Window::parse_tile("/16").unwrap_err(),
            "the tile index is missing before `/16` (is $SLURM_ARRAY_TASK_ID or \
             $JOB_COMPLETION_INDEX set?)"
        );
        let e = Window::parse_tile("3/").unwrap_err();
        assert!(e.contains("count is missing after `3/`"), "{e}");
        let e = Window::parse_tile("3").unwrap_err();
        assert!(e.contains("expected I/N"), "{e}");
        let e = Window::parse_tile("x/4").unwrap_err();
        assert!(e.contains("its index `x` is not a whole number"), "{e}");
    }

    #[test]
    fn windows_meet_where_both_hold_pixels() {
        let a = Window::crop(0, 0, 10, 10, 20, 20).unwrap();
        let b = Window::crop(5, 8, 20, 20, 20, 20).unwrap();
        assert_eq!(
            a.intersection(&b),
            Some(Window {
                x0: 5,
                y0: 8,
                x1: 10,
                y1: 10
            })
        );
        let c = Window::crop(10, 0, 20, 10, 20, 20).unwrap();
        assert_eq!(a.intersection(&c), None);
        assert_eq!(b.describe(), "columns 5..20, rows 8..20");
    }
}
