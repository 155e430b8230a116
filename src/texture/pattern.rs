//! A pattern: a field or an image, placed by its own transform, read
//! through its paints.

use super::noise::{OCTAVES, turbulence_vector};
use super::{FieldKind, ImageMap, MetalRough, PatternTransform, Probe};
use crate::math::Rgb;

/// A material input that varies over the surface.
#[derive(Clone, Debug)]
pub struct Pattern {
    /// What gives the pattern its values.
    pub kind: PatternKind,
    /// Where the pattern's own `transform` places it (`None` for none).
    pub transform: Option<Box<PatternTransform>>,
    /// How far the point is pushed by turbulence before the pattern is
    /// read (0: not at all).
    pub turbulence: f64,
    /// What the field's values become; an image has its own colours.
    pub paints: Paints,
}

/// What gives a pattern its values.
#[derive(Clone, Debug)]
pub enum PatternKind {
    /// A procedural field, read through the paints.
    Field(FieldKind),
    /// An image texture.
    Image(ImageMap),
    /// A Phong input of a glTF metallic-roughness material, per texel.
    MetalRough(MetalRough),
}

/// How a field's values become colours.
#[derive(Clone, Debug)]
pub enum Paints {
    /// The first where the field is 0, the second where it is 1, blended between.
    Pair(Box<[Paint; 2]>),
    /// A colour map: entries by rising value, linear between entries and
    /// clamped at the ends.
    Map(Vec<(f64, Paint)>),
    /// The pattern's own colours (an image).
    Own,
}

/// A colour, or a pattern giving one.
#[derive(Clone, Debug)]
pub enum Paint {
    /// A constant colour.
    Color(Rgb),
    /// A nested pattern, evaluated in the space of the pattern that holds it.
    Pattern(Box<Pattern>),
}

impl Paint {
    #[inline]
    fn at(&self, probe: &Probe) -> Rgb {
        match self {
            Paint::Color(c) => *c,
            Paint::Pattern(p) => p.color(probe),
        }
    }

    fn mean(&self) -> Rgb {
        match self {
            Paint::Color(c) => *c,
            Paint::Pattern(p) => p.mean(),
        }
    }
}

impl Pattern {
    /// A pattern with no transform and no turbulence.
    #[must_use]
    pub fn new(kind: PatternKind, paints: Paints) -> Pattern {
        Pattern {
            kind,
            transform: None,
            turbulence: 0.0,
            paints,
        }
    }

    /// The colour at `probe` (given in the space the pattern's transform
    /// starts from).
    #[must_use]
    pub fn color(&self, probe: &Probe) -> Rgb {
        let mut probe = match &self.transform {
            Some(t) => probe.moved(t),
            None => *probe,
        };
        if self.turbulence > 0.0 {
            probe.point +=
                self.turbulence * turbulence_vector(probe.point, OCTAVES, 2.0 * probe.radius);
        }
        let value = match &self.kind {
            PatternKind::Image(image) => return image.color(&probe),
            PatternKind::MetalRough(pbr) => return pbr.color(&probe),
            PatternKind::Field(FieldKind::Gradient(g)) if matches!(self.paints, Paints::Map(_)) => {
                return self.gradient_through_map(g.direction, &probe);
            }
            PatternKind::Field(field) => field.value(probe.point, probe.half_widths()),
        };
        self.paint(value, &probe)
    }

    /// A gradient read through its colour map, filtered after the map (its
    /// mean value would paint the middle of the map where the ramp jumps
    /// back, a line of the wrong colour): the mean of a few colours across
    /// the footprint, or of the whole map once the footprint spans a period.
    fn gradient_through_map(&self, direction: crate::math::DVec3, probe: &Probe) -> Rgb {
        const ACROSS: usize = 4;
        let at = probe.point.dot(direction);
        let half = probe.half_widths().dot(direction.abs());
        let frac = |v: f64| v - crate::math::floor(v);
        if half == 0.0 || !half.is_finite() {
            return self.paint(frac(at), probe);
        }
        let (from, step, n) = if 2.0 * half >= 1.0 {
            (0.0, 1.0 / (4 * ACROSS) as f64, 4 * ACROSS)
        } else {
            (at - half, 2.0 * half / ACROSS as f64, ACROSS)
        };
        let sum: Rgb = (0..n)
            .map(|k| self.paint(frac(from + (k as f64 + 0.5) * step), probe))
            .sum();
        sum / n as f64
    }

    /// The paints blended for the field's `value`.
    fn paint(&self, value: f64, probe: &Probe) -> Rgb {
        match &self.paints {
            Paints::Pair(pair) => blend(&pair[0], &pair[1], value, probe),
            Paints::Map(entries) => {
                let value = if value.is_nan() { 0.0 } else { value };
                let after = entries.partition_point(|(at, _)| *at <= value);
                match (after.checked_sub(1), entries.get(after)) {
                    (None, Some((_, first))) => first.at(probe),
                    (Some(i), None) => entries[i].1.at(probe),
                    (Some(i), Some((hi, high))) => {
                        let (lo, low) = &entries[i];
                        let share = if hi > lo {
                            (value - lo) / (hi - lo)
                        } else {
                            1.0
                        };
                        blend(low, high, share, probe)
                    }
                    (None, None) => Rgb::ZERO,
                }
            }
            Paints::Own => Rgb::ZERO,
        }
    }

    /// A colour that stands for the whole pattern where no point is known
    /// (the mean of its paints, or of its image).
    #[must_use]
    pub fn mean(&self) -> Rgb {
        match (&self.kind, &self.paints) {
            (PatternKind::Image(image), _) => image.mean(),
            (PatternKind::MetalRough(pbr), _) => pbr.mean(),
            (_, Paints::Pair(pair)) => 0.5 * (pair[0].mean() + pair[1].mean()),
            (_, Paints::Map(entries)) if !entries.is_empty() => {
                entries.iter().map(|(_, p)| p.mean()).sum::<Rgb>() / entries.len() as f64
            }
            _ => Rgb::ZERO,
        }
    }

    /// Whether the pattern reads the surface's texture coordinates somewhere
    /// (rather than only the point in space).
    #[must_use]
    pub fn reads_uv(&self) -> bool {
        self.any(&|p| match &p.kind {
            PatternKind::Image(i) => i.mapping.reads_uv(),
            PatternKind::MetalRough(pbr) => pbr.reads_uv(),
            PatternKind::Field(_) => false,
        })
    }

    /// Whether the pattern reads the point in space somewhere (and so
    /// depends on the space it is evaluated in).
    #[must_use]
    pub fn reads_space(&self) -> bool {
        self.any(&|p| match &p.kind {
            PatternKind::Field(_) => true,
            PatternKind::Image(i) => !i.mapping.reads_uv(),
            PatternKind::MetalRough(pbr) => pbr.reads_space(),
        })
    }

    fn any(&self, test: &impl Fn(&Pattern) -> bool) -> bool {
        if test(self) {
            return true;
        }
        let nested = |paint: &Paint| matches!(paint, Paint::Pattern(p) if p.any(test));
        match &self.paints {
            Paints::Pair(pair) => pair.iter().any(nested),
            Paints::Map(entries) => entries.iter().any(|(_, p)| nested(p)),
            Paints::Own => false,
        }
    }
}

/// `a` and `b` mixed by `share` of `b`, evaluating only what is needed.
#[inline]
fn blend(a: &Paint, b: &Paint, share: f64, probe: &Probe) -> Rgb {
    if share <= 0.0 || share.is_nan() {
        a.at(probe)
    } else if share >= 1.0 {
        b.at(probe)
    } else {
        (1.0 - share) * a.at(probe) + share * b.at(probe)
    }
}
