//! The `strahl` command: thin glue from arguments to `format::load`, `render`
//! and `image::save`, and the checks on the command line itself (option
//! ranges, and paths that would overwrite an input or each other). It lives
//! in the library so that tests and the command-line fuzz target run it
//! exactly as the binary does.

use crate::format::{LoadError, LoadOptions};
use crate::image::{AovSet, OutputFormat, Window};
use crate::input::{AllowedPaths, FileId};
use crate::limits::MAX_CHECKPOINT_INTERVAL_SECONDS;
use crate::limits::{MAX_DEPTH, MAX_IMAGE_SIDE};
use crate::{Limits, Scene, SceneGraph};
use clap::{Args, Parser, Subcommand};

mod check;
mod frames;
mod memory;
mod merge;
mod model_view;
mod sequence;

use check::run_check;
use merge::run_merge;
use sequence::Sequence;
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
        /// The scene file: strahl's format (.yaml, .yml, .json) or NFF
        /// (.nff); or a model file (.obj, .ply, .stl, .gltf, .glb), checked
        /// in the scene `render` makes for it (framed automatically).
        scene: PathBuf,
        #[command(flatten)]
        limits: LimitArgs,
        /// Refuse the scene if it gives a warning (for checking scenes in CI).
        #[arg(long)]
        deny_warnings: bool,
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
    /// The scene file: strahl's format (.yaml, .yml, .json) or NFF (.nff);
    /// or a model file (.obj, .ply, .stl, .gltf, .glb), shown on a floor,
    /// lit, and framed automatically.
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
    #[arg(long, value_name = "N", value_parser = parse_samples)]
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
    /// Refuse the scene if it gives a warning (a likely mistake, something a
    /// model file leaves out), with status 1, before rendering.
    #[arg(long)]
    deny_warnings: bool,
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
    #[command(flatten)]
    model: ModelArgs,
}

/// How a model file given as the scene is shown.
#[derive(Args)]
#[command(next_help_heading = "For a model file")]
struct ModelArgs {
    /// For a model file: turn the model DEG degrees about the vertical axis
    /// before framing it (positive: counter-clockwise seen from above).
    #[arg(long, value_name = "DEG", allow_negative_numbers = true, value_parser = parse_turn)]
    turn: Option<f64>,
    /// For a model file: the axis that points up in it (default: z for
    /// .stl, as 3D printing has it; y for the others).
    #[arg(long, value_name = "AXIS", value_enum)]
    up: Option<UpArg>,
    /// For a model file: write the scene made for it to FILE (.yaml), to
    /// render it again or go on from there.
    #[arg(long, value_name = "FILE")]
    save_scene: Option<PathBuf>,
}

/// The values of `--up`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum UpArg {
    /// +y is up.
    Y,
    /// +z is up.
    Z,
}

/// `--samples`: a whole number from 1 to the limit, named in the error (the
/// limit itself is checked once `--max-samples` is known).
fn parse_samples(text: &str) -> Result<u32, String> {
    match text.parse::<u32>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(format!(
            "expected a whole number of samples per pixel from 1 to {} (--max-samples raises \
             the limit)",
            Limits::default().max_samples
        )),
    }
}

fn parse_turn(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(t) if t.is_finite() => Ok(t),
        _ => Err(format!(
            "`{}` is no turn: expected a number of degrees",
            crate::text::for_terminal(text, 40)
        )),
    }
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
            if let Some(hint) = other_renderers_flag(&e) {
                eprintln!("{hint}");
            }
            if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            }
        }
    }
}

/// Options other renderers (POV-Ray, pbrt, Blender) spell differently,
/// which edit distance would not lead to: their name, and strahl's.
const OTHER_RENDERERS_FLAGS: [(&str, &str); 8] = [
    ("--spp", "--samples"),
    ("--pixelsamples", "--samples"),
    ("--aa", "--samples"),
    ("--res", "--width W --height H"),
    ("--resolution", "--width W --height H"),
    ("--out", "--output"),
    ("--outfile", "--output"),
    ("--nthreads", "--threads"),
];

/// A hint for an unknown option that another renderer uses, naming
/// strahl's.
fn other_renderers_flag(e: &clap::Error) -> Option<String> {
    use clap::error::{ContextKind, ContextValue};
    if e.kind() != clap::error::ErrorKind::UnknownArgument {
        return None;
    }
    let Some(ContextValue::String(given)) = e.get(ContextKind::InvalidArg) else {
        return None;
    };
    let name = given.split('=').next().unwrap_or(given);
    OTHER_RENDERERS_FLAGS
        .iter()
        .find(|(other, _)| *other == name)
        .map(|(other, ours)| format!("hint: strahl's option for `{other}` is `{ours}`"))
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
        Command::Check {
            scene,
            limits,
            deny_warnings,
        } => run_check(scene, limits, *deny_warnings).map_err(Failure::Error),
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

/// The flags Ctrl-C (or SIGTERM, or SIGHUP) sets for a render.
#[derive(Clone)]
struct Interrupt {
    /// Set by the first: the render stops after the rows in progress.
    cancel: Arc<AtomicBool>,
    /// Set by the second where a file was promised (`--partial`,
    /// `--checkpoint`): the rows in progress are dropped, and what is
    /// finished is written at once.
    hurry: Arc<AtomicBool>,
}

/// Installs the Ctrl-C handler. The first press stops the render after the
/// rows in progress. Where `keep` (a partial picture or a checkpoint is to
/// be written), the second drops those rows so that the file is written
/// without waiting for them, and a third ends the program at once; else the
/// second does. Ending at once leaves no temporary file.
fn install_interrupt_handler(keep: bool) -> Interrupt {
    let interrupt = Interrupt {
        cancel: Arc::new(AtomicBool::new(false)),
        hurry: Arc::new(AtomicBool::new(false)),
    };
    let flags = interrupt.clone();
    let presses = AtomicUsize::new(0);
    let quit_at = if keep { 2 } else { 1 };
    // Without a handler (an unusual platform), Ctrl-C simply ends the program,
    // which leaves no partial file behind either.
    let _ = ctrlc::set_handler(move || {
        let press = presses.fetch_add(1, Ordering::SeqCst);
        if press == 0 {
            flags.cancel.store(true, Ordering::SeqCst);
            eprintln!("\nstopping after the rows in progress (Ctrl-C again to quit now)");
        } else if press < quit_at {
            flags.hurry.store(true, Ordering::SeqCst);
            eprintln!(
                "\nwriting the rows finished so far, without those in progress \
                 (Ctrl-C again to quit without writing)"
            );
        } else {
            // Exiting skips every destructor: take away the temporary file
            // of a picture or checkpoint being written first.
            crate::atomic::remove_pending();
            std::process::exit(i32::from(INTERRUPTED));
        }
    });
    interrupt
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
    let interrupt = install_interrupt_handler(
        args.partial || args.checkpoint.is_some() || args.resume.is_some(),
    );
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
    let mut source = model_view::open(args, &file_options)?;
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
    // A picture or checkpoint that could not be written is found now, not
    // after the render.
    let checkpoint = args.checkpoint.as_ref().or(args.resume.as_ref());
    for (path, what) in [
        (Some(&output), "the output"),
        (checkpoint, "the checkpoint"),
    ] {
        if let Some(path) = path {
            crate::atomic::check_writable(path).map_err(|e| {
                Failure::Output(format!(
                    "error: {}: {what} cannot be written there: {}",
                    path.display(),
                    crate::input::io_message(&e)
                ))
            })?;
        }
    }
    let mut sequence = Sequence::new(args, options.limits, interrupt, clock.is_some());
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
