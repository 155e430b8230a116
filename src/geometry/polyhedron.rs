use super::SurfaceCoords;
use super::coords::planar;
use super::solid::push_span;
use super::{Crossing, Shape, ShapeHit, Solidity, SurfacePoint};
use crate::math::{Aabb, DVec3, Ray};
use std::sync::Arc;

mod corners;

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
    /// The most planes a polyhedron may have ([`crate::limits::MAX_PLANES`]).
    pub const MAX_PLANES: usize = crate::limits::MAX_PLANES;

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
        // The corners themselves are not kept: there can be millions.
        let (mut bounds, mut sum, mut count) = (Aabb::EMPTY, DVec3::ZERO, 0usize);
        corners::for_each_corner(&normals, &offsets, |v| {
            bounds = bounds.including(v);
            sum += v;
            count += 1;
        });
        if count == 0 {
            return Err(PolyhedronError::Empty);
        }
        let centroid = sum / count as f64;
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

    fn coords(&self, _ray: &Ray, _hit: &ShapeHit, at: &SurfacePoint) -> SurfaceCoords {
        planar(at.point, at.normal)
    }

    fn bounds(&self) -> Option<Aabb> {
        Some(self.faces.bounds)
    }

    fn solidity(&self) -> Solidity {
        Solidity::Solid
    }

    fn crossings(&self, ray: &Ray, t_max: f64, out: &mut Vec<Crossing>) -> bool {
        match self.clip(ray, f64::INFINITY) {
            Some((t0, f0, t1, f1)) => {
                push_span(ShapeHit::at(t0, f0), ShapeHit::at(t1, f1), t_max, out)
            }
            None => false,
        }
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
    let leaning = leaning_normals(normals);
    normals.iter().enumerate().any(|(i, a)| {
        normals[i + 1..].iter().any(|b| {
            let line = a.cross(*b);
            if leans_both_ways(&leaning, line) {
                return false;
            }
            let Some(u) = line.try_normalize() else {
                return false;
            };
            is_free(&leaning, normals, u, -u)
        })
    })
}

/// Whether among `normals` one leans along `line` and one against it by at
/// least 2e-12 of its length: then, normalized, neither sense is free even
/// after rounding (each side rounds by under 1e-15).
fn leans_both_ways(normals: &[DVec3], line: DVec3) -> bool {
    let length_squared = line.length_squared();
    if length_squared < 1e-200 {
        return false;
    }
    let leans = |n: &&DVec3| {
        let t = n.dot(line);
        (t * t > 4e-24 * length_squared).then_some(t > 0.0)
    };
    let mut along = normals.iter().filter_map(|n| leans(&n));
    along.clone().any(|a| a) && along.any(|a| !a)
}

/// For each of 26 directions around the origin, the normal leaning furthest
/// along it: for most lines, some of these lean along each sense.
fn leaning_normals(normals: &[DVec3]) -> Vec<DVec3> {
    (0..27)
        .filter(|&c| c != 13)
        .filter_map(|c| {
            let axis = |k: i32| f64::from(k % 3 - 1);
            let d = DVec3::new(axis(c), axis(c / 3), axis(c / 9));
            normals
                .iter()
                .copied()
                .max_by(|a, b| a.dot(d).total_cmp(&b.dot(d)))
        })
        .collect()
}

/// Whether `u` or `v` has `n·dir <= 1e-12` for every normal: one pass for both,
/// through the normals of `first` and then all, stopping as soon as a normal
/// leaning along each is found.
fn is_free(first: &[DVec3], normals: &[DVec3], u: DVec3, v: DVec3) -> bool {
    let (mut u_free, mut v_free) = (true, true);
    for n in first.iter().chain(normals) {
        u_free &= n.dot(u) <= 1e-12;
        v_free &= n.dot(v) <= 1e-12;
        if !u_free && !v_free {
            return false;
        }
    }
    true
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
            let vs = corners::corners(&p.faces.normals, &p.faces.offsets);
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

    /// The test for a free direction as it was before it went through both
    /// senses of a line at once.
    fn has_direction_to_infinity_as_before(normals: &[DVec3]) -> bool {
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

    #[test]
    fn free_directions_are_found_as_before() {
        let mut seed = 0u64;
        let mut signed = || {
            seed += 1;
            (crate::sampling::mix(seed) >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        };
        let (mut bounded, mut unbounded) = (0, 0);
        for round in 0..400 {
            let count = 4 + round % 40;
            // Normals around a hemisphere's rim, some a hair past it: the
            // closer `lean` is to 0, the nearer the set is to leaving a free
            // direction along -z.
            let lean = [0.5, 0.0, 1e-12, 2e-12, -1e-12, 1e-9][round % 6];
            let normals: Vec<DVec3> = (0..count)
                .map(|k| {
                    let (x, y) = (signed(), signed());
                    let z = if k == 0 { -lean } else { signed().abs() };
                    DVec3::new(x, y, z).normalize()
                })
                .collect();
            let expected = has_direction_to_infinity_as_before(&normals);
            assert_eq!(
                has_direction_to_infinity(&normals),
                expected,
                "round {round}"
            );
            if expected {
                unbounded += 1;
            } else {
                bounded += 1;
            }
        }
        assert!(
            bounded > 50 && unbounded > 50,
            "{bounded} bounded, {unbounded} not"
        );
        // Free only along -z, the line of the first three, unless the last
        // normal leans along it by more than 1e-12.
        for (round, lean) in [0.0, 3e-13, 5e-13, 8e-13, 1e-12, 1.2e-12, 3e-12]
            .iter()
            .enumerate()
        {
            let mut normals = vec![DVec3::X, DVec3::Y, DVec3::new(-1.0, -1.0, 0.0).normalize()];
            normals.extend(
                (0..20).map(|_| DVec3::new(signed(), signed(), 0.1 + signed().abs()).normalize()),
            );
            normals.push(DVec3::new(0.6, 0.8, -lean));
            let expected = has_direction_to_infinity_as_before(&normals);
            assert_eq!(
                has_direction_to_infinity(&normals),
                expected,
                "lean round {round}"
            );
        }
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
