//! The ray-box slab test in `f32`, with every rounding turned towards
//! entering, so that a ray never misses a box that contains its hit.

use super::wide::{WIDTH, WideNode};
use crate::math::Ray;
use glam::Vec4;

/// A ray prepared for box tests in `f32`.
///
/// Per axis it holds the reciprocal direction, the side of a box the ray
/// enters by (the max side when it travels towards negative coordinates), so
/// the near and far planes of every slab are picked by index, without
/// comparing, and the origin rounded for each: the near plane's distance may
/// come out smaller than the truth, never larger, and the far plane's larger,
/// never smaller.
///
/// A direction of unusual length (its largest component outside 10^-8 to
/// 10^8, as in an object scaled by 10^-9) is first divided by
/// a power of two, `scale`, that brings its largest component to between 1
/// and 2, so that the reciprocals and distances stay well inside the `f32`
/// range; a distance `t` along the [`Ray`] is then `t * scale` here.
#[derive(Clone, Copy, Debug)]
pub struct RayBoxTest {
    origin_for_near: [f32; 3],
    origin_for_far: [f32; 3],
    inv_dir: [f32; 3],
    near_side: [usize; 3],
    /// Turns a distance along the ray into this test's units (1 for most
    /// rays).
    scale: f64,
}

/// Directions whose largest component is of this size are tested as they
/// are, others scaled first.
const ORDINARY_LENGTHS: std::ops::RangeInclusive<f32> = 1.0e-8..=1.0e8;

/// The largest origin coordinate the box test takes as it is. Beyond it the
/// origin is clamped (a scene that far out has lost its boxes to rounding
/// anyway), so that the distances to the empty lanes' planes, at the ends of
/// the `f32` range, stay finite and on the side that keeps them empty.
const MAX_COORDINATE: f32 = 1.0e38;

/// Shrinks a computed entry distance below the true one. The distance to a
/// plane passes through four roundings (the direction's to `f32`, its
/// reciprocal, the difference and the product; the origin's and the plane's
/// are directed), each by at most 2^-24 of the value. Taking away 16 such
/// units, after the product's own rounding, leaves it below the truth, and
/// below the computed exit of any box the exact ray enters (which the same
/// roundings can have lowered by at most 4 units).
const NEAR_SHRINK: f32 = 1.0 - 16.0 * f32::EPSILON * 0.5;

impl RayBoxTest {
    /// Prepares `ray`. A NaN in it becomes a number (the clamps below pass
    /// over it), so that even the traversal of a broken ray enters no empty
    /// lane and ends.
    #[must_use]
    #[inline]
    pub fn new(ray: &Ray) -> Self {
        let d = ray.direction;
        // glam's `Vec4` (one 128-bit register; the last lane unused), so that
        // each step is one vector instruction for all three axes.
        let d32 = d.as_vec3();
        let mut inv = Vec4::ONE / d32.extend(1.0);
        let mut scale = 1.0;
        // The test reads the direction, not the reciprocals, so that it need
        // not wait for the division: rays are prepared once per hierarchy
        // entered.
        if !ORDINARY_LENGTHS.contains(&d32.abs().max_element()) {
            // The power of two at or below the largest component (its
            // exponent bits alone); 1 for a direction of zeros or subnormals.
            let largest = d.abs().max_element();
            if largest.is_normal() {
                scale = f64::from_bits(largest.to_bits() & 0x7ff0_0000_0000_0000);
            }
            inv = Vec4::ONE / (d / scale).as_vec3().extend(1.0);
        }
        // Reciprocals are used as they come, infinite ones included: a ray
        // with a zero component stays in the slab it starts in, its faces
        // included, however the zero is signed. (Clamped to a huge finite
        // value, a ray lying in a face at coordinate 0 left the box at once,
        // the origin's outward step there being the smallest number.) Where
        // such a ray starts on a plane the product is NaN, which the slab
        // test passes over as no bound. Only a NaN reciprocal (from a broken
        // ray) becomes a number: `max` passes over it.
        let inv = inv.max(Vec4::splat(f32::NEG_INFINITY));
        // Moving the origin forward (in the direction of travel) makes the
        // distance to any plane smaller, backward larger. The `f64` origin is
        // within half a unit in the last place of its rounding to `f32`; the
        // step is one to two units (and the smallest normal number near 0).
        let o = ray
            .origin
            .as_vec3()
            .extend(0.0)
            .clamp(Vec4::splat(-MAX_COORDINATE), Vec4::splat(MAX_COORDINATE));
        let step = o.abs() * f32::EPSILON + f32::MIN_POSITIVE;
        let (up, down) = (o + step, o - step);
        // Chosen by masks: a branch on the direction's sign would be guessed
        // wrong for half the rays.
        let backward = inv.cmplt(Vec4::ZERO);
        let origin_for_near = Vec4::select(backward, down, up).truncate().to_array();
        let origin_for_far = Vec4::select(backward, up, down).truncate().to_array();
        let inv_dir = inv.truncate().to_array();
        let sides = backward.bitmask() as usize;
        let near_side = [sides & 1, (sides >> 1) & 1, (sides >> 2) & 1];
        Self {
            origin_for_near,
            origin_for_far,
            inv_dir,
            near_side,
            scale,
        }
    }

    /// `t_max` (a distance along the ray) in this test's units, rounded up.
    #[inline(always)]
    pub(super) fn limit(&self, t_max: f64) -> f32 {
        // One to two units above, as the origin's step: cheaper than the
        // build's exact, branching rounding (`wide::round_up`), and paid
        // once per instance level.
        let limit = (t_max * self.scale) as f32;
        limit + (limit * f32::EPSILON + f32::MIN_POSITIVE)
    }

    /// The entry distances into the four lanes' boxes (in this test's units,
    /// never above the true ones), and a bit mask of the lanes the ray may
    /// meet within `(0, limit)`. Written lane by lane over plain arrays,
    /// which the compiler turns into vector instructions.
    #[inline(always)]
    pub(super) fn enter(&self, node: &WideNode, limit: f32) -> ([f32; WIDTH], u32) {
        // Starting the exit distance at the limit makes the slab test also
        // the test against it.
        let mut near = [0.0f32; WIDTH];
        let mut far = [limit; WIDTH];
        for axis in 0..3 {
            let near_side = self.near_side[axis];
            let near_planes = &node.planes[near_side][axis];
            let far_planes = &node.planes[near_side ^ 1][axis];
            let o_near = self.origin_for_near[axis];
            let o_far = self.origin_for_far[axis];
            let inv = self.inv_dir[axis];
            for lane in 0..WIDTH {
                let tn = (near_planes[lane] - o_near) * inv;
                let tf = (far_planes[lane] - o_far) * inv;
                // Plain comparisons compile to single min/max instructions;
                // a NaN (none arises from finite origins and reciprocals)
                // would leave the lane's distance as it was.
                near[lane] = if tn > near[lane] { tn } else { near[lane] };
                far[lane] = if tf < far[lane] { tf } else { far[lane] };
            }
        }
        let mut mask = 0;
        for lane in 0..WIDTH {
            near[lane] *= NEAR_SHRINK;
            let hit = near[lane] <= far[lane];
            mask |= u32::from(hit) << lane;
        }
        (near, mask)
    }
}
