//! The checks every material and light passes, whatever file it comes from:
//! the scene format, an OBJ's MTL library, glTF or NFF. Each format applies
//! the check for a kind of value to its own values (so that a message can
//! name the file's keyword and place); the model formats, whose values are
//! mapped before they are Phong's, pass what they build through
//! [`check_material`] too. The scene format's messages are these.

use crate::light::Light;
use crate::material::Material;
use crate::math::Rgb;

/// A value a material or light cannot have: the scene format's key for it and
/// what is wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ValueFault {
    /// The key of the value in the scene format (`color`, `ior`, ...).
    pub field: &'static str,
    /// What is wrong with it.
    pub message: String,
}

const NOT_FINITE: &str = "numbers must be finite (NaN and infinity are not allowed)";

/// A colour: finite, no component negative (above 1 is allowed: brighter).
pub fn colour(c: [f64; 3]) -> Result<Rgb, String> {
    if !c.iter().all(|v| v.is_finite()) {
        return Err(NOT_FINITE.into());
    }
    if c.iter().any(|&v| v < 0.0) {
        return Err(format!(
            "colour components must not be negative, found {c:?}"
        ));
    }
    Ok(Rgb::from_array(c))
}

/// A weight from 0 to 1 (reflection, transparency).
pub fn fraction(v: f64) -> Result<f64, String> {
    if v.is_nan() || !(0.0..=1.0).contains(&v) {
        return Err(format!("expected a number from 0 to 1, found {v}"));
    }
    Ok(v)
}

/// A number above 0, `what` naming it in the message.
pub fn positive(v: f64, what: &str) -> Result<f64, String> {
    if !v.is_finite() {
        return Err(NOT_FINITE.into());
    }
    if v <= 0.0 {
        return Err(format!("{what} must be positive, found {v}"));
    }
    Ok(v)
}

/// A finite number, `what` naming it in the message.
pub fn finite(v: f64, what: &str) -> Result<f64, String> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("{what}: {NOT_FINITE}"))
    }
}

/// A number of at least 0, `what` naming it in the message.
pub fn non_negative(v: f64, what: &str) -> Result<f64, String> {
    if !v.is_finite() {
        return Err(NOT_FINITE.into());
    }
    if v < 0.0 {
        return Err(format!("{what} must not be negative, found {v}"));
    }
    Ok(v)
}

/// Checks every value of a material as the scene format does.
pub fn check_material(m: &Material) -> Result<(), ValueFault> {
    let fault = |field: &'static str| move |message| ValueFault { field, message };
    for (field, c) in [
        ("color", m.color),
        ("ambient", m.ambient),
        ("diffuse", m.diffuse),
        ("specular", m.specular),
    ] {
        colour(c.to_array()).map_err(fault(field))?;
    }
    non_negative(m.shininess, "shininess").map_err(fault("shininess"))?;
    fraction(m.reflective).map_err(fault("reflective"))?;
    fraction(m.transparency).map_err(fault("transparency"))?;
    positive(m.ior, "the index of refraction").map_err(fault("ior"))?;
    Ok(())
}

/// Checks a light's colours as the scene format does (its position or
/// direction is the loader's to check).
pub fn check_light(l: &Light) -> Result<(), ValueFault> {
    let fault = |field: &'static str| move |message| ValueFault { field, message };
    colour(l.diffuse.to_array()).map_err(fault("diffuse"))?;
    colour(l.specular.to_array()).map_err(fault("specular"))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_material_passes_and_each_bad_value_is_named() {
        assert_eq!(check_material(&Material::default()), Ok(()));
        let bad = [
            (
                Material {
                    color: Rgb::new(-1.0, 0.0, 0.0),
                    ..Material::default()
                },
                "color",
            ),
            (
                Material {
                    specular: Rgb::splat(f64::NAN),
                    ..Material::default()
                },
                "specular",
            ),
            (
                Material {
                    shininess: -3.0,
                    ..Material::default()
                },
                "shininess",
            ),
            (
                Material {
                    transparency: 7.0,
                    ..Material::default()
                },
                "transparency",
            ),
            (
                Material {
                    reflective: f64::NAN,
                    ..Material::default()
                },
                "reflective",
            ),
            (
                Material {
                    ior: 0.0,
                    ..Material::default()
                },
                "ior",
            ),
        ];
        for (m, field) in bad {
            assert_eq!(check_material(&m).map_err(|f| f.field), Err(field));
        }
        assert_eq!(
            colour([1.0, -1.0, 1.0]).unwrap_err(),
            "colour components must not be negative, found [1.0, -1.0, 1.0]"
        );
        assert_eq!(
            positive(0.0, "the index of refraction").unwrap_err(),
            "the index of refraction must be positive, found 0"
        );
        assert_eq!(
            fraction(-0.5).unwrap_err(),
            "expected a number from 0 to 1, found -0.5"
        );
    }
}
