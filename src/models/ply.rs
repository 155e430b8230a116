//! PLY (ASCII and binary), read by ply-rs: the `vertex` element's `x y z` (and
//! `nx ny nz` if present) and the `face` element's `vertex_indices` (or
//! `vertex_index`) lists, polygons cut into triangles. PLY has no materials.

use super::{LoadedMesh, ModelError, Smoothing, build_mesh, triangulate};
use crate::math::DVec3;
use ply_rs::ply::{DefaultElement, Property};
use std::path::Path;

pub(super) fn load(path: &Path, smoothing: Smoothing) -> Result<Vec<LoadedMesh>, ModelError> {
    let file = std::fs::File::open(path).map_err(|e| ModelError::new(path, None, e.to_string()))?;
    let mut reader = std::io::BufReader::new(file);
    let parser = ply_rs::parser::Parser::<DefaultElement>::new();
    let ply = parser.read_ply(&mut reader).map_err(|e| {
        // ply-rs says "Line N: ..." for errors in text files: keep the line as the place.
        let text = e.to_string();
        let first = text.lines().next().unwrap_or(&text).trim().to_owned();
        match first.split_once(": ") {
            Some((place, rest)) if place.starts_with("Line ") => {
                ModelError::new(path, Some(place.to_lowercase()), rest.to_owned())
            }
            _ => ModelError::new(path, None, format!("not a valid PLY file: {first}")),
        }
    })?;
    let empty = Vec::new();
    let vertex_elements = ply.payload.get("vertex").unwrap_or(&empty);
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
        let coord = |name: &str| v.get(name).and_then(scalar);
        let (Some(x), Some(y), Some(z)) = (coord("x"), coord("y"), coord("z")) else {
            return Err(ModelError::new(
                path,
                Some(format!("vertex {i}")),
                "a vertex needs numbers x, y and z",
            ));
        };
        vertices.push(DVec3::new(x, y, z));
        match (coord("nx"), coord("ny"), coord("nz")) {
            (Some(a), Some(b), Some(c)) => normals.push(DVec3::new(a, b, c)),
            _ => has_normals = false,
        }
    }
    let mut triangles = Vec::new();
    for (i, f) in ply.payload.get("face").unwrap_or(&empty).iter().enumerate() {
        let Some(indices) = f
            .get("vertex_indices")
            .or_else(|| f.get("vertex_index"))
            .and_then(list)
        else {
            return Err(ModelError::new(
                path,
                Some(format!("face {i}")),
                "a face needs a list `vertex_indices`",
            ));
        };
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
