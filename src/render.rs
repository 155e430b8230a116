//! Rendering a scene into a frame, rows in parallel on a thread pool of its
//! own (`--threads`).
//!
//! Rows are rendered in parallel with rayon. Each pixel is a pure function of
//! the scene, its coordinates and the sample indices, so the picture is
//! bit-identical for any thread count, and a render resumed from a checkpoint
//! equals one that was never interrupted.
//!
//! A render may make a part of the picture only ([`RenderOptions::window`]):
//! its pixels keep the coordinates they have in the whole picture, so each
//! is the same to the bit as in a render of the whole, and parts put
//! together ([`crate::image::merge`]) make the picture a render in one go
//! makes.

use crate::checkpoint::{Checkpoint, CheckpointError, RenderedRow};
use crate::geometry::SurfaceCoords;
use crate::image::{AovSet, Frame, Window};
use crate::integrator::{FirstHit, RayCounts, Whitted};
use crate::math::{DVec3, Ray, linear_to_srgb};
use crate::sampling::{Adaptive, Dimension, PixelSample, ProgressiveOrder};
use crate::scene::{HitCoords, Scene};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::Write as _;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU32, AtomicU64, Ordering};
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
    /// The settings the fingerprint covers, by name (`--samples`, `16`),
    /// saved with the rows so that a resume with other settings can be told
    /// which one differs.
    pub settings: Vec<(String, String)>,
}

/// What a render tells of its progress, on stderr.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Progress {
    /// Nothing.
    #[default]
    Hidden,
    /// A progress bar, shown once the render has taken a moment, cleared at
    /// its end.
    Bar,
    /// For programs that watch renders (farm managers): a line
    /// `{"frame":F,"done":D,"total":T}` when the render starts, after rows
    /// are finished (at most every quarter of a second), and always when it
    /// ends, finished or interrupted. `D` and `T` count the rows of the
    /// window rendered, `D` those taken from a checkpoint included; `F` is
    /// the number given here. Each line is written whole.
    Json {
        /// The frame's number, repeated in every line.
        frame: u64,
    },
}

/// How to render, beyond what the scene says.
#[derive(Clone, Debug, Default)]
pub struct RenderOptions {
    /// Worker threads; `None` uses every core.
    pub threads: Option<usize>,
    /// What to tell of the render's progress on stderr.
    pub progress: Progress,
    /// The part of the picture to render, in pixels of the whole picture
    /// (`--crop`, `--tile`); `None` renders all of it. Its pixels are those
    /// of a render of the whole, bit for bit, and the frame returned holds
    /// them alone, with the window it covers.
    pub window: Option<Window>,
    /// Which AOVs to record.
    pub aovs: AovSet,
    /// Set (from a Ctrl-C handler, say) to stop the render after the rows in
    /// progress; the rows not rendered stay black.
    pub cancel: Option<Arc<AtomicBool>>,
    /// Set (by a second Ctrl-C) to drop the rows in progress as well, so
    /// that the render returns what is finished without waiting for them.
    pub hurry: Option<Arc<AtomicBool>>,
    /// Save the finished rows periodically, and when the render is stopped.
    /// A render of a window saves the window's rows, and says which window
    /// they are of.
    pub checkpoint: Option<CheckpointOptions>,
    /// Rows finished by an earlier run, which are not rendered again. The
    /// checkpoint must be of the same window as this render (and picture
    /// size and AOVs); a resumed part equals one never interrupted.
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
    /// Rows of the window finished, including those taken from a checkpoint.
    pub rows_done: u32,
    /// Rows of the window in all.
    pub rows_total: u32,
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
    /// The window asked for holds no pixels or reaches past the picture.
    #[error("{0}")]
    Window(String),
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
    let window = match options.window {
        Some(w) => {
            w.check_inside(s.width, s.height)
                .map_err(RenderError::Window)?;
            w
        }
        None => Window::full(s.width, s.height).map_err(RenderError::Window)?,
    };
    let rows: Vec<OnceLock<RenderedRow>> = (0..window.height()).map(|_| OnceLock::new()).collect();
    let mut rows_resumed = 0;
    if let Some(resumed) = &options.resume {
        check_resume(resumed, scene, window, options)?;
        for (y, row) in &resumed.rows {
            // The checkpoint's loader keeps its rows inside its window,
            // which is this one.
            if let Some(slot) = y.checked_sub(window.y0).and_then(|i| rows.get(i as usize))
                && row.color.len() == window.width() as usize
                && slot.set(row.clone()).is_ok()
            {
                rows_resumed += 1;
            }
        }
    }

    let start = Instant::now();
    let job = Job {
        scene,
        options,
        window,
        rows: &rows,
        rays: std::array::from_fn(|_| AtomicU64::new(0)),
        progress: Reporter::new(
            options.progress,
            u64::from(window.height()),
            u64::from(rows_resumed),
            start,
        ),
        last_save: Mutex::new((Instant::now(), Duration::ZERO)),
        save_error: Mutex::new(None),
    };
    // Rows are handed out top to bottom, one at a time, so that the rows
    // finished when a render is stopped are one piece from the top (less
    // the few in progress), which is what `--partial` writes.
    let next_row = AtomicU32::new(window.y0);
    pool.broadcast(|_| {
        loop {
            let y = next_row.fetch_add(1, Ordering::Relaxed);
            if y >= window.y1 {
                break;
            }
            job.row(y);
        }
    });
    job.progress.finish();

    let rows_done = rows.iter().filter(|r| r.get().is_some()).count() as u32;
    let interrupted = rows_done < window.height();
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
        rows_total: window.height(),
        rows_resumed,
        interrupted,
    };
    let frame = assemble(scene, window, options.aovs, rows).ok_or(RenderError::OutOfMemory {
        width: window.width(),
        height: window.height(),
    })?;
    Ok((frame, stats))
}

/// Refuses a checkpoint made for another scene, size, window or set of AOVs.
fn check_resume(
    resumed: &Checkpoint,
    scene: &Scene,
    window: Window,
    options: &RenderOptions,
) -> Result<(), RenderError> {
    let s = scene.settings;
    if let Some(ck) = &options.checkpoint
        && ck.fingerprint != resumed.fingerprint
    {
        let why = match resumed.differing_setting(&ck.settings) {
            Some(setting) => format!("different settings ({setting})"),
            None if resumed.settings.is_empty() => "a different scene or different settings".into(),
            None => "a different scene: the scene file or a file it reads has changed since".into(),
        };
        return Err(RenderError::Mismatch(format!(
            "the checkpoint was made with {why}; render without --resume, or with the scene \
             and options it was made with"
        )));
    }
    if (resumed.width, resumed.height) != (s.width, s.height) || resumed.aovs != options.aovs {
        return Err(RenderError::Mismatch(format!(
            "the checkpoint holds a {}x{} picture (AOVs {:?}), this render is {}x{} (AOVs {:?})",
            resumed.width, resumed.height, resumed.aovs, s.width, s.height, options.aovs
        )));
    }
    if resumed.window != window {
        let part = |w: Window| {
            if w.is_full(s.width, s.height) {
                "the whole picture".to_owned()
            } else {
                format!("{} (--crop {w})", w.describe())
            }
        };
        return Err(RenderError::Mismatch(format!(
            "the checkpoint holds rows of {}, this render is of {}; resume it with the \
             --crop or --tile it was made with",
            part(resumed.window),
            part(window)
        )));
    }
    Ok(())
}

/// The shared state of one render.
struct Job<'a> {
    scene: &'a Scene,
    options: &'a RenderOptions,
    /// The part rendered; `rows` holds its rows from its first.
    window: Window,
    rows: &'a [OnceLock<RenderedRow>],
    rays: [AtomicU64; 6],
    progress: Reporter,
    /// When the last save ended, and how long it took.
    last_save: Mutex<(Instant, Duration)>,
    save_error: Mutex<Option<CheckpointError>>,
}

impl Job<'_> {
    fn row(&self, y: u32) {
        let slot = &self.rows[(y - self.window.y0) as usize];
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
        let columns = (self.window.x0, self.window.x1);
        let hurry = self.options.hurry.as_deref();
        let row = if self.scene.reads_uv() {
            render_row::<SurfaceCoords>(
                self.scene,
                self.options.aovs,
                y,
                columns,
                hurry,
                &mut counts,
            )
        } else {
            render_row::<()>(
                self.scene,
                self.options.aovs,
                y,
                columns,
                hurry,
                &mut counts,
            )
        };
        // A row dropped half-way is left for a resumed render.
        let Some(row) = row else {
            return;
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
        let first = self.window.y0;
        let done = self
            .rows
            .iter()
            .zip(first..)
            .filter_map(|(r, y)| r.get().map(|row| (y, row)));
        Checkpoint::save_with_settings(
            &ck.path,
            ck.fingerprint,
            &ck.settings,
            (s.width, s.height),
            self.window,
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

/// The frame of the window from its finished rows; rows never rendered are
/// black (and have no hit in the AOVs). `None` where the memory for it
/// cannot be had.
fn assemble(
    scene: &Scene,
    window: Window,
    aovs: AovSet,
    rows: Vec<OnceLock<RenderedRow>>,
) -> Option<Frame> {
    let s = scene.settings;
    let w = window.width() as usize;
    let pixels = usize::try_from(window.pixels()).ok()?;
    let mut frame = Frame {
        width: window.width(),
        height: window.height(),
        window,
        display: (s.width, s.height),
        fingerprint: None,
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

/// Renders columns `x0..x1` of row `y`; `None` where `hurry` is set before
/// the row is done (looked at once a pixel: cheap beside its samples).
fn render_row<C: HitCoords>(
    scene: &Scene,
    aovs: AovSet,
    y: u32,
    (x0, x1): (u32, u32),
    hurry: Option<&AtomicBool>,
    counts: &mut RayCounts,
) -> Option<RenderedRow> {
    let hurried = || hurry.is_some_and(|h| h.load(Ordering::Relaxed));
    let s = scene.settings;
    let sampler = RowSampler {
        scene,
        integrator: Whitted::<C>::new(scene),
        y,
        lens: scene.camera.aperture() > 0.0,
    };
    let mut row = RenderedRow {
        color: Vec::with_capacity((x1 - x0) as usize),
        ..RenderedRow::default()
    };
    if let Some(adaptive) = &s.adaptive {
        let mut order = ProgressiveOrder::new(s.samples);
        for x in x0..x1 {
            if hurried() {
                return None;
            }
            order.start(x, y);
            adaptive_pixel(&sampler, adaptive, &mut order, x, counts).push_into(aovs, &mut row);
        }
        return Some(row);
    }
    let weight = 1.0 / f64::from(s.samples);
    // Each ray is made one sample ahead of its trace: its chain of divisions
    // and the square root does not depend on the trace before it, so the
    // processor works it out while that trace runs, instead of waiting for
    // it at the start of every pixel.
    let mut next_ray = sampler.ray(x0, 0);
    for x in x0..x1 {
        if hurried() {
            return None;
        }
        let mut sum = PixelSum::default();
        for i in 0..s.samples {
            let ray = next_ray;
            let (next_x, next_i) = if i + 1 < s.samples {
                (x, i + 1)
            } else {
                (x + 1, 0)
            };
            if next_x < x1 {
                next_ray = sampler.ray(next_x, next_i);
            }
            sum.add(sampler.trace(ray, x, i, counts));
        }
        sum.push(weight, aovs, &mut row);
    }
    Some(row)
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

/// How often at most a JSON progress line is written.
const JSON_INTERVAL: Duration = Duration::from_millis(250);

/// What a render tells of its progress while it runs.
enum Reporter {
    Hidden,
    /// A progress bar that stays hidden until the render has taken a moment.
    Bar {
        bar: ProgressBar,
        shown: AtomicBool,
        start: Instant,
    },
    /// JSON lines, spaced by `JSON_INTERVAL`.
    Json(JsonLines),
}

/// The state of `--progress json`.
struct JsonLines {
    frame: u64,
    total: u64,
    done: AtomicU64,
    /// When the last line was written; held while one is written, so that
    /// the counts written only grow.
    last: Mutex<Instant>,
}

impl JsonLines {
    /// Writes the line of the rows done so far.
    fn write(&self) {
        write_json_line(self.frame, self.done.load(Ordering::Relaxed), self.total);
    }
}

impl Reporter {
    fn new(progress: Progress, rows: u64, done: u64, start: Instant) -> Self {
        match progress {
            Progress::Hidden => Reporter::Hidden,
            Progress::Bar => {
                let bar = ProgressBar::with_draw_target(Some(rows), ProgressDrawTarget::hidden());
                if let Ok(style) = ProgressStyle::with_template(
                    "{elapsed_precise} [{bar:40}] {percent:>3}% rows, {eta} left",
                ) {
                    bar.set_style(style.progress_chars("=> "));
                }
                bar.set_position(done);
                Reporter::Bar {
                    bar,
                    shown: AtomicBool::new(false),
                    start,
                }
            }
            Progress::Json { frame } => {
                write_json_line(frame, done, rows);
                Reporter::Json(JsonLines {
                    frame,
                    total: rows,
                    done: AtomicU64::new(done),
                    last: Mutex::new(Instant::now()),
                })
            }
        }
    }

    fn row_done(&self) {
        match self {
            Reporter::Hidden => {}
            Reporter::Bar { bar, shown, start } => {
                bar.inc(1);
                if start.elapsed() > PROGRESS_DELAY && !shown.swap(true, Ordering::Relaxed) {
                    bar.set_draw_target(ProgressDrawTarget::stderr());
                }
            }
            Reporter::Json(json) => {
                json.done.fetch_add(1, Ordering::Relaxed);
                // A thread that finds another writing leaves the line to it.
                if let Ok(mut last) = json.last.try_lock()
                    && last.elapsed() >= JSON_INTERVAL
                {
                    json.write();
                    *last = Instant::now();
                }
            }
        }
    }

    fn finish(&self) {
        match self {
            Reporter::Hidden => {}
            Reporter::Bar { bar, .. } => bar.finish_and_clear(),
            Reporter::Json(json) => {
                let _writing = json.last.lock();
                json.write();
            }
        }
    }
}

/// A JSON progress line, newline included.
fn json_line(frame: u64, done: u64, total: u64) -> String {
    format!("{{\"frame\":{frame},\"done\":{done},\"total\":{total}}}\n")
}

/// Writes a JSON progress line to stderr in one write under its lock, so
/// that no other output cuts into it; a closed stderr is no error of the
/// render's.
fn write_json_line(frame: u64, done: u64, total: u64) {
    let line = json_line(frame, done, total);
    let _ = std::io::stderr().lock().write_all(line.as_bytes());
}
