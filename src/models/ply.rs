//! PLY (ASCII and binary), read by ply-rs: the `vertex` element's `x y z` (and
//! `nx ny nz` if present) and the `face` element's `vertex_indices` (or
//! `vertex_index`) lists, polygons cut into triangles. PLY has no materials.

use super::{LoadedMesh, ModelError, Smoothing, build_mesh, triangulate};
use crate::math::DVec3;
use ply_rs::parser::Parser;
use ply_rs::ply::{
    DefaultElement, ElementDef, Encoding, Header, Property, PropertyAccess, PropertyType,
};
use std::io::BufRead;
use std::path::Path;

/// A vertex as read: position and, if the file has them, normal.
#[derive(Default)]
struct PlyVertex {
    position: [Option<f64>; 3],
    normal: [Option<f64>; 3],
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

/// A ply-rs header error as a model error: ply-rs says "Line N: ..." with
/// N the file's line.
fn header_error(path: &Path, e: &std::io::Error) -> ModelError {
    let text = e.to_string();
    let first = text.lines().next().unwrap_or(&text).trim().to_owned();
    match first
        .split_once(": ")
        .and_then(|(place, rest)| Some((place.strip_prefix("Line ")?.parse::<usize>().ok()?, rest)))
    {
        Some((line, rest)) => ModelError::new(path, Some(format!("line {line}")), rest.to_owned()),
        None => ModelError::new(path, None, format!("not a valid PLY file: {first}")),
    }
}

/// The error for a file that ends inside `element`'s data.
fn ends_early(path: &Path, element: &ElementDef, read: Option<usize>) -> ModelError {
    let read = read.map_or_else(String::new, |n| format!("after {n} of them, "));
    ModelError::new(
        path,
        Some(format!("element {}", element.name)),
        format!(
            "not a valid PLY file: it ends {read}before the {} `{}` elements its header announces",
            element.count, element.name
        ),
    )
}

/// Reads the data of `element`. Binary data goes to ply-rs whole. Text is
/// read here line by line, each line parsed by ply-rs, so that an error can
/// name the file's line (ply-rs counts lines within an element without
/// saying which), and so that a row of numbers some of which are `nan` or
/// `inf`, which ply-rs's number grammar refuses, is read as written: the
/// mesh then skips and reports its triangles, as for a binary file.
fn read_element<E: PropertyAccess>(
    path: &Path,
    reader: &mut impl BufRead,
    header: &Header,
    element: &ElementDef,
    next_line: &mut usize,
) -> Result<Vec<E>, ModelError> {
    let parser = Parser::<E>::new();
    if header.encoding != Encoding::Ascii {
        return parser
            .read_payload_for_element(reader, element, header)
            .map_err(|e| {
                // ply-rs says either when binary data stops short: an early
                // end, or a list whose last values are missing.
                if e.kind() == std::io::ErrorKind::UnexpectedEof
                    || e.to_string().starts_with("Couldn't find a list element")
                {
                    ends_early(path, element, None)
                } else {
                    let text = e.to_string();
                    let first = text.lines().next().unwrap_or(&text).trim();
                    ModelError::new(path, None, format!("not a valid PLY file: {first}"))
                }
            });
    }
    let mut elements = Vec::with_capacity(element.count.min(1 << 12));
    let mut line = String::new();
    for i in 0..element.count {
        line.clear();
        match reader.read_line(&mut line) {
            Ok(0) => return Err(ends_early(path, element, Some(i))),
            Ok(_) => {}
            Err(e) => {
                return Err(ModelError::new(
                    path,
                    Some(format!("line {next_line}")),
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
                Some(format!("line {next_line}")),
                format!(
                    "cannot read `{}` {i} there: expected {} as the header declares",
                    element.name,
                    expected_values(element)
                ),
            ));
        };
        elements.push(read);
        *next_line += 1;
    }
    Ok(elements)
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
        .map(|(name, p)| match p.data_type {
            PropertyType::Scalar(_) => format!("`{name}`"),
            PropertyType::List(..) => format!("`{name}` (a count, then as many values)"),
        })
        .collect();
    values.join(", ")
}

/// Reads the header's lines up to `end_header` and returns how many there
/// are, after checking what ply-rs would not survive: its header grammar
/// unwraps every whole number as a `u64`, so one of 20 digits made it panic.
fn scan_header(path: &Path) -> Result<usize, ModelError> {
    let file = std::fs::File::open(path).map_err(|e| ModelError::new(path, None, e.to_string()))?;
    let mut count = 0;
    for line in std::io::BufReader::new(file).split(b'\n') {
        let Ok(line) = line else { break };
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
                Some(format!("line {count}")),
                format!("the number {shown}{cut} is too large"),
            ));
        }
    }
    Ok(count)
}

/// Refuses the binary elements ply-rs would read without end: one without
/// properties takes no bytes, so any count of them "fits" (10^18 of them
/// took forever), and no element takes less than a byte.
fn check_binary_counts(path: &Path, header: &Header) -> Result<(), ModelError> {
    let size = std::fs::metadata(path).map_or(u64::MAX, |m| m.len());
    for element in header.elements.values() {
        let place = Some(format!("element {}", element.name));
        if element.count > 0 && element.properties.is_empty() {
            return Err(ModelError::new(path, place, "has no properties"));
        }
        if element.count as u64 > size {
            return Err(ModelError::new(
                path,
                place,
                format!(
                    "announces {} elements, more than the file's {size} bytes can hold",
                    element.count
                ),
            ));
        }
    }
    Ok(())
}

pub(super) fn load(path: &Path, smoothing: Smoothing) -> Result<Vec<LoadedMesh>, ModelError> {
    let header_lines = scan_header(path)?;
    let file = std::fs::File::open(path).map_err(|e| ModelError::new(path, None, e.to_string()))?;
    let mut reader = std::io::BufReader::new(file);
    let header = Parser::<PlyVertex>::new()
        .read_header(&mut reader)
        .map_err(|e| header_error(path, &e))?;
    if header.encoding != Encoding::Ascii {
        check_binary_counts(path, &header)?;
    }
    // The file's line of the next text data line.
    let mut next_line = header_lines + 1;
    // One type of element per kind keeps each vertex and face small (the
    // default element of ply-rs is a map of names for every vertex).
    let (mut vertex_elements, mut face_elements) = (Vec::new(), Vec::new());
    for element in header.elements.values() {
        let (at, reader) = (&mut next_line, &mut reader);
        match element.name.as_str() {
            "vertex" => {
                vertex_elements = read_element::<PlyVertex>(path, reader, &header, element, at)?
            }
            "face" => face_elements = read_element::<PlyFace>(path, reader, &header, element, at)?,
            _ => {
                read_element::<DefaultElement>(path, reader, &header, element, at)?;
            }
        }
    }
    if vertex_elements.is_empty() {
        return Err(ModelError::new(
            path,
            Some("element vertex".into()),
            "the file has no vertices",
        ));
    }
    let mut vertices = Vec::with_capacity(vertex_elements.len());
    let mut normals = Vec::with_capacity(vertex_elements.len());
    let mut has_normals = true;
    for (i, v) in vertex_elements.iter().enumerate() {
        let [Some(x), Some(y), Some(z)] = v.position else {
            return Err(ModelError::new(
                path,
                Some(format!("vertex {i}")),
                "a vertex needs numbers x, y and z",
            ));
        };
        vertices.push(DVec3::new(x, y, z));
        match v.normal {
            [Some(a), Some(b), Some(c)] => normals.push(DVec3::new(a, b, c)),
            _ => has_normals = false,
        }
    }
    drop(vertex_elements);
    let mut triangles = Vec::with_capacity(face_elements.len());
    for (i, f) in face_elements.iter().enumerate() {
        let Some(indices) = &f.indices else {
            return Err(ModelError::new(
                path,
                Some(format!("face {i}")),
                "a face needs a list `vertex_indices`",
            ));
        };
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
    let name = path
        .file_stem()
        .map_or_else(|| "ply".into(), |s| s.to_string_lossy().into_owned());
    let normals = has_normals.then_some(normals);
    Ok(vec![build_mesh(
        name, vertices, normals, triangles, smoothing, None,
    )])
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
