//! An area light: a parallelogram cut into n × m cells, each a point light of
//! the light's colour over n·m, at its cell's centre or at a point in its
//! cell drawn per shading point and camera sample (soft shadows).

use super::{Light, LightSample, point};
use crate::math::DVec3;
use crate::sampling::{Dimension, PixelSample};

/// Where an area light is and how it is cut.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AreaLight {
    /// The parallelogram's centre.
    pub position: DVec3,
    /// The first edge; the cells' columns run along it.
    pub u: DVec3,
    /// The second edge; the cells' rows run along it.
    pub v: DVec3,
    /// Cells along `u` and along `v`, each at least 1.
    pub cells: [u32; 2],
    /// Whether each cell's light lies at a point drawn inside the cell
    /// (else at its centre).
    pub jitter: bool,
}

impl AreaLight {
    /// How many cells, so how many shadow rays per shading point.
    #[must_use]
    pub fn cell_count(&self) -> u32 {
        self.cells[0] * self.cells[1]
    }

    /// The point at `(s, t)` in [0, 1)² of cell `(i, j)`: (0.5, 0.5) is its
    /// centre.
    #[must_use]
    #[inline]
    pub fn point_in_cell(&self, i: u32, j: u32, (s, t): (f64, f64)) -> DVec3 {
        let a = (f64::from(i) + s) / f64::from(self.cells[0]) - 0.5;
        let b = (f64::from(j) + t) / f64::from(self.cells[1]) - 0.5;
        self.position + a * self.u + b * self.v
    }

    /// The sample of cell `cell` (numbered row by row along `u`) for the
    /// shading point `point`. A jittered cell's light lies at a point drawn
    /// for the shading point (`key`) and the camera sample `pixel`.
    #[inline(never)]
    pub(super) fn sample(
        &self,
        light: &Light,
        cell: u32,
        point: DVec3,
        pixel: &PixelSample,
        key: u64,
    ) -> Option<LightSample> {
        let at = if self.jitter {
            pixel.stratified(Dimension::LightU, key ^ (u64::from(cell) << 40))
        } else {
            (0.5, 0.5)
        };
        let (i, j) = (cell % self.cells[0], cell / self.cells[0]);
        let share = 1.0 / f64::from(self.cell_count());
        point::sample(light, self.point_in_cell(i, j, at), point, share)
    }
}
