//! Writes the POV-Ray 3.7 twin of a strahl scene: the same shapes, materials,
//! lights and camera in POV-Ray's scene language, for side-by-side benchmarks.
//!
//! Run with `cargo run --release --example pov_twin -- SCENE.yaml OUT.pov`.
//!
//! The mapping (measured against POV-Ray 3.7 on hand-made test scenes):
//! - POV-Ray is left-handed: every world-space z is mirrored (the matrix
//!   `diag(1, 1, -1)` is applied after each object's world transform), which
//!   gives the same picture.
//! - The camera's `angle` is horizontal in POV-Ray: `2 atan(tan(fov / 2) * aspect)`.
//! - `max_trace_level` counts the camera ray: it is `max_depth + 1`.
//! - POV-Ray scales a surface's ambient and diffuse terms by `1 - transmit`, so
//!   a material with transparency T writes `ambient / (1 - T)`, `diffuse / (1 - T)`.
//!   The phong highlight is not scaled. Transmitted light is not tinted in
//!   either renderer.
//! - POV-Ray filters shadow rays once per surface crossing, strahl once per
//!   object: shadows of partly transparent objects differ. A fully clear one
//!   (T = 1) lets all the light through in POV-Ray (`transmit` is not
//!   tinted) but `color` of it in strahl: only a white one casts no shadow
//!   in either.
//! - A light has one colour in POV-Ray; lights whose diffuse and specular
//!   colours differ are written with the diffuse colour, and reported.
//! - A spot light is POV-Ray's `spotlight` with the same `radius`, `falloff`
//!   (half-angles) and `tightness`: the same profile, smooth step times
//!   cos^tightness. A fade is `fade_distance` and `fade_power`.
//! - An area light is written with `area_illumination on`, so that POV-Ray
//!   lights (diffuse, phong and fade) from every grid point as strahl does
//!   from every cell; without it POV-Ray lights from the centre alone. POV-Ray
//!   then scales the sum by the share of the grid the point sees, where
//!   strahl lets each cell's shadow ray decide for that cell: penumbrae, and
//!   shading where a light is partly below a surface's horizon (a sphere's
//!   terminator), differ. Jittered area lights differ pixel by pixel
//!   (POV-Ray's jitter is random), and are reported.
//! - Fog is POV-Ray's constant fog (`fog_type 1`). Neither renderer fogs
//!   shadow rays, nor rays inside a solid; so the camera must be outside
//!   every solid (above a floor plane, whose inside is below it).
//! - Polyhedra become CSG intersections of planes with an explicit
//!   `bounded_by` box, so POV-Ray can cull them.
//! - A checker or gradient colour pattern becomes the POV-Ray pigment of that
//!   name (their definitions agree), in the shape's own space (POV-Ray
//!   transforms a texture with its object); a material that sets one should
//!   be set on the shape's node. Other patterns are written as their mean.
//! - A heightfield is written as the mesh strahl draws it, so both
//!   renderers draw the same triangles, whatever POV-Ray's `height_field`
//!   would make of the picture.

use std::fmt::Write as _;
use std::path::Path;
use strahl::geometry::Primitive;
use strahl::math::{DMat4, DVec3, Rgb, Transform};
use strahl::scene::{CsgOp, NodeContent, SceneGraph};
use strahl::texture::{FieldKind, Paint, Paints, Pattern, PatternKind};
use strahl::{LightKind, Material, MaterialId, Node, Projection};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let [_, scene, out] = args.as_slice() else {
        return Err("usage: pov_twin SCENE.yaml OUT.pov".into());
    };
    let graph = strahl::format::load(Path::new(scene)).map_err(|e| e.to_string())?;
    let mut twin = Twin::new(&graph);
    twin.header();
    for node in &graph.objects {
        twin.node(node, &Transform::IDENTITY, None);
    }
    for warning in &twin.warnings {
        eprintln!("pov_twin: {warning}");
    }
    std::fs::write(out, twin.out)?;
    Ok(())
}

struct Twin<'g> {
    graph: &'g SceneGraph,
    out: String,
    warnings: Vec<String>,
    /// How many CSG nodes the shapes being written are inside.
    csg_depth: usize,
}

/// A world-space point or direction mirrored into POV-Ray's left-handed space.
fn mirror(v: DVec3) -> DVec3 {
    DVec3::new(v.x, v.y, -v.z)
}

fn vec(v: DVec3) -> String {
    format!("<{}, {}, {}>", v.x, v.y, v.z)
}

fn rgb(c: Rgb) -> String {
    format!("rgb <{}, {}, {}>", c.x, c.y, c.z)
}

/// POV-Ray's `matrix` keyword for `mirror * world_from_object`: twelve values,
/// the columns of the linear part and then the translation.
fn pov_matrix(world: &Transform) -> String {
    let m: DMat4 = DMat4::from_scale(DVec3::new(1.0, 1.0, -1.0)) * *world.matrix();
    let c = |v: glam::DVec4| format!("{}, {}, {}", v.x, v.y, v.z);
    format!(
        "matrix <{}, {}, {}, {}>",
        c(m.x_axis),
        c(m.y_axis),
        c(m.z_axis),
        c(m.w_axis)
    )
}

impl<'g> Twin<'g> {
    fn new(graph: &'g SceneGraph) -> Self {
        Twin {
            csg_depth: 0,
            graph,
            out: String::new(),
            warnings: Vec::new(),
        }
    }

    fn header(&mut self) {
        let g = self.graph;
        let s = g.settings;
        let aspect = f64::from(s.width) / f64::from(s.height);
        let cam = &g.camera;
        let out = &mut self.out;
        let _ = writeln!(
            out,
            "// POV-Ray twin written by strahl's bench/pov_twin.rs\n#version 3.7;"
        );
        let _ = writeln!(
            out,
            "global_settings {{ assumed_gamma 1.0 ambient_light {} max_trace_level {} }}",
            rgb(g.ambient),
            s.max_depth + 1
        );
        let _ = writeln!(out, "background {{ color {} }}", rgb(g.background));
        let location = mirror(cam.position());
        let look_at = mirror(cam.position() + cam.forward());
        let sky = mirror(cam.up());
        match cam.projection() {
            Projection::Perspective { fov_y } => {
                let angle = 2.0 * ((0.5 * fov_y).tan() * aspect).atan();
                let _ = writeln!(
                    out,
                    "camera {{ perspective location {} sky {} right x*{aspect} up y angle {} look_at {} }}",
                    vec(location),
                    vec(sky),
                    angle.to_degrees(),
                    vec(look_at)
                );
            }
            Projection::Orthographic { view_height } => {
                let _ = writeln!(
                    out,
                    "camera {{ orthographic location {} sky {} right x*{} up y*{view_height} look_at {} }}",
                    vec(location),
                    vec(sky),
                    view_height * aspect,
                    vec(look_at)
                );
            }
            Projection::Fisheye { fov } => {
                self.warnings.push(
                    "POV-Ray's fisheye spans its angle across the image's width; strahl's across \
                     the shorter side"
                        .into(),
                );
                let _ = writeln!(
                    out,
                    "camera {{ fisheye location {} sky {} right x*{aspect} up y angle {} look_at {} }}",
                    vec(location),
                    vec(sky),
                    fov.to_degrees(),
                    vec(look_at)
                );
            }
            Projection::Equirectangular => {
                let _ = writeln!(
                    out,
                    "camera {{ spherical location {} sky {} right x*{aspect} up y angle 360 180 look_at {} }}",
                    vec(location),
                    vec(sky),
                    vec(look_at)
                );
            }
        }
        if cam.aperture() > 0.0 {
            let _ = writeln!(
                out,
                "// focal blur: camera {{ aperture {} focal_point ... }} is not written",
                cam.aperture()
            );
            self.warnings
                .push("the camera's lens is not written: POV-Ray's focal blur is random".into());
        }
        if let Some(fog) = &g.fog {
            let _ = writeln!(
                out,
                "fog {{ fog_type 1 distance {} color {} }}",
                fog.distance,
                rgb(fog.color)
            );
        }
        for light in &g.lights {
            if light.diffuse != light.specular {
                self.warnings.push(format!(
                    "a light has diffuse {:?} and specular {:?}; POV-Ray gets the diffuse colour",
                    light.diffuse, light.specular
                ));
            }
            let color = rgb(light.diffuse);
            let fade = light.fade.map_or(String::new(), |f| {
                format!(" fade_distance {} fade_power {}", f.distance, f.power)
            });
            match light.kind {
                LightKind::Point { position } => {
                    let _ = writeln!(
                        self.out,
                        "light_source {{ {} color {color}{fade} }}",
                        vec(mirror(position))
                    );
                }
                LightKind::Spot(spot) => {
                    let _ = writeln!(
                        self.out,
                        "light_source {{ {} color {color} spotlight point_at {} radius {} falloff {} tightness {}{fade} }}",
                        vec(mirror(spot.position)),
                        vec(mirror(spot.position + spot.axis)),
                        spot.cos_radius.acos().to_degrees(),
                        spot.cos_falloff.acos().to_degrees(),
                        spot.tightness
                    );
                }
                LightKind::Area(area) => {
                    // POV-Ray's grid includes the ends of its axes: shortened
                    // by one cell, its points are this format's cell centres.
                    let [n, m] = area.cells;
                    let u = area.u * (f64::from(n - 1) / f64::from(n));
                    let v = area.v * (f64::from(m - 1) / f64::from(m));
                    let jitter = if area.jitter {
                        self.warnings.push(
                            "POV-Ray's area-light jitter is random: soft shadows differ pixel by pixel"
                                .into(),
                        );
                        " jitter"
                    } else {
                        ""
                    };
                    let _ = writeln!(
                        self.out,
                        "light_source {{ {} color {color} area_light {}, {}, {n}, {m}{jitter} area_illumination on{fade} }}",
                        vec(mirror(area.position)),
                        vec(mirror(u)),
                        vec(mirror(v))
                    );
                }
                LightKind::Directional { direction } => {
                    let from = mirror(-direction * 1e6);
                    let _ = writeln!(
                        self.out,
                        "light_source {{ {} color {color} parallel point_at <0, 0, 0> }}",
                        vec(from)
                    );
                }
            }
        }
        let materials = g.materials.clone();
        // `T` is the surface alone, for the operands of CSG: POV-Ray keeps
        // a stack of the interiors a ray is in, and an operand's own would
        // be pushed again where the ray leaves the result through another
        // operand. The CSG object takes the interior (`M`).
        for (i, m) in materials.iter().enumerate() {
            let (texture, interior) = self.texture(m);
            let _ = writeln!(self.out, "#declare T{i} = {texture}");
            let _ = writeln!(
                self.out,
                "#declare M{i} = material {{ texture {{ T{i} }} {interior} }}"
            );
        }
    }

    /// The material's texture and interior (empty if it is opaque).
    fn texture(&mut self, m: &Material) -> (String, String) {
        let t = m.transparency;
        let keep = 1.0 - t;
        let scalar = |c: Rgb| c.x == c.y && c.y == c.z;
        if t >= 1.0 && (m.ambient.max_element() > 0.0 || m.diffuse.max_element() > 0.0) {
            self.warnings.push(
                "a fully transparent material has ambient or diffuse light, which POV-Ray drops"
                    .into(),
            );
        }
        if !scalar(m.diffuse) || !scalar(m.specular) {
            self.warnings.push(
                "POV-Ray takes one number for diffuse and phong: using the first channel".into(),
            );
        }
        // POV-Ray's fresnel reflection with energy conservation weighs the
        // reflected ray by reflective * R and the transmitted by
        // 1 - reflective * R: strahl's rule when reflective is 1.
        let fresnel = m.fresnel && m.reflective > 0.0 && t > 0.0;
        if fresnel && m.reflective < 1.0 {
            self.warnings.push(
                "with fresnel and reflective below 1, POV-Ray lets more light through".into(),
            );
        }
        let (ambient, diffuse) = if keep > 0.0 {
            (m.ambient / keep, m.diffuse.x / keep)
        } else {
            (Rgb::ZERO, 0.0)
        };
        let c = m.color;
        let pigment = match m.textures.as_deref() {
            Some(textures) => {
                if textures.varies_besides_color() {
                    self.warnings.push(
                        "only a colour pattern is written; other varying inputs take their mean"
                            .into(),
                    );
                }
                match &textures.color {
                    Some(p) => self.pigment(p, t),
                    None => format!("rgbt <{}, {}, {}, {t}>", c.x, c.y, c.z),
                }
            }
            None => format!("rgbt <{}, {}, {}, {t}>", c.x, c.y, c.z),
        };
        let mut s = format!(
            "texture {{ pigment {{ {pigment} }} finish {{ ambient {} diffuse {diffuse} phong {} phong_size {}",
            rgb(ambient),
            m.specular.x,
            m.shininess
        );
        if fresnel {
            let _ = write!(
                s,
                " reflection {{ 0, {} fresnel on }} conserve_energy",
                m.reflective
            );
        } else if m.reflective > 0.0 {
            let _ = write!(s, " reflection {{ {} }}", m.reflective);
        }
        s.push_str(" } }");
        let interior = if t > 0.0 {
            format!("interior {{ ior {} }}", m.ior)
        } else {
            String::new()
        };
        (s, interior)
    }

    /// A pattern as a POV-Ray pigment's body (checker and gradient, with
    /// colours for paints; anything else is written as its mean colour).
    fn pigment(&mut self, p: &Pattern, t: f64) -> String {
        let color = |c: Rgb| format!("rgbt <{}, {}, {}, {t}>", c.x, c.y, c.z);
        let paint = |paint: &Paint| match paint {
            Paint::Color(c) => Some(color(*c)),
            Paint::Pattern(_) => None,
        };
        let body = match (&p.kind, &p.paints) {
            (PatternKind::Field(FieldKind::Checker(_)), Paints::Pair(pair)) => {
                match (paint(&pair[0]), paint(&pair[1])) {
                    (Some(a), Some(b)) => Some(format!("checker color {a} color {b}")),
                    _ => None,
                }
            }
            (PatternKind::Field(FieldKind::Gradient(g)), Paints::Map(entries)) => {
                let map: Option<Vec<String>> = entries
                    .iter()
                    .map(|(at, p)| paint(p).map(|c| format!("[{at} color {c}]")))
                    .collect();
                map.map(|m| {
                    format!(
                        "gradient {} color_map {{ {} }}",
                        vec(g.direction),
                        m.join(" ")
                    )
                })
            }
            _ => None,
        };
        let Some(mut body) = body else {
            self.warnings
                .push("a pattern POV-Ray's twin cannot draw is written as its mean colour".into());
            return color(p.mean());
        };
        if p.turbulence > 0.0 {
            self.warnings
                .push("turbulence differs in POV-Ray: left out".into());
        }
        if let Some(t) = &p.transform {
            // Stored as pattern from parent; POV-Ray takes the pattern's own.
            let own = t.pattern_from_parent.inverse();
            let m = own.matrix();
            let c = |v: glam::DVec4| format!("{}, {}, {}", v.x, v.y, v.z);
            let _ = write!(
                body,
                " matrix <{}, {}, {}, {}>",
                c(m.x_axis),
                c(m.y_axis),
                c(m.z_axis),
                c(m.w_axis)
            );
        }
        body
    }

    fn node(&mut self, node: &Node, parent: &Transform, inherited: Option<MaterialId>) {
        let world = node.transform().then(parent);
        let material = node.material.or(inherited);
        match &node.content {
            NodeContent::Group(children) => {
                for child in children {
                    self.node(child, &world, material);
                }
            }
            NodeContent::Instance(id) => {
                let define = &self.graph.defines[id.0 as usize];
                self.node(define, &world, material);
            }
            NodeContent::Shape(shape) => {
                self.shape(shape, &world, material.unwrap_or(MaterialId::DEFAULT))
            }
            // strahl's union is POV-Ray's merge (no inner surfaces); a group
            // operand is wrapped in one, so that it stays one operand.
            NodeContent::Csg(op, operands) => {
                let keyword = match op {
                    CsgOp::Union => "merge",
                    CsgOp::Intersection => "intersection",
                    CsgOp::Difference => "difference",
                };
                let _ = writeln!(self.out, "{keyword} {{");
                self.csg_depth += 1;
                for operand in operands {
                    let group = self.is_group(operand);
                    if group {
                        let _ = writeln!(self.out, "merge {{");
                    }
                    self.node(operand, &world, material);
                    if group {
                        let _ = writeln!(self.out, "}}");
                    }
                }
                self.csg_depth -= 1;
                // POV-Ray refracts by the interior of the CSG object: the
                // node's material gives it one, else its first shape's.
                match material.or_else(|| self.first_material(node)) {
                    Some(m) => {
                        let _ = writeln!(self.out, "material {{ M{} }} }}", m.0);
                    }
                    None => {
                        let _ = writeln!(self.out, "}}");
                    }
                }
            }
        }
    }

    /// The material set nearest to the first shape under `node`, if any.
    fn first_material(&self, node: &Node) -> Option<MaterialId> {
        node.material.or_else(|| match &node.content {
            NodeContent::Group(children) | NodeContent::Csg(_, children) => {
                children.first().and_then(|c| self.first_material(c))
            }
            NodeContent::Instance(id) => self.first_material(&self.graph.defines[id.0 as usize]),
            NodeContent::Shape(_) => None,
        })
    }

    /// Whether a node stands for several objects (a group, or an instance
    /// of one).
    fn is_group(&self, node: &Node) -> bool {
        match &node.content {
            NodeContent::Group(children) => {
                children.len() > 1 || children.first().is_some_and(|c| self.is_group(c))
            }
            NodeContent::Instance(id) => self.is_group(&self.graph.defines[id.0 as usize]),
            _ => false,
        }
    }

    fn shape(&mut self, shape: &Primitive, world: &Transform, material: MaterialId) {
        let patterned = self.graph.materials[material.0 as usize].textures.is_some();
        let m = if self.csg_depth > 0 {
            format!("texture {{ T{} }}", material.0)
        } else {
            format!("material {{ M{} }}", material.0)
        };
        let out = &mut self.out;
        match shape {
            // The common case, written compactly: a sphere placed directly.
            // (A patterned material is evaluated in the sphere's own
            // space, not the mirrored world's: those take the long way.)
            Primitive::Sphere(s) if world.is_identity() && !patterned => {
                let _ = writeln!(
                    out,
                    "sphere {{ {}, {} {m} }}",
                    vec(mirror(s.center)),
                    s.radius
                );
            }
            Primitive::Sphere(s) => {
                let _ = writeln!(
                    out,
                    "sphere {{ {}, {} {m} {} }}",
                    vec(s.center),
                    s.radius,
                    pov_matrix(world)
                );
            }
            Primitive::Plane(p) => {
                let _ = writeln!(
                    out,
                    "plane {{ {}, {} {m} {} }}",
                    vec(p.normal),
                    -p.offset,
                    pov_matrix(world)
                );
            }
            Primitive::Cuboid(b) => {
                let _ = writeln!(
                    out,
                    "box {{ {}, {} {m} {} }}",
                    vec(b.min),
                    vec(b.max),
                    pov_matrix(world)
                );
            }
            Primitive::Cone(c) => {
                let open = if c.capped { "" } else { " open" };
                let _ = writeln!(
                    out,
                    "cone {{ <0, 0, 0>, {}, <0, 0, 1>, {}{open} {m} {} }}",
                    c.base_radius,
                    c.apex_radius,
                    pov_matrix(world)
                );
            }
            Primitive::Mesh(mesh) => mesh2(out, mesh, &m, world),
            // A heightfield's grid, as the triangles strahl draws.
            Primitive::Heightfield(field) => mesh2(out, field.mesh(), &m, world),
            // Both tori lie around the y axis in the xz plane.
            Primitive::Torus(t) => {
                let _ = writeln!(
                    out,
                    "torus {{ {}, {} {m} {} }}",
                    t.major_radius,
                    t.minor_radius,
                    pov_matrix(world)
                );
            }
            Primitive::Disk(d) => {
                let _ = writeln!(
                    out,
                    "disc {{ {}, <0, 1, 0>, {}, {} {m} {} }}",
                    vec(d.center),
                    d.radius,
                    d.inner_radius,
                    pov_matrix(world)
                );
            }
            Primitive::Polyhedron(p) => {
                let _ = write!(out, "intersection {{");
                for (n, d) in p.planes() {
                    let _ = write!(out, " plane {{ {}, {} }}", vec(n), -d);
                }
                let b = strahl::geometry::Shape::bounds(p).expect("polyhedra are bounded");
                let _ = writeln!(
                    out,
                    " bounded_by {{ box {{ {}, {} }} }} {m} {} }}",
                    vec(b.min),
                    vec(b.max),
                    pov_matrix(world)
                );
            }
            // A kind added since has no twin until one is written here.
            #[allow(unreachable_patterns)]
            other => {
                eprintln!(
                    "error: no POV-Ray twin for a {}",
                    Primitive::KIND_NAMES[other.kind_index()]
                );
                std::process::exit(1);
            }
        }
    }
}

/// A triangle mesh as POV-Ray's `mesh2`, with its vertex normals if it has them.
fn mesh2(out: &mut String, mesh: &strahl::geometry::Mesh, material: &str, world: &Transform) {
    let list = |items: Vec<String>| format!("{}, {}", items.len(), items.join(", "));
    let points = mesh.vertices().iter().map(|v| vec(*v)).collect();
    let _ = write!(out, "mesh2 {{ vertex_vectors {{ {} }}", list(points));
    if let Some(normals) = mesh.normals() {
        let normals = normals.iter().map(|n| vec(*n)).collect();
        let _ = write!(out, " normal_vectors {{ {} }}", list(normals));
    }
    let faces = mesh
        .triangles()
        .iter()
        .map(|t| format!("<{}, {}, {}>", t[0], t[1], t[2]))
        .collect();
    let _ = writeln!(
        out,
        " face_indices {{ {} }} {material} {} }}",
        list(faces),
        pov_matrix(world)
    );
}
