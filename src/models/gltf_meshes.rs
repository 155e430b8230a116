//! The meshes of a glTF file: its buffers read, its accessors checked and
//! decoded (each once, within a budget), its primitives made triangle meshes
//! (primitives of the same accessors sharing one; triangle lists, strips and
//! fans, with points and lines noted and not drawn) with their texture
//! coordinates (`TEXCOORD_0`, turned to v up: v = 1 − the file's v) and
//! tangents (`TANGENT`; computed from the coordinates where the file has
//! none) and vertex colours (`COLOR_0`, linear RGB as the specification
//! says; the alpha of an RGBA one is not used).

use super::gltf_checks::{self, Buffer, Use};
use super::{
    ModelError, ModelOptions, Place, Smoothing, VertexAttributes, build_textured_mesh, report_note,
};
use crate::geometry::Mesh;
use crate::input::FileId;
use crate::limits::{GLTF_DECODED_PER_BYTE, GLTF_MIN_DECODED};
use crate::math::{DVec2, DVec3};
use base64::Engine as _;
use gltf::accessor::{DataType, Iter};
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A mesh primitive as a node draws it.
#[derive(Clone, Debug)]
pub struct GltfMesh {
    /// The triangles, shared by every primitive of the same accessors.
    pub mesh: Arc<Mesh>,
    /// The index of its material in [`GltfScene::materials`](super::GltfScene::materials), if it has one.
    pub material: Option<usize>,
}

/// The meshes of every mesh of `gltf` by the mesh's index, each primitive
/// with the index of its material; `file_bytes` is the size of the model
/// file, which with its buffers' bounds what may be decoded. `reads_uv`
/// says, by material, whether its textures need texture coordinates.
pub(super) fn read_meshes(
    path: &Path,
    gltf: &gltf::Gltf,
    buffers: &Buffers,
    file_bytes: usize,
    reads_uv: &[bool],
    notes: &mut Vec<String>,
) -> Result<HashMap<usize, Vec<GltfMesh>>, ModelError> {
    let shown = path.display().to_string();
    // Every mesh once; nodes that use it share its primitives, and
    // primitives made of the same accessors share one mesh.
    let held = file_bytes.saturating_add(buffers.files_bytes);
    let allowed = GLTF_DECODED_PER_BYTE
        .saturating_mul(held)
        .max(GLTF_MIN_DECODED);
    let mut decoded = Decoded {
        buffers: &buffers.data,
        quantized: gltf_checks::quantized(gltf),
        checked: HashSet::new(),
        vec3: HashMap::new(),
        uvs: HashMap::new(),
        tangents: HashMap::new(),
        colors: HashMap::new(),
        indices: HashMap::new(),
        meshes: HashMap::new(),
        budget: allowed,
        allowed,
        held,
    };
    let mut meshes = HashMap::new();
    for mesh in gltf.meshes() {
        let mut parts = Vec::new();
        for (p, primitive) in mesh.primitives().enumerate() {
            let place = Place::Primitive {
                mesh: mesh.index(),
                primitive: p,
            };
            let name = mesh.name().map_or_else(
                || place.to_string(),
                // Made safe where it is printed (`report_note`).
                |n| format!("{n} (primitive {p})"),
            );
            let built = decoded
                .primitive(&primitive, &place, name, &shown, notes)
                .map_err(|m| ModelError::new(path, Some(place.clone()), m))?;
            let Some(mesh) = built else {
                continue;
            };
            let material = primitive.material().index();
            let textured = material.is_some_and(|i| reads_uv.get(i).copied().unwrap_or(false));
            if textured && primitive.get(&gltf::Semantic::TexCoords(0)).is_none() {
                notes.push(format!(
                    "{shown}: {place}: its material's textures are placed by texture \
                     coordinates (TEXCOORD_0), which it lacks; each shows one texel there"
                ));
            }
            parts.push(GltfMesh { mesh, material });
        }
        meshes.insert(mesh.index(), parts);
    }
    Ok(meshes)
}

/// A primitive's accessors (positions, normals, texture coordinates,
/// tangents, colours, indices) and mode: primitives alike share a mesh.
type PrimitiveKey = (
    usize,
    Option<usize>,
    Option<usize>,
    Option<usize>,
    Option<usize>,
    Option<usize>,
    u32,
);

/// A decoded accessor, shared by the primitives that use it (`None`: its
/// type cannot be read).
type Values<T> = Option<Arc<Vec<T>>>;

/// The accessors decoded so far, each once, and the meshes built of them.
struct Decoded<'a> {
    buffers: &'a [Buffer],
    quantized: bool,
    /// The accessors checked, with what they were checked for.
    checked: HashSet<(usize, u8)>,
    vec3: HashMap<usize, Values<DVec3>>,
    /// Texture coordinates, v up.
    uvs: HashMap<usize, Values<DVec2>>,
    tangents: HashMap<usize, Values<[f64; 4]>>,
    /// Vertex colours, linear RGB.
    colors: HashMap<usize, Values<[f32; 3]>>,
    indices: HashMap<usize, Arc<Vec<u32>>>,
    meshes: HashMap<PrimitiveKey, Arc<Mesh>>,
    /// How many more vertices and corners the meshes may take.
    budget: usize,
    /// The budget at the start, and the bytes it was made from.
    allowed: usize,
    held: usize,
}

impl Decoded<'_> {
    /// The mesh of a primitive (shared with the primitives of the same
    /// accessors), or `None` with a note if it has nothing to draw.
    fn primitive(
        &mut self,
        primitive: &gltf::Primitive,
        place: &Place,
        name: String,
        shown: &str,
        notes: &mut Vec<String>,
    ) -> Result<Option<Arc<Mesh>>, String> {
        let Some(position_accessor) = primitive.get(&gltf::Semantic::Positions) else {
            notes.push(format!("{shown}: {place}: has no positions, skipped"));
            return Ok(None);
        };
        let normal_accessor = primitive.get(&gltf::Semantic::Normals);
        let uv_accessor = primitive.get(&gltf::Semantic::TexCoords(0));
        let tangent_accessor = primitive.get(&gltf::Semantic::Tangents);
        let color_accessor = primitive.get(&gltf::Semantic::Colors(0));
        let index_accessor = primitive.indices();
        let mode = primitive.mode();
        let index = |a: &Option<gltf::Accessor>| a.as_ref().map(gltf::Accessor::index);
        let key = (
            position_accessor.index(),
            index(&normal_accessor),
            index(&uv_accessor),
            index(&tangent_accessor),
            index(&color_accessor),
            index(&index_accessor),
            mode.as_gl_enum(),
        );
        if let Some(mesh) = self.meshes.get(&key) {
            return Ok(Some(mesh.clone()));
        }
        // What the readers below would trust, checked first.
        let accessors = [
            Some((&position_accessor, Use::Positions)),
            normal_accessor.as_ref().map(|a| (a, Use::Normals)),
            uv_accessor.as_ref().map(|a| (a, Use::TexCoords)),
            tangent_accessor.as_ref().map(|a| (a, Use::Tangents)),
            color_accessor.as_ref().map(|a| (a, Use::Colors)),
            index_accessor.as_ref().map(|a| (a, Use::Indices)),
        ];
        for (accessor, what) in accessors.into_iter().flatten() {
            if self.checked.insert((accessor.index(), what as u8)) {
                gltf_checks::check_accessor(accessor, what, self.buffers, self.quantized)?;
            }
        }
        if !matches!(
            mode,
            gltf::mesh::Mode::Triangles
                | gltf::mesh::Mode::TriangleStrip
                | gltf::mesh::Mode::TriangleFan
        ) {
            notes.push(format!(
                "{shown}: {place}: {mode:?} primitives are not drawn"
            ));
            return Ok(None);
        }
        let Some(positions) = self.vec3(&position_accessor)? else {
            return Err("its positions cannot be read".into());
        };
        let normals = match &normal_accessor {
            Some(a) => self.vec3(a)?,
            None => None,
        };
        let uvs = match &uv_accessor {
            Some(a) => self.uvs(a)?,
            None => None,
        };
        let tangents = match &tangent_accessor {
            Some(a) => self.tangents(a)?,
            None => None,
        };
        let colors = match &color_accessor {
            Some(a) => self.colors(a)?,
            None => None,
        };
        let indices = match &index_accessor {
            Some(a) => Some(self.indices(a)?),
            None => None,
        };
        let corner = |i: usize| -> u32 {
            match &indices {
                Some(indices) => indices[i],
                // Checked below to fit.
                None => i as u32,
            }
        };
        let corners = indices.as_ref().map_or(positions.len(), |i| i.len());
        if u32::try_from(corners).is_err() {
            return Err(format!(
                "it has {corners} vertices, more than a mesh can number"
            ));
        }
        let count = match mode {
            gltf::mesh::Mode::Triangles => corners / 3,
            _ => corners.saturating_sub(2),
        };
        self.spend(3 * count)?;
        let mut triangles = Vec::new();
        triangles
            .try_reserve_exact(count)
            .map_err(|_| "not enough memory for its triangles".to_owned())?;
        match mode {
            gltf::mesh::Mode::Triangles => {
                triangles.extend(
                    (0..count).map(|t| [corner(3 * t), corner(3 * t + 1), corner(3 * t + 2)]),
                );
            }
            // The orders of the glTF spec (3.7.2.1): triangle i of a strip
            // is v(i), v(i + 1 + i % 2), v(i + 2 - i % 2), so every other
            // one turns back and all face one way. A triangle of a strip
            // that repeats an index is how strips are joined into one (and
            // keep their parity): dropped here, not counted as a flaw.
            gltf::mesh::Mode::TriangleStrip => triangles.extend(
                (0..count)
                    .map(|i| [corner(i), corner(i + 1 + i % 2), corner(i + 2 - i % 2)])
                    .filter(|&[a, b, c]| a != b && b != c && a != c),
            ),
            // Triangle i of a fan is v(i + 1), v(i + 2), v(0).
            _ => triangles.extend((0..count).map(|i| [corner(i + 1), corner(i + 2), corner(0)])),
        }
        let sources = Sources {
            positions: &positions,
            normals: normals.as_deref().map(Vec::as_slice),
            uvs: uvs.as_deref().map(Vec::as_slice),
            tangents: tangents.as_deref().map(Vec::as_slice),
            colors: colors.as_deref().map(Vec::as_slice),
        };
        let (vertices, attributes, triangles) = gather(&sources, triangles)?;
        self.spend(vertices.len())?;
        let loaded = build_textured_mesh(
            name,
            vertices,
            attributes,
            triangles,
            Smoothing::AsInFile,
            None,
        );
        notes.extend(report_note(shown, &loaded));
        self.meshes.insert(key, loaded.mesh.clone());
        Ok(Some(loaded.mesh))
    }

    /// Takes `n` from the budget of decoded vertices and corners.
    fn spend(&mut self, n: usize) -> Result<(), String> {
        match self.budget.checked_sub(n) {
            Some(left) => {
                self.budget = left;
                Ok(())
            }
            None => Err(format!(
                "the file's primitives come to more than {} vertices and triangle corners, \
                 {GLTF_DECODED_PER_BYTE} for each of the {} bytes the file and its buffers hold: \
                 its accessors are combined by too many primitives",
                self.allowed, self.held
            )),
        }
    }

    /// The values of a checked position or normal accessor, decoded once.
    fn vec3(&mut self, accessor: &gltf::Accessor) -> Result<Values<DVec3>, String> {
        if let Some(values) = self.vec3.get(&accessor.index()) {
            return Ok(values.clone());
        }
        // Charged before decoding: the cache keeps what it decodes.
        self.spend(accessor.count())?;
        let values = read_values::<3>(accessor, self.buffers)?
            .map(|v| Arc::new(v.into_iter().map(DVec3::from_array).collect()));
        self.vec3.insert(accessor.index(), values.clone());
        Ok(values)
    }

    /// The texture coordinates of a checked accessor, v turned up, decoded
    /// once.
    fn uvs(&mut self, accessor: &gltf::Accessor) -> Result<Values<DVec2>, String> {
        if let Some(values) = self.uvs.get(&accessor.index()) {
            return Ok(values.clone());
        }
        self.spend(accessor.count())?;
        // glTF's v runs down the picture from its top; the mesh's runs up.
        let values = read_values::<2>(accessor, self.buffers)?
            .map(|v| Arc::new(v.into_iter().map(|[s, t]| DVec2::new(s, 1.0 - t)).collect()));
        self.uvs.insert(accessor.index(), values.clone());
        Ok(values)
    }

    /// The tangents of a checked accessor, decoded once.
    fn tangents(&mut self, accessor: &gltf::Accessor) -> Result<Values<[f64; 4]>, String> {
        if let Some(values) = self.tangents.get(&accessor.index()) {
            return Ok(values.clone());
        }
        self.spend(accessor.count())?;
        let values = read_values::<4>(accessor, self.buffers)?.map(Arc::new);
        self.tangents.insert(accessor.index(), values.clone());
        Ok(values)
    }

    /// The colours of a checked accessor, RGB (an RGBA one's alpha left
    /// out), decoded once.
    fn colors(&mut self, accessor: &gltf::Accessor) -> Result<Values<[f32; 3]>, String> {
        if let Some(values) = self.colors.get(&accessor.index()) {
            return Ok(values.clone());
        }
        self.spend(accessor.count())?;
        // Held to 0..1 (a NaN as 0), as the other formats' colours are.
        let channel = |x: f64| {
            if x.is_nan() {
                0.0
            } else {
                x.clamp(0.0, 1.0) as f32
            }
        };
        let rgb = |c: &[f64]| [c[0], c[1], c[2]].map(channel);
        let values = if accessor.dimensions() == gltf::accessor::Dimensions::Vec4 {
            read_values::<4>(accessor, self.buffers)?.map(|v| v.iter().map(|c| rgb(c)).collect())
        } else {
            read_values::<3>(accessor, self.buffers)?.map(|v| v.iter().map(|c| rgb(c)).collect())
        };
        let values = values.map(Arc::new);
        self.colors.insert(accessor.index(), values.clone());
        Ok(values)
    }

    /// The values of a checked index accessor, decoded once.
    fn indices(&mut self, accessor: &gltf::Accessor) -> Result<Arc<Vec<u32>>, String> {
        if let Some(values) = self.indices.get(&accessor.index()) {
            return Ok(values.clone());
        }
        self.spend(accessor.count())?;
        let get = |b: gltf::Buffer| self.buffers.get(b.index()).map(|d| d.as_slice());
        let mut values = Vec::new();
        values
            .try_reserve_exact(accessor.count())
            .map_err(|_| "not enough memory for its indices".to_owned())?;
        match accessor.data_type() {
            DataType::U8 => values.extend(
                Iter::<u8>::new(accessor.clone(), get)
                    .into_iter()
                    .flatten()
                    .map(u32::from),
            ),
            DataType::U16 => values.extend(
                Iter::<u16>::new(accessor.clone(), get)
                    .into_iter()
                    .flatten()
                    .map(u32::from),
            ),
            _ => values.extend(
                Iter::<u32>::new(accessor.clone(), get)
                    .into_iter()
                    .flatten(),
            ),
        }
        let values = Arc::new(values);
        self.indices.insert(accessor.index(), values.clone());
        Ok(values)
    }
}

/// A primitive's vertex attributes as decoded (shared with the primitives
/// that use the same accessors).
struct Sources<'a> {
    positions: &'a [DVec3],
    normals: Option<&'a [DVec3]>,
    uvs: Option<&'a [DVec2]>,
    tangents: Option<&'a [[f64; 4]]>,
    colors: Option<&'a [[f32; 3]]>,
}

/// The vertices that `triangles` use, their attributes and the triangles
/// renumbered to them, when they use few of an accessor's vertices (which
/// may be shared by many primitives: copying them all for each would
/// multiply); else all of them. The mesh renumbers its vertices by first
/// use anyway, so it is the same either way.
type Gathered = (Vec<DVec3>, VertexAttributes, Vec<[u32; 3]>);

fn gather(sources: &Sources, mut triangles: Vec<[u32; 3]>) -> Result<Gathered, String> {
    let positions = sources.positions;
    if triangles.len().saturating_mul(3) >= positions.len() / 4 {
        let attributes = VertexAttributes {
            normals: sources.normals.map(copy).transpose()?,
            uvs: sources.uvs.map(copy).transpose()?,
            tangents: sources.tangents.map(copy).transpose()?,
            colors: sources.colors.map(copy).transpose()?,
        };
        return Ok((copy(positions)?, attributes, triangles));
    }
    // The old index of each vertex kept, in the new order.
    let mut renumbered: HashMap<u32, u32> = HashMap::new();
    let mut order = Vec::new();
    for index in triangles.iter_mut().flatten() {
        let i = *index as usize;
        // An index out of range stays so: the mesh counts its triangle.
        if i >= positions.len() {
            *index = u32::MAX;
            continue;
        }
        *index = *renumbered.entry(*index).or_insert_with(|| {
            order.push(i);
            (order.len() - 1) as u32
        });
    }
    // Attributes that do not match the positions one for one are not used.
    let count = positions.len();
    let attributes = VertexAttributes {
        normals: sources
            .normals
            .and_then(|v| pick(v, count, &order))
            .transpose()?,
        uvs: sources
            .uvs
            .and_then(|v| pick(v, count, &order))
            .transpose()?,
        tangents: sources
            .tangents
            .and_then(|v| pick(v, count, &order))
            .transpose()?,
        colors: sources
            .colors
            .and_then(|v| pick(v, count, &order))
            .transpose()?,
    };
    let vertices = pick(positions, count, &order)
        .transpose()?
        .unwrap_or_default();
    Ok((vertices, attributes, triangles))
}

/// A copy of `values`, or an error if memory runs out.
fn copy<T: Copy>(values: &[T]) -> Result<Vec<T>, String> {
    let mut out = Vec::new();
    out.try_reserve_exact(values.len())
        .map_err(|_| "not enough memory for its vertices".to_owned())?;
    out.extend_from_slice(values);
    Ok(out)
}

/// The values at the indices `order`, if there are `count` of them (one
/// per position).
fn pick<T: Copy>(values: &[T], count: usize, order: &[usize]) -> Option<Result<Vec<T>, String>> {
    (values.len() == count).then(|| {
        let mut out = Vec::new();
        out.try_reserve_exact(order.len())
            .map_err(|_| "not enough memory for its vertices".to_owned())?;
        out.extend(order.iter().map(|&i| values[i]));
        Ok(out)
    })
}

/// A file's buffers and where they came from.
pub(super) struct Buffers {
    /// The bytes of each buffer, by index.
    pub data: Vec<Buffer>,
    /// The files beside the model read for them, each once.
    pub files: Vec<PathBuf>,
    /// The bytes of those files together.
    pub files_bytes: usize,
}

/// The file's buffers: the binary chunk of a `.glb`, embedded `data:` URIs,
/// or files in the model's folder tree (each read once, however many
/// buffers name it).
pub(super) fn load_buffers(
    path: &Path,
    gltf: &mut gltf::Gltf,
    options: &ModelOptions,
) -> Result<Buffers, ModelError> {
    let blob = gltf.blob.take().map(Arc::new);
    let mut out = Buffers {
        data: Vec::new(),
        files: Vec::new(),
        files_bytes: 0,
    };
    // Buffers that name a file already read share its bytes.
    let mut by_uri: HashMap<String, Buffer> = HashMap::new();
    let mut by_id: HashMap<FileId, Buffer> = HashMap::new();
    for buffer in gltf.buffers() {
        let place = Some(Place::Key(format!("buffers[{}]", buffer.index())));
        let fail = |m: String| ModelError::new(path, place.clone(), m);
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => blob
                .clone()
                .ok_or_else(|| fail("refers to a binary chunk the file does not have".into()))?,
            gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
                let encoded = uri
                    .split_once(";base64,")
                    .map(|(_, d)| d)
                    .ok_or_else(|| fail("a data URI must be base64".into()))?;
                let data = base64::engine::general_purpose::STANDARD
                    .decode(encoded)
                    .map_err(|e| fail(format!("bad base64 data: {e}")))?;
                Arc::new(data)
            }
            gltf::buffer::Source::Uri(uri) => {
                // A URI, so `%20` stands for a space, `%2F` for a slash and
                // so on: decoded before it is looked for.
                let decoded = percent_encoding::percent_decode_str(uri)
                    .decode_utf8_lossy()
                    .into_owned();
                if let Some(data) = by_uri.get(&decoded) {
                    data.clone()
                } else {
                    let file =
                        super::read_reference(path, &decoded, options, |id| by_id.contains_key(id))
                            .map_err(fail)?;
                    let known = file.id.as_ref().and_then(|id| by_id.get(id)).cloned();
                    let data = match known {
                        Some(data) => data,
                        None => {
                            out.files_bytes = out.files_bytes.saturating_add(file.bytes.len());
                            out.files.push(file.shown);
                            let data = Arc::new(file.bytes);
                            if let Some(id) = file.id {
                                by_id.insert(id, data.clone());
                            }
                            data
                        }
                    };
                    by_uri.insert(decoded, data.clone());
                    data
                }
            }
        };
        if data.len() < buffer.length() {
            return Err(fail(format!(
                "holds {} bytes, the file says {}",
                data.len(),
                buffer.length()
            )));
        }
        out.data.push(data);
    }
    Ok(out)
}

/// The `N`-component values of a checked accessor, as `f64`: floats as
/// they are, integers (`KHR_mesh_quantization`, or normalized texture
/// coordinates) as they are or, for a normalized accessor, mapped to 0..1
/// (unsigned) or -1..1 (signed) as the glTF specification says. `None` for
/// a type no use allows.
pub(super) fn read_values<const N: usize>(
    accessor: &gltf::Accessor,
    buffers: &[Buffer],
) -> Result<Option<Vec<[f64; N]>>, String>
where
    [f32; N]: gltf::accessor::Item,
    [i8; N]: gltf::accessor::Item,
    [u8; N]: gltf::accessor::Item,
    [i16; N]: gltf::accessor::Item,
    [u16; N]: gltf::accessor::Item,
{
    let normalized = accessor.normalized();
    // The largest value of each integer type, by which a normalized one is
    // divided.
    let scaled = |x: f64, largest: f64| {
        if normalized {
            (x / largest).max(-1.0)
        } else {
            x
        }
    };
    match accessor.data_type() {
        DataType::F32 => read(accessor, buffers, |x: f32| f64::from(x)),
        DataType::I8 => read(accessor, buffers, |x: i8| scaled(f64::from(x), 127.0)),
        DataType::U8 => read(accessor, buffers, |x: u8| scaled(f64::from(x), 255.0)),
        DataType::I16 => read(accessor, buffers, |x: i16| scaled(f64::from(x), 32767.0)),
        DataType::U16 => read(accessor, buffers, |x: u16| scaled(f64::from(x), 65535.0)),
        // Not allowed for any vertex attribute read (`Use::allows`).
        DataType::U32 => Ok(None),
    }
}

/// The values of `accessor` read as `[T; N]`, each component by `value`.
fn read<T: Copy, const N: usize>(
    accessor: &gltf::Accessor,
    buffers: &[Buffer],
    value: impl Fn(T) -> f64,
) -> Result<Option<Vec<[f64; N]>>, String>
where
    [T; N]: gltf::accessor::Item,
{
    let Some(items) = Iter::<[T; N]>::new(accessor.clone(), |b| {
        buffers.get(b.index()).map(|d| d.as_slice())
    }) else {
        return Ok(None);
    };
    let mut out = Vec::new();
    out.try_reserve_exact(accessor.count())
        .map_err(|_| format!("not enough memory for accessor {}", accessor.index()))?;
    out.extend(items.map(|v| v.map(&value)));
    Ok(Some(out))
}
