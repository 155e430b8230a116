use super::{Shape, ShapeHit, SurfacePoint};
use crate::math::{Aabb, DVec3, Ray};
use std::sync::Arc;

/// A convex polyhedron: the points with `n_i·p + d_i <= 0` for every plane `i`
/// (seed §3.3.2). The normals point outward.
///
/// Scene syntax: `polyhedron: { planes: [[A, B, C, D], ...] }` or
/// `polyhedron: { regular: dodecahedron }` (one of the five regular solids, with
/// unit circumradius, centred on the origin).
///
/// The ray is clipped against every half-space once, keeping the latest entry and
/// the earliest exit: O(n) per ray instead of the seed's O(n²) test of every
/// plane's contact point against all other planes.
#[derive(Clone, Debug, PartialEq)]
pub struct Polyhedron {
    /// Shared by every copy (instances copy shapes), and kept behind a pointer
    /// so that the enum of all shapes stays small.
    faces: Arc<Faces>,
}

#[derive(Debug, PartialEq)]
struct Faces {
    normals: Vec<DVec3>,
    offsets: Vec<f64>,
    bounds: Aabb,
}

/// Why a set of half-spaces does not make a polyhedron.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PolyhedronError {
    /// A plane's normal `(A, B, C)` is zero.
    #[error("plane {0} has a zero normal (A, B and C are all 0)")]
    ZeroNormal(usize),
    /// Too many planes to analyse.
    #[error("a polyhedron may have at most {max} planes, this one has {0}", max = Polyhedron::MAX_PLANES)]
    TooManyPlanes(usize),
    /// The half-spaces leave a region that extends to infinity.
    #[error("the planes do not enclose a bounded region (some direction leads out to infinity)")]
    Unbounded,
    /// The half-spaces have no point in common.
    #[error("the planes have no point in common: the polyhedron is empty")]
    Empty,
    /// The region is flat (a polygon, segment or point) and has no inside.
    #[error("the planes enclose no volume: the polyhedron is flat")]
    Flat,
}

/// Which of the five Platonic solids.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RegularSolid {
    /// 4 triangular faces.
    Tetrahedron,
    /// 6 square faces.
    Cube,
    /// 8 triangular faces.
    Octahedron,
    /// 12 pentagonal faces.
    Dodecahedron,
    /// 20 triangular faces.
    Icosahedron,
}

impl Polyhedron {
    /// The most planes a polyhedron may have: building it enumerates every triple
    /// of planes to find the vertices and bounds.
    pub const MAX_PLANES: usize = 256;

    /// A polyhedron from planes `[A, B, C, D]` (inside where `Ax + By + Cz + D <= 0`).
    pub fn from_planes(planes: &[[f64; 4]]) -> Result<Self, PolyhedronError> {
        if planes.len() > Self::MAX_PLANES {
            return Err(PolyhedronError::TooManyPlanes(planes.len()));
        }
        let mut normals = Vec::with_capacity(planes.len());
        let mut offsets = Vec::with_capacity(planes.len());
        for (i, &[a, b, c, d]) in planes.iter().enumerate() {
            let n = DVec3::new(a, b, c);
            let len = n.length();
            if len == 0.0 || !len.is_finite() {
                return Err(PolyhedronError::ZeroNormal(i));
            }
            normals.push(n / len);
            offsets.push(d / len);
        }
        if has_direction_to_infinity(&normals) {
            return Err(PolyhedronError::Unbounded);
        }
        let vertices = vertices(&normals, &offsets);
        if vertices.is_empty() {
            return Err(PolyhedronError::Empty);
        }
        let bounds = vertices.iter().fold(Aabb::EMPTY, |b, &v| b.including(v));
        let centroid = vertices.iter().sum::<DVec3>() / vertices.len() as f64;
        let size = bounds.size().length();
        let deepest = normals
            .iter()
            .zip(&offsets)
            .map(|(n, d)| n.dot(centroid) + d)
            .fold(f64::NEG_INFINITY, f64::max);
        if deepest >= -1e-9 * size || size == 0.0 {
            return Err(PolyhedronError::Flat);
        }
        Ok(Self {
            faces: Arc::new(Faces {
                normals,
                offsets,
                bounds,
            }),
        })
    }

    /// One of the regular solids with unit circumradius, centred on the origin.
    #[must_use]
    pub fn regular(solid: RegularSolid) -> Self {
        let phi = (1.0 + 5f64.sqrt()) / 2.0;
        let cube_corners: Vec<DVec3> = (0..8)
            .map(|i| {
                let s = |bit: u32| if i & (1 << bit) == 0 { -1.0 } else { 1.0 };
                DVec3::new(s(0), s(1), s(2))
            })
            .collect();
        let axes: Vec<DVec3> = [DVec3::X, DVec3::Y, DVec3::Z]
            .iter()
            .flat_map(|&a| [a, -a])
            .collect();
        // (0, ±φ, ±1) and its cyclic permutations: the icosahedron's vertices,
        // which point at the faces of the dodecahedron below.
        let icosahedral: Vec<DVec3> = cyclic_permutations(&signed_pairs(phi, 1.0));
        // (±1, ±1, ±1) with (0, ±1/φ, ±φ) cyclic: the dodecahedron's vertices.
        let mut dodecahedral = cube_corners.clone();
        dodecahedral.extend(cyclic_permutations(&signed_pairs(1.0 / phi, phi)));
        let tetrahedral: Vec<DVec3> = cube_corners
            .iter()
            .copied()
            .filter(|v| v.x * v.y * v.z > 0.0)
            .collect();
        // A solid's face normals point at the vertices of its dual.
        let (face_directions, vertices) = match solid {
            RegularSolid::Tetrahedron => (tetrahedral.iter().map(|&v| -v).collect(), tetrahedral),
            RegularSolid::Cube => (axes, cube_corners),
            RegularSolid::Octahedron => (cube_corners, axes),
            RegularSolid::Dodecahedron => (icosahedral, dodecahedral),
            RegularSolid::Icosahedron => (dodecahedral, icosahedral),
        };
        let vertices: Vec<DVec3> = vertices.iter().map(|v| v.normalize()).collect();
        let planes: Vec<[f64; 4]> = face_directions
            .iter()
            .map(|d| {
                let n = d.normalize();
                // The face lies where the vertices reach furthest along its normal.
                let inradius = vertices.iter().map(|v| n.dot(*v)).fold(f64::MIN, f64::max);
                [n.x, n.y, n.z, -inradius]
            })
            .collect();
        Self::from_planes(&planes).expect("the regular solids are valid polyhedra")
    }

    /// The bounding planes as (unit outward normal, offset): the inside is where
    /// `normal·p + offset <= 0` for all of them.
    pub fn planes(&self) -> impl Iterator<Item = (DVec3, f64)> + '_ {
        let faces = &*self.faces;
        faces
            .normals
            .iter()
            .copied()
            .zip(faces.offsets.iter().copied())
    }

    /// How many planes bound the polyhedron.
    #[must_use]
    pub fn plane_count(&self) -> usize {
        self.faces.normals.len()
    }

    /// The latest entry and earliest exit of the ray's line, with their planes.
    #[inline]
    fn clip(&self, ray: &Ray, t_max: f64) -> Option<(f64, u32, f64, u32)> {
        let mut t_enter = f64::NEG_INFINITY;
        let mut t_exit = f64::INFINITY;
        let (mut enter_face, mut exit_face) = (0u32, 0u32);
        let faces = &*self.faces;
        for (i, (n, d)) in faces.normals.iter().zip(&faces.offsets).enumerate() {
            let height = n.dot(ray.origin) + d; // > 0: outside this half-space
            let speed = n.dot(ray.direction); // < 0: moving inward
            if speed == 0.0 {
                if height > 0.0 {
                    return None; // parallel and outside
                }
                continue;
            }
            let t = -height / speed;
            if speed < 0.0 {
                if t > t_enter {
                    t_enter = t;
                    enter_face = i as u32;
                }
            } else if t < t_exit {
                t_exit = t;
                exit_face = i as u32;
            }
            if t_enter > t_exit || t_exit <= 0.0 || t_enter >= t_max {
                return None;
            }
        }
        Some((t_enter, enter_face, t_exit, exit_face))
    }
}

impl Shape for Polyhedron {
    #[inline]
    fn intersect(&self, ray: &Ray, t_max: f64) -> Option<ShapeHit> {
        let (t_enter, enter_face, t_exit, exit_face) = self.clip(ray, t_max)?;
        let (t, face) = if t_enter > 0.0 {
            (t_enter, enter_face)
        } else {
            (t_exit, exit_face)
        };
        (t > 0.0 && t < t_max).then_some(ShapeHit::at(t, face))
    }

    #[inline]
    fn surface(&self, ray: &Ray, hit: &ShapeHit) -> SurfacePoint {
        let n = self.faces.normals[hit.face as usize];
        let p = ray.at(hit.t);
        // Project onto the face's plane to remove the error along the normal.
        let point = p - (n.dot(p) + self.faces.offsets[hit.face as usize]) * n;
        SurfacePoint::flat(point, n)
    }

    fn bounds(&self) -> Option<Aabb> {
        Some(self.faces.bounds)
    }
}

/// `(0, ±a, ±b)` for all four sign combinations.
fn signed_pairs(a: f64, b: f64) -> Vec<DVec3> {
    [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
        .iter()
        .map(|(sa, sb)| DVec3::new(0.0, sa * a, sb * b))
        .collect()
}

/// Each vector with its coordinates rotated cyclically: (x, y, z), (z, x, y), (y, z, x).
fn cyclic_permutations(vs: &[DVec3]) -> Vec<DVec3> {
    vs.iter()
        .flat_map(|v| [*v, DVec3::new(v.z, v.x, v.y), DVec3::new(v.y, v.z, v.x)])
        .collect()
}

/// Whether some non-zero direction `u` has `n·u <= 0` for every normal, so that
/// walking along `u` never leaves the intersection of the half-spaces.
fn has_direction_to_infinity(normals: &[DVec3]) -> bool {
    // If the normals do not span space, any direction perpendicular to all is free.
    let spans_space = normals.iter().enumerate().any(|(i, a)| {
        normals[i + 1..].iter().enumerate().any(|(j, b)| {
            let ab = a.cross(*b);
            ab.length() > 1e-12
                && normals[i + j + 2..]
                    .iter()
                    .any(|c| ab.dot(*c).abs() > 1e-12)
        })
    });
    if !spans_space {
        return true;
    }
    // Otherwise the cone of free directions, if not just zero, has an edge along
    // the intersection of two of the planes: test both senses of each such line.
    normals.iter().enumerate().any(|(i, a)| {
        normals[i + 1..].iter().any(|b| {
            let Some(u) = a.cross(*b).try_normalize() else {
                return false;
            };
            [u, -u]
                .iter()
                .any(|dir| normals.iter().all(|n| n.dot(*dir) <= 1e-12))
        })
    })
}

/// The corners: the meeting points of three planes that lie inside all others.
fn vertices(normals: &[DVec3], offsets: &[f64]) -> Vec<DVec3> {
    let scale = offsets
        .iter()
        .fold(0.0f64, |m, d| m.max(d.abs()))
        .max(f64::MIN_POSITIVE);
    let tolerance = 1e-9 * scale;
    let n = normals.len();
    let mut found = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            let ij = normals[i].cross(normals[j]);
            for k in j + 1..n {
                let det = ij.dot(normals[k]);
                if det.abs() < 1e-12 {
                    continue;
                }
                let jk = normals[j].cross(normals[k]);
                let ki = normals[k].cross(normals[i]);
                let p = -(offsets[i] * jk + offsets[j] * ki + offsets[k] * ij) / det;
                let inside = normals
                    .iter()
                    .zip(offsets)
                    .all(|(m, d)| m.dot(p) + d <= tolerance);
                if inside {
                    found.push(p);
                }
            }
        }
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALL: [RegularSolid; 5] = [
        RegularSolid::Tetrahedron,
        RegularSolid::Cube,
        RegularSolid::Octahedron,
        RegularSolid::Dodecahedron,
        RegularSolid::Icosahedron,
    ];

    #[test]
    fn regular_solids_have_their_faces_and_unit_circumradius() {
        for (solid, faces) in ALL.iter().zip([4, 6, 8, 12, 20]) {
            let p = Polyhedron::regular(*solid);
            assert_eq!(p.plane_count(), faces, "{solid:?}");
            let vs = vertices(&p.faces.normals, &p.faces.offsets);
            for v in vs {
                assert!(
                    (v.length() - 1.0).abs() < 1e-9,
                    "{solid:?}: vertex at {}",
                    v.length()
                );
            }
        }
    }

    #[test]
    fn inradius_matches_the_known_ratio() {
        // Inradius / circumradius of the dodecahedron and icosahedron are equal:
        // sqrt((5 + 2 sqrt 5) / 15) = 0.7946544722917661.
        let expected = ((5.0 + 2.0 * 5f64.sqrt()) / 15.0).sqrt();
        for solid in [RegularSolid::Dodecahedron, RegularSolid::Icosahedron] {
            let p = Polyhedron::regular(solid);
            for d in &p.faces.offsets {
                assert!((-d - expected).abs() < 1e-12, "{solid:?}");
            }
        }
        let cube = Polyhedron::regular(RegularSolid::Cube);
        assert!((-cube.faces.offsets[0] - 1.0 / 3f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn ray_hits_the_octahedron_face() {
        let p = Polyhedron::regular(RegularSolid::Octahedron);
        // Along the diagonal, the face x + y + z = 1 lies at distance 1/sqrt(3).
        let dir = DVec3::ONE.normalize();
        let ray = Ray::new(-5.0 * dir, dir);
        let hit = p.intersect(&ray, f64::INFINITY).unwrap();
        assert!((hit.t - (5.0 - 1.0 / 3f64.sqrt())).abs() < 1e-12);
        let s = p.surface(&ray, &hit);
        assert!((s.normal - -dir).length() < 1e-12);
        // From inside, the exit face.
        let inside = Ray::new(DVec3::ZERO, dir);
        let hit = p.intersect(&inside, f64::INFINITY).unwrap();
        assert!((hit.t - 1.0 / 3f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn cube_polyhedron_agrees_with_box_vertex_hits() {
        let p = Polyhedron::from_planes(&[
            [1.0, 0.0, 0.0, -1.0],
            [-1.0, 0.0, 0.0, -1.0],
            [0.0, 1.0, 0.0, -1.0],
            [0.0, -1.0, 0.0, -1.0],
            [0.0, 0.0, 1.0, -1.0],
            [0.0, 0.0, -1.0, -1.0],
        ])
        .unwrap();
        assert_eq!(p.bounds(), Some(Aabb::new(-DVec3::ONE, DVec3::ONE)));
        // Straight at a corner: must hit, exactly at the corner.
        let ray = Ray::new(DVec3::splat(4.0), -DVec3::ONE);
        let hit = p.intersect(&ray, f64::INFINITY).unwrap();
        assert!((hit.t - 3.0).abs() < 1e-12);
    }

    #[test]
    fn invalid_half_space_sets_are_refused() {
        // Three planes of a corner: unbounded.
        let corner = [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
        ];
        assert_eq!(
            Polyhedron::from_planes(&corner),
            Err(PolyhedronError::Unbounded)
        );
        // A slab: the normals do not span space.
        let slab = [[0.0, 1.0, 0.0, -1.0], [0.0, -1.0, 0.0, -1.0]];
        assert_eq!(
            Polyhedron::from_planes(&slab),
            Err(PolyhedronError::Unbounded)
        );
        // Contradictory: x <= -1 and x >= 1 and a bounded rest.
        let mut empty = vec![
            [1.0, 0.0, 0.0, 1.0],
            [-1.0, 0.0, 0.0, 1.0],
            [0.0, 1.0, 0.0, -1.0],
            [0.0, -1.0, 0.0, -1.0],
            [0.0, 0.0, 1.0, -1.0],
            [0.0, 0.0, -1.0, -1.0],
        ];
        assert_eq!(Polyhedron::from_planes(&empty), Err(PolyhedronError::Empty));
        // Flat: x <= 0 and x >= 0.
        empty[0] = [1.0, 0.0, 0.0, 0.0];
        empty[1] = [-1.0, 0.0, 0.0, 0.0];
        assert_eq!(Polyhedron::from_planes(&empty), Err(PolyhedronError::Flat));
        empty[0] = [0.0, 0.0, 0.0, 1.0];
        assert_eq!(
            Polyhedron::from_planes(&empty),
            Err(PolyhedronError::ZeroNormal(0))
        );
    }
}
