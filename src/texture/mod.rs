//! Patterns and textures: material inputs that vary over a surface.
//!
//! A [`Pattern`] is evaluated at a [`Probe`]: a point of the pattern's space
//! with the surface's normal there, the size of the ray's footprint and the
//! surface's own texture coordinates. Procedural patterns are scalar
//! [`Field`]s (one file each, listed once in `field_kinds!` below) read
//! through a pair of paints or a colour map; image textures are looked up
//! through a mapping ([`ImageMap`]). Paints may themselves be patterns.
//!
//! Every field takes the footprint as a box of half-widths and returns its
//! mean over that box where that is cheap (exactly for the checker, stripes,
//! rings and gradient; by fading fine octaves for the noises), so that a
//! pattern seen from afar does not alias; image lookups pick a mip level.

mod checker;
mod field;
mod gradient;
mod granite;
pub mod image;
mod image_map;
mod marble;
mod noise;
mod noise_pattern;
mod pattern;
mod pbr;
mod probe;
mod rings;
mod stripes;
mod wood;

pub use checker::Checker;
pub use field::Field;
pub use gradient::Gradient;
pub use granite::Granite;
pub use image::{Encoding, Filter, Texture, Wrap};
pub use image_map::{ImageMap, Mapping};
pub use marble::Marble;
pub use noise::{OCTAVES, fbm, noise, turbulence_vector};
pub use noise_pattern::Noise;
pub use pattern::{Paint, Paints, Pattern, PatternKind};
pub use pbr::{MetalRough, PhongInput};
pub use probe::{PatternTransform, Probe};
pub use rings::Rings;
pub use stripes::Stripes;
pub use wood::Wood;

use crate::math::DVec3;

/// The table of procedural patterns: one line per kind (variant, type, name
/// in the scene format, whether it picks one of two paints rather than
/// reading a colour map). It makes [`FieldKind`] and its dispatch.
macro_rules! field_kinds {
    ($($variant:ident($ty:ty) = $name:literal, $pair:literal;)*) => {
        /// A procedural pattern's field.
        #[derive(Clone, Debug)]
        pub enum FieldKind {
            $(
                #[doc = concat!("The `", $name, "` pattern.")]
                $variant($ty),
            )*
        }

        impl FieldKind {
            /// The names of the procedural patterns in the scene format.
            pub const NAMES: &'static [&'static str] = &[$($name),*];

            /// The pattern's name in the scene format.
            #[must_use]
            pub fn name(&self) -> &'static str {
                match self {
                    $(FieldKind::$variant(_) => $name,)*
                }
            }

            /// Whether the pattern picks between two paints (else it reads a colour map).
            #[must_use]
            pub fn picks_pair(&self) -> bool {
                match self {
                    $(FieldKind::$variant(_) => $pair,)*
                }
            }

            /// The field's value at `p`, averaged over the box of half-widths `w`.
            #[must_use]
            #[inline]
            pub fn value(&self, p: DVec3, w: DVec3) -> f64 {
                match self {
                    $(FieldKind::$variant(f) => f.value(p, w),)*
                }
            }
        }
    };
}

field_kinds! {
    Checker(Checker) = "checker", true;
    Stripes(Stripes) = "stripes", true;
    Rings(Rings) = "rings", true;
    Gradient(Gradient) = "gradient", false;
    Noise(Noise) = "noise", false;
    Marble(Marble) = "marble", false;
    Wood(Wood) = "wood", false;
    Granite(Granite) = "granite", false;
}
