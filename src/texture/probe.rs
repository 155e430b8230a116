//! Where a pattern is looked at, and how big the look is.

use crate::math::{DVec2, DVec3, Transform};

/// A point at which a pattern is evaluated, in the pattern's space, with
/// what filtering needs: the surface's unit normal there (the footprint
/// lies across it, not along it) and the footprint's radius; and the
/// surface's own texture coordinates with the footprint's radius in them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Probe {
    /// The point, in pattern space.
    pub point: DVec3,
    /// The surface's unit normal at the point, in pattern space.
    pub normal: DVec3,
    /// The footprint's radius, in pattern units (0: a point).
    pub radius: f64,
    /// The surface's texture coordinates (v up), moved by the patterns'
    /// transforms as the point `(u, v, 0)` is.
    pub uv: DVec2,
    /// The footprint's radius in texture coordinates.
    pub uv_radius: f64,
}

impl Probe {
    /// The probe seen from a pattern's own space (`to` maps this one's
    /// points there).
    #[must_use]
    pub fn moved(&self, to: &PatternTransform) -> Probe {
        let (from_here, stretch) = (&to.pattern_from_parent, to.stretch);
        let uv = from_here.apply_point(self.uv.extend(0.0)).truncate();
        Probe {
            point: from_here.apply_point(self.point),
            normal: from_here
                .apply_normal(self.normal)
                .try_normalize()
                .unwrap_or(self.normal),
            radius: self.radius * stretch,
            uv,
            uv_radius: self.uv_radius * stretch,
        }
    }

    /// The footprint as a box: half-widths per axis of a disc of the
    /// footprint's radius lying across the normal.
    #[must_use]
    #[inline]
    pub fn half_widths(&self) -> DVec3 {
        if self.radius == 0.0 {
            return DVec3::ZERO;
        }
        let n2 = self.normal * self.normal;
        self.radius * (DVec3::ONE - n2).max(DVec3::ZERO).powf(0.5)
    }
}

/// A pattern's own placement: `pattern_from_parent` (the inverse of its
/// `transform`) and how much it stretches lengths, worked out once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PatternTransform {
    /// Takes the parent's points into the pattern's space.
    pub pattern_from_parent: Transform,
    /// [`Transform::stretch`] of it.
    pub stretch: f64,
}

impl PatternTransform {
    /// The placement of a pattern whose own transform is `own`.
    #[must_use]
    pub fn new(own: &Transform) -> PatternTransform {
        let pattern_from_parent = own.inverse();
        PatternTransform {
            stretch: pattern_from_parent.stretch(),
            pattern_from_parent,
        }
    }
}
