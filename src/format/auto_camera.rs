//! `camera: auto`: the camera framed on the scene's bounded objects (see
//! [`crate::framing`]), placed once the objects are built.

use super::checks::{Result, fail};
use super::path::Path;
use super::scene_bounds::scene_bounds;
use crate::camera::{Camera, Projection};
use crate::math::DVec3;
use crate::scene::SceneGraph;

/// The camera a graph holds until its objects are known.
pub(super) fn placeholder() -> Camera {
    Camera::look_at(
        DVec3::Z,
        DVec3::ZERO,
        DVec3::Y,
        Projection::Perspective {
            fov_y: crate::framing::FOV_DEGREES.to_radians(),
        },
    )
    .unwrap_or_else(|_| unreachable!("a camera along +z with y up is valid"))
}

/// The automatic camera of `graph`, framed for its picture's shape; an
/// error at `path` (the `camera` key) if nothing bounded is there to frame.
pub(super) fn framed(graph: &SceneGraph, path: &Path) -> Result<Camera> {
    let bounds = scene_bounds(graph);
    if bounds.is_empty() {
        return fail(
            path,
            "`camera: auto` frames the scene's objects of finite size, and there are none \
             (planes are left out); give the camera a `position` and `look_at`",
        );
    }
    let s = graph.settings;
    let aspect = f64::from(s.width) / f64::from(s.height);
    match crate::framing::frame(&bounds, aspect).and_then(|f| f.camera()) {
        Some(camera) => Ok(camera),
        None => fail(
            path,
            "`camera: auto` cannot frame the objects: their bounds reach beyond the range \
             of numbers; give the camera a `position` and `look_at`",
        ),
    }
}
