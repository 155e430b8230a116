//! STL: binary files read by stl_io, text files read here (stl_io refuses a
//! whole file for one `nan`). STL has no materials, and its facet
//! normals are ignored: facets are shaded flat, auto smoothed (by default) or
//! smooth with normals computed from the shared vertices, as asked.

use super::{LoadedMesh, ModelError, Place, Smoothing, build_mesh};
use crate::math::DVec3;
use std::collections::HashMap;
use std::path::Path;

pub(super) fn load(
    path: &Path,
    bytes: &[u8],
    smoothing: Smoothing,
) -> Result<Vec<LoadedMesh>, ModelError> {
    // Text is read here: stl_io refuses a whole file for one `nan`, where a
    // binary file's NaN is read and its triangle skipped. Some binary files
    // start with `solid` too, so text that does not parse goes on to stl_io.
    let text_fault = match bytes
        .starts_with(b"solid")
        .then(|| std::str::from_utf8(bytes))
    {
        Some(Ok(text)) => match read_ascii(text) {
            Ok(corners) => {
                let (vertices, triangles) = shared_corners(&corners);
                return Ok(vec![mesh_of(path, vertices, triangles, smoothing)]);
            }
            Err(fault) => Some(fault),
        },
        _ => None,
    };
    // A binary file is an 80-byte header, a count, and 50 bytes per
    // triangle: a count the file cannot hold is refused before reading.
    let stated = bytes
        .get(80..84)
        .map(|c| u64::from(u32::from_le_bytes([c[0], c[1], c[2], c[3]])));
    if text_fault.is_none() && stated.is_some_and(|n| 84 + 50 * n > bytes.len() as u64) {
        return Err(ModelError::new(
            path,
            None,
            "not a valid STL file: it ends before the triangles its header counts",
        ));
    }
    let mesh =
        stl_io::read_stl(&mut std::io::Cursor::new(bytes)).map_err(|e| match text_fault {
            Some((line, expected)) => ModelError::new(
                path,
                Some(Place::Line(line)),
                format!("expected {expected}"),
            ),
            None if e.kind() == std::io::ErrorKind::UnexpectedEof => ModelError::new(
                path,
                None,
                "not a valid STL file: it ends before the triangles its header counts",
            ),
            None => ModelError::new(path, None, format!("not a valid STL file: {e}")),
        })?;
    let vertices = mesh
        .vertices
        .iter()
        .map(|v| DVec3::new(f64::from(v.0[0]), f64::from(v.0[1]), f64::from(v.0[2])))
        .collect();
    let triangles = mesh
        .faces
        .iter()
        .map(|f| f.vertices.map(|i| u32::try_from(i).unwrap_or(u32::MAX)))
        .collect();
    Ok(vec![mesh_of(path, vertices, triangles, smoothing)])
}

/// Vertices and triangles from a list of triangles' corners, with corners
/// that are equal (bit for bit, after `-0` is made `0`) shared, as stl_io
/// does for binary files, so that smoothing finds the neighbours.
fn shared_corners(corners: &[[[f32; 3]; 3]]) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let mut index: HashMap<[u32; 3], u32> = HashMap::new();
    let mut vertices = Vec::new();
    let triangles = corners
        .iter()
        .map(|tri| {
            tri.map(|p| {
                let key = p.map(|c| (c + 0.0).to_bits());
                *index.entry(key).or_insert_with(|| {
                    vertices.push(DVec3::new(
                        f64::from(p[0]),
                        f64::from(p[1]),
                        f64::from(p[2]),
                    ));
                    u32::try_from(vertices.len() - 1).unwrap_or(u32::MAX)
                })
            })
        })
        .collect();
    (vertices, triangles)
}

/// The mesh of an STL file's triangles, named after the file.
fn mesh_of(
    path: &Path,
    vertices: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
    smoothing: Smoothing,
) -> LoadedMesh {
    let name = path
        .file_stem()
        .map_or_else(|| "stl".into(), |s| s.to_string_lossy().into_owned());
    // STL's normals are per facet: there is nothing "as in file" to smooth with.
    let smoothing = if smoothing == Smoothing::AsInFile {
        Smoothing::Flat
    } else {
        smoothing
    };
    build_mesh(name, vertices, None, triangles, smoothing, None)
}

/// The triangles of an ASCII STL file: `solid`, then facets of
/// `facet normal x y z`, `outer loop`, three `vertex x y z`, `endloop`,
/// `endfacet`, then `endsolid` (and possibly more solids after it). Numbers
/// may be `nan` or `inf`: the mesh skips such triangles and says so. On a
/// line that breaks the grammar, gives its number (from 1) and what was
/// expected there.
fn read_ascii(text: &str) -> Result<Vec<[[f32; 3]; 3]>, (usize, &'static str)> {
    /// What may come next, in order within a facet.
    const FACET: [(&[&str], usize, &str); 7] = [
        (
            &["facet", "normal"],
            3,
            "`facet normal` and three numbers, or `endsolid`",
        ),
        (&["outer", "loop"], 0, "`outer loop`"),
        (&["vertex"], 3, "`vertex` and three numbers"),
        (&["vertex"], 3, "`vertex` and three numbers"),
        (&["vertex"], 3, "`vertex` and three numbers"),
        (&["endloop"], 0, "`endloop`"),
        (&["endfacet"], 0, "`endfacet`"),
    ];
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.split_whitespace().collect::<Vec<_>>()))
        .filter(|(_, words)| !words.is_empty());
    let mut triangles = Vec::new();
    let mut corners = [[0.0f32; 3]; 3];
    let mut last = 1;
    // `None` between solids, else the step within a facet.
    let mut step = None;
    for (n, words) in lines.by_ref() {
        last = n;
        let Some(at) = step else {
            if words[0] != "solid" {
                return Err((n, "`solid`"));
            }
            step = Some(0);
            continue;
        };
        if at == 0 && words[0] == "endsolid" {
            step = None;
            continue;
        }
        let (keywords, count, expected) = FACET[at];
        let numbers: Option<Vec<f32>> = (words.len() == keywords.len() + count
            && words.iter().zip(keywords).all(|(w, k)| w == k))
        .then(|| {
            words[keywords.len()..]
                .iter()
                .map(|w| w.parse::<f32>().ok())
                .collect()
        })
        .flatten();
        let Some(numbers) = numbers else {
            return Err((n, expected));
        };
        if (2..5).contains(&at) {
            corners[at - 2] = [numbers[0], numbers[1], numbers[2]];
        }
        step = if at + 1 == FACET.len() {
            triangles.push(corners);
            Some(0)
        } else {
            Some(at + 1)
        };
    }
    match step {
        None => Ok(triangles),
        // The file ends inside a solid, with what it still lacks.
        Some(0) => Err((last, "`endsolid`")),
        Some(at) => Err((last, FACET[at].2)),
    }
}

#[cfg(test)]
mod tests {
    use super::read_ascii;

    const FACET: &str = "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n\
                         vertex 0 1 0\nendloop\nendfacet\n";

    #[test]
    fn the_faulty_line_of_an_ascii_stl_is_found() {
        let good = format!("solid t\n{FACET}{FACET}endsolid t\n");
        assert_eq!(read_ascii(&good).map(|t| t.len()), Ok(2));
        // `nan` is read (the mesh skips its triangle), and solids may follow
        // one another.
        let nan = good.replace("vertex 1 0 0", "vertex 1 nan 0");
        assert!(read_ascii(&nan).unwrap()[0][1][1].is_nan());
        assert_eq!(read_ascii(&format!("{good}{good}")).map(|t| t.len()), Ok(4));
        // Line numbers count from 1, as the file's lines.
        let cases = [
            (
                good.replace("vertex 1 0 0", "vertex 1 zero 0"),
                5,
                "`vertex`",
            ),
            (good.replace("vertex 1 0 0", "vertex 1 0"), 5, "`vertex`"),
            (good.replacen("outer loop", "outer", 1), 3, "`outer loop`"),
            (good.replacen("endfacet", "end", 1), 8, "`endfacet`"),
            (format!("solid t\n{FACET}"), 8, "`endsolid`"),
            (
                format!("solid t\n{FACET}facet normal 0 0 1\n"),
                9,
                "`outer loop`",
            ),
            ("facet".to_owned(), 1, "`solid`"),
        ];
        for (text, line, expected) in cases {
            let (at, what) = read_ascii(&text).expect_err("a fault");
            assert_eq!(at, line, "{text}");
            assert!(what.starts_with(expected), "{what}");
        }
    }
}
