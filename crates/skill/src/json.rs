//! JSON that keeps the order of object fields: the tree skills.json is laid out from, and the
//! opaque records it carries (the robot-side configuration).
//!
//! serde_json's `Value` sorts object keys unless its `preserve_order` feature is on, and that
//! feature would apply to every crate of the workspace (feature unification); [`OrderedJson`]
//! keeps the order here only. Values are built by serialising with serde straight into the
//! tree ([`OrderedJson::from_serialize`]), never by printing and re-reading text: serde_json
//! parses floats to the nearest representable value only with a feature it has off by
//! default, so a text round trip could change the last digit of a pose.

use serde::ser::{self, Serialize};
use serde::Deserialize;
use std::fmt::Display;

/// A JSON value whose objects keep their fields in order.
#[derive(Debug, Clone, PartialEq)]
pub enum OrderedJson {
    Null,
    Bool(bool),
    /// Finite (JSON has no NaN or infinity).
    Number(serde_json::Number),
    String(String),
    Array(Vec<OrderedJson>),
    /// Fields in the order of the text, or of the serialised struct's declaration.
    Object(Vec<(String, OrderedJson)>),
}

/// Why a value could not become JSON.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct JsonError(String);

impl ser::Error for JsonError {
    fn custom<T: Display>(message: T) -> JsonError {
        JsonError(message.to_string())
    }
}

impl OrderedJson {
    /// `value` as serde serialises it, fields in declaration order. A non-finite number or a
    /// map key that is not a string (or a number, written as a string as serde_json does) is
    /// an error, never a `null` or a dropped field.
    pub fn from_serialize<T: Serialize + ?Sized>(value: &T) -> Result<OrderedJson, JsonError> {
        value.serialize(TreeSerializer)
    }

    /// The value of `key` in an object (the first, should a text repeat a key).
    pub fn get(&self, key: &str) -> Option<&OrderedJson> {
        match self {
            OrderedJson::Object(fields) => fields.iter().find(|(k, _)| k == key).map(|(_, v)| v),
            _ => None,
        }
    }

    /// Reads the value as `T` (numbers passed on as they are, not through text).
    pub fn deserialize_into<T: serde::de::DeserializeOwned>(&self) -> Result<T, serde_json::Error> {
        serde_json::from_value(self.to_value())
    }

    /// The same value as serde_json's `Value` (whose objects sort their keys).
    pub fn to_value(&self) -> serde_json::Value {
        use serde_json::Value;
        match self {
            OrderedJson::Null => Value::Null,
            OrderedJson::Bool(b) => Value::Bool(*b),
            OrderedJson::Number(n) => Value::Number(n.clone()),
            OrderedJson::String(s) => Value::String(s.clone()),
            OrderedJson::Array(items) => Value::Array(items.iter().map(Self::to_value).collect()),
            OrderedJson::Object(fields) => Value::Object(
                fields
                    .iter()
                    .map(|(k, v)| (k.clone(), v.to_value()))
                    .collect(),
            ),
        }
    }

    /// One-line JSON with a space after `:` and `,`; numbers and strings as serde_json prints
    /// them (shortest round-trip numbers).
    pub fn compact(&self) -> String {
        match self {
            OrderedJson::Null => "null".to_string(),
            OrderedJson::Bool(b) => b.to_string(),
            OrderedJson::Number(n) => n.to_string(),
            OrderedJson::String(s) => quoted(s),
            OrderedJson::Array(items) => format!(
                "[{}]",
                items
                    .iter()
                    .map(OrderedJson::compact)
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            OrderedJson::Object(fields) => format!(
                "{{{}}}",
                fields
                    .iter()
                    .map(|(k, v)| format!("{}: {}", quoted(k), v.compact()))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        }
    }

    /// Pretty JSON that keeps a value on one line when it fits in `width` columns (atoms,
    /// poses, parameters), and otherwise puts one element or field per line, indented by two.
    pub fn pretty(&self, width: usize) -> String {
        let mut out = String::new();
        write_pretty(&mut out, self, 0, 0, width);
        out
    }
}

/// A JSON string literal (serde_json's escaping; displaying a `Value` cannot fail).
fn quoted(s: &str) -> String {
    serde_json::Value::String(s.to_string()).to_string()
}

/// `used` is the width already taken on the current line (indentation and key).
fn write_pretty(out: &mut String, value: &OrderedJson, indent: usize, used: usize, width: usize) {
    let compact = value.compact();
    let pad = " ".repeat(indent + 2);
    match value {
        OrderedJson::Array(items) if used + compact.len() > width => {
            out.push_str("[\n");
            for (i, item) in items.iter().enumerate() {
                out.push_str(&pad);
                write_pretty(out, item, indent + 2, indent + 2, width);
                out.push_str(if i + 1 < items.len() { ",\n" } else { "\n" });
            }
            out.push_str(&" ".repeat(indent));
            out.push(']');
        }
        OrderedJson::Object(fields) if used + compact.len() > width => {
            out.push_str("{\n");
            for (i, (key, item)) in fields.iter().enumerate() {
                let key = quoted(key);
                out.push_str(&pad);
                out.push_str(&key);
                out.push_str(": ");
                write_pretty(out, item, indent + 2, indent + 2 + key.len() + 2, width);
                out.push_str(if i + 1 < fields.len() { ",\n" } else { "\n" });
            }
            out.push_str(&" ".repeat(indent));
            out.push('}');
        }
        _ => out.push_str(&compact),
    }
}

impl Serialize for OrderedJson {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::{SerializeMap, SerializeSeq};
        match self {
            OrderedJson::Null => serializer.serialize_unit(),
            OrderedJson::Bool(b) => serializer.serialize_bool(*b),
            OrderedJson::Number(n) => n.serialize(serializer),
            OrderedJson::String(s) => serializer.serialize_str(s),
            OrderedJson::Array(items) => {
                let mut seq = serializer.serialize_seq(Some(items.len()))?;
                for item in items {
                    seq.serialize_element(item)?;
                }
                seq.end()
            }
            OrderedJson::Object(fields) => {
                let mut map = serializer.serialize_map(Some(fields.len()))?;
                for (k, v) in fields {
                    map.serialize_entry(k, v)?;
                }
                map.end()
            }
        }
    }
}

impl<'de> Deserialize<'de> for OrderedJson {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = OrderedJson;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a JSON value")
            }
            fn visit_unit<E>(self) -> Result<OrderedJson, E> {
                Ok(OrderedJson::Null)
            }
            fn visit_none<E>(self) -> Result<OrderedJson, E> {
                Ok(OrderedJson::Null)
            }
            fn visit_some<D: serde::Deserializer<'de>>(
                self,
                d: D,
            ) -> Result<OrderedJson, D::Error> {
                OrderedJson::deserialize(d)
            }
            fn visit_bool<E>(self, b: bool) -> Result<OrderedJson, E> {
                Ok(OrderedJson::Bool(b))
            }
            fn visit_i64<E>(self, n: i64) -> Result<OrderedJson, E> {
                Ok(OrderedJson::Number(n.into()))
            }
            fn visit_u64<E>(self, n: u64) -> Result<OrderedJson, E> {
                Ok(OrderedJson::Number(n.into()))
            }
            fn visit_f64<E: serde::de::Error>(self, x: f64) -> Result<OrderedJson, E> {
                serde_json::Number::from_f64(x)
                    .map(OrderedJson::Number)
                    .ok_or_else(|| E::custom(format!("non-finite number {x}")))
            }
            fn visit_str<E>(self, s: &str) -> Result<OrderedJson, E> {
                Ok(OrderedJson::String(s.to_string()))
            }
            fn visit_string<E>(self, s: String) -> Result<OrderedJson, E> {
                Ok(OrderedJson::String(s))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<OrderedJson, A::Error> {
                let mut items = Vec::new();
                while let Some(item) = seq.next_element()? {
                    items.push(item);
                }
                Ok(OrderedJson::Array(items))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut map: A,
            ) -> Result<OrderedJson, A::Error> {
                let mut fields = Vec::new();
                while let Some((k, v)) = map.next_entry::<String, OrderedJson>()? {
                    fields.push((k, v));
                }
                Ok(OrderedJson::Object(fields))
            }
        }
        deserializer.deserialize_any(Visitor)
    }
}

/// Serialises into an [`OrderedJson`] tree with serde_json's data model: `None` and unit are
/// `null`, a unit variant its name, other variants `{"Name": content}`, bytes an array.
struct TreeSerializer;

fn number(n: impl Into<serde_json::Number>) -> Result<OrderedJson, JsonError> {
    Ok(OrderedJson::Number(n.into()))
}

fn float(x: f64) -> Result<OrderedJson, JsonError> {
    serde_json::Number::from_f64(x)
        .map(OrderedJson::Number)
        .ok_or_else(|| JsonError(format!("non-finite number {x} (JSON has none)")))
}

impl ser::Serializer for TreeSerializer {
    type Ok = OrderedJson;
    type Error = JsonError;
    type SerializeSeq = SeqBuilder;
    type SerializeTuple = SeqBuilder;
    type SerializeTupleStruct = SeqBuilder;
    type SerializeTupleVariant = SeqBuilder;
    type SerializeMap = MapBuilder;
    type SerializeStruct = MapBuilder;
    type SerializeStructVariant = MapBuilder;

    fn serialize_bool(self, v: bool) -> Result<OrderedJson, JsonError> {
        Ok(OrderedJson::Bool(v))
    }
    fn serialize_i8(self, v: i8) -> Result<OrderedJson, JsonError> {
        number(v)
    }
    fn serialize_i16(self, v: i16) -> Result<OrderedJson, JsonError> {
        number(v)
    }
    fn serialize_i32(self, v: i32) -> Result<OrderedJson, JsonError> {
        number(v)
    }
    fn serialize_i64(self, v: i64) -> Result<OrderedJson, JsonError> {
        number(v)
    }
    fn serialize_u8(self, v: u8) -> Result<OrderedJson, JsonError> {
        number(v)
    }
    fn serialize_u16(self, v: u16) -> Result<OrderedJson, JsonError> {
        number(v)
    }
    fn serialize_u32(self, v: u32) -> Result<OrderedJson, JsonError> {
        number(v)
    }
    fn serialize_u64(self, v: u64) -> Result<OrderedJson, JsonError> {
        number(v)
    }
    fn serialize_f32(self, v: f32) -> Result<OrderedJson, JsonError> {
        float(f64::from(v))
    }
    fn serialize_f64(self, v: f64) -> Result<OrderedJson, JsonError> {
        float(v)
    }
    fn serialize_char(self, v: char) -> Result<OrderedJson, JsonError> {
        Ok(OrderedJson::String(v.to_string()))
    }
    fn serialize_str(self, v: &str) -> Result<OrderedJson, JsonError> {
        Ok(OrderedJson::String(v.to_string()))
    }
    fn serialize_bytes(self, v: &[u8]) -> Result<OrderedJson, JsonError> {
        Ok(OrderedJson::Array(
            v.iter().map(|b| OrderedJson::Number((*b).into())).collect(),
        ))
    }
    fn serialize_none(self) -> Result<OrderedJson, JsonError> {
        Ok(OrderedJson::Null)
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<OrderedJson, JsonError> {
        value.serialize(self)
    }
    fn serialize_unit(self) -> Result<OrderedJson, JsonError> {
        Ok(OrderedJson::Null)
    }
    fn serialize_unit_struct(self, _name: &'static str) -> Result<OrderedJson, JsonError> {
        Ok(OrderedJson::Null)
    }
    fn serialize_unit_variant(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
    ) -> Result<OrderedJson, JsonError> {
        Ok(OrderedJson::String(variant.to_string()))
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _name: &'static str,
        value: &T,
    ) -> Result<OrderedJson, JsonError> {
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
        value: &T,
    ) -> Result<OrderedJson, JsonError> {
        Ok(OrderedJson::Object(vec![(
            variant.to_string(),
            value.serialize(TreeSerializer)?,
        )]))
    }
    fn serialize_seq(self, len: Option<usize>) -> Result<SeqBuilder, JsonError> {
        Ok(SeqBuilder {
            variant: None,
            items: Vec::with_capacity(len.unwrap_or(0)),
        })
    }
    fn serialize_tuple(self, len: usize) -> Result<SeqBuilder, JsonError> {
        self.serialize_seq(Some(len))
    }
    fn serialize_tuple_struct(
        self,
        _name: &'static str,
        len: usize,
    ) -> Result<SeqBuilder, JsonError> {
        self.serialize_seq(Some(len))
    }
    fn serialize_tuple_variant(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
        len: usize,
    ) -> Result<SeqBuilder, JsonError> {
        Ok(SeqBuilder {
            variant: Some(variant),
            items: Vec::with_capacity(len),
        })
    }
    fn serialize_map(self, len: Option<usize>) -> Result<MapBuilder, JsonError> {
        Ok(MapBuilder {
            variant: None,
            fields: Vec::with_capacity(len.unwrap_or(0)),
            key: None,
        })
    }
    fn serialize_struct(self, _name: &'static str, len: usize) -> Result<MapBuilder, JsonError> {
        self.serialize_map(Some(len))
    }
    fn serialize_struct_variant(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
        len: usize,
    ) -> Result<MapBuilder, JsonError> {
        Ok(MapBuilder {
            variant: Some(variant),
            fields: Vec::with_capacity(len),
            key: None,
        })
    }
}

/// `{"Variant": content}` for enum variants with content, `content` otherwise.
fn wrap(variant: Option<&'static str>, content: OrderedJson) -> OrderedJson {
    match variant {
        Some(name) => OrderedJson::Object(vec![(name.to_string(), content)]),
        None => content,
    }
}

struct SeqBuilder {
    variant: Option<&'static str>,
    items: Vec<OrderedJson>,
}

impl SeqBuilder {
    fn push<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), JsonError> {
        self.items.push(value.serialize(TreeSerializer)?);
        Ok(())
    }
    fn finish(self) -> Result<OrderedJson, JsonError> {
        Ok(wrap(self.variant, OrderedJson::Array(self.items)))
    }
}

/// serde's four sequence shapes all push elements and end as one array.
macro_rules! seq_shape {
    ($($shape:ident :: $method:ident),+) => {$(
        impl ser::$shape for SeqBuilder {
            type Ok = OrderedJson;
            type Error = JsonError;
            fn $method<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), JsonError> {
                self.push(value)
            }
            fn end(self) -> Result<OrderedJson, JsonError> {
                self.finish()
            }
        }
    )+};
}

seq_shape!(
    SerializeSeq::serialize_element,
    SerializeTuple::serialize_element,
    SerializeTupleStruct::serialize_field,
    SerializeTupleVariant::serialize_field
);

struct MapBuilder {
    variant: Option<&'static str>,
    fields: Vec<(String, OrderedJson)>,
    /// The key of `serialize_key`, waiting for its `serialize_value`.
    key: Option<String>,
}

impl MapBuilder {
    fn field<T: Serialize + ?Sized>(&mut self, key: &str, value: &T) -> Result<(), JsonError> {
        self.fields
            .push((key.to_string(), value.serialize(TreeSerializer)?));
        Ok(())
    }
    fn finish(self) -> Result<OrderedJson, JsonError> {
        Ok(wrap(self.variant, OrderedJson::Object(self.fields)))
    }
}

/// A map key as serde_json writes it: a string, or a number or bool as its text.
fn key_text(key: OrderedJson) -> Result<String, JsonError> {
    match key {
        OrderedJson::String(s) => Ok(s),
        OrderedJson::Number(n) => Ok(n.to_string()),
        OrderedJson::Bool(b) => Ok(b.to_string()),
        other => Err(JsonError(format!(
            "a map key must be a string, found {}",
            other.compact()
        ))),
    }
}

impl ser::SerializeMap for MapBuilder {
    type Ok = OrderedJson;
    type Error = JsonError;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), JsonError> {
        self.key = Some(key_text(key.serialize(TreeSerializer)?)?);
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), JsonError> {
        let key = self
            .key
            .take()
            .ok_or_else(|| JsonError("a map value without its key".to_string()))?;
        self.field(&key, value)
    }
    fn end(self) -> Result<OrderedJson, JsonError> {
        self.finish()
    }
}

/// serde's two struct shapes both add named fields and end as one object.
macro_rules! struct_shape {
    ($($shape:ident),+) => {$(
        impl ser::$shape for MapBuilder {
            type Ok = OrderedJson;
            type Error = JsonError;
            fn serialize_field<T: Serialize + ?Sized>(
                &mut self,
                key: &'static str,
                value: &T,
            ) -> Result<(), JsonError> {
                self.field(key, value)
            }
            fn end(self) -> Result<OrderedJson, JsonError> {
                self.finish()
            }
        }
    )+};
}

struct_shape!(SerializeStruct, SerializeStructVariant);

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Serialize;
    use std::collections::BTreeMap;

    #[derive(Serialize)]
    #[serde(rename_all = "snake_case")]
    enum Kind {
        Plain,
        Pair(u8, u8),
        Named { at: i32 },
        Wrapped(bool),
    }

    #[derive(Serialize)]
    struct Sample<'a> {
        zulu: f64,
        alpha: Option<&'a str>,
        #[serde(skip_serializing_if = "Option::is_none")]
        skipped: Option<u8>,
        kinds: Vec<Kind>,
        table: BTreeMap<u32, (char, ())>,
    }

    #[test]
    fn serialises_as_serde_json_does_but_keeps_the_field_order() {
        let sample = Sample {
            zulu: 0.1 + 0.2,
            alpha: None,
            skipped: None,
            kinds: vec![
                Kind::Plain,
                Kind::Pair(1, 2),
                Kind::Named { at: -3 },
                Kind::Wrapped(true),
            ],
            table: BTreeMap::from([(7, ('"', ()))]),
        };
        let tree = OrderedJson::from_serialize(&sample).expect("serialises");
        let text = tree.compact();
        assert_eq!(
            text,
            r#"{"zulu": 0.30000000000000004, "alpha": null, "kinds": ["plain", {"pair": [1, 2]}, {"named": {"at": -3}}, {"wrapped": true}], "table": {"7": ["\"", null]}}"#
        );
        // The same value as serde_json's own serialisation (which sorts keys in a Value).
        assert_eq!(
            tree.to_value(),
            serde_json::to_value(&sample).expect("serde_json")
        );
    }

    #[test]
    fn numbers_are_exact_and_non_finite_ones_are_errors() {
        // Values whose text serde_json's default parser would not read back to the same bits.
        for x in [
            0.9999981005117469_f64,
            -0.0018813879121362398,
            0.00036857884424027236,
        ] {
            let tree = OrderedJson::from_serialize(&x).expect("finite");
            assert_eq!(
                tree.compact(),
                serde_json::to_string(&x).expect("serde_json")
            );
            let back: f64 = tree.deserialize_into().expect("reads");
            assert_eq!(back.to_bits(), x.to_bits());
        }
        for x in [f64::NAN, f64::INFINITY] {
            let err = OrderedJson::from_serialize(&[1.0, x]).expect_err("non-finite");
            assert!(err.to_string().contains("non-finite"), "{err}");
        }
        let err = OrderedJson::from_serialize(&BTreeMap::from([((), 1)])).expect_err("key");
        assert!(err.to_string().contains("map key"), "{err}");
    }

    #[test]
    fn pretty_keeps_what_fits_on_one_line() {
        let tree: OrderedJson =
            serde_json::from_str(r#"{"b": [1, 2], "a": {"long": "xxxxxxxxxxxxxxxxxxxx"}}"#)
                .expect("JSON");
        assert_eq!(
            tree.pretty(100),
            r#"{"b": [1, 2], "a": {"long": "xxxxxxxxxxxxxxxxxxxx"}}"#
        );
        assert_eq!(
            tree.pretty(40),
            "{\n  \"b\": [1, 2],\n  \"a\": {\"long\": \"xxxxxxxxxxxxxxxxxxxx\"}\n}"
        );
        assert_eq!(
            tree.pretty(20),
            "{\n  \"b\": [1, 2],\n  \"a\": {\n    \"long\": \"xxxxxxxxxxxxxxxxxxxx\"\n  }\n}"
        );
    }
}
