//! The scene file as a tree of YAML nodes, each with its line and column.
//!
//! saphyr-parser reads the YAML syntax and hands over events; this module
//! assembles them into a compact arena (one `Vec` of nodes, children by index),
//! types the scalars by YAML 1.2's core schema, refuses duplicate keys, tags it
//! does not know and documents that nest too deeply, and resolves aliases to the
//! node they name (shared, not copied). The tree is then decoded into the plain
//! serde types of `ast` by `de`, which knows where every value came from; the
//! build step looks positions up here by the scene path of a value it rejects.

use super::error::{NodeError, colon_hint, colon_without_space};
use super::path::{Location, Segment, format_segments};
use saphyr_parser::{Event, Parser, ScalarStyle, Span};
use std::borrow::Cow;
use std::collections::{HashMap, HashSet};

/// Where a span starts in the file.
fn location_of(span: &Span) -> Location {
    Location {
        line: u32::try_from(span.start.line()).unwrap_or(u32::MAX),
        column: u32::try_from(span.start.col() + 1).unwrap_or(u32::MAX),
    }
}

/// How far the reader lets a document nest, and how far aliases may multiply it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TreeLimits {
    /// The most nested levels of sequences and mappings.
    pub max_depth: usize,
    /// The most nodes the document may stand for once every alias is expanded,
    /// as a multiple of the nodes it stores (and at least
    /// [`MIN_ALIAS_EXPANSION`](crate::limits::MIN_ALIAS_EXPANSION)).
    pub alias_expansion: u64,
}

impl Default for TreeLimits {
    fn default() -> Self {
        TreeLimits {
            max_depth: crate::limits::MAX_YAML_NESTING,
            alias_expansion: crate::limits::Limits::default().max_alias_expansion,
        }
    }
}

/// A node's content. Containers refer to their children through
/// `Tree::children`: a sequence by `len` indices from `first`, a mapping by
/// `len` (key, value) pairs of indices from `first`.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Raw {
    Null,
    Bool(bool),
    Int(i64),
    Float(f64),
    Str(u32),
    Seq { first: u32, len: u32 },
    Map { first: u32, len: u32 },
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Slot {
    location: Location,
    raw: Raw,
}

/// A parsed document.
#[derive(Clone, Debug)]
pub struct Tree<'a> {
    nodes: Vec<Slot>,
    children: Vec<u32>,
    strings: Vec<Cow<'a, str>>,
    root: u32,
}

/// A node of a [`Tree`]: cheap to copy.
#[derive(Clone, Copy, Debug)]
pub struct NodeRef<'t> {
    tree: &'t Tree<'t>,
    index: u32,
}

/// What a node holds.
#[derive(Clone, Copy, Debug)]
pub enum Value<'t> {
    /// `null`, `~` or nothing.
    Null,
    /// `true` or `false`.
    Bool(bool),
    /// An integer that fits in `i64`.
    Int(i64),
    /// A floating-point number, possibly NaN or infinite (`de` refuses those).
    Float(f64),
    /// A string.
    Str(&'t str),
    /// A sequence.
    Seq(Items<'t>),
    /// A mapping in file order.
    Map(Entries<'t>),
}

/// The items of a sequence.
#[derive(Clone, Copy, Debug)]
pub struct Items<'t> {
    tree: &'t Tree<'t>,
    indices: &'t [u32],
}

/// The entries of a mapping, as (key, value).
#[derive(Clone, Copy, Debug)]
pub struct Entries<'t> {
    tree: &'t Tree<'t>,
    indices: &'t [u32],
}

impl<'t> Items<'t> {
    /// How many items.
    pub fn len(&self) -> usize {
        self.indices.len()
    }

    /// The item at `i`.
    pub fn get(&self, i: usize) -> Option<NodeRef<'t>> {
        self.indices.get(i).map(|&index| NodeRef {
            tree: self.tree,
            index,
        })
    }
}

impl<'t> Entries<'t> {
    /// How many entries.
    pub fn len(&self) -> usize {
        self.indices.len() / 2
    }

    /// The entry at `i`.
    pub fn get(&self, i: usize) -> Option<(NodeRef<'t>, NodeRef<'t>)> {
        let pair = self.indices.get(2 * i..2 * i + 2)?;
        Some((
            NodeRef {
                tree: self.tree,
                index: pair[0],
            },
            NodeRef {
                tree: self.tree,
                index: pair[1],
            },
        ))
    }

    /// The value of the entry whose key is the string `key`.
    pub fn find(&self, key: &str) -> Option<NodeRef<'t>> {
        (0..self.len())
            .filter_map(|i| self.get(i))
            .find(|(k, _)| matches!(k.value(), Value::Str(s) if s == key))
            .map(|(_, v)| v)
    }
}

impl<'t> NodeRef<'t> {
    /// The node's index in its tree, which names it for [`Tree`]'s setters.
    pub(super) fn id(&self) -> u32 {
        self.index
    }

    /// The node's value as a finite number (an integer or a real), if it is one.
    pub(super) fn number(&self) -> Option<f64> {
        match self.value() {
            Value::Int(i) => Some(i as f64),
            Value::Float(f) if f.is_finite() => Some(f),
            _ => None,
        }
    }

    /// Where the node starts.
    pub fn location(&self) -> Location {
        self.tree.nodes[self.index as usize].location
    }

    /// What the node holds.
    pub fn value(&self) -> Value<'t> {
        let tree = self.tree;
        match tree.nodes[self.index as usize].raw {
            Raw::Null => Value::Null,
            Raw::Bool(b) => Value::Bool(b),
            Raw::Int(i) => Value::Int(i),
            Raw::Float(f) => Value::Float(f),
            Raw::Str(s) => Value::Str(&tree.strings[s as usize]),
            Raw::Seq { first, len } => Value::Seq(Items {
                tree,
                indices: &tree.children[first as usize..(first + len) as usize],
            }),
            Raw::Map { first, len } => Value::Map(Entries {
                tree,
                indices: &tree.children[first as usize..(first + 2 * len) as usize],
            }),
        }
    }

    /// How the value is described in an error ("a string", "a list of 3", ...).
    pub fn describe(&self) -> String {
        match self.value() {
            Value::Null => "nothing (null)".into(),
            Value::Bool(b) => format!("the boolean {b}"),
            Value::Int(i) => format!("the number {i}"),
            Value::Float(f) => format!("the number {f}"),
            Value::Str(s) => format!("the string {s:?}"),
            Value::Seq(items) => format!("a list of {}", items.len()),
            Value::Map(_) => "a mapping".into(),
        }
    }

    /// The node at `path` below this one, or the deepest node on the way there
    /// (a missing key is reported at the mapping that lacks it).
    pub fn find(&self, path: &[Segment]) -> NodeRef<'t> {
        let mut node = *self;
        for segment in path {
            let next = match (segment, node.value()) {
                (Segment::Key(key), Value::Map(entries)) => entries.find(key),
                (Segment::Index(i), Value::Seq(items)) => items.get(*i),
                _ => None,
            };
            match next {
                Some(n) => node = n,
                None => break,
            }
        }
        node
    }
}

impl Tree<'_> {
    /// The tree with its own copy of its strings (each distinct string is
    /// stored once), so that it can outlive the text it was read from.
    pub(super) fn into_owned(self) -> Tree<'static> {
        Tree {
            nodes: self.nodes,
            children: self.children,
            strings: self
                .strings
                .into_iter()
                .map(|s| Cow::Owned(s.into_owned()))
                .collect(),
            root: self.root,
        }
    }
}

impl<'a> Tree<'a> {
    /// Makes node `index` hold what node `source` holds (children shared),
    /// keeping its own location.
    pub(super) fn set_same_as(&mut self, index: u32, source: u32) {
        self.nodes[index as usize].raw = self.nodes[source as usize].raw;
    }

    /// Makes node `index` the number `value`.
    pub(super) fn set_number(&mut self, index: u32, value: f64) {
        self.nodes[index as usize].raw = Raw::Float(value);
    }

    /// Makes node `index` a list of the numbers `values`, new nodes at its
    /// location.
    pub(super) fn set_numbers(&mut self, index: u32, values: &[f64]) {
        let raw = self.numbers(self.nodes[index as usize].location, values);
        self.nodes[index as usize].raw = raw;
    }

    /// Makes node `index` the mapping `{ axis: [x, y, z], angle: degrees }`.
    pub(super) fn set_axis_angle(&mut self, index: u32, axis: [f64; 3], angle: f64) {
        let location = self.nodes[index as usize].location;
        let entry = |tree: &mut Self, key: &'static str, raw: Raw| {
            let strings = tree.strings.len() as u32;
            tree.strings.push(Cow::Borrowed(key));
            let k = tree.push_slot(location, Raw::Str(strings));
            let v = tree.push_slot(location, raw);
            [k, v]
        };
        let axis_raw = self.numbers(location, &axis);
        let axis_entry = entry(self, "axis", axis_raw);
        let angle_entry = entry(self, "angle", Raw::Float(angle));
        let first = self.children.len() as u32;
        self.children.extend(axis_entry);
        self.children.extend(angle_entry);
        self.nodes[index as usize].raw = Raw::Map { first, len: 2 };
    }

    fn push_slot(&mut self, location: Location, raw: Raw) -> u32 {
        self.nodes.push(Slot { location, raw });
        (self.nodes.len() - 1) as u32
    }

    /// A new list of numbers at `location`.
    fn numbers(&mut self, location: Location, values: &[f64]) -> Raw {
        let items: Vec<u32> = values
            .iter()
            .map(|v| self.push_slot(location, Raw::Float(*v)))
            .collect();
        let first = self.children.len() as u32;
        self.children.extend(items);
        Raw::Seq {
            first,
            len: values.len() as u32,
        }
    }

    /// The node at `index` (from [`NodeRef::id`]).
    pub(super) fn node(&'a self, index: u32) -> NodeRef<'a> {
        NodeRef { tree: self, index }
    }

    /// The top-level node.
    pub fn root(&'a self) -> NodeRef<'a> {
        NodeRef {
            tree: self,
            index: self.root,
        }
    }

    /// Parses one YAML document.
    pub fn parse(text: &'a str, limits: TreeLimits) -> Result<Tree<'a>, NodeError> {
        let mut builder = Builder::new(limits, text);
        for event in Parser::new_from_str(text) {
            let (event, span) = event.map_err(|e| {
                let m = e.marker();
                let mut message = match e.info() {
                    // The parser's own bound on nested `[` and `{`.
                    "recursion limit exceeded" => "the file nests `[` or `{` too deeply".to_owned(),
                    info => info.to_owned(),
                };
                if let Some(open) = builder.open.last() {
                    let kind = if open.is_map { "mapping" } else { "list" };
                    let l = open.location;
                    message.push_str(&format!(
                        " (in the {kind} that starts at line {}, column {})",
                        l.line, l.column
                    ));
                }
                let line = u32::try_from(m.line()).unwrap_or(u32::MAX);
                message.push_str(&syntax_hints(text, line, e.info()));
                NodeError::new(message).at(
                    Location {
                        line: u32::try_from(m.line()).unwrap_or(u32::MAX),
                        column: u32::try_from(m.col() + 1).unwrap_or(u32::MAX),
                    },
                    String::new,
                )
            })?;
            if builder.event(event, &span)? {
                break;
            }
        }
        builder.finish()
    }
}

enum ContainerKind {
    Seq,
    Map,
}

/// A container being read.
struct Open {
    location: Location,
    anchor: usize,
    is_map: bool,
    /// Indices of the children (keys and values alternating in a mapping).
    children: Vec<u32>,
    /// Nodes this container stands for with aliases expanded.
    expanded: u64,
}

struct Builder<'a> {
    limits: TreeLimits,
    /// The file's text, for the hint on a hex colour read as a comment.
    text: &'a str,
    /// Where each line of `text` starts, found when first needed.
    line_starts: Option<Vec<usize>>,
    nodes: Vec<Slot>,
    children: Vec<u32>,
    strings: Vec<Cow<'a, str>>,
    interned: HashMap<Cow<'a, str>, u32>,
    /// Anchored nodes with the number of nodes each stands for once its own
    /// aliases are expanded (for the alias bomb check).
    anchors: HashMap<usize, (u32, u64)>,
    open: Vec<Open>,
    root: Option<u32>,
    documents: usize,
}

impl<'a> Builder<'a> {
    fn new(limits: TreeLimits, text: &'a str) -> Self {
        Builder {
            limits,
            text,
            line_starts: None,
            nodes: Vec::new(),
            children: Vec::new(),
            strings: Vec::new(),
            interned: HashMap::new(),
            anchors: HashMap::new(),
            open: Vec::new(),
            root: None,
            documents: 0,
        }
    }

    /// Takes one event; returns `true` at the end of the stream.
    fn event(&mut self, event: Event<'a>, span: &Span) -> Result<bool, NodeError> {
        let here = location_of(span);
        let container = match event {
            Event::MappingStart(..) => ContainerKind::Map,
            _ => ContainerKind::Seq,
        };
        match event {
            Event::StreamEnd => return Ok(true),
            Event::DocumentStart(_) => {
                self.documents += 1;
                if self.documents > 1 {
                    return Err(NodeError::new(
                        "a scene file holds one YAML document; found a second one (`---`)",
                    )
                    .at(here, String::new));
                }
            }
            Event::Nothing | Event::StreamStart | Event::DocumentEnd => {}
            Event::Alias(id) => {
                let Some(&(index, size)) = self.anchors.get(&id) else {
                    return Err(NodeError::new(
                        "this alias refers to an anchor that is not defined before it, or that contains it",
                    )
                    .at(here, String::new));
                };
                self.attach(index, size, here)?;
            }
            Event::Scalar(text, style, anchor, tag) => {
                if text.is_empty() && style == ScalarStyle::Plain && tag.is_none() {
                    self.check_comment_colour()?;
                }
                let raw = self.scalar(text, style, tag.as_deref(), here)?;
                let index = self.push(here, raw);
                if anchor > 0 {
                    self.anchors.insert(anchor, (index, 1));
                }
                self.attach(index, 1, here)?;
            }
            Event::SequenceStart(anchor, tag) | Event::MappingStart(anchor, tag) => {
                let is_map = matches!(container, ContainerKind::Map);
                if let Some(tag) = tag {
                    let expected = if is_map { "map" } else { "seq" };
                    if !(tag.is_yaml_core_schema() && tag.suffix == expected) {
                        return Err(unsupported_tag(&tag.handle, &tag.suffix).at(here, String::new));
                    }
                }
                if self.open.len() >= self.limits.max_depth {
                    return Err(NodeError::new(format!(
                        "the file nests more than {} levels deep",
                        self.limits.max_depth
                    ))
                    .at(here, String::new));
                }
                self.open.push(Open {
                    location: here,
                    anchor,
                    is_map,
                    children: Vec::new(),
                    expanded: 1,
                });
            }
            Event::SequenceEnd | Event::MappingEnd => {
                let open = self.open.pop().expect("the parser balances containers");
                let first = self.children.len() as u32;
                if open.is_map {
                    self.check_duplicate_keys(&open.children)?;
                }
                self.children.extend_from_slice(&open.children);
                let len = if open.is_map {
                    open.children.len() / 2
                } else {
                    open.children.len()
                } as u32;
                let raw = if open.is_map {
                    Raw::Map { first, len }
                } else {
                    Raw::Seq { first, len }
                };
                let index = self.push(open.location, raw);
                if open.anchor > 0 {
                    self.anchors.insert(open.anchor, (index, open.expanded));
                }
                self.attach(index, open.expanded, open.location)?;
            }
        }
        Ok(false)
    }

    /// The text of line `line` (from 1).
    fn line(&mut self, line: u32) -> Option<&'a str> {
        let text = self.text;
        let starts = self.line_starts.get_or_insert_with(|| {
            std::iter::once(0)
                .chain(text.match_indices('\n').map(|(i, _)| i + 1))
                .collect()
        });
        let start = *starts.get(line.checked_sub(1)? as usize)?;
        let rest = &text[start..];
        Some(rest.split(['\n', '\r']).next().unwrap_or(rest))
    }

    /// Refuses an empty value whose key is followed on its line by a comment
    /// that is a hex colour (`color: #ff0000`), which YAML reads as no value.
    fn check_comment_colour(&mut self) -> Result<(), NodeError> {
        let Some(parent) = self.open.last() else {
            return Ok(());
        };
        let Some(&key) = parent.children.last() else {
            return Ok(());
        };
        if !parent.is_map || parent.children.len() % 2 == 0 {
            return Ok(());
        }
        let key_at = self.nodes[key as usize].location;
        let Some(line) = self.line(key_at.line) else {
            return Ok(());
        };
        let from = line
            .char_indices()
            .nth(key_at.column.saturating_sub(1) as usize)
            .map_or(line.len(), |(i, _)| i);
        let Some(colon) = line[from..].find(':').map(|i| from + i + 1) else {
            return Ok(());
        };
        let after = &line[colon..];
        let comment = after.trim_start();
        let Some(hex) = hex_comment(comment) else {
            return Ok(());
        };
        let column = line[..colon + after.len() - comment.len()].chars().count() + 1;
        Err(NodeError::new(format!(
            "expected a colour, found nothing (null); a # starts a comment in YAML: \
             quote the colour, \"{hex}\""
        ))
        .at(
            Location {
                line: key_at.line,
                column: u32::try_from(column).unwrap_or(u32::MAX),
            },
            || format_segments(&self.open_path()),
        ))
    }

    fn push(&mut self, location: Location, raw: Raw) -> u32 {
        self.nodes.push(Slot { location, raw });
        (self.nodes.len() - 1) as u32
    }

    /// Adds a finished node to the open container, or makes it the root.
    fn attach(&mut self, index: u32, expanded: u64, here: Location) -> Result<(), NodeError> {
        let limit = (self.nodes.len() as u64)
            .saturating_mul(self.limits.alias_expansion)
            .max(crate::limits::MIN_ALIAS_EXPANSION);
        match self.open.last_mut() {
            Some(parent) => {
                parent.children.push(index);
                parent.expanded = parent.expanded.saturating_add(expanded);
                if parent.expanded > limit {
                    return Err(NodeError::new(format!(
                        "the file's aliases expand to more than {limit} values, {} times what it holds \
                         (an \"alias bomb\"?); raise the factor with --max-alias-expansion",
                        self.limits.alias_expansion
                    ))
                    .at(here, String::new));
                }
            }
            None => self.root = Some(index),
        }
        Ok(())
    }

    /// The scene path of the value being read: for each open mapping the
    /// key whose value is in progress, for each open sequence the index.
    fn open_path(&self) -> Vec<Segment> {
        self.open
            .iter()
            .map(|open| {
                if open.is_map {
                    let key =
                        open.children
                            .last()
                            .and_then(|&k| match self.nodes[k as usize].raw {
                                Raw::Str(s) => Some(self.strings[s as usize].to_string()),
                                _ => None,
                            });
                    Segment::Key(key.unwrap_or_else(|| "?".to_owned()))
                } else {
                    Segment::Index(open.children.len())
                }
            })
            .collect()
    }

    fn check_duplicate_keys(&self, pairs: &[u32]) -> Result<(), NodeError> {
        let key_text = |i: u32| match self.nodes[i as usize].raw {
            Raw::Str(s) => Some(s),
            _ => None,
        };
        let mut seen = HashSet::with_capacity(pairs.len() / 2);
        for key in pairs.iter().step_by(2) {
            if let Some(s) = key_text(*key)
                && !seen.insert(s)
            {
                let key_text = &self.strings[s as usize];
                return Err(NodeError::new(format!(
                    "the key `{key_text}` is given twice in this mapping"
                ))
                .at(self.nodes[*key as usize].location, || {
                    let mut path = self.open_path();
                    path.push(Segment::Key(key_text.to_string()));
                    format_segments(&path)
                }));
            }
        }
        Ok(())
    }

    fn intern(&mut self, text: Cow<'a, str>) -> u32 {
        if let Some(&i) = self.interned.get(&text) {
            return i;
        }
        let i = self.strings.len() as u32;
        self.strings.push(text.clone());
        self.interned.insert(text, i);
        i
    }

    /// Types a scalar by the YAML 1.2 core schema (quoted scalars are strings).
    fn scalar(
        &mut self,
        text: Cow<'a, str>,
        style: ScalarStyle,
        tag: Option<&saphyr_parser::Tag>,
        here: Location,
    ) -> Result<Raw, NodeError> {
        if let Some(tag) = tag {
            if !tag.is_yaml_core_schema() {
                return Err(unsupported_tag(&tag.handle, &tag.suffix).at(here, String::new));
            }
            return match tag.suffix.as_str() {
                "str" => Ok(Raw::Str(self.intern(text))),
                "null" | "bool" | "int" | "float" => match plain_scalar(&text) {
                    Some(raw) if kind_name(&raw) == tag.suffix => Ok(raw),
                    _ => Err(
                        NodeError::new(format!("`{text}` is not a valid !!{}", tag.suffix))
                            .at(here, String::new),
                    ),
                },
                other => Err(unsupported_tag("!!", other).at(here, String::new)),
            };
        }
        if style != ScalarStyle::Plain {
            return Ok(Raw::Str(self.intern(text)));
        }
        Ok(match plain_scalar(&text) {
            Some(raw) => raw,
            None => Raw::Str(self.intern(text)),
        })
    }

    fn finish(self) -> Result<Tree<'a>, NodeError> {
        let Some(root) = self.root else {
            return Err(NodeError::new(
                "the file has no content: a scene needs at least `camera` and `objects`",
            ));
        };
        Ok(Tree {
            nodes: self.nodes,
            children: self.children,
            strings: self.strings,
            root,
        })
    }
}

/// The hex colour a comment consists of (`#ff0000` or `#f00`, then nothing or
/// a space), or `None`.
fn hex_comment(comment: &str) -> Option<&str> {
    let digits = comment.strip_prefix('#')?;
    let len = digits.chars().take_while(char::is_ascii_hexdigit).count();
    let next = digits[len..].chars().next();
    ((len == 3 || len == 6) && next.is_none_or(char::is_whitespace)).then(|| &comment[..=len])
}

/// Hints for a YAML syntax error at `line` (from 1) of `text`, where the cause
/// is a common one: a tab, an indentation off by a space or two, a hex colour
/// read as a comment, a missing space after a colon.
fn syntax_hints(text: &str, line: u32, info: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let index = (line as usize).saturating_sub(1);
    let this = lines.get(index).copied().unwrap_or("");
    let indent = |l: &str| l.len() - l.trim_start_matches([' ', '\t']).len();
    let previous = lines[..index.min(lines.len())]
        .iter()
        .rev()
        .find(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .copied();
    let mut hints = String::new();
    if this[..indent(this)].contains('\t') || info.contains("tabs disallowed") {
        hints.push_str("; YAML indents with spaces, not tabs");
    } else if let Some(previous) = previous
        && [
            "did not find expected key",
            "mapping values are not allowed",
            "did not find expected '-'",
        ]
        .iter()
        .any(|m| info.contains(m))
    {
        let off = indent(this).abs_diff(indent(previous));
        if (1..=2).contains(&off) {
            let spaces = if off == 1 { "space" } else { "spaces" };
            hints.push_str(&format!(
                "; the indentation of this line may be off (by {off} {spaces})"
            ));
        }
    }
    let near = [Some(this), previous];
    if let Some(hex) = near.iter().flatten().find_map(|l| {
        l.match_indices(": #")
            .find_map(|(i, _)| hex_comment(&l[i + 2..]))
    }) {
        hints.push_str(&format!(
            "; a # starts a comment in YAML: quote the colour, \"{hex}\""
        ));
    }
    if let Some((name, next)) = near.iter().flatten().find_map(|l| colon_without_space(l)) {
        hints.push_str(&colon_hint(name, next));
    }
    hints
}

fn unsupported_tag(handle: &str, suffix: &str) -> NodeError {
    NodeError::new(format!(
        "the tag `{handle}{suffix}` is not supported (scene files use plain YAML values)"
    ))
}

fn kind_name(raw: &Raw) -> &'static str {
    match raw {
        Raw::Null => "null",
        Raw::Bool(_) => "bool",
        Raw::Int(_) => "int",
        Raw::Float(_) => "float",
        _ => "str",
    }
}

/// The core-schema value of a plain scalar, or `None` for a string.
fn plain_scalar(s: &str) -> Option<Raw> {
    match s {
        "" | "~" | "null" | "Null" | "NULL" => return Some(Raw::Null),
        "true" | "True" | "TRUE" => return Some(Raw::Bool(true)),
        "false" | "False" | "FALSE" => return Some(Raw::Bool(false)),
        ".nan" | ".NaN" | ".NAN" => return Some(Raw::Float(f64::NAN)),
        _ => {}
    }
    let (sign, unsigned) = match s.as_bytes().first() {
        Some(b'-') => (-1.0, &s[1..]),
        Some(b'+') => (1.0, &s[1..]),
        _ => (1.0, s),
    };
    if matches!(unsigned, ".inf" | ".Inf" | ".INF") {
        return Some(Raw::Float(sign * f64::INFINITY));
    }
    let bytes = unsigned.as_bytes();
    if bytes.is_empty() {
        return None;
    }
    if bytes.iter().all(u8::is_ascii_digit) {
        return Some(match s.parse::<i64>() {
            Ok(i) => Raw::Int(i),
            Err(_) => Raw::Float(s.parse::<f64>().ok()?),
        });
    }
    if s == unsigned {
        if let Some(hex) = s.strip_prefix("0x") {
            return i64::from_str_radix(hex, 16).ok().map(Raw::Int);
        }
        if let Some(oct) = s.strip_prefix("0o") {
            return i64::from_str_radix(oct, 8).ok().map(Raw::Int);
        }
    }
    if is_core_float(bytes) {
        s.parse::<f64>().ok().map(Raw::Float)
    } else {
        None
    }
}

/// `(\.[0-9]+ | [0-9]+ (\.[0-9]*)?) ([eE][-+]?[0-9]+)?`, the core schema's float
/// without its sign.
fn is_core_float(b: &[u8]) -> bool {
    let digits = |from: usize| b[from..].iter().take_while(|c| c.is_ascii_digit()).count();
    let mut i = digits(0);
    let int_digits = i;
    let mut frac_digits = 0;
    if b.get(i) == Some(&b'.') {
        frac_digits = digits(i + 1);
        i += 1 + frac_digits;
    }
    if int_digits == 0 && frac_digits == 0 {
        return false;
    }
    if matches!(b.get(i), Some(b'e' | b'E')) {
        i += 1;
        if matches!(b.get(i), Some(b'+' | b'-')) {
            i += 1;
        }
        let e = digits(i);
        if e == 0 {
            return false;
        }
        i += e;
    }
    i == b.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Tree<'_>, NodeError> {
        Tree::parse(text, TreeLimits::default())
    }

    #[test]
    fn scalars_follow_the_core_schema() {
        let cases = [
            ("1", Raw::Int(1)),
            ("-7", Raw::Int(-7)),
            ("0x1f", Raw::Int(31)),
            ("0o17", Raw::Int(15)),
            ("1.5", Raw::Float(1.5)),
            ("-.5e2", Raw::Float(-50.0)),
            ("3.", Raw::Float(3.0)),
            ("-.inf", Raw::Float(f64::NEG_INFINITY)),
            ("true", Raw::Bool(true)),
            ("~", Raw::Null),
        ];
        for (text, expected) in cases {
            assert_eq!(plain_scalar(text), Some(expected), "{text}");
        }
        for text in ["abc", "1.2.3", "e5", "0x", "--1", ".", "1e", "+"] {
            assert_eq!(plain_scalar(text), None, "{text}");
        }
        assert!(matches!(plain_scalar(".nan"), Some(Raw::Float(f)) if f.is_nan()));
    }

    #[test]
    fn quoted_numbers_stay_strings_and_positions_are_kept() {
        let tree = parse("a: '1'\nb:\n  - 2\n  - x\n").unwrap();
        let Value::Map(m) = tree.root().value() else {
            panic!()
        };
        assert!(matches!(m.find("a").unwrap().value(), Value::Str("1")));
        let b = m.find("b").unwrap();
        let Value::Seq(items) = b.value() else {
            panic!()
        };
        let x = items.get(1).unwrap();
        assert!(matches!(x.value(), Value::Str("x")));
        assert_eq!(x.location(), Location { line: 4, column: 5 });
    }

    #[test]
    fn aliases_share_the_anchored_node() {
        let tree = parse("a: &v [1, 2]\nb: *v\n").unwrap();
        let Value::Map(m) = tree.root().value() else {
            panic!()
        };
        let (a, b) = (m.find("a").unwrap(), m.find("b").unwrap());
        assert_eq!(a.index, b.index);
    }

    #[test]
    fn refuses_duplicates_bombs_depth_tags_and_second_documents() {
        let dup = parse("a: 1\nb: 2\na: 3\n").unwrap_err();
        assert!(dup.message.contains("`a` is given twice"));
        assert_eq!(dup.location, Some(Location { line: 3, column: 1 }));

        let mut bomb = String::from("a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n");
        let names = ["a", "b", "c", "d", "e", "f", "g", "h"];
        for w in names.windows(2) {
            bomb.push_str(&format!(
                "{}: &{} [{}]\n",
                w[1],
                w[1],
                vec![format!("*{}", w[0]); 10].join(", ")
            ));
        }
        assert!(parse(&bomb).unwrap_err().message.contains("alias bomb"));

        let deep_flow = format!("{}{}", "[".repeat(10_000), "]".repeat(10_000));
        assert!(
            parse(&deep_flow)
                .unwrap_err()
                .message
                .contains("too deeply")
        );
        let deep_block: String = (0..600)
            .map(|i| format!("{}- \n", "  ".repeat(i)))
            .collect();
        let e = parse(&deep_block).unwrap_err();
        assert!(e.message.contains("levels deep"), "{}", e.message);

        assert!(
            parse("a: !custom 1\n")
                .unwrap_err()
                .message
                .contains("not supported")
        );
        assert!(parse("a: !!str 1\n").is_ok());
        assert!(
            parse("a: 1\n---\nb: 2\n")
                .unwrap_err()
                .message
                .contains("one YAML document")
        );
        assert!(
            parse("# only a comment\n")
                .unwrap_err()
                .message
                .contains("no content")
        );
    }
}
