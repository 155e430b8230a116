//! Putting the parts of a picture back together (`strahl merge`): the `.exr`
//! parts that renders of windows wrote, checked to be parts of one picture
//! that fit together with no overlap and no gap, into the frame a render of
//! the whole would have made, bit for bit.
//!
//! Every part's header is read and checked first (a few hundred bytes each),
//! so that a mistake in the set of parts is found before any pixels are
//! decoded; then the parts are decoded one at a time into the whole frame.

use super::encode::FINGERPRINT_ATTRIBUTE;
use super::{AovSet, Frame, Window};
use crate::limits::{Limits, MAX_IMAGE_SIDE};
use exr::meta::attribute::{AttributeValue, IntegerBounds, SampleType};
use exr::meta::header::LayerAttributes;
use exr::prelude::FlatSamples;
use std::io::{Cursor, Read};
use std::path::{Path, PathBuf};

/// Why parts could not be merged. Paths are shown escaped, safe to print.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    /// No parts were named.
    #[error(
        "no parts to merge: name the .exr files that `strahl render` wrote with --crop or --tile"
    )]
    NoParts,
    /// A part could not be read: missing, not a regular file, too large,
    /// damaged or cut short.
    #[error("{path}: {message}")]
    Unreadable {
        /// The part.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// A part is not an OpenEXR file at all.
    #[error(
        "{path} is not an OpenEXR file: merge takes the .exr parts that `strahl render` wrote \
         with --crop or --tile"
    )]
    NotExr {
        /// The part.
        path: String,
    },
    /// A part is an OpenEXR file, but not one strahl wrote as a part.
    #[error("{path} is not a part of a picture written by strahl: {reason}")]
    Foreign {
        /// The part.
        path: String,
        /// What it lacks or has too much of.
        reason: String,
    },
    /// Two parts are of different pictures.
    #[error("{path} was rendered from a different scene or settings than {first}")]
    OtherScene {
        /// The part that differs.
        path: String,
        /// The first part, which the others are compared with.
        first: String,
    },
    /// Two parts are of pictures of different sizes.
    #[error("{path} is part of a {}x{} picture, {first} of a {}x{} one", size.0, size.1, first_size.0, first_size.1)]
    OtherSize {
        /// The part that differs.
        path: String,
        /// Its picture's size.
        size: (u32, u32),
        /// The first part.
        first: String,
        /// The first part's picture's size.
        first_size: (u32, u32),
    },
    /// Two parts hold different channels.
    #[error("{path} has the channels {channels}, {first} has {first_channels}")]
    OtherChannels {
        /// The part that differs.
        path: String,
        /// Its channels.
        channels: String,
        /// The first part.
        first: String,
        /// The first part's channels.
        first_channels: String,
    },
    /// One file is named twice.
    #[error("{path} and {again} are the same file, named twice")]
    Twice {
        /// The first name.
        path: String,
        /// The second.
        again: String,
    },
    /// Two parts hold some pixels both.
    #[error("{a} and {b} overlap in {}", region.describe())]
    Overlap {
        /// One part.
        a: String,
        /// The other.
        b: String,
        /// The pixels they share.
        region: Window,
    },
    /// Some pixels are in no part.
    #[error(
        "{} are in no part{}: render them with --crop {region} (the same scene and settings) \
         and merge that too",
        region.describe(),
        if *missing > region.pixels() {
            format!(" (and {} more pixels elsewhere)", missing - region.pixels())
        } else {
            String::new()
        }
    )]
    Gap {
        /// A rectangle of the missing pixels.
        region: Window,
        /// How many pixels are missing in all.
        missing: u64,
    },
    /// The picture is over a limit.
    #[error("{0}")]
    Limit(String),
    /// A part's header changed between its check and its decoding.
    #[error("{path} changed while the parts were merged; merge again")]
    Changed {
        /// The part.
        path: String,
    },
    /// The memory for the picture could not be had.
    #[error("not enough memory for a {width}x{height} picture")]
    OutOfMemory {
        /// The picture's width.
        width: u32,
        /// The picture's height.
        height: u32,
    },
}

/// Where a channel's samples go in a frame.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Plane {
    Color,
    Normal,
    Depth,
    Albedo,
}

/// The channels strahl writes, with the plane and component of each.
const CHANNELS: [(&str, Plane, usize); 10] = [
    ("R", Plane::Color, 0),
    ("G", Plane::Color, 1),
    ("B", Plane::Color, 2),
    ("N.X", Plane::Normal, 0),
    ("N.Y", Plane::Normal, 1),
    ("N.Z", Plane::Normal, 2),
    ("Z", Plane::Depth, 0),
    ("albedo.R", Plane::Albedo, 0),
    ("albedo.G", Plane::Albedo, 1),
    ("albedo.B", Plane::Albedo, 2),
];

/// The names of the channels a frame with `aovs` is written with, in the
/// order of the file (sorted).
fn channel_names(aovs: AovSet) -> Vec<&'static str> {
    let mut names: Vec<&str> = CHANNELS
        .iter()
        .filter(|(_, plane, _)| match plane {
            Plane::Color => true,
            Plane::Normal => aovs.normal,
            Plane::Depth => aovs.depth,
            Plane::Albedo => aovs.albedo,
        })
        .map(|(name, _, _)| *name)
        .collect();
    names.sort_unstable();
    names
}

/// What a part's header says about where it belongs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Layout {
    display: (u32, u32),
    window: Window,
    fingerprint: u64,
    aovs: AovSet,
}

/// A channel as a header describes it.
struct ChannelInfo {
    name: String,
    sample_type: SampleType,
    subsampled: bool,
}

/// A path as messages show it.
fn shown(path: &Path) -> String {
    crate::text::for_terminal(&path.display().to_string(), crate::text::LINE_CHARS)
}

/// Reads the `.exr` parts of one picture and puts them together into the
/// whole picture, with the parts' fingerprint and AOVs: the frame a render of
/// the whole picture would have made (the same pixels to the bit, so that
/// [`super::save`] of it writes the same file).
///
/// Each part must have been written by strahl (with a fingerprint), all with
/// the same fingerprint, picture size and channels; no two may share a pixel
/// and together they must cover the picture. The picture is held to
/// `limits.max_pixels` and `limits.max_frame_bytes` (a part file too: none
/// may be larger than the memory allowed). Apart from the whole picture, one
/// part at a time is in memory.
pub fn merge(parts: &[PathBuf], limits: &Limits) -> Result<Frame, MergeError> {
    let Some(first_path) = parts.first() else {
        return Err(MergeError::NoParts);
    };
    let max_bytes = limits.max_frame_bytes;
    let layouts: Vec<Layout> = parts
        .iter()
        .map(|p| read_layout(p, max_bytes))
        .collect::<Result<_, _>>()?;
    let first = layouts[0];
    for (path, layout) in parts.iter().zip(&layouts).skip(1) {
        if layout.fingerprint != first.fingerprint {
            return Err(MergeError::OtherScene {
                path: shown(path),
                first: shown(first_path),
            });
        }
        if layout.display != first.display {
            return Err(MergeError::OtherSize {
                path: shown(path),
                size: layout.display,
                first: shown(first_path),
                first_size: first.display,
            });
        }
        if layout.aovs != first.aovs {
            return Err(MergeError::OtherChannels {
                path: shown(path),
                channels: channel_names(layout.aovs).join(", "),
                first: shown(first_path),
                first_channels: channel_names(first.aovs).join(", "),
            });
        }
    }
    check_fit(parts, &layouts)?;

    let (width, height) = first.display;
    limits
        .check_pixels(width, height)
        .map_err(MergeError::Limit)?;
    let channels = channel_names(first.aovs).len() as u32;
    limits
        .check_frame_memory(width, height, channels)
        .map_err(MergeError::Limit)?;
    let mut frame = empty_frame(first).ok_or(MergeError::OutOfMemory { width, height })?;
    for (path, layout) in parts.iter().zip(&layouts) {
        read_into(path, *layout, max_bytes, &mut frame)?;
    }
    Ok(frame)
}

/// Refuses a file named twice, parts that overlap and pixels in no part.
fn check_fit(parts: &[PathBuf], layouts: &[Layout]) -> Result<(), MergeError> {
    let ids: Vec<Option<crate::input::FileId>> = parts
        .iter()
        .map(|p| crate::input::FileId::of(p).ok())
        .collect();
    for i in 0..parts.len() {
        for j in i + 1..parts.len() {
            if ids[i].is_some() && ids[i] == ids[j] {
                return Err(MergeError::Twice {
                    path: shown(&parts[i]),
                    again: shown(&parts[j]),
                });
            }
        }
    }
    for i in 0..parts.len() {
        for j in i + 1..parts.len() {
            if let Some(region) = layouts[i].window.intersection(&layouts[j].window) {
                return Err(MergeError::Overlap {
                    a: shown(&parts[i]),
                    b: shown(&parts[j]),
                    region,
                });
            }
        }
    }
    let (width, height) = layouts[0].display;
    let windows: Vec<Window> = layouts.iter().map(|l| l.window).collect();
    // The windows lie inside the picture and do not overlap, so they cover it
    // exactly when their areas add up to it.
    let covered: u64 = windows.iter().map(Window::pixels).sum();
    let missing = u64::from(width) * u64::from(height) - covered;
    if missing > 0
        && let Some(region) = first_gap(&windows, width, height)
    {
        return Err(MergeError::Gap { region, missing });
    }
    Ok(())
}

/// A rectangle of pixels that no window covers, if there is one: the first
/// uncovered run of columns in the first band of rows that has one, as far
/// down as it stays uncovered.
fn first_gap(windows: &[Window], width: u32, height: u32) -> Option<Window> {
    // Between consecutive edges, every row is covered alike.
    let mut edges: Vec<u32> = windows
        .iter()
        .flat_map(|w| [w.y0, w.y1])
        .chain([0, height])
        .collect();
    edges.sort_unstable();
    edges.dedup();
    let bands: Vec<(u32, u32)> = edges.windows(2).map(|e| (e[0], e[1])).collect();
    for (at, &(top, bottom)) in bands.iter().enumerate() {
        let mut spans: Vec<(u32, u32)> = windows
            .iter()
            .filter(|w| w.y0 <= top && top < w.y1)
            .map(|w| (w.x0, w.x1))
            .collect();
        spans.sort_unstable();
        let mut x = 0;
        let mut gap = None;
        for (x0, x1) in spans {
            if x0 > x {
                gap = Some((x, x0));
                break;
            }
            x = x.max(x1);
        }
        let Some((x0, x1)) = gap.or((x < width).then_some((x, width))) else {
            continue;
        };
        let mut end = bottom;
        for &(next_top, next_bottom) in &bands[at + 1..] {
            let covered = windows
                .iter()
                .any(|w| w.y0 <= next_top && next_top < w.y1 && w.x0 < x1 && x0 < w.x1);
            if covered {
                break;
            }
            end = next_bottom;
        }
        return Some(Window {
            x0,
            y0: top,
            x1,
            y1: end,
        });
    }
    None
}

/// The first bytes of every OpenEXR file.
const EXR_MAGIC: [u8; 4] = [0x76, 0x2f, 0x31, 0x01];

/// Opens a part, at most `max_bytes` long, and reads its header.
fn read_layout(path: &Path, max_bytes: u64) -> Result<Layout, MergeError> {
    let unreadable = |message: String| MergeError::Unreadable {
        path: shown(path),
        message,
    };
    let (file, meta) = crate::input::open_regular(path).map_err(|e| unreadable(e.0))?;
    if meta.len() > max_bytes {
        return Err(unreadable(too_large(meta.len(), max_bytes)));
    }
    let mut reader = std::io::BufReader::new(file.take(max_bytes));
    let mut magic = [0; 4];
    if reader.read_exact(&mut magic).is_err() || magic != EXR_MAGIC {
        return Err(MergeError::NotExr { path: shown(path) });
    }
    let header = exr::meta::MetaData::read_from_buffered(Cursor::new(magic).chain(reader), true)
        .map_err(|e| unreadable(damaged(&e)))?;
    layout_of_meta(path, &header)
}

fn too_large(size: u64, limit: u64) -> String {
    format!(
        "the file has {size} bytes, more than a picture may take in memory ({limit} bytes; \
         raise it with --max-memory)"
    )
}

fn damaged(e: &exr::error::Error) -> String {
    format!("a damaged or cut-short OpenEXR file ({e})")
}

/// The layout the headers of a file describe.
fn layout_of_meta(path: &Path, meta: &exr::meta::MetaData) -> Result<Layout, MergeError> {
    let [header] = meta.headers.as_slice() else {
        return Err(MergeError::Foreign {
            path: shown(path),
            reason: format!("it has {} layers, a part has one", meta.headers.len()),
        });
    };
    if header.deep {
        return Err(MergeError::Foreign {
            path: shown(path),
            reason: "it holds deep data".into(),
        });
    }
    let channels: Vec<ChannelInfo> = header
        .channels
        .list
        .iter()
        .map(|c| ChannelInfo {
            name: c.name.to_string(),
            sample_type: c.sample_type,
            subsampled: c.sampling != exr::math::Vec2(1, 1),
        })
        .collect();
    layout_of(
        path,
        header.shared_attributes.display_window,
        &header.own_attributes,
        header.layer_size,
        &channels,
    )
}

/// The layout of a part from its display window, its layer's attributes,
/// size and channels; refuses what strahl does not write.
fn layout_of(
    path: &Path,
    display: IntegerBounds,
    attributes: &LayerAttributes,
    size: exr::math::Vec2<usize>,
    channels: &[ChannelInfo],
) -> Result<Layout, MergeError> {
    let foreign = |reason: String| MergeError::Foreign {
        path: shown(path),
        reason,
    };
    let fingerprint = match attributes
        .other
        .get(&exr::prelude::Text::from(FINGERPRINT_ATTRIBUTE))
    {
        Some(AttributeValue::Text(text)) => {
            let text = text.to_string();
            (text.len() == 16)
                .then(|| u64::from_str_radix(&text, 16).ok())
                .flatten()
                .ok_or_else(|| {
                    foreign(format!(
                        "its {FINGERPRINT_ATTRIBUTE} `{}` is not 16 hexadecimal digits",
                        crate::text::for_terminal(&text, 40)
                    ))
                })?
        }
        Some(_) => return Err(foreign(format!("its {FINGERPRINT_ATTRIBUTE} is not text"))),
        None => {
            return Err(foreign(format!(
                "it has no {FINGERPRINT_ATTRIBUTE} attribute (strahl writes one into the .exr \
                 parts of --crop and --tile renders)"
            )));
        }
    };
    let side = |n: usize| {
        u32::try_from(n)
            .ok()
            .filter(|n| (1..=MAX_IMAGE_SIDE).contains(n))
    };
    let (Some(width), Some(height)) = (side(display.size.0), side(display.size.1)) else {
        return Err(foreign(format!(
            "its display window is {}x{} pixels, more than {MAX_IMAGE_SIDE} on a side or none",
            display.size.0, display.size.1
        )));
    };
    if display.position != exr::math::Vec2(0, 0) {
        return Err(foreign(format!(
            "its display window starts at ({}, {}), not at (0, 0)",
            display.position.0, display.position.1
        )));
    }
    let start = |p: i32| u32::try_from(p).ok();
    let end = |p: u32, n: usize| u32::try_from(n).ok().and_then(|n| p.checked_add(n));
    let window = (|| {
        let (x0, y0) = (
            start(attributes.layer_position.0)?,
            start(attributes.layer_position.1)?,
        );
        Some(Window {
            x0,
            y0,
            x1: end(x0, size.0)?,
            y1: end(y0, size.1)?,
        })
    })()
    .filter(|w| w.check_inside(width, height).is_ok())
    .ok_or_else(|| {
        foreign(format!(
            "its data window ({} by {} pixels from ({}, {})) is not inside its {width}x{height} \
             display window",
            size.0, size.1, attributes.layer_position.0, attributes.layer_position.1
        ))
    })?;
    let mut names: Vec<&str> = channels.iter().map(|c| c.name.as_str()).collect();
    names.sort_unstable();
    let has = |name: &str| names.contains(&name);
    let aovs = AovSet {
        normal: has("N.X"),
        depth: has("Z"),
        albedo: has("albedo.R"),
    };
    if names != channel_names(aovs) {
        let listed: Vec<String> = names
            .iter()
            .map(|n| crate::text::for_terminal(n, 40))
            .collect();
        return Err(foreign(format!(
            "it has the channels {}, which are not those of a picture and its AOVs",
            listed.join(", ")
        )));
    }
    if let Some(c) = channels
        .iter()
        .find(|c| c.sample_type != SampleType::F32 || c.subsampled)
    {
        return Err(foreign(format!(
            "its channel {} is not of 32-bit floats at every pixel",
            c.name
        )));
    }
    Ok(Layout {
        display: (width, height),
        window,
        fingerprint,
        aovs,
    })
}

/// A vector of `n` copies of `value`, or `None` where the memory cannot be had.
fn filled<T: Clone>(n: usize, value: T) -> Option<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(n).ok()?;
    v.resize(n, value);
    Some(v)
}

/// The whole picture of `layout`, every pixel to be filled by the parts.
fn empty_frame(layout: Layout) -> Option<Frame> {
    let (width, height) = layout.display;
    let n = usize::try_from(u64::from(width) * u64::from(height)).ok()?;
    let plane3 = |wanted: bool| {
        if wanted {
            filled(n, [0.0; 3]).map(Some)
        } else {
            Some(None)
        }
    };
    Some(Frame {
        width,
        height,
        window: Window::full(width, height).ok()?,
        display: layout.display,
        fingerprint: Some(layout.fingerprint),
        color: filled(n, [0.0; 3])?,
        normal: plane3(layout.aovs.normal)?,
        depth: if layout.aovs.depth {
            Some(filled(n, 0.0)?)
        } else {
            None
        },
        albedo: plane3(layout.aovs.albedo)?,
    })
}

/// Decodes the part at `path`, which must still have `layout`, into its
/// window of `frame`.
fn read_into(
    path: &Path,
    layout: Layout,
    max_bytes: u64,
    frame: &mut Frame,
) -> Result<(), MergeError> {
    let unreadable = |message: String| MergeError::Unreadable {
        path: shown(path),
        message,
    };
    let bytes =
        crate::input::read_bounded(path, max_bytes, "--max-memory").map_err(|e| unreadable(e.0))?;
    // Checked again: the file may have been replaced since.
    let meta = exr::meta::MetaData::read_from_buffered(Cursor::new(bytes.as_slice()), true)
        .map_err(|e| unreadable(damaged(&e)))?;
    if layout_of_meta(path, &meta).ok() != Some(layout) {
        return Err(MergeError::Changed { path: shown(path) });
    }
    drop(meta);
    let image =
        crate::exr_file::first_flat_layer(&bytes, true).map_err(|e| unreadable(damaged(&e)))?;
    let layer = &image.layer_data;
    let list = &layer.channel_data.list;
    let channels: Vec<ChannelInfo> = list
        .iter()
        .map(|c| ChannelInfo {
            name: c.name.to_string(),
            sample_type: match c.sample_data {
                FlatSamples::F16(_) => SampleType::F16,
                FlatSamples::F32(_) => SampleType::F32,
                FlatSamples::U32(_) => SampleType::U32,
            },
            subsampled: c.sampling != exr::math::Vec2(1, 1),
        })
        .collect();
    let decoded = layout_of(
        path,
        image.attributes.display_window,
        &layer.attributes,
        layer.size,
        &channels,
    );
    if decoded.ok() != Some(layout) {
        return Err(MergeError::Changed { path: shown(path) });
    }
    let window = layout.window;
    let part_width = window.width() as usize;
    for channel in list {
        let FlatSamples::F32(samples) = &channel.sample_data else {
            return Err(MergeError::Changed { path: shown(path) });
        };
        if samples.len() as u64 != window.pixels() {
            return Err(unreadable(format!(
                "its channel {} has {} samples for {} pixels",
                crate::text::for_terminal(&channel.name.to_string(), 40),
                samples.len(),
                window.pixels()
            )));
        }
        let name = channel.name.to_string();
        let Some(&(_, plane, k)) = CHANNELS.iter().find(|(n, _, _)| *n == name) else {
            return Err(MergeError::Changed { path: shown(path) });
        };
        let rows = samples.chunks_exact(part_width);
        let width = frame.width as usize;
        let start = |row: usize| (window.y0 as usize + row) * width + window.x0 as usize;
        let put3 = |pixels: &mut [[f32; 3]]| {
            for (row, values) in rows.clone().enumerate() {
                let at = start(row);
                for (pixel, v) in pixels[at..at + part_width].iter_mut().zip(values) {
                    pixel[k] = *v;
                }
            }
        };
        match plane {
            Plane::Color => put3(&mut frame.color),
            Plane::Normal => put3(frame.normal.as_deref_mut().unwrap_or_default()),
            Plane::Albedo => put3(frame.albedo.as_deref_mut().unwrap_or_default()),
            Plane::Depth => {
                let depth = frame.depth.as_deref_mut().unwrap_or_default();
                for (row, values) in rows.clone().enumerate() {
                    let at = start(row);
                    depth[at..at + part_width].copy_from_slice(values);
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn w(x0: u32, y0: u32, x1: u32, y1: u32) -> Window {
        Window { x0, y0, x1, y1 }
    }

    #[test]
    fn gaps_are_found_as_rectangles() {
        // A missing band of rows in the middle.
        let parts = [w(0, 0, 800, 300), w(0, 450, 800, 600)];
        assert_eq!(first_gap(&parts, 800, 600), Some(w(0, 300, 800, 450)));
        // A missing corner, beside a part that spans two bands.
        let parts = [w(0, 0, 400, 600), w(400, 0, 800, 100)];
        assert_eq!(first_gap(&parts, 800, 600), Some(w(400, 100, 800, 600)));
        // A hole between columns.
        let parts = [w(0, 0, 10, 5), w(20, 0, 30, 5)];
        assert_eq!(first_gap(&parts, 30, 5), Some(w(10, 0, 20, 5)));
        // Nothing missing.
        let parts = [w(0, 0, 10, 5), w(10, 0, 30, 5)];
        assert_eq!(first_gap(&parts, 30, 5), None);
    }

    #[test]
    fn channel_names_are_those_the_writer_sorts() {
        let all = AovSet {
            normal: true,
            depth: true,
            albedo: true,
        };
        assert_eq!(channel_names(AovSet::default()), ["B", "G", "R"]);
        assert_eq!(
            channel_names(all),
            [
                "B", "G", "N.X", "N.Y", "N.Z", "R", "Z", "albedo.B", "albedo.G", "albedo.R"
            ]
        );
    }
}
