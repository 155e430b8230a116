//! PLY vertex colours: the `vertex` element's `red green blue`, as 8- or
//! 16-bit integers (0..255, 0..65535) or as numbers 0..1, all taken as
//! sRGB-encoded (the colours shown on screen, as MeshLab and scanners write
//! them) and made linear here. An `alpha` is not used.

use crate::math::srgb_to_linear;
use ply_rs::ply::{ElementDef, Property, PropertyType, ScalarType};

/// The property names of a vertex colour's channels.
pub(super) const CHANNELS: [&str; 3] = ["red", "green", "blue"];

/// Whether the `vertex` element `element` colours its vertices; an error
/// where it names some channels but not all, or gives one a type that is
/// not a colour's.
pub(super) fn declared(element: &ElementDef) -> Result<bool, String> {
    let present = CHANNELS.map(|c| element.properties.get(c));
    if present.iter().all(Option::is_none) {
        return Ok(false);
    }
    if let Some(k) = present.iter().position(Option::is_none) {
        let have: Vec<&str> = (0..3)
            .filter(|&i| present[i].is_some())
            .map(|i| CHANNELS[i])
            .collect();
        return Err(format!(
            "has vertex colour property `{}` but no `{}`: a colour needs all of `red`, \
             `green` and `blue`",
            have.join("`, `"),
            CHANNELS[k]
        ));
    }
    for (name, def) in CHANNELS.iter().zip(present.into_iter().flatten()) {
        let allowed = matches!(
            def.data_type,
            PropertyType::Scalar(
                ScalarType::UChar | ScalarType::UShort | ScalarType::Float | ScalarType::Double
            )
        );
        if !allowed {
            return Err(format!(
                "gives vertex colour property `{name}` the type {}; a colour channel is a \
                 uchar (0..255), ushort (0..65535), float or double (0..1)",
                type_name(&def.data_type)
            ));
        }
    }
    Ok(true)
}

/// A property type as a PLY header writes it.
fn type_name(t: &PropertyType) -> &'static str {
    match t {
        PropertyType::Scalar(s) => match s {
            ScalarType::Char => "char",
            ScalarType::UChar => "uchar",
            ScalarType::Short => "short",
            ScalarType::UShort => "ushort",
            ScalarType::Int => "int",
            ScalarType::UInt => "uint",
            ScalarType::Float => "float",
            ScalarType::Double => "double",
        },
        PropertyType::List(..) => "list",
    }
}

/// A channel's value as written, scaled to 0..1 (still sRGB-encoded); `None`
/// for a type [`declared`] refuses.
pub(super) fn channel(p: &Property) -> Option<f64> {
    Some(match p {
        Property::UChar(v) => f64::from(*v) / 255.0,
        Property::UShort(v) => f64::from(*v) / 65535.0,
        Property::Float(v) => f64::from(*v),
        Property::Double(v) => *v,
        _ => return None,
    })
}

/// The linear colour of channels scaled to 0..1 (values beyond are held
/// there, and a NaN is taken as 0).
#[must_use]
pub(super) fn linear(encoded: [f64; 3]) -> [f32; 3] {
    encoded.map(|c| {
        let c = if c.is_nan() { 0.0 } else { c.clamp(0.0, 1.0) };
        srgb_to_linear(c) as f32
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bytes_are_srgb_encoded() {
        let [r, g, b] = linear([1.0, 0.0, channel(&Property::UChar(188)).unwrap()]);
        assert_eq!((r, g), (1.0, 0.0));
        // sRGB 188/255 is about half the light.
        assert!((b - 0.5).abs() < 0.01, "{b}");
        assert_eq!(linear([2.0, -1.0, f64::NAN]), [1.0, 0.0, 0.0]);
        assert_eq!(channel(&Property::Int(3)), None);
    }
}
