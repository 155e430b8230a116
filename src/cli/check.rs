//! `strahl check`: a scene validated and summarised: its image, objects,
//! meshes, pictures, frames, camera, lights, fog and bounds.

use super::{LimitArgs, compile, describe_load_error};
use crate::Scene;
use crate::format::SceneSource;
use std::path::Path;

/// What each light costs: its kind, and the shadow rays it asks for per
/// shading point where that is more than one.
fn describe_lights(scene: &Scene) -> String {
    use crate::light::LightKind;
    if scene.lights.is_empty() {
        return "none".into();
    }
    let each: Vec<String> = scene
        .lights
        .iter()
        .map(|l| {
            let kind = match &l.kind {
                LightKind::Point { .. } => "point".to_owned(),
                LightKind::Directional { .. } => "directional".to_owned(),
                LightKind::Spot(_) => "spot".to_owned(),
                LightKind::Area(a) => format!(
                    "area {}x{}{} ({} shadow rays per point)",
                    a.cells[0],
                    a.cells[1],
                    if a.jitter { " jittered" } else { "" },
                    a.cell_count()
                ),
            };
            match l.fade {
                Some(f) => format!("{kind}, fading from {}", f.distance),
                None => kind,
            }
        })
        .collect();
    let shadow: u32 = scene.lights.iter().map(|l| l.sample_count()).sum();
    // By kind first, in a fixed order, then each in the file's order.
    let mut kinds: Vec<String> = Vec::new();
    for kind in ["point", "directional", "spot", "area"] {
        let n = each.iter().filter(|e| e.starts_with(kind)).count();
        if n > 0 {
            kinds.push(format!("{n} {kind}"));
        }
    }
    format!(
        "{}, {} ({}); up to {shadow} shadow ray{} per shading point",
        scene.lights.len(),
        kinds.join(", "),
        each.join(", "),
        if shadow == 1 { "" } else { "s" }
    )
}

/// The camera: its projection, and its lens where it has one.
fn describe_camera(scene: &Scene) -> String {
    use crate::camera::Projection;
    let c = &scene.camera;
    let projection = match c.projection() {
        Projection::Perspective { fov_y } => {
            format!(
                "perspective, {:.4}° vertical field of view",
                fov_y.to_degrees()
            )
        }
        Projection::Orthographic { view_height } => {
            format!("orthographic, {view_height} high")
        }
        Projection::Fisheye { fov } => format!("fisheye, {:.4}° across", fov.to_degrees()),
        Projection::Equirectangular => "equirectangular (the whole sphere)".into(),
    };
    let s = &scene.settings;
    let samples = match &s.adaptive {
        Some(a) => format!(
            "{} to {} camera rays per pixel (adaptive, threshold {})",
            a.min, s.samples, a.threshold
        ),
        None => format!(
            "{} camera ray{} per pixel",
            s.samples,
            if s.samples == 1 { "" } else { "s" }
        ),
    };
    let lens = if c.aperture() > 0.0 {
        format!(
            "; lens {} wide, focused at {:.4}",
            c.aperture(),
            c.focal_distance()
        )
    } else {
        String::new()
    };
    format!("{projection}{lens}; {samples}")
}

/// How many model files the meshes line names before it says how many more.
const FILES_NAMED: usize = 8;

/// The mesh files with their triangles, and the scene's triangles in all;
/// `None` where the scene draws no mesh.
fn describe_meshes(source: &SceneSource, summary: &crate::scene::SceneSummary) -> Option<String> {
    let files: Vec<_> = source.mesh_files().collect();
    if files.is_empty() && summary.triangles_drawn == 0 {
        return None;
    }
    let plural = |n: u64| if n == 1 { "" } else { "s" };
    let mut named: Vec<String> = files
        .iter()
        .take(FILES_NAMED)
        .map(|f| format!("{} {} triangle{}", f.file, f.triangles, plural(f.triangles)))
        .collect();
    if files.len() > FILES_NAMED {
        named.push(format!("{} more files", files.len() - FILES_NAMED));
    }
    let (drawn, stored) = (summary.triangles_drawn, summary.triangles_stored);
    let total = if drawn == stored {
        format!("{drawn} triangle{} in all", plural(drawn))
    } else {
        format!("{drawn} triangles drawn, {stored} stored")
    };
    Some(if named.is_empty() {
        total
    } else {
        format!("{}; {total}", named.join(", "))
    })
}

/// The textures (their count, pixels and memory) and the heightfields;
/// `None` where the scene has neither.
fn describe_pictures(summary: &crate::scene::SceneSummary) -> Option<String> {
    let p = summary.pictures;
    let (fields, samples) = summary.heightfields;
    let mut parts = Vec::new();
    if p.textures > 0 {
        parts.push(format!(
            "{} texture{}, {} pixels, {:.2} MB ({} bytes) in memory",
            p.textures,
            if p.textures == 1 { "" } else { "s" },
            p.pixels,
            p.bytes as f64 / 1e6,
            p.bytes
        ));
    }
    if fields > 0 {
        parts.push(format!(
            "{fields} heightfield{}, {samples} samples",
            if fields == 1 { "" } else { "s" }
        ));
    }
    (!parts.is_empty()).then(|| parts.join("; "))
}

pub(super) fn run_check(
    scene_path: &Path,
    args: &LimitArgs,
    deny_warnings: bool,
) -> Result<(), String> {
    use std::fmt::Write as _;
    let options = args.load_options()?;
    let limits = &options.limits;
    let mut source =
        SceneSource::open(scene_path, &options).map_err(|e| describe_load_error(&e))?;
    let graph = source.at(0.0).map_err(|e| describe_load_error(&e))?;
    let notes = graph.notes.clone();
    let scene = compile(graph, scene_path, limits)?;
    // Said once the scene is known to compile: an error comes first.
    for note in &notes {
        if deny_warnings {
            return Err(format!(
                "error: {} (a warning, refused by --deny-warnings)",
                crate::text::escape(note, 2000, false)
            ));
        }
        eprintln!("warning: {}", crate::text::escape(note, 2000, false));
    }
    let summary = scene.summary();
    let s = scene.settings;
    let total: u64 = summary.shapes.values().sum();
    let kinds: Vec<String> = summary
        .shapes
        .iter()
        .map(|(k, n)| format!("{n} {k}"))
        .collect();
    let mut out = String::new();
    let _ = writeln!(out, "{}: ok", scene_path.display());
    let _ = writeln!(
        out,
        "  image:   {}x{}, {} sample{} per pixel, max depth {}",
        s.width,
        s.height,
        s.samples,
        if s.samples == 1 { "" } else { "s" },
        s.max_depth
    );
    let _ = writeln!(
        out,
        "  objects: {total} shapes ({}), {} stored, {} instances",
        if kinds.is_empty() {
            "none".into()
        } else {
            kinds.join(", ")
        },
        summary.stored_shapes,
        summary.instances
    );
    if let Some(meshes) = describe_meshes(&source, summary) {
        let _ = writeln!(out, "  meshes:  {meshes}");
    }
    if let Some(pictures) = describe_pictures(summary) {
        let _ = writeln!(out, "  images:  {pictures}");
    }
    if let Some(clock) = source.clock() {
        let _ = writeln!(
            out,
            "  frames:  {} at {} fps ({:.4} s){}",
            clock.frames,
            clock.fps,
            f64::from(clock.frames) / clock.fps,
            if source.changes_over_time() {
                ""
            } else {
                "; nothing in the scene moves"
            }
        );
    }
    let _ = writeln!(out, "  camera:  {}", describe_camera(&scene));
    let _ = writeln!(out, "  lights:  {}", describe_lights(&scene));
    if let Some(fog) = &scene.fog {
        let _ = writeln!(
            out,
            "  fog:     [{}, {}, {}], 1/e at {}",
            fog.color.x, fog.color.y, fog.color.z, fog.distance
        );
    }
    let unbounded = if summary.unbounded > 0 {
        format!(" and {} unbounded", summary.unbounded)
    } else {
        String::new()
    };
    let _ = match summary.bounds {
        Some(b) => writeln!(
            out,
            "  bounds:  [{:.4}, {:.4}, {:.4}] to [{:.4}, {:.4}, {:.4}]{unbounded}",
            b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z
        ),
        None if summary.unbounded > 0 => writeln!(
            out,
            "  bounds:  unbounded only ({} planes)",
            summary.unbounded
        ),
        None => writeln!(out, "  bounds:  empty scene"),
    };
    // A reader that stops early (`strahl check x | head -1`) is not an error.
    let _ = std::io::Write::write_all(&mut std::io::stdout(), out.as_bytes());
    Ok(())
}
