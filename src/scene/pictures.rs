//! The decoded pictures a scene's materials read, each counted once
//! however many materials and patterns share it (for the summary).

use crate::material::Material;
use crate::texture::{ImageMap, Paint, Paints, Pattern, PatternKind, Texture};
use std::collections::HashSet;
use std::sync::Arc;

/// How many distinct textures there are, their pixels (level 0) and the
/// bytes they hold in memory, mip levels included.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PictureCounts {
    /// Distinct textures.
    pub textures: u64,
    /// Pixels of their full-size level, summed.
    pub pixels: u64,
    /// Bytes held, all levels ([`Texture::memory`]).
    pub bytes: u64,
}

/// The textures read by `materials`.
pub(super) fn count(materials: &[Material]) -> PictureCounts {
    let mut seen = Seen::default();
    for textures in materials.iter().filter_map(|m| m.textures.as_deref()) {
        let patterns = [
            &textures.color,
            &textures.ambient,
            &textures.diffuse,
            &textures.specular,
            &textures.emission,
            &textures.reflective,
            &textures.transparency,
        ];
        for pattern in patterns.into_iter().flatten() {
            seen.pattern(pattern, 0);
        }
        if let Some(bump) = &textures.bump {
            seen.pattern(&bump.pattern, 0);
        }
        if let Some(normal) = &textures.normal_map {
            seen.map(&normal.map);
        }
    }
    seen.counts
}

/// Nested paints are followed this deep (the scene format bounds nesting
/// well below it).
const MAX_DEPTH: usize = 64;

#[derive(Default)]
struct Seen {
    textures: HashSet<*const Texture>,
    counts: PictureCounts,
}

impl Seen {
    fn texture(&mut self, t: &Arc<Texture>) {
        if self.textures.insert(Arc::as_ptr(t)) {
            let c = &mut self.counts;
            c.textures += 1;
            c.pixels = c
                .pixels
                .saturating_add(u64::from(t.width()) * u64::from(t.height()));
            c.bytes = c.bytes.saturating_add(t.memory() as u64);
        }
    }

    fn map(&mut self, m: &ImageMap) {
        self.texture(&m.texture);
    }

    fn pattern(&mut self, p: &Pattern, depth: usize) {
        if depth > MAX_DEPTH {
            return;
        }
        match &p.kind {
            PatternKind::Field(_) => {}
            PatternKind::Image(m) => self.map(m),
            PatternKind::MetalRough(m) => {
                for map in m.channels.iter().chain(&m.base) {
                    self.map(map);
                }
            }
        }
        let nested: Vec<&Paint> = match &p.paints {
            Paints::Pair(pair) => pair.iter().collect(),
            Paints::Map(entries) => entries.iter().map(|(_, paint)| paint).collect(),
            Paints::Own => Vec::new(),
        };
        for paint in nested {
            if let Paint::Pattern(inner) = paint {
                self.pattern(inner, depth + 1);
            }
        }
    }
}
