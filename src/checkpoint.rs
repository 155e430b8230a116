//! Checkpoints of long renders: the rows finished so far, saved atomically, so
//! that an interrupted render (even one killed outright) can be resumed and
//! still produce exactly the picture an uninterrupted one would.
//!
//! The file is binary, little-endian: the magic `STRAHLCK`, a format version,
//! the length of the settings text, a fingerprint of the scene and settings,
//! the picture's size, the window of
//! it being rendered (`--crop`, `--tile`; the whole picture otherwise) and
//! the AOVs, then the settings text (`name=value` lines: the options the
//! fingerprint covers, by name, so that a render that differs is told which
//! one), then each finished row of the window (its index in the picture
//! and its samples, the window's width of them), and last a CRC-32 of all
//! that came before, so that a flipped bit or an edited row index is refused
//! rather than resumed into a wrong picture. A checkpoint is only resumed by
//! a render with the same fingerprint and window.

use crate::image::{AovSet, Window};
use std::io::{Read, Write};
use std::path::Path;

const MAGIC: &[u8; 8] = b"STRAHLCK";
/// Version 3 added the window, version 4 the settings text (in the word
/// version 3 kept as zero, so that a version 3 file reads as one without).
const VERSION: u32 = 4;

/// The bytes before the settings text and the rows: magic, version, the
/// settings text's length, fingerprint, width, height, the window's four
/// edges, AOV bits and row count.
const HEADER_BYTES: usize = 8 + 4 + 4 + 8 + 8 * 4;

/// The longest settings text a checkpoint may hold.
const MAX_SETTINGS_BYTES: u32 = 64 * 1024;

/// A writer that keeps the CRC-32 of what passes through it.
struct Summing<W> {
    inner: W,
    crc: crc32fast::Hasher,
}

impl<W: Write> Write for Summing<W> {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        let n = self.inner.write(bytes)?;
        self.crc.update(&bytes[..n]);
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

/// One finished row of the picture: its colours and the AOVs asked for (the
/// vectors of AOVs not asked for are empty).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RenderedRow {
    /// Linear RGB per pixel.
    pub color: Vec<[f32; 3]>,
    /// Shading normal of the first hit per pixel.
    pub normal: Vec<[f32; 3]>,
    /// Distance to the first hit per pixel.
    pub depth: Vec<f32>,
    /// Base colour of the first hit per pixel.
    pub albedo: Vec<[f32; 3]>,
}

/// What a checkpoint holds.
#[derive(Clone, Debug, PartialEq)]
pub struct Checkpoint {
    /// The fingerprint of the scene and settings it belongs to.
    pub fingerprint: u64,
    /// Picture width.
    pub width: u32,
    /// Picture height.
    pub height: u32,
    /// The part of the picture rendered (the whole of it unless `--crop`
    /// or `--tile` asked for less); each row holds its width of pixels.
    pub window: Window,
    /// The AOVs recorded.
    pub aovs: AovSet,
    /// The settings its fingerprint covers, by name (`--samples`, `16`);
    /// empty for a checkpoint of version 3.
    pub settings: Vec<(String, String)>,
    /// The finished rows, by row index in the picture (inside the window).
    pub rows: Vec<(u32, RenderedRow)>,
}

/// Why a checkpoint cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// It could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The checkpoint's path.
        path: String,
        /// What the system said.
        source: std::io::Error,
    },
    /// It is not a checkpoint, or it is cut short or damaged.
    #[error("{path}: not a strahl checkpoint, or a damaged one ({reason})")]
    Damaged {
        /// The checkpoint's path.
        path: String,
        /// What is wrong.
        reason: String,
    },
}

/// A 64-bit FNV-1a hash of pieces added one at a time (so that large pieces,
/// model files, need not all be in memory together): stable across runs,
/// machines and compiler versions (unlike the standard library's hasher),
/// which a file that outlives the process needs.
#[derive(Clone, Copy, Debug)]
pub struct Fingerprint(u64);

impl Fingerprint {
    /// The hash of no pieces.
    #[must_use]
    pub fn new() -> Self {
        Fingerprint(0xcbf2_9ce4_8422_2325)
    }

    /// Adds a piece (its bytes, then its length, so that pieces cannot run
    /// into each other).
    pub fn add(&mut self, piece: &[u8]) {
        for &b in piece
            .iter()
            .chain((piece.len() as u64).to_le_bytes().iter())
        {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    /// The hash of the pieces added.
    #[must_use]
    pub fn finish(self) -> u64 {
        self.0
    }
}

impl Default for Fingerprint {
    fn default() -> Self {
        Self::new()
    }
}

fn aov_bits(a: AovSet) -> u32 {
    u32::from(a.normal) | (u32::from(a.depth) << 1) | (u32::from(a.albedo) << 2)
}

impl Checkpoint {
    /// Writes a checkpoint of the given rows of `window` of a `width` ×
    /// `height` picture to `path`, atomically. Each row is given by its index
    /// in the picture, and holds the window's width of pixels.
    pub fn save<'r>(
        path: &Path,
        fingerprint: u64,
        size: (u32, u32),
        window: Window,
        aovs: AovSet,
        rows: impl Iterator<Item = (u32, &'r RenderedRow)>,
    ) -> Result<(), CheckpointError> {
        Self::save_with_settings(path, fingerprint, &[], size, window, aovs, rows)
    }

    /// [`Checkpoint::save`], recording the settings the fingerprint covers
    /// by name (names and values without `=` or line breaks; a text longer
    /// than 64 KiB is left out).
    pub fn save_with_settings<'r>(
        path: &Path,
        fingerprint: u64,
        settings: &[(String, String)],
        (width, height): (u32, u32),
        window: Window,
        aovs: AovSet,
        rows: impl Iterator<Item = (u32, &'r RenderedRow)>,
    ) -> Result<(), CheckpointError> {
        let rows: Vec<(u32, &RenderedRow)> = rows.collect();
        let mut text: String = settings
            .iter()
            .filter(|(k, v)| !k.contains(['=', '\n']) && !v.contains('\n'))
            .map(|(k, v)| format!("{k}={v}\n"))
            .collect();
        if text.len() > MAX_SETTINGS_BYTES as usize {
            text.clear();
        }
        crate::atomic::write_atomically(path, |file| {
            let mut out = Summing {
                inner: file,
                crc: crc32fast::Hasher::new(),
            };
            out.write_all(MAGIC)?;
            for word in [VERSION, text.len() as u32] {
                out.write_all(&word.to_le_bytes())?;
            }
            out.write_all(&fingerprint.to_le_bytes())?;
            let Window { x0, y0, x1, y1 } = window;
            for word in [
                width,
                height,
                x0,
                y0,
                x1,
                y1,
                aov_bits(aovs),
                rows.len() as u32,
            ] {
                out.write_all(&word.to_le_bytes())?;
            }
            out.write_all(text.as_bytes())?;
            for (y, row) in &rows {
                out.write_all(&y.to_le_bytes())?;
                let triples = row.color.iter().chain(&row.normal).chain(&row.albedo);
                for v in triples.flatten().chain(&row.depth) {
                    out.write_all(&v.to_le_bytes())?;
                }
            }
            let sum = out.crc.clone().finalize();
            out.inner.write_all(&sum.to_le_bytes())
        })
        .map_err(|source| CheckpointError::Io {
            path: path.display().to_string(),
            source,
        })
    }

    /// Reads the checkpoint at `path`: a regular file whose length its header
    /// accounts for, read only then, and whose checksum verifies.
    pub fn load(path: &Path) -> Result<Checkpoint, CheckpointError> {
        let shown = path.display().to_string();
        let damaged = |reason: &str| CheckpointError::Damaged {
            path: shown.clone(),
            reason: reason.to_owned(),
        };
        let (mut file, meta) =
            crate::input::open_regular(path).map_err(|e| CheckpointError::Io {
                path: shown.clone(),
                source: std::io::Error::other(e.0),
            })?;
        let io = |source| CheckpointError::Io {
            path: shown.clone(),
            source,
        };
        let mut head = [0u8; HEADER_BYTES];
        if meta.len() < HEADER_BYTES as u64 {
            return Err(damaged("too short"));
        }
        file.read_exact(&mut head).map_err(io)?;
        if &head[..8] != MAGIC {
            return Err(damaged("wrong magic number"));
        }
        let version = u32::from_le_bytes([head[8], head[9], head[10], head[11]]);
        if version != VERSION && version != 3 {
            return Err(damaged(&format!(
                "format version {version}, expected {VERSION}: made by another version of strahl"
            )));
        }
        let expected = Self::expected_length(&head).ok_or_else(|| damaged("implausible size"))?;
        if meta.len() != expected {
            return Err(damaged("cut short or too long"));
        }
        let mut bytes = Vec::new();
        bytes
            .try_reserve_exact(usize::try_from(expected).unwrap_or(usize::MAX))
            .map_err(|_| io(std::io::Error::from(std::io::ErrorKind::OutOfMemory)))?;
        bytes.extend_from_slice(&head);
        file.take(expected - HEADER_BYTES as u64)
            .read_to_end(&mut bytes)
            .map_err(io)?;
        if bytes.len() as u64 != expected {
            return Err(damaged("cut short while it was read"));
        }
        let (body, sum) = bytes.split_at(bytes.len() - 4);
        if crc32fast::hash(body).to_le_bytes() != sum {
            return Err(damaged("its checksum does not match its contents"));
        }
        let bytes = body;
        let mut r = Reader { bytes, at: 0 };
        // Magic, version and the settings' length were checked above.
        let _checked = r.take(12);
        let settings_length = r.u32().ok_or_else(|| damaged("too short"))?;
        let fingerprint = r.u64().ok_or_else(|| damaged("too short"))?;
        let header: Option<[u32; 8]> = (|| {
            let mut words = [0; 8];
            for word in &mut words {
                *word = r.u32()?;
            }
            Some(words)
        })();
        let [width, height, x0, y0, x1, y1, bits, count] =
            header.ok_or_else(|| damaged("too short"))?;
        let window = Window { x0, y0, x1, y1 };
        let aovs = AovSet {
            normal: bits & 1 != 0,
            depth: bits & 2 != 0,
            albedo: bits & 4 != 0,
        };
        // The size these claim was checked against the file's length before
        // it was read (`expected_length`).
        let settings = r
            .take(settings_length as usize)
            .and_then(|b| std::str::from_utf8(b).ok())
            .ok_or_else(|| damaged("its settings are not text"))?
            .lines()
            .filter_map(|l| l.split_once('='))
            .map(|(k, v)| (k.to_owned(), v.to_owned()))
            .collect();
        let w = window.width() as usize;
        let mut rows = Vec::with_capacity(count as usize);
        let mut seen = vec![false; window.height() as usize];
        for _ in 0..count {
            let y = r.u32().ok_or_else(|| damaged("too short"))?;
            let Some(at) = y.checked_sub(y0).map(|i| i as usize) else {
                return Err(damaged("a row is out of range or repeated"));
            };
            if seen.get(at).copied() != Some(false) {
                return Err(damaged("a row is out of range or repeated"));
            }
            seen[at] = true;
            let mut triples = |n: usize| -> Option<Vec<[f32; 3]>> {
                (0..n)
                    .map(|_| Some([r.f32()?, r.f32()?, r.f32()?]))
                    .collect()
            };
            let color = triples(w).ok_or_else(|| damaged("too short"))?;
            let normal =
                triples(if aovs.normal { w } else { 0 }).ok_or_else(|| damaged("too short"))?;
            let albedo =
                triples(if aovs.albedo { w } else { 0 }).ok_or_else(|| damaged("too short"))?;
            let depth: Option<Vec<f32>> = (0..if aovs.depth { w } else { 0 })
                .map(|_| r.f32())
                .collect();
            let depth = depth.ok_or_else(|| damaged("too short"))?;
            rows.push((
                y,
                RenderedRow {
                    color,
                    normal,
                    depth,
                    albedo,
                },
            ));
        }
        Ok(Checkpoint {
            fingerprint,
            width,
            height,
            window,
            aovs,
            settings,
            rows,
        })
    }

    /// The first setting of `settings` (the render's, by name) that differs
    /// from the checkpoint's, said as `--samples: the checkpoint was made
    /// with 16, this run asks for 4`; `None` where the checkpoint records
    /// none or all agree.
    #[must_use]
    pub fn differing_setting(&self, settings: &[(String, String)]) -> Option<String> {
        if self.settings.is_empty() {
            return None;
        }
        settings.iter().find_map(|(name, value)| {
            let theirs = self
                .settings
                .iter()
                .find(|(n, _)| n == name)
                .map_or("nothing", |(_, v)| v.as_str());
            (theirs != value).then(|| {
                format!("{name}: the checkpoint was made with {theirs}, this run asks for {value}")
            })
        })
    }
}

impl Checkpoint {
    /// The length of the whole file the header describes (its checksum
    /// included), or `None` for a header that is not a checkpoint's or claims
    /// an impossible size.
    fn expected_length(head: &[u8; HEADER_BYTES]) -> Option<u64> {
        let word =
            |at: usize| u32::from_le_bytes([head[at], head[at + 1], head[at + 2], head[at + 3]]);
        let (width, height) = (word(24), word(28));
        let window = Window {
            x0: word(32),
            y0: word(36),
            x1: word(40),
            y1: word(44),
        };
        let (bits, count) = (word(48), word(52));
        let settings = word(12);
        if settings > MAX_SETTINGS_BYTES
            || width > crate::limits::MAX_IMAGE_SIDE
            || height > crate::limits::MAX_IMAGE_SIDE
            || window.check_inside(width, height).is_err()
            || count > window.height()
        {
            return None;
        }
        let floats =
            3 * (1 + u64::from(bits & 1) + u64::from(bits >> 2 & 1)) + u64::from(bits >> 1 & 1);
        let row = 4 + 4 * floats * u64::from(window.width());
        Some(HEADER_BYTES as u64 + u64::from(settings) + u64::from(count) * row + 4)
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        let piece = self.bytes.get(self.at..self.at.checked_add(n)?)?;
        self.at += n;
        Some(piece)
    }

    fn u32(&mut self) -> Option<u32> {
        self.take(4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    fn u64(&mut self) -> Option<u64> {
        self.take(8)
            .map(|b| u64::from_le_bytes(b.try_into().expect("8 bytes")))
    }

    fn f32(&mut self) -> Option<f32> {
        self.u32().map(f32::from_bits)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saves_and_loads_rows_exactly() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("render.ckpt");
        let aovs = AovSet {
            normal: false,
            depth: true,
            albedo: true,
        };
        let row = |v: f32| RenderedRow {
            color: vec![[v, -v, f32::INFINITY]; 3],
            normal: vec![],
            depth: vec![v; 3],
            albedo: vec![[0.5, v, 1.0]; 3],
        };
        let rows = [(4, row(1.5)), (1, row(-0.25))];
        let full = Window::full(3, 5).unwrap();
        Checkpoint::save(
            &path,
            42,
            (3, 5),
            full,
            aovs,
            rows.iter().map(|(y, r)| (*y, r)),
        )
        .unwrap();
        let back = Checkpoint::load(&path).unwrap();
        assert_eq!(
            (
                back.fingerprint,
                back.width,
                back.height,
                back.window,
                back.aovs
            ),
            (42, 3, 5, full, aovs)
        );
        assert_eq!(back.rows, rows.to_vec());
    }

    #[test]
    fn settings_are_kept_and_the_one_that_differs_is_named() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("render.ckpt");
        let named = |samples: &str| vec![("--samples".to_owned(), samples.to_owned())];
        let full = Window::full(2, 2).unwrap();
        let rows: [(u32, RenderedRow); 0] = [];
        Checkpoint::save_with_settings(
            &path,
            1,
            &named("16"),
            (2, 2),
            full,
            AovSet::default(),
            rows.iter().map(|(y, r)| (*y, r)),
        )
        .unwrap();
        let back = Checkpoint::load(&path).unwrap();
        assert_eq!(back.settings, named("16"));
        assert_eq!(back.differing_setting(&named("16")), None);
        assert_eq!(
            back.differing_setting(&named("4")).as_deref(),
            Some("--samples: the checkpoint was made with 16, this run asks for 4")
        );
    }

    #[test]
    fn damaged_files_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("render.ckpt");
        std::fs::write(&path, b"not a checkpoint").unwrap();
        assert!(matches!(
            Checkpoint::load(&path),
            Err(CheckpointError::Damaged { .. })
        ));
        let rows = [(
            0u32,
            RenderedRow {
                color: vec![[1.0; 3]; 2],
                ..RenderedRow::default()
            },
        )];
        Checkpoint::save(
            &path,
            7,
            (2, 2),
            Window::full(2, 2).unwrap(),
            AovSet::default(),
            rows.iter().map(|(y, r)| (*y, r)),
        )
        .unwrap();
        let mut bytes = std::fs::read(&path).unwrap();
        bytes.pop();
        std::fs::write(&path, &bytes).unwrap();
        assert!(matches!(
            Checkpoint::load(&path),
            Err(CheckpointError::Damaged { .. })
        ));
    }

    #[test]
    fn every_flipped_bit_and_moved_row_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("render.ckpt");
        let row = |v: f32| RenderedRow {
            color: vec![[v, 0.5, 0.25]; 2],
            ..RenderedRow::default()
        };
        let rows = [(0u32, row(1.0)), (2, row(2.0))];
        Checkpoint::save(
            &path,
            9,
            (2, 3),
            Window::full(2, 3).unwrap(),
            AovSet::default(),
            rows.iter().map(|(y, r)| (*y, r)),
        )
        .unwrap();
        let good = std::fs::read(&path).unwrap();
        assert!(Checkpoint::load(&path).is_ok());
        for bit in 0..good.len() * 8 {
            let mut bad = good.clone();
            bad[bit / 8] ^= 1 << (bit % 8);
            std::fs::write(&path, &bad).unwrap();
            assert!(
                Checkpoint::load(&path).is_err(),
                "bit {bit} flipped was accepted"
            );
        }
        // Row 2 renamed row 1: a plausible file, but not the one written.
        let mut moved = good.clone();
        let second_row = HEADER_BYTES + 4 + 2 * 12;
        moved[second_row] = 1;
        std::fs::write(&path, &moved).unwrap();
        let err = Checkpoint::load(&path).unwrap_err().to_string();
        assert!(err.contains("checksum"), "{err}");
    }

    #[test]
    fn rows_of_a_window_are_saved_with_the_window() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("part.ckpt");
        let window = Window::crop(2, 3, 5, 7, 8, 9).unwrap();
        let row = |v: f32| RenderedRow {
            color: vec![[v, 0.5, 0.25]; 3],
            ..RenderedRow::default()
        };
        let rows = [(6u32, row(1.0)), (3, row(2.0))];
        let save = |rows: &[(u32, RenderedRow)]| {
            Checkpoint::save(
                &path,
                1,
                (8, 9),
                window,
                AovSet::default(),
                rows.iter().map(|(y, r)| (*y, r)),
            )
            .unwrap();
        };
        save(&rows);
        let back = Checkpoint::load(&path).unwrap();
        assert_eq!((back.width, back.height, back.window), (8, 9, window));
        assert_eq!(back.rows, rows.to_vec());
        // Rows outside the window are not the window's.
        for y in [2, 7] {
            save(&[(y, row(1.0))]);
            let e = Checkpoint::load(&path).unwrap_err().to_string();
            assert!(e.contains("out of range"), "{e}");
        }
        // Nor is a window outside the picture.
        let outside = Window { x1: 9, ..window };
        Checkpoint::save(
            &path,
            1,
            (8, 9),
            outside,
            AovSet::default(),
            std::iter::empty(),
        )
        .unwrap();
        let e = Checkpoint::load(&path).unwrap_err().to_string();
        assert!(e.contains("implausible size"), "{e}");
    }

    #[cfg(unix)]
    #[test]
    fn special_files_are_refused_without_waiting() {
        let err = Checkpoint::load(Path::new("/dev/zero"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("not a regular file"), "{err}");
    }

    #[test]
    fn fingerprints_tell_inputs_apart() {
        let print = |pieces: &[&[u8]]| {
            let mut print = Fingerprint::new();
            pieces.iter().for_each(|piece| print.add(piece));
            print.finish()
        };
        assert_eq!(print(&[b"abc", b"d"]), print(&[b"abc", b"d"]));
        assert_ne!(print(&[b"abc", b"d"]), print(&[b"ab", b"cd"]));
        // FNV-1a over `abc` and its length as 8 little-endian bytes, worked
        // out apart from this code: checkpoints written before stay valid.
        assert_eq!(print(&[b"abc"]), 0xe5f4_9faf_dcdf_1048);
    }
}
