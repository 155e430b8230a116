//! Property tests of the geometric invariants: transforms invert, normals stay
//! perpendicular, hit points lie on the surfaces they report.

use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::TestCaseError;
use strahl::geometry::{
    Cuboid, Disk, Mesh, Polyhedron, RegularSolid, Shape, ShapeHit, Sphere, Torus,
};
use strahl::math::{DVec3, Ray, Transform};

/// Rays per case aimed inside the shape, so that every case checks hits.
const AIMED: usize = 8;
/// Fewer at meshes: each costs a search of every triangle alone.
const AIMED_AT_MESHES: usize = 4;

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

/// One offset in the cube [-1, 1]^3 for each aimed ray of a case.
fn aims() -> impl Strategy<Value = Vec<DVec3>> {
    proptest::collection::vec(vector(1.0), AIMED)
}

/// The ray from `origin` through `target`, with a unit direction.
fn aimed(origin: DVec3, target: DVec3) -> Result<Ray, TestCaseError> {
    let direction = (target - origin).try_normalize();
    // Only an origin on the target itself has no direction to it.
    prop_assume!(direction.is_some());
    Ok(Ray::new(origin, direction.unwrap()))
}

/// A triangle of the soup over `corners` and barycentric weights well inside
/// it (each at least a twentieth of their sum); proptest shrinks both.
fn triangle_point() -> impl Strategy<Value = (Index, [f64; 3])> {
    (any::<Index>(), [0.05..1.0f64, 0.05..1.0, 0.05..1.0])
}

/// The point `(which, weights)` names on a triangle of the soup over
/// `corners`, rejecting the case if that triangle is too thin to be drawn.
fn on_triangle(corners: &[DVec3], (which, w): &(Index, [f64; 3])) -> Result<DVec3, TestCaseError> {
    let first = 3 * which.index(corners.len() / 3);
    let [a, b, c] = [0, 1, 2].map(|i| corners[first + i]);
    // The mesh leaves out triangles without area; aiming at one proves nothing.
    prop_assume!((b - a).cross(c - a).length() > 1e-9);
    Ok((w[0] * a + w[1] * b + w[2] * c) / (w[0] + w[1] + w[2]))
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

    /// Each case's aimed rays pass through the sphere's inside, so all of
    /// them must hit it; the free ray is checked only where it hits.
    #[test]
    fn sphere_hits_lie_on_the_sphere(c in vector(100.0), r in 0.001..100.0f64, o in vector(300.0), d in unit_vector(), aims in aims()) {
        let s = Sphere::new(c, r);
        let on_sphere = |ray: &Ray, hit: ShapeHit| -> Result<(), TestCaseError> {
            let surf = s.surface(ray, &hit);
            prop_assert!(((surf.point - c).length() - r).abs() <= 1e-9 * (r + c.length()));
            prop_assert!((ray.at(hit.t) - surf.point).length() <= 1e-6 * (1.0 + o.length() + c.length()));
            prop_assert!((surf.normal.length() - 1.0).abs() < 1e-12);
            Ok(())
        };
        let free = Ray::new(o, d);
        if let Some(hit) = s.intersect(&free, f64::INFINITY) {
            on_sphere(&free, hit)?;
        }
        for a in aims {
            // Within 0.87 r of the centre: inside the sphere.
            let ray = aimed(o, c + 0.5 * r * a)?;
            let hit = s.intersect(&ray, f64::INFINITY);
            prop_assert!(hit.is_some(), "a ray aimed inside the sphere missed: {:?}", ray);
            on_sphere(&ray, hit.unwrap())?;
        }
    }

    /// As for the sphere: the aimed rays cross the box's inside and must hit.
    #[test]
    fn box_hits_lie_on_the_box(lo in vector(10.0), size in vector(10.0), o in vector(50.0), d in unit_vector(), aims in aims()) {
        let b = Cuboid::new(lo, lo + size.abs() + DVec3::splat(0.01));
        let on_box = |ray: &Ray, hit: ShapeHit| -> Result<(), TestCaseError> {
            let p = b.surface(ray, &hit).point;
            let tol = 1e-9 * (1.0 + o.length());
            let inside = p.cmpge(b.min - DVec3::splat(tol)).all() && p.cmple(b.max + DVec3::splat(tol)).all();
            prop_assert!(inside);
            let on_face = (0..3).any(|a| p[a] == b.min[a] || p[a] == b.max[a]);
            prop_assert!(on_face);
            Ok(())
        };
        let free = Ray::new(o, d);
        if let Some(hit) = b.intersect(&free, f64::INFINITY) {
            on_box(&free, hit)?;
        }
        for a in aims {
            // From a tenth to nine tenths of the way across on every axis.
            let ray = aimed(o, b.min + (b.max - b.min) * (DVec3::splat(0.5) + 0.4 * a))?;
            let hit = b.intersect(&ray, f64::INFINITY);
            prop_assert!(hit.is_some(), "a ray aimed inside the box missed: {:?}", ray);
            on_box(&ray, hit.unwrap())?;
        }
    }

    /// The aimed rays pass within the inscribed ball (radius at least 1/3
    /// for every regular solid), so all of them must hit.
    #[test]
    fn polyhedron_hits_are_on_a_face_and_inside_the_rest(which in 0usize..5, o in vector(10.0), d in unit_vector(), aims in aims()) {
        let solid = [RegularSolid::Tetrahedron, RegularSolid::Cube, RegularSolid::Octahedron,
                     RegularSolid::Dodecahedron, RegularSolid::Icosahedron][which];
        let p = Polyhedron::regular(solid);
        let on_solid = |ray: &Ray, hit: ShapeHit| -> Result<(), TestCaseError> {
            let point = p.surface(ray, &hit).point;
            // Every vertex has circumradius 1: the hit lies within the unit ball.
            prop_assert!(point.length() <= 1.0 + 1e-9);
            // On the nearest plane (a face) and on the inside of all the others.
            let outside = p.planes().map(|(n, d)| n.dot(point) + d).fold(f64::MIN, f64::max);
            prop_assert!(outside.abs() <= 1e-9 * (1.0 + o.length()), "{} from the surface", outside);
            prop_assert!(hit.t > 0.0);
            Ok(())
        };
        let free = Ray::new(o, d);
        if let Some(hit) = p.intersect(&free, f64::INFINITY) {
            on_solid(&free, hit)?;
        }
        for a in aims {
            // Within 0.26 of the centre: inside the inscribed ball.
            let ray = aimed(o, 0.15 * a)?;
            let hit = p.intersect(&ray, f64::INFINITY);
            prop_assert!(hit.is_some(), "a ray aimed inside the solid missed: {:?}", ray);
            on_solid(&ray, hit.unwrap())?;
        }
        // A ray from the centre always hits, at a distance between the inradius and 1.
        let from_centre = Ray::new(DVec3::ZERO, d);
        let hit = p.intersect(&from_centre, f64::INFINITY);
        prop_assert!(hit.is_some());
        let t = hit.unwrap().t;
        prop_assert!(t > 1.0 / 3.0 - 1e-12 && t <= 1.0 + 1e-12, "t = {}", t);
    }

    /// The aimed rays pass through the tube's inside (within 0.87 of its
    /// radius of its centre circle), so all of them must hit; every hit is
    /// on the surface, and the crossings enter and leave in turn, the first
    /// of them the nearest hit.
    #[test]
    fn torus_hits_lie_on_the_torus(big in 0.001..100.0f64, ratio in 0.001..0.99f64, o in vector(4.0), d in unit_vector(), angles in proptest::collection::vec(0.0..6.3f64, AIMED), aims in aims()) {
        let small = big * ratio;
        let torus = Torus::new(big, small);
        let o = o * big;
        let check = |ray: &Ray| -> Result<bool, TestCaseError> {
            let hit = torus.intersect(ray, f64::INFINITY);
            let mut out = Vec::new();
            let mut inside = torus.crossings(ray, f64::INFINITY, &mut out);
            prop_assert_eq!(hit.map(|h| h.t), out.first().map(|c| c.hit.t));
            for c in &out {
                prop_assert!(c.entering != inside);
                inside = c.entering;
                let p = ray.at(c.hit.t);
                let rho = (p.x * p.x + p.z * p.z).sqrt();
                let off = (rho - big).hypot(p.y) - small;
                prop_assert!(off.abs() <= 1e-9 * big, "{} off the surface", off);
            }
            prop_assert!(!inside, "still inside after the last crossing");
            if let Some(hit) = hit {
                let surf = torus.surface(ray, &hit);
                prop_assert!((surf.normal.length() - 1.0).abs() < 1e-12);
            }
            Ok(hit.is_some())
        };
        check(&Ray::new(o, d))?;
        for (a, theta) in aims.iter().zip(angles) {
            let centre = DVec3::new(theta.cos(), 0.0, theta.sin()) * big;
            let ray = aimed(o, centre + 0.5 * small * *a)?;
            prop_assert!(check(&ray)?, "a ray aimed inside the tube missed: {:?}", ray);
        }
    }

    /// Rays aimed at points of a disk (or annulus) hit there, from either side.
    #[test]
    fn disk_hits_are_where_aimed(c in vector(10.0), r in 0.01..10.0f64, hole in 0.0..0.9f64, o in vector(30.0), angles in proptest::collection::vec(0.0..6.3f64, AIMED), reach in proptest::collection::vec(0.0..1.0f64, AIMED)) {
        let disk = Disk::new(c, r, hole * r);
        for (theta, s) in angles.into_iter().zip(reach) {
            let at = hole * r + s * (r - hole * r);
            let target = c + DVec3::new(theta.cos(), 0.0, theta.sin()) * at;
            let ray = aimed(o, target)?;
            // Nearly along the plane, the target is beyond the reach of the
            // ray's own rounding.
            prop_assume!(ray.direction.y.abs() > 1e-3);
            let Some(hit) = disk.intersect(&ray, f64::INFINITY) else {
                // Only the rim and the hole's edge may be missed by rounding.
                prop_assert!(at > r * (1.0 - 1e-9) || at < hole * r * (1.0 + 1e-9) + 1e-300, "missed {}", target);
                continue;
            };
            let p = disk.surface(&ray, &hit).point;
            prop_assert!((p - target).length() <= 1e-9 * (1.0 + o.length() + c.length()), "{} vs {}", p, target);
            prop_assert_eq!(p.y, c.y);
        }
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
    /// search from the root does. The free ray may miss every triangle; the
    /// aimed rays reach a point on one at t = 1, so each must be blocked.
    #[test]
    fn mesh_shadow_search_from_any_triangle_agrees(
        corners in proptest::collection::vec(vector(10.0), 3..300),
        o in vector(15.0),
        d in vector(20.0),
        t_max in 0.01..2.0f64,
        start in 0u32..400,
        targets in proptest::collection::vec(triangle_point(), AIMED_AT_MESHES),
    ) {
        let triangles = soup(corners.len());
        let points: Vec<DVec3> = targets.iter().map(|t| on_triangle(&corners, t)).collect::<Result<_, _>>()?;
        let (mesh, _) = Mesh::new(corners, None, triangles);
        let ray = Ray::new(o, d);
        prop_assert_eq!(mesh.occludes_from(&ray, t_max, start), mesh.occludes(&ray, t_max));
        for target in points {
            let ray = Ray::new(o, target - o);
            prop_assert!(mesh.occludes(&ray, 1.5), "not blocked on the way to {}", target);
            prop_assert!(mesh.occludes_from(&ray, 1.5, start), "not blocked from {} on the way to {}", start, target);
        }
    }

    /// A mesh's nearest hit (its BVH, its leaves tested two triangles at a
    /// time) is the nearest of its triangles' hits tested one by one, each
    /// alone in a mesh of its own, to the bit; and it is blocked exactly
    /// when one of them is. The aimed rays reach a triangle at t = 1, so
    /// each has a nearest hit no further than that.
    #[test]
    fn mesh_hits_are_the_nearest_of_its_triangles_alone(
        corners in proptest::collection::vec(vector(10.0), 3..300),
        o in vector(15.0),
        d in vector(20.0),
        t_max in 0.01..4.0f64,
        targets in proptest::collection::vec(triangle_point(), AIMED_AT_MESHES),
    ) {
        let triangles = soup(corners.len());
        let points: Vec<DVec3> = targets.iter().map(|t| on_triangle(&corners, t)).collect::<Result<_, _>>()?;
        let alone: Vec<Mesh> = triangles
            .iter()
            .map(|t| Mesh::new(t.map(|i| corners[i as usize]).to_vec(), None, vec![[0, 1, 2]]).0)
            .collect();
        let (mesh, _) = Mesh::new(corners, None, triangles);
        let nearest_alone = |ray: &Ray, t_max: f64| {
            alone
                .iter()
                .filter_map(|m| m.intersect(ray, t_max))
                .map(|hit| hit.t)
                .min_by(f64::total_cmp)
        };
        let ray = Ray::new(o, d);
        let nearest = nearest_alone(&ray, t_max);
        prop_assert_eq!(mesh.intersect(&ray, t_max).map(|hit| hit.t), nearest);
        prop_assert_eq!(mesh.occludes(&ray, t_max), nearest.is_some());
        for target in points {
            let ray = Ray::new(o, target - o);
            let nearest = nearest_alone(&ray, 1.5);
            prop_assert!(nearest.is_some_and(|t| t <= 1.0 + 1e-9), "nearest {:?} on the way to {}", nearest, target);
            prop_assert_eq!(mesh.intersect(&ray, 1.5).map(|hit| hit.t), nearest);
            prop_assert!(mesh.occludes(&ray, 1.5));
        }
    }
}
