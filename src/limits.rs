//! Bounds on what a scene may ask for, so that a hostile or mistaken file cannot
//! exhaust memory or time. Each is generous for real work and can be raised from
//! the command line by a user who means it; an error names the limit and its flag.

use crate::scene::{RenderSettings, SceneSummary};

/// The limits in force while loading and rendering.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// The most pixels a picture may have (`--max-pixels`); each costs 12 to
    /// 40 bytes of memory during the render.
    pub max_pixels: u64,
    /// The most samples per pixel (`--max-samples`).
    pub max_samples: u32,
    /// The largest scene file read, in bytes (`--max-scene-size`).
    pub max_scene_bytes: u64,
    /// How many times more values a file may stand for, once its YAML aliases
    /// are expanded, than it stores (`--max-alias-expansion`; at least a million
    /// values are always allowed).
    pub max_alias_expansion: u64,
    /// The most shapes a scene may draw, counting every copy that instancing
    /// makes (`--max-shapes`). Instances share their geometry, so memory is not
    /// the concern: copies that overlap all make every ray pass through all of
    /// them, and a tree of instances can double at every level.
    pub max_shapes: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_pixels: 1 << 26,
            max_samples: 4096,
            max_scene_bytes: 1 << 30,
            max_alias_expansion: 8,
            max_shapes: 100_000_000,
        }
    }
}

/// The largest width or height of a picture, whatever the limits.
pub const MAX_IMAGE_SIDE: u32 = 65_536;

/// The deepest recursion a ray may take, whatever the limits.
pub const MAX_DEPTH: u32 = 1_000;

impl Limits {
    /// Checks image settings against the limits; the message names the flag
    /// that raises the limit.
    pub fn check(&self, s: &RenderSettings) -> Result<(), String> {
        self.check_pixels(s.width, s.height)?;
        self.check_samples(s.samples)
    }

    /// Checks how many shapes a compiled scene draws.
    pub fn check_scene(&self, summary: &SceneSummary) -> Result<(), String> {
        let drawn = summary
            .shapes
            .values()
            .fold(0u64, |a, n| a.saturating_add(*n));
        if drawn > self.max_shapes {
            return Err(format!(
                "the scene draws {} shapes once its instances are expanded, more than the limit \
                 of {} (raise it with --max-shapes)",
                if drawn == u64::MAX {
                    "over 18446744073709551615".to_owned()
                } else {
                    drawn.to_string()
                },
                self.max_shapes
            ));
        }
        Ok(())
    }

    /// Checks the size of a picture.
    pub fn check_pixels(&self, width: u32, height: u32) -> Result<(), String> {
        let pixels = u64::from(width) * u64::from(height);
        if pixels > self.max_pixels {
            return Err(format!(
                "a {width}x{height} picture has {pixels} pixels, more than the limit of {} \
                 (raise it with --max-pixels)",
                self.max_pixels
            ));
        }
        Ok(())
    }

    /// Checks the samples per pixel.
    pub fn check_samples(&self, samples: u32) -> Result<(), String> {
        if samples > self.max_samples {
            return Err(format!(
                "{samples} samples per pixel are more than the limit of {} (raise it with --max-samples)",
                self.max_samples
            ));
        }
        Ok(())
    }
}
