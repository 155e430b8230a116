//! PLY (ASCII and binary), read by ply-rs: the `vertex` element's `x y z` (and
//! `nx ny nz` if present) and the `face` element's `vertex_indices` (or
//! `vertex_index`) lists, polygons cut into triangles. PLY has no materials.

use super::{LoadedMesh, ModelError, Smoothing, build_mesh, triangulate};
use crate::math::DVec3;
use ply_rs::parser::Parser;
use ply_rs::ply::{DefaultElement, Property, PropertyAccess};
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

/// A ply-rs error as a model error. For text files ply-rs says "Line N: ...":
/// in the header, N is the file's line; in the data ("Couln't read element
/// line", sic), it counts one element's lines from 0 without saying which
/// element, and [`file_line`] finds the line of the file it means.
fn ply_error(path: &Path, e: &std::io::Error) -> ModelError {
    // ply-rs says either when binary data stops short: an early end, or a
    // list whose last values are missing.
    if e.kind() == std::io::ErrorKind::UnexpectedEof
        || e.to_string().starts_with("Couldn't find a list element")
    {
        return ModelError::new(
            path,
            None,
            "not a valid PLY file: it ends before the elements its header announces",
        );
    }
    let text = e.to_string();
    let first = text.lines().next().unwrap_or(&text).trim().to_owned();
    let Some((line, rest)) = first.split_once(": ").and_then(|(place, rest)| {
        Some((place.strip_prefix("Line ")?.parse::<usize>().ok()?, rest))
    }) else {
        return ModelError::new(path, None, format!("not a valid PLY file: {first}"));
    };
    if !rest.starts_with("Couln't read element line")
        && !rest.starts_with("Couldn't read element line")
    {
        return ModelError::new(path, Some(format!("line {line}")), rest.to_owned());
    }
    let place = match std::fs::read(path).ok().and_then(|b| file_line(&b, line)) {
        Some(line) => format!("line {line}"),
        None => format!("data line {line} of an element"),
    };
    ModelError::new(
        path,
        Some(place),
        "cannot read the element's values there (expected finite numbers, as many as the \
         header's properties)",
    )
}

/// The line of an ASCII PLY file (from 1) that holds data line `index` of the
/// element whose data does not parse there. Each element with more than
/// `index` entries has one candidate line; the first that is not a row of
/// finite numbers of the element's length is it, or the only candidate.
fn file_line(bytes: &[u8], index: usize) -> Option<usize> {
    let text = String::from_utf8_lossy(bytes);
    let lines: Vec<&str> = text.lines().collect();
    let header = lines.iter().position(|l| l.trim() == "end_header")? + 1;
    // (count, scalar properties, has a list) per element, in order.
    let mut elements: Vec<(usize, usize, bool)> = Vec::new();
    for line in &lines[..header] {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            ["element", _, count] => elements.push((count.parse().ok()?, 0, false)),
            ["property", "list", ..] => elements.last_mut()?.2 = true,
            ["property", ..] => elements.last_mut()?.1 += 1,
            _ => {}
        }
    }
    let mut start = header;
    let mut candidates = Vec::new();
    for &(count, scalars, has_list) in &elements {
        if index < count {
            candidates.push((start + index, scalars, has_list));
        }
        start = start.checked_add(count)?;
    }
    let broken = |&&(at, scalars, has_list): &&(usize, usize, bool)| {
        let Some(line) = lines.get(at) else {
            return true;
        };
        let words: Vec<&str> = line.split_whitespace().collect();
        let numbers = words
            .iter()
            .all(|w| w.parse::<f64>().is_ok_and(f64::is_finite));
        // A list (taken to be the last property) holds its length first.
        let length = match has_list {
            false => Some(scalars),
            true => words
                .get(scalars)
                .and_then(|n| n.parse::<usize>().ok())
                .and_then(|n| n.checked_add(scalars + 1)),
        };
        !numbers || length != Some(words.len())
    };
    let chosen = match candidates.as_slice() {
        [only] => only,
        many => many.iter().find(broken)?,
    };
    Some(chosen.0 + 1)
}

pub(super) fn load(path: &Path, smoothing: Smoothing) -> Result<Vec<LoadedMesh>, ModelError> {
    let file = std::fs::File::open(path).map_err(|e| ModelError::new(path, None, e.to_string()))?;
    let mut reader = std::io::BufReader::new(file);
    // One parser per kind of element keeps each vertex and face small (the
    // default element of ply-rs is a map of names for every vertex).
    let vertex_parser = Parser::<PlyVertex>::new();
    let face_parser = Parser::<PlyFace>::new();
    let other_parser = Parser::<DefaultElement>::new();
    let header = vertex_parser
        .read_header(&mut reader)
        .map_err(|e| ply_error(path, &e))?;
    let (mut vertex_elements, mut face_elements) = (Vec::new(), Vec::new());
    for element in header.elements.values() {
        match element.name.as_str() {
            "vertex" => {
                vertex_elements = vertex_parser
                    .read_payload_for_element(&mut reader, element, &header)
                    .map_err(|e| ply_error(path, &e))?;
            }
            "face" => {
                face_elements = face_parser
                    .read_payload_for_element(&mut reader, element, &header)
                    .map_err(|e| ply_error(path, &e))?;
            }
            _ => {
                other_parser
                    .read_payload_for_element(&mut reader, element, &header)
                    .map_err(|e| ply_error(path, &e))?;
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

#[cfg(test)]
mod tests {
    use super::file_line;

    /// Nine lines of header, then three vertices (file lines 10 to 12) and two
    /// faces (13 and 14).
    const HEADER: &str = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n\
                          property float y\nproperty float z\nelement face 2\n\
                          property list uchar int vertex_indices\nend_header\n";

    #[test]
    fn a_data_line_is_traced_to_the_element_that_breaks_there() {
        let file = |vertices: &str, faces: &str| format!("{HEADER}{vertices}{faces}");
        let good_vertices = "0 0 0\n1 0 0\n0 1 0\n";
        // Data line 1 of both elements: the vertex on line 11 is fine, so the
        // face on line 14 is the one meant.
        let text = file(good_vertices, "3 0 1 2\n3 0 x 2\n");
        assert_eq!(file_line(text.as_bytes(), 1), Some(14));
        // A list shorter than its count breaks it too.
        let text = file(good_vertices, "3 0 1 2\n3 0 1\n");
        assert_eq!(file_line(text.as_bytes(), 1), Some(14));
        // The vertex breaking first is found first.
        let text = file("0 0 0\n1 nan 0\n0 1 0\n", "3 0 1 2\n3 0 x 2\n");
        assert_eq!(file_line(text.as_bytes(), 1), Some(11));
        // Data line 2 exists only for the vertices.
        let text = file("0 0 0\n1 0 0\n0 one 0\n", "3 0 1 2\n3 0 1 2\n");
        assert_eq!(file_line(text.as_bytes(), 2), Some(12));
    }
}
