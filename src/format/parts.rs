//! The parts of the file that are not nodes: image settings, the camera,
//! lights, materials and transforms, each checked and built.

use super::ast;
use super::checks::{
    BuildError, Result, count, fail, optional_color, positive, unit_interval, vec3,
};
use super::model_files::Models;
use super::path::Path;
use crate::animation::Clock;
use crate::camera::{Camera, Projection};
use crate::limits::{MAX_DEPTH, MAX_IMAGE_SIDE};

use crate::math::{DMat4, DVec3, Rgb, Transform};
use crate::media::Fog;
use crate::sampling::Adaptive;
use crate::scene::RenderSettings;
use crate::text::closest;

/// The clock of `animation: { frames, fps }`.
pub(super) fn clock(def: &ast::AnimationDef, path: &Path) -> Result<Clock> {
    let frames = count(Some(def.frames), 1, 1, u32::MAX, &path.key("frames"))?;
    let fps = match def.fps {
        Some(n) => positive(n, &path.key("fps"), "`fps`")?,
        None => Clock::DEFAULT_FPS,
    };
    Ok(Clock { frames, fps })
}

/// The image's settings; `max_samples` is the limit in force, named when
/// `samples` is 0 (above it, the limits' own check says how to raise it).
pub(super) fn settings(
    image: &ast::ImageDef,
    path: &Path,
    max_samples: u32,
) -> Result<RenderSettings> {
    let d = RenderSettings::default();
    if image.samples.is_some_and(|c| c.0 == 0) {
        return fail(
            &path.key("samples"),
            format!(
                "expected a whole number of samples per pixel from 1 to {max_samples} \
                 (--max-samples raises the limit), found 0"
            ),
        );
    }
    let samples = count(image.samples, d.samples, 1, u32::MAX, &path.key("samples"))?;
    Ok(RenderSettings {
        width: count(image.width, d.width, 1, MAX_IMAGE_SIDE, &path.key("width"))?,
        height: count(
            image.height,
            d.height,
            1,
            MAX_IMAGE_SIDE,
            &path.key("height"),
        )?,
        samples,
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
        adaptive: image
            .adaptive
            .as_ref()
            .map(|a| adaptive(a, samples, &path.key("adaptive")))
            .transpose()?,
    })
}

/// Adaptive sampling of up to `samples` per pixel.
fn adaptive(def: &ast::AdaptiveDef, samples: u32, path: &Path) -> Result<Adaptive> {
    let threshold = crate::models::values::non_negative(def.threshold.0, "the threshold")
        .or_else(|m| fail(&path.key("threshold"), m))?;
    let min = count(
        def.min,
        Adaptive::DEFAULT_MIN.min(samples),
        1,
        samples,
        &path.key("min"),
    )
    .map_err(|_| {
        BuildError::invalid(
            &path.key("min"),
            format!(
                "`min` is the samples every pixel takes, from 1 to the image's `samples` ({samples}), found {}",
                def.min.map_or(0, |c| c.0)
            ),
        )
    })?;
    Ok(Adaptive { threshold, min })
}

pub(super) fn camera(def: &ast::CameraDef, path: &Path, models: &mut Models) -> Result<Camera> {
    let camera = pinhole(def, path, models)?;
    lens(camera, def, path)
}

/// The camera with the file's lens, if it has one.
fn lens(camera: Camera, def: &ast::CameraDef, path: &Path) -> Result<Camera> {
    if def.aperture.is_none() && def.focal_distance.is_none() {
        return Ok(camera);
    }
    let aperture = def.aperture.map_or(0.0, |n| n.0);
    if !(aperture >= 0.0 && aperture.is_finite()) {
        return fail(
            &path.key("aperture"),
            format!(
                "the aperture is the lens diameter: zero (a pinhole) or positive, found {aperture}"
            ),
        );
    }
    let focal = def
        .focal_distance
        .map(|n| positive(n, &path.key("focal_distance"), "the focal distance"))
        .transpose()?;
    camera
        .with_lens(aperture, focal)
        .map_err(|e| BuildError::invalid(&path.key("aperture"), e.to_string()))
}

/// The camera without its lens.
fn pinhole(def: &ast::CameraDef, path: &Path, models: &mut Models) -> Result<Camera> {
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
        // The file's camera comes whole (a lens may be added): its own
        // settings would be ignored.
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
                     glTF file as it is (its projection and field of view included; \
                     `aperture` and `focal_distance` may add a lens)"
                ),
            );
        }
        let scene = models.gltf(file, &path.key("file"))?;
        // Placed as the file's animations have it at the scene's time.
        let cameras = scene.cameras_at(models.time);
        let chosen = match &def.name {
            Some(name) => cameras.iter().find(|c| &c.name == name).ok_or_else(|| {
                let names: Vec<&str> = cameras.iter().map(|c| c.name.as_str()).collect();
                BuildError::Invalid {
                    path: path.key("name").segments(),
                    message: format!(
                        "`{file}` has no camera `{name}` (it has {})",
                        super::error::one_of(&names)
                    ),
                    suggestion: closest(name, names.iter().copied()).map(str::to_owned),
                }
            })?,
            None => cameras.first().ok_or_else(|| {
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
        ast::ProjectionDef::Fisheye => {
            let fov = def.fov.map_or(180.0, |n| n.0);
            if !(fov > 0.0 && fov <= 360.0) {
                return fail(
                    &path.key("fov"),
                    format!(
                        "a fisheye's field of view (across the image's shorter side) must be \
                         above 0 and at most 360 degrees, found {fov}"
                    ),
                );
            }
            Projection::Fisheye {
                fov: fov.to_radians(),
            }
        }
        ast::ProjectionDef::Equirectangular => {
            if def.fov.is_some() {
                return fail(
                    &path.key("fov"),
                    "an equirectangular camera sees the whole sphere of directions: it takes no `fov`",
                );
            }
            Projection::Equirectangular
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
            crate::camera::CameraError::FisheyeFieldOfView => path.key("fov"),
            crate::camera::CameraError::Aperture => path.key("aperture"),
            crate::camera::CameraError::FocalDistance => path.key("focal_distance"),
        };
        BuildError::invalid(&at, e.to_string())
    })
}

/// The scene's fog.
pub(super) fn fog(def: &ast::FogDef, path: &Path) -> Result<Fog> {
    Ok(Fog {
        color: optional_color(&def.color, Rgb::ZERO, &path.key("color"))?,
        distance: positive(def.distance, &path.key("distance"), "the fog distance")?,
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
