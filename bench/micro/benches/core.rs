//! Micro-benchmarks of the hot paths: ray-shape tests, BVH build and traversal,
//! and mesh traversal on the 1M-triangle terrain of bench/run.py.
//! Run with `cargo bench -p strahl-micro-bench`; the end-to-end comparison with POV-Ray is bench/run.py.

use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use strahl::bvh::{Bvh, RayBoxTest};
use strahl::geometry::{Cuboid, Mesh, Plane, Polyhedron, RegularSolid, Shape, Sphere};
use strahl::math::{Aabb, DVec3, Ray};

/// Rays from a fixed origin towards a grid of directions, about half of which
/// hit a unit-sized shape at the origin.
fn rays() -> Vec<Ray> {
    (0..64)
        .flat_map(|i| {
            (0..64).map(move |j| {
                let d = DVec3::new(f64::from(i) / 32.0 - 1.0, f64::from(j) / 32.0 - 1.0, 4.0);
                Ray::new(DVec3::new(0.0, 0.0, -4.0), d)
            })
        })
        .collect()
}

/// Counts the hits of `rays` on `shape`.
fn bench_shape(
    group: &mut BenchmarkGroup<'_, WallTime>,
    name: &str,
    shape: &impl Shape,
    rays: &[Ray],
) {
    group.bench_function(name, |b| {
        b.iter(|| {
            rays.iter()
                .filter(|r| shape.intersect(black_box(r), f64::INFINITY).is_some())
                .count()
        })
    });
}

fn shapes(c: &mut Criterion) {
    let rays = rays();
    let mut group = c.benchmark_group("shape intersect (4096 rays)");
    let sphere = Sphere::new(DVec3::ZERO, 1.0);
    let cuboid = Cuboid::new(-DVec3::ONE, DVec3::ONE);
    let plane = Plane::through(DVec3::ZERO, DVec3::new(0.0, 0.3, -1.0));
    let dodecahedron = Polyhedron::regular(RegularSolid::Dodecahedron);
    bench_shape(&mut group, "sphere", &sphere, &rays);
    bench_shape(&mut group, "box", &cuboid, &rays);
    bench_shape(&mut group, "plane", &plane, &rays);
    bench_shape(&mut group, "dodecahedron", &dodecahedron, &rays);
    group.finish();
}

/// Boxes of random spheres in a cube of side 100 (a fixed hash, not a random generator).
fn boxes(n: u64) -> Vec<Aabb> {
    (0..n)
        .map(|i| {
            let h = strahl::sampling::mix(i);
            let c = DVec3::new(
                (h & 0xffff) as f64 / 655.36,
                ((h >> 16) & 0xffff) as f64 / 655.36,
                ((h >> 32) & 0xffff) as f64 / 655.36,
            );
            Aabb::new(c - DVec3::splat(0.5), c + DVec3::splat(0.5))
        })
        .collect()
}

fn bvh(c: &mut Criterion) {
    let mut group = c.benchmark_group("bvh");
    group.sample_size(10);
    for n in [1_000u64, 100_000] {
        let b = boxes(n);
        group.bench_function(format!("build {n}"), |bench| {
            bench.iter(|| Bvh::build(b.iter().copied()))
        });
    }
    let b = boxes(100_000);
    let (tree, _) = Bvh::build(b.iter().copied());
    let rays: Vec<RayBoxTest> = (0..4096u64)
        .map(|i| {
            let h = strahl::sampling::mix(i + 7);
            let d = DVec3::new(
                (h & 0xff) as f64 - 127.5,
                ((h >> 8) & 0xff) as f64 - 127.5,
                ((h >> 16) & 0xff) as f64 - 127.5,
            );
            RayBoxTest::new(&Ray::new(DVec3::splat(50.0), d))
        })
        .collect();
    group.bench_function("closest, 4096 rays through 100000 boxes", |bench| {
        bench.iter(|| {
            let mut leaves = 0usize;
            for r in &rays {
                tree.closest(r, f64::INFINITY, |range, t| {
                    leaves += range.len();
                    t
                });
            }
            leaves
        })
    });
    group.bench_function("any, 4096 rays through 100000 boxes", |bench| {
        bench.iter(|| {
            rays.iter()
                .filter(|r| tree.any(r, f64::INFINITY, |_| true))
                .count()
        })
    });
    group.finish();
}

/// The wavy terrain of bench/run.py's `mesh-N` scenes: an `n`×`n` grid, two
/// triangles per cell.
fn terrain(n: u32) -> Mesh {
    let at = |k: u32| f64::from(k) / f64::from(n) * 20.0 - 10.0;
    let mut vertices = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let (x, z) = (at(i), at(j));
            let y = 0.6 * (1.3 * x).sin() * (1.1 * z).cos() + 0.2 * (3.1 * x + 2.3 * z).sin();
            vertices.push(DVec3::new(x, y, z));
        }
    }
    let mut triangles = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let a = j * (n + 1) + i;
            let (b, c) = (a + 1, a + n + 1);
            triangles.push([a, c, b]);
            triangles.push([b, c, c + 1]);
        }
    }
    Mesh::new(vertices, None, triangles).0
}

/// Where 64×64 camera rays go through the terrain scene's 1280×720 picture,
/// as screen coordinates (u, v) in [-1, 1] for (row, column).
type RayPattern = fn(u32, u32) -> (f64, f64);

/// Spread over the whole picture in a grid, every 20 pixels: rays that share
/// little but the top of the tree.
const SPREAD: RayPattern = |row, column| {
    (
        (f64::from(column) + 0.5) / 32.0 - 1.0,
        1.0 - (f64::from(row) + 0.5) / 32.0,
    )
};

/// A block of neighbouring pixels at the centre of the picture, as a render
/// traces them: rays that meet nearly the same nodes, mostly in cache.
const NEIGHBOURS: RayPattern = |row, column| {
    let (x, y) = (f64::from(608 + column) + 0.5, f64::from(328 + row) + 0.5);
    (x / 640.0 - 1.0, 1.0 - y / 360.0)
};

/// The terrain scene's camera rays in `pattern` and, for those that hit,
/// shadow rays towards its main light with the triangle each leaves.
fn terrain_rays(mesh: &Mesh, pattern: RayPattern) -> (Vec<Ray>, Vec<(Ray, u32)>) {
    let eye = DVec3::new(0.0, 6.0, -14.0);
    let forward = (-eye).normalize();
    let right = DVec3::Y.cross(forward).normalize();
    let up = forward.cross(right);
    let half_height = 25f64.to_radians().tan();
    let half_width = half_height * 1280.0 / 720.0;
    let primary: Vec<Ray> = (0..64)
        .flat_map(|row| (0..64).map(move |column| (row, column)))
        .map(|(row, column)| {
            let (u, v) = pattern(row, column);
            Ray::new(eye, forward + u * half_width * right + v * half_height * up)
        })
        .collect();
    let light = DVec3::new(-10.0, 12.0, -8.0);
    let shadow = primary
        .iter()
        .filter_map(|ray| {
            let hit = mesh.intersect(ray, f64::INFINITY)?;
            let surface = mesh.surface(ray, &hit);
            let normal = surface.normal.normalize();
            let lifted = surface.point + 1e-6 * normal * -normal.dot(ray.direction).signum();
            Some((Ray::new(lifted, light - lifted), hit.face))
        })
        .collect();
    (primary, shadow)
}

fn mesh(c: &mut Criterion) {
    let mut group = c.benchmark_group("mesh, 1M-triangle terrain");
    group.sample_size(20);
    let terrain = terrain(707);
    for (pattern, kind) in [(SPREAD, ""), (NEIGHBOURS, "neighbouring ")] {
        let (primary, shadow) = terrain_rays(&terrain, pattern);
        let name = format!("closest hit, {} {kind}camera rays", primary.len());
        bench_shape(&mut group, &name, &terrain, &primary);
        let name = format!("any hit, {} {kind}shadow rays", shadow.len());
        group.bench_function(name, |bench| {
            bench.iter(|| {
                shadow
                    .iter()
                    .filter(|(r, _)| terrain.occludes(r, 1.0))
                    .count()
            })
        });
        // As renders trace them: searched from the triangle they leave.
        let name = format!(
            "any hit, {} {kind}shadow rays from their triangle",
            shadow.len()
        );
        group.bench_function(name, |bench| {
            bench.iter(|| {
                shadow
                    .iter()
                    .filter(|(r, face)| terrain.occludes_from(r, 1.0, *face))
                    .count()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, shapes, bvh, mesh);
criterion_main!(benches);
