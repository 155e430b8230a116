//! Whitted-style recursive ray tracing with the Phong model of seed §3.4 and the
//! scene format: local shading from every light the point sees (each sample
//! of an area light), shadows filtered by transparent objects, mirror
//! reflection and Snell refraction, absorption inside transparent solids and
//! fog along the rays that travel outside them.

use crate::camera::{Camera, Projection};
use crate::light::LightSample;
use crate::material::{Shading, ShadingPoint};
use crate::math::{DVec3, Ray, Rgb, fresnel_dielectric, reflect, refract, spawn_ray, spawn_ray_to};
use crate::media::beer_lambert;
use crate::sampling::PixelSample;
use crate::scene::{HitCoords, Intersection, Scene};
use std::marker::PhantomData;

/// How many rays of each kind were traced.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RayCounts {
    /// Rays from the camera.
    pub primary: u64,
    /// Reflected rays.
    pub reflected: u64,
    /// Refracted rays.
    pub refracted: u64,
    /// Rays towards lights.
    pub shadow: u64,
    /// Camera samples taken (one ray each, but for a fisheye's samples
    /// outside its circle of directions, which trace none).
    pub samples: u64,
    /// Camera samples that reached the ray budget
    /// ([`RenderSettings::max_rays_per_sample`](crate::scene::RenderSettings)).
    pub over_budget: u64,
}

impl RayCounts {
    /// All rays together.
    #[must_use]
    pub fn total(&self) -> u64 {
        self.primary + self.secondary() + self.shadow
    }

    /// Reflected and refracted rays together.
    #[must_use]
    pub fn secondary(&self) -> u64 {
        self.reflected + self.refracted
    }

    /// Adds another count to this one.
    pub fn add(&mut self, other: &RayCounts) {
        self.primary += other.primary;
        self.reflected += other.reflected;
        self.refracted += other.refracted;
        self.shadow += other.shadow;
        self.samples += other.samples;
        self.over_budget += other.over_budget;
    }
}

/// What the camera ray met first, for the auxiliary outputs (AOVs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FirstHit {
    /// The unit shading normal, turned to face the ray's origin.
    pub normal: DVec3,
    /// Distance from the ray's origin along the unit ray.
    pub depth: f64,
    /// The material's base colour.
    pub albedo: Rgb,
}

/// The medium a ray travels through: the index of refraction, what it
/// absorbs, and the medium outside it. Media nest like the objects that hold
/// them (glass in water); the chain lives on the call stack of the
/// recursion, so it costs no allocation.
#[derive(Clone, Copy, Debug)]
pub struct Medium<'a> {
    /// Index of refraction.
    pub ior: f64,
    /// What it takes per unit of length, per channel.
    pub absorption: Rgb,
    /// The medium that encloses this one; `None` for the outermost (air).
    pub outside: Option<&'a Medium<'a>>,
}

impl Medium<'_> {
    /// Air, the medium of the camera.
    pub const AIR: Medium<'static> = Medium {
        ior: 1.0,
        absorption: Rgb::ZERO,
        outside: None,
    };
}

/// One camera sample's tree of rays: what it may still spend (the share of
/// the pixel below which a ray is not traced, the reflected and refracted
/// rays it has left) and the rays it has traced.
struct Sample<'c> {
    pixel: PixelSample,
    bailout: f64,
    rays_left: u32,
    exhausted: bool,
    /// Shading points met so far: each draws its own area-light positions.
    points: u32,
    counts: &'c mut RayCounts,
}

impl Sample<'_> {
    /// Takes one ray from the budget for a ray of `weight`, if it is worth
    /// tracing and one is left.
    fn spend(&mut self, weight: f64) -> bool {
        if weight < self.bailout || weight <= 0.0 {
            return false;
        }
        if self.rays_left == 0 {
            self.exhausted = true;
            return false;
        }
        self.rays_left -= 1;
        true
    }
}

/// The Whitted integrator over one scene; its hits carry texture
/// coordinates where `C` does (see [`HitCoords`]).
#[derive(Clone, Copy, Debug)]
pub struct Whitted<'s, C: HitCoords = ()> {
    scene: &'s Scene,
    /// The ray cone of a camera sample, for filtering textures.
    cone: Cone,
    coords: PhantomData<C>,
}

impl<'s, C: HitCoords> Whitted<'s, C> {
    /// An integrator for `scene`.
    #[must_use]
    pub fn new(scene: &'s Scene) -> Self {
        let s = &scene.settings;
        Self {
            scene,
            cone: match s.filter_textures {
                true => Cone::of_camera(&scene.camera, s.width, s.height, s.samples),
                false => Cone {
                    radius: 0.0,
                    spread: 0.0,
                },
            },
            coords: PhantomData,
        }
    }

    /// The colour seen along the camera ray (unit direction) of camera sample
    /// `pixel`, and what it met first.
    pub fn trace_camera_ray(
        &self,
        ray: &Ray,
        pixel: &PixelSample,
        counts: &mut RayCounts,
    ) -> (Rgb, Option<FirstHit>) {
        counts.primary += 1;
        let fog = self.scene.fog;
        let Some(hit) = self.scene.intersect_with::<C>(ray, f64::INFINITY) else {
            let seen = self.scene.background;
            return (fog.map_or(seen, |f| f.apply(seen, f64::INFINITY)), None);
        };
        let surface = self.shading(&hit, ray, 0.0);
        let first = FirstHit {
            normal: surface.normal,
            depth: hit.t,
            albedo: surface.color,
        };
        let s = self.scene.settings;
        let mut sample = Sample {
            pixel: *pixel,
            bailout: s.adc_bailout,
            rays_left: s.max_rays_per_sample,
            exhausted: false,
            points: 0,
            counts,
        };
        let path = Path {
            depth: 0,
            weight: 1.0,
            travelled: 0.0,
        };
        let color = self.shade(ray, &hit, &surface, path, &Medium::AIR, &mut sample);
        sample.counts.over_budget += u64::from(sample.exhausted);
        (fog.map_or(color, |f| f.apply(color, hit.t)), Some(first))
    }

    /// The colour seen along a secondary ray (of unit direction) at `path`'s
    /// place in the tree, through `medium`: what it absorbs over the ray's
    /// length is taken, and the fog where the ray travels outside every
    /// solid.
    fn trace(&self, ray: &Ray, path: Path, medium: &Medium, sample: &mut Sample) -> Rgb {
        let (seen, length) = match self.scene.intersect_with::<C>(ray, f64::INFINITY) {
            Some(hit) => {
                let surface = self.shading(&hit, ray, path.travelled);
                let seen = self.shade(ray, &hit, &surface, path, medium, sample);
                (seen, hit.t)
            }
            None => (self.scene.background, f64::INFINITY),
        };
        if medium.absorption != Rgb::ZERO {
            return seen * beer_lambert(medium.absorption, length);
        }
        match &self.scene.fog {
            Some(fog) if medium.outside.is_none() => fog.apply(seen, length),
            _ => seen,
        }
    }

    /// The material's inputs at the hit of `ray`, which started `travelled`
    /// from the camera along its path.
    #[inline(always)]
    fn shading(&self, hit: &Intersection<C>, ray: &Ray, travelled: f64) -> Shading {
        let from_inside = hit.normal.dot(ray.direction) > 0.0;
        let side = if from_inside { -1.0 } else { 1.0 };
        self.scene.material(hit.material).at(&ShadingPoint {
            point: hit.point,
            normal: side * hit.shading_normal,
            geometric: side * hit.normal,
            from_inside,
            view: -ray.direction,
            coords: hit.coords.coords(),
            radius: self.cone.radius(travelled + hit.t),
        })
    }

    /// The colour leaving the hit, whose material's inputs there are `m`,
    /// towards the ray's origin, the ray being at `path`'s place in the tree.
    fn shade(
        &self,
        ray: &Ray,
        hit: &Intersection<C>,
        m: &Shading,
        path: Path,
        medium: &Medium,
        sample: &mut Sample,
    ) -> Rgb {
        let Path { depth, weight, .. } = path;
        let n = m.normal;
        let view = -ray.direction;
        let mut color = self.local(hit, n, view, m, sample);
        if depth >= self.scene.settings.max_depth {
            return color;
        }
        let wants_reflection = m.reflective > 0.0;
        let wants_refraction = m.transparency > 0.0;
        if !wants_reflection && !wants_refraction {
            return color;
        }

        // Entering when travelling against the outward normal.
        let entering = hit.normal.dot(ray.direction) < 0.0;
        let (eta_from, eta_to, beyond) = if entering {
            (
                medium.ior,
                m.ior,
                Medium {
                    ior: m.ior,
                    absorption: self.scene.material(hit.material).absorption,
                    outside: Some(medium),
                },
            )
        } else {
            // Leaving into the medium the ray came from; a ray that starts inside
            // an object (the camera in glass) leaves it into air.
            let outer = medium.outside.copied().unwrap_or(Medium::AIR);
            let from = if medium.outside.is_some() {
                medium.ior
            } else {
                m.ior
            };
            (from, outer.ior, outer)
        };
        let cos_i = n.dot(view).clamp(0.0, 1.0);
        let fresnel = if m.fresnel && wants_reflection && wants_refraction {
            Some(fresnel_dielectric(cos_i, eta_from, eta_to))
        } else {
            None
        };

        let next = |share: f64| Path {
            depth: depth + 1,
            weight: weight * share,
            travelled: path.travelled + hit.t,
        };
        if wants_reflection {
            let mut dir = reflect(ray.direction, n);
            // A normal tilted by a bump or normal map may mirror the ray
            // into the surface: it is mirrored again, out of it, about the
            // true surface. (Smooth meshes' own normals keep their rays.)
            let facing = if entering { hit.normal } else { -hit.normal };
            let own = if entering {
                hit.shading_normal
            } else {
                -hit.shading_normal
            };
            if n != own && dir.dot(facing) < 0.0 {
                dir -= 2.0 * dir.dot(facing) * facing;
            }
            let reflected = spawn_ray(hit.point, hit.normal, hit.error, dir);
            let share = m.reflective * fresnel.unwrap_or(1.0);
            if sample.spend(weight * share) {
                sample.counts.reflected += 1;
                let seen = self.trace(&reflected, next(share), medium, sample);
                color += share * seen;
            }
        }
        if wants_refraction {
            let share = m.transparency * (1.0 - fresnel.unwrap_or(0.0));
            if share > 0.0
                && let Some(dir) = refract(ray.direction, n, eta_from / eta_to)
                && sample.spend(weight * share)
            {
                let refracted = spawn_ray(hit.point, hit.normal, hit.error, dir);
                sample.counts.refracted += 1;
                let seen = self.trace(&refracted, next(share), &beyond, sample);
                color += share * seen;
            }
        }
        color
    }

    /// Adds what one light sample gives the hit, if the point sees it:
    /// diffuse and specular, filtered by what the shadow ray passes.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn add_light(
        &self,
        hit: &Intersection<C>,
        n: DVec3,
        view: DVec3,
        m: &Shading,
        light: &LightSample,
        counts: &mut RayCounts,
        color: &mut Rgb,
    ) {
        let l = light.to_light;
        let n_dot_l = n.dot(l);
        if n_dot_l <= 0.0 {
            return;
        }
        counts.shadow += 1;
        // From the point lifted to the smooth surface (the hit point
        // itself on flat surfaces), so that smooth meshes do not show
        // their facets where the shadow terminator crosses them.
        let from = hit.shadow_origin;
        let (shadow_ray, t_max) = match light.position {
            Some(p) => (spawn_ray_to(from, hit.normal, hit.error, p), 1.0),
            None => (spawn_ray(from, hit.normal, hit.error, l), f64::INFINITY),
        };
        let passed = self.scene.transmittance(&shadow_ray, t_max, hit.face);
        if passed == Rgb::ZERO {
            return;
        }
        *color += m.color * m.diffuse * light.diffuse * passed * n_dot_l;
        // r(n, v) = 2 (n·v) n - v, the view direction mirrored about n.
        let r = 2.0 * n.dot(view) * n - view;
        let r_dot_l = r.dot(l);
        if r_dot_l > 0.0 {
            *color += m.specular * light.specular * passed * m.specular_power(r_dot_l);
        }
    }

    /// The Phong terms at the hit: ambient, and diffuse plus specular from every
    /// sample of every light the point sees (`n` faces the viewer, `view`
    /// points to the viewer).
    fn local(
        &self,
        hit: &Intersection<C>,
        n: DVec3,
        view: DVec3,
        m: &Shading,
        sample: &mut Sample,
    ) -> Rgb {
        let scene = self.scene;
        let mut color = m.color * m.ambient * scene.ambient + m.emission;
        let point_key = u64::from(sample.points) << 32;
        sample.points += 1;
        let counts = &mut *sample.counts;
        for (index, light) in scene.lights.iter().enumerate() {
            let stream = point_key | index as u64;
            for i in 0..light.sample_count() {
                if let Some(light) = light.sample(i, hit.point, &sample.pixel, stream) {
                    self.add_light(hit, n, view, m, &light, counts, &mut color);
                }
            }
        }
        color
    }
}

/// A ray's place in a camera sample's tree: its recursion depth, its share
/// of the pixel, and how far its path has come from the camera to its origin.
#[derive(Clone, Copy, Debug)]
struct Path {
    depth: u32,
    weight: f64,
    travelled: f64,
}

/// The cone around a camera sample's ray, for filtering textures by the
/// ray's footprint (after Akenine-Möller et al. 2019, "Texture Level of
/// Detail Strategies for Real-Time Ray Tracing"): its radius at the camera
/// and its growth per unit of distance along the path. Reflections and
/// refractions keep the spread (curvature is not followed).
#[derive(Clone, Copy, Debug)]
struct Cone {
    radius: f64,
    spread: f64,
}

impl Cone {
    /// The cone of one of `samples` samples per pixel of a picture `height`
    /// pixels high: a pixel's half-size, shared among its samples.
    fn of_camera(camera: &Camera, width: u32, height: u32, samples: u32) -> Cone {
        let share = 1.0 / f64::from(samples.max(1)).sqrt();
        let half_pixel = camera.half_height() / f64::from(height.max(1)) * share;
        // The panoramas' angle per pixel, at the image's centre.
        let angular = |angle: f64, pixels: u32| Cone {
            radius: 0.0,
            spread: 0.5 * angle / f64::from(pixels.max(1)) * share,
        };
        match camera.projection() {
            Projection::Perspective { .. } => Cone {
                radius: 0.0,
                spread: half_pixel,
            },
            Projection::Orthographic { .. } => Cone {
                radius: half_pixel,
                spread: 0.0,
            },
            Projection::Fisheye { fov } => angular(fov, width.min(height)),
            Projection::Equirectangular => angular(std::f64::consts::PI, height),
        }
    }

    #[inline]
    fn radius(&self, distance: f64) -> f64 {
        self.radius + self.spread * distance
    }
}
