//! Texture coordinates of a surface's points.

use crate::math::{DVec2, DVec3, Transform, stretch_of};

/// Texture coordinates of a point of a surface, kept small since every
/// hit carries them; with the surface's own colour there (a mesh's vertex
/// colours), which tints its material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceCoords {
    /// `(u, v)`, v up.
    pub uv: [f32; 2],
    /// The direction in which u grows, along the surface (a unit vector,
    /// or zero where the surface has none), and in `[3]` the handedness of
    /// the frame (u, v, normal): 1 or -1, as glTF's tangents.
    pub tangent: [f32; 4],
    /// Texture units per unit of length on the surface (the square root of
    /// the ratio of areas), for the footprint.
    pub density: f32,
    /// The linear colour that multiplies the material's base colour: a
    /// mesh's vertex colours interpolated, white for surfaces without.
    pub color: [f32; 3],
}

impl Default for SurfaceCoords {
    fn default() -> Self {
        SurfaceCoords {
            uv: [0.0; 2],
            tangent: [0.0; 4],
            density: 0.0,
            color: [1.0; 3],
        }
    }
}

impl SurfaceCoords {
    /// Coordinates `uv` with the tangent `dpdu` (any length, or zero), the
    /// handedness `sign` and the `density` of texture units per length.
    #[must_use]
    #[inline]
    pub fn new(uv: DVec2, dpdu: DVec3, sign: f64, density: f64) -> SurfaceCoords {
        let t = dpdu.try_normalize().unwrap_or(DVec3::ZERO);
        SurfaceCoords {
            uv: [uv.x as f32, uv.y as f32],
            tangent: [t.x as f32, t.y as f32, t.z as f32, sign as f32],
            density: density as f32,
            color: [1.0; 3],
        }
    }

    /// The coordinates with the surface colour `color`.
    #[must_use]
    #[inline]
    pub fn with_color(mut self, color: [f32; 3]) -> SurfaceCoords {
        self.color = color;
        self
    }

    /// The unit tangent, or zero.
    #[must_use]
    #[inline]
    pub fn tangent(&self) -> DVec3 {
        let [x, y, z, _] = self.tangent;
        DVec3::new(f64::from(x), f64::from(y), f64::from(z))
    }

    /// The coordinates seen from a space whose `from_here` maps this one's
    /// points there.
    #[must_use]
    #[inline]
    pub fn moved(mut self, from_here: &Transform) -> SurfaceCoords {
        let t = from_here.apply_vector(self.tangent()).try_normalize();
        let t = t.unwrap_or(DVec3::ZERO);
        self.tangent[..3].copy_from_slice(&[t.x as f32, t.y as f32, t.z as f32]);
        // One determinant for both: a mirroring transform turns the frame's
        // handedness, and its size says how much lengths grow.
        let det = from_here.linear_determinant();
        if det < 0.0 {
            self.tangent[3] = -self.tangent[3];
        }
        self.density = (f64::from(self.density) / stretch_of(det)) as f32;
        self
    }
}

/// The fraction of a turn about the y axis from +z towards +x, 0.5 on +z
/// (so that a texture wrapped around faces a viewer on +z with its middle).
#[must_use]
#[inline]
pub fn longitude(x: f64, z: f64) -> f64 {
    0.5 + x.atan2(z) / std::f64::consts::TAU
}

/// Coordinates of a point on a plane through the origin with unit normal
/// `n`, read correctly from the side `n` faces (u × v along `n`): u along
/// `y × n` (x for a wall facing +z; x for a floor and a ceiling, where that
/// vanishes), v along `n × u` (y up a wall, -z on a floor, +z on a ceiling),
/// as a box's faces are.
#[must_use]
pub fn planar(p: DVec3, n: DVec3) -> SurfaceCoords {
    let e1 = DVec3::Y.cross(n).try_normalize().unwrap_or(DVec3::X);
    let e2 = n.cross(e1);
    SurfaceCoords::new(DVec2::new(p.dot(e1), p.dot(e2)), e1, 1.0, 1.0)
}
