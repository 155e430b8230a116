//! The `strahl` command: thin glue from arguments to `format::load`, `render`
//! and `image::save`.

use clap::{Args, Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;
use strahl::checkpoint::{Checkpoint, Fingerprint};
use strahl::format::{self, LoadError};
use strahl::image::{self, AovSet, OutputFormat};
use strahl::limits::{MAX_DEPTH, MAX_IMAGE_SIDE};
use strahl::render::{CheckpointOptions, RenderOptions, render};
use strahl::{Limits, Scene, SceneGraph};

/// strahl: a classic ray tracer. Renders YAML scenes with Phong shading,
/// shadows, reflection and refraction.
#[derive(Parser)]
#[command(name = "strahl", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene to an image (.png, .exr or .ppm).
    Render(RenderArgs),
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
#[derive(Args, Clone, Copy)]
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
}

impl LimitArgs {
    fn limits(&self) -> Limits {
        Limits {
            max_pixels: self.max_pixels,
            max_samples: self.max_samples,
            max_scene_bytes: self.max_scene_size,
            max_alias_expansion: self.max_alias_expansion,
            max_shapes: self.max_shapes,
        }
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
    /// Seconds between checkpoints.
    #[arg(long, value_name = "SECONDS", default_value_t = 30.0)]
    checkpoint_interval: f64,
    /// Continue the render saved in FILE (made by --checkpoint with the same
    /// scene and options); it goes on being updated unless --checkpoint names
    /// another file.
    #[arg(long, value_name = "FILE")]
    resume: Option<PathBuf>,
    #[command(flatten)]
    limits: LimitArgs,
}

fn parse_aovs(list: &str) -> Result<AovSet, String> {
    AovSet::parse(list)
}

/// The exit status of a render stopped by Ctrl-C (128 + SIGINT, as shells do).
const INTERRUPTED: u8 = 130;

/// How a command ended, when not in success.
enum Failure {
    /// An error: the message is printed, the status is 1.
    Error(String),
    /// Stopped by the user: the message is printed, the status is 130.
    Interrupted(String),
}

impl From<String> for Failure {
    fn from(message: String) -> Self {
        Failure::Error(message)
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(args) => run_render(&args),
        Command::Check { scene, limits } => {
            run_check(&scene, &limits.limits()).map_err(Failure::Error)
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Error(message)) => {
            eprintln!("{message}");
            ExitCode::FAILURE
        }
        Err(Failure::Interrupted(message)) => {
            eprintln!("{message}");
            ExitCode::from(INTERRUPTED)
        }
    }
}

/// A flag set by the first Ctrl-C, which lets the render stop after the rows in
/// progress; a second Ctrl-C ends the program at once.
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

/// The fingerprint that ties a checkpoint to the files its picture is made
/// from and to the settings that change it.
fn checkpoint_fingerprint(
    scene: &Path,
    sources: &[std::path::PathBuf],
    settings: strahl::scene::RenderSettings,
    aovs: AovSet,
) -> Result<u64, String> {
    let mut print = Fingerprint::new();
    // One file in memory at a time: model files can be large.
    for file in std::iter::once(scene).chain(sources.iter().map(|p| p.as_path())) {
        let bytes = std::fs::read(file).map_err(|e| format!("error: {}: {e}", file.display()))?;
        print.add(&bytes);
    }
    let settings = format!(
        "{} {}x{} {} {} {aovs:?}",
        env!("CARGO_PKG_VERSION"),
        settings.width,
        settings.height,
        settings.samples,
        settings.max_depth
    );
    print.add(settings.as_bytes());
    Ok(print.finish())
}

/// Loads a scene, printing what the loader skipped or changed as warnings
/// unless `quiet`.
fn load(scene: &Path, limits: &Limits, quiet: bool) -> Result<SceneGraph, String> {
    let graph = format::load_with(scene, limits).map_err(|e| describe_load_error(&e))?;
    if !quiet {
        for note in &graph.notes {
            eprintln!("warning: {note}");
        }
    }
    Ok(graph)
}

fn compile(graph: SceneGraph, scene: &Path, limits: &Limits) -> Result<Scene, String> {
    let compiled = Scene::new(graph).map_err(|e| format!("error: {}: {e}", scene.display()))?;
    limits
        .check_scene(compiled.summary())
        .map_err(|e| format!("error: {}: {e}", scene.display()))?;
    Ok(compiled)
}

fn default_output(scene: &Path) -> PathBuf {
    let stem = scene
        .file_stem()
        .map_or_else(|| "render".into(), |s| s.to_os_string());
    let mut name = PathBuf::from(stem);
    name.set_extension("png");
    name
}

fn run_render(args: &RenderArgs) -> Result<(), Failure> {
    let output = args
        .output
        .clone()
        .unwrap_or_else(|| default_output(&args.scene));
    // Refuse a bad output before spending time on the render.
    let output_format = OutputFormat::from_path(&output).map_err(|e| format!("error: {e}"))?;
    let aovs = args.aov.unwrap_or_default();
    if aovs.any() && output_format != OutputFormat::Exr {
        return Err(Failure::Error(format!(
            "error: {}: --aov needs an .exr output, the other formats hold colour only",
            output.display()
        )));
    }
    if !(args.checkpoint_interval.is_finite() && args.checkpoint_interval >= 0.0) {
        return Err(Failure::Error(
            "error: --checkpoint-interval must be a number of seconds, 0 or more".into(),
        ));
    }

    let limits = args.limits.limits();
    // A field the command line replaces is checked only once replaced: the
    // file's own value, never rendered, may be over the limit.
    let mut file_limits = limits;
    if args.width.is_some() || args.height.is_some() {
        file_limits.max_pixels = u64::MAX;
    }
    if args.samples.is_some() {
        file_limits.max_samples = u32::MAX;
    }
    let mut graph = load(&args.scene, &file_limits, args.quiet)?;
    let s = &mut graph.settings;
    s.width = args.width.unwrap_or(s.width);
    s.height = args.height.unwrap_or(s.height);
    s.samples = args.samples.unwrap_or(s.samples);
    s.max_depth = args.max_depth.unwrap_or(s.max_depth);
    limits.check(s).map_err(|e| format!("error: {e}"))?;
    let settings = *s;
    let sources = std::mem::take(&mut graph.sources);
    let scene = compile(graph, &args.scene, &limits)?;

    // A checkpoint belongs to the exact bytes of the scene file and of the
    // model files it names, and to everything else that changes the picture.
    let checkpoint_path = args.checkpoint.clone().or_else(|| args.resume.clone());
    let print = match checkpoint_path {
        Some(_) => checkpoint_fingerprint(&args.scene, &sources, settings, aovs)?,
        None => 0,
    };
    let resume = match &args.resume {
        Some(path) => Some(Checkpoint::load(path).map_err(|e| format!("error: {e}"))?),
        None => None,
    };
    let options = RenderOptions {
        threads: args.threads.map(|n| n as usize),
        progress: !args.quiet,
        aovs,
        cancel: Some(install_interrupt_handler()),
        checkpoint: checkpoint_path.as_ref().map(|path| CheckpointOptions {
            path: path.clone(),
            interval: Duration::from_secs_f64(args.checkpoint_interval),
            fingerprint: print,
        }),
        resume,
    };
    let (frame, stats) = render(&scene, &options).map_err(|e| format!("error: {e}"))?;
    if stats.interrupted {
        let mut message = format!(
            "interrupted after {} of {} rows",
            stats.rows_done, settings.height
        );
        if let Some(path) = &checkpoint_path {
            message.push_str(&format!("; continue with --resume {}", path.display()));
        }
        if args.partial {
            image::save(&frame, &output).map_err(|e| format!("error: {e}"))?;
            message.push_str(&format!(
                "; the rows rendered so far are in {}",
                output.display()
            ));
        } else {
            message.push_str("; nothing written (--partial writes the rows rendered so far)");
        }
        return Err(Failure::Interrupted(message));
    }
    image::save(&frame, &output).map_err(|e| format!("error: {e}"))?;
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
        eprintln!(
            "rendered {}x{} ({} spp) in {:.2} s: {} rays ({:.2} M rays/s) on {} threads{resumed} -> {}",
            settings.width,
            settings.height,
            settings.samples,
            stats.elapsed.as_secs_f64(),
            stats.rays.total(),
            stats.rays_per_second() / 1e6,
            stats.threads,
            output.display()
        );
    }
    Ok(())
}

fn run_check(scene_path: &Path, limits: &Limits) -> Result<(), String> {
    use std::fmt::Write as _;
    let graph = load(scene_path, limits, false)?;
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
    let _ = writeln!(out, "  lights:  {}", summary.lights);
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
