//! Likely mistakes of where things stand, found on the built scene graph:
//! an object the camera cannot see (it lies wholly behind the camera, or
//! wholly outside one side of its view), and
//! a light shut inside an opaque solid. Said with the place of the object's
//! or the light's entry, as the other warnings are.

use super::lint::Lint;
use super::path::Segment;
use super::scene_bounds::object_bounds;
use super::tree::NodeRef;
use crate::camera::Projection;
use crate::geometry::{Shape, Solidity};
use crate::light::LightKind;
use crate::math::{DVec3, Ray, Transform};
use crate::scene::{Node, NodeContent, SceneGraph};

/// How deep groups and instances are followed (the builder's own bound).
const MAX_DEPTH: usize = crate::limits::MAX_NESTING + 1;

/// How many nodes the walk for lights inside solids may visit in all:
/// instances of instances can stand for exponentially many shapes, and a
/// warning is not worth more than a moment. Past it, nothing more is said.
const MAX_VISITS: usize = 100_000;

/// The warnings of where the objects and lights of `graph` stand; `root`
/// is the file's tree, for their places.
pub(super) fn placement_lints(graph: &SceneGraph, root: NodeRef) -> Vec<Lint> {
    let mut found = Vec::new();
    let at = |segments: Vec<Segment>| {
        let location = root.find(&segments).location();
        (location, segments)
    };
    // A mirror or a glass may show what the camera does not face: the
    // object is then likely meant, and nothing is said.
    let shows_elsewhere = graph
        .materials
        .iter()
        .any(|m| m.reflective > 0.0 || m.is_transparent());
    if !shows_elsewhere && let Some(view) = View::of(graph) {
        for (i, reach) in object_bounds(graph).iter().enumerate() {
            // An object with a plane in it reaches everywhere.
            let bounds = reach.finite;
            if reach.unbounded || bounds.is_empty() {
                continue;
            }
            let corners = bounds.corners();
            let message = if corners.iter().all(|c| view.behind(*c)) {
                "this object lies wholly behind the camera, so the camera does not see it (and \
                 the scene has no mirror or glass to show it)"
                    .to_owned()
            } else if let Some(side) = view.outside(&corners) {
                let s = &graph.settings;
                format!(
                    "this object lies wholly outside the camera's view ({side}), so the camera \
                     does not see it in the scene's {}x{} image (and the scene has no mirror or \
                     glass to show it)",
                    s.width, s.height
                )
            } else {
                continue;
            };
            let (location, path) = at(vec![Segment::Key("objects".into()), Segment::Index(i)]);
            found.push(Lint {
                location,
                path,
                message,
            });
        }
    }
    // The file's lights by index, where its entries are one light each.
    let lights_in_file = match root.value() {
        super::tree::Value::Map(e) => e.find("lights"),
        _ => None,
    };
    let one_each = lights_in_file.is_some_and(|l| match l.value() {
        super::tree::Value::Seq(items) => {
            items.len() == graph.lights.len()
                && (0..items.len()).all(|i| {
                    items.get(i).is_some_and(|n| {
                        !matches!(n.value(), super::tree::Value::Map(e) if e.find("import").is_some())
                    })
                })
        }
        _ => false,
    });
    let mut visits = MAX_VISITS;
    for (i, light) in graph.lights.iter().enumerate() {
        let position = match &light.kind {
            LightKind::Point { position } => *position,
            LightKind::Spot(s) => s.position,
            LightKind::Area(a) => a.position,
            LightKind::Directional { .. } => continue,
        };
        let top = Place {
            world_from_parent: &Transform::IDENTITY,
            inherited: None,
            depth: 0,
        };
        // A camera shut in with the light (a room made of one box) sees
        // what it lights.
        let eye = graph.camera.position();
        let Some(object) = graph.objects.iter().position(|n| {
            inside_opaque(n, graph, &top, position, &mut visits)
                && !inside_opaque(n, graph, &top, eye, &mut visits)
        }) else {
            continue;
        };
        let mut segments = vec![Segment::Key("lights".into())];
        if one_each {
            segments.push(Segment::Index(i));
        }
        let (location, path) = at(segments);
        found.push(Lint {
            location,
            path,
            message: format!(
                "this light stands inside objects[{object}], an opaque solid, so it lights \
                 nothing outside it (move it, or make the solid transparent)"
            ),
        });
    }
    found
}

/// What the camera sees, for the warnings: the half-space ahead of it
/// for projections that see only ahead (a fisheye of 180° or less sees
/// its half-space; an equirectangular camera and a wider fisheye see all
/// round, and have none), and for a perspective or orthographic pinhole
/// the sides of its picture, at the aspect of the scene's own `image`.
struct View {
    eye: DVec3,
    forward: DVec3,
    right: DVec3,
    up: DVec3,
    /// Half the picture's width and height at distance 1 (perspective) or
    /// anywhere (orthographic), widened by [`EDGE_SLACK`]; `None` where the
    /// sides are not checked.
    sides: Option<(f64, f64, bool)>,
}

/// How much wider than the picture the sides are taken: pixels whose
/// samples stray past the edge, and rounding, never make a warning.
const EDGE_SLACK: f64 = 1.02;

impl View {
    fn of(graph: &SceneGraph) -> Option<View> {
        let c = &graph.camera;
        let (width, height) = (graph.settings.width, graph.settings.height);
        let aspect = f64::from(width.max(1)) / f64::from(height.max(1));
        let half = c.half_height() * EDGE_SLACK;
        // A lens blurs in what lies past the edges: only its half-space is
        // kept.
        let pinhole = c.aperture() == 0.0;
        let sides = |orthographic| pinhole.then_some((half * aspect, half, orthographic));
        let sides = match c.projection() {
            Projection::Perspective { .. } => sides(false),
            Projection::Orthographic { .. } => sides(true),
            Projection::Fisheye { fov } if fov <= std::f64::consts::PI => None,
            Projection::Fisheye { .. } | Projection::Equirectangular => return None,
        };
        Some(View {
            eye: c.position(),
            forward: c.forward(),
            right: c.right(),
            up: c.up(),
            sides,
        })
    }

    /// Whether the world point `p` lies behind the camera.
    fn behind(&self, p: DVec3) -> bool {
        (p - self.eye).dot(self.forward) < 0.0
    }

    /// The side of the view all of `corners` lie beyond, if there is one:
    /// each side is a plane (through the eye for a perspective camera,
    /// along the view for an orthographic one), and a box wholly beyond
    /// one is wholly unseen.
    fn outside(&self, corners: &[DVec3; 8]) -> Option<&'static str> {
        let (half_w, half_h, orthographic) = self.sides?;
        // Each point's place across and up the picture, and the edge there.
        let place = |p: &DVec3| {
            let d = *p - self.eye;
            let depth = if orthographic {
                1.0
            } else {
                d.dot(self.forward)
            };
            (d.dot(self.right), d.dot(self.up), depth)
        };
        let all = |beyond: &dyn Fn(f64, f64, f64) -> bool| {
            corners.iter().map(place).all(|(x, y, z)| beyond(x, y, z))
        };
        if all(&|x, _, z| x < -half_w * z) {
            Some("to the left")
        } else if all(&|x, _, z| x > half_w * z) {
            Some("to the right")
        } else if all(&|_, y, z| y > half_h * z) {
            Some("above")
        } else if all(&|_, y, z| y < -half_h * z) {
            Some("below")
        } else {
            None
        }
    }
}

/// Where a node stands: its parent's placement, the material it inherits
/// and how deep it lies.
struct Place<'a> {
    world_from_parent: &'a Transform,
    inherited: Option<crate::material::MaterialId>,
    depth: usize,
}

/// Whether `point` lies inside a solid shape of `node` whose material lets
/// no light through (a CSG node is looked into operand by operand, which
/// is exact for a union; a difference or an intersection says nothing).
/// `false` as well once the `visits` left run out.
fn inside_opaque(
    node: &Node,
    graph: &SceneGraph,
    at: &Place,
    point: DVec3,
    visits: &mut usize,
) -> bool {
    if at.depth > MAX_DEPTH || *visits == 0 {
        return false;
    }
    *visits -= 1;
    let world = node.transform().then(at.world_from_parent);
    let below = Place {
        world_from_parent: &world,
        inherited: node.material.or(at.inherited),
        depth: at.depth + 1,
    };
    let material = below.inherited;
    let inside = |child: &Node| inside_opaque(child, graph, &below, point, visits);
    match &node.content {
        NodeContent::Shape(p) => {
            let opaque = material
                .and_then(|m| graph.materials.get(m.0 as usize))
                .is_none_or(|m| !m.is_transparent());
            if !opaque || !matches!(p.solidity(), Solidity::Solid) {
                return false;
            }
            let local = world.inverse().apply_point(point);
            // A ray from the point, in a direction no axis-aligned face
            // lies along, crosses out of the solid if it starts inside.
            let ray = Ray::new(local, DVec3::new(0.267, 0.534, 0.802));
            p.crossings(&ray, f64::INFINITY, &mut Vec::new())
        }
        NodeContent::Group(children) => children.iter().any(inside),
        NodeContent::Csg(crate::scene::CsgOp::Union, operands) => operands.iter().any(inside),
        // Inside a difference or an intersection is more than inside its
        // operands: not asked.
        NodeContent::Csg(..) => false,
        NodeContent::Instance(id) => graph.defines.get(id.0 as usize).is_some_and(inside),
    }
}
