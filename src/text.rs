//! Text from files made safe to print: control characters (NUL, ESC, ...) and
//! the Unicode characters that reorder or hide text on a terminal (bidi
//! overrides, zero-width marks) are shown as escapes, and long pieces are cut,
//! so an error message can neither drive the terminal nor run to megabytes.

use std::fmt::Write as _;

/// The most characters of a name or value quoted in a message.
pub const NAME_CHARS: usize = 80;

/// The most characters of a source line shown under a message.
pub const LINE_CHARS: usize = 240;

/// Whether `c` would do more on a terminal than stand for itself.
#[must_use]
pub fn is_unsafe(c: char) -> bool {
    c.is_control()
        || matches!(c,
            '\u{200b}'..='\u{200f}'   // zero-width spaces and marks, LRM, RLM
            | '\u{2028}'..='\u{202e}' // line and paragraph separators, embeddings, overrides
            | '\u{2060}'..='\u{2069}' // word joiner, invisible operators, isolates
            | '\u{feff}'              // byte order mark
            | '\u{fff9}'..='\u{fffb}' // interlinear annotation
        )
}

/// `s` with every unsafe character escaped (`\0`, `\e`, `\u{202e}`) and cut
/// after `max_chars` characters, saying how many more there were. A tab stays
/// a tab where `keep_tabs`, so that a caret under a line still lines up.
#[must_use]
pub fn escape(s: &str, max_chars: usize, keep_tabs: bool) -> String {
    let mut out = String::with_capacity(s.len().min(max_chars * 4));
    let mut chars = s.chars();
    for (shown, c) in chars.by_ref().enumerate() {
        if shown == max_chars {
            let rest = 1 + chars.count();
            let _ = write!(out, "... ({rest} more characters)");
            return out;
        }
        match c {
            '\t' if keep_tabs => out.push('\t'),
            '\0' => out.push_str("\\0"),
            '\x1b' => out.push_str("\\e"),
            '\t' => out.push_str("\\t"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            c if is_unsafe(c) => {
                let _ = write!(out, "\\u{{{:x}}}", u32::from(c));
            }
            c => out.push(c),
        }
    }
    out
}

/// A name or value from a file, safe to quote in a message.
#[must_use]
pub fn for_terminal(s: &str, max_chars: usize) -> String {
    escape(s, max_chars, false)
}

/// The candidate closest to a misspelt `name`, if one is close enough to be a
/// plausible intent (at most a third of the letters, and at least 2, differ).
#[must_use]
pub fn closest<'c>(name: &str, candidates: impl IntoIterator<Item = &'c str>) -> Option<&'c str> {
    // A name far longer than any keyword is no misspelling of one (and the
    // edit distance's table grows with the product of the lengths).
    if name.len() > 64 {
        return None;
    }
    let limit = (name.chars().count() / 3).max(2);
    candidates
        .into_iter()
        .map(|c| (strsim::damerau_levenshtein(name, c), c))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggestions_find_near_misses_only() {
        let keys = ["center", "radius"];
        assert_eq!(closest("radious", keys), Some("radius"));
        assert_eq!(closest("centre", keys), Some("center"));
        assert_eq!(closest("colour", ["color", "ambient"]), Some("color"));
        assert_eq!(closest("banana", keys), None);
    }

    #[test]
    fn control_and_bidi_characters_are_escaped() {
        assert_eq!(for_terminal("a\0b\x1b[31mc", 80), "a\\0b\\e[31mc");
        assert_eq!(
            for_terminal("x\u{202e}y\u{2066}", 80),
            "x\\u{202e}y\\u{2066}"
        );
        assert_eq!(escape("\tk", 80, true), "\tk");
        assert_eq!(escape("\tk", 80, false), "\\tk");
        assert_eq!(for_terminal("grün ✓", 80), "grün ✓");
    }

    #[test]
    fn long_text_is_cut_with_a_count() {
        let long = "k".repeat(10_000_000);
        let shown = for_terminal(&long, 5);
        assert_eq!(shown, "kkkkk... (9999995 more characters)");
        assert_eq!(for_terminal("kkkkk", 5), "kkkkk");
    }
}
