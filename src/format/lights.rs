//! The `lights` list: each light checked and built.

use super::ast::{self, ColorDef, FadeDef, Number};
use super::checks::{Result, fail, optional_color, vec3};
use super::path::Path;
use crate::light::{AreaLight, Fade, Light, LightKind, SpotLight};
use crate::math::{DVec3, Rgb};
use crate::models::values;

/// The most cells an area light may have: each is a shadow ray per shading
/// point.
pub const MAX_AREA_CELLS: u32 = 4096;

/// A light of the file (an `import` is read by the caller).
pub(super) fn light(def: &ast::LightDef, path: &Path) -> Result<Light> {
    let (kind, colors, fade, path) = match def {
        ast::LightDef::Point(p) => (
            LightKind::Point {
                position: vec3(&p.position),
            },
            (&p.color, &p.diffuse, &p.specular),
            &p.fade,
            path.key("point"),
        ),
        ast::LightDef::Directional(d) => {
            let path = path.key("directional");
            let Some(direction) = vec3(&d.direction).try_normalize() else {
                return fail(&path.key("direction"), "the direction must not be zero");
            };
            (
                LightKind::Directional { direction },
                (&d.color, &d.diffuse, &d.specular),
                &None,
                path,
            )
        }
        ast::LightDef::Spot(d) => {
            let path = path.key("spot");
            (
                LightKind::Spot(spot(d, &path)?),
                (&d.color, &d.diffuse, &d.specular),
                &d.fade,
                path,
            )
        }
        ast::LightDef::Area(d) => {
            let path = path.key("area");
            (
                LightKind::Area(area(d, &path)?),
                (&d.color, &d.diffuse, &d.specular),
                &d.fade,
                path,
            )
        }
        ast::LightDef::Import(_) => unreachable!("imported lights are read by the caller"),
    };
    let (diffuse, specular) = colours(colors, &path)?;
    Ok(Light {
        kind,
        diffuse,
        specular,
        fade: fade
            .as_ref()
            .map(|f| self::fade(f, &path.key("fade")))
            .transpose()?,
    })
}

/// `color` for both terms, `diffuse` and `specular` overriding one.
fn colours(
    (color, diffuse, specular): (&Option<ColorDef>, &Option<ColorDef>, &Option<ColorDef>),
    path: &Path,
) -> Result<(Rgb, Rgb)> {
    let base = optional_color(color, Rgb::ONE, &path.key("color"))?;
    Ok((
        optional_color(diffuse, base, &path.key("diffuse"))?,
        optional_color(specular, base, &path.key("specular"))?,
    ))
}

fn fade(def: &FadeDef, path: &Path) -> Result<Fade> {
    let distance = values::positive(def.distance.0, "the fade distance")
        .or_else(|m| fail(&path.key("distance"), m))?;
    let power = match def.power {
        None => 2.0,
        Some(Number(p)) => {
            values::non_negative(p, "the fade power").or_else(|m| fail(&path.key("power"), m))?
        }
    };
    Ok(Fade { distance, power })
}

/// An angle in degrees from 0 to 90.
fn half_angle(n: Option<Number>, default: f64, path: &Path, what: &str) -> Result<f64> {
    let v = n.map_or(default, |n| n.0);
    if !(0.0..=90.0).contains(&v) {
        return fail(
            path,
            format!("{what} is a half-angle of the cone in degrees, from 0 to 90; found {v}"),
        );
    }
    Ok(v)
}

fn spot(d: &ast::SpotLightDef, path: &Path) -> Result<SpotLight> {
    // POV-Ray's defaults.
    let radius = half_angle(d.radius, 30.0, &path.key("radius"), "`radius`")?;
    let falloff = half_angle(d.falloff, 45.0, &path.key("falloff"), "`falloff`")?;
    if falloff < radius {
        return fail(
            &path.key("falloff"),
            format!(
                "`falloff` ({falloff}°) must not be below `radius` ({radius}°): the light fades \
                 from full at `radius` to none at `falloff`"
            ),
        );
    }
    let tightness = match d.tightness {
        None => 0.0,
        Some(Number(t)) => {
            values::non_negative(t, "the tightness").or_else(|m| fail(&path.key("tightness"), m))?
        }
    };
    let position = vec3(&d.position);
    let axis = vec3(&d.look_at) - position;
    if !axis.is_finite() {
        return fail(
            &path.key("look_at"),
            "`look_at` is too far from `position`: their difference overflows",
        );
    }
    SpotLight::new(
        position,
        axis,
        radius.to_radians(),
        falloff.to_radians(),
        tightness,
    )
    .map_or_else(
        || {
            fail(
                &path.key("look_at"),
                "`look_at` equals `position`: the spot has no direction to shine in",
            )
        },
        Ok,
    )
}

fn area(d: &ast::AreaLightDef, path: &Path) -> Result<AreaLight> {
    let (u, v) = (vec3(&d.u), vec3(&d.v));
    let area = u.cross(v).length();
    if !(area > 0.0 && area.is_finite()) {
        let which = if u == DVec3::ZERO || v == DVec3::ZERO {
            "an edge is zero"
        } else {
            "`u` and `v` are parallel"
        };
        return fail(
            path,
            format!(
                "the area light has no area ({which}); `u` and `v` span its parallelogram and \
                 must point different ways"
            ),
        );
    }
    let [n, m] = d.samples.map_or([4, 4], |[a, b]| [a.0, b.0]);
    if n == 0 || m == 0 || u64::from(n) * u64::from(m) > u64::from(MAX_AREA_CELLS) {
        return fail(
            &path.key("samples"),
            format!(
                "expected [n, m], each at least 1 and n·m at most {MAX_AREA_CELLS} (each cell is \
                 a shadow ray per shading point), found [{n}, {m}]"
            ),
        );
    }
    Ok(AreaLight {
        position: vec3(&d.position),
        u,
        v,
        cells: [n, m],
        jitter: d.jitter.unwrap_or(true),
    })
}
