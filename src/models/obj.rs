//! Wavefront OBJ with its MTL materials, read by tobj in double precision
//! (in `f32`, coordinates near a million would move by up to 0.03).
//!
//! Materials map to Phong as follows: `Kd` is the colour (diffuse weight 1),
//! `Ks` the specular colour, `Ns` the shininess, `d` (dissolve) gives
//! transparency `1 - d`, `Ni` the index of refraction and `Ke` the emission;
//! illumination models 3 and above (ray-traced reflection) make the surface
//! reflect by the mean of `Ks`. `Ka` is not used. The libraries (`mtllib`)
//! are read by `mtl.rs`, each once, and only from the OBJ's own folder tree
//! or a folder the user allows; one that cannot be read is a warning.
//!
//! Texture coordinates (`vt`, v up) go with the mesh. Pictures are placed
//! by them: `map_Kd` (sRGB, times `Kd`) is the colour, `map_Ke` (sRGB,
//! times `Ke`, or 1 without one) the emission, `bump` or `map_Bump` (linear
//! heights, the mean of their channels, `-bm` the steepness) a bump map,
//! `norm` (linear) a tangent-space normal map; `-clamp on` clamps instead of
//! repeating. A picture's path is relative to its library's folder (with
//! `\` read as `/`, as Windows exporters write it) and is read as the
//! library is, each file once (and decoded once for each encoding); one that
//! cannot be read is a warning and the material goes without it, while one
//! that is read but cannot be decoded, or has more than
//! `--max-texture-pixels` pixels, is an error naming the library's line.

use super::mtl::{MapStatement, MapUse};
use super::{
    MeshFile, ModelError, ModelOptions, Place, Smoothing, VertexAttributes, build_textured_mesh,
    decode_texture, mtl, read_reference, sniff_kind,
};
use crate::input::FileId;
use crate::limits::MAX_MTL_LIBRARIES;
use crate::material::{Bump, Material, NormalMap, Textures};
use crate::math::{DVec2, DVec3, srgb_to_linear};
use crate::text::{NAME_CHARS, for_terminal};
use crate::texture::{Encoding, ImageMap, Mapping, Paints, Pattern, PatternKind, Texture, Wrap};
use std::cell::RefCell;
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;

pub(super) fn load(
    path: &Path,
    bytes: &[u8],
    smoothing: Smoothing,
    options: &ModelOptions,
) -> Result<MeshFile, ModelError> {
    // tobj reads line by line into strings, so bytes that are not UTF-8 end
    // its read with no more said: say where they are.
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let line = bytes[..e.valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1;
        ModelError::new(path, Some(Place::Line(line)), "is not UTF-8 text")
    })?;
    // tobj does arithmetic on face indices as written; out of range, it
    // overflows or reads the wrong vertex, so they are checked first.
    check_faces(text).map_err(|(line, m)| ModelError::new(path, Some(Place::Line(line)), m))?;
    let tobj_options = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ..tobj::LoadOptions::default()
    };
    // Material libraries are read here (tobj asks for each `mtllib`), from
    // the model's folder tree only, each once.
    let libraries = RefCell::new(Libraries {
        model: path,
        options,
        materials: Vec::new(),
        asked: HashSet::new(),
        seen: Vec::new(),
        read: Vec::new(),
        pictures: HashMap::new(),
        failures: Vec::new(),
        warnings: Vec::new(),
        fatal: None,
    });
    let result = tobj::load_obj_buf(&mut text.as_bytes(), &tobj_options, |name| {
        libraries.borrow_mut().load(name)
    });
    let libraries = libraries.into_inner();
    if let Some(fatal) = libraries.fatal {
        return Err(fatal);
    }
    // tobj lines vertex colours up with vertices by count alone: a file
    // that colours some vertices and not others would shift them (and may
    // fail for it, where this says why).
    let colours = || {
        check_colours(text).map_err(|(line, m)| ModelError::new(path, Some(Place::Line(line)), m))
    };
    let (models, _) = result.map_err(|e| match e {
        tobj::LoadError::FaceColorOutOfBounds => {
            colours().err().unwrap_or_else(|| locate(path, text, e))
        }
        e => locate(path, text, e),
    })?;
    colours()?;
    let mut notes = libraries.warnings;
    let materials = libraries.materials;
    // A missing or broken .mtl leaves the meshes without materials (they
    // take the scene's), which the user hears about.
    if !libraries.failures.is_empty() {
        notes.push(material_library_note(
            path,
            &libraries.failures,
            materials.is_empty(),
        ));
    } else if models.iter().any(|m| m.mesh.material_id.is_none()) {
        // Faces without a material from a library that was read: their
        // `usemtl` names one it lacks.
        notes.extend(unknown_material_note(path, text, &materials));
    }
    let mut out = Vec::with_capacity(models.len());
    for model in models {
        let m = model.mesh;
        let vertices: Vec<DVec3> = m
            .positions
            .chunks_exact(3)
            .map(|p| DVec3::new(p[0], p[1], p[2]))
            .collect();
        let normals = (m.normals.len() == m.positions.len() && !m.normals.is_empty()).then(|| {
            m.normals
                .chunks_exact(3)
                .map(|n| DVec3::new(n[0], n[1], n[2]))
                .collect()
        });
        // With one index per corner, tobj gives two numbers per vertex.
        let uvs = (m.texcoords.len() == 2 * vertices.len() && !m.texcoords.is_empty()).then(|| {
            m.texcoords
                .chunks_exact(2)
                .map(|t| DVec2::new(t[0], t[1]))
                .collect()
        });
        // Three numbers per vertex, 0..1 and sRGB-encoded as exporters
        // write them (the colours shown on screen): made linear here.
        let colors = (m.vertex_color.len() == m.positions.len() && !m.vertex_color.is_empty())
            .then(|| {
                m.vertex_color
                    .chunks_exact(3)
                    .map(|c| [c[0], c[1], c[2]].map(|x| srgb_to_linear(x.clamp(0.0, 1.0)) as f32))
                    .collect()
            });
        let triangles = m
            .indices
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .collect();
        let material = m
            .material_id
            .and_then(|i| materials.get(i))
            .map(|(_, m)| m.clone());
        let attributes = VertexAttributes {
            normals,
            uvs,
            tangents: None,
            colors,
        };
        out.push(build_textured_mesh(
            model.name, vertices, attributes, triangles, smoothing, material,
        ));
    }
    Ok(MeshFile {
        meshes: out,
        material_notes: notes.clone(),
        notes,
        also_read: libraries.read,
    })
}

/// The material libraries of one OBJ file, as tobj asks for them.
struct Libraries<'a> {
    model: &'a Path,
    options: &'a ModelOptions,
    /// The materials of the libraries read, with their names, in the order
    /// tobj numbers them.
    materials: Vec<(String, Material)>,
    /// The references asked for so far: each is read once.
    asked: HashSet<String>,
    /// The identities of the libraries read.
    seen: Vec<FileId>,
    /// The libraries and pictures read, as the model names them.
    read: Vec<PathBuf>,
    /// The pictures decoded, by file and whether read as sRGB.
    pictures: HashMap<(FileId, bool), Arc<Texture>>,
    /// Why libraries could not be used.
    failures: Vec<String>,
    /// What was adjusted in the libraries read.
    warnings: Vec<String>,
    /// A value no material may have: the model is refused.
    fatal: Option<ModelError>,
}

impl Libraries<'_> {
    fn load(&mut self, name: &Path) -> tobj::MTLLoadResult {
        let reference = name.to_string_lossy().into_owned();
        let nothing_more = || tobj::load_mtl_buf(&mut &b""[..]);
        if self.fatal.is_some() || self.asked.contains(&reference) {
            return nothing_more();
        }
        // Each library costs a look at the disk: an OBJ of a million
        // `mtllib` lines would take minutes.
        if self.asked.len() >= MAX_MTL_LIBRARIES {
            // Said once: the name taken in makes the set larger than the cap.
            if self.asked.len() == MAX_MTL_LIBRARIES {
                self.failures.push(format!(
                    "only the first {MAX_MTL_LIBRARIES} material libraries are read"
                ));
                self.asked.insert(reference);
            }
            return nothing_more();
        }
        self.asked.insert(reference.clone());
        let library = match read_reference(self.model, &reference, self.options, |id| {
            self.seen.contains(id)
        }) {
            Ok(library) => library,
            Err(why) => {
                self.failures.push(why);
                return Err(tobj::LoadError::OpenFileFailed);
            }
        };
        if let Some(id) = library.id {
            if self.seen.contains(&id) {
                return nothing_more();
            }
            self.seen.push(id);
        }
        let shown = for_terminal(&library.shown.display().to_string(), 1024);
        let text = match std::str::from_utf8(&library.bytes) {
            Ok(text) => text,
            Err(e) => {
                let valid = &library.bytes[..e.valid_up_to()];
                let line = valid.iter().filter(|&&b| b == b'\n').count() + 1;
                self.failures
                    .push(format!("{shown}: line {line}: is not UTF-8 text"));
                return Err(tobj::LoadError::ReadError);
            }
        };
        match mtl::read(text, &shown) {
            Err(mtl::Fault::Syntax(line, m)) => {
                self.failures.push(format!("{shown}: line {line}: {m}"));
                Err(tobj::LoadError::MaterialParseError)
            }
            Err(mtl::Fault::Value(line, m)) => {
                let place = Some(Place::Line(line));
                self.fatal = Some(ModelError::new(&library.shown, place, m));
                Err(tobj::LoadError::MaterialParseError)
            }
            Ok(mut read) => {
                self.read.push(library.shown.clone());
                for ((_, material), maps) in read.materials.iter_mut().zip(&read.maps) {
                    if let Err(e) = self.attach(&reference, &library.shown, material, maps) {
                        self.fatal = Some(e);
                        return Err(tobj::LoadError::MaterialParseError);
                    }
                }
                self.warnings.extend(read.warnings);
                // tobj needs the names (and its own map of them) to find the
                // materials `usemtl` names: it reads them from a library of
                // names only.
                let names: String = read
                    .materials
                    .iter()
                    .map(|(name, _)| format!("newmtl {name}\n"))
                    .collect();
                self.materials.extend(read.materials);
                tobj::load_mtl_buf(&mut names.as_bytes())
            }
        }
    }
}

impl Libraries<'_> {
    /// Gives `material` the pictures its statements `maps` name, read
    /// relative to its library (`library` as the model names it, at
    /// `library_path`).
    fn attach(
        &mut self,
        library: &str,
        library_path: &Path,
        material: &mut Material,
        maps: &[MapStatement],
    ) -> Result<(), ModelError> {
        let mut textures = Textures::default();
        for map in maps {
            let encoding = match map.usage {
                MapUse::Color | MapUse::Emission => Encoding::Srgb,
                MapUse::Bump | MapUse::Normal => Encoding::Linear,
            };
            let Some(picture) = self.picture(library, library_path, map, encoding)? else {
                continue;
            };
            let mut image = ImageMap::new(picture, Mapping::Uv);
            if map.clamp {
                image.wrap = [Wrap::Clamp; 2];
            }
            image.factor = map.factor;
            let pattern = Pattern::new(PatternKind::Image(image.clone()), Paints::Own);
            match map.usage {
                MapUse::Color => {
                    material.color = pattern.mean();
                    textures.color = Some(pattern);
                }
                MapUse::Emission => {
                    material.emission = pattern.mean();
                    textures.emission = Some(pattern);
                }
                MapUse::Bump => {
                    textures.bump = Some(Bump {
                        amount: map.bump,
                        pattern,
                    });
                }
                MapUse::Normal => {
                    textures.normal_map = Some(NormalMap {
                        map: image,
                        scale: 1.0,
                    });
                }
            }
        }
        let any = textures.color.is_some()
            || textures.emission.is_some()
            || textures.bump.is_some()
            || textures.normal_map.is_some();
        if any {
            material.textures = Some(Arc::new(textures));
        }
        Ok(())
    }

    /// The picture `map` names, decoded as `encoding` says (each file once
    /// per encoding); `None`, with a warning, if it cannot be read.
    fn picture(
        &mut self,
        library: &str,
        library_path: &Path,
        map: &MapStatement,
        encoding: Encoding,
    ) -> Result<Option<Arc<Texture>>, ModelError> {
        let reference = beside(library, &map.file);
        let srgb = encoding == Encoding::Srgb;
        let shown_library = for_terminal(&library_path.display().to_string(), 1024);
        let statement = format!(
            "`{} {}`",
            for_terminal(&map.keyword, NAME_CHARS),
            for_terminal(&map.file, NAME_CHARS)
        );
        let known = |id: &FileId| self.pictures.contains_key(&(id.clone(), srgb));
        let file = match read_reference(self.model, &reference, self.options, known) {
            Ok(file) => file,
            Err(why) => {
                self.warnings.push(format!(
                    "{shown_library}: line {}: {statement}: {why}; the material goes without it",
                    map.line
                ));
                return Ok(None);
            }
        };
        let key = file.id.clone().map(|id| (id, srgb));
        if let Some(known) = key.as_ref().and_then(|k| self.pictures.get(k)) {
            return Ok(Some(known.clone()));
        }
        let extension = Path::new(&reference)
            .extension()
            .map(|e| e.to_string_lossy().into_owned());
        let kind = sniff_kind(&file.bytes).map(str::to_owned).or(extension);
        let decoded = match kind {
            Some(kind) => decode_texture(
                &file.bytes,
                &kind,
                encoding,
                self.options.max_texture_pixels,
            ),
            None => Err("not a PNG, JPEG or OpenEXR picture".into()),
        };
        let picture = decoded.map(Arc::new).map_err(|m| {
            ModelError::new(
                library_path,
                Some(Place::Line(map.line)),
                format!(
                    "{statement} (tried {}): {m}",
                    for_terminal(&file.shown.display().to_string(), 1024)
                ),
            )
        })?;
        // A file decoded for the other encoding was read already.
        let read_before = file
            .id
            .as_ref()
            .is_some_and(|id| self.pictures.keys().any(|(known, _)| known == id));
        if !read_before {
            self.read.push(file.shown);
        }
        if let Some(key) = key {
            self.pictures.insert(key, picture.clone());
        }
        Ok(Some(picture))
    }
}

/// The path of `file`, named in the library `library` (as the model names
/// it), as the model would name it: in the library's folder.
fn beside(library: &str, file: &str) -> String {
    // Windows exporters separate folders with backslashes.
    let file = file.replace('\\', "/");
    match Path::new(library).parent() {
        Some(folder) if !folder.as_os_str().is_empty() => {
            folder.join(file).to_string_lossy().into_owned()
        }
        _ => file,
    }
}

/// Checks the vertex indices of every face (and line) against the vertices,
/// texture coordinates and normals the file has (for negative indices, those
/// before the face), giving the line and the corner of the first that is
/// out of range or not an index.
fn check_faces(text: &str) -> Result<(), (usize, String)> {
    let kind = |word: Option<&str>| match word {
        Some("v") => Some(0),
        Some("vt") => Some(1),
        Some("vn") => Some(2),
        _ => None,
    };
    let mut total = [0u64; 3];
    for line in text.lines() {
        if let Some(k) = kind(line.split_whitespace().next()) {
            total[k] += 1;
        }
    }
    let mut before = [0u64; 3];
    for (i, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        let first = words.next();
        if let Some(k) = kind(first) {
            before[k] += 1;
        } else if matches!(first, Some("f" | "l")) {
            for corner in words {
                check_corner(corner, &before, &total).map_err(|m| (i + 1, m))?;
            }
        }
    }
    Ok(())
}

/// Checks that either every `v` line gives a colour (`v x y z r g b`) or
/// none does, and that colours are finite numbers; the line of the first
/// that breaks this, and why.
fn check_colours(text: &str) -> Result<(), (usize, String)> {
    // The first vertex's line, and whether it has a colour.
    let mut first: Option<(usize, bool)> = None;
    for (i, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        if words.next() != Some("v") {
            continue;
        }
        let words: Vec<&str> = words.collect();
        let coloured = words.len() == 6;
        if coloured
            && !words[3..]
                .iter()
                .all(|w| w.parse::<f64>().is_ok_and(f64::is_finite))
        {
            return Err((
                i + 1,
                "a vertex colour needs three finite numbers r g b (0..1)".into(),
            ));
        }
        match first {
            None => first = Some((i + 1, coloured)),
            Some((at, had)) if had != coloured => {
                let (this, that) = if had { ("no", "a") } else { ("a", "no") };
                return Err((
                    i + 1,
                    format!(
                        "this vertex has {this} colour but the first (line {at}) has {that} \
                         colour: give every `v` a colour (x y z r g b) or none"
                    ),
                ));
            }
            Some(_) => {}
        }
    }
    Ok(())
}

fn check_corner(corner: &str, before: &[u64; 3], total: &[u64; 3]) -> Result<(), String> {
    const WHAT: [&str; 3] = ["vertex", "texture coordinate", "normal"];
    let shown = || for_terminal(corner, NAME_CHARS);
    let parts: Vec<&str> = corner.split('/').collect();
    if parts.len() > 3 {
        return Err(not_a_corner(&shown()));
    }
    for (k, part) in parts.iter().enumerate() {
        if part.is_empty() && k > 0 {
            continue;
        }
        let Ok(index) = part.parse::<i64>() else {
            return Err(not_a_corner(&shown()));
        };
        if index == 0 {
            return Err(format!(
                "`{}` has the index 0; OBJ counts from 1 (and back from -1)",
                shown()
            ));
        }
        // tobj passes over the indices of what the file has none of.
        if k > 0 && total[k] == 0 {
            continue;
        }
        let (n, has) = if index < 0 {
            (before[k], "the lines before it define")
        } else {
            (total[k], "the file defines")
        };
        if index.unsigned_abs() > n {
            return Err(format!(
                "`{}` names {} {index}, but {has} {n}",
                shown(),
                WHAT[k]
            ));
        }
    }
    Ok(())
}

fn not_a_corner(corner: &str) -> String {
    format!(
        "expected face corners of vertex indices (`v`, `v/vt`, `v//vn` or `v/vt/vn`), \
         found `{corner}`"
    )
}

/// Says which `usemtl` lines name a material the libraries do not have
/// (tobj leaves their faces without one, so they take the scene's).
fn unknown_material_note(
    path: &Path,
    text: &str,
    materials: &[(String, Material)],
) -> Option<String> {
    if !text.contains("usemtl") {
        return None;
    }
    // tobj takes the name as the rest of the line after the first space.
    let known: HashSet<&str> = materials.iter().map(|(name, _)| name.as_str()).collect();
    let unknown: Vec<(usize, &str)> = text
        .lines()
        .enumerate()
        .filter(|(_, l)| l.split_whitespace().next() == Some("usemtl"))
        .filter_map(|(i, l)| Some((i, l.split_once(' ')?.1.trim())))
        .filter(|(_, name)| !known.contains(name))
        .collect();
    let (line, name) = unknown.first()?;
    let others = match unknown.len() - 1 {
        0 => String::new(),
        1 => " (and 1 more `usemtl` line)".to_owned(),
        n => format!(" (and {n} more `usemtl` lines)"),
    };
    let names = materials.iter().map(|(name, _)| name.as_str());
    let shown = |n: &str| for_terminal(n, NAME_CHARS);
    let known = if materials.is_empty() {
        "the file has no materials".to_owned()
    } else if let Some(near) = crate::text::closest(name, names.clone()) {
        format!("did you mean `{}`?", shown(near))
    } else {
        let list: Vec<String> = names.take(5).map(|n| format!("`{}`", shown(n))).collect();
        let more = if materials.len() > 5 { ", ..." } else { "" };
        format!("the file has {}{more}", list.join(", "))
    };
    Some(format!(
        "{}: line {}: `usemtl {}` names no material ({known}){others}; \
         those faces take the scene's material",
        path.display(),
        line + 1,
        shown(name)
    ))
}

/// Says that material libraries (`mtllib`) could not be used, and why.
fn material_library_note(path: &Path, failures: &[String], none_read: bool) -> String {
    const SHOWN: usize = 3;
    let mut listed = failures[..failures.len().min(SHOWN)].join("; ");
    if failures.len() > SHOWN {
        listed.push_str(&format!("; and {} more", failures.len() - SHOWN));
    }
    let failures = listed;
    if none_read {
        format!(
            "{}: its materials could not be read ({}); its meshes get the scene's material",
            path.display(),
            failures
        )
    } else {
        format!(
            "{}: some of its material libraries could not be read ({}); the faces that use \
             their materials get the scene's material",
            path.display(),
            failures
        )
    }
}

/// tobj reports what went wrong but not where: find the first line of the
/// kind the error is about that does not parse, so the message can name it.
fn locate(path: &Path, text: &str, e: tobj::LoadError) -> ModelError {
    let prefix = match e {
        tobj::LoadError::PositionParseError
        | tobj::LoadError::ScalingByZeroError
        | tobj::LoadError::ColorParseError => Some("v"),
        tobj::LoadError::NormalParseError => Some("vn"),
        tobj::LoadError::TexcoordParseError => Some("vt"),
        tobj::LoadError::FaceParseError
        | tobj::LoadError::InvalidPolygon
        | tobj::LoadError::FaceVertexOutOfBounds
        | tobj::LoadError::FaceNormalOutOfBounds
        | tobj::LoadError::FaceTexCoordOutOfBounds => Some("f"),
        tobj::LoadError::MaterialParseError => Some("usemtl"),
        _ => None,
    };
    let counts = counts(text);
    let line = prefix.and_then(|p| {
        text.lines().position(|l| {
            let mut words = l.split_whitespace();
            words.next() == Some(p) && !line_is_valid(p, words.collect(), &counts)
        })
    });
    let message = match e {
        tobj::LoadError::ScalingByZeroError => {
            "a vertex's weight (its fourth number) is 0".to_owned()
        }
        tobj::LoadError::ColorParseError => {
            "a vertex needs 3 numbers, 4 (with a weight) or 6 (with a colour)".to_owned()
        }
        e => e.to_string(),
    };
    ModelError::new(path, line.map(|l| Place::Line(l + 1)), message)
}

/// How many positions, texture coordinates and normals the file defines.
fn counts(text: &str) -> [usize; 3] {
    let mut c = [0; 3];
    for l in text.lines() {
        match l.split_whitespace().next() {
            Some("v") => c[0] += 1,
            Some("vt") => c[1] += 1,
            Some("vn") => c[2] += 1,
            _ => {}
        }
    }
    c
}

fn line_is_valid(kind: &str, words: Vec<&str>, counts: &[usize; 3]) -> bool {
    let numbers = |min: usize, max: usize| {
        (min..=max).contains(&words.len()) && words.iter().all(|w| w.parse::<f64>().is_ok())
    };
    match kind {
        // x y z, x y z w (w not 0: tobj divides by it), or x y z r g b.
        "v" => match words.len() {
            3 | 6 => words[..3].iter().all(|w| w.parse::<f64>().is_ok()),
            4 => numbers(4, 4) && words[3].parse::<f64>().is_ok_and(|w| w != 0.0),
            _ => false,
        },
        // tobj reads the first two or three numbers and passes over the rest.
        "vt" => words.len() >= 2 && words[..2].iter().all(|w| w.parse::<f64>().is_ok()),
        "vn" => words.len() >= 3 && words[..3].iter().all(|w| w.parse::<f64>().is_ok()),
        "usemtl" => !words.is_empty(),
        "f" => {
            words.len() >= 3
                && words.iter().all(|w| {
                    w.split('/').enumerate().all(|(k, part)| {
                        part.is_empty() && k > 0
                            || part.parse::<i64>().is_ok_and(|i| {
                                let n = counts[k.min(2)] as u64;
                                i != 0 && i.unsigned_abs() <= n
                            })
                    })
                })
        }
        _ => true,
    }
}
