//! STL (ASCII or binary), read by stl_io. STL has no materials, and its facet
//! normals are ignored: facets are shaded flat, or smooth with normals computed
//! from the shared vertices when asked.

use super::{LoadedMesh, ModelError, Smoothing, build_mesh};
use crate::math::DVec3;
use std::path::Path;

pub(super) fn load(path: &Path, smoothing: Smoothing) -> Result<Vec<LoadedMesh>, ModelError> {
    let mut file =
        std::fs::File::open(path).map_err(|e| ModelError::new(path, None, e.to_string()))?;
    let mesh = stl_io::read_stl(&mut file)
        .map_err(|e| ModelError::new(path, None, format!("not a valid STL file: {e}")))?;
    let vertices: Vec<DVec3> = mesh
        .vertices
        .iter()
        .map(|v| DVec3::new(f64::from(v.0[0]), f64::from(v.0[1]), f64::from(v.0[2])))
        .collect();
    let triangles = mesh
        .faces
        .iter()
        .map(|f| f.vertices.map(|i| u32::try_from(i).unwrap_or(u32::MAX)))
        .collect();
    let name = path
        .file_stem()
        .map_or_else(|| "stl".into(), |s| s.to_string_lossy().into_owned());
    // STL's normals are per facet: there is nothing "as in file" to smooth with.
    let smoothing = if smoothing == Smoothing::AsInFile {
        Smoothing::Flat
    } else {
        smoothing
    };
    Ok(vec![build_mesh(
        name, vertices, None, triangles, smoothing, None,
    )])
}
