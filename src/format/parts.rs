//! The parts of the file that are not nodes: image settings, the camera,
//! lights, materials and transforms, each checked and built.

use super::ast;
use super::checks::{
    BuildError, Result, count, fail, optional_color, positive, unit_interval, vec3,
};
use super::model_files::Models;
use super::path::Path;
use crate::camera::{Camera, Projection};
use crate::light::{Light, LightKind};
use crate::limits::{MAX_DEPTH, MAX_IMAGE_SIDE};

use crate::math::{DMat4, DVec3, Rgb, Transform};
use crate::scene::RenderSettings;
use crate::text::closest;

pub(super) fn settings(image: &ast::ImageDef, path: &Path) -> Result<RenderSettings> {
    let d = RenderSettings::default();
    Ok(RenderSettings {
        width: count(image.width, d.width, 1, MAX_IMAGE_SIDE, &path.key("width"))?,
        height: count(
            image.height,
            d.height,
            1,
            MAX_IMAGE_SIDE,
            &path.key("height"),
        )?,
        samples: count(image.samples, d.samples, 1, u32::MAX, &path.key("samples"))?,
        max_depth: count(
            image.max_depth,
            d.max_depth,
            0,
            MAX_DEPTH,
            &path.key("max_depth"),
        )?,
        adc_bailout: unit_interval(image.adc_bailout, d.adc_bailout, &path.key("adc_bailout"))?,
        max_rays_per_sample: d.max_rays_per_sample,
        filter_textures: image.filter_textures.unwrap_or(d.filter_textures),
    })
}

pub(super) fn camera(def: &ast::CameraDef, path: &Path, models: &mut Models) -> Result<Camera> {
    if def.file.is_none() && def.name.is_some() {
        return fail(
            &path.key("name"),
            "`name` picks one of the cameras of a glTF `file`; give the `file` too",
        );
    }
    if let Some(file) = &def.file {
        if def.position.is_some() || def.look_at.is_some() {
            return fail(
                path,
                "give the camera either `file` or `position` and `look_at`, not both",
            );
        }
        // The file's camera comes whole: its own settings would be ignored.
        let own = [
            ("up", def.up.is_some()),
            ("fov", def.fov.is_some()),
            ("projection", def.projection.is_some()),
            ("view_height", def.view_height.is_some()),
        ];
        if let Some((key, _)) = own.iter().find(|(_, given)| *given) {
            return fail(
                &path.key(key),
                format!(
                    "`{key}` does not go with `file`: the camera is taken from the \
                     glTF file as it is (its projection and field of view included)"
                ),
            );
        }
        let scene = models.gltf(file, &path.key("file"))?;
        let chosen = match &def.name {
            Some(name) => scene
                .cameras
                .iter()
                .find(|c| &c.name == name)
                .ok_or_else(|| {
                    let names: Vec<&str> = scene.cameras.iter().map(|c| c.name.as_str()).collect();
                    BuildError::Invalid {
                        path: path.key("name").segments(),
                        message: format!(
                            "`{file}` has no camera `{name}` (it has {})",
                            super::error::one_of(&names)
                        ),
                        suggestion: closest(name, names.iter().copied()).map(str::to_owned),
                    }
                })?,
            None => scene.cameras.first().ok_or_else(|| {
                BuildError::invalid(&path.key("file"), format!("`{file}` has no camera"))
            })?,
        };
        return Camera::look_at(
            chosen.position,
            chosen.position + chosen.forward,
            chosen.up,
            chosen.projection,
        )
        .map_err(|e| BuildError::invalid(&path.key("file"), e.to_string()));
    }
    let (Some(position), Some(look_at)) = (&def.position, &def.look_at) else {
        let missing = if def.position.is_none() {
            "position"
        } else {
            "look_at"
        };
        return fail(
            path,
            format!("missing key `{missing}` (or a glTF `file` to take the camera from)"),
        );
    };
    let projection = match def.projection.unwrap_or(ast::ProjectionDef::Perspective) {
        ast::ProjectionDef::Perspective => {
            let fov = def.fov.map_or(60.0, |n| n.0);
            if !(fov > 0.0 && fov < 180.0) {
                return fail(
                    &path.key("fov"),
                    format!("the field of view must be between 0 and 180 degrees, found {fov}"),
                );
            }
            Projection::Perspective {
                fov_y: fov.to_radians(),
            }
        }
        ast::ProjectionDef::Orthographic => {
            let Some(h) = def.view_height else {
                return fail(
                    path,
                    "an orthographic camera needs `view_height`, the visible height in world units",
                );
            };
            Projection::Orthographic {
                view_height: positive(h, &path.key("view_height"), "view_height")?,
            }
        }
    };
    let up = def.up.as_ref().map_or(DVec3::Y, vec3);
    Camera::look_at(vec3(position), vec3(look_at), up, projection).map_err(|e| {
        let at = match e {
            crate::camera::CameraError::NoDirection | crate::camera::CameraError::TooFar => {
                path.key("look_at")
            }
            crate::camera::CameraError::UpParallel if def.up.is_some() => path.key("up"),
            crate::camera::CameraError::UpParallel => path.key("look_at"),
            // Caught above with the value in the file's units; this is the
            // camera's own check, for what rounding may still let through.
            crate::camera::CameraError::FieldOfView => path.key("fov"),
            crate::camera::CameraError::ViewHeight => path.key("view_height"),
        };
        BuildError::invalid(&at, e.to_string())
    })
}

pub(super) fn light(def: &ast::LightDef, path: &Path) -> Result<Light> {
    let (kind, colors, path) = match def {
        ast::LightDef::Point(p) => (
            LightKind::Point {
                position: vec3(&p.position),
            },
            (&p.color, &p.diffuse, &p.specular),
            path.key("point"),
        ),
        ast::LightDef::Import(_) => unreachable!("imported lights are read by the caller"),
        ast::LightDef::Directional(d) => {
            let Some(direction) = vec3(&d.direction).try_normalize() else {
                return fail(
                    &path.key("directional").key("direction"),
                    "the direction must not be zero",
                );
            };
            (
                LightKind::Directional { direction },
                (&d.color, &d.diffuse, &d.specular),
                path.key("directional"),
            )
        }
    };
    let (c, diffuse, specular) = colors;
    let base = optional_color(c, Rgb::ONE, &path.key("color"))?;
    Ok(Light {
        kind,
        diffuse: optional_color(diffuse, base, &path.key("diffuse"))?,
        specular: optional_color(specular, base, &path.key("specular"))?,
    })
}

pub(super) fn transform(ops: &[ast::TransformDef], path: &Path) -> Result<Transform> {
    let mut t = Transform::IDENTITY;
    for (i, op) in ops.iter().enumerate() {
        let op_path = path.index(i);
        let step = match op {
            ast::TransformDef::Translate(v) => Ok(Transform::translation(vec3(v))),
            ast::TransformDef::Scale(ast::ScaleDef::Uniform(s)) => {
                Transform::scaling(DVec3::splat(*s))
            }
            ast::TransformDef::Scale(ast::ScaleDef::PerAxis(v)) => Transform::scaling(vec3(v)),
            ast::TransformDef::Rotate(ast::RotateDef::Euler(v)) => {
                let [x, y, z] = v.0.map(f64::to_radians);
                Ok(Transform::rotation_x(x)
                    .then(&Transform::rotation_y(y))
                    .then(&Transform::rotation_z(z)))
            }
            ast::TransformDef::Rotate(ast::RotateDef::AxisAngle(aa)) => {
                Transform::rotation_axis(vec3(&aa.axis), aa.angle.0.to_radians())
            }
            ast::TransformDef::Matrix(m) => {
                Transform::from_matrix(DMat4::from_cols_array(&m.0).transpose())
            }
        };
        let step = step.map_err(|e| BuildError::invalid(&op_path, e.to_string()))?;
        t = t.then(&step);
        if !t.matrix().is_finite() || !t.inverse_matrix().is_finite() {
            return fail(&op_path, "the transform overflows the range of numbers");
        }
    }
    Ok(t)
}
