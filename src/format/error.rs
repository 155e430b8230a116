//! Errors of the scene loader: where (file, line, column, scene path), what was
//! expected, and the closest valid name for a misspelling.

use super::path::Location;
use std::fmt;

/// A scene that cannot be loaded, with everything needed to find and fix the problem.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadError {
    /// The file, as the user named it.
    pub file: String,
    /// Line and column, where the problem has a place in the file.
    pub location: Option<Location>,
    /// The scene path of the offending value (`objects[3].sphere.radius`).
    pub path: Option<String>,
    /// What is wrong and what was expected.
    pub message: String,
    /// The closest valid key or name, for a misspelling.
    pub suggestion: Option<String>,
    /// The text of the offending line, for showing it under the message.
    pub source_line: Option<String>,
}

impl LoadError {
    /// An error about the file as a whole (unreadable, not UTF-8, ...).
    pub(crate) fn file(file: &str, message: impl Into<String>) -> Box<Self> {
        Box::new(LoadError {
            file: file.to_owned(),
            location: None,
            path: None,
            message: message.into(),
            suggestion: None,
            source_line: None,
        })
    }

    /// The offending line with a caret under the column, for a terminal.
    #[must_use]
    pub fn snippet(&self) -> Option<String> {
        let (location, line) = (self.location?, self.source_line.as_ref()?);
        let number = location.line.to_string();
        let pad = " ".repeat(number.len());
        // Show at most a window of the line around the column, for generated files
        // with very long lines; characters that would act on the terminal are
        // shown escaped, and the caret still stands under the column.
        const WINDOW: usize = 60;
        let column = location.column.saturating_sub(1) as usize;
        let first = column.saturating_sub(WINDOW);
        let chars: Vec<char> = line
            .chars()
            .skip(first)
            .take(column - first + WINDOW + 1)
            .collect();
        let last = (column - first + WINDOW).min(chars.len());
        let shown_chars = chars.get(..last).unwrap_or_default();
        let escaped = |c: &char| crate::text::escape(c.encode_utf8(&mut [0; 4]), 1, true);
        let shown: String = shown_chars.iter().map(escaped).collect();
        let lead = if first > 0 { "..." } else { "" };
        let tail = if chars.len() > last { "..." } else { "" };
        let caret_at: String = shown_chars
            .get(..(column - first).min(shown_chars.len()))
            .unwrap_or_default()
            .iter()
            .map(|c| {
                if *c == '\t' {
                    "\t".to_owned()
                } else {
                    " ".repeat(escaped(c).chars().count())
                }
            })
            .collect();
        let lead_pad = " ".repeat(lead.len());
        Some(format!(
            "{pad} |\n{number} | {lead}{shown}{tail}\n{pad} | {lead_pad}{caret_at}^"
        ))
    }
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use crate::text::escape;
        // Everything here may hold text from the file: shown escaped and cut.
        write!(f, "{}", escape(&self.file, 1000, false))?;
        if let Some(l) = self.location {
            write!(f, ":{}:{}", l.line, l.column)?;
        }
        write!(f, ": ")?;
        if let Some(p) = &self.path {
            write!(f, "{}: ", escape(p, 400, false))?;
        }
        write!(f, "{}", escape(&self.message, 2000, false))?;
        if let Some(s) = &self.suggestion {
            write!(f, " (did you mean `{}`?)", escape(s, 200, false))?;
        }
        Ok(())
    }
}

impl std::error::Error for LoadError {}

/// An error found at a node: the message with the node's place, before the
/// file name and source text are attached by the loader.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct NodeError {
    pub message: String,
    pub suggestion: Option<String>,
    pub location: Option<Location>,
    pub path: Option<String>,
}

impl NodeError {
    pub fn new(message: impl Into<String>) -> Self {
        NodeError {
            message: message.into(),
            suggestion: None,
            location: None,
            path: None,
        }
    }

    pub fn with_suggestion(mut self, suggestion: Option<&str>) -> Self {
        self.suggestion = suggestion.map(str::to_owned);
        self
    }

    /// Attaches a place unless a deeper one is already known. An empty path
    /// (an error in the YAML syntax, before any scene path exists) is left out.
    pub fn at(mut self, location: Location, path: impl FnOnce() -> String) -> Self {
        if self.location.is_none() {
            self.location = Some(location);
            self.path = Some(path()).filter(|p| !p.is_empty());
        }
        self
    }

    pub fn into_load_error(self, file: &str, source: &str) -> Box<LoadError> {
        let source_line = self
            .location
            .and_then(|l| source.lines().nth(l.line.saturating_sub(1) as usize))
            .map(|s| s.trim_end().to_owned());
        Box::new(LoadError {
            file: file.to_owned(),
            location: self.location,
            path: self.path,
            message: self.message,
            suggestion: self.suggestion,
            source_line,
        })
    }
}

impl fmt::Display for NodeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for NodeError {}

/// Keys other renderers and formats use (POV-Ray, Blender, glTF, ...) and
/// strahl's word for each, consulted before the edit distance, which would not
/// find most of them.
const OTHER_RENDERERS_WORDS: &[(&str, &str)] = &[
    ("reflect", "reflective"),
    ("reflection", "reflective"),
    ("pos", "position"),
    ("location", "position"),
    ("intensity", "color"),
    ("colour", "color"),
    ("transmit", "transparency"),
    ("transparent", "transparency"),
    ("refraction", "ior"),
    ("ior_value", "ior"),
    ("phong", "specular"),
    ("spec", "specular"),
    ("roughness", "shininess"),
];

/// strahl's word for a key of another renderer, where the mapping takes it.
fn other_renderers_word(field: &str, expected: &[&'static str]) -> Option<&'static str> {
    let (_, ours) = OTHER_RENDERERS_WORDS
        .iter()
        .find(|(theirs, _)| *theirs == field)?;
    expected.iter().copied().find(|e| e == ours)
}

/// Whether `line` holds `name:` followed directly by `{`, `[`, a digit or a
/// letter (a missing space after a colon); returns the name and what follows.
pub(super) fn colon_without_space(line: &str) -> Option<(&str, char)> {
    let bytes = line.as_bytes();
    (1..bytes.len()).find_map(|i| {
        let next = *bytes.get(i + 1)? as char;
        if bytes[i] != b':' || !(matches!(next, '{' | '[') || next.is_ascii_alphanumeric()) {
            return None;
        }
        // Just past the last character that is no part of a name (which may
        // take more than one byte).
        let name_start = line[..i]
            .char_indices()
            .rfind(|(_, c)| !(c.is_ascii_alphanumeric() || *c == '_'))
            .map_or(0, |(j, c)| j + c.len_utf8());
        let name = &line[name_start..i];
        let starts_well = name.chars().next().is_some_and(|c| c.is_ascii_alphabetic());
        starts_well.then_some((name, next))
    })
}

/// The hint for a missing space after `name:`, for a value that reads
/// `name:` followed by `next`.
pub(super) fn colon_hint(name: &str, next: char) -> String {
    let value = match next {
        '{' => "{ ... }",
        '[' => "[ ... ]",
        _ => "...",
    };
    format!("; a space is needed after `:` (write `{name}: {value}`)")
}

/// The hint of a missing space after a colon in a string value or key.
pub(super) fn colon_hint_for(text: &str) -> Option<String> {
    colon_without_space(text).map(|(name, next)| colon_hint(name, next))
}

/// Lists names for a message: "`a`, `b` or `c`".
pub(crate) fn one_of(names: &[&str]) -> String {
    match names {
        [] => "nothing".into(),
        [one] => format!("`{one}`"),
        [rest @ .., last] => {
            let rest: Vec<String> = rest.iter().map(|n| format!("`{n}`")).collect();
            format!("{} or `{last}`", rest.join(", "))
        }
    }
}

impl serde::de::Error for NodeError {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        NodeError::new(msg.to_string())
    }

    fn invalid_type(unexpected: serde::de::Unexpected, expected: &dyn serde::de::Expected) -> Self {
        NodeError::new(format!("expected {expected}, found {unexpected}"))
    }

    fn invalid_value(
        unexpected: serde::de::Unexpected,
        expected: &dyn serde::de::Expected,
    ) -> Self {
        NodeError::new(format!("expected {expected}, found {unexpected}"))
    }

    fn invalid_length(len: usize, expected: &dyn serde::de::Expected) -> Self {
        NodeError::new(format!("expected {expected}, found a list of {len}"))
    }

    fn unknown_variant(variant: &str, expected: &'static [&'static str]) -> Self {
        if std::ptr::eq(expected, super::colour_names::NAMES) {
            return NodeError::new(format!(
                "expected a colour: [r, g, b], a grey level such as 0.5, \"#rrggbb\" or a \
                 colour name such as `steelblue`, found {:?}",
                crate::text::for_terminal(variant, crate::text::NAME_CHARS)
            ))
            .with_suggestion(crate::text::closest(
                &variant.to_ascii_lowercase(),
                expected.iter().copied(),
            ));
        }
        NodeError::new(format!(
            "unknown kind `{}`, expected {}{}",
            crate::text::for_terminal(variant, crate::text::NAME_CHARS),
            one_of(expected),
            colon_hint_for(variant).unwrap_or_default()
        ))
        .with_suggestion(crate::text::closest(variant, expected.iter().copied()))
    }

    fn unknown_field(field: &str, expected: &'static [&'static str]) -> Self {
        NodeError::new(format!(
            "unknown key `{}`, expected {}{}",
            crate::text::for_terminal(field, crate::text::NAME_CHARS),
            one_of(expected),
            colon_hint_for(field).unwrap_or_default()
        ))
        .with_suggestion(
            other_renderers_word(field, expected)
                .or_else(|| crate::text::closest(field, expected.iter().copied())),
        )
    }

    fn missing_field(field: &'static str) -> Self {
        // The camera has no default, but may be worked out from the scene.
        let hint = if field == "camera" {
            " (write `camera: auto` to frame the scene's objects)"
        } else {
            ""
        };
        NodeError::new(format!("missing key `{field}`{hint}"))
    }

    fn duplicate_field(field: &'static str) -> Self {
        NodeError::new(format!("the key `{field}` is given twice"))
    }
}

#[cfg(test)]
mod tests {
    use super::colon_without_space;

    #[test]
    fn a_name_after_a_character_of_several_bytes_is_found() {
        // Found by fuzzing: the name began one byte into the '⛐' before it.
        assert_eq!(colon_without_space("\u{26d0}of:0"), Some(("of", '0')));
        assert_eq!(colon_without_space("é:{"), None);
        assert_eq!(colon_without_space("x sphere:{"), Some(("sphere", '{')));
    }
}
