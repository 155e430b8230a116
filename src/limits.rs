//! Bounds on what a scene may ask for, so that a hostile or mistaken file cannot
//! exhaust memory or time. Each is generous for real work and can be raised from
//! the command line by a user who means it; an error names the limit and its flag.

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
    /// The most shapes whose bounds may overlap at one point, every instanced
    /// copy counted (`--max-overlap`): copies in one place cannot be culled
    /// by the BVH, so each ray there meets them all.
    pub max_overlap: u64,
    /// The most memory a frame may need, in bytes (`--max-memory`): its pixels,
    /// the AOVs asked for and the encoding of the output.
    pub max_frame_bytes: u64,
    /// The most reflected and refracted rays one camera sample may spawn
    /// (`--max-rays-per-sample`); a sample that reaches it traces no more.
    pub max_rays_per_sample: u32,
    /// The most pixels a texture picture may have (`--max-texture-pixels`):
    /// a decoded texture takes 1 to 16 bytes a pixel, and a third more for
    /// its mip-maps.
    pub max_texture_pixels: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_pixels: 1 << 26,
            max_samples: 4096,
            max_scene_bytes: 1 << 30,
            max_alias_expansion: 8,
            max_shapes: 100_000_000,
            max_overlap: 100_000,
            max_frame_bytes: 4 << 30,
            max_rays_per_sample: 1 << 16,
            max_texture_pixels: 1 << 28,
        }
    }
}

/// The largest width or height of a picture, whatever the limits.
pub const MAX_IMAGE_SIDE: u32 = 65_536;

/// The deepest recursion a ray may take, whatever the limits.
pub const MAX_DEPTH: u32 = 1_000;

/// The deepest nesting of groups and instances accepted, in scene files and
/// model files alike; traversal recurses once per level of instancing.
pub const MAX_NESTING: usize = 256;

/// The most shapes one CSG object may hold once its groups and instances
/// are flattened: each is copied into the object, with its 256-byte
/// transform if it is moved.
pub const MAX_CSG_LEAVES: usize = 1 << 20;

/// How far the overlap bound of a compiled scene is counted: beyond it a
/// scene is known only to overlap more.
pub const OVERLAP_COUNTED: u64 = 1 << 24;

impl Limits {
    /// Checks image settings against the limits; the message names the flag
    /// that raises the limit.
    pub fn check_image(&self, width: u32, height: u32, samples: u32) -> Result<(), String> {
        self.check_pixels(width, height)?;
        self.check_samples(samples)
    }

    /// Checks how many shapes a compiled scene draws (`drawn`, instances
    /// expanded, saturating) and how many overlap in one place (`overlap`,
    /// counted up to [`OVERLAP_COUNTED`]).
    pub fn check_scene(&self, drawn: u64, overlap: u64) -> Result<(), String> {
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
        self.check_overlap(overlap)
    }

    /// Checks how many shapes overlap at one point of a compiled scene.
    pub fn check_overlap(&self, overlap: u64) -> Result<(), String> {
        // Beyond what is counted, a limit as high is taken at its word.
        let counted = OVERLAP_COUNTED;
        if overlap > self.max_overlap && self.max_overlap < counted {
            return Err(format!(
                "{} shapes overlap in one place once instances are expanded, more than the \
                 limit of {}: every ray there would meet them all (raise it with --max-overlap)",
                if overlap > counted {
                    format!("more than {counted}")
                } else {
                    format!("up to {}", overlap)
                },
                self.max_overlap
            ));
        }
        Ok(())
    }

    /// Checks the memory a frame of `width` × `height` needs with `channels`
    /// 32-bit channels per pixel (3 for colour, more with AOVs).
    pub fn check_frame_memory(&self, width: u32, height: u32, channels: u32) -> Result<(), String> {
        let bytes = frame_bytes(width, height, channels);
        if bytes > self.max_frame_bytes {
            return Err(format!(
                "a {width}x{height} picture with {channels} channels needs about {} MiB of memory \
                 to render and write, more than the limit of {} MiB (raise it with --max-memory)",
                bytes >> 20,
                self.max_frame_bytes >> 20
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

/// An estimate of the memory a frame needs: the rendered rows, the frame they
/// are gathered into, and the encoder's copy, each of 4 bytes per channel.
#[must_use]
pub fn frame_bytes(width: u32, height: u32, channels: u32) -> u64 {
    u64::from(width) * u64::from(height) * u64::from(channels) * 4 * 3
}

/// The most material libraries one OBJ file may name; later ones are noted
/// and skipped.
pub const MAX_MTL_LIBRARIES: usize = 1000;

/// How many vertices and triangle corners a glTF file's meshes may decode to
/// for each byte the file and its buffers hold. A file whose primitives share
/// nothing comes to at most one (an index takes a byte or more, a vertex
/// three); primitives that combine shared accessors differently decode them
/// again, and past this many times a small file would take gigabytes. The
/// keys of its animations share the same budget.
pub const GLTF_DECODED_PER_BYTE: usize = 4;

/// What any glTF file may decode to, however small.
pub const GLTF_MIN_DECODED: usize = 1 << 20;

/// The longest `--checkpoint-interval`: a year.
pub const MAX_CHECKPOINT_INTERVAL_SECONDS: f64 = 365.0 * 24.0 * 3600.0;

/// Neighbours the overlap bound visits per collection at most. Only
/// collections of very many members that nearly all meet (a starburst of long
/// thin shapes) come near it; beyond it the bound is the largest found so
/// far, which is less.
pub const OVERLAP_VISITS: u64 = 1 << 26;

/// The most planes a polyhedron may have: building it cuts each plane by all
/// the others, and at worst tries every triple, to find its corners and bounds.
pub const MAX_PLANES: usize = 256;

/// The most samples a heightfield's picture may have (2048 × 2048, or any
/// other shape of that many): each sample becomes a vertex with its normal
/// and two triangles of a mesh, and while the mesh and its hierarchy are
/// built it takes about 450 bytes (measured: 1.9 GB at the peak for a
/// picture of this many).
pub const MAX_HEIGHTFIELD_SAMPLES: u64 = 1 << 22;

/// The most corners of a polygon cut by ear clipping; larger ones are cut as
/// a fan, as if convex (a polygon that large in a model file is nearly always
/// a convex cap, and long thin ears make clipping slow).
pub const MAX_CLIPPED: usize = 256;

/// The most nested levels of sequences and mappings in a YAML or JSON scene:
/// the reader's stack.
pub const MAX_YAML_NESTING: usize = 512;

/// The most values any scene may stand for once its aliases are expanded,
/// however small the file (`max_alias_expansion` times the values it
/// stores, if that is more).
pub const MIN_ALIAS_EXPANSION: u64 = 1_000_000;
