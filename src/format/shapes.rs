//! The shape kinds of the scene format: the one table of node keys that are
//! shapes, and for each its syntax (a plain serde type) and how it becomes a
//! [`Primitive`] with an optional placement. A new shape is a type in
//! `geometry/`, a line in its `shape_kinds!` table, and here a definition, a
//! [`ShapeSyntax`] impl and a line in [`node_kinds!`].

use super::ast::{ImportDef, MaterialRef, MeshDef, Number, Numbers, TransformDef, present};
use super::checks::{BuildError, Result, fail, positive, vec3};
use super::model_files::Pictures;
use super::path::Path;
use crate::geometry::{
    Cone, Cuboid, Disk, Plane, Polyhedron, Primitive, RegularSolid, Sphere, Torus,
};
use crate::math::{DVec3, Transform};
use crate::scene::CsgOp;
use serde::Deserialize;
use std::collections::HashMap;

/// A shape as built from its definition: the primitive in its canonical
/// space and, for shapes defined by where they stand (an ellipsoid's centre
/// and radii, a cylinder's axis), the placement that puts it there.
pub(super) struct Placed {
    pub shape: Primitive,
    pub placement: Option<Transform>,
}

impl Placed {
    fn at_origin(shape: Primitive) -> Self {
        Placed {
            shape,
            placement: None,
        }
    }
}

/// How a shape's definition is checked and built; `path` is the path of the
/// shape's key, where errors are placed, and `cache` holds what this load
/// has built already.
pub(super) trait ShapeSyntax {
    fn build(&self, path: &Path, cache: &mut ShapeCache) -> Result<Placed>;
}

/// Shapes built in this load that are costly to build, by the exact bits of
/// their definition: copies of one (aliases in the file, repeated lists) are
/// built once and share their data; and the pictures heightfields read.
pub(super) struct ShapeCache<'c> {
    polyhedra: HashMap<Vec<u64>, Polyhedron>,
    pub pictures: Pictures<'c>,
}

impl<'c> ShapeCache<'c> {
    /// An empty cache for a scene whose pictures are read as `pictures` says.
    pub fn new(pictures: Pictures<'c>) -> Self {
        ShapeCache {
            polyhedra: HashMap::new(),
            pictures,
        }
    }
}

/// Builds the node type and the list of node kinds from the table of shape
/// keys: `field: "key" => Definition`.
macro_rules! node_kinds {
    ($($field:ident: $key:literal => $def:ty,)+) => {
        /// One node of the scene graph: exactly one of the shape keys, `mesh`,
        /// `import`, `group`, `instance` or a set operation (`union`,
        /// `intersection`, `difference`), checked by `build`, and the
        /// optional common keys.
        #[derive(Debug, Default, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct NodeDef {
            // A shape key with nothing after it (`sphere:`) is the shape with
            // all its defaults, not an absent key.
            $(
                #[serde(rename = $key, default, deserialize_with = "present")]
                pub $field: Option<$def>,
            )+
            #[serde(default, deserialize_with = "present")]
            pub mesh: Option<MeshDef>,
            #[serde(default, deserialize_with = "present")]
            pub import: Option<ImportDef>,
            pub group: Option<Vec<NodeDef>>,
            pub instance: Option<String>,
            pub union: Option<Vec<NodeDef>>,
            pub intersection: Option<Vec<NodeDef>>,
            pub difference: Option<Vec<NodeDef>>,
            pub material: Option<MaterialRef>,
            pub transform: Option<Vec<TransformDef>>,
            pub name: Option<String>,
        }

        /// The keys of a node that say what it is, in the order errors list them.
        pub const NODE_KINDS: [&str; [$($key),+].len() + 7] =
            [$($key,)+ "mesh", "import", "group", "instance", "union", "intersection", "difference"];

        impl NodeDef {
            /// The keys of [`NODE_KINDS`] this node has, in that order.
            pub(super) fn kinds_given(&self) -> Vec<&'static str> {
                [
                    $(self.$field.is_some(),)+
                    self.mesh.is_some(),
                    self.import.is_some(),
                    self.group.is_some(),
                    self.instance.is_some(),
                    self.union.is_some(),
                    self.intersection.is_some(),
                    self.difference.is_some(),
                ]
                .iter()
                .zip(NODE_KINDS)
                .filter_map(|(present, key)| present.then_some(key))
                .collect()
            }

            /// The set operation this node is and its operands, if it is one.
            pub(super) fn csg(&self) -> Option<(CsgOp, &[NodeDef])> {
                [
                    (CsgOp::Union, &self.union),
                    (CsgOp::Intersection, &self.intersection),
                    (CsgOp::Difference, &self.difference),
                ]
                .into_iter()
                .find_map(|(op, operands)| operands.as_deref().map(|o| (op, o)))
            }

            /// The shape of the table this node is, built, or `None` if it is
            /// none of them.
            pub(super) fn shape(&self, path: &Path, cache: &mut ShapeCache) -> Option<Result<Placed>> {
                $(
                    if let Some(def) = &self.$field {
                        return Some(def.build(&path.key($key), cache));
                    }
                )+
                None
            }
        }
    };
}

node_kinds! {
    sphere: "sphere" => SphereDef,
    plane: "plane" => PlaneDef,
    cuboid: "box" => BoxDef,
    ellipsoid: "ellipsoid" => EllipsoidDef,
    polyhedron: "polyhedron" => PolyhedronDef,
    cylinder: "cylinder" => CylinderDef,
    cone: "cone" => ConeDef,
    torus: "torus" => TorusDef,
    disk: "disk" => DiskDef,
    heightfield: "heightfield" => HeightfieldDef,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SphereDef {
    pub center: Option<Numbers<3>>,
    pub radius: Option<Number>,
}

impl ShapeSyntax for SphereDef {
    fn build(&self, path: &Path, _cache: &mut ShapeCache) -> Result<Placed> {
        let center = self.center.as_ref().map_or(DVec3::ZERO, vec3);
        let radius = match self.radius {
            None => 1.0,
            Some(r) => positive(r, &path.key("radius"), "the radius")?,
        };
        Ok(Placed::at_origin(Primitive::Sphere(Sphere::new(
            center, radius,
        ))))
    }
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlaneDef {
    pub normal: Option<Numbers<3>>,
    pub point: Option<Numbers<3>>,
    pub equation: Option<Numbers<4>>,
}

impl ShapeSyntax for PlaneDef {
    fn build(&self, path: &Path, _cache: &mut ShapeCache) -> Result<Placed> {
        let plane = match (&self.equation, &self.normal, &self.point) {
            (Some(_), Some(_), _) | (Some(_), _, Some(_)) => {
                return fail(
                    path,
                    "give the plane either `equation` or `normal` and `point`, not both",
                );
            }
            (Some(e), None, None) => {
                let [a, b, c, d] = e.0;
                if a == 0.0 && b == 0.0 && c == 0.0 {
                    return fail(
                        &path.key("equation"),
                        "the plane's normal (A, B, C) must not be zero",
                    );
                }
                Plane::from_equation(a, b, c, d)
            }
            (None, normal, point) => {
                let n = normal.as_ref().map_or(DVec3::Y, vec3);
                if n == DVec3::ZERO {
                    return fail(&path.key("normal"), "the plane's normal must not be zero");
                }
                Plane::through(point.as_ref().map_or(DVec3::ZERO, vec3), n)
            }
        };
        Ok(Placed::at_origin(Primitive::Plane(plane)))
    }
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxDef {
    pub min: Option<Numbers<3>>,
    pub max: Option<Numbers<3>>,
}

impl ShapeSyntax for BoxDef {
    fn build(&self, path: &Path, _cache: &mut ShapeCache) -> Result<Placed> {
        let min = self.min.as_ref().map_or(-DVec3::ONE, vec3);
        let max = self.max.as_ref().map_or(DVec3::ONE, vec3);
        if !min.cmplt(max).all() {
            return fail(
                path,
                format!(
                    "the box is empty: min {:?} must be below max {:?} on every axis",
                    min.to_array(),
                    max.to_array()
                ),
            );
        }
        Ok(Placed::at_origin(Primitive::Cuboid(Cuboid::new(min, max))))
    }
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EllipsoidDef {
    pub center: Option<Numbers<3>>,
    pub radii: Option<Numbers<3>>,
}

impl ShapeSyntax for EllipsoidDef {
    /// The unit sphere, stretched and moved (seed §3.4.4).
    fn build(&self, path: &Path, _cache: &mut ShapeCache) -> Result<Placed> {
        let center = self.center.as_ref().map_or(DVec3::ZERO, vec3);
        let radii = self.radii.as_ref().map_or(DVec3::ONE, vec3);
        if radii.min_element() <= 0.0 {
            return fail(
                &path.key("radii"),
                format!("the radii must be positive, found {:?}", radii.to_array()),
            );
        }
        let scale = Transform::scaling(radii)
            .map_err(|e| BuildError::invalid(&path.key("radii"), e.to_string()))?;
        Ok(Placed {
            shape: Primitive::Sphere(Sphere::new(DVec3::ZERO, 1.0)),
            placement: Some(scale.then(&Transform::translation(center))),
        })
    }
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolyhedronDef {
    pub planes: Option<Vec<Numbers<4>>>,
    pub regular: Option<RegularDef>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RegularDef {
    Tetrahedron,
    Cube,
    Octahedron,
    Dodecahedron,
    Icosahedron,
}

impl ShapeSyntax for PolyhedronDef {
    fn build(&self, path: &Path, cache: &mut ShapeCache) -> Result<Placed> {
        let solid = match (&self.planes, self.regular) {
            (Some(_), Some(_)) => {
                return fail(
                    path,
                    "give the polyhedron either `planes` or `regular`, not both",
                );
            }
            (None, None) => return fail(path, "a polyhedron needs `planes` or `regular`"),
            (None, Some(r)) => Polyhedron::regular(match r {
                RegularDef::Tetrahedron => RegularSolid::Tetrahedron,
                RegularDef::Cube => RegularSolid::Cube,
                RegularDef::Octahedron => RegularSolid::Octahedron,
                RegularDef::Dodecahedron => RegularSolid::Dodecahedron,
                RegularDef::Icosahedron => RegularSolid::Icosahedron,
            }),
            (Some(planes), None) => {
                let raw: Vec<[f64; 4]> = planes.iter().map(|p| p.0).collect();
                let key: Vec<u64> = raw.iter().flatten().map(|v| v.to_bits()).collect();
                if let Some(built) = cache.polyhedra.get(&key) {
                    return Ok(Placed::at_origin(Primitive::Polyhedron(built.clone())));
                }
                let built = Polyhedron::from_planes(&raw).map_err(|e| {
                    let planes = path.key("planes");
                    match e {
                        crate::geometry::PolyhedronError::ZeroNormal(i) => {
                            BuildError::invalid(&planes.index(i), e.to_string())
                        }
                        _ => BuildError::invalid(&planes, e.to_string()),
                    }
                })?;
                cache.polyhedra.insert(key, built.clone());
                built
            }
        };
        Ok(Placed::at_origin(Primitive::Polyhedron(solid)))
    }
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CylinderDef {
    pub base: Option<Numbers<3>>,
    pub apex: Option<Numbers<3>>,
    pub radius: Option<Number>,
    pub open: Option<bool>,
}

impl ShapeSyntax for CylinderDef {
    /// The canonical cone with equal radii, placed along its axis.
    fn build(&self, path: &Path, _cache: &mut ShapeCache) -> Result<Placed> {
        let radius = match self.radius {
            None => 1.0,
            Some(r) => positive(r, &path.key("radius"), "the radius")?,
        };
        let placement = axis(self.base.as_ref(), self.apex.as_ref(), path)?;
        Ok(Placed {
            shape: Primitive::Cone(Cone::new(radius, radius, !self.open.unwrap_or(false))),
            placement: Some(placement),
        })
    }
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConeDef {
    pub base: Option<Numbers<3>>,
    pub base_radius: Option<Number>,
    pub apex: Option<Numbers<3>>,
    pub apex_radius: Option<Number>,
    pub open: Option<bool>,
}

impl ShapeSyntax for ConeDef {
    /// A cone (or a cut cone): radii at base and apex, at least one positive.
    fn build(&self, path: &Path, _cache: &mut ShapeCache) -> Result<Placed> {
        let radius = |r: Option<Number>, default: f64, key: &str| -> Result<f64> {
            let v = r.map_or(default, |n| n.0);
            if v < 0.0 {
                return fail(
                    &path.key(key),
                    format!("a radius must not be negative, found {v}"),
                );
            }
            Ok(v)
        };
        let (r0, r1) = (
            radius(self.base_radius, 1.0, "base_radius")?,
            radius(self.apex_radius, 0.0, "apex_radius")?,
        );
        if r0 == 0.0 && r1 == 0.0 {
            return fail(
                path,
                "a cone needs a radius above 0 at its base or its apex",
            );
        }
        let placement = axis(self.base.as_ref(), self.apex.as_ref(), path)?;
        Ok(Placed {
            shape: Primitive::Cone(Cone::new(r0, r1, !self.open.unwrap_or(false))),
            placement: Some(placement),
        })
    }
}

/// The placement of a cone's axis from `base` (default the origin) to `apex`
/// (default one unit up).
fn axis(base: Option<&Numbers<3>>, apex: Option<&Numbers<3>>, path: &Path) -> Result<Transform> {
    let base = base.map_or(DVec3::ZERO, vec3);
    let apex = apex.map_or(DVec3::Y, vec3);
    if !(apex - base).is_finite() {
        return fail(
            &path.key("apex"),
            "the base and the apex are too far apart: their distance overflows the range of numbers",
        );
    }
    Cone::between(base, apex)
        .ok_or_else(|| BuildError::invalid(&path.key("apex"), "the apex must differ from the base"))
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TorusDef {
    pub major_radius: Option<Number>,
    pub minor_radius: Option<Number>,
}

impl ShapeSyntax for TorusDef {
    /// A torus around the y axis, as POV-Ray's, but only the ring kind: a
    /// tube that reached the axis (POV-Ray's spindle torus) would cross
    /// itself there, with an inside that no simple rule describes.
    fn build(&self, path: &Path, _cache: &mut ShapeCache) -> Result<Placed> {
        let major_path = path.key("major_radius");
        let minor_path = path.key("minor_radius");
        let major = match self.major_radius {
            None => 1.0,
            Some(r) => positive(r, &major_path, "the major radius")?,
        };
        let minor = match self.minor_radius {
            None => 0.25,
            Some(r) => positive(r, &minor_path, "the minor radius")?,
        };
        if minor >= major {
            // At the key given: the default of the other cannot be wrong.
            let at = if self.minor_radius.is_some() {
                &minor_path
            } else {
                &major_path
            };
            return fail(
                at,
                format!(
                    "the minor radius ({minor}) must be below the major radius ({major}): a tube \
                     that reaches the axis (a spindle torus) is not supported"
                ),
            );
        }
        if !(major + minor).is_finite() {
            return fail(
                &major_path,
                "the torus is too large: its outer radius overflows the range of numbers",
            );
        }
        Ok(Placed::at_origin(Primitive::Torus(Torus::new(
            major, minor,
        ))))
    }
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiskDef {
    pub center: Option<Numbers<3>>,
    pub normal: Option<Numbers<3>>,
    pub radius: Option<Number>,
    pub inner_radius: Option<Number>,
}

impl ShapeSyntax for DiskDef {
    /// A disk facing up is stored where it stands; one facing another way
    /// is the same disk at the origin, turned and moved by its placement.
    fn build(&self, path: &Path, _cache: &mut ShapeCache) -> Result<Placed> {
        let radius = match self.radius {
            None => 1.0,
            Some(r) => positive(r, &path.key("radius"), "the radius")?,
        };
        let inner = self.inner_radius.map_or(0.0, |r| r.0);
        if !(0.0..radius).contains(&inner) {
            return fail(
                &path.key("inner_radius"),
                format!(
                    "the inner radius must be at least 0 and below the radius ({radius}), \
                     found {inner}"
                ),
            );
        }
        let center = self.center.as_ref().map_or(DVec3::ZERO, vec3);
        let normal = self.normal.as_ref().map_or(DVec3::Y, vec3);
        if normal == DVec3::ZERO {
            return fail(&path.key("normal"), "the disk's normal must not be zero");
        }
        Ok(match Disk::facing(normal) {
            None => Placed::at_origin(Primitive::Disk(Disk::new(center, radius, inner))),
            Some(turn) => Placed {
                shape: Primitive::Disk(Disk::new(DVec3::ZERO, radius, inner)),
                placement: Some(turn.then(&Transform::translation(center))),
            },
        })
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeightfieldDef {
    pub file: String,
}

impl ShapeSyntax for HeightfieldDef {
    /// The picture's heights over the unit square, read once per load
    /// however often the file is named.
    fn build(&self, path: &Path, cache: &mut ShapeCache) -> Result<Placed> {
        let field = cache.pictures.heightfield(&self.file, &path.key("file"))?;
        Ok(Placed::at_origin(Primitive::Heightfield(field)))
    }
}
