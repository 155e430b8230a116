//! PLY (ASCII and binary), read by ply-rs: the `vertex` element's `x y z` (and
//! `nx ny nz` if present, and texture coordinates as `u v`, `s t`,
//! `texture_u texture_v` or `texture_s texture_t`, v up) and the `face`
//! element's `vertex_indices` (or `vertex_index`) lists, polygons cut into
//! triangles, and the `tristrips` element's `vertex_indices` lists as
//! triangle strips (the Stanford convention: -1 ends a strip and another
//! begins; every other triangle of a strip turns back, so all face one way;
//! triangles that repeat an index join strips and are dropped), and vertex
//! colours `red green blue` (see `ply_colours.rs`). PLY has no materials.

use super::{
    LoadedMesh, ModelError, Place, Smoothing, VertexAttributes, build_textured_mesh, ply_colours,
    triangulate,
};
use crate::math::{DVec2, DVec3};
use crate::text::{NAME_CHARS, for_terminal};
use ply_rs::parser::Parser;
use ply_rs::ply::{
    ElementDef, Encoding, Header, Property, PropertyAccess, PropertyType, ScalarType,
};
use std::io::BufRead;
use std::path::Path;

/// A vertex as read: position and, if the file has them, normal and
/// texture coordinates.
#[derive(Default)]
struct PlyVertex {
    position: [Option<f64>; 3],
    normal: [Option<f64>; 3],
    uv: [Option<f64>; 2],
    /// Scaled to 0..1, still sRGB-encoded.
    color: [Option<f64>; 3],
}

impl PropertyAccess for PlyVertex {
    fn new() -> Self {
        PlyVertex::default()
    }

    fn set_property(&mut self, name: String, property: Property) {
        let slot = match name.as_str() {
            "x" => &mut self.position[0],
            "y" => &mut self.position[1],
            "z" => &mut self.position[2],
            "nx" => &mut self.normal[0],
            "ny" => &mut self.normal[1],
            "nz" => &mut self.normal[2],
            // The names exporters use for texture coordinates.
            "u" | "s" | "texture_u" | "texture_s" => &mut self.uv[0],
            "v" | "t" | "texture_v" | "texture_t" => &mut self.uv[1],
            "red" | "green" | "blue" => {
                let k = ply_colours::CHANNELS.iter().position(|c| *c == name);
                if let Some(k) = k {
                    self.color[k] = ply_colours::channel(&property);
                }
                return;
            }
            _ => return,
        };
        *slot = scalar(&property);
    }
}

/// A face as read: its vertex indices.
#[derive(Default)]
struct PlyFace {
    indices: Option<Vec<u32>>,
}

impl PropertyAccess for PlyFace {
    fn new() -> Self {
        PlyFace::default()
    }

    fn set_property(&mut self, name: String, property: Property) {
        if name == "vertex_indices" || name == "vertex_index" {
            self.indices = list(&property);
        }
    }
}

/// A `tristrips` element as read: its strips' vertex indices, -1 between
/// strips.
#[derive(Default)]
struct PlyStrips {
    indices: Option<Vec<i64>>,
}

impl PropertyAccess for PlyStrips {
    fn new() -> Self {
        PlyStrips::default()
    }

    fn set_property(&mut self, name: String, property: Property) {
        if name == "vertex_indices" || name == "vertex_index" {
            self.indices = signed_list(&property);
        }
    }
}

/// The triangles of the strips in `indices`, separated by -1, appended to
/// `triangles`: triangle k of a strip is its corners k, k + 1, k + 2, the
/// first two swapped where k is odd. Those that repeat an index are
/// dropped, though they count for the parity (they are how strips are
/// joined); an index out of range gives a triangle the mesh drops and
/// counts as such.
fn strip_triangles(indices: &[i64], triangles: &mut Vec<[u32; 3]>) {
    let index = |i: i64| u32::try_from(i).unwrap_or(u32::MAX);
    for strip in indices.split(|&i| i == -1) {
        for (k, w) in strip.windows(3).enumerate() {
            let [a, b, c] = [w[0], w[1], w[2]];
            if a == b || b == c || a == c {
                continue;
            }
            let (a, b) = if k % 2 == 0 { (a, b) } else { (b, a) };
            triangles.push([index(a), index(b), index(c)]);
        }
    }
}

/// A ply-rs header error as a model error: ply-rs says "Line N: ..." with
/// N the file's line.
fn header_error(path: &Path, e: &std::io::Error) -> ModelError {
    let text = e.to_string();
    let first = text.lines().next().unwrap_or(&text).trim().to_owned();
    match first
        .split_once(": ")
        .and_then(|(place, rest)| Some((place.strip_prefix("Line ")?.parse::<usize>().ok()?, rest)))
    {
        Some((line, rest)) => ModelError::new(path, Some(Place::Line(line)), rest.to_owned()),
        None => ModelError::new(path, None, format!("not a valid PLY file: {first}")),
    }
}

/// The error for a file that ends inside `element`'s data.
fn ends_early(path: &Path, element: &ElementDef, read: Option<usize>) -> ModelError {
    let read = read.map_or_else(String::new, |n| format!("after {n} of them, "));
    ModelError::new(
        path,
        Some(Place::Elements(name(element))),
        format!(
            "not a valid PLY file: it ends {read}before the {} `{}` elements its header announces",
            element.count,
            name(element)
        ),
    )
}

/// An element's name, safe to print.
fn name(element: &ElementDef) -> String {
    for_terminal(&element.name, NAME_CHARS)
}

/// How many binary elements ply-rs reads at a time: it makes a value per
/// property of each (a map of names for an element of no known kind), so
/// they are read in batches and each is turned into compact data at once.
const BATCH: usize = 1 << 14;

/// Reads the data of `element`, handing each element in turn to `each`.
/// Binary data goes to ply-rs in batches. Text is read here line by line,
/// each line parsed by ply-rs, so that an error can name the file's line
/// (ply-rs counts lines within an element without saying which), and so
/// that a row of numbers some of which are `nan` or `inf`, which ply-rs's
/// number grammar refuses, is read as written: the mesh then skips and
/// reports its triangles, as for a binary file.
fn read_element<E: PropertyAccess>(
    path: &Path,
    reader: &mut impl BufRead,
    header: &Header,
    element: &ElementDef,
    next_line: &mut usize,
    mut each: impl FnMut(usize, E) -> Result<(), ModelError>,
) -> Result<(), ModelError> {
    let parser = Parser::<E>::new();
    if header.encoding != Encoding::Ascii {
        let mut batch = element.clone();
        let mut done = 0;
        while done < element.count {
            batch.count = (element.count - done).min(BATCH);
            let read = parser
                .read_payload_for_element(reader, &batch, header)
                .map_err(|e| {
                    // ply-rs says either when binary data stops short: an
                    // early end, or a list whose last values are missing.
                    if e.kind() == std::io::ErrorKind::UnexpectedEof
                        || e.to_string().starts_with("Couldn't find a list element")
                    {
                        ends_early(path, element, None)
                    } else {
                        let text = e.to_string();
                        let first = text.lines().next().unwrap_or(&text).trim();
                        ModelError::new(
                            path,
                            Some(Place::Elements(name(element))),
                            format!("not a valid PLY file: {first}"),
                        )
                    }
                })?;
            for (k, item) in read.into_iter().enumerate() {
                each(done + k, item)?;
            }
            done += batch.count;
        }
        return Ok(());
    }
    let mut line = String::new();
    for i in 0..element.count {
        line.clear();
        match reader.read_line(&mut line) {
            Ok(0) => return Err(ends_early(path, element, Some(i))),
            Ok(_) => {}
            Err(e) => {
                return Err(ModelError::new(
                    path,
                    Some(Place::Line(*next_line)),
                    format!("cannot be read: {e}"),
                ));
            }
        }
        let read = parser
            .read_ascii_element(&line, element)
            .ok()
            .or_else(|| with_non_finite_numbers(&line, element));
        let Some(read) = read else {
            return Err(ModelError::new(
                path,
                Some(Place::Line(*next_line)),
                format!(
                    "cannot read `{}` {i} there: expected {} as the header declares",
                    name(element),
                    expected_values(element)
                ),
            ));
        };
        each(i, read)?;
        *next_line += 1;
    }
    Ok(())
}

/// An element of a kind strahl does not use: read and dropped.
struct Unused;

impl PropertyAccess for Unused {
    fn new() -> Self {
        Unused
    }
}

/// An element of scalar properties read from a row of numbers of which some
/// are not finite (`nan`, `inf`), or `None` if the row is anything else.
fn with_non_finite_numbers<E: PropertyAccess>(line: &str, element: &ElementDef) -> Option<E> {
    let numbers: Vec<f64> = line
        .split_whitespace()
        .map(|w| w.parse::<f64>().ok())
        .collect::<Option<_>>()?;
    let all_scalar = element
        .properties
        .values()
        .all(|p| matches!(p.data_type, PropertyType::Scalar(_)));
    if !all_scalar
        || numbers.len() != element.properties.len()
        || numbers.iter().all(|v| v.is_finite())
    {
        return None;
    }
    let mut read = E::new();
    for (name, value) in element.properties.keys().zip(numbers) {
        read.set_property(name.clone(), Property::Double(value));
    }
    Some(read)
}

/// What a data line of `element` holds, for messages: `x, y, z` or
/// `vertex_indices (a count, then as many values)`.
fn expected_values(element: &ElementDef) -> String {
    let values: Vec<String> = element
        .properties
        .iter()
        .map(|(name, p)| {
            let name = for_terminal(name, NAME_CHARS);
            match p.data_type {
                PropertyType::Scalar(_) => format!("`{name}`"),
                PropertyType::List(..) => format!("`{name}` (a count, then as many values)"),
            }
        })
        .collect();
    values.join(", ")
}

/// Reads the header's lines up to `end_header` and returns how many there
/// are, after checking what ply-rs would not survive: its header grammar
/// unwraps every whole number as a `u64`, so one of 20 digits made it panic.
fn scan_header(path: &Path, bytes: &[u8]) -> Result<usize, ModelError> {
    let mut count = 0;
    for line in bytes.split(|&b| b == b'\n') {
        count += 1;
        let line = line.trim_ascii();
        if line == b"end_header" {
            break;
        }
        if line.starts_with(b"comment") || line.starts_with(b"obj_info") {
            continue;
        }
        let too_large = line.split(|b| !b.is_ascii_digit()).find(|digits| {
            std::str::from_utf8(digits).is_ok_and(|d| !d.is_empty() && d.parse::<u64>().is_err())
        });
        if let Some(digits) = too_large {
            let shown = String::from_utf8_lossy(&digits[..digits.len().min(24)]);
            let cut = if digits.len() > 24 { "..." } else { "" };
            return Err(ModelError::new(
                path,
                Some(Place::Line(count)),
                format!("the number {shown}{cut} is too large"),
            ));
        }
    }
    Ok(count)
}

/// The fewest bytes an element of `element` can take: a binary scalar its
/// size and a list its count (the list may be empty); in text, a number and
/// a space or line end per property.
fn smallest_record(element: &ElementDef, encoding: Encoding) -> u64 {
    let size = |t: &ScalarType| match t {
        ScalarType::Char | ScalarType::UChar => 1,
        ScalarType::Short | ScalarType::UShort => 2,
        ScalarType::Int | ScalarType::UInt | ScalarType::Float => 4,
        ScalarType::Double => 8,
    };
    element
        .properties
        .values()
        .map(|p| match (&p.data_type, encoding) {
            (_, Encoding::Ascii) => 2,
            (PropertyType::Scalar(t) | PropertyType::List(t, _), _) => size(t),
        })
        .sum()
}

/// Refuses binary elements the data after the header cannot hold, before
/// any is read: each takes at least [`smallest_record`] bytes, so a 12-byte
/// header line cannot announce 10^9 of them. One without properties would
/// take no bytes, so any count of it would "fit" (10^18 of them took
/// forever).
fn check_counts(path: &Path, header: &Header, data: u64) -> Result<(), ModelError> {
    let mut needed = 0u64;
    for element in header.elements.values() {
        let place = Some(Place::Elements(name(element)));
        let record = smallest_record(element, header.encoding);
        if element.count > 0 && record == 0 {
            return Err(ModelError::new(path, place, "has no properties"));
        }
        needed = (element.count as u64)
            .checked_mul(record)
            .and_then(|n| n.checked_add(needed))
            .unwrap_or(u64::MAX);
        if needed > data {
            return Err(ModelError::new(
                path,
                place,
                format!(
                    "announces {} elements, more than the file's {data} bytes of data can \
                     hold (with the elements before it, at least {record} bytes each)",
                    element.count
                ),
            ));
        }
    }
    Ok(())
}

/// Faces as read: their corners' vertex indices one after another, and
/// where each face's end.
#[derive(Default)]
struct Faces {
    indices: Vec<u32>,
    ends: Vec<usize>,
}

pub(super) fn load(
    path: &Path,
    bytes: &[u8],
    smoothing: Smoothing,
) -> Result<Vec<LoadedMesh>, ModelError> {
    let header_lines = scan_header(path, bytes)?;
    let mut reader = bytes;
    let header = Parser::<PlyVertex>::new()
        .read_header(&mut reader)
        .map_err(|e| header_error(path, &e))?;
    let data = reader.len() as u64;
    // Text is read line by line, and a line that is missing or wrong is
    // named; binary data is read by ply-rs, so its counts are checked first.
    if header.encoding != Encoding::Ascii {
        check_counts(path, &header, data)?;
    }
    // Room for what the data can hold, whatever the header says.
    let room = |element: &ElementDef| {
        let most = data / smallest_record(element, header.encoding).max(1);
        element
            .count
            .min(usize::try_from(most).unwrap_or(usize::MAX))
    };
    // The file's line of the next text data line.
    let mut next_line = header_lines + 1;
    let mut vertices = Vec::new();
    let mut normals = Vec::new();
    let mut has_normals = true;
    let mut uvs = Vec::new();
    let mut has_uvs = true;
    let mut colors = Vec::new();
    let mut has_colors = false;
    let mut faces = Faces::default();
    let mut strips = Vec::new();
    for element in header.elements.values() {
        let (at, reader) = (&mut next_line, &mut reader);
        match element.name.as_str() {
            "vertex" => {
                has_colors = ply_colours::declared(element).map_err(|m| {
                    ModelError::new(path, Some(Place::Elements("vertex".into())), m)
                })?;
                reserve(path, &mut vertices, room(element))?;
                if has_colors {
                    reserve(path, &mut colors, room(element))?;
                }
                read_element::<PlyVertex>(path, reader, &header, element, at, |i, v| {
                    let [Some(x), Some(y), Some(z)] = v.position else {
                        return Err(ModelError::new(
                            path,
                            Some(Place::Element {
                                kind: "vertex",
                                index: i,
                            }),
                            "a vertex needs numbers x, y and z",
                        ));
                    };
                    vertices.push(DVec3::new(x, y, z));
                    match v.normal {
                        [Some(a), Some(b), Some(c)] if has_normals => {
                            normals.push(DVec3::new(a, b, c));
                        }
                        _ => has_normals = false,
                    }
                    match v.uv {
                        [Some(u), Some(v)] if has_uvs => uvs.push(DVec2::new(u, v)),
                        _ => has_uvs = false,
                    }
                    if has_colors {
                        // Declared with a colour's type: each vertex has one.
                        colors.push(ply_colours::linear(v.color.map(|c| c.unwrap_or(0.0))));
                    }
                    Ok(())
                })?;
            }
            "face" => {
                reserve(path, &mut faces.ends, room(element))?;
                read_element::<PlyFace>(path, reader, &header, element, at, |i, f| {
                    let Some(indices) = f.indices else {
                        return Err(ModelError::new(
                            path,
                            Some(Place::Element {
                                kind: "face",
                                index: i,
                            }),
                            "a face needs a list `vertex_indices`",
                        ));
                    };
                    faces.indices.extend(indices);
                    faces.ends.push(faces.indices.len());
                    Ok(())
                })?;
            }
            "tristrips" => {
                read_element::<PlyStrips>(path, reader, &header, element, at, |i, s| {
                    let Some(indices) = s.indices else {
                        return Err(ModelError::new(
                            path,
                            Some(Place::Element {
                                kind: "tristrips",
                                index: i,
                            }),
                            "a triangle strip needs a list `vertex_indices`",
                        ));
                    };
                    // The next element's strips start anew.
                    strips.extend(indices);
                    strips.push(-1);
                    Ok(())
                })?;
            }
            _ => {
                // Binary elements of scalars alone have a fixed size: passed
                // over whole (a million of them is a million values else).
                let scalars = element
                    .properties
                    .values()
                    .all(|p| matches!(p.data_type, PropertyType::Scalar(_)));
                if header.encoding != Encoding::Ascii && scalars {
                    let size = smallest_record(element, header.encoding);
                    let skip = (element.count as u64).saturating_mul(size);
                    let Some(rest) = usize::try_from(skip).ok().and_then(|n| reader.get(n..))
                    else {
                        return Err(ends_early(path, element, None));
                    };
                    *reader = rest;
                } else {
                    read_element::<Unused>(path, reader, &header, element, at, |_, _| Ok(()))?;
                }
            }
        }
    }
    if vertices.is_empty() {
        return Err(ModelError::new(
            path,
            Some(Place::Elements("vertex".into())),
            "the file has no vertices",
        ));
    }
    let mut triangles = Vec::new();
    reserve(path, &mut triangles, faces.ends.len())?;
    let mut start = 0;
    for &end in &faces.ends {
        let indices = &faces.indices[start..end];
        start = end;
        if indices.len() == 3 {
            triangles.push([indices[0], indices[1], indices[2]]);
            continue;
        }
        if indices.len() < 3 {
            // No area: the mesh drops it and counts it as such.
            triangles.push([indices.first().copied().unwrap_or(0); 3]);
            continue;
        }
        let Some(corners) = indices
            .iter()
            .map(|&k| vertices.get(k as usize).copied())
            .collect::<Option<Vec<_>>>()
        else {
            // Out-of-range faces are dropped by the mesh and counted there.
            triangles.push([u32::MAX; 3]);
            continue;
        };
        for t in triangulate(&corners) {
            triangles.push(t.map(|k| indices[k as usize]));
        }
    }
    drop(faces);
    strip_triangles(&strips, &mut triangles);
    drop(strips);
    let name = path
        .file_stem()
        .map_or_else(|| "ply".into(), |s| s.to_string_lossy().into_owned());
    let attributes = VertexAttributes {
        normals: has_normals.then_some(normals),
        uvs: has_uvs.then_some(uvs),
        tangents: None,
        colors: has_colors.then_some(colors),
    };
    Ok(vec![build_textured_mesh(
        name, vertices, attributes, triangles, smoothing, None,
    )])
}

/// Makes room for `n` more items, or says that memory ran out (`n` is
/// bounded by the file's size, checked before).
fn reserve<T>(path: &Path, items: &mut Vec<T>, n: usize) -> Result<(), ModelError> {
    items
        .try_reserve(n)
        .map_err(|_| ModelError::new(path, None, "not enough memory for the file's data"))
}

fn scalar(p: &Property) -> Option<f64> {
    Some(match p {
        Property::Char(v) => f64::from(*v),
        Property::UChar(v) => f64::from(*v),
        Property::Short(v) => f64::from(*v),
        Property::UShort(v) => f64::from(*v),
        Property::Int(v) => f64::from(*v),
        Property::UInt(v) => f64::from(*v),
        Property::Float(v) => f64::from(*v),
        Property::Double(v) => *v,
        _ => return None,
    })
}

/// A list of signed indices: unsigned lists read their largest value
/// (all bits set, as -1 is stored in two's complement) as -1.
fn signed_list(p: &Property) -> Option<Vec<i64>> {
    let all_ones = |v: u64, max: u64| if v == max { -1 } else { v as i64 };
    Some(match p {
        Property::ListChar(v) => v.iter().map(|&x| i64::from(x)).collect(),
        Property::ListUChar(v) => v.iter().map(|&x| all_ones(x.into(), 0xff)).collect(),
        Property::ListShort(v) => v.iter().map(|&x| i64::from(x)).collect(),
        Property::ListUShort(v) => v.iter().map(|&x| all_ones(x.into(), 0xffff)).collect(),
        Property::ListInt(v) => v.iter().map(|&x| i64::from(x)).collect(),
        Property::ListUInt(v) => v
            .iter()
            .map(|&x| all_ones(x.into(), u32::MAX.into()))
            .collect(),
        _ => return None,
    })
}

fn list(p: &Property) -> Option<Vec<u32>> {
    let as_u32 = |v: i64| u32::try_from(v).unwrap_or(u32::MAX);
    Some(match p {
        Property::ListChar(v) => v.iter().map(|&x| as_u32(i64::from(x))).collect(),
        Property::ListUChar(v) => v.iter().map(|&x| u32::from(x)).collect(),
        Property::ListShort(v) => v.iter().map(|&x| as_u32(i64::from(x))).collect(),
        Property::ListUShort(v) => v.iter().map(|&x| u32::from(x)).collect(),
        Property::ListInt(v) => v.iter().map(|&x| as_u32(i64::from(x))).collect(),
        Property::ListUInt(v) => v.clone(),
        _ => return None,
    })
}
