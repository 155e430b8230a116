use super::SurfaceCoords;
use super::{Mesh, Shape, ShapeHit, Solidity, SurfacePoint};
use crate::math::{Aabb, DVec2, DVec3, Ray};

/// A surface of heights over the unit square: a grid of `columns` × `rows`
/// samples, sample `(i, j)` standing at `x = i / (columns - 1)`,
/// `z = j / (rows - 1)` and `y` its height, each cell of the grid two
/// triangles, shaded smoothly with the normals of the height function.
///
/// Scene syntax: `heightfield: { file: terrain.png }`, the grey levels of a
/// picture (row `j` counted from its top) as heights; see
/// `models::load_heights_with` for how files are read.
///
/// It is a [`Mesh`] underneath, so it has the mesh's watertight triangle
/// test, its BVH and its smooth shading; this type adds the grid's layout
/// and normals, and says that it has no inside.
#[derive(Debug, PartialEq)]
pub struct Heightfield {
    mesh: Mesh,
    columns: u32,
    rows: u32,
}

impl Heightfield {
    /// The heightfield of `heights`, row by row (`heights[j * columns + i]`
    /// is sample `(i, j)`); `None` unless there are at least two columns and
    /// two rows, as many heights as samples, and every height is finite.
    #[must_use]
    pub fn new(columns: u32, rows: u32, heights: &[f64]) -> Option<Heightfield> {
        let (w, h) = (columns as usize, rows as usize);
        if w < 2 || h < 2 || w.checked_mul(h) != Some(heights.len()) {
            return None;
        }
        if !heights.iter().all(|v| v.is_finite()) {
            return None;
        }
        let x = |i: usize| i as f64 / (w - 1) as f64;
        let z = |j: usize| j as f64 / (h - 1) as f64;
        let at = |i: usize, j: usize| heights[j * w + i];
        let mut vertices = Vec::with_capacity(heights.len());
        let mut normals = Vec::with_capacity(heights.len());
        for j in 0..h {
            for i in 0..w {
                vertices.push(DVec3::new(x(i), at(i, j), z(j)));
                // Central differences, one-sided at the borders.
                let (i0, i1) = (i.saturating_sub(1), (i + 1).min(w - 1));
                let (j0, j1) = (j.saturating_sub(1), (j + 1).min(h - 1));
                let dx = (at(i1, j) - at(i0, j)) / (x(i1) - x(i0));
                let dz = (at(i, j1) - at(i, j0)) / (z(j1) - z(j0));
                normals.push(DVec3::new(-dx, 1.0, -dz).normalize());
            }
        }
        let index = |i: usize, j: usize| (j * w + i) as u32;
        let mut triangles = Vec::with_capacity(2 * (w - 1) * (h - 1));
        for j in 0..h - 1 {
            for i in 0..w - 1 {
                // Counter-clockwise seen from above, so the outside is up.
                let (a, b, c, d) = (
                    index(i, j),
                    index(i + 1, j),
                    index(i, j + 1),
                    index(i + 1, j + 1),
                );
                triangles.push([a, c, d]);
                triangles.push([a, d, b]);
            }
        }
        let (mesh, _) = Mesh::new(vertices, Some(normals), triangles);
        Some(Heightfield {
            mesh,
            columns,
            rows,
        })
    }

    /// The triangles it is drawn with.
    #[must_use]
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    /// The grid's columns and rows.
    #[must_use]
    pub fn size(&self) -> (u32, u32) {
        (self.columns, self.rows)
    }

    /// [`Shape::occludes`] for a ray that leaves triangle `face`, as
    /// [`Mesh::occludes_from`].
    #[must_use]
    pub fn occludes_from(&self, ray: &Ray, t_max: f64, face: u32) -> bool {
        self.mesh.occludes_from(ray, t_max, face)
    }
}

impl Shape for Heightfield {
    #[inline]
    fn intersect(&self, ray: &Ray, t_max: f64) -> Option<ShapeHit> {
        self.mesh.intersect(ray, t_max)
    }

    #[inline]
    fn surface(&self, ray: &Ray, hit: &ShapeHit) -> SurfacePoint {
        self.mesh.surface(ray, hit)
    }

    fn coords(&self, _ray: &Ray, _hit: &ShapeHit, at: &SurfacePoint) -> SurfaceCoords {
        // The picture as it lies: its top row at z = 0, its left column at x = 0.
        let p = at.point;
        SurfaceCoords::new(DVec2::new(p.x, 1.0 - p.z), DVec3::X, 1.0, 1.0)
    }

    #[inline]
    fn occludes(&self, ray: &Ray, t_max: f64) -> bool {
        self.mesh.occludes(ray, t_max)
    }

    fn bounds(&self) -> Option<Aabb> {
        self.mesh.bounds()
    }

    fn solidity(&self) -> Solidity {
        Solidity::Surface("a heightfield is open at its sides and below, so it has no inside")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 4 × 3 grid of known heights.
    fn grid() -> (Vec<f64>, Heightfield) {
        let heights: Vec<f64> = (0..12).map(|k| f64::from(k % 5) * 0.1).collect();
        let field = Heightfield::new(4, 3, &heights).unwrap();
        (heights, field)
    }

    #[test]
    fn samples_stand_at_their_grid_points() {
        let (heights, field) = grid();
        for j in 0..3 {
            for i in 0..4 {
                let (x, z) = (f64::from(i) / 3.0, f64::from(j) / 2.0);
                // Straight down, with zeros of positive sign: the border
                // samples lie on faces of the mesh's boxes, and the box test
                // misses rays along a face whose direction has a -0.0 there.
                let ray = Ray::new(DVec3::new(x, 5.0, z), DVec3::new(0.0, -1.0, 0.0));
                let hit = field
                    .intersect(&ray, f64::INFINITY)
                    .unwrap_or_else(|| panic!("({i}, {j}) missed"));
                let p = field.surface(&ray, &hit).point;
                let want = heights[(j * 4 + i) as usize];
                assert!((p.y - want).abs() < 1e-12, "({i}, {j}): {} vs {want}", p.y);
            }
        }
    }

    #[test]
    fn between_samples_the_cells_are_flat_triangles() {
        let field = Heightfield::new(2, 2, &[0.0, 1.0, 0.0, 1.0]).unwrap();
        // A ramp rising along x: y = x everywhere.
        for (x, z) in [(0.25, 0.5), (0.5, 0.1), (0.9, 0.9)] {
            let ray = Ray::new(DVec3::new(x, 3.0, z), -DVec3::Y);
            let hit = field.intersect(&ray, f64::INFINITY).unwrap();
            let s = field.surface(&ray, &hit);
            assert!((s.point.y - x).abs() < 1e-12);
            assert!(
                s.normal
                    .normalize()
                    .dot(DVec3::new(-1.0, 1.0, 0.0).normalize())
                    > 1.0 - 1e-12
            );
        }
        // Outside the unit square there is nothing.
        let beside = Ray::new(DVec3::new(1.5, 3.0, 0.5), -DVec3::Y);
        assert!(field.intersect(&beside, f64::INFINITY).is_none());
    }

    #[test]
    fn smooth_normals_follow_the_height_function() {
        let (_, field) = grid();
        let normals = field.mesh().normals().expect("smooth");
        assert!(
            normals
                .iter()
                .all(|n| n.y > 0.0 && (n.length() - 1.0).abs() < 1e-12)
        );
        assert_eq!(field.size(), (4, 3));
        assert!(matches!(field.solidity(), Solidity::Surface(_)));
        let b = field.bounds().unwrap();
        assert!(b.min.x <= 0.0 && b.max.x >= 1.0 && b.max.y >= 0.4);
    }

    #[test]
    fn grids_that_cannot_be_drawn_are_refused() {
        assert!(Heightfield::new(1, 5, &[0.0; 5]).is_none());
        assert!(Heightfield::new(2, 2, &[0.0; 3]).is_none());
        assert!(Heightfield::new(2, 2, &[0.0, f64::NAN, 0.0, 0.0]).is_none());
    }
}
