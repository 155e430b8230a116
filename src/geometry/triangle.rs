//! The watertight ray-triangle test of Woop, Benthin and Wald (2013), split
//! in two halves so that a mesh can run the first on two triangles at once:
//! the signed areas without branches, then the division for `t` only where
//! the ray passes inside.

use crate::math::{DVec3, Ray};

/// The ray, prepared once per mesh for the watertight test: the axis the
/// direction is largest along becomes z (`kz`; x and y are the two after it,
/// cyclically), and the shear that makes the ray the z axis.
///
/// The test is compiled once for each choice of z ([`ShearedRay::test`] takes
/// it as a constant), so that picking a vertex's coordinates costs no
/// branches; the traversal is entered through [`along_z!`]. Unlike pbrt, x and
/// y are not swapped when the ray runs towards negative z: that would only
/// turn the signs of the three edge functions and their sum, and with them
/// the triangle's winding, which nothing here uses; the hit's `t` and weights
/// are the same to the bit.
pub(super) struct ShearedRay {
    origin: DVec3,
    pub(super) kz: usize,
    shear: DVec3,
}

impl ShearedRay {
    pub(super) fn new(ray: &Ray) -> Self {
        let d = ray.direction;
        let a = d.abs();
        let kz = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let (kx, ky) = ((kz + 1) % 3, (kz + 2) % 3);
        ShearedRay {
            origin: ray.origin,
            kz,
            shear: DVec3::new(d[kx] / d[kz], d[ky] / d[kz], 1.0 / d[kz]),
        }
    }

    /// The test of triangle `corners` against the ray. `KZ` must be this
    /// ray's `kz`.
    #[inline(always)]
    pub(super) fn test<const KZ: usize>(&self, corners: [DVec3; 3], t_max: f64) -> TriangleTest {
        let seen = self.project::<KZ>(corners);
        if seen.inside {
            self.finish(&seen, t_max)
        } else {
            TriangleTest::MISS
        }
    }

    /// The first half of the test: the triangle seen along the ray.
    ///
    /// Written with no branches: the leaves test their triangles two at a
    /// time ([`Mesh::test_pair`]), and two of these side by side become vector
    /// instructions, one for both triangles at each step.
    #[inline(always)]
    pub(super) fn project<const KZ: usize>(&self, corners: [DVec3; 3]) -> Projected {
        debug_assert_eq!(KZ, self.kz);
        let (kx, ky, kz) = ((KZ + 1) % 3, (KZ + 2) % 3, KZ);
        let s = self.shear;
        let [a, b, c] = corners.map(|p| p - self.origin);
        let ax = a[kx] - s.x * a[kz];
        let ay = a[ky] - s.y * a[kz];
        let bx = b[kx] - s.x * b[kz];
        let by = b[ky] - s.y * b[kz];
        let cx = c[kx] - s.x * c[kz];
        let cy = c[ky] - s.y * c[kz];
        // Scaled barycentrics: signed areas seen along the ray.
        let u = cx * by - cy * bx;
        let v = ax * cy - ay * cx;
        let w = bx * ay - by * ax;
        Projected {
            // Inside when no area is negative or none positive (one side or
            // the other); `|` rather than `||`, so there is nothing to branch on.
            inside: !(u < 0.0 || v < 0.0 || w < 0.0) | !(u > 0.0 || v > 0.0 || w > 0.0),
            areas: [u, v, w],
            heights: [a[kz], b[kz], c[kz]],
        }
    }

    /// The second half of the test: where along the ray the triangle is met,
    /// and whether that is within `(0, t_max)` (never for a triangle the ray
    /// passes outside of).
    #[inline(always)]
    pub(super) fn finish(&self, seen: &Projected, t_max: f64) -> TriangleTest {
        let [u, v, w] = seen.areas;
        let [az, bz, cz] = seen.heights;
        let sz = self.shear.z;
        let det = u + v + w;
        let t_scaled = u * (sz * az) + v * (sz * bz) + w * (sz * cz);
        let t = t_scaled / det;
        TriangleTest {
            hit: seen.inside & (det != 0.0) & (t > 0.0) & (t < t_max),
            t,
            areas: [u, v, w],
        }
    }
}

/// A triangle seen along the ray: whether the ray passes inside it, its
/// signed areas `u`, `v`, `w`, and its corners' heights along the ray's z
/// axis before the shear.
#[derive(Clone, Copy)]
pub(super) struct Projected {
    pub(super) inside: bool,
    pub(super) areas: [f64; 3],
    heights: [f64; 3],
}

impl Projected {
    pub(super) const OUTSIDE: Projected = Projected {
        inside: false,
        areas: [0.0; 3],
        heights: [0.0; 3],
    };
}

/// One triangle's test: whether the ray meets it within the limit, where
/// (`t`), and its scaled barycentric weights, the signed areas `u`, `v`, `w`
/// (meaningful only for a hit).
#[derive(Clone, Copy)]
pub(super) struct TriangleTest {
    pub(super) hit: bool,
    pub(super) t: f64,
    pub(super) areas: [f64; 3],
}

impl TriangleTest {
    pub(super) const MISS: TriangleTest = TriangleTest {
        hit: false,
        t: f64::INFINITY,
        areas: [0.0; 3],
    };

    /// The barycentric weights of the three corners.
    pub(super) fn weights(&self) -> [f64; 3] {
        let [u, v, w] = self.areas;
        let det = u + v + w;
        [u / det, v / det, w / det]
    }
}
