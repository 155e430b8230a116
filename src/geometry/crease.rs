//! Auto smooth: vertex normals for a mesh whose file has none, averaged over
//! the faces around each vertex that meet across edges no sharper than a
//! crease angle. Sharper edges stay sharp: their vertices are split, one copy
//! per fan of faces joined by smooth edges (as Blender's "auto smooth").

use crate::math::DVec3;
use std::collections::HashMap;

/// A mesh's corners regrouped by auto smooth.
#[derive(Debug)]
pub struct Creased {
    /// For each new vertex, the vertex of the input it copies (its position,
    /// texture coordinates and so on).
    pub source: Vec<u32>,
    /// The new vertices' normals (zero for the corners of a triangle that
    /// has no normal: no area, or coordinates that are not finite).
    pub normals: Vec<DVec3>,
    /// The triangles over the new vertices; a triangle with an index out of
    /// range keeps an index out of range, for the mesh to report.
    pub triangles: Vec<[u32; 3]>,
}

/// Groups the corners of `triangles` around each position into fans of faces
/// joined across edges whose faces' normals differ by at most `crease`
/// radians, and gives each fan the angle-weighted average of its faces'
/// normals. Vertices are matched by position, so seams where a file repeats a
/// position (for texture coordinates, say) are smoothed across too.
#[must_use]
pub fn crease_normals(vertices: &[DVec3], triangles: &[[u32; 3]], crease: f64) -> Creased {
    let cos_crease = crease.cos();
    // Positions by their bits (+0.0 for -0.0), so equal points share an id.
    let mut position_ids: HashMap<[u64; 3], u32> = HashMap::new();
    let position_of: Vec<u32> = vertices
        .iter()
        .map(|v| {
            let key = (*v + DVec3::ZERO).to_array().map(f64::to_bits);
            let next = position_ids.len() as u32;
            *position_ids.entry(key).or_insert(next)
        })
        .collect();
    // Each face's normal, if it has one; faces with bad indices have none.
    let face_normals: Vec<Option<DVec3>> = triangles
        .iter()
        .map(|tri| {
            let p = tri.map(|i| vertices.get(i as usize).copied());
            let [Some(a), Some(b), Some(c)] = p else {
                return None;
            };
            (b - a).cross(c - a).try_normalize()
        })
        .collect();
    // Edges by their two positions, with the face and the corners at each
    // end; sorted so the faces on an edge lie side by side.
    let mut edges: Vec<((u32, u32), u32)> = Vec::new();
    for (f, tri) in triangles.iter().enumerate() {
        if face_normals[f].is_none() {
            continue;
        }
        let p = tri.map(|i| position_of[i as usize]);
        for k in 0..3 {
            let (a, b) = (p[k], p[(k + 1) % 3]);
            edges.push(((a.min(b), a.max(b)), f as u32));
        }
    }
    edges.sort_unstable();
    let mut fans = UnionFind::new(3 * triangles.len());
    let corner_at = |f: u32, position: u32| -> usize {
        let tri = triangles[f as usize];
        let k = (0..3)
            .find(|&k| position_of[tri[k] as usize] == position)
            .expect("the edge's faces have both its ends");
        3 * f as usize + k
    };
    for run in edges.chunk_by(|a, b| a.0 == b.0) {
        let (a, b) = run[0].0;
        for (i, &(_, f)) in run.iter().enumerate() {
            for &(_, g) in &run[i + 1..] {
                let (nf, ng) = (face_normals[f as usize], face_normals[g as usize]);
                let smooth = matches!((nf, ng), (Some(nf), Some(ng)) if nf.dot(ng) >= cos_crease);
                if smooth && f != g {
                    fans.join(corner_at(f, a), corner_at(g, a));
                    fans.join(corner_at(f, b), corner_at(g, b));
                }
            }
        }
    }
    // Sum each fan's normals, weighted by the corners' angles.
    let mut sums: HashMap<usize, DVec3> = HashMap::new();
    for (f, tri) in triangles.iter().enumerate() {
        let Some(n) = face_normals[f] else { continue };
        let p = tri.map(|i| vertices[i as usize]);
        for k in 0..3 {
            let angle = (p[(k + 1) % 3] - p[k]).angle_between(p[(k + 2) % 3] - p[k]);
            let weight = if angle.is_finite() { angle } else { 0.0 };
            *sums.entry(fans.root(3 * f + k)).or_default() += weight * n;
        }
    }
    // One new vertex per fan and input vertex (a fan may span two input
    // vertices at one position, with different texture coordinates).
    let mut new_index: HashMap<(usize, u32), u32> = HashMap::new();
    let mut out = Creased {
        source: Vec::new(),
        normals: Vec::new(),
        triangles: Vec::with_capacity(triangles.len()),
    };
    for (f, tri) in triangles.iter().enumerate() {
        if tri.iter().any(|&i| i as usize >= vertices.len()) {
            out.triangles.push([u32::MAX; 3]);
            continue;
        }
        let mut new = [0; 3];
        for k in 0..3 {
            let root = fans.root(3 * f + k);
            new[k] = *new_index.entry((root, tri[k])).or_insert_with(|| {
                let normal = sums.get(&root).copied().unwrap_or_default();
                out.source.push(tri[k]);
                out.normals
                    .push(normal.try_normalize().unwrap_or(DVec3::ZERO));
                (out.source.len() - 1) as u32
            });
        }
        out.triangles.push(new);
    }
    out
}

/// Disjoint sets of corners, joined by path halving.
struct UnionFind {
    parent: Vec<usize>,
}

impl UnionFind {
    fn new(n: usize) -> Self {
        UnionFind {
            parent: (0..n).collect(),
        }
    }

    fn root(&mut self, mut i: usize) -> usize {
        while self.parent[i] != i {
            self.parent[i] = self.parent[self.parent[i]];
            i = self.parent[i];
        }
        i
    }

    fn join(&mut self, a: usize, b: usize) {
        let (a, b) = (self.root(a), self.root(b));
        if a != b {
            self.parent[a.max(b)] = a.min(b);
        }
    }
}
