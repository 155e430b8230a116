//! Builds a scene in code instead of a file, renders it and saves a PNG:
//! a ring of spheres made by instancing one defined sphere, on a mirror floor.
//!
//! Run with `cargo run --release --example build_scene [OUT.png]`.

use strahl::geometry::{Plane, Polyhedron, RegularSolid, Sphere};
use strahl::math::{DVec3, Rgb, Transform};
use strahl::render::{RenderOptions, render};
use strahl::{Camera, Light, LightKind, Material, Node, Primitive, Projection, Scene, SceneGraph};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "build_scene.png".into());

    let camera = Camera::look_at(
        DVec3::new(0.0, 3.0, -7.0),
        DVec3::new(0.0, 0.6, 0.0),
        DVec3::Y,
        Projection::Perspective {
            fov_y: 45f64.to_radians(),
        },
    )?;
    let mut graph = SceneGraph::new(camera);
    graph.settings.width = 480;
    graph.settings.height = 320;
    graph.settings.samples = 4;
    graph.background = Rgb::new(0.05, 0.05, 0.08);
    graph.lights.push(Light::new(
        LightKind::Point {
            position: DVec3::new(-4.0, 6.0, -5.0),
        },
        Rgb::ONE,
    ));

    let floor = graph.add_material(Material {
        color: Rgb::splat(0.4),
        reflective: 0.4,
        specular: Rgb::splat(0.2),
        shininess: 40.0,
        ..Material::default()
    });
    let gem = graph.add_material(Material {
        color: Rgb::new(0.2, 0.4, 0.9),
        shininess: 150.0,
        ..Material::default()
    });

    // One sphere, defined once; each instance moves it and gives it a colour.
    let ball = graph.define(Node::shape(Primitive::Sphere(Sphere::new(
        DVec3::ZERO,
        0.35,
    ))));
    let count = 12;
    for i in 0..count {
        let angle = std::f64::consts::TAU * f64::from(i) / f64::from(count);
        let material = graph.add_material(Material {
            color: Rgb::new(
                0.5 + 0.5 * (angle).cos(),
                0.5 + 0.5 * (angle + 2.1).cos(),
                0.5 + 0.5 * (angle + 4.2).cos(),
            ),
            ..Material::default()
        });
        let placement =
            Transform::translation(DVec3::new(2.0, 0.35, 0.0)).then(&Transform::rotation_y(angle));
        graph.objects.push(
            Node::instance(ball)
                .with_transform(placement)
                .with_material(material),
        );
    }
    let icosahedron = Primitive::Polyhedron(Polyhedron::regular(RegularSolid::Icosahedron));
    let lift = Transform::scaling(DVec3::splat(0.8))?
        .then(&Transform::translation(DVec3::new(0.0, 0.8, 0.0)));
    graph.objects.push(
        Node::shape(icosahedron)
            .with_transform(lift)
            .with_material(gem),
    );
    graph.objects.push(
        Node::shape(Primitive::Plane(Plane::through(DVec3::ZERO, DVec3::Y))).with_material(floor),
    );

    let scene = Scene::new(graph)?;
    let (frame, stats) = render(&scene, &RenderOptions::default())?;
    strahl::image::save(&frame, std::path::Path::new(&out))?;
    println!(
        "{out}: {} rays in {:.2} s",
        stats.rays.total(),
        stats.elapsed.as_secs_f64()
    );
    Ok(())
}
