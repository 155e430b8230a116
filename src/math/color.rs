//! The sRGB transfer functions, shared by the scene format (hex colours, 8-bit
//! textures) and the image writers.

/// The sRGB transfer function: linear light to the encoded value, both in 0..1.
#[must_use]
pub fn linear_to_srgb(c: f64) -> f64 {
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// The inverse sRGB transfer function: an encoded value to linear light.
///
/// ```
/// use strahl::math::{linear_to_srgb, srgb_to_linear};
/// assert!((srgb_to_linear(linear_to_srgb(0.25)) - 0.25).abs() < 1e-12);
/// assert!((srgb_to_linear(1.0) - 1.0).abs() < 1e-12);
/// ```
#[must_use]
pub fn srgb_to_linear(c: f64) -> f64 {
    if c <= 0.040_45 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}
