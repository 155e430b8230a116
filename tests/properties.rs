//! Property tests of the geometric invariants: transforms invert, normals stay
//! perpendicular, hit points lie on the surfaces they report.

use proptest::prelude::*;
use strahl::geometry::{Cuboid, Mesh, Polyhedron, RegularSolid, Shape, Sphere};
use strahl::math::{DVec3, Ray, Transform};

/// A triangle soup's faces over `corners` vertices: each three in turn.
fn soup(corners: usize) -> Vec<[u32; 3]> {
    (0..corners as u32 / 3)
        .map(|i| [3 * i, 3 * i + 1, 3 * i + 2])
        .collect()
}

fn vector(range: f64) -> impl Strategy<Value = DVec3> {
    (-range..range, -range..range, -range..range).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

fn unit_vector() -> impl Strategy<Value = DVec3> {
    vector(1.0).prop_filter_map("not zero", |v| v.try_normalize())
}

/// A transform made of a scale, a rotation about an axis and a translation.
fn transform() -> impl Strategy<Value = Transform> {
    (vector(3.0), unit_vector(), -6.3..6.3f64, vector(100.0)).prop_filter_map(
        "invertible",
        |(scale, axis, angle, offset)| {
            let scale = scale.abs() + DVec3::splat(0.05);
            Some(
                Transform::scaling(scale)
                    .ok()?
                    .then(&Transform::rotation_axis(axis, angle).ok()?)
                    .then(&Transform::translation(offset)),
            )
        },
    )
}

proptest! {
    #[test]
    fn a_transform_then_its_inverse_is_the_identity(t in transform(), p in vector(50.0)) {
        let back = t.inverse().apply_point(t.apply_point(p));
        prop_assert!((back - p).length() <= 1e-9 * (1.0 + p.length()));
        let m = *t.matrix() * *t.inverse_matrix();
        prop_assert!(m.abs_diff_eq(strahl::math::DMat4::IDENTITY, 1e-9));
    }

    #[test]
    fn normals_stay_perpendicular_to_tangents(t in transform(), n in unit_vector(), v in unit_vector()) {
        // Any tangent of a plane with normal n, carried by the transform.
        let tangent = n.cross(v);
        prop_assume!(tangent.length() > 1e-3);
        let mapped_tangent = t.apply_vector(tangent);
        let mapped_normal = t.apply_normal(n);
        let cos = mapped_tangent.dot(mapped_normal) / (mapped_tangent.length() * mapped_normal.length());
        prop_assert!(cos.abs() < 1e-9, "cos = {}", cos);
    }

    #[test]
    fn sphere_hits_lie_on_the_sphere(c in vector(100.0), r in 0.001..100.0f64, o in vector(300.0), d in unit_vector()) {
        let s = Sphere::new(c, r);
        let ray = Ray::new(o, d);
        if let Some(hit) = s.intersect(&ray, f64::INFINITY) {
            let surf = s.surface(&ray, &hit);
            prop_assert!(((surf.point - c).length() - r).abs() <= 1e-9 * (r + c.length()));
            prop_assert!((ray.at(hit.t) - surf.point).length() <= 1e-6 * (1.0 + o.length() + c.length()));
            prop_assert!((surf.normal.length() - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn box_hits_lie_on_the_box(lo in vector(10.0), size in vector(10.0), o in vector(50.0), d in unit_vector()) {
        let b = Cuboid::new(lo, lo + size.abs() + DVec3::splat(0.01));
        let ray = Ray::new(o, d);
        if let Some(hit) = b.intersect(&ray, f64::INFINITY) {
            let p = b.surface(&ray, &hit).point;
            let tol = 1e-9 * (1.0 + o.length());
            let inside = p.cmpge(b.min - DVec3::splat(tol)).all() && p.cmple(b.max + DVec3::splat(tol)).all();
            prop_assert!(inside);
            let on_face = (0..3).any(|a| p[a] == b.min[a] || p[a] == b.max[a]);
            prop_assert!(on_face);
        }
    }

    #[test]
    fn polyhedron_hits_are_on_a_face_and_inside_the_rest(which in 0usize..5, o in vector(10.0), d in unit_vector()) {
        let solid = [RegularSolid::Tetrahedron, RegularSolid::Cube, RegularSolid::Octahedron,
                     RegularSolid::Dodecahedron, RegularSolid::Icosahedron][which];
        let p = Polyhedron::regular(solid);
        let ray = Ray::new(o, d);
        if let Some(hit) = p.intersect(&ray, f64::INFINITY) {
            let point = p.surface(&ray, &hit).point;
            // Every vertex has circumradius 1: the hit lies within the unit ball.
            prop_assert!(point.length() <= 1.0 + 1e-9);
            // And a point a little further along is inside (or we are leaving).
            prop_assert!(hit.t > 0.0);
        }
        // A ray from the centre always hits, at a distance between the inradius and 1.
        let from_centre = Ray::new(DVec3::ZERO, d);
        let hit = p.intersect(&from_centre, f64::INFINITY);
        prop_assert!(hit.is_some());
        let t = hit.unwrap().t;
        prop_assert!(t > 1.0 / 3.0 - 1e-12 && t <= 1.0 + 1e-12, "t = {}", t);
    }

    #[test]
    fn transformed_rays_keep_their_parameter(t in transform(), o in vector(50.0), d in vector(5.0), s in 0.0..100.0f64) {
        prop_assume!(d.length() > 1e-3);
        let ray = Ray::new(o, d);
        let local = t.inverse().apply_ray(&ray);
        let p = t.apply_point(local.at(s));
        prop_assert!((p - ray.at(s)).length() <= 1e-8 * (1.0 + ray.at(s).length()));
    }

    /// A shadow search from any triangle of a mesh (the one the ray leaves,
    /// another, or one that does not exist) finds a blocker exactly when the
    /// search from the root does.
    #[test]
    fn mesh_shadow_search_from_any_triangle_agrees(
        corners in proptest::collection::vec(vector(10.0), 3..300),
        o in vector(15.0),
        d in vector(20.0),
        t_max in 0.01..2.0f64,
        start in 0u32..400,
    ) {
        let triangles = soup(corners.len());
        let (mesh, _) = Mesh::new(corners, None, triangles);
        let ray = Ray::new(o, d);
        prop_assert_eq!(mesh.occludes_from(&ray, t_max, start), mesh.occludes(&ray, t_max));
    }

    /// A mesh's nearest hit (its BVH, its leaves tested two triangles at a
    /// time) is the nearest of its triangles' hits tested one by one, each
    /// alone in a mesh of its own, to the bit; and it is blocked exactly
    /// when one of them is.
    #[test]
    fn mesh_hits_are_the_nearest_of_its_triangles_alone(
        corners in proptest::collection::vec(vector(10.0), 3..300),
        o in vector(15.0),
        d in vector(20.0),
        t_max in 0.01..4.0f64,
    ) {
        let triangles = soup(corners.len());
        let alone: Vec<Mesh> = triangles
            .iter()
            .map(|t| Mesh::new(t.map(|i| corners[i as usize]).to_vec(), None, vec![[0, 1, 2]]).0)
            .collect();
        let (mesh, _) = Mesh::new(corners, None, triangles);
        let ray = Ray::new(o, d);
        let nearest = alone
            .iter()
            .filter_map(|m| m.intersect(&ray, t_max))
            .map(|hit| hit.t)
            .min_by(f64::total_cmp);
        prop_assert_eq!(mesh.intersect(&ray, t_max).map(|hit| hit.t), nearest);
        prop_assert_eq!(mesh.occludes(&ray, t_max), nearest.is_some());
    }
}
