//! Rendering a scene into a frame: the only place that knows about threads.
//!
//! Rows are rendered in parallel with rayon. Each pixel is a pure function of
//! the scene, its coordinates and the sample indices, so the picture is
//! bit-identical for any thread count.

use crate::image::{AovSet, Frame};
use crate::integrator::{RayCounts, Whitted};
use crate::math::DVec3;
use crate::sampling::pixel_offset;
use crate::scene::Scene;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// How to render, beyond what the scene says.
#[derive(Clone, Debug, Default)]
pub struct RenderOptions {
    /// Worker threads; `None` uses every core.
    pub threads: Option<usize>,
    /// Whether to show a progress bar on stderr for renders that take a while.
    pub progress: bool,
    /// Which AOVs to record.
    pub aovs: AovSet,
}

/// What a render cost.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderStats {
    /// Wall-clock time of the render.
    pub elapsed: Duration,
    /// Rays traced.
    pub rays: RayCounts,
    /// Threads used.
    pub threads: usize,
}

impl RenderStats {
    /// Rays of all kinds per second of wall-clock time.
    #[must_use]
    pub fn rays_per_second(&self) -> f64 {
        self.rays.total() as f64 / self.elapsed.as_secs_f64().max(1e-9)
    }
}

/// Why a render could not run.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The worker threads could not be started.
    #[error("cannot start {threads} render threads: {message}")]
    Threads {
        /// How many were asked for.
        threads: usize,
        /// What the system said.
        message: String,
    },
}

/// The progress bar appears only once a render has run this long, so quick
/// renders print nothing but their closing line.
const PROGRESS_DELAY: Duration = Duration::from_millis(400);

/// Renders the scene at its settings.
pub fn render(scene: &Scene, options: &RenderOptions) -> Result<(Frame, RenderStats), RenderError> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = options.threads {
        builder = builder.num_threads(n);
    }
    let pool = builder.build().map_err(|e| RenderError::Threads {
        threads: options.threads.unwrap_or(0),
        message: e.to_string(),
    })?;
    let threads = pool.current_num_threads();
    let start = Instant::now();
    let (frame, rays) = pool.install(|| render_rows(scene, options, start));
    Ok((
        frame,
        RenderStats {
            elapsed: start.elapsed(),
            rays,
            threads,
        },
    ))
}

/// One rendered row: colours and the AOVs asked for.
#[derive(Default)]
struct Row {
    color: Vec<[f32; 3]>,
    normal: Vec<[f32; 3]>,
    depth: Vec<f32>,
    albedo: Vec<[f32; 3]>,
    rays: RayCounts,
}

fn render_rows(scene: &Scene, options: &RenderOptions, start: Instant) -> (Frame, RayCounts) {
    let s = scene.settings;
    let progress = Progress::new(options.progress, u64::from(s.height), start);
    let rows: Vec<Row> = (0..s.height)
        .into_par_iter()
        .map(|y| {
            let row = render_row(scene, options.aovs, y);
            progress.row_done();
            row
        })
        .collect();
    progress.finish();

    let pixels = (s.width as usize) * (s.height as usize);
    let aovs = options.aovs;
    let mut frame = Frame {
        width: s.width,
        height: s.height,
        color: Vec::with_capacity(pixels),
        normal: aovs.normal.then(|| Vec::with_capacity(pixels)),
        depth: aovs.depth.then(|| Vec::with_capacity(pixels)),
        albedo: aovs.albedo.then(|| Vec::with_capacity(pixels)),
    };
    let mut rays = RayCounts::default();
    for row in rows {
        frame.color.extend(row.color);
        if let Some(n) = &mut frame.normal {
            n.extend(row.normal);
        }
        if let Some(d) = &mut frame.depth {
            d.extend(row.depth);
        }
        if let Some(a) = &mut frame.albedo {
            a.extend(row.albedo);
        }
        rays.add(&row.rays);
    }
    (frame, rays)
}

fn to_f32(v: DVec3) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

fn render_row(scene: &Scene, aovs: AovSet, y: u32) -> Row {
    let s = scene.settings;
    let integrator = Whitted::new(scene);
    let mut row = Row::default();
    row.color.reserve(s.width as usize);
    let weight = 1.0 / f64::from(s.samples);
    for x in 0..s.width {
        let mut color = DVec3::ZERO;
        let mut normal = DVec3::ZERO;
        let mut depth = 0.0;
        let mut albedo = DVec3::ZERO;
        for i in 0..s.samples {
            let (u, v) = pixel_offset(x, y, i, s.samples);
            let ray = scene
                .camera
                .ray(f64::from(x) + u, f64::from(y) + v, s.width, s.height);
            let (c, first) = integrator.trace_camera_ray(&ray, &mut row.rays);
            color += c;
            match first {
                Some(hit) => {
                    normal += hit.normal;
                    depth += hit.depth;
                    albedo += hit.albedo;
                }
                None => depth = f64::INFINITY,
            }
        }
        row.color.push(to_f32(color * weight));
        if aovs.normal {
            row.normal.push(to_f32(normal * weight));
        }
        if aovs.depth {
            row.depth.push((depth * weight) as f32);
        }
        if aovs.albedo {
            row.albedo.push(to_f32(albedo * weight));
        }
    }
    row
}

/// A progress bar that stays hidden until the render has taken a moment.
struct Progress {
    bar: Option<ProgressBar>,
    shown: AtomicBool,
    start: Instant,
}

impl Progress {
    fn new(enabled: bool, rows: u64, start: Instant) -> Self {
        let bar = enabled.then(|| {
            let bar = ProgressBar::with_draw_target(Some(rows), ProgressDrawTarget::hidden());
            if let Ok(style) = ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] {percent:>3}% rows, {eta} left",
            ) {
                bar.set_style(style.progress_chars("=> "));
            }
            bar
        });
        Progress {
            bar,
            shown: AtomicBool::new(false),
            start,
        }
    }

    fn row_done(&self) {
        let Some(bar) = &self.bar else { return };
        bar.inc(1);
        if self.start.elapsed() > PROGRESS_DELAY && !self.shown.swap(true, Ordering::Relaxed) {
            bar.set_draw_target(ProgressDrawTarget::stderr());
        }
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
