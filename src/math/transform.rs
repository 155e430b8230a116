//! Affine transforms as 4×4 homogeneous matrices with a cached inverse (seed §3.2).

use super::{Aabb, Ray};
use glam::{DMat3, DMat4, DVec3, DVec4};

/// Why a matrix cannot serve as a transform.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum TransformError {
    /// The matrix maps space onto a plane, line or point: it has no inverse.
    #[error("the transform is singular (it flattens space and has no inverse)")]
    Singular,
    /// The last row is not `0 0 0 1`: a projective map, not an affine one.
    #[error("the last row of the matrix must be 0 0 0 1 (projective matrices are not supported)")]
    Projective,
    /// An entry is NaN or infinite.
    #[error("the matrix has an entry that is not a finite number")]
    NotFinite,
    /// The entries are so large that the matrix's scale or inverse overflows.
    #[error("the matrix's entries are so large that its scale overflows the range of numbers")]
    Overflow,
}

/// An affine map `world_from_object` together with its inverse.
///
/// Inverting is free (the two matrices swap). Rigid motions (rotation and
/// translation) are inverted with the transpose trick of seed §3.2.3,
/// `[M T; 0 1]⁻¹ = [Mᵀ -MᵀT; 0 1]`; a composition keeps the exact product of the
/// parts' inverses; only a general user matrix is inverted by elimination.
///
/// ```
/// use strahl::math::{DVec3, Transform};
/// let t = Transform::rotation_y(90f64.to_radians()).then(&Transform::translation(DVec3::X));
/// let p = t.apply_point(DVec3::Z);
/// assert!((p - DVec3::new(2.0, 0.0, 0.0)).length() < 1e-12);
/// assert!((t.inverse().apply_point(p) - DVec3::Z).length() < 1e-12);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    m: DMat4,
    inv: DMat4,
}

impl Default for Transform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

/// Relative tolerance for deciding that a 3×3 block is orthonormal (a rotation or
/// reflection) and may be inverted by transposition.
const ORTHONORMAL_TOLERANCE: f64 = 1e-12;

/// A 3×3 block whose determinant is below this fraction of the product of its
/// column lengths is treated as singular: the test is independent of scale.
const SINGULAR_TOLERANCE: f64 = 1e-12;

impl Transform {
    /// The identity map.
    pub const IDENTITY: Transform = Transform {
        m: DMat4::IDENTITY,
        inv: DMat4::IDENTITY,
    };

    /// A translation by `offset`.
    #[must_use]
    pub fn translation(offset: DVec3) -> Self {
        Self {
            m: DMat4::from_translation(offset),
            inv: DMat4::from_translation(-offset),
        }
    }

    /// A scale by `factors` along x, y and z; every factor must be non-zero.
    pub fn scaling(factors: DVec3) -> Result<Self, TransformError> {
        if !factors.is_finite() {
            return Err(TransformError::NotFinite);
        }
        if factors.cmpeq(DVec3::ZERO).any() {
            return Err(TransformError::Singular);
        }
        Ok(Self {
            m: DMat4::from_scale(factors),
            inv: DMat4::from_scale(factors.recip()),
        })
    }

    /// A rotation by `angle` radians about the x axis (right-hand rule).
    #[must_use]
    pub fn rotation_x(angle: f64) -> Self {
        Self::rigid(DMat4::from_rotation_x(angle))
    }

    /// A rotation by `angle` radians about the y axis (right-hand rule):
    /// a quarter turn takes +z to +x.
    #[must_use]
    pub fn rotation_y(angle: f64) -> Self {
        Self::rigid(DMat4::from_rotation_y(angle))
    }

    /// A rotation by `angle` radians about the z axis (right-hand rule).
    #[must_use]
    pub fn rotation_z(angle: f64) -> Self {
        Self::rigid(DMat4::from_rotation_z(angle))
    }

    /// A rotation by `angle` radians about `axis` (any non-zero length).
    pub fn rotation_axis(axis: DVec3, angle: f64) -> Result<Self, TransformError> {
        if !axis.is_finite() || !angle.is_finite() {
            return Err(TransformError::NotFinite);
        }
        let axis = axis.try_normalize().ok_or(TransformError::Singular)?;
        Ok(Self::rigid(DMat4::from_axis_angle(axis, angle)))
    }

    /// A transform from a general affine matrix; its inverse is computed here once.
    pub fn from_matrix(m: DMat4) -> Result<Self, TransformError> {
        if !m.is_finite() {
            return Err(TransformError::NotFinite);
        }
        if m.row(3) != DVec4::new(0.0, 0.0, 0.0, 1.0) {
            return Err(TransformError::Projective);
        }
        let linear = DMat3::from_mat4(m);
        let scale = linear.x_axis.length() * linear.y_axis.length() * linear.z_axis.length();
        if !scale.is_finite() || !linear.determinant().is_finite() {
            return Err(TransformError::Overflow);
        }
        if scale == 0.0 || linear.determinant().abs() <= SINGULAR_TOLERANCE * scale {
            return Err(TransformError::Singular);
        }
        let inv = if is_orthonormal(&linear) {
            rigid_inverse(&m)
        } else {
            general_inverse(&m)
        };
        Ok(Self { m, inv })
    }

    /// A rotation or rigid motion, inverted by the transpose trick.
    fn rigid(m: DMat4) -> Self {
        Self {
            m,
            inv: rigid_inverse(&m),
        }
    }

    /// This transform followed by `next`: `(self.then(next)).apply(p) == next.apply(self.apply(p))`.
    #[must_use]
    pub fn then(&self, next: &Transform) -> Transform {
        Transform {
            m: next.m * self.m,
            inv: self.inv * next.inv,
        }
    }

    /// Whether both matrices hold only finite numbers: a composition of
    /// finite transforms can overflow (forty nested scales of 1e10).
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.m.is_finite() && self.inv.is_finite()
    }

    /// The inverse map (free: the cached matrices swap roles).
    #[must_use]
    #[inline]
    pub fn inverse(&self) -> Transform {
        Transform {
            m: self.inv,
            inv: self.m,
        }
    }

    /// The forward matrix.
    #[must_use]
    pub fn matrix(&self) -> &DMat4 {
        &self.m
    }

    /// The inverse matrix.
    #[must_use]
    pub fn inverse_matrix(&self) -> &DMat4 {
        &self.inv
    }

    /// The determinant of the linear part: negative for a mirroring
    /// transform, its size the change of volumes.
    #[must_use]
    pub fn linear_determinant(&self) -> f64 {
        DMat3::from_mat4(*self.matrix()).determinant()
    }

    /// How much the transform enlarges lengths, on the geometric mean of
    /// its axes (the cube root of its determinant's size): exact for
    /// uniform scales; 1 for a singular or overflowing one.
    #[must_use]
    pub fn stretch(&self) -> f64 {
        stretch_of(self.linear_determinant())
    }

    /// Whether this is exactly the identity.
    #[must_use]
    pub fn is_identity(&self) -> bool {
        self.m == DMat4::IDENTITY
    }

    /// Whether the linear part is a rotation or reflection (no scale or shear).
    #[must_use]
    pub fn is_rigid(&self) -> bool {
        is_orthonormal(&DMat3::from_mat4(self.m))
    }

    /// Maps a point (w = 1: translation applies).
    #[must_use]
    #[inline]
    pub fn apply_point(&self, p: DVec3) -> DVec3 {
        self.m.transform_point3(p)
    }

    /// Maps a direction (w = 0: translation does not apply).
    #[must_use]
    #[inline]
    pub fn apply_vector(&self, v: DVec3) -> DVec3 {
        self.m.transform_vector3(v)
    }

    /// Maps a surface normal by the inverse transpose (seed §3.2.4), so that it
    /// stays perpendicular to the mapped surface. The result is not normalised.
    #[must_use]
    #[inline]
    pub fn apply_normal(&self, n: DVec3) -> DVec3 {
        // (M⁻¹)ᵀ n: row i of the transposed inverse is column i of the inverse.
        DVec3::new(
            self.inv.x_axis.truncate().dot(n),
            self.inv.y_axis.truncate().dot(n),
            self.inv.z_axis.truncate().dot(n),
        )
    }

    /// Maps a ray. The direction is not renormalised, so the parameter `t` of a
    /// point is the same before and after.
    #[must_use]
    #[inline]
    pub fn apply_ray(&self, ray: &Ray) -> Ray {
        Ray::new(
            self.apply_point(ray.origin),
            self.apply_vector(ray.direction),
        )
    }

    /// A box containing the image of `b` (exact for the box's corners).
    #[must_use]
    pub fn apply_aabb(&self, b: &Aabb) -> Aabb {
        if b.is_empty() {
            return *b;
        }
        b.corners()
            .iter()
            .fold(Aabb::EMPTY, |acc, &c| acc.including(self.apply_point(c)))
    }
}

/// Whether the columns of `m` are unit length and mutually perpendicular.
fn is_orthonormal(m: &DMat3) -> bool {
    let gram = m.transpose() * *m;
    gram.abs_diff_eq(DMat3::IDENTITY, ORTHONORMAL_TOLERANCE)
}

/// The inverse of a rigid motion `[M T; 0 1]` by the transpose trick of seed §3.2.3:
/// `[Mᵀ  -MᵀT; 0 1]`. Only valid when `M` is orthonormal.
#[must_use]
pub fn rigid_inverse(m: &DMat4) -> DMat4 {
    let linear_t = DMat3::from_mat4(*m).transpose();
    let t = m.w_axis.truncate();
    let mut inv = DMat4::from_mat3(linear_t);
    inv.w_axis = (-(linear_t * t)).extend(1.0);
    inv
}

/// The inverse of a general invertible 4×4 matrix by elimination.
#[must_use]
pub fn general_inverse(m: &DMat4) -> DMat4 {
    m.inverse()
}

/// [`Transform::stretch`] of a transform whose linear determinant is `det`.
#[must_use]
pub fn stretch_of(det: f64) -> f64 {
    let size = det.abs();
    if size.is_finite() && size > 0.0 {
        size.cbrt()
    } else {
        1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: DVec3, b: DVec3) -> bool {
        (a - b).length() < 1e-12
    }

    #[test]
    fn rigid_and_general_inverses_agree() {
        let t = Transform::rotation_axis(DVec3::new(1.0, 2.0, -0.5), 0.7)
            .unwrap()
            .then(&Transform::translation(DVec3::new(3.0, -1.0, 4.0)));
        let rigid = rigid_inverse(t.matrix());
        let general = general_inverse(t.matrix());
        assert!(rigid.abs_diff_eq(general, 1e-13), "{rigid} vs {general}");
        assert!(t.is_rigid());
    }

    #[test]
    fn composition_applies_in_order_written() {
        // Scale, then rotate a quarter turn about y, then translate.
        let t = Transform::scaling(DVec3::new(2.0, 1.0, 1.0))
            .unwrap()
            .then(&Transform::rotation_y(std::f64::consts::FRAC_PI_2))
            .then(&Transform::translation(DVec3::new(0.0, 0.0, 5.0)));
        // x=1 -> scaled to 2 on x -> rotated to -z (x -> -z under +90° about y) -> z=3
        assert!(close(t.apply_point(DVec3::X), DVec3::new(0.0, 0.0, 3.0)));
        let back = t.inverse().apply_point(DVec3::new(0.0, 0.0, 3.0));
        assert!(close(back, DVec3::X));
    }

    #[test]
    fn right_hand_rule_rotations() {
        let q = std::f64::consts::FRAC_PI_2;
        assert!(close(
            Transform::rotation_y(q).apply_vector(DVec3::Z),
            DVec3::X
        ));
        assert!(close(
            Transform::rotation_x(q).apply_vector(DVec3::Y),
            DVec3::Z
        ));
        assert!(close(
            Transform::rotation_z(q).apply_vector(DVec3::X),
            DVec3::Y
        ));
    }

    #[test]
    fn normals_stay_perpendicular_under_non_uniform_scale() {
        let t = Transform::scaling(DVec3::new(3.0, 0.5, 1.0))
            .unwrap()
            .then(&Transform::rotation_z(0.3));
        // The plane x + y = 0 with tangent (1, -1, 0) and normal (1, 1, 0).
        let tangent = t.apply_vector(DVec3::new(1.0, -1.0, 0.0));
        let normal = t.apply_normal(DVec3::new(1.0, 1.0, 0.0));
        assert!(tangent.dot(normal).abs() < 1e-12);
        // Transforming the normal like a vector would be wrong here.
        let wrong = t.apply_vector(DVec3::new(1.0, 1.0, 0.0));
        assert!(tangent.dot(wrong).abs() > 0.1);
    }

    #[test]
    fn rays_keep_their_parameter() {
        let t = Transform::scaling(DVec3::splat(4.0))
            .unwrap()
            .then(&Transform::translation(DVec3::ONE));
        let ray = Ray::new(DVec3::new(1.0, 2.0, 3.0), DVec3::new(0.0, 1.0, 0.0));
        let object_ray = t.inverse().apply_ray(&ray);
        for s in [0.0, 0.5, 7.0] {
            assert!(close(t.apply_point(object_ray.at(s)), ray.at(s)));
        }
    }

    #[test]
    fn bad_matrices_are_refused() {
        let mut projective = DMat4::IDENTITY;
        projective.x_axis.w = 0.5;
        assert_eq!(
            Transform::from_matrix(projective),
            Err(TransformError::Projective)
        );
        let flat = DMat4::from_scale(DVec3::new(1.0, 0.0, 1.0));
        assert_eq!(Transform::from_matrix(flat), Err(TransformError::Singular));
        assert_eq!(
            Transform::scaling(DVec3::new(1.0, 0.0, 2.0)),
            Err(TransformError::Singular)
        );
        let mut nan = DMat4::IDENTITY;
        nan.y_axis.y = f64::NAN;
        assert_eq!(Transform::from_matrix(nan), Err(TransformError::NotFinite));
        // A tiny but regular scale is not singular: the test is relative.
        assert!(Transform::from_matrix(DMat4::from_scale(DVec3::splat(1e-6))).is_ok());
    }

    #[test]
    fn general_matrix_with_shear_inverts() {
        let m = DMat4::from_cols_array(&[
            1.0, 0.0, 0.0, 0.0, 0.5, 2.0, 0.0, 0.0, 0.0, 0.3, 1.0, 0.0, 1.0, 2.0, 3.0, 1.0,
        ]);
        let t = Transform::from_matrix(m).unwrap();
        assert!(!t.is_rigid());
        assert!((*t.matrix() * *t.inverse_matrix()).abs_diff_eq(DMat4::IDENTITY, 1e-12));
    }
}
