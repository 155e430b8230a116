//! Places in the scene file: paths such as `objects[3].sphere.radius`, naming
//! where a value sits, and lines and columns.

use std::fmt;

/// A 1-based line and column in the scene file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Location {
    /// 1-based line.
    pub line: u32,
    /// 1-based column, counted in characters.
    pub column: u32,
}

/// One step of a path, owned.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Segment {
    /// A mapping key.
    Key(String),
    /// A sequence index.
    Index(usize),
}

/// A path being walked, kept on the stack as a linked list so that walking the
/// scene costs no allocation; it is turned into a string only for an error.
#[derive(Clone, Copy, Debug)]
pub enum Path<'a> {
    /// The top level of the file.
    Root,
    /// A key below a parent.
    Key(&'a Path<'a>, &'a str),
    /// An index below a parent.
    Index(&'a Path<'a>, usize),
}

impl<'a> Path<'a> {
    /// The path of `key` below this one.
    #[must_use]
    pub fn key(&'a self, key: &'a str) -> Path<'a> {
        Path::Key(self, key)
    }

    /// The path of item `index` below this one.
    #[must_use]
    pub fn index(&'a self, index: usize) -> Path<'a> {
        Path::Index(self, index)
    }

    /// The steps from the top level down to here.
    #[must_use]
    pub fn segments(&self) -> Vec<Segment> {
        let mut out = Vec::new();
        let mut p = self;
        loop {
            match p {
                Path::Root => break,
                Path::Key(parent, k) => {
                    out.push(Segment::Key((*k).to_owned()));
                    p = parent;
                }
                Path::Index(parent, i) => {
                    out.push(Segment::Index(*i));
                    p = parent;
                }
            }
        }
        out.reverse();
        out
    }
}

/// Writes segments as `a.b[2].c`; the empty path is the top level.
pub fn format_segments(segments: &[Segment]) -> String {
    if segments.is_empty() {
        return "(top level)".into();
    }
    let mut s = String::new();
    for seg in segments {
        match seg {
            Segment::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(&crate::text::for_terminal(k, crate::text::NAME_CHARS));
            }
            Segment::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

impl fmt::Display for Path<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&format_segments(&self.segments()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_print_like_the_file() {
        let root = Path::Root;
        let objects = root.key("objects");
        let third = objects.index(3);
        let sphere = third.key("sphere");
        assert_eq!(sphere.key("radius").to_string(), "objects[3].sphere.radius");
        assert_eq!(root.to_string(), "(top level)");
    }
}
