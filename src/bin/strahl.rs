//! The `strahl` command: thin glue from arguments to `format::load`, `render`
//! and `image::save`.

use clap::{Args, Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use strahl::format::{self, LoadError, MAX_IMAGE_SIDE, MAX_SAMPLES};
use strahl::image::{self, AovSet, OutputFormat};
use strahl::render::{RenderOptions, render};
use strahl::{Scene, SceneGraph};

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
    },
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
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=i64::from(MAX_SAMPLES)))]
    samples: Option<u32>,
    /// Reflection/refraction bounces (overrides image.max_depth).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(0..=1000))]
    max_depth: Option<u32>,
    /// Worker threads (default: all cores). The picture is the same for any count.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1024))]
    threads: Option<u32>,
    /// Extra EXR channels, comma-separated: normal, depth, albedo.
    #[arg(long, value_name = "LIST", value_parser = parse_aovs)]
    aov: Option<AovSet>,
    /// Print nothing but errors: no progress bar, no closing line.
    #[arg(short, long)]
    quiet: bool,
}

fn parse_aovs(list: &str) -> Result<AovSet, String> {
    AovSet::parse(list)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(args) => run_render(&args),
        Command::Check { scene } => run_check(&scene),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("{message}");
            ExitCode::FAILURE
        }
    }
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

fn load(scene: &Path) -> Result<SceneGraph, String> {
    format::load(scene).map_err(|e| describe_load_error(&e))
}

fn compile(graph: SceneGraph, scene: &Path) -> Result<Scene, String> {
    Scene::new(graph).map_err(|e| format!("error: {}: {e}", scene.display()))
}

fn default_output(scene: &Path) -> PathBuf {
    let stem = scene
        .file_stem()
        .map_or_else(|| "render".into(), |s| s.to_os_string());
    let mut name = PathBuf::from(stem);
    name.set_extension("png");
    name
}

fn run_render(args: &RenderArgs) -> Result<(), String> {
    let output = args
        .output
        .clone()
        .unwrap_or_else(|| default_output(&args.scene));
    // Refuse a bad output before spending time on the render.
    let output_format = OutputFormat::from_path(&output).map_err(|e| format!("error: {e}"))?;
    let aovs = args.aov.unwrap_or_default();
    if aovs.any() && output_format != OutputFormat::Exr {
        return Err(format!(
            "error: {}: --aov needs an .exr output, the other formats hold colour only",
            output.display()
        ));
    }

    let mut graph = load(&args.scene)?;
    let s = &mut graph.settings;
    s.width = args.width.unwrap_or(s.width);
    s.height = args.height.unwrap_or(s.height);
    s.samples = args.samples.unwrap_or(s.samples);
    s.max_depth = args.max_depth.unwrap_or(s.max_depth);
    let scene = compile(graph, &args.scene)?;

    let options = RenderOptions {
        threads: args.threads.map(|n| n as usize),
        progress: !args.quiet,
        aovs,
    };
    let (frame, stats) = render(&scene, &options).map_err(|e| format!("error: {e}"))?;
    image::save(&frame, &output).map_err(|e| format!("error: {e}"))?;
    if !args.quiet {
        let s = scene.settings;
        eprintln!(
            "rendered {}x{} ({} spp) in {:.2} s: {} rays ({:.2} M rays/s) on {} threads -> {}",
            s.width,
            s.height,
            s.samples,
            stats.elapsed.as_secs_f64(),
            stats.rays.total(),
            stats.rays_per_second() / 1e6,
            stats.threads,
            output.display()
        );
    }
    Ok(())
}

fn run_check(scene_path: &Path) -> Result<(), String> {
    use std::fmt::Write as _;
    let graph = load(scene_path)?;
    let scene = compile(graph, scene_path)?;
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
