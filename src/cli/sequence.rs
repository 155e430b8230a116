//! The pictures of one `strahl render`, made one after another: each
//! frame's scene built (or its view put into the still scene), checked,
//! rendered, fingerprinted and written, with the closing lines.

use super::{
    Failure, Interrupt, ProgressArg, RenderArgs, Role, channels, check_paths, compile_sharing,
    describe_load_error,
};
use crate::checkpoint::{Checkpoint, Fingerprint};
use crate::format::SceneSource;
use crate::image::{self, AovSet, OutputFormat, Window};
use crate::render::{CheckpointOptions, Progress, RenderOptions, RenderStats, render};
use crate::sampling::Adaptive;
use crate::{Limits, Scene};
use std::path::{Path, PathBuf};

/// The pictures of one `strahl render`, made one after another.
pub(super) struct Sequence<'a> {
    args: &'a RenderArgs,
    limits: Limits,
    interrupt: Interrupt,
    /// Whether the scene has an `animation` (so that its pictures are frames).
    animated: bool,
    /// The warnings said so far, each said once for the whole sequence.
    said: std::collections::HashSet<String>,
    /// The compiled scene and the files it was made from, kept for the next
    /// frame when its shapes and materials do not move (the camera, lights,
    /// fog and background of each frame are put in).
    still: Option<(Scene, Vec<PathBuf>)>,
    /// The objects that do not move, compiled by the first frame.
    still_shapes: crate::scene::StillShapes,
    /// The fingerprint of the scene file and the files it reads, and the
    /// files it covers.
    files_print: Option<(Vec<PathBuf>, Fingerprint)>,
}

impl<'a> Sequence<'a> {
    /// A sequence of `strahl render ARGS`, within `limits`, stopped by
    /// `interrupt`; `animated` where the scene has an `animation`.
    pub(super) fn new(
        args: &'a RenderArgs,
        limits: Limits,
        interrupt: Interrupt,
        animated: bool,
    ) -> Self {
        Sequence {
            args,
            limits,
            interrupt,
            animated,
            said: std::collections::HashSet::new(),
            still: None,
            still_shapes: crate::scene::StillShapes::default(),
            files_print: None,
        }
    }

    /// Renders the scene at `time` (frame `frame` of the clock) into `output`.
    pub(super) fn picture(
        &mut self,
        source: &mut SceneSource,
        frame: Option<u32>,
        time: f64,
        output: &Path,
        label: &str,
    ) -> Result<(), Failure> {
        let args = self.args;
        let limits = self.limits;
        let aovs = args.aov.unwrap_or_default();
        // The time from here to the render's start: reading, building and
        // compiling the scene (for a still frame of a sequence, its view).
        let loading = std::time::Instant::now();
        let (scene, sources) = match self.still.take() {
            Some((mut scene, sources)) => {
                if source.changes_over_time() {
                    // Only what sees and lights the shapes moves.
                    let view = source.view_at(time).map_err(|e| describe_load_error(&e))?;
                    self.warn(&view.notes)?;
                    scene.camera = view.camera;
                    scene.lights = view.lights;
                    scene.fog = view.fog;
                    scene.background = view.background;
                    scene.ambient = view.ambient;
                }
                self.check_roles(output, &sources)?;
                (scene, sources)
            }
            None => {
                let mut graph = source.at(time).map_err(|e| describe_load_error(&e))?;
                // Said once the scene is known to compile: an error comes first.
                let notes = std::mem::take(&mut graph.notes);
                apply_overrides(&mut graph.settings, args, &limits);
                let s = graph.settings;
                limits
                    .check_image(s.width, s.height, s.samples)
                    .map_err(|e| format!("error: {e}"))?;
                let window = window(args, s.width, s.height)?;
                limits
                    .check_frame_memory(window.width(), window.height(), channels(aovs))
                    .map_err(|e| format!("error: {e}"))?;
                let sources = std::mem::take(&mut graph.sources);
                self.check_roles(output, &sources)?;
                let scene = compile_sharing(graph, &args.scene, &limits, &mut self.still_shapes)?;
                self.warn(&notes)?;
                (scene, sources)
            }
        };
        let settings = scene.settings;
        let window = window(args, settings.width, settings.height)?;
        let exr = OutputFormat::from_path(output).ok() == Some(OutputFormat::Exr);

        // A checkpoint belongs to the exact bytes of the scene file and of the
        // model files it names, and to everything else that changes the picture.
        let checkpoint_path = args.checkpoint.clone().or_else(|| args.resume.clone());
        // So does an EXR picture, so that `strahl merge` can tell whether
        // parts belong together.
        let print = if checkpoint_path.is_some() || exr {
            self.fingerprint(&sources, settings, aovs, time)?
        } else {
            0
        };
        let resume = match &args.resume {
            Some(path) => Some(Checkpoint::load(path).map_err(|e| format!("error: {e}"))?),
            None => None,
        };
        let options = RenderOptions {
            threads: args.threads.map(|n| n as usize),
            progress: match args.progress {
                ProgressArg::Json => Progress::Json {
                    frame: u64::from(frame.unwrap_or(0)),
                },
                ProgressArg::Bar if args.quiet => Progress::Hidden,
                ProgressArg::Bar => Progress::Bar,
            },
            window: (!window.is_full(settings.width, settings.height)).then_some(window),
            aovs,
            cancel: Some(self.interrupt.cancel.clone()),
            hurry: Some(self.interrupt.hurry.clone()),
            checkpoint: checkpoint_path.as_ref().map(|path| CheckpointOptions {
                path: path.clone(),
                interval: args.checkpoint_interval,
                fingerprint: print,
                settings: named_settings(settings, aovs, time),
            }),
            resume,
        };
        let load_time = loading.elapsed();
        let (mut frame_image, stats) =
            render(&scene, &options).map_err(|e| format!("error: {e}"))?;
        if exr {
            frame_image.fingerprint = Some(print);
        }
        if !source.shapes_change_over_time() {
            self.still = Some((scene, sources));
        }
        if stats.rays.over_budget > 0 && !args.quiet {
            eprintln!(
                "warning: {label}{} camera samples reached the limit of {} reflected and \
                 refracted rays; their deeper bounces were left out (raise it with \
                 --max-rays-per-sample, or lower max_depth)",
                stats.rays.over_budget, settings.max_rays_per_sample
            );
        }
        if stats.interrupted {
            let mut message = format!(
                "interrupted {}after {} of {} rows",
                frame
                    .filter(|_| self.animated)
                    .map_or_else(String::new, |f| format!("in frame {f} ")),
                stats.rows_done,
                stats.rows_total
            );
            if let Some(path) = &checkpoint_path {
                message.push_str(&format!("; continue with --resume {}", path.display()));
            }
            if args.partial {
                save(&frame_image, output)?;
                message.push_str(&format!(
                    "; the rows rendered so far are in {}",
                    output.display()
                ));
            } else {
                message.push_str("; nothing written (--partial writes the rows rendered so far)");
            }
            if frame.is_some() && !label.is_empty() {
                message.push_str(
                    "; the frames finished before it are written, and --skip-existing \
                     renders the rest",
                );
            }
            return Err(Failure::Interrupted(message));
        }
        save(&frame_image, output)?;
        if let Some(path) = &checkpoint_path {
            // The render is complete: its checkpoint has served.
            let _ = std::fs::remove_file(path);
        }
        if !args.quiet {
            let resumed = if stats.rows_resumed > 0 {
                format!(", {} rows resumed", stats.rows_resumed)
            } else {
                String::new()
            };
            let part = if window.is_full(settings.width, settings.height) {
                String::new()
            } else {
                format!(" (part {window})")
            };
            let peak = super::memory::peak_resident_bytes().map_or_else(String::new, |b| {
                format!(", peak memory {:.1} MB", b as f64 / 1e6)
            });
            eprintln!(
                "{label}rendered {}x{}{part} ({}) in {:.2} s (loaded in {:.2} s{peak}): {} rays ({:.2} M rays/s) on {} threads{resumed} -> {}",
                settings.width,
                settings.height,
                samples_taken(&settings, &stats, window.width()),
                stats.elapsed.as_secs_f64(),
                load_time.as_secs_f64(),
                stats.rays.total(),
                stats.rays_per_second() / 1e6,
                stats.threads,
                output.display()
            );
            eprintln!("  rays: {}", rays_by_kind(&stats));
        }
        Ok(())
    }

    /// Says each warning once for the whole sequence, unless quiet.
    /// With `--deny-warnings` the first is an error instead.
    fn warn(&mut self, notes: &[String]) -> Result<(), Failure> {
        if let (true, Some(note)) = (self.args.deny_warnings, notes.first()) {
            return Err(Failure::Error(format!(
                "error: {} (a warning, refused by --deny-warnings)",
                crate::text::escape(note, 2000, false)
            )));
        }
        if self.args.quiet {
            return Ok(());
        }
        for note in notes {
            if self.said.insert(note.clone()) {
                eprintln!("warning: {}", crate::text::escape(note, 2000, false));
            }
        }
        Ok(())
    }

    /// Nothing the render writes or removes may be one of its inputs, or
    /// another of its outputs.
    fn check_roles(&self, output: &Path, sources: &[PathBuf]) -> Result<(), Failure> {
        let args = self.args;
        let mut roles = vec![
            Role {
                path: output,
                what: "the output",
                written: true,
            },
            Role {
                path: &args.scene,
                what: "the scene",
                written: false,
            },
        ];
        if let Some(path) = &args.checkpoint {
            roles.push(Role {
                path,
                what: "--checkpoint",
                written: true,
            });
        }
        if let Some(path) = &args.resume {
            roles.push(Role {
                path,
                what: "--resume",
                // Saved to again unless --checkpoint names another file.
                written: args.checkpoint.is_none(),
            });
        }
        roles.extend(sources.iter().map(|path| Role {
            path,
            what: "the model file",
            written: false,
        }));
        check_paths(&roles).map_err(Failure::Usage)
    }

    /// The fingerprint of the picture at `time`: the bytes of the scene file
    /// and of the files it reads (hashed once for the sequence while they
    /// stay the same), and the settings that change the picture.
    fn fingerprint(
        &mut self,
        sources: &[PathBuf],
        settings: crate::scene::RenderSettings,
        aovs: AovSet,
        time: f64,
    ) -> Result<u64, String> {
        let files = match &self.files_print {
            Some((covered, print)) if covered.as_slice() == sources => *print,
            _ => {
                let print =
                    files_fingerprint(&self.args.scene, sources, self.limits.max_scene_bytes)?;
                self.files_print = Some((sources.to_vec(), print));
                print
            }
        };
        Ok(settings_fingerprint(files, settings, aovs, time))
    }
}

/// The part of the picture `--tile` or `--crop` asks for, or the whole.
fn window(args: &RenderArgs, width: u32, height: u32) -> Result<Window, Failure> {
    let window = match (args.tile, args.crop) {
        (Some((index, count)), _) => Window::tile(index, count, width, height),
        (None, Some([x0, y0, x1, y1])) => Window::crop(x0, y0, x1, y1, width, height),
        (None, None) => Window::full(width, height),
    };
    window.map_err(|m| Failure::Usage(format!("error: {m}")))
}

/// Writes a picture, its failure the output's (exit status 3).
pub(super) fn save(frame: &image::Frame, output: &Path) -> Result<(), Failure> {
    image::save(frame, output).map_err(|e| Failure::Output(format!("error: {e}")))
}

/// The command line's replacements for the scene's image settings.
fn apply_overrides(s: &mut crate::scene::RenderSettings, args: &RenderArgs, limits: &Limits) {
    s.width = args.width.unwrap_or(s.width);
    s.height = args.height.unwrap_or(s.height);
    s.samples = args.samples.unwrap_or(s.samples);
    if let Some(threshold) = args.adaptive {
        let min = args
            .adaptive_min
            .or(s.adaptive.map(|a| a.min))
            .unwrap_or(Adaptive::DEFAULT_MIN);
        s.adaptive = Some(Adaptive { threshold, min });
    }
    // A pixel never takes more than its samples, whatever asked for them.
    if let Some(a) = &mut s.adaptive {
        a.min = a.min.min(s.samples);
    }
    s.max_depth = args.max_depth.unwrap_or(s.max_depth);
    s.max_rays_per_sample = limits.max_rays_per_sample;
}

/// The samples per pixel of the closing line: the fixed count, or the mean
/// an adaptive render took.
fn samples_taken(
    settings: &crate::scene::RenderSettings,
    stats: &RenderStats,
    width: u32,
) -> String {
    let Some(adaptive) = &settings.adaptive else {
        return format!("{} spp", settings.samples);
    };
    let pixels = u64::from(width) * u64::from(stats.rows_done - stats.rows_resumed);
    let mean = stats.rays.samples as f64 / pixels.max(1) as f64;
    format!(
        "adaptive: {mean:.2} of {} spp on average, at least {}, threshold {}",
        settings.samples, adaptive.min, adaptive.threshold
    )
}

/// The rays of a render by kind, with their shares.
fn rays_by_kind(stats: &RenderStats) -> String {
    let r = &stats.rays;
    let total = r.total().max(1) as f64;
    [
        ("camera", r.primary),
        ("shadow", r.shadow),
        ("reflected", r.reflected),
        ("refracted", r.refracted),
    ]
    .iter()
    .map(|(kind, n)| format!("{n} {kind} ({:.0}%)", 100.0 * *n as f64 / total))
    .collect::<Vec<_>>()
    .join(", ")
}

/// The hash of the scene file and the model files it reads, one file in
/// memory at a time (model files can be large).
fn files_fingerprint(
    scene: &Path,
    sources: &[PathBuf],
    max_bytes: u64,
) -> Result<Fingerprint, String> {
    let mut print = Fingerprint::new();
    for file in std::iter::once(scene).chain(sources.iter().map(PathBuf::as_path)) {
        let bytes = crate::input::read_bounded(file, max_bytes, "--max-scene-size")
            .map_err(|e| format!("error: {}: {e}", file.display()))?;
        print.add(&bytes);
    }
    Ok(print)
}

/// The settings [`settings_fingerprint`] covers, by the option (or scene
/// key) that sets each, for a checkpoint to name the one a resume changes.
fn named_settings(
    settings: crate::scene::RenderSettings,
    aovs: AovSet,
    time: f64,
) -> Vec<(String, String)> {
    let adaptive = settings.adaptive.map_or_else(
        || "none".to_owned(),
        |a| format!("{} (at least {} samples)", a.threshold, a.min),
    );
    let aovs = [
        ("normal", aovs.normal),
        ("depth", aovs.depth),
        ("albedo", aovs.albedo),
    ]
    .iter()
    .filter(|(_, on)| *on)
    .map(|(name, _)| *name)
    .collect::<Vec<_>>()
    .join(",");
    [
        ("strahl's version", env!("CARGO_PKG_VERSION").to_owned()),
        ("--width", settings.width.to_string()),
        ("--height", settings.height.to_string()),
        ("--samples", settings.samples.to_string()),
        ("--max-depth", settings.max_depth.to_string()),
        ("--adaptive", adaptive),
        ("--aov", if aovs.is_empty() { "none".into() } else { aovs }),
        ("image.adc_bailout", format!("{:e}", settings.adc_bailout)),
        (
            "--max-rays-per-sample",
            settings.max_rays_per_sample.to_string(),
        ),
        ("--time", format!("{time} s")),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_owned(), v))
    .collect()
}

/// The fingerprint that ties a checkpoint (or a part of a picture) to the
/// files its picture is made from, the time it shows and the settings that
/// change it.
fn settings_fingerprint(
    files: Fingerprint,
    settings: crate::scene::RenderSettings,
    aovs: AovSet,
    time: f64,
) -> u64 {
    let mut print = files;
    let settings = format!(
        "{} {}x{} {} {} {aovs:?} {:e} {} {:?} t={:e}",
        env!("CARGO_PKG_VERSION"),
        settings.width,
        settings.height,
        settings.samples,
        settings.max_depth,
        settings.adc_bailout,
        settings.max_rays_per_sample,
        settings.adaptive,
        time
    );
    print.add(settings.as_bytes());
    print.finish()
}
