//! Patterns and image textures as material inputs: each checked and built.

use super::ast::{self, Number, PaintDef, PatternDef, WeightDef};
use super::checks::{Result, color, fail, positive, vec3};
use super::model_files::Pictures;
use super::parts::transform;
use super::path::Path;
use crate::material::{Bump, Material, NormalMap, Textures, mean_channel};
use crate::math::Rgb;
use crate::models::values;
use crate::texture::{
    Checker, Encoding, FieldKind, Filter, Gradient, Granite, ImageMap, Mapping, Marble, Noise,
    Paint, Paints, Pattern, PatternKind, PatternTransform, Rings, Stripes, Wood, Wrap,
};

/// A material, its patterns and pictures built.
pub(super) fn material(
    def: &ast::MaterialDef,
    path: &Path,
    pictures: &mut Pictures,
) -> Result<Material> {
    let d = Material::default();
    let shininess = match def.shininess {
        None => d.shininess,
        Some(Number(s)) => {
            values::non_negative(s, "shininess").or_else(|m| fail(&path.key("shininess"), m))?
        }
    };
    let ior = match def.ior {
        None => d.ior,
        Some(n) => positive(n, &path.key("ior"), "the index of refraction")?,
    };
    let absorption = match &def.absorption {
        None => d.absorption,
        Some(c) if c.0.iter().any(|v| *v < 0.0) => {
            return fail(
                &path.key("absorption"),
                format!(
                    "absorption is what the inside takes per unit of length: it must not be negative, found {:?}",
                    c.0
                ),
            );
        }
        Some(c) => color(c, &path.key("absorption"))?,
    };
    let mut patterns = Patterns::new(pictures);
    let mut textures = Textures::default();
    let (color, textures_color) = patterns.color_input(&def.color, d.color, &path.key("color"))?;
    textures.color = textures_color;
    let (ambient, p) = patterns.color_input(&def.ambient, d.ambient, &path.key("ambient"))?;
    textures.ambient = p;
    let (diffuse, p) = patterns.color_input(&def.diffuse, d.diffuse, &path.key("diffuse"))?;
    textures.diffuse = p;
    let (specular, p) = patterns.color_input(&def.specular, d.specular, &path.key("specular"))?;
    textures.specular = p;
    let (emission, p) = patterns.color_input(&def.emission, d.emission, &path.key("emission"))?;
    textures.emission = p;
    let (reflective, p) =
        patterns.weight_input(&def.reflective, d.reflective, &path.key("reflective"))?;
    textures.reflective = p;
    let (transparency, p) =
        patterns.weight_input(&def.transparency, d.transparency, &path.key("transparency"))?;
    textures.transparency = p;
    patterns.surface_detail(def, path, &mut textures)?;
    let varies = !textures.is_empty();
    Ok(Material {
        color,
        ambient,
        diffuse,
        specular,
        shininess,
        reflective,
        transparency,
        ior,
        fresnel: def.fresnel.unwrap_or(d.fresnel),
        emission,
        absorption,
        textures: varies.then(|| std::sync::Arc::new(textures)),
        space: None,
    })
}

/// What building patterns needs: the pictures they read, and how deep
/// patterns nest here.
pub(super) struct Patterns<'p, 'c> {
    pub pictures: &'p mut Pictures<'c>,
    depth: usize,
}

impl<'p, 'c> Patterns<'p, 'c> {
    pub fn new(pictures: &'p mut Pictures<'c>) -> Self {
        Patterns { pictures, depth: 0 }
    }

    /// A colour input: its constant (a pattern's mean) and its pattern, if any.
    pub fn color_input(
        &mut self,
        def: &Option<PaintDef>,
        default: Rgb,
        path: &Path,
    ) -> Result<(Rgb, Option<Pattern>)> {
        match def {
            None => Ok((default, None)),
            Some(PaintDef::Color(c)) => Ok((color(c, path)?, None)),
            Some(PaintDef::Pattern(p)) => {
                let pattern = self.pattern(p, path)?;
                Ok((pattern.mean(), Some(pattern)))
            }
        }
    }

    /// A weight input in 0..1: its constant (a pattern's mean) and its pattern.
    pub fn weight_input(
        &mut self,
        def: &Option<WeightDef>,
        default: f64,
        path: &Path,
    ) -> Result<(f64, Option<Pattern>)> {
        match def {
            None => Ok((default, None)),
            Some(WeightDef::Number(v)) => {
                Ok((values::fraction(*v).or_else(|m| fail(path, m))?, None))
            }
            Some(WeightDef::Pattern(p)) => {
                let pattern = self.pattern(p, path)?;
                Ok((mean_channel(pattern.mean()).clamp(0.0, 1.0), Some(pattern)))
            }
        }
    }

    /// The bump and normal map of a material.
    pub fn surface_detail(
        &mut self,
        def: &ast::MaterialDef,
        path: &Path,
        into: &mut Textures,
    ) -> Result<()> {
        if let Some(b) = &def.bump {
            let at = path.key("bump");
            let amount = match b.amount {
                None => 1.0,
                Some(Number(a)) => {
                    values::finite(a, "the bump amount").or_else(|m| fail(&at.key("amount"), m))?
                }
            };
            let PaintDef::Pattern(p) = &b.pattern else {
                return fail(
                    &at.key("pattern"),
                    "a bump needs a pattern (`{ granite: {} }`, ...): a constant has no slope",
                );
            };
            into.bump = Some(Bump {
                amount,
                pattern: self.pattern(p, &at.key("pattern"))?,
            });
        }
        if let Some(n) = &def.normal_map {
            let at = path.key("normal_map");
            let texture = self
                .pictures
                .texture(&n.file, Encoding::Linear, &at.key("file"))?;
            let mut map = ImageMap::new(texture, Mapping::Uv);
            map.filter = filter(n.filter);
            map.wrap = wrap(n.wrap);
            let scale = match n.scale {
                None => 1.0,
                Some(Number(s)) => values::finite(s, "the normal map's scale")
                    .or_else(|m| fail(&at.key("scale"), m))?,
            };
            into.normal_map = Some(NormalMap { map, scale });
        }
        Ok(())
    }

    fn paint(&mut self, def: &PaintDef, path: &Path) -> Result<Paint> {
        match def {
            PaintDef::Color(c) => Ok(Paint::Color(color(c, path)?)),
            PaintDef::Pattern(p) => Ok(Paint::Pattern(Box::new(self.pattern(p, path)?))),
        }
    }

    /// A pattern, with its paints built (nested patterns included).
    pub fn pattern(&mut self, def: &PatternDef, path: &Path) -> Result<Pattern> {
        if self.depth >= crate::limits::MAX_NESTING {
            return fail(
                path,
                format!(
                    "patterns nest more than {} levels deep",
                    crate::limits::MAX_NESTING
                ),
            );
        }
        self.depth += 1;
        let built = self.pattern_here(def, path);
        self.depth -= 1;
        built
    }

    fn pattern_here(&mut self, def: &PatternDef, path: &Path) -> Result<Pattern> {
        let given: Vec<&str> = [
            def.checker.is_some(),
            def.stripes.is_some(),
            def.rings.is_some(),
            def.gradient.is_some(),
            def.noise.is_some(),
            def.marble.is_some(),
            def.wood.is_some(),
            def.granite.is_some(),
            def.image.is_some(),
        ]
        .iter()
        .zip(ast::PATTERN_KINDS)
        .filter(|(given, _)| **given)
        .map(|(_, name)| *name)
        .collect();
        let kind = match given.as_slice() {
            [] => {
                return fail(
                    path,
                    format!(
                        "a pattern needs one of {}",
                        super::error::one_of(ast::PATTERN_KINDS)
                    ),
                );
            }
            [one] => *one,
            [first, second, ..] => {
                return fail(
                    path,
                    format!(
                        "a pattern is one thing, but this one has both `{first}` and `{second}`"
                    ),
                );
            }
        };
        if def.axis.is_some() && kind != "stripes" {
            return fail(
                &path.key("axis"),
                format!("`axis` is for `stripes`, not for `{kind}`"),
            );
        }
        let at = path.key(kind);
        let (kind, paints) = match kind {
            "checker" | "stripes" | "rings" => {
                let list = def
                    .checker
                    .as_ref()
                    .or(def.stripes.as_ref())
                    .or(def.rings.as_ref());
                let paints = self.pair(list.map_or(&[][..], Vec::as_slice), &at)?;
                if def.map.is_some() {
                    return fail(
                        &path.key("map"),
                        format!("`{kind}` takes two paints, not a `map`"),
                    );
                }
                let field = match kind {
                    "checker" => FieldKind::Checker(Checker),
                    "rings" => FieldKind::Rings(Rings),
                    _ => FieldKind::Stripes(Stripes {
                        axis: match def.axis {
                            None | Some(ast::AxisDef::X) => 0,
                            Some(ast::AxisDef::Y) => 1,
                            Some(ast::AxisDef::Z) => 2,
                        },
                    }),
                };
                (PatternKind::Field(field), paints)
            }
            "image" => {
                let Some(image) = &def.image else {
                    unreachable!("the kind was given")
                };
                if def.map.is_some() {
                    return fail(
                        &path.key("map"),
                        "an image has its own colours, not a `map`",
                    );
                }
                let texture =
                    self.pictures
                        .texture(&image.file, Encoding::Srgb, &at.key("file"))?;
                let mapping = match image.mapping {
                    None | Some(ast::MappingDef::Planar) => Mapping::Planar,
                    Some(ast::MappingDef::Spherical) => Mapping::Spherical,
                    Some(ast::MappingDef::Cylindrical) => Mapping::Cylindrical,
                    Some(ast::MappingDef::Uv) => Mapping::Uv,
                };
                let mut map = ImageMap::new(texture, mapping);
                map.filter = filter(image.filter);
                map.wrap = wrap(image.wrap);
                (PatternKind::Image(map), Paints::Own)
            }
            _ => {
                let (field, nested_map) = match kind {
                    "gradient" => {
                        let Some(v) = &def.gradient else {
                            unreachable!("the kind was given")
                        };
                        let direction = vec3(v);
                        if direction == crate::math::DVec3::ZERO {
                            return fail(&at, "the gradient's direction must not be zero");
                        }
                        (FieldKind::Gradient(Gradient { direction }), None)
                    }
                    "noise" => (FieldKind::Noise(Noise), def.noise.as_ref()),
                    "marble" => (FieldKind::Marble(Marble), def.marble.as_ref()),
                    "wood" => (FieldKind::Wood(Wood), def.wood.as_ref()),
                    _ => (FieldKind::Granite(Granite), def.granite.as_ref()),
                };
                let nested = nested_map.and_then(|n| n.map.as_ref());
                let map = match (nested, &def.map) {
                    (Some(_), Some(_)) => {
                        return fail(
                            &path.key("map"),
                            format!("this `{kind}` has a `map` twice: inside it and beside it"),
                        );
                    }
                    (Some(m), None) => Some((m, at.key("map"))),
                    (None, Some(m)) => Some((m, path.key("map"))),
                    (None, None) => None,
                };
                let paints = match map {
                    Some((entries, map_path)) => self.color_map(entries, &map_path)?,
                    // Black to white.
                    None => Paints::Map(vec![
                        (0.0, Paint::Color(Rgb::ZERO)),
                        (1.0, Paint::Color(Rgb::ONE)),
                    ]),
                };
                (PatternKind::Field(field), paints)
            }
        };
        let mut pattern = Pattern::new(kind, paints);
        if let Some(ops) = &def.transform {
            let own = transform(ops, &path.key("transform"))?;
            if !own.is_identity() {
                pattern.transform = Some(Box::new(PatternTransform::new(&own)));
            }
        }
        if let Some(Number(t)) = def.turbulence {
            pattern.turbulence = values::non_negative(t, "turbulence")
                .or_else(|m| fail(&path.key("turbulence"), m))?;
        }
        Ok(pattern)
    }

    fn pair(&mut self, list: &[PaintDef], path: &Path) -> Result<Paints> {
        let [a, b] = list else {
            return fail(
                path,
                format!("expected two paints [A, B], found {}", list.len()),
            );
        };
        let a = self.paint(a, &path.index(0))?;
        let b = self.paint(b, &path.index(1))?;
        Ok(Paints::Pair(Box::new([a, b])))
    }

    fn color_map(&mut self, entries: &[ast::MapEntryDef], path: &Path) -> Result<Paints> {
        if entries.is_empty() {
            return fail(
                path,
                "a colour map needs at least one entry `[value, colour]`",
            );
        }
        let mut map = Vec::with_capacity(entries.len());
        let mut last = f64::NEG_INFINITY;
        for (i, ast::MapEntryDef(Number(at), paint)) in entries.iter().enumerate() {
            let entry = path.index(i);
            let at = values::finite(*at, "a colour map's value").or_else(|m| fail(&entry, m))?;
            if at < last {
                return fail(
                    &entry,
                    format!("a colour map's values must rise, and {at} comes after {last}"),
                );
            }
            last = at;
            map.push((at, self.paint(paint, &entry.index(1))?));
        }
        Ok(Paints::Map(map))
    }
}

fn filter(def: Option<ast::FilterDef>) -> Filter {
    match def {
        None | Some(ast::FilterDef::Bilinear) => Filter::Bilinear,
        Some(ast::FilterDef::Nearest) => Filter::Nearest,
    }
}

fn wrap(def: Option<ast::WrapDef>) -> [Wrap; 2] {
    let w = match def {
        None | Some(ast::WrapDef::Repeat) => Wrap::Repeat,
        Some(ast::WrapDef::Clamp) => Wrap::Clamp,
        Some(ast::WrapDef::Mirror) => Wrap::Mirror,
    };
    [w, w]
}
