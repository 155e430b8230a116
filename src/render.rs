//! Rendering a scene into a frame, rows in parallel on a thread pool of its
//! own (`--threads`).
//!
//! Rows are rendered in parallel with rayon. Each pixel is a pure function of
//! the scene, its coordinates and the sample indices, so the picture is
//! bit-identical for any thread count, and a render resumed from a checkpoint
//! equals one that was never interrupted.

use crate::checkpoint::{Checkpoint, CheckpointError, RenderedRow};
use crate::geometry::SurfaceCoords;
use crate::image::{AovSet, Frame};
use crate::integrator::{FirstHit, RayCounts, Whitted};
use crate::math::{DVec3, Ray, linear_to_srgb};
use crate::sampling::{Adaptive, Dimension, PixelSample, ProgressiveOrder};
use crate::scene::{HitCoords, Scene};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};

/// Where and how often to save the finished rows of a render.
#[derive(Clone, Debug)]
pub struct CheckpointOptions {
    /// The checkpoint file.
    pub path: PathBuf,
    /// Time between saves.
    pub interval: Duration,
    /// Identifies the scene and settings; a checkpoint is only resumed by a
    /// render with the same fingerprint (see [`crate::checkpoint::Fingerprint`]).
    pub fingerprint: u64,
}

/// How to render, beyond what the scene says.
#[derive(Clone, Debug, Default)]
pub struct RenderOptions {
    /// Worker threads; `None` uses every core.
    pub threads: Option<usize>,
    /// Whether to show a progress bar on stderr for renders that take a while.
    pub progress: bool,
    /// Which AOVs to record.
    pub aovs: AovSet,
    /// Set (from a Ctrl-C handler, say) to stop the render after the rows in
    /// progress; the rows not rendered stay black.
    pub cancel: Option<Arc<AtomicBool>>,
    /// Save the finished rows periodically, and when the render is stopped.
    pub checkpoint: Option<CheckpointOptions>,
    /// Rows finished by an earlier run, which are not rendered again.
    pub resume: Option<Checkpoint>,
}

/// What a render cost and how far it got.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderStats {
    /// Wall-clock time of this run.
    pub elapsed: Duration,
    /// Rays traced in this run.
    pub rays: RayCounts,
    /// Threads used.
    pub threads: usize,
    /// Rows finished, including those taken from a checkpoint.
    pub rows_done: u32,
    /// Rows taken from a checkpoint.
    pub rows_resumed: u32,
    /// Whether the render was stopped before every row was finished.
    pub interrupted: bool,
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
    /// The checkpoint to resume does not belong to this render.
    #[error("{0}")]
    Mismatch(String),
    /// A checkpoint could not be written.
    #[error("{0}")]
    Checkpoint(#[from] CheckpointError),
    /// The memory for the frame could not be had.
    #[error(
        "not enough memory for a {width}x{height} frame; render it smaller, or in fewer channels"
    )]
    OutOfMemory {
        /// The frame's width.
        width: u32,
        /// The frame's height.
        height: u32,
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
    let s = scene.settings;
    let rows: Vec<OnceLock<RenderedRow>> = (0..s.height).map(|_| OnceLock::new()).collect();
    let mut rows_resumed = 0;
    if let Some(resumed) = &options.resume {
        check_resume(resumed, scene, options)?;
        for (y, row) in &resumed.rows {
            if rows[*y as usize].set(row.clone()).is_ok() {
                rows_resumed += 1;
            }
        }
    }

    let start = Instant::now();
    let job = Job {
        scene,
        options,
        rows: &rows,
        rays: std::array::from_fn(|_| AtomicU64::new(0)),
        progress: Progress::new(
            options.progress,
            u64::from(s.height),
            u64::from(rows_resumed),
            start,
        ),
        last_save: Mutex::new((Instant::now(), Duration::ZERO)),
        save_error: Mutex::new(None),
    };
    pool.install(|| {
        (0..s.height).into_par_iter().for_each(|y| job.row(y));
    });
    job.progress.finish();

    let rows_done = rows.iter().filter(|r| r.get().is_some()).count() as u32;
    let interrupted = rows_done < s.height;
    if let Some(ck) = &options.checkpoint
        && interrupted
    {
        job.save(ck)?;
    }
    if let Some(e) = job.save_error.lock().ok().and_then(|mut e| e.take()) {
        return Err(e.into());
    }
    let [primary, reflected, refracted, shadow, samples, over_budget] =
        job.rays.each_ref().map(|n| n.load(Ordering::Relaxed));
    let rays = RayCounts {
        primary,
        reflected,
        refracted,
        shadow,
        samples,
        over_budget,
    };
    let stats = RenderStats {
        elapsed: start.elapsed(),
        rays,
        threads: pool.current_num_threads(),
        rows_done,
        rows_resumed,
        interrupted,
    };
    let frame = assemble(scene, options.aovs, rows).ok_or(RenderError::OutOfMemory {
        width: s.width,
        height: s.height,
    })?;
    Ok((frame, stats))
}

/// Refuses a checkpoint made for another scene, size or set of AOVs.
fn check_resume(
    resumed: &Checkpoint,
    scene: &Scene,
    options: &RenderOptions,
) -> Result<(), RenderError> {
    let s = scene.settings;
    let expected = options.checkpoint.as_ref().map(|c| c.fingerprint);
    if expected.is_some_and(|f| f != resumed.fingerprint) {
        return Err(RenderError::Mismatch(
            "the checkpoint was made from a different scene or different settings; \
             render without --resume, or with the scene and options it was made with"
                .into(),
        ));
    }
    if (resumed.width, resumed.height) != (s.width, s.height) || resumed.aovs != options.aovs {
        return Err(RenderError::Mismatch(format!(
            "the checkpoint holds a {}x{} picture (AOVs {:?}), this render is {}x{} (AOVs {:?})",
            resumed.width, resumed.height, resumed.aovs, s.width, s.height, options.aovs
        )));
    }
    Ok(())
}

/// The shared state of one render.
struct Job<'a> {
    scene: &'a Scene,
    options: &'a RenderOptions,
    rows: &'a [OnceLock<RenderedRow>],
    rays: [AtomicU64; 6],
    progress: Progress,
    /// When the last save ended, and how long it took.
    last_save: Mutex<(Instant, Duration)>,
    save_error: Mutex<Option<CheckpointError>>,
}

impl Job<'_> {
    fn row(&self, y: u32) {
        let slot = &self.rows[y as usize];
        let cancelled = self
            .options
            .cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::Relaxed));
        if slot.get().is_some() || cancelled {
            return;
        }
        let mut counts = RayCounts::default();
        // Hits carry texture coordinates only where a material reads them.
        let row = if self.scene.reads_uv() {
            render_row::<SurfaceCoords>(self.scene, self.options.aovs, y, &mut counts)
        } else {
            render_row::<()>(self.scene, self.options.aovs, y, &mut counts)
        };
        let _ = slot.set(row);
        for (total, n) in self.rays.iter().zip([
            counts.primary,
            counts.reflected,
            counts.refracted,
            counts.shadow,
            counts.samples,
            counts.over_budget,
        ]) {
            total.fetch_add(n, Ordering::Relaxed);
        }
        self.progress.row_done();
        if let Some(ck) = &self.options.checkpoint {
            self.maybe_save(ck);
        }
    }

    /// Saves a checkpoint if the interval has passed and no other thread is
    /// saving. Saves are spaced by at least nine times the last one took, so
    /// that even `--checkpoint-interval 0` spends at most a tenth of the time
    /// rewriting the file.
    fn maybe_save(&self, ck: &CheckpointOptions) {
        let Ok(mut last) = self.last_save.try_lock() else {
            return;
        };
        let (ended, took) = *last;
        if ended.elapsed() < ck.interval.max(took * Self::SAVE_SPACING) {
            return;
        }
        let started = Instant::now();
        if let Err(e) = self.save(ck)
            && let Ok(mut slot) = self.save_error.lock()
        {
            *slot = Some(e);
        }
        *last = (Instant::now(), started.elapsed());
    }

    /// The least time between saves, in units of the time the last one took.
    const SAVE_SPACING: u32 = 9;

    fn save(&self, ck: &CheckpointOptions) -> Result<(), CheckpointError> {
        let s = self.scene.settings;
        let done = self
            .rows
            .iter()
            .enumerate()
            .filter_map(|(y, r)| r.get().map(|row| (y as u32, row)));
        Checkpoint::save(
            &ck.path,
            ck.fingerprint,
            (s.width, s.height),
            self.options.aovs,
            done,
        )
    }
}

/// A vector with room for `n` items, or `None` where the memory cannot be had.
fn room_for<T>(n: usize) -> Option<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(n).ok()?;
    Some(v)
}

/// Room for `n` items where `wanted`: `Some(None)` where not, `None` where the
/// memory cannot be had.
fn room_if<T>(wanted: bool, n: usize) -> Option<Option<Vec<T>>> {
    if wanted {
        room_for(n).map(Some)
    } else {
        Some(None)
    }
}

/// The frame from the finished rows; rows never rendered are black (and have
/// no hit in the AOVs). `None` where the memory for it cannot be had.
fn assemble(scene: &Scene, aovs: AovSet, rows: Vec<OnceLock<RenderedRow>>) -> Option<Frame> {
    let s = scene.settings;
    let (w, pixels) = (s.width as usize, (s.width as usize) * (s.height as usize));
    let mut frame = Frame {
        width: s.width,
        height: s.height,
        color: room_for(pixels)?,
        normal: room_if(aovs.normal, pixels)?,
        depth: room_if(aovs.depth, pixels)?,
        albedo: room_if(aovs.albedo, pixels)?,
    };
    for slot in rows {
        let row = slot.into_inner().unwrap_or_else(|| RenderedRow {
            color: vec![[0.0; 3]; w],
            normal: vec![[0.0; 3]; if aovs.normal { w } else { 0 }],
            depth: vec![f32::INFINITY; if aovs.depth { w } else { 0 }],
            albedo: vec![[0.0; 3]; if aovs.albedo { w } else { 0 }],
        });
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
    }
    Some(frame)
}

fn to_f32(v: DVec3) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

/// What a pixel's samples add up to.
#[derive(Default)]
struct PixelSum {
    color: DVec3,
    normal: DVec3,
    depth: f64,
    albedo: DVec3,
}

impl PixelSum {
    #[inline]
    fn add(&mut self, (color, first): (DVec3, Option<FirstHit>)) {
        self.color += color;
        match first {
            Some(hit) => {
                self.normal += hit.normal;
                self.depth += hit.depth;
                self.albedo += hit.albedo;
            }
            None => self.depth = f64::INFINITY,
        }
    }

    fn push(&self, weight: f64, aovs: AovSet, row: &mut RenderedRow) {
        row.color.push(to_f32(self.color * weight));
        if aovs.normal {
            row.normal.push(to_f32(self.normal * weight));
        }
        if aovs.depth {
            row.depth.push((self.depth * weight) as f32);
        }
        if aovs.albedo {
            row.albedo.push(to_f32(self.albedo * weight));
        }
    }
}

/// The camera's samples of one row: their rays and what those bring back.
struct RowSampler<'s, C: HitCoords> {
    scene: &'s Scene,
    integrator: Whitted<'s, C>,
    y: u32,
    /// Whether the camera has a lens to draw positions on.
    lens: bool,
}

impl<C: HitCoords> RowSampler<'_, C> {
    #[inline]
    fn pixel_sample(&self, x: u32, index: u32) -> PixelSample {
        PixelSample {
            x,
            y: self.y,
            index,
            count: self.scene.settings.samples,
        }
    }

    /// The ray of sample `index` of pixel `x`; `None` for a fisheye's
    /// sample outside its circle of directions.
    #[inline]
    fn ray(&self, x: u32, index: u32) -> Option<Ray> {
        let s = &self.scene.settings;
        let sample = self.pixel_sample(x, index);
        let (u, v) = sample.pixel_offset();
        let (px, py) = (f64::from(x) + u, f64::from(self.y) + v);
        if self.lens {
            let at = sample.stratified(Dimension::LensU, 0);
            self.scene.camera.lens_ray(px, py, s.width, s.height, at)
        } else {
            self.scene.camera.ray(px, py, s.width, s.height)
        }
    }

    #[inline]
    fn trace(
        &self,
        ray: Option<Ray>,
        x: u32,
        index: u32,
        counts: &mut RayCounts,
    ) -> (DVec3, Option<FirstHit>) {
        counts.samples += 1;
        match ray {
            Some(ray) => {
                self.integrator
                    .trace_camera_ray(&ray, &self.pixel_sample(x, index), counts)
            }
            None => (DVec3::ZERO, None),
        }
    }
}

fn render_row<C: HitCoords>(
    scene: &Scene,
    aovs: AovSet,
    y: u32,
    counts: &mut RayCounts,
) -> RenderedRow {
    let s = scene.settings;
    let sampler = RowSampler {
        scene,
        integrator: Whitted::<C>::new(scene),
        y,
        lens: scene.camera.aperture() > 0.0,
    };
    let mut row = RenderedRow {
        color: Vec::with_capacity(s.width as usize),
        ..RenderedRow::default()
    };
    if let Some(adaptive) = &s.adaptive {
        let mut order = ProgressiveOrder::new(s.samples);
        for x in 0..s.width {
            order.start(x, y);
            adaptive_pixel(&sampler, adaptive, &mut order, x, counts).push_into(aovs, &mut row);
        }
        return row;
    }
    let weight = 1.0 / f64::from(s.samples);
    // Each ray is made one sample ahead of its trace: its chain of divisions
    // and the square root does not depend on the trace before it, so the
    // processor works it out while that trace runs, instead of waiting for
    // it at the start of every pixel.
    let mut next_ray = sampler.ray(0, 0);
    for x in 0..s.width {
        let mut sum = PixelSum::default();
        for i in 0..s.samples {
            let ray = next_ray;
            let (next_x, next_i) = if i + 1 < s.samples {
                (x, i + 1)
            } else {
                (x + 1, 0)
            };
            if next_x < s.width {
                next_ray = sampler.ray(next_x, next_i);
            }
            sum.add(sampler.trace(ray, x, i, counts));
        }
        sum.push(weight, aovs, &mut row);
    }
    row
}

/// A pixel's samples under adaptive sampling, and how many it took.
struct Taken {
    sum: PixelSum,
    count: u32,
}

impl Taken {
    fn push_into(&self, aovs: AovSet, row: &mut RenderedRow) {
        self.sum.push(1.0 / f64::from(self.count), aovs, row);
    }
}

/// Samples pixel `x` in `order`, `min` at a time, until its samples agree
/// or all are taken.
fn adaptive_pixel<C: HitCoords>(
    sampler: &RowSampler<C>,
    adaptive: &Adaptive,
    order: &mut ProgressiveOrder,
    x: u32,
    counts: &mut RayCounts,
) -> Taken {
    let mut sum = PixelSum::default();
    let (mut clamped, mut squares) = ([0.0; 3], [0.0; 3]);
    let step = adaptive.min.max(1);
    let mut taken = 0;
    loop {
        let mut batch = 0;
        while batch < step
            && let Some(index) = order.next_index()
        {
            let (color, first) = sampler.trace(sampler.ray(x, index), x, index, counts);
            for (c, (s, q)) in color
                .to_array()
                .iter()
                .zip(clamped.iter_mut().zip(squares.iter_mut()))
            {
                // As shown: disagreement in the dark counts as the eye sees it.
                let v = linear_to_srgb(c.clamp(0.0, 1.0));
                *s += v;
                *q += v * v;
            }
            sum.add((color, first));
            batch += 1;
        }
        taken += batch;
        // A short batch has taken the last samples.
        if batch < step || !adaptive.wants_more(taken, clamped, squares) {
            break;
        }
    }
    Taken { sum, count: taken }
}

/// A progress bar that stays hidden until the render has taken a moment.
struct Progress {
    bar: Option<ProgressBar>,
    shown: AtomicBool,
    start: Instant,
}

impl Progress {
    fn new(enabled: bool, rows: u64, done: u64, start: Instant) -> Self {
        let bar = enabled.then(|| {
            let bar = ProgressBar::with_draw_target(Some(rows), ProgressDrawTarget::hidden());
            if let Ok(style) = ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] {percent:>3}% rows, {eta} left",
            ) {
                bar.set_style(style.progress_chars("=> "));
            }
            bar.set_position(done);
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
