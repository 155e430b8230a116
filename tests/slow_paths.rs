//! Inputs small for the work they once took: a polyhedron of the most planes
//! allowed, a scene that repeats one through YAML aliases, and NFF polygons of
//! many corners. Each result is checked against an oracle of its own; none is
//! timed.

use std::path::Path;
use strahl::format;
use strahl::geometry::{Mesh, Polyhedron, Primitive, Shape};
use strahl::math::{Aabb, DMat3, DVec3, Ray};
use strahl::scene::NodeContent;

/// Planes touching the unit sphere at 256 points spread by the golden angle,
/// written to six decimals as a scene file would have them.
fn sphere_planes() -> Vec<[f64; 4]> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..256)
        .map(|i| {
            let z = 1.0 - 2.0 * (f64::from(i) + 0.5) / 256.0;
            let r = (1.0 - z * z).sqrt();
            let angle = golden * f64::from(i);
            let round = |x: f64| (x * 1e6).round() / 1e6;
            [
                round(r * angle.cos()),
                round(r * angle.sin()),
                round(z),
                -1.0,
            ]
        })
        .collect()
}

/// The corners found independently of the library: each triple of planes
/// solved by inverting its matrix, kept if inside every plane to within 1e-9.
fn oracle_corners(planes: &[(DVec3, f64)]) -> Vec<DVec3> {
    let n = planes.len();
    let mut corners = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            for k in j + 1..n {
                let m = DMat3::from_cols(planes[i].0, planes[j].0, planes[k].0).transpose();
                if m.determinant().abs() < 1e-9 {
                    continue;
                }
                let p = m.inverse() * -DVec3::new(planes[i].1, planes[j].1, planes[k].1);
                if planes.iter().all(|&(n, d)| n.dot(p) + d <= 1e-9) {
                    corners.push(p);
                }
            }
        }
    }
    corners
}

/// Checks that the corners lie on three planes or more and inside all, and
/// that they span `bounds`.
fn assert_bounds_of_corners(planes: &[(DVec3, f64)], corners: &[DVec3], bounds: Aabb) {
    assert!(corners.len() >= 4, "{} corners", corners.len());
    for c in corners {
        let on = planes
            .iter()
            .filter(|&&(n, d)| (n.dot(*c) + d).abs() <= 1e-9)
            .count();
        assert!(on >= 3, "{c} lies on {on} planes");
        assert!(planes.iter().all(|&(n, d)| n.dot(*c) + d <= 1e-9), "{c}");
    }
    let spanned = corners.iter().fold(Aabb::EMPTY, |b, &c| b.including(c));
    assert!(
        (spanned.min - bounds.min).abs().max_element() < 1e-9
            && (spanned.max - bounds.max).abs().max_element() < 1e-9,
        "bounds {bounds:?}, corners span {spanned:?}"
    );
}

fn planes_of(polyhedron: &Polyhedron) -> Vec<(DVec3, f64)> {
    polyhedron.planes().collect()
}

#[test]
fn a_polyhedron_of_256_planes_is_bounded_by_its_corners() {
    let polyhedron = Polyhedron::from_planes(&sphere_planes()).unwrap();
    assert_eq!(polyhedron.plane_count(), 256);
    let planes = planes_of(&polyhedron);
    let bounds = polyhedron.bounds().unwrap();
    assert_bounds_of_corners(&planes, &oracle_corners(&planes), bounds);
    // Rays from all around meet the surface inside the bounds, on a plane.
    for i in 0..200 {
        let h = strahl::sampling::mix(i);
        let dir = DVec3::new(
            (h & 0xffff) as f64 - 32767.5,
            ((h >> 16) & 0xffff) as f64 - 32767.5,
            ((h >> 32) & 0xffff) as f64 - 32767.5,
        )
        .normalize();
        let ray = Ray::new(-5.0 * dir, dir);
        let hit = polyhedron.intersect(&ray, f64::INFINITY).expect("a hit");
        let p = ray.at(hit.t);
        assert!(
            (p.max(bounds.max) - bounds.max).max_element() < 1e-9
                && (bounds.min - p.min(bounds.min)).max_element() < 1e-9,
            "{p} outside {bounds:?}"
        );
        let on = planes.iter().any(|&(n, d)| (n.dot(p) + d).abs() < 1e-9);
        assert!(on, "{p} on no plane");
    }
}

#[test]
fn a_scene_repeating_the_polyhedron_through_aliases_loads_every_copy() {
    let planes: Vec<String> = sphere_planes()
        .iter()
        .map(|p| format!("[{}, {}, {}, {}]", p[0], p[1], p[2], p[3]))
        .collect();
    let mut yaml = format!(
        "camera: {{ position: [0, 0, 6], look_at: [0, 0, 0] }}\n\
         objects:\n  - &p {{ polyhedron: {{ planes: [{}] }} }}\n",
        planes.join(", ")
    );
    // 778 copies: as many as the alias expansion bound lets a file of this
    // size make; the format builds one and shares it.
    yaml.push_str(&"  - *p\n".repeat(777));
    assert!(yaml.len() < 16_000, "{} bytes", yaml.len());
    let graph = format::load_str(&yaml, "aliases.yaml").unwrap_or_else(|e| panic!("{e}"));
    let copies: Vec<&Polyhedron> = graph
        .objects
        .iter()
        .map(|node| match &node.content {
            NodeContent::Shape(Primitive::Polyhedron(p)) => p,
            other => panic!("not a polyhedron: {other:?}"),
        })
        .collect();
    assert_eq!(copies.len(), 778);
    let bounds = copies[0].bounds().unwrap();
    assert!(copies.iter().all(|p| p.bounds() == Some(bounds)));
    let planes = planes_of(copies[0]);
    assert_bounds_of_corners(&planes, &oracle_corners(&planes), bounds);
    let scene = strahl::Scene::new(graph).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.summary().shapes.get("polyhedron"), Some(&778));
}

/// An NFF scene of one polygon `p` with these corners.
fn nff_polygon(corners: &[DVec3]) -> String {
    let mut text = String::from(
        "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 0.1\nresolution 16 16\n\
         l 4 6 5\nf 0.8 0.8 0.8 0.8 0.1 20 0 1\n",
    );
    text.push_str(&format!("p {}\n", corners.len()));
    for c in corners {
        text.push_str(&format!("{:?} {:?} {:?}\n", c.x, c.y, c.z));
    }
    text
}

/// The only mesh of the NFF file.
fn load_nff_mesh(dir: &Path, corners: &[DVec3]) -> std::sync::Arc<Mesh> {
    let path = dir.join("polygon.nff");
    std::fs::write(&path, nff_polygon(corners)).unwrap();
    let graph = format::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let meshes: Vec<_> = graph
        .objects
        .iter()
        .filter_map(|node| match &node.content {
            NodeContent::Shape(Primitive::Mesh(m)) => Some(m.clone()),
            _ => None,
        })
        .collect();
    assert_eq!(meshes.len(), 1);
    meshes[0].clone()
}

/// A corner in the plane spanned by the two axes, from 2D coordinates.
fn in_plane((u, v): (DVec3, DVec3), x: f64, y: f64) -> DVec3 {
    DVec3::new(0.5, -1.0, 2.0) + x * u + y * v
}

/// Whether (x, y) lies inside the polygon, by counting crossings.
fn in_polygon(polygon: &[(f64, f64)], (x, y): (f64, f64)) -> bool {
    let mut inside = false;
    for (i, &(ax, ay)) in polygon.iter().enumerate() {
        let (bx, by) = polygon[(i + 1) % polygon.len()];
        if (ay > y) != (by > y) && x < ax + (bx - ax) * (y - ay) / (by - ay) {
            inside = !inside;
        }
    }
    inside
}

/// Checks that the mesh's triangles turn the polygon's way, lie inside it,
/// cover its area exactly and cover each of `samples` points once or not at
/// all as it lies inside or out.
fn assert_covers(mesh: &Mesh, axes: (DVec3, DVec3), polygon: &[(f64, f64)], samples: usize) {
    let (u, v) = axes;
    let origin = in_plane(axes, 0.0, 0.0);
    let flat = |p: DVec3| ((p - origin).dot(u), (p - origin).dot(v));
    let triangles: Vec<[(f64, f64); 3]> = mesh
        .triangles()
        .iter()
        .map(|t| t.map(|i| flat(mesh.vertices()[i as usize])))
        .collect();
    let area =
        |[a, b, c]: [(f64, f64); 3]| 0.5 * ((b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0));
    assert!(
        triangles.iter().all(|&t| area(t) > 0.0),
        "a triangle turns the wrong way"
    );
    let shoelace: f64 = (0..polygon.len())
        .map(|i| {
            let ((ax, ay), (bx, by)) = (polygon[i], polygon[(i + 1) % polygon.len()]);
            0.5 * (ax * by - bx * ay)
        })
        .sum();
    let total: f64 = triangles.iter().map(|&t| area(t)).sum();
    assert!(
        (total - shoelace).abs() <= 1e-9 * shoelace,
        "{total} against {shoelace}"
    );
    for (k, t) in triangles
        .iter()
        .enumerate()
        .step_by(triangles.len() / 200 + 1)
    {
        let centroid = (
            (t[0].0 + t[1].0 + t[2].0) / 3.0,
            (t[0].1 + t[1].1 + t[2].1) / 3.0,
        );
        assert!(in_polygon(polygon, centroid), "triangle {k} lies outside");
    }
    let contains =
        |t: &[(f64, f64); 3], p: (f64, f64)| (0..3).all(|e| area([t[e], t[(e + 1) % 3], p]) > 0.0);
    for s in 0..samples as u64 {
        let h = strahl::sampling::mix(s + 1);
        let p = (
            2.4 * ((h & 0xffff) as f64 / 65535.0 - 0.5),
            2.4 * (((h >> 16) & 0xffff) as f64 / 65535.0 - 0.5),
        );
        let covering = triangles.iter().filter(|t| contains(t, p)).count();
        let expected = usize::from(in_polygon(polygon, p));
        assert_eq!(covering, expected, "point {p:?}");
    }
}

/// Axes of a tilted plane, so that the polygon is projected before clipping.
fn tilted() -> (DVec3, DVec3) {
    let u = DVec3::new(1.0, 0.2, -0.3).normalize();
    let v = u.cross(DVec3::new(0.1, 0.3, 1.0)).normalize();
    (u, v)
}

#[test]
fn an_nff_polygon_of_40_000_corners_is_covered_exactly() {
    // Convex: beyond MAX_CLIPPED corners a polygon is cut as a fan.
    let polygon: Vec<(f64, f64)> = (0..40_000)
        .map(|i| {
            let angle = std::f64::consts::TAU * f64::from(i) / 40_000.0;
            (angle.cos(), 0.7 * angle.sin())
        })
        .collect();
    let axes = tilted();
    let corners: Vec<DVec3> = polygon.iter().map(|&(x, y)| in_plane(axes, x, y)).collect();
    let dir = tempfile::tempdir().unwrap();
    let mesh = load_nff_mesh(dir.path(), &corners);
    assert_eq!(mesh.triangle_count(), 39_998);
    assert_covers(&mesh, axes, &polygon, 300);
}

#[test]
fn nff_polygons_with_many_reflex_corners_are_covered_exactly() {
    // A crescent, every outer corner's triangle holding an inner corner, and
    // a star, as many corners as are clipped.
    let k = 128;
    let step = std::f64::consts::PI / f64::from(k);
    let mut crescent: Vec<(f64, f64)> = (0..k)
        .map(|i| (f64::from(i) * step).sin_cos())
        .map(|(s, c)| (c, s - 0.5))
        .collect();
    crescent.extend((0..k).rev().map(|i| {
        let (s, c) = (f64::from(i) * step).sin_cos();
        (0.99999 * c, 0.99999 * s - 0.5)
    }));
    crescent.rotate_left(k as usize / 4);
    let star: Vec<(f64, f64)> = (0..256)
        .map(|i| {
            let angle = std::f64::consts::TAU * f64::from(i) / 256.0;
            let r = if i % 2 == 0 {
                1.0
            } else {
                0.45 + 0.1 * f64::from(i % 7) / 7.0
            };
            (r * angle.cos(), r * angle.sin())
        })
        .collect();
    let dir = tempfile::tempdir().unwrap();
    for polygon in [crescent, star] {
        let axes = tilted();
        let corners: Vec<DVec3> = polygon.iter().map(|&(x, y)| in_plane(axes, x, y)).collect();
        let mesh = load_nff_mesh(dir.path(), &corners);
        assert_eq!(mesh.triangle_count(), polygon.len() - 2);
        assert_covers(&mesh, axes, &polygon, 3000);
    }
}
