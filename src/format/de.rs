//! A serde `Deserializer` over the positioned YAML tree.
//!
//! It decodes the tree into the `ast` types with serde's derive, and because it
//! walks the tree itself it knows the line, column and scene path of every value:
//! each error on the way up is stamped with the deepest place it passed.

use super::error::{NodeError, colon_hint_for, one_of};
use super::path::Path;
use super::tree::{Entries, Items, NodeRef, Value};
use serde::de::{
    self, DeserializeSeed, Deserializer, EnumAccess, MapAccess, SeqAccess, VariantAccess, Visitor,
};

/// Decodes the node at `path` into `T`.
pub(crate) fn decode<'de, T: de::Deserialize<'de>>(
    node: NodeRef<'de>,
    path: &Path,
) -> Result<T, NodeError> {
    T::deserialize(NodeDeserializer { node, path })
}

struct NodeDeserializer<'de, 'p> {
    node: NodeRef<'de>,
    path: &'p Path<'p>,
}

impl<'de> NodeDeserializer<'de, '_> {
    fn locate<T>(&self, result: Result<T, NodeError>) -> Result<T, NodeError> {
        result.map_err(|e| e.at(self.node.location(), || self.path.to_string()))
    }

    fn unexpected(&self, expected: &str) -> NodeError {
        // `radius:1` is one string to YAML: say why, where a mapping was meant.
        let hint = match self.node.value() {
            Value::Str(s) => colon_hint_for(s),
            _ => None,
        };
        NodeError::new(format!(
            "expected {expected}, found {}{}",
            self.node.describe(),
            hint.unwrap_or_default()
        ))
    }

    fn any<V: Visitor<'de>>(&self, visitor: V) -> Result<V::Value, NodeError> {
        match self.node.value() {
            Value::Null => visitor.visit_unit(),
            Value::Bool(b) => visitor.visit_bool(b),
            Value::Int(i) => visitor.visit_i64(i),
            Value::Float(f) if f.is_finite() => visitor.visit_f64(f),
            Value::Float(_) => Err(NodeError::new(
                "numbers must be finite (NaN and infinity are not allowed)",
            )),
            Value::Str(s) => visitor.visit_borrowed_str(s),
            Value::Seq(items) => visitor.visit_seq(ItemAccess::new(items, self.path)),
            Value::Map(entries) => visitor.visit_map(EntryAccess::new(entries, self.path)),
        }
    }

    fn sequence<V: Visitor<'de>>(&self, visitor: V, expected: &str) -> Result<V::Value, NodeError> {
        let Value::Seq(items) = self.node.value() else {
            return Err(self.unexpected(expected));
        };
        let mut access = ItemAccess::new(items, self.path);
        let value = visitor.visit_seq(&mut access)?;
        if access.next < items.len() {
            return Err(NodeError::new(format!(
                "expected {expected}, found a list of {}",
                items.len()
            )));
        }
        Ok(value)
    }
}

impl<'de> Deserializer<'de> for NodeDeserializer<'de, '_> {
    type Error = NodeError;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, NodeError> {
        self.locate(self.any(visitor))
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, NodeError> {
        let result = match self.node.value() {
            Value::Null => visitor.visit_none(),
            _ => visitor.visit_some(NodeDeserializer {
                node: self.node,
                path: self.path,
            }),
        };
        self.locate(result)
    }

    fn deserialize_seq<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, NodeError> {
        self.locate(self.sequence(visitor, "a list"))
    }

    fn deserialize_tuple<V: Visitor<'de>>(
        self,
        len: usize,
        visitor: V,
    ) -> Result<V::Value, NodeError> {
        self.locate(self.sequence(visitor, &format!("a list of {len}")))
    }

    fn deserialize_tuple_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        len: usize,
        visitor: V,
    ) -> Result<V::Value, NodeError> {
        self.deserialize_tuple(len, visitor)
    }

    fn deserialize_map<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, NodeError> {
        let result = match self.node.value() {
            Value::Map(entries) => visitor.visit_map(EntryAccess::new(entries, self.path)),
            _ => Err(self.unexpected("a mapping (`key: value` lines or `{ ... }`)")),
        };
        self.locate(result)
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, NodeError> {
        let result = match self.node.value() {
            Value::Map(entries) => visitor.visit_map(EntryAccess::new(entries, self.path)),
            // `sphere:` with nothing after it means "all defaults".
            Value::Null => visitor.visit_map(EntryAccess::empty(self.path)),
            _ => Err(self.unexpected(&format!("a mapping with the keys {}", one_of(fields)))),
        };
        self.locate(result)
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, NodeError> {
        let result = match self.node.value() {
            Value::Str(_) => visitor.visit_enum(Variant {
                key: self.node,
                value: None,
                path: self.path,
            }),
            Value::Map(entries) if entries.len() == 1 => {
                let (key, value) = entries.get(0).expect("one entry");
                visitor.visit_enum(Variant {
                    key,
                    value: Some(value),
                    path: self.path,
                })
            }
            _ => Err(self.unexpected(&format!(
                "a single key naming the kind: {}",
                one_of(variants)
            ))),
        };
        self.locate(result)
    }

    fn deserialize_ignored_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, NodeError> {
        visitor.visit_unit()
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string
        bytes byte_buf unit unit_struct newtype_struct identifier
    }
}

/// Mapping keys: only strings are accepted (an integer key would otherwise pass
/// as a field index in serde's derive).
struct KeyDeserializer<'de, 'p> {
    key: NodeRef<'de>,
    path: &'p Path<'p>,
}

impl<'de> Deserializer<'de> for KeyDeserializer<'de, '_> {
    type Error = NodeError;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, NodeError> {
        let result = match self.key.value() {
            Value::Str(s) => visitor.visit_borrowed_str(s),
            _ => Err(NodeError::new(format!(
                "keys must be names, found {}",
                self.key.describe()
            ))),
        };
        result.map_err(|e| e.at(self.key.location(), || self.path.to_string()))
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string
        bytes byte_buf option unit unit_struct newtype_struct seq tuple
        tuple_struct map struct enum identifier ignored_any
    }
}

struct ItemAccess<'de, 'p> {
    items: Items<'de>,
    next: usize,
    path: &'p Path<'p>,
}

impl<'de, 'p> ItemAccess<'de, 'p> {
    fn new(items: Items<'de>, path: &'p Path<'p>) -> Self {
        ItemAccess {
            items,
            next: 0,
            path,
        }
    }
}

impl<'de> SeqAccess<'de> for ItemAccess<'de, '_> {
    type Error = NodeError;

    fn next_element_seed<T: DeserializeSeed<'de>>(
        &mut self,
        seed: T,
    ) -> Result<Option<T::Value>, NodeError> {
        let Some(node) = self.items.get(self.next) else {
            return Ok(None);
        };
        let path = self.path.index(self.next);
        self.next += 1;
        seed.deserialize(NodeDeserializer { node, path: &path })
            .map(Some)
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.items.len() - self.next)
    }
}

struct EntryAccess<'de, 'p> {
    entries: Option<Entries<'de>>,
    next: usize,
    path: &'p Path<'p>,
}

impl<'de, 'p> EntryAccess<'de, 'p> {
    fn new(entries: Entries<'de>, path: &'p Path<'p>) -> Self {
        EntryAccess {
            entries: Some(entries),
            next: 0,
            path,
        }
    }

    fn empty(path: &'p Path<'p>) -> Self {
        EntryAccess {
            entries: None,
            next: 0,
            path,
        }
    }

    fn entry(&self) -> Option<(NodeRef<'de>, NodeRef<'de>)> {
        self.entries?.get(self.next)
    }
}

impl<'de> MapAccess<'de> for EntryAccess<'de, '_> {
    type Error = NodeError;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, NodeError> {
        let Some((key, _)) = self.entry() else {
            return Ok(None);
        };
        seed.deserialize(KeyDeserializer {
            key,
            path: self.path,
        })
        .map(Some)
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, NodeError> {
        let (key, node) = self.entry().expect("serde asks for a value after its key");
        self.next += 1;
        let name = match key.value() {
            Value::Str(s) => s,
            _ => "?",
        };
        let path = self.path.key(name);
        seed.deserialize(NodeDeserializer { node, path: &path })
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.entries.map_or(0, |e| e.len()) - self.next)
    }
}

/// An enum written as `kind: {...}` (a one-key mapping) or as a bare `kind`.
struct Variant<'de, 'p> {
    key: NodeRef<'de>,
    value: Option<NodeRef<'de>>,
    path: &'p Path<'p>,
}

impl<'de, 'p> EnumAccess<'de> for Variant<'de, 'p> {
    type Error = NodeError;
    type Variant = VariantValue<'de, 'p>;

    fn variant_seed<V: DeserializeSeed<'de>>(
        self,
        seed: V,
    ) -> Result<(V::Value, Self::Variant), NodeError> {
        let tag = seed.deserialize(KeyDeserializer {
            key: self.key,
            path: self.path,
        })?;
        let name = match self.key.value() {
            Value::Str(s) => s,
            _ => "?",
        };
        Ok((
            tag,
            VariantValue {
                key: self.key,
                name,
                value: self.value,
                parent: self.path,
            },
        ))
    }
}

struct VariantValue<'de, 'p> {
    key: NodeRef<'de>,
    name: &'de str,
    value: Option<NodeRef<'de>>,
    parent: &'p Path<'p>,
}

impl<'de> VariantValue<'de, '_> {
    fn with_value<T>(
        self,
        f: impl FnOnce(NodeDeserializer<'de, '_>) -> Result<T, NodeError>,
    ) -> Result<T, NodeError> {
        let path = self.parent.key(self.name);
        match self.value {
            Some(node) => f(NodeDeserializer { node, path: &path }),
            None => Err(NodeError::new(format!(
                "`{}` needs settings: write `{}: {{ ... }}`",
                self.name, self.name
            ))
            .at(self.key.location(), || path.to_string())),
        }
    }
}

impl<'de> VariantAccess<'de> for VariantValue<'de, '_> {
    type Error = NodeError;

    fn unit_variant(self) -> Result<(), NodeError> {
        match self.value {
            None => Ok(()),
            Some(node) if matches!(node.value(), Value::Null) => Ok(()),
            Some(node) => {
                let path = self.parent.key(self.name);
                Err(NodeError::new(format!(
                    "`{}` takes no settings, found {}",
                    self.name,
                    node.describe()
                ))
                .at(node.location(), || path.to_string()))
            }
        }
    }

    fn newtype_variant_seed<T: DeserializeSeed<'de>>(self, seed: T) -> Result<T::Value, NodeError> {
        self.with_value(|d| seed.deserialize(d))
    }

    fn tuple_variant<V: Visitor<'de>>(self, len: usize, visitor: V) -> Result<V::Value, NodeError> {
        self.with_value(|d| d.deserialize_tuple(len, visitor))
    }

    fn struct_variant<V: Visitor<'de>>(
        self,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, NodeError> {
        self.with_value(|d| d.deserialize_struct("", fields, visitor))
    }
}
