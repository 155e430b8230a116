//! Any bytes given as a model file (OBJ, PLY, STL, glTF or GLB) must load or
//! be refused with an error. The first byte picks the format; the rest is
//! the file. A mesh that loads from OBJ, PLY or STL is then traced: rays at
//! it from around its box, their nearest hits' surfaces, and shadow rays
//! back from those hits, searched plainly and climbing from the triangle
//! hit, which must agree.
#![no_main]

use libfuzzer_sys::fuzz_target;
use strahl::geometry::{Mesh, Shape};
use strahl::math::{DVec3, Ray};
use strahl::models::{Smoothing, load_gltf, load_meshes};

/// 72 rays: from the corners of a box twice the mesh's size, towards its
/// centre and the corners of a box 0.4 times its size.
fn trace(mesh: &Mesh) {
    let Some(bounds) = mesh.bounds() else { return };
    let centre = bounds.centroid();
    let size = bounds.size().max(DVec3::splat(1e-9));
    let within_box_test_range = bounds.min.abs().max(bounds.max.abs()).max_element() < 1e37;
    let corner = |k: u32| {
        DVec3::new(
            f64::from(k & 1) - 0.5,
            f64::from(k >> 1 & 1) - 0.5,
            f64::from(k >> 2 & 1) - 0.5,
        )
    };
    for from in 0..8 {
        let origin = centre + 2.0 * size * corner(from);
        for to in 0..9 {
            let target = if to == 8 {
                centre
            } else {
                centre + 0.4 * size * corner(to)
            };
            let ray = Ray::new(origin, target - origin);
            let Some(hit) = mesh.intersect(&ray, f64::INFINITY) else {
                continue;
            };
            let surface = mesh.surface(&ray, &hit);
            let back = Ray::new(surface.point, origin - surface.point);
            let plain = mesh.occludes(&back, 1.0);
            let climbing = mesh.occludes_from(&back, 1.0, hit.face);
            // Beyond 10^38 the box test moves the origin (`MAX_COORDINATE`
            // in the BVH), so a plain search may pass by a triangle the ray
            // starts on, which the climb tests first. Both are searched there
            // too, for panics and hangs, but not compared.
            if within_box_test_range {
                assert_eq!(plain, climbing);
            }
        }
    }
}

fuzz_target!(|data: &[u8]| {
    let Some((&kind, file)) = data.split_first() else {
        return;
    };
    let extension = ["obj", "ply", "stl", "gltf", "glb"][usize::from(kind % 5)];
    let Ok(dir) = tempfile::tempdir() else {
        return;
    };
    let path = dir.path().join(format!("fuzz.{extension}"));
    if std::fs::write(&path, file).is_err() {
        return;
    }
    if kind % 5 < 3 {
        if let Ok(file) = load_meshes(&path, Smoothing::Smooth) {
            file.meshes.iter().for_each(|m| trace(&m.mesh));
        }
    } else {
        // Its meshes are built by the same `Mesh::new` as the others'.
        let _ = load_gltf(&path);
    }
});
