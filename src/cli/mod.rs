//! The `strahl` command: thin glue from arguments to `format::load`, `render`
//! and `image::save`, and the checks on the command line itself (option
//! ranges, and paths that would overwrite an input or each other). It lives
//! in the library so that tests and the command-line fuzz target run it
//! exactly as the binary does.

use crate::checkpoint::{Checkpoint, Fingerprint};
use crate::format::{LoadError, LoadOptions, SceneSource};
use crate::image::{self, AovSet, OutputFormat, Window};
use crate::input::{AllowedPaths, FileId};
use crate::limits::MAX_CHECKPOINT_INTERVAL_SECONDS;
use crate::limits::{MAX_DEPTH, MAX_IMAGE_SIDE};
use crate::render::{CheckpointOptions, Progress, RenderOptions, RenderStats, render};
use crate::sampling::Adaptive;
use crate::{Limits, Scene, SceneGraph};
use clap::{Args, Parser, Subcommand};

mod frames;
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

/// strahl: a classic ray tracer. Renders YAML scenes with Phong shading,
/// shadows, reflection and refraction.
#[derive(Parser)]
#[command(name = "strahl", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene to an image (.png, .exr or .ppm).
    Render(Box<RenderArgs>),
    /// Join the .exr parts of a picture (from --tile or --crop) into the
    /// whole, exactly as one render would have made it.
    Merge {
        /// The picture to write (.png, .exr or .ppm).
        output: PathBuf,
        /// The parts, in any order.
        #[arg(required = true, value_name = "PARTS")]
        parts: Vec<PathBuf>,
        #[command(flatten)]
        limits: LimitArgs,
        /// Print nothing but errors.
        #[arg(short, long)]
        quiet: bool,
    },
    /// Validate a scene and print a summary, without rendering.
    Check {
        /// The scene file (.yaml, .yml or .json).
        scene: PathBuf,
        #[command(flatten)]
        limits: LimitArgs,
    },
}

/// Limits that protect against hostile or mistaken input; raise them when you
/// mean it.
#[derive(Args, Clone)]
struct LimitArgs {
    /// The most pixels a picture may have.
    #[arg(long, value_name = "N", default_value_t = Limits::default().max_pixels)]
    max_pixels: u64,
    /// The most samples per pixel.
    #[arg(long, value_name = "N", default_value_t = Limits::default().max_samples)]
    max_samples: u32,
    /// The largest scene file to read, in bytes.
    #[arg(long, value_name = "BYTES", default_value_t = Limits::default().max_scene_bytes)]
    max_scene_size: u64,
    /// How many times more values a file may stand for, once its YAML aliases
    /// are expanded, than it holds.
    #[arg(long, value_name = "FACTOR", default_value_t = Limits::default().max_alias_expansion)]
    max_alias_expansion: u64,
    /// The most shapes a scene may draw, counting every copy that instancing makes.
    #[arg(long, value_name = "N", default_value_t = Limits::default().max_shapes)]
    max_shapes: u64,
    /// The most shapes that may overlap in one place, every instanced copy
    /// counted (each ray there meets them all).
    #[arg(long, value_name = "N", default_value_t = Limits::default().max_overlap)]
    max_overlap: u64,
    /// The most memory a picture may need while it is rendered and written,
    /// in bytes.
    #[arg(long, value_name = "BYTES", default_value_t = Limits::default().max_frame_bytes)]
    max_memory: u64,
    /// The most reflected and refracted rays one camera sample may spawn; a
    /// sample that reaches it traces no more, and a warning says how many did.
    #[arg(long, value_name = "N", default_value_t = Limits::default().max_rays_per_sample,
          value_parser = clap::value_parser!(u32).range(1..))]
    max_rays_per_sample: u32,
    /// The most pixels a texture picture (a scene's or a model's) may have.
    #[arg(long, value_name = "N", default_value_t = Limits::default().max_texture_pixels)]
    max_texture_pixels: u64,
    /// A folder whose files model files (glTF, OBJ) may read besides those in
    /// their own folder tree; may be given several times.
    #[arg(long = "allow-path", value_name = "DIR")]
    allow_path: Vec<PathBuf>,
}

impl LimitArgs {
    fn limits(&self) -> Limits {
        Limits {
            max_pixels: self.max_pixels,
            max_samples: self.max_samples,
            max_scene_bytes: self.max_scene_size,
            max_alias_expansion: self.max_alias_expansion,
            max_shapes: self.max_shapes,
            max_overlap: self.max_overlap,
            max_frame_bytes: self.max_memory,
            max_rays_per_sample: self.max_rays_per_sample,
            max_texture_pixels: self.max_texture_pixels,
        }
    }

    fn load_options(&self) -> Result<LoadOptions, String> {
        Ok(LoadOptions {
            limits: self.limits(),
            allowed: AllowedPaths::new(&self.allow_path).map_err(|e| format!("error: {e}"))?,
        })
    }
}

#[derive(Args)]
struct RenderArgs {
    /// The scene file (.yaml, .yml or .json).
    scene: PathBuf,
    /// The image to write; the extension picks the format (.png, .exr, .ppm).
    /// Default: the scene's name with .png, in the current directory.
    #[arg(short, long, value_name = "OUT")]
    output: Option<PathBuf>,
    /// Image width in pixels (overrides the scene's image.width).
    #[arg(long, value_name = "W", value_parser = clap::value_parser!(u32).range(1..=i64::from(MAX_IMAGE_SIDE)))]
    width: Option<u32>,
    /// Image height in pixels (overrides the scene's image.height).
    #[arg(long, value_name = "H", value_parser = clap::value_parser!(u32).range(1..=i64::from(MAX_IMAGE_SIDE)))]
    height: Option<u32>,
    /// Samples per pixel (overrides image.samples); 1 traces the pixel centre.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    samples: Option<u32>,
    /// Adaptive sampling (overrides image.adaptive.threshold): each pixel takes
    /// more samples, up to --samples, while the error of its mean could
    /// exceed this (0..1 of full scale).
    #[arg(long, value_name = "T", value_parser = parse_threshold)]
    adaptive: Option<f64>,
    /// The samples every pixel takes under adaptive sampling (overrides
    /// image.adaptive.min; default 4).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..), requires = "adaptive")]
    adaptive_min: Option<u32>,
    /// The frames to render, both included (`0..47`), of the scene's
    /// `animation`; the output name needs a `#` run for the frame number
    /// (`out.####.png`). Default: every frame when the output has a `#`,
    /// else frame 0.
    #[arg(long, value_name = "A..B", value_parser = frames::parse_frames, conflicts_with_all = ["frame", "time"])]
    frames: Option<(u32, u32)>,
    /// The one frame to render (`--frame $SLURM_ARRAY_TASK_ID`).
    #[arg(long, value_name = "F", conflicts_with = "time")]
    frame: Option<u32>,
    /// Render the scene at this time, in seconds, whatever its frames.
    #[arg(long, value_name = "SECONDS", value_parser = frames::parse_time, allow_negative_numbers = true)]
    time: Option<f64>,
    /// Leave the frames whose output exists alone (to continue a sequence).
    #[arg(long)]
    skip_existing: bool,
    /// Render the I-th (from 0) of N equal bands of rows (`--tile
    /// $SLURM_ARRAY_TASK_ID/16`); write parts to .exr and join them with
    /// `strahl merge`.
    #[arg(long, value_name = "I/N", value_parser = Window::parse_tile, conflicts_with = "crop")]
    tile: Option<(u32, u32)>,
    /// Render only columns X0..X1 and rows Y0..Y1 (pixels of the full
    /// image, the right and bottom edges excluded).
    #[arg(long, value_name = "X0,Y0,X1,Y1", value_parser = Window::parse_crop)]
    crop: Option<[u32; 4]>,
    /// How progress is shown on stderr: a bar, or for farm managers one
    /// line of JSON per update, `{"frame":F,"done":D,"total":T}` (rows),
    /// which --quiet does not silence.
    #[arg(long, value_name = "KIND", value_enum, default_value_t = ProgressArg::Bar)]
    progress: ProgressArg,
    /// Reflection/refraction bounces (overrides image.max_depth).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(0..=i64::from(MAX_DEPTH)))]
    max_depth: Option<u32>,
    /// Worker threads (default: all cores). The picture is the same for any count.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1024))]
    threads: Option<u32>,
    /// Extra EXR channels, comma-separated: normal, depth, albedo.
    #[arg(long, value_name = "LIST", value_parser = parse_aovs)]
    aov: Option<AovSet>,
    /// Print nothing but errors: no warnings, no progress bar, no closing line.
    #[arg(short, long)]
    quiet: bool,
    /// When stopped with Ctrl-C, write the rows rendered so far (the rest black).
    #[arg(long)]
    partial: bool,
    /// Save the finished rows to FILE periodically, so that an interrupted
    /// render can be continued with --resume.
    #[arg(long, value_name = "FILE")]
    checkpoint: Option<PathBuf>,
    /// Seconds between checkpoints (0 to a year); saves are also spaced so
    /// that they take at most a tenth of the render's time.
    #[arg(long, value_name = "SECONDS", default_value = "30", value_parser = parse_interval)]
    checkpoint_interval: Duration,
    /// Continue the render saved in FILE (made by --checkpoint with the same
    /// scene and options); it goes on being updated unless --checkpoint names
    /// another file.
    #[arg(long, value_name = "FILE")]
    resume: Option<PathBuf>,
    #[command(flatten)]
    limits: LimitArgs,
}

/// The kinds of `--progress`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum ProgressArg {
    /// A progress bar, shown once a render takes a moment.
    Bar,
    /// One line of JSON per update.
    Json,
}

fn parse_threshold(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(t) if (0.0..=1.0).contains(&t) => Ok(t),
        _ => Err(format!(
            "`{}` is no threshold: expected a number from 0 to 1",
            crate::text::for_terminal(text, 40)
        )),
    }
}

fn parse_aovs(list: &str) -> Result<AovSet, String> {
    AovSet::parse(list)
}

fn parse_interval(text: &str) -> Result<Duration, String> {
    let seconds: f64 = text.trim().parse().map_err(|_| {
        format!(
            "`{}` is not a number of seconds",
            crate::text::for_terminal(text, 40)
        )
    })?;
    if !(0.0..=MAX_CHECKPOINT_INTERVAL_SECONDS).contains(&seconds) {
        return Err(format!(
            "must be a number of seconds from 0 to {MAX_CHECKPOINT_INTERVAL_SECONDS} (a year)"
        ));
    }
    Duration::try_from_secs_f64(seconds).map_err(|e| e.to_string())
}

/// The exit status of a render stopped by Ctrl-C (128 + SIGINT, as shells do).
const INTERRUPTED: u8 = 130;

/// How a command ended, when not in success.
enum Failure {
    /// An error in the scene or another input: the message is printed, the
    /// status is 1.
    Error(String),
    /// Options that do not go together: the message is printed, the status
    /// is 2, as for options clap refuses.
    Usage(String),
    /// The picture could not be written: the message is printed, the status
    /// is 3 (a retry may succeed where an input error would not).
    Output(String),
    /// Stopped by the user: the message is printed, the status is 130.
    Interrupted(String),
}

/// The exit status of options that do not go together.
const USAGE: u8 = 2;
/// The exit status of a picture that could not be written.
const OUTPUT_FAILED: u8 = 3;

impl From<String> for Failure {
    fn from(message: String) -> Self {
        Failure::Error(message)
    }
}

/// Runs the command line `args` (the program's name first) as the `strahl`
/// binary does, printing to stdout and stderr, and returns the exit status.
pub fn main(args: impl IntoIterator<Item = impl Into<OsString> + Clone>) -> ExitCode {
    match Cli::try_parse_from(args) {
        Ok(cli) => run(&cli),
        Err(e) => {
            // Help and version go to stdout with success, errors to stderr.
            let _ = e.print();
            if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            }
        }
    }
}

impl Cli {
    /// Parses a command line (the program's name first), as the binary does.
    pub fn parse_from_args(
        args: impl IntoIterator<Item = impl Into<OsString> + Clone>,
    ) -> Result<Cli, clap::Error> {
        Cli::try_parse_from(args)
    }

    /// Caps the work a render may ask for (size, samples, depth, threads),
    /// for harnesses that run many command lines: the command-line fuzz target.
    pub fn cap_work(&mut self, max_side: u32, max_samples: u32, max_depth: u32) {
        if let Command::Render(args) = &mut self.command {
            args.width = Some(args.width.unwrap_or(max_side).min(max_side));
            args.height = Some(args.height.unwrap_or(max_side).min(max_side));
            args.samples = Some(args.samples.unwrap_or(1).min(max_samples));
            args.max_depth = Some(args.max_depth.unwrap_or(max_depth).min(max_depth));
            args.threads = Some(1);
            args.quiet = true;
            // Two frames at most: a sequence is its frames one after another.
            if let Some((first, last)) = &mut args.frames {
                *last = (*last).min(first.saturating_add(1));
            }
        }
    }
}

/// Runs a parsed command line and returns the exit status.
pub fn run(cli: &Cli) -> ExitCode {
    let result = match &cli.command {
        Command::Render(args) => run_render(args),
        Command::Check { scene, limits } => run_check(scene, limits).map_err(Failure::Error),
        Command::Merge {
            output,
            parts,
            limits,
            quiet,
        } => run_merge(output, parts, &limits.limits(), *quiet),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Error(message)) => {
            eprintln!("{message}");
            ExitCode::FAILURE
        }
        Err(Failure::Usage(message)) => {
            eprintln!("{message}");
            ExitCode::from(USAGE)
        }
        Err(Failure::Output(message)) => {
            eprintln!("{message}");
            ExitCode::from(OUTPUT_FAILED)
        }
        Err(Failure::Interrupted(message)) => {
            eprintln!("{message}");
            ExitCode::from(INTERRUPTED)
        }
    }
}

/// A flag set by the first Ctrl-C (or SIGTERM, or SIGHUP), which lets the
/// render stop after the rows in progress; a second one ends the program at
/// once, leaving no temporary file.
fn install_interrupt_handler() -> Arc<AtomicBool> {
    let cancel = Arc::new(AtomicBool::new(false));
    let flag = cancel.clone();
    let presses = AtomicUsize::new(0);
    // Without a handler (an unusual platform), Ctrl-C simply ends the program,
    // which leaves no partial file behind either.
    let _ = ctrlc::set_handler(move || {
        if presses.fetch_add(1, Ordering::SeqCst) == 0 {
            flag.store(true, Ordering::SeqCst);
            eprintln!("\nstopping after the rows in progress (Ctrl-C again to quit now)");
        } else {
            // Exiting skips every destructor: take away the temporary file
            // of a picture or checkpoint being written first.
            crate::atomic::remove_pending();
            std::process::exit(i32::from(INTERRUPTED));
        }
    });
    cancel
}

/// An error for the terminal: the one-line message and, for a scene error,
/// the offending line with a caret.
fn describe_load_error(e: &LoadError) -> String {
    let mut out = format!("error: {e}");
    if let Some(snippet) = e.snippet() {
        out.push('\n');
        out.push_str(&snippet);
    }
    out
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

fn compile(graph: SceneGraph, scene: &Path, limits: &Limits) -> Result<Scene, String> {
    compile_sharing(
        graph,
        scene,
        limits,
        &mut crate::scene::StillShapes::default(),
    )
}

/// [`compile`] for a frame of a sequence, its still objects kept in `still`.
fn compile_sharing(
    graph: SceneGraph,
    scene: &Path,
    limits: &Limits,
    still: &mut crate::scene::StillShapes,
) -> Result<Scene, String> {
    let compiled =
        Scene::new_sharing(graph, still).map_err(|e| format!("error: {}: {e}", scene.display()))?;
    limits
        .check_scene(compiled.summary().drawn(), compiled.summary().overlap)
        .map_err(|e| format!("error: {}: {e}", scene.display()))?;
    Ok(compiled)
}

/// The scene's name with `.png` in the current directory, with `.####`
/// before it for several frames.
fn default_output(scene: &Path, numbered: bool) -> PathBuf {
    let mut stem = scene
        .file_stem()
        .map_or_else(|| "render".into(), |s| s.to_os_string());
    if numbered {
        stem.push(".####");
    }
    let mut name = PathBuf::from(stem);
    name.as_mut_os_string().push(".png");
    name
}

/// A file the render reads or writes, with the option that names it.
struct Role<'p> {
    path: &'p Path,
    what: &'static str,
    /// Whether the render writes (or removes) it.
    written: bool,
}

/// Refuses paths that name one file twice where that would destroy it: an
/// output that is an input, or two outputs that are one file, by the files'
/// identities (so a symlink or a `..` spelling is seen through). The one
/// pairing allowed is `--resume F` going on saving to F.
fn check_paths(roles: &[Role]) -> Result<(), String> {
    let ids: Vec<Option<FileId>> = roles
        .iter()
        .map(|r| {
            if r.written {
                FileId::of_target(r.path)
            } else {
                FileId::of(r.path).ok()
            }
        })
        .collect();
    for (i, a) in roles.iter().enumerate() {
        for (j, b) in roles.iter().enumerate().skip(i + 1) {
            let same = match (&ids[i], &ids[j]) {
                (Some(x), Some(y)) => x == y,
                _ => false,
            };
            let resumed_in_place = matches!(
                (a.what, b.what),
                ("--resume", "--checkpoint") | ("--checkpoint", "--resume")
            );
            if same && (a.written || b.written) && !resumed_in_place {
                return Err(format!(
                    "error: {} {} and {} {} name the same file, which the render would \
                     overwrite or delete; name another file",
                    a.what,
                    a.path.display(),
                    b.what,
                    b.path.display(),
                ));
            }
        }
    }
    Ok(())
}

/// The 32-bit channels per pixel a render keeps for its output.
fn channels(aovs: AovSet) -> u32 {
    3 + 3 * u32::from(aovs.normal) + u32::from(aovs.depth) + 3 * u32::from(aovs.albedo)
}

fn run_render(args: &RenderArgs) -> Result<(), Failure> {
    // Refuse a bad output before spending time on the render.
    if let Some(output) = &args.output {
        check_output(output, args)?;
    }
    // Installed first: a signal from here on stops the render cleanly.
    let cancel = install_interrupt_handler();
    let options = args.limits.load_options()?;
    // A field the command line replaces is checked only once replaced: the
    // file's own value, never rendered, may be over the limit.
    let mut file_options = options.clone();
    if args.width.is_some() || args.height.is_some() {
        file_options.limits.max_pixels = u64::MAX;
    }
    if args.samples.is_some() {
        file_options.limits.max_samples = u32::MAX;
    }
    let mut source =
        SceneSource::open(&args.scene, &file_options).map_err(|e| describe_load_error(&e))?;
    let clock = source.clock();
    let numbered = args.output.as_deref().is_none_or(frames::is_numbered);
    let plan = frames::Plan::choose(args.frames, args.frame, args.time, clock, numbered)
        .map_err(|m| Failure::Usage(format!("error: {m}")))?;
    let output = match &args.output {
        Some(path) => path.clone(),
        None => {
            let output = default_output(&args.scene, plan.count() > 1);
            check_output(&output, args)?;
            output
        }
    };
    if plan.count() > 1 {
        if !frames::is_numbered(&output) {
            return Err(Failure::Usage(format!(
                "error: {}: {} frames need an output name with `#` for the frame number, \
                 as out.####.png",
                output.display(),
                plan.count()
            )));
        }
        if args.checkpoint.is_some() || args.resume.is_some() {
            return Err(Failure::Usage(
                "error: --checkpoint and --resume keep one frame; a sequence is continued \
                 with --skip-existing, which renders only the frames not written yet"
                    .into(),
            ));
        }
        if args.partial {
            return Err(Failure::Usage(
                "error: --partial goes with one frame: a stopped frame written under its                  name would pass for finished with --skip-existing"
                    .into(),
            ));
        }
    }
    let mut sequence = Sequence {
        args,
        limits: options.limits,
        cancel,
        animated: clock.is_some(),
        said: std::collections::HashSet::new(),
        still: None,
        still_shapes: crate::scene::StillShapes::default(),
        files_print: None,
    };
    let pictures = plan.pictures(clock);
    let several = pictures.len() > 1;
    for (frame, time) in pictures {
        let path = match frame {
            Some(f) => frames::numbered(&output, f),
            None => output.clone(),
        };
        if args.skip_existing && path.exists() {
            if !args.quiet {
                eprintln!(
                    "frame {}: {} exists, skipped",
                    frame.unwrap_or(0),
                    path.display()
                );
            }
            continue;
        }
        let label = if several {
            format!("frame {}: ", frame.unwrap_or(0))
        } else {
            String::new()
        };
        sequence.picture(&mut source, frame, time, &path, &label)?;
    }
    Ok(())
}

/// Refuses an output the render could not write: an unknown format, or
/// AOVs for a format without channels for them.
fn check_output(output: &Path, args: &RenderArgs) -> Result<(), Failure> {
    let output_format =
        OutputFormat::from_path(output).map_err(|e| Failure::Usage(format!("error: {e}")))?;
    if args.aov.is_some_and(|a| a.any()) && output_format != OutputFormat::Exr {
        return Err(Failure::Usage(format!(
            "error: {}: --aov needs an .exr output, the other formats hold colour only",
            output.display()
        )));
    }
    Ok(())
}

/// The pictures of one `strahl render`, made one after another.
struct Sequence<'a> {
    args: &'a RenderArgs,
    limits: Limits,
    cancel: Arc<AtomicBool>,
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

impl Sequence<'_> {
    /// Renders the scene at `time` (frame `frame` of the clock) into `output`.
    fn picture(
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
        let (scene, sources) = match self.still.take() {
            Some((mut scene, sources)) => {
                if source.changes_over_time() {
                    // Only what sees and lights the shapes moves.
                    let view = source.view_at(time).map_err(|e| describe_load_error(&e))?;
                    self.warn(&view.notes);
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
                self.warn(&graph.notes);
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
            cancel: Some(self.cancel.clone()),
            checkpoint: checkpoint_path.as_ref().map(|path| CheckpointOptions {
                path: path.clone(),
                interval: args.checkpoint_interval,
                fingerprint: print,
            }),
            resume,
        };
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
            eprintln!(
                "{label}rendered {}x{}{part} ({}) in {:.2} s: {} rays ({:.2} M rays/s) on {} threads{resumed} -> {}",
                settings.width,
                settings.height,
                samples_taken(&settings, &stats, window.width()),
                stats.elapsed.as_secs_f64(),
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
    fn warn(&mut self, notes: &[String]) {
        if self.args.quiet {
            return;
        }
        for note in notes {
            if self.said.insert(note.clone()) {
                eprintln!("warning: {}", crate::text::escape(note, 2000, false));
            }
        }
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
fn save(frame: &image::Frame, output: &Path) -> Result<(), Failure> {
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

/// `strahl merge`: the parts checked to belong together and to cover the
/// picture once, joined, and written.
fn run_merge(
    output: &Path,
    parts: &[PathBuf],
    limits: &Limits,
    quiet: bool,
) -> Result<(), Failure> {
    let format =
        OutputFormat::from_path(output).map_err(|e| Failure::Usage(format!("error: {e}")))?;
    let mut roles = vec![Role {
        path: output,
        what: "the output",
        written: true,
    }];
    roles.extend(parts.iter().map(|path| Role {
        path,
        what: "the part",
        written: false,
    }));
    check_paths(&roles).map_err(Failure::Usage)?;
    let mut frame = image::merge(parts, limits).map_err(|e| format!("error: {e}"))?;
    if format != OutputFormat::Exr && frame.aovs().any() {
        if !quiet {
            eprintln!(
                "warning: {} holds colour only: the parts' AOVs are left out (merge to .exr to keep them)",
                output.display()
            );
        }
        frame.normal = None;
        frame.depth = None;
        frame.albedo = None;
    }
    save(&frame, output)?;
    if !quiet {
        eprintln!(
            "merged {} parts into {}x{} -> {}",
            parts.len(),
            frame.width,
            frame.height,
            output.display()
        );
    }
    Ok(())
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
    format!(
        "{} ({}); up to {shadow} shadow ray{} per shading point",
        scene.lights.len(),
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

fn run_check(scene_path: &Path, args: &LimitArgs) -> Result<(), String> {
    use std::fmt::Write as _;
    let options = args.load_options()?;
    let limits = &options.limits;
    let mut source =
        SceneSource::open(scene_path, &options).map_err(|e| describe_load_error(&e))?;
    let graph = source.at(0.0).map_err(|e| describe_load_error(&e))?;
    for note in &graph.notes {
        eprintln!("warning: {}", crate::text::escape(note, 2000, false));
    }
    let scene = compile(graph, scene_path, limits)?;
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
