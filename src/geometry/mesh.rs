use super::SurfaceCoords;
use super::smooth::{SmoothTriangle, smooth_surface};
use super::solid::push_winding;
use super::triangle::{Projected, ShearedRay, TriangleTest};
use super::{Crossing, Shape, ShapeHit, Solidity, SurfacePoint};
use crate::bvh::{Bvh, RayBoxTest};
use crate::math::{Aabb, DVec2, DVec3, Ray};
use std::ops::Range;

/// A triangle mesh with its own BVH, shared by every instance that places it.
///
/// Scene syntax: `mesh: { file: models/bunny.obj }` (also `.ply`, `.stl`;
/// without the file's normals smoothed by a crease angle, see `crease.rs`;
/// `smooth: true` or `false` to smooth all or nothing), or meshes from
/// `import: { file: scene.gltf }`.
///
/// Rays are tested with the watertight algorithm of Woop, Benthin and Wald
/// (2013): a ray through a shared edge or vertex hits at least one of the
/// triangles that meet there, so no ray leaks through a closed mesh. Triangles
/// are double-sided; the counter-clockwise side is the outside.
#[derive(Debug, PartialEq)]
pub struct Mesh {
    /// In the order the triangles first use them (see [`in_order_of_use`]).
    vertices: Vec<DVec3>,
    /// One per vertex, for smooth shading.
    normals: Option<Vec<DVec3>>,
    /// One per vertex, for textures.
    uvs: Option<Vec<[f32; 2]>>,
    /// One per vertex with `uvs`: the direction u grows in and the frame's
    /// handedness (as glTF's `TANGENT`), read or computed.
    tangents: Option<Vec<[f32; 4]>>,
    /// One per vertex, linear RGB, for meshes whose file colours its
    /// vertices: they tint the material's base colour.
    colors: Option<Vec<[f32; 3]>>,
    /// In BVH order.
    triangles: Vec<[u32; 3]>,
    bvh: Bvh,
}

/// What was left out of a mesh, and why.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MeshReport {
    /// Triangles with a vertex index out of range.
    pub bad_indices: usize,
    /// Triangles with a NaN or infinite coordinate.
    pub not_finite: usize,
    /// Triangles with no area (two vertices equal, or all three in a line).
    pub degenerate: usize,
}

impl MeshReport {
    /// How many triangles were left out.
    #[must_use]
    pub fn skipped(&self) -> usize {
        self.bad_indices + self.not_finite + self.degenerate
    }
}

/// Calls `$mesh.$method::<KZ>($sheared, args)` with the constant `KZ` equal
/// to the sheared ray's `kz`.
macro_rules! along_z {
    ($mesh:expr, $method:ident, $sheared:expr, $($arg:expr),*) => {
        match $sheared.kz {
            0 => $mesh.$method::<0>($sheared, $($arg),*),
            1 => $mesh.$method::<1>($sheared, $($arg),*),
            _ => $mesh.$method::<2>($sheared, $($arg),*),
        }
    };
}

impl Mesh {
    /// The nearest hit within `(0, t_max)`, for a ray whose `kz` is `KZ`.
    #[inline(always)]
    fn nearest_along<const KZ: usize>(
        &self,
        sheared: &ShearedRay,
        ray: &Ray,
        t_max: f64,
    ) -> Option<ShapeHit> {
        let mut best = None;
        self.bvh
            .closest(&RayBoxTest::new(ray), t_max, |faces, t_best| {
                self.nearest_in_leaf::<KZ>(sheared, faces, t_best, &mut best)
            });
        best
    }

    /// Whether any triangle lies across the ray within `(0, t_max)`, for a
    /// ray whose `kz` is `KZ`; searched from beside triangle `start` if the
    /// ray leaves it.
    #[inline(always)]
    fn occluded_along<const KZ: usize>(
        &self,
        sheared: &ShearedRay,
        ray: &Ray,
        t_max: f64,
        start: Option<u32>,
    ) -> bool {
        let blocks = |faces| self.blocked_in_leaf::<KZ>(sheared, faces, t_max);
        let boxes = RayBoxTest::new(ray);
        match start {
            Some(face) => self.bvh.any_from(&boxes, t_max, face as usize, blocks),
            None => self.bvh.any(&boxes, t_max, blocks),
        }
    }

    /// Tests the triangles `faces` (a leaf's) for a hit nearer than
    /// `t_best`; records the nearest in `best` and returns its `t`, or
    /// `t_best` if there is none.
    #[inline(always)]
    fn nearest_in_leaf<const KZ: usize>(
        &self,
        sheared: &ShearedRay,
        faces: Range<usize>,
        mut t_best: f64,
        best: &mut Option<ShapeHit>,
    ) -> f64 {
        let mut face = faces.start;
        while face + 1 < faces.end {
            let pair = self.test_pair::<KZ>(sheared, face, t_best);
            if pair[0].hit | pair[1].hit {
                // The second may be nearer than the limit both had.
                keep_nearer(best, &mut t_best, face, pair[0]);
                keep_nearer(best, &mut t_best, face + 1, pair[1]);
            }
            face += 2;
        }
        if face < faces.end {
            let alone = sheared.test::<KZ>(self.corners(face as u32), t_best);
            keep_nearer(best, &mut t_best, face, alone);
        }
        t_best
    }

    /// Whether any of the triangles `faces` (a leaf's) lies across the ray
    /// within `(0, t_max)`.
    #[inline(always)]
    fn blocked_in_leaf<const KZ: usize>(
        &self,
        sheared: &ShearedRay,
        faces: Range<usize>,
        t_max: f64,
    ) -> bool {
        let mut face = faces.start;
        while face + 1 < faces.end {
            let pair = self.test_pair::<KZ>(sheared, face, t_max);
            if pair[0].hit | pair[1].hit {
                return true;
            }
            face += 2;
        }
        face < faces.end && sheared.test::<KZ>(self.corners(face as u32), t_max).hit
    }

    /// The tests of triangles `face` and `face + 1`, side by side. Most
    /// leaves hold two (a grid's cell, say).
    #[inline(always)]
    fn test_pair<const KZ: usize>(
        &self,
        sheared: &ShearedRay,
        face: usize,
        t_max: f64,
    ) -> [TriangleTest; 2] {
        let corners = [self.corners(face as u32), self.corners(face as u32 + 1)];
        // Loops over the lanes, not the two calls written out: the compiler
        // turns loops into vector instructions more completely.
        let mut seen = [Projected::OUTSIDE; 2];
        for lane in 0..2 {
            seen[lane] = sheared.project::<KZ>(corners[lane]);
        }
        let mut tests = [TriangleTest::MISS; 2];
        // Most pairs a ray is tested against it passes outside of.
        if seen[0].inside | seen[1].inside {
            for lane in 0..2 {
                tests[lane] = sheared.finish(&seen[lane], t_max);
            }
        }
        tests
    }

    /// Whether any triangle lies across the ray within `(0, t_max)`,
    /// searched from beside triangle `start` if given.
    fn occluded(&self, ray: &Ray, t_max: f64, start: Option<u32>) -> bool {
        along_z!(
            self,
            occluded_along,
            &ShearedRay::new(ray),
            ray,
            t_max,
            start
        )
    }

    /// A mesh of the given triangles (indices into `vertices`), with optional
    /// per-vertex normals for smooth shading. Triangles that cannot be drawn
    /// are left out and counted in the report.
    #[must_use]
    pub fn new(
        vertices: Vec<DVec3>,
        normals: Option<Vec<DVec3>>,
        triangles: Vec<[u32; 3]>,
    ) -> (Mesh, MeshReport) {
        Mesh::textured(vertices, normals, None, None, triangles)
    }

    /// A mesh as [`Mesh::new`] makes, with per-vertex texture coordinates
    /// and, optionally, tangents (`[x, y, z, handedness]`); without them and
    /// with normals, tangents are computed from the coordinates (summed
    /// over the triangles at each vertex by their corner angles, then made
    /// perpendicular to the vertex normal, as MikkTSpace does). Attribute
    /// lists of another length than the vertices' are dropped.
    #[must_use]
    pub fn textured(
        vertices: Vec<DVec3>,
        normals: Option<Vec<DVec3>>,
        uvs: Option<Vec<DVec2>>,
        tangents: Option<Vec<[f64; 4]>>,
        triangles: Vec<[u32; 3]>,
    ) -> (Mesh, MeshReport) {
        Mesh::coloured(vertices, normals, uvs, tangents, None, triangles)
    }

    /// A mesh as [`Mesh::textured`] makes, with per-vertex linear RGB
    /// colours, which tint the material's base colour (a list of another
    /// length than the vertices' is dropped).
    #[must_use]
    pub fn coloured(
        vertices: Vec<DVec3>,
        normals: Option<Vec<DVec3>>,
        uvs: Option<Vec<DVec2>>,
        tangents: Option<Vec<[f64; 4]>>,
        colors: Option<Vec<[f32; 3]>>,
        triangles: Vec<[u32; 3]>,
    ) -> (Mesh, MeshReport) {
        let mut report = MeshReport::default();
        let normals = normals.filter(|n| n.len() == vertices.len());
        let uvs = uvs.filter(|u| u.len() == vertices.len());
        let tangents = tangents.filter(|t| uvs.is_some() && t.len() == vertices.len());
        let colors = colors.filter(|c| c.len() == vertices.len());
        let valid: Vec<[u32; 3]> = triangles
            .into_iter()
            .filter(|tri| {
                let Some(p) = tri
                    .iter()
                    .map(|&i| vertices.get(i as usize).copied())
                    .collect::<Option<Vec<_>>>()
                else {
                    report.bad_indices += 1;
                    return false;
                };
                if !p.iter().all(|v| v.is_finite()) {
                    report.not_finite += 1;
                    return false;
                }
                let area = (p[1] - p[0]).cross(p[2] - p[0]).length();
                if area.is_nan() || area <= 0.0 {
                    report.degenerate += 1;
                    return false;
                }
                true
            })
            .collect();
        let (bvh, order) = Bvh::build(valid.iter().map(|tri| {
            let [a, b, c] = tri.map(|i| vertices[i as usize]);
            Aabb::new(a.min(b).min(c), a.max(b).max(c))
        }));
        let triangles: Vec<[u32; 3]> = order.iter().map(|&i| valid[i as usize]).collect();
        let tangents = match (&uvs, &normals, tangents) {
            (_, _, Some(t)) => Some(t),
            (Some(uvs), Some(normals), None) => {
                Some(vertex_tangents(&vertices, normals, uvs, &triangles))
            }
            _ => None,
        };
        let (old_index, triangles) = in_order_of_use(vertices.len(), triangles);
        let pick = |values: &[DVec3]| old_index.iter().map(|&i| values[i as usize]).collect();
        let uvs = uvs.map(|uvs| {
            old_index
                .iter()
                .map(|&i| uvs[i as usize].as_vec2().to_array())
                .collect()
        });
        let tangents = tangents.map(|t| {
            old_index
                .iter()
                .map(|&i| t[i as usize].map(|x| x as f32))
                .collect()
        });
        let colors = colors.map(|c| old_index.iter().map(|&i| c[i as usize]).collect());
        (
            Mesh {
                vertices: pick(&vertices),
                normals: normals.as_deref().map(pick),
                uvs,
                tangents,
                colors,
                triangles,
                bvh,
            },
            report,
        )
    }

    /// Vertex normals for smooth shading: at each vertex, the normals of the
    /// triangles around it, weighted by the angle each makes there.
    #[must_use]
    pub fn vertex_normals(vertices: &[DVec3], triangles: &[[u32; 3]]) -> Vec<DVec3> {
        let mut sums = vec![DVec3::ZERO; vertices.len()];
        for tri in triangles {
            let Some(p) = tri
                .iter()
                .map(|&i| vertices.get(i as usize).copied())
                .collect::<Option<Vec<_>>>()
            else {
                continue;
            };
            let Some(n) = (p[1] - p[0]).cross(p[2] - p[0]).try_normalize() else {
                continue;
            };
            for k in 0..3 {
                let (e1, e2) = (p[(k + 1) % 3] - p[k], p[(k + 2) % 3] - p[k]);
                let angle = e1.angle_between(e2);
                if angle.is_finite() {
                    sums[tri[k] as usize] += angle * n;
                }
            }
        }
        sums.into_iter()
            .map(|n| n.try_normalize().unwrap_or(DVec3::ZERO))
            .collect()
    }

    /// The vertex positions: those the triangles use, in the order they
    /// first use them (not the file's).
    #[must_use]
    pub fn vertices(&self) -> &[DVec3] {
        &self.vertices
    }

    /// The vertex normals, for a smooth mesh.
    #[must_use]
    pub fn normals(&self) -> Option<&[DVec3]> {
        self.normals.as_deref()
    }

    /// The triangles, as vertex indices.
    #[must_use]
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// How many triangles the mesh has.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// Whether the mesh is shaded with vertex normals.
    #[must_use]
    pub fn is_smooth(&self) -> bool {
        self.normals.is_some()
    }

    /// [`Shape::occludes`] for a ray that leaves triangle `face`: the same
    /// answer, found by climbing the hierarchy from that triangle's leaf
    /// ([`Bvh::any_from`]).
    #[must_use]
    pub fn occludes_from(&self, ray: &Ray, t_max: f64, face: u32) -> bool {
        self.occluded(ray, t_max, Some(face))
    }

    /// Every hit of the ray beyond its origin, with the side each passes to
    /// (into the mesh against the counter-clockwise side's normal), for a
    /// ray whose `kz` is `KZ`.
    #[inline(always)]
    fn all_along<const KZ: usize>(
        &self,
        sheared: &ShearedRay,
        ray: &Ray,
        hits: &mut Vec<(ShapeHit, bool)>,
    ) {
        self.bvh.any(&RayBoxTest::new(ray), f64::INFINITY, |faces| {
            for face in faces {
                let corners = self.corners(face as u32);
                let test = sheared.test::<KZ>(corners, f64::INFINITY);
                if test.hit {
                    let [a, b, c] = corners;
                    let into = (b - a).cross(c - a).dot(ray.direction) < 0.0;
                    let hit = ShapeHit {
                        t: test.t,
                        face: face as u32,
                        params: test.weights(),
                    };
                    hits.push((hit, into));
                }
            }
            false
        });
    }

    /// How many edges are not shared by exactly two triangles, with corners
    /// compared by position (files often repeat a vertex at a seam of
    /// normals or uv): 0 for a closed mesh, which bounds a volume.
    #[must_use]
    pub fn border_edges(&self) -> usize {
        let key = |v: DVec3| v.to_array().map(f64::to_bits);
        let mut uses: std::collections::HashMap<([u64; 3], [u64; 3]), u32> =
            std::collections::HashMap::with_capacity(self.triangles.len() * 3 / 2);
        for tri in &self.triangles {
            for (i, j) in [(0, 1), (1, 2), (2, 0)] {
                let (p, q) = (
                    key(self.vertices[tri[i] as usize]),
                    key(self.vertices[tri[j] as usize]),
                );
                *uses.entry(if p < q { (p, q) } else { (q, p) }).or_insert(0) += 1;
            }
        }
        uses.values().filter(|&&n| n != 2).count()
    }

    fn corners(&self, face: u32) -> [DVec3; 3] {
        self.triangles[face as usize].map(|i| self.vertices[i as usize])
    }
}

impl Mesh {
    /// The texture coordinates at a point of triangle `face` (corners
    /// `corners`, barycentric `weights`, geometric normal `geometric`).
    fn face_coords(
        &self,
        face: u32,
        corners: [DVec3; 3],
        weights: [f64; 3],
        geometric: DVec3,
    ) -> SurfaceCoords {
        let Some(uvs) = &self.uvs else {
            return SurfaceCoords::default();
        };
        let tri = self.triangles[face as usize];
        let corner_uvs = tri.map(|i| DVec2::from(uvs[i as usize].map(f64::from)));
        let uv =
            weights[0] * corner_uvs[0] + weights[1] * corner_uvs[1] + weights[2] * corner_uvs[2];
        let Some((dpdu, dpdv, area_ratio)) = uv_frame(corners, corner_uvs) else {
            return SurfaceCoords::new(uv, DVec3::ZERO, 1.0, 0.0);
        };
        let density = area_ratio.sqrt();
        match &self.tangents {
            Some(tangents) => {
                let t = tri.map(|i| tangents[i as usize]);
                let tangent = (0..3).fold(DVec3::ZERO, |sum, k| {
                    sum + weights[k]
                        * DVec3::new(f64::from(t[k][0]), f64::from(t[k][1]), f64::from(t[k][2]))
                });
                SurfaceCoords::new(uv, tangent, f64::from(t[0][3]), density)
            }
            None => {
                let sign = if geometric.cross(dpdu).dot(dpdv) < 0.0 {
                    -1.0
                } else {
                    1.0
                };
                SurfaceCoords::new(uv, dpdu, sign, density)
            }
        }
    }

    /// Whether the mesh has texture coordinates.
    #[must_use]
    pub fn has_uvs(&self) -> bool {
        self.uvs.is_some()
    }

    /// Whether the mesh colours its vertices (then hits on it need their
    /// surface coordinates, which carry the colour).
    #[must_use]
    pub fn has_colors(&self) -> bool {
        self.colors.is_some()
    }

    /// The vertex colours, linear RGB, if the mesh has them.
    #[must_use]
    pub fn colors(&self) -> Option<&[[f32; 3]]> {
        self.colors.as_deref()
    }

    /// The colour at a point of triangle `face` of barycentric `weights`:
    /// its corners' colours so weighted, or white for a mesh without.
    fn face_color(&self, face: u32, weights: [f64; 3]) -> [f32; 3] {
        let Some(colors) = &self.colors else {
            return [1.0; 3];
        };
        let corners = self.triangles[face as usize].map(|i| colors[i as usize]);
        [0, 1, 2].map(|c| {
            let mixed = (0..3)
                .map(|k| weights[k] * f64::from(corners[k][c]))
                .sum::<f64>();
            mixed as f32
        })
    }
}

impl Shape for Mesh {
    fn intersect(&self, ray: &Ray, t_max: f64) -> Option<ShapeHit> {
        along_z!(self, nearest_along, &ShearedRay::new(ray), ray, t_max)
    }

    fn occludes(&self, ray: &Ray, t_max: f64) -> bool {
        self.occluded(ray, t_max, None)
    }

    fn surface(&self, ray: &Ray, hit: &ShapeHit) -> SurfacePoint {
        let [a, b, c] = self.corners(hit.face);
        let geometric = (b - a).cross(c - a);
        // The weights the intersection found.
        let weights = hit.params;
        let point = weights[0] * a + weights[1] * b + weights[2] * c;
        let Some(normals) = &self.normals else {
            return SurfacePoint::flat(point, geometric);
        };
        let vertex_normals = self.triangles[hit.face as usize].map(|i| normals[i as usize]);
        smooth_surface(
            SmoothTriangle {
                corners: [a, b, c],
                vertex_normals,
                weights,
                point,
                geometric,
            },
            ray.direction,
        )
    }

    fn coords(&self, _ray: &Ray, hit: &ShapeHit, at: &SurfacePoint) -> SurfaceCoords {
        let corners = self.corners(hit.face);
        let coords = self.face_coords(hit.face, corners, hit.params, at.normal);
        coords.with_color(self.face_color(hit.face, hit.params))
    }

    fn bounds(&self) -> Option<Aabb> {
        Some(self.bvh.bounds())
    }

    fn solidity(&self) -> Solidity {
        if self.border_edges() == 0 {
            Solidity::Solid
        } else {
            Solidity::Surface(
                "its triangles do not close (some edges are not shared by exactly two \
                 triangles), so it has no inside",
            )
        }
    }

    /// The inside by the winding number of the surface (`solid.rs`), whichever
    /// way its triangles turn.
    fn crossings(&self, ray: &Ray, t_max: f64, out: &mut Vec<Crossing>) -> bool {
        let mut hits = Vec::new();
        along_z!(self, all_along, &ShearedRay::new(ray), ray, &mut hits);
        hits.sort_by(|a, b| a.0.t.total_cmp(&b.0.t));
        push_winding(&mut hits, t_max, out)
    }
}

/// Makes `test` of `face` the nearest hit if it is a hit nearer than `t_best`.
#[inline(always)]
fn keep_nearer(best: &mut Option<ShapeHit>, t_best: &mut f64, face: usize, test: TriangleTest) {
    if test.hit && test.t < *t_best {
        *t_best = test.t;
        *best = Some(ShapeHit {
            t: test.t,
            face: face as u32,
            params: test.weights(),
        });
    }
}

/// The vertices (and their normals) renumbered in the order the triangles
/// first use them, the triangles' indices with them; vertices no triangle
/// uses are dropped.
///
/// The triangles are in BVH order, so the corners a leaf's triangles share
/// end up side by side in memory, where a file may have them anywhere (a
/// grid's rows apart, a scanned model's scattered). A leaf's test then reads
/// fewer cache lines.
fn in_order_of_use(vertices: usize, mut triangles: Vec<[u32; 3]>) -> (Vec<u32>, Vec<[u32; 3]>) {
    const UNUSED: u32 = u32::MAX;
    let mut new_index = vec![UNUSED; vertices];
    let mut old_index = Vec::with_capacity(vertices);
    for index in triangles.iter_mut().flatten() {
        let new = &mut new_index[*index as usize];
        if *new == UNUSED {
            *new = old_index.len() as u32;
            old_index.push(*index);
        }
        *index = *new;
    }
    (old_index, triangles)
}

/// A triangle's tangent and bitangent from its texture coordinates: the
/// directions in which u and v grow, and the texture's area per unit area.
/// `None` where the coordinates span no area.
pub(super) fn uv_frame(corners: [DVec3; 3], uvs: [DVec2; 3]) -> Option<(DVec3, DVec3, f64)> {
    let (e1, e2) = (corners[1] - corners[0], corners[2] - corners[0]);
    let (d1, d2) = (uvs[1] - uvs[0], uvs[2] - uvs[0]);
    let det = d1.x * d2.y - d2.x * d1.y;
    let area = e1.cross(e2).length();
    if det == 0.0 || !det.is_finite() || area == 0.0 {
        return None;
    }
    let dpdu = (d2.y * e1 - d1.y * e2) / det;
    let dpdv = (d1.x * e2 - d2.x * e1) / det;
    Some((dpdu, dpdv, det.abs() / area))
}

/// Per-vertex tangents of a textured smooth mesh (see [`Mesh::textured`]).
fn vertex_tangents(
    vertices: &[DVec3],
    normals: &[DVec3],
    uvs: &[DVec2],
    triangles: &[[u32; 3]],
) -> Vec<[f64; 4]> {
    let mut sums = vec![(DVec3::ZERO, DVec3::ZERO); vertices.len()];
    for tri in triangles {
        let corners = tri.map(|i| vertices[i as usize]);
        let Some((dpdu, dpdv, _)) = uv_frame(corners, tri.map(|i| uvs[i as usize])) else {
            continue;
        };
        let (dpdu, dpdv) = (dpdu.normalize_or_zero(), dpdv.normalize_or_zero());
        for k in 0..3 {
            let a = corners[(k + 1) % 3] - corners[k];
            let b = corners[(k + 2) % 3] - corners[k];
            let angle = a.angle_between(b);
            let angle = if angle.is_finite() { angle } else { 0.0 };
            let sum = &mut sums[tri[k] as usize];
            sum.0 += angle * dpdu;
            sum.1 += angle * dpdv;
        }
    }
    sums.iter()
        .zip(normals)
        .map(|((t, b), n)| {
            let t = (*t - t.dot(*n) * *n).normalize_or_zero();
            let sign = if n.cross(t).dot(*b) < 0.0 { -1.0 } else { 1.0 };
            [t.x, t.y, t.z, sign]
        })
        .collect()
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    fn cube() -> Mesh {
        cube_between(DVec3::ZERO, DVec3::ONE)
    }

    /// A closed cube of 12 triangles from `min` to `max`, counter-clockwise
    /// seen from outside.
    pub(in crate::geometry) fn cube_between(min: DVec3, max: DVec3) -> Mesh {
        let v: Vec<DVec3> = (0..8)
            .map(|i| {
                let corner = DVec3::new(
                    f64::from(i & 1),
                    f64::from((i >> 1) & 1),
                    f64::from((i >> 2) & 1),
                );
                min + corner * (max - min)
            })
            .collect();
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let tris = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        let (mesh, report) = Mesh::new(v, None, tris);
        assert_eq!(report.skipped(), 0);
        mesh
    }

    #[test]
    fn analytic_hit_and_outward_normal() {
        let m = cube();
        let ray = Ray::new(DVec3::new(0.25, 0.5, -2.0), DVec3::Z);
        let hit = m.intersect(&ray, f64::INFINITY).unwrap();
        assert!((hit.t - 2.0).abs() < 1e-12);
        let s = m.surface(&ray, &hit);
        assert!((s.point - DVec3::new(0.25, 0.5, 0.0)).length() < 1e-12);
        assert!(s.normal.normalize().dot(-DVec3::Z) > 0.999);
    }

    #[test]
    fn watertight_along_shared_edges_and_vertices() {
        // Rays through the diagonal edge of every face and through every
        // vertex of the cube must all hit: none slips between two triangles.
        let m = cube();
        let mut targets = Vec::new();
        for i in 0..=16 {
            let f = f64::from(i) / 16.0;
            targets.push(DVec3::new(f, f, 0.0)); // the diagonal of the z = 0 face
            targets.push(DVec3::new(f, 0.0, f)); // and of the y = 0 face
        }
        for i in 0..8 {
            targets.push(DVec3::new(
                f64::from(i & 1),
                f64::from((i >> 1) & 1),
                f64::from((i >> 2) & 1),
            ));
        }
        let origins = [
            DVec3::new(0.3, 0.2, -3.0),
            DVec3::new(-2.0, -1.7, -2.5),
            DVec3::new(0.5, -3.0, 0.41),
        ];
        for o in origins {
            for t in &targets {
                let ray = Ray::new(o, *t - o);
                assert!(
                    m.intersect(&ray, f64::INFINITY).is_some(),
                    "leaked at {t} from {o}"
                );
            }
        }
    }

    #[test]
    fn skips_and_reports_what_cannot_be_drawn() {
        let v = vec![
            DVec3::ZERO,
            DVec3::X,
            DVec3::Y,
            DVec3::new(f64::NAN, 0.0, 0.0),
            DVec3::new(2.0, 0.0, 0.0),
        ];
        let tris = vec![[0, 1, 2], [0, 1, 3], [0, 1, 4], [0, 1, 9]];
        let (mesh, report) = Mesh::new(v, None, tris);
        assert_eq!(mesh.triangle_count(), 1);
        assert_eq!(
            report,
            MeshReport {
                bad_indices: 1,
                not_finite: 1,
                degenerate: 1
            }
        );
    }

    #[test]
    fn smooth_shading_interpolates_and_lifts_the_shadow_origin() {
        // A single triangle whose vertex normals lean outwards, like a facet
        // of a sphere: the shading normal varies and the shadow origin rises.
        let v = vec![
            DVec3::new(-1.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        ];
        let n = vec![
            DVec3::new(-0.5, 0.0, -1.0).normalize(),
            DVec3::new(0.5, 0.0, -1.0).normalize(),
            DVec3::new(0.0, 0.5, -1.0).normalize(),
        ];
        let (mesh, _) = Mesh::new(v, Some(n), vec![[0, 2, 1]]);
        let ray = Ray::new(DVec3::new(0.2, 0.3, -3.0), DVec3::Z);
        let hit = mesh.intersect(&ray, f64::INFINITY).unwrap();
        let s = mesh.surface(&ray, &hit);
        let smooth = s.smooth.unwrap();
        assert!(
            smooth.normal.x > 0.0 && smooth.normal.z < 0.0,
            "{}",
            smooth.normal
        );
        assert!(
            smooth.shadow_origin.z < s.point.z,
            "lifted towards the viewer's side"
        );
        let flat = Mesh::vertex_normals(&mesh.vertices, &mesh.triangles);
        assert!(flat.iter().all(|n| (n.z.abs() - 1.0).abs() < 1e-12));
    }

    /// Triangles facing the ray at the given heights, all over the same
    /// square, and a ray straight down through it from `z = 10`.
    fn stack(heights: &[f64]) -> (Mesh, Ray) {
        let mut vertices = Vec::new();
        let mut triangles = Vec::new();
        for (k, &z) in heights.iter().enumerate() {
            vertices.extend([
                DVec3::new(0.0, 0.0, z),
                DVec3::new(1.0, 0.0, z),
                DVec3::new(0.0, 1.0, z),
            ]);
            let first = 3 * k as u32;
            triangles.push([first, first + 1, first + 2]);
        }
        let (mesh, report) = Mesh::new(vertices, None, triangles);
        assert_eq!(report.skipped(), 0);
        (mesh, Ray::new(DVec3::new(0.25, 0.25, 10.0), -DVec3::Z))
    }

    #[test]
    fn a_leaf_finds_its_nearest_triangle_wherever_it_lies() {
        // Every leaf length up to four (pairs and a triangle alone), every
        // place in it for the nearest, with limits that cut off some
        // triangles, against one test per triangle. The mesh is searched
        // leaf by leaf directly, whatever the BVH groups together.
        let heights = [3.0, 7.0, 1.0, 5.0, 6.0, 2.0];
        let (mesh, ray) = stack(&heights);
        let sheared = ShearedRay::new(&ray);
        assert_eq!(sheared.kz, 2);
        let hit_t = |face: usize| 10.0 - mesh.corners(face as u32)[0].z;
        for start in 0..heights.len() {
            for end in start + 1..=(start + 4).min(heights.len()) {
                for t_max in [f64::INFINITY, 5.5, 3.5, 0.5] {
                    let expected = (start..end)
                        .filter(|&f| hit_t(f) < t_max)
                        .min_by(|&a, &b| hit_t(a).total_cmp(&hit_t(b)));
                    let mut best = None;
                    let t = mesh.nearest_in_leaf::<2>(&sheared, start..end, t_max, &mut best);
                    let case = format!("faces {start}..{end}, t_max {t_max}");
                    assert_eq!(best.map(|h| h.face as usize), expected, "{case}");
                    assert_eq!(t, expected.map_or(t_max, hit_t), "{case}");
                    if let Some(hit) = best {
                        let w = hit.params;
                        assert!((w[0] - 0.5).abs() < 1e-12, "{case}: {w:?}");
                        assert!((w[1] - 0.25).abs() < 1e-12 && (w[2] - 0.25).abs() < 1e-12);
                    }
                    let blocked = mesh.blocked_in_leaf::<2>(&sheared, start..end, t_max);
                    assert_eq!(blocked, expected.is_some(), "{case}");
                }
            }
        }
    }

    #[test]
    fn a_pair_is_tested_exactly_as_two_triangles_alone() {
        // Rays through a fan of triangles around a shared vertex, some
        // missing, some along the edges: the paired test must give the
        // single test's result bit for bit (the watertightness proof is
        // about the single test's arithmetic), and refuse what it refuses.
        let vertices: Vec<DVec3> = (0..7)
            .map(|k| {
                let a = f64::from(k) * 0.9;
                DVec3::new(a.cos(), a.sin(), 0.1 * f64::from(k))
            })
            .chain([DVec3::ZERO])
            .collect();
        let triangles = (0..6).map(|k| [7, k, k + 1]).collect();
        let (mesh, _) = Mesh::new(vertices, None, triangles);
        // From above, and from two sides, so that each axis is once the
        // ray's z.
        let origins = [
            DVec3::new(0.1, -0.2, 3.0),
            DVec3::new(3.0, 0.2, 0.3),
            DVec3::new(0.2, -3.0, 0.1),
        ];
        // `t` and the areas are only meaningful for a hit.
        let bits = |t: &TriangleTest| t.hit.then(|| (t.t.to_bits(), t.areas.map(f64::to_bits)));
        let mut axes = [0; 3];
        let mut hits = 0;
        for i in 0..120 {
            let a = f64::from(i) * 0.37;
            let target = DVec3::new(0.6 * a.cos(), 0.6 * a.sin(), 0.0) * (f64::from(i % 5) * 0.5);
            let origin = origins[i as usize % 3];
            let ray = Ray::new(origin, target - origin);
            let sheared = ShearedRay::new(&ray);
            axes[sheared.kz] += 1;
            for face in 0..mesh.triangle_count() - 1 {
                let pair = along_z!(mesh, test_pair, &sheared, face, 10.0);
                let corners = [face, face + 1].map(|f| mesh.corners(f as u32));
                for (lane, (paired, corners)) in pair.iter().zip(corners).enumerate() {
                    let alone = match sheared.kz {
                        0 => sheared.test::<0>(corners, 10.0),
                        1 => sheared.test::<1>(corners, 10.0),
                        _ => sheared.test::<2>(corners, 10.0),
                    };
                    hits += usize::from(alone.hit);
                    let case = format!("ray {i}, face {}", face + lane);
                    assert_eq!(bits(paired), bits(&alone), "{case}");
                }
            }
        }
        assert!(axes.iter().all(|&n| n > 0), "{axes:?}");
        assert!(hits > 50, "{hits} hits");
    }

    #[test]
    fn vertices_are_stored_in_the_order_the_triangles_use_them() {
        // Vertices 0 and 5 are used by no triangle; the others out of order.
        let vertices: Vec<DVec3> = (0..7)
            .map(|k| DVec3::new(f64::from(k), f64::from(k * k % 5), 1.0))
            .collect();
        let normals: Vec<DVec3> = (0..7).map(|k| DVec3::new(0.0, 0.0, f64::from(k))).collect();
        let triangles = vec![[6, 2, 4], [3, 1, 6], [4, 2, 1]];
        let original: Vec<[DVec3; 3]> = triangles
            .iter()
            .map(|t: &[u32; 3]| t.map(|i| vertices[i as usize]))
            .collect();
        let (mesh, _) = Mesh::new(vertices, Some(normals), triangles);
        assert_eq!(mesh.vertices().len(), 5, "unused vertices are dropped");
        // First uses, in triangle order, count up from 0.
        let mut next = 0;
        for &i in mesh.triangles().iter().flatten() {
            assert!(i <= next, "vertex {i} used before vertex {next}");
            next = next.max(i + 1);
        }
        // The same triangles (in BVH order), and each normal still with its
        // vertex: normal k was given to the vertex at x = k.
        let mut stored: Vec<[DVec3; 3]> = (0..3).map(|f| mesh.corners(f)).collect();
        for corners in &original {
            let at = stored
                .iter()
                .position(|c| c == corners)
                .expect("the triangle is kept as it was");
            stored.swap_remove(at);
        }
        let normals = mesh.normals().expect("normals");
        for (v, n) in mesh.vertices().iter().zip(normals) {
            assert_eq!(n.z, v.x);
        }
    }
}
