//! STL (ASCII or binary), read by stl_io. STL has no materials, and its facet
//! normals are ignored: facets are shaded flat, or smooth with normals computed
//! from the shared vertices when asked.

use super::{LoadedMesh, ModelError, Smoothing, build_mesh};
use crate::math::DVec3;
use std::path::Path;

pub(super) fn load(path: &Path, smoothing: Smoothing) -> Result<Vec<LoadedMesh>, ModelError> {
    let mut file =
        std::fs::File::open(path).map_err(|e| ModelError::new(path, None, e.to_string()))?;
    let mesh = stl_io::read_stl(&mut file).map_err(|e| {
        // stl_io does not say where; for a text file, find the line.
        let text = std::fs::read(path).unwrap_or_default();
        let ascii = text.starts_with(b"solid");
        match ascii
            .then(|| ascii_stl_fault(&String::from_utf8_lossy(&text)))
            .flatten()
        {
            Some((line, expected)) => ModelError::new(
                path,
                Some(format!("line {line}")),
                format!("expected {expected} ({e})"),
            ),
            _ if e.kind() == std::io::ErrorKind::UnexpectedEof => ModelError::new(
                path,
                None,
                "not a valid STL file: it ends before the triangles its header counts",
            ),
            _ => ModelError::new(path, None, format!("not a valid STL file: {e}")),
        }
    })?;
    let vertices: Vec<DVec3> = mesh
        .vertices
        .iter()
        .map(|v| DVec3::new(f64::from(v.0[0]), f64::from(v.0[1]), f64::from(v.0[2])))
        .collect();
    let triangles = mesh
        .faces
        .iter()
        .map(|f| f.vertices.map(|i| u32::try_from(i).unwrap_or(u32::MAX)))
        .collect();
    let name = path
        .file_stem()
        .map_or_else(|| "stl".into(), |s| s.to_string_lossy().into_owned());
    // STL's normals are per facet: there is nothing "as in file" to smooth with.
    let smoothing = if smoothing == Smoothing::AsInFile {
        Smoothing::Flat
    } else {
        smoothing
    };
    Ok(vec![build_mesh(
        name, vertices, None, triangles, smoothing, None,
    )])
}

/// The first line of an ASCII STL file that breaks its grammar (`solid`, then
/// facets of `facet normal x y z`, `outer loop`, three `vertex x y z`,
/// `endloop`, `endfacet`, then `endsolid`), with what was expected there; or
/// `None` if every line fits.
fn ascii_stl_fault(text: &str) -> Option<(usize, &'static str)> {
    /// What may come next, in order within a facet.
    const FACET: [(&[&str], usize, &str); 6] = [
        (
            &["facet", "normal"],
            3,
            "`facet normal` and three finite numbers, or `endsolid`",
        ),
        (&["outer", "loop"], 0, "`outer loop`"),
        (&["vertex"], 3, "`vertex` and three finite numbers"),
        (&["vertex"], 3, "`vertex` and three finite numbers"),
        (&["vertex"], 3, "`vertex` and three finite numbers"),
        (&["endloop"], 0, "`endloop`"),
    ];
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.split_whitespace().collect::<Vec<_>>()))
        .filter(|(_, words)| !words.is_empty());
    let mut last = 1;
    match lines.next() {
        Some((_, words)) if words[0] == "solid" => {}
        Some((n, _)) => return Some((n, "`solid`")),
        None => return Some((1, "`solid`")),
    }
    let mut step = 0;
    for (n, words) in lines {
        last = n;
        if step == 0 && words[0] == "endsolid" {
            return None;
        }
        if step == FACET.len() {
            if words != ["endfacet"] {
                return Some((n, "`endfacet`"));
            }
            step = 0;
            continue;
        }
        let (keywords, numbers, expected) = FACET[step];
        let fits = words.len() == keywords.len() + numbers
            && words.iter().zip(keywords).all(|(w, k)| w == k)
            && words[keywords.len()..]
                .iter()
                .all(|w| w.parse::<f32>().is_ok_and(f32::is_finite));
        if !fits {
            return Some((n, expected));
        }
        step += 1;
    }
    // The file ends: inside a facet, with what it still lacks.
    let missing = match step {
        0 => "`endsolid`",
        n if n == FACET.len() => "`endfacet`",
        n => FACET[n].2,
    };
    Some((last, missing))
}

#[cfg(test)]
mod tests {
    use super::ascii_stl_fault;

    const FACET: &str = "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n\
                         vertex 0 1 0\nendloop\nendfacet\n";

    #[test]
    fn the_faulty_line_of_an_ascii_stl_is_found() {
        let good = format!("solid t\n{FACET}{FACET}endsolid t\n");
        assert_eq!(ascii_stl_fault(&good), None);
        // Line numbers count from 1, as the file's lines.
        let cases = [
            (
                good.replace("vertex 1 0 0", "vertex 1 zero 0"),
                5,
                "`vertex`",
            ),
            (
                good.replace("vertex 1 0 0", "vertex 1 nan 0"),
                5,
                "`vertex`",
            ),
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
            let (at, what) = ascii_stl_fault(&text).expect("a fault");
            assert_eq!(at, line, "{text}");
            assert!(what.starts_with(expected), "{what}");
        }
    }
}
