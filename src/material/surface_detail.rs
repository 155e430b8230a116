//! What tilts the shading normal: bump patterns and normal maps. Both tilt
//! only the normal that shading reads; the geometric normal, which places
//! secondary rays and decides the side a ray is on, stays as it is.

use super::{ShadingPoint, mean_channel};
use crate::math::{DVec2, DVec3};
use crate::texture::{ImageMap, Pattern, Probe};

/// A bump pattern: the shading normal tilts against the gradient of a
/// scalar pattern (the mean of its channels), as if the surface rose where
/// the pattern is high, `amount` times as steeply.
#[derive(Clone, Debug)]
pub struct Bump {
    /// How steep the bumps are: 1 tilts the normal by the gradient itself.
    pub amount: f64,
    /// The heights.
    pub pattern: Pattern,
}

impl Bump {
    /// The normal `n` (unit, facing the viewer) tilted at the point `at`,
    /// whose probe is `probe`; `probe_at` gives the probe of a world point
    /// near it.
    #[must_use]
    pub fn tilt(
        &self,
        n: DVec3,
        at: &ShadingPoint,
        probe: &Probe,
        probe_at: impl Fn(DVec3) -> Probe,
    ) -> DVec3 {
        let height = |p: &Probe| mean_channel(self.pattern.color(p));
        let gradient = if self.pattern.reads_uv() {
            // Heights over the surface's own coordinates: differences in
            // u and v, carried to space along the tangent frame (the
            // coordinates taken as locally even, `density` units a length).
            let Some((tangent, bitangent)) = frame(n, at) else {
                return n;
            };
            let step = probe.uv_radius.max(1e-4);
            let along = |d: DVec2| {
                let mut p = *probe;
                p.uv += d;
                height(&p)
            };
            // Forward differences: three evaluations rather than four.
            let here = height(probe);
            let du = (along(DVec2::new(step, 0.0)) - here) / step;
            let dv = (along(DVec2::new(0.0, step)) - here) / step;
            f64::from(at.coords.density) * (du * tangent + dv * bitangent)
        } else {
            // Forward differences along two directions across the normal
            // (only the slope across it tilts the normal: three evaluations),
            // a footprint apart (or a tiny relative step for a point), so
            // that the bumps are as smooth as the colours are filtered.
            let scale = 1.0 + at.point.abs().max_element();
            let step = at.radius.max(1e-6 * scale);
            let here = height(probe);
            let (e1, e2) = n.any_orthonormal_pair();
            let slope = |e: DVec3| (height(&probe_at(at.point + step * e)) - here) / step;
            slope(e1) * e1 + slope(e2) * e2
        };
        let across = gradient - gradient.dot(n) * n;
        if self.amount == 0.0 || across == DVec3::ZERO {
            return n;
        }
        (n - self.amount * across).try_normalize().unwrap_or(n)
    }
}

/// A tangent-space normal map (as glTF's): each texel's red, green and blue
/// are the normal's components along the tangent, the bitangent and the
/// surface normal, from -1 (0) to 1 (full); red and green are scaled by
/// `scale`.
#[derive(Clone, Debug)]
pub struct NormalMap {
    /// The map, read in linear values with the surface's own coordinates.
    pub map: ImageMap,
    /// Scales the tilt (glTF's `normalTexture.scale`).
    pub scale: f64,
}

impl NormalMap {
    /// The normal `n` (unit, facing the viewer) tilted by the map at the
    /// probe. A surface without a tangent there keeps `n`.
    #[must_use]
    pub fn tilt(&self, n: DVec3, at: &ShadingPoint, probe: &Probe) -> DVec3 {
        // The map speaks of the outward side; seen from inside, its tilt
        // is mirrored through the surface (a bump is a dent from behind).
        let outward = if at.from_inside { -n } else { n };
        let Some((tangent, bitangent)) = frame(outward, at) else {
            return n;
        };
        let texel = self.map.color(probe);
        let local = DVec3::new(
            (2.0 * texel.x - 1.0) * self.scale,
            (2.0 * texel.y - 1.0) * self.scale,
            2.0 * texel.z - 1.0,
        );
        let tilted = local.x * tangent + local.y * bitangent + local.z * outward;
        let Some(tilted) = tilted.try_normalize() else {
            return n;
        };
        if at.from_inside {
            tilted - 2.0 * tilted.dot(outward) * outward
        } else {
            tilted
        }
    }
}

/// The tangent frame at the point around the normal `n`: the tangent made
/// perpendicular to `n`, and the bitangent `n × t` by the frame's
/// handedness. `None` where the surface has no tangent.
fn frame(n: DVec3, at: &ShadingPoint) -> Option<(DVec3, DVec3)> {
    let t = at.coords.tangent();
    let t = (t - t.dot(n) * n).try_normalize()?;
    let sign = if at.coords.tangent[3] < 0.0 {
        -1.0
    } else {
        1.0
    };
    Some((t, sign * n.cross(t)))
}
