//! `strahl render MODEL`: a model file given as the scene is shown in a
//! scene made for it (see `format::model_scene`), which `--save-scene`
//! writes out; `--turn`, `--up` and `--save-scene` say how.

use super::{Failure, RenderArgs, Role, UpArg, check_paths, describe_load_error};
use crate::format::{LoadOptions, ModelUp, ModelView, SceneSource, is_model_file, model_scene};
use crate::scene::RenderSettings;
use std::io::Write as _;
use std::path::Path;

/// The scene to render: the file itself, or the scene made for a model file.
pub(super) fn open(args: &RenderArgs, options: &LoadOptions) -> Result<SceneSource, Failure> {
    let model = &args.model;
    if !is_model_file(&args.scene) {
        let given = [
            ("--turn", model.turn.is_some()),
            ("--up", model.up.is_some()),
            ("--save-scene", model.save_scene.is_some()),
        ];
        if let Some((flag, _)) = given.iter().find(|(_, g)| *g) {
            return Err(Failure::Usage(format!(
                "error: {flag} is for model files (.obj, .ply, .stl, .gltf, .glb), which get a \
                 scene made for them; {} is a scene already",
                args.scene.display()
            )));
        }
        return SceneSource::open(&args.scene, options)
            .map_err(|e| Failure::Error(describe_load_error(&e)));
    }
    if let Some(save) = &model.save_scene {
        check_save_path(save, args)?;
    }
    let defaults = RenderSettings::default();
    let view = ModelView {
        up: model.up.map(|u| match u {
            UpArg::Y => ModelUp::Y,
            UpArg::Z => ModelUp::Z,
        }),
        turn: model.turn.unwrap_or(0.0),
        width: args.width.unwrap_or(defaults.width),
        height: args.height.unwrap_or(defaults.height),
        scene_folder: model.save_scene.as_deref().map(|save| match save.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => Path::new(".").to_path_buf(),
        }),
    };
    let (text, source) = model_scene(&args.scene, &view, options)
        .map_err(|e| Failure::Error(describe_load_error(&e)))?;
    if let Some(save) = &model.save_scene {
        crate::atomic::write_atomically(save, |out| out.write_all(text.as_bytes())).map_err(
            |e| {
                Failure::Output(format!(
                    "error: {}: the scene could not be written: {}",
                    save.display(),
                    crate::input::io_message(&e)
                ))
            },
        )?;
        if !args.quiet {
            eprintln!("saved the scene made for the model to {}", save.display());
        }
    }
    Ok(source)
}

/// Refuses a `--save-scene` path that is no YAML file, that names the model
/// or the output, or that cannot be written, before the model is read.
fn check_save_path(save: &Path, args: &RenderArgs) -> Result<(), Failure> {
    let ext = save
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if !matches!(ext.as_deref(), Some("yaml" | "yml")) {
        return Err(Failure::Usage(format!(
            "error: {}: --save-scene writes YAML: name a .yaml or .yml file",
            save.display()
        )));
    }
    let mut roles = vec![
        Role {
            path: &args.scene,
            what: "the model",
            written: false,
        },
        Role {
            path: save,
            what: "--save-scene",
            written: true,
        },
    ];
    if let Some(output) = &args.output {
        roles.push(Role {
            path: output,
            what: "--output",
            written: true,
        });
    }
    check_paths(&roles).map_err(Failure::Usage)?;
    crate::atomic::check_writable(save).map_err(|e| {
        Failure::Output(format!(
            "error: {}: the scene cannot be written there: {}",
            save.display(),
            crate::input::io_message(&e)
        ))
    })
}
