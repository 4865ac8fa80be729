//! The keys of the diagram format, read off the serde types themselves.
//!
//! [`schema`] runs the [`Diagram`] deserializer against a tracing deserializer that
//! records what each key asks for (a number, a list of 3, a table with these fields, one
//! of these names) instead of reading a file. Nothing here is a hand-written list, so a key
//! added to the format is known to the error messages ("did you mean", "expected a list
//! of 3 numbers") and to the README test the moment it is added.
//!
//! Keys read by a visitor of its own (`deserialize_any` or `deserialize_map`: a material
//! that is a name or a table, `mesh = "cube"` or `{ sphere = { … } }`, `edges` as one
//! table or a list of them) are probed: one pass offers a table whose only key is a
//! probe, and the refusal names the fields or the enum's variants; another offers a list.
//! A key that takes one table or a list of such tables keeps the tables' keys at
//! `path.key`, and looks `path.N.key` up there.
//!
//! Paths are dotted as in a panel's `set`, with `N` for a list index:
//! `objects.N.material.shininess`, `objects.N.mesh.sphere.stacks`.

use std::borrow::Cow;
use std::cell::RefCell;
use std::collections::{BTreeMap, HashMap};
use std::fmt;
use std::sync::OnceLock;

use serde::Deserialize;
use serde::de::{
    self, DeserializeSeed, EnumAccess, IntoDeserializer, MapAccess, SeqAccess, VariantAccess,
    Visitor,
};

use super::format::Diagram;

/// What a key holds.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Shape {
    /// A number (integer or decimal).
    Number,
    /// A whole number, 0 or more.
    Count,
    /// `true` or `false`.
    Bool,
    /// Text in quotes.
    Text,
    /// A list; `len` when it has a fixed length. Its items are at `path.N`.
    List {
        /// The required length, if fixed.
        len: Option<usize>,
    },
    /// A table of named keys, at `path.key`.
    Table,
    /// One of several names (`"flat"`, `"phong"`); variants with contents are tables
    /// `{ name = … }` whose contents are at `path.name`.
    OneOf(Vec<Variant>),
    /// Either text or a table of keys (a material: a preset name or coefficients).
    TextOrTable,
    /// One table, or a list of such tables (`edges = { … }` or `edges = [{ … }, { … }]`).
    /// The keys are at `path.key` for both forms: `path.N.key` is looked up there.
    TableOrTables,
    /// Any TOML value (a panel's replacements, a sweep's values).
    Any,
}

/// One name a [`Shape::OneOf`] key accepts.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Variant {
    /// The name as written in files.
    pub name: &'static str,
    /// Whether the name stands alone (`mesh = "cube"`) rather than carrying contents
    /// (`mesh = { sphere = { … } }`). A name may do both (`mesh = "teapot"` or
    /// `{ teapot = { subdivisions = 16 } }`): then the schema also has keys under it.
    pub unit: bool,
}

/// Every key of the format, by dotted path.
#[derive(Clone, Debug, Default)]
pub struct Schema {
    shapes: BTreeMap<String, Shape>,
    /// The keys a table accepts, in declaration order, by the table's path.
    fields: BTreeMap<String, Vec<&'static str>>,
}

impl Schema {
    /// Every path with its shape, sorted.
    pub fn keys(&self) -> impl Iterator<Item = (&str, &Shape)> {
        self.shapes.iter().map(|(k, v)| (k.as_str(), v))
    }

    /// The shape at a dotted path (`N` for indices).
    pub fn shape(&self, path: &str) -> Option<&Shape> {
        let (path, item) = self.canonical(path);
        let shape = self.shapes.get(path.as_ref())?;
        Some(if item { &Shape::Table } else { shape })
    }

    /// The keys the table at `path` accepts (`""` is the top level).
    pub fn fields(&self, path: &str) -> &[&'static str] {
        self.fields
            .get(self.canonical(path).0.as_ref())
            .map_or(&[], Vec::as_slice)
    }

    /// `path` with the index left out after every [`Shape::TableOrTables`] key (where
    /// the schema keeps the keys of both forms), and whether it named an item of such
    /// a list itself.
    fn canonical<'p>(&self, path: &'p str) -> (Cow<'p, str>, bool) {
        if !path.contains(".N") {
            return (Cow::Borrowed(path), false);
        }
        let mut out = String::new();
        let mut item = false;
        for segment in path.split('.') {
            item = segment == "N" && self.shapes.get(&out) == Some(&Shape::TableOrTables);
            if item {
                continue;
            }
            if !out.is_empty() {
                out.push('.');
            }
            out.push_str(segment);
        }
        (Cow::Owned(out), item)
    }

    /// What the key at `path` takes, in plain words: "a number", "a list of 3 numbers",
    /// "one of "flat", "gouraud" or "phong"".
    pub fn describe(&self, path: &str) -> Option<String> {
        let shape = self.shape(path)?;
        let path = self.canonical(path).0;
        Some(match shape {
            Shape::Number => "a number".to_owned(),
            Shape::Count => "a whole number (0 or more)".to_owned(),
            Shape::Bool => "true or false".to_owned(),
            Shape::Text => "text in quotes".to_owned(),
            Shape::Table => "a table { … }".to_owned(),
            Shape::TextOrTable => "a name in quotes or a table { … }".to_owned(),
            Shape::TableOrTables => "a table { … } or a list of tables [{ … }, …]".to_owned(),
            Shape::Any => "a value".to_owned(),
            Shape::OneOf(variants) => {
                // A name that also opens a table (`"teapot"`, `{ teapot = … }`) is listed
                // in both forms.
                let names: Vec<String> = variants
                    .iter()
                    .flat_map(|v| {
                        let contents = self.shapes.contains_key(&format!("{path}.{}", v.name));
                        let bare = v.unit.then(|| format!("\"{}\"", v.name));
                        let table = (!v.unit || contents).then(|| format!("{{ {} = … }}", v.name));
                        bare.into_iter().chain(table)
                    })
                    .collect();
                format!("one of {}", super::messages::or_list(&names))
            }
            Shape::List { len } => {
                let item = format!("{path}.N");
                let (one, many) = match self.shape(&item) {
                    Some(Shape::Number) => ("number".to_owned(), "numbers".to_owned()),
                    Some(Shape::Count) => ("whole number".to_owned(), "whole numbers".to_owned()),
                    Some(Shape::Text) => ("text".to_owned(), "texts".to_owned()),
                    Some(Shape::Bool) => ("true or false".to_owned(), "true or false".to_owned()),
                    Some(Shape::Table) => ("table".to_owned(), "tables".to_owned()),
                    Some(Shape::OneOf(_)) => (
                        self.describe(&item).unwrap_or_default(),
                        format!("names, each {}", self.describe(&item).unwrap_or_default()),
                    ),
                    Some(Shape::List { len: Some(n) }) => (
                        format!("list of {n}"),
                        format!("lists of {n} {}", self.item_words(&item)),
                    ),
                    _ => ("value".to_owned(), "values".to_owned()),
                };
                match len {
                    Some(1) => format!("a list of 1 {one}"),
                    Some(n) => format!("a list of {n} {many}"),
                    None => format!("a list of {many}"),
                }
            }
        })
    }

    /// "numbers" for a list of numbers.
    fn item_words(&self, list: &str) -> &'static str {
        match self.shape(&format!("{list}.N")) {
            Some(Shape::Number) => "numbers",
            Some(Shape::Text) => "texts",
            _ => "values",
        }
    }
}

/// The schema of [`Diagram`], traced once. Should the trace fail (a format type that the
/// tracer cannot walk; the tests trace it), messages fall back to serde's own words.
pub fn schema() -> &'static Schema {
    static SCHEMA: OnceLock<Schema> = OnceLock::new();
    SCHEMA.get_or_init(|| trace().unwrap_or_default())
}

/// A dotted schema path for a key path (indices become `N`).
pub fn schema_path<'a>(segments: impl IntoIterator<Item = &'a str>) -> String {
    segments
        .into_iter()
        .map(|s| {
            if !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit()) {
                "N"
            } else {
                s
            }
        })
        .collect::<Vec<_>>()
        .join(".")
}

/// The key a probing map offers to learn a table's fields from its "unknown field" error.
const PROBE: &str = "\u{0}probe";

/// What probing passes learnt of a value read by `deserialize_any` or
/// `deserialize_map` (a visitor of its own: the tracer cannot see the type behind it).
#[derive(Clone, Copy, Debug)]
struct Probed {
    /// What the visitor did with a table whose only key is the probe.
    table: TableForm,
    /// Whether it also takes a list (asked only of `deserialize_any` tables), once known.
    list: Option<bool>,
    /// For an enum read from a table by `deserialize_any`: how many of its names have
    /// been offered as bare text, and which of them were taken (bit `i` for variant `i`):
    /// `mesh = "teapot"` as well as `{ teapot = { … } }`.
    names: (usize, u64),
}

#[derive(Clone, Copy, Debug)]
enum TableForm {
    /// A table with these keys.
    Fields(&'static [&'static str]),
    /// An enum read from a table of one key: `{ sphere = { … } }`.
    Variants(&'static [&'static str]),
    /// Nothing the tracer can walk (a free-form table, any TOML value).
    Opaque,
}

/// What the tracer has learnt across passes.
#[derive(Default)]
struct State {
    schema: Schema,
    /// For each enum path: its variant count and which variants have been walked.
    enums: HashMap<String, Vec<bool>>,
    /// Enum variants chosen in the current pass.
    chosen: Vec<(String, usize)>,
    /// What each probed path takes.
    probed: HashMap<String, Probed>,
}

#[derive(Debug)]
enum TraceError {
    /// A real failure of the trace.
    Custom(String),
    /// The probe key was refused by a table with these fields (path filled in by the map).
    Fields(Option<String>, &'static [&'static str]),
    /// The probe key was refused as a variant name of these.
    Variants(Option<String>, &'static [&'static str]),
    /// A visitor that takes no table (path filled in by the tracer).
    Opaque(Option<String>),
    /// Whether a visitor took a list when offered one.
    List(Option<String>, bool),
    /// Whether a visitor took the next variant name of an enum as bare text.
    Name(String, bool),
}

impl fmt::Display for TraceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Custom(message) => f.write_str(message),
            Self::Fields(path, _) => write!(f, "fields of {path:?} not traced"),
            Self::Variants(path, _) => write!(f, "variants of {path:?} not traced"),
            Self::Opaque(path) => write!(f, "value at {path:?} not traced"),
            Self::List(path, _) => write!(f, "list at {path:?} not traced"),
            Self::Name(path, _) => write!(f, "names at {path:?} not traced"),
        }
    }
}

impl std::error::Error for TraceError {}

impl de::Error for TraceError {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        Self::Custom(msg.to_string())
    }

    fn unknown_field(field: &str, expected: &'static [&'static str]) -> Self {
        if field == PROBE {
            Self::Fields(None, expected)
        } else {
            Self::Custom(format!("unknown field {field}"))
        }
    }

    fn unknown_variant(variant: &str, expected: &'static [&'static str]) -> Self {
        if variant == PROBE {
            Self::Variants(None, expected)
        } else {
            Self::Custom(format!("unknown variant {variant}"))
        }
    }

    fn invalid_type(_: de::Unexpected<'_>, _: &dyn de::Expected) -> Self {
        Self::Opaque(None)
    }
}

type Result<T> = std::result::Result<T, TraceError>;

/// Traces [`Diagram`] until a pass walks no enum variant that was not walked before.
pub fn trace() -> std::result::Result<Schema, String> {
    trace_passes().map_err(|e| e.to_string())
}

fn trace_passes() -> Result<Schema> {
    let state = RefCell::new(State::default());
    for _ in 0..10_000 {
        state.borrow_mut().chosen.clear();
        let outcome = Diagram::deserialize(Tracer {
            state: &state,
            path: String::new(),
        });
        let mut s = state.borrow_mut();
        match outcome {
            Ok(_) => {
                let chosen = std::mem::take(&mut s.chosen);
                let mut new = false;
                for (path, index) in chosen {
                    if let Some(seen) = s.enums.get_mut(&path) {
                        new |= !seen[index];
                        seen[index] = true;
                    }
                }
                if !new && s.enums.values().all(|seen| seen.iter().all(|&b| b)) {
                    let mut schema = std::mem::take(&mut s.schema);
                    mark_variants_with_contents(&mut schema);
                    mark_bare_names(&mut schema, &s.probed);
                    return Ok(schema);
                }
            }
            Err(TraceError::Fields(Some(path), fields)) => {
                s.probed
                    .insert(path, Probed::new(TableForm::Fields(fields)));
            }
            Err(TraceError::Variants(Some(path), variants)) => {
                s.probed
                    .insert(path, Probed::new(TableForm::Variants(variants)));
            }
            Err(TraceError::Opaque(Some(path))) => {
                s.probed.insert(path, Probed::new(TableForm::Opaque));
            }
            Err(TraceError::List(Some(path), takes)) => {
                if let Some(p) = s.probed.get_mut(&path) {
                    p.list = Some(takes);
                }
            }
            Err(TraceError::Name(path, takes)) => {
                if let Some(p) = s.probed.get_mut(&path) {
                    let (offered, taken) = p.names;
                    p.names = (offered + 1, taken | (u64::from(takes) << offered));
                }
            }
            Err(e) => return Err(e),
        }
    }
    Err(TraceError::Custom("the trace did not finish".into()))
}

impl Probed {
    fn new(table: TableForm) -> Self {
        Self {
            table,
            list: None,
            names: (0, 0),
        }
    }
}

/// Variants walked through a table (`{ obj = "…" }` read by a visitor of its own) are
/// known to have contents once something was recorded under them.
fn mark_variants_with_contents(schema: &mut Schema) {
    let with_contents: Vec<(String, &'static str)> = schema
        .shapes
        .iter()
        .filter_map(|(path, shape)| match shape {
            Shape::OneOf(variants) => Some(
                variants
                    .iter()
                    .filter(|v| schema.shapes.contains_key(&format!("{path}.{}", v.name)))
                    .map(|v| (path.clone(), v.name))
                    .collect::<Vec<_>>(),
            ),
            _ => None,
        })
        .flatten()
        .collect();
    for (path, name) in with_contents {
        if let Some(Shape::OneOf(variants)) = schema.shapes.get_mut(&path)
            && let Some(v) = variants.iter_mut().find(|v| v.name == name)
        {
            v.unit = false;
        }
    }
}

/// Variants of enums read by a visitor of their own that also stand alone as names.
fn mark_bare_names(schema: &mut Schema, probed: &HashMap<String, Probed>) {
    for (path, p) in probed {
        if let (TableForm::Variants(_), Some(Shape::OneOf(variants))) =
            (p.table, schema.shapes.get_mut(path))
        {
            for (i, v) in variants.iter_mut().enumerate() {
                v.unit |= i < 64 && p.names.1 & (1 << i) != 0;
            }
        }
    }
}

/// A deserializer that records what is asked of it at `path`.
struct Tracer<'s> {
    state: &'s RefCell<State>,
    path: String,
}

impl<'s> Tracer<'s> {
    fn child(&self, segment: &str) -> Self {
        Self {
            state: self.state,
            path: if self.path.is_empty() {
                segment.to_owned()
            } else {
                format!("{}.{segment}", self.path)
            },
        }
    }

    fn record(&self, shape: Shape) {
        if !self.path.is_empty() {
            self.state
                .borrow_mut()
                .schema
                .shapes
                .insert(self.path.clone(), shape);
        }
    }

    fn record_fields(&self, fields: &'static [&'static str]) {
        self.state
            .borrow_mut()
            .schema
            .fields
            .insert(self.path.clone(), fields.to_vec());
    }

    /// Picks the variant of the enum at this path to walk in this pass: the first not yet
    /// walked. Records the enum's names (unit until a variant shows contents).
    fn choose(&self, variants: &'static [&'static str]) -> usize {
        let mut s = self.state.borrow_mut();
        let seen = s
            .enums
            .entry(self.path.clone())
            .or_insert_with(|| vec![false; variants.len()]);
        let index = seen.iter().position(|&b| !b).unwrap_or(0);
        s.chosen.push((self.path.clone(), index));
        let entry = s.schema.shapes.entry(self.path.clone()).or_insert_with(|| {
            Shape::OneOf(
                variants
                    .iter()
                    .map(|&name| Variant { name, unit: true })
                    .collect(),
            )
        });
        if !matches!(entry, Shape::OneOf(_)) {
            *entry = Shape::OneOf(
                variants
                    .iter()
                    .map(|&name| Variant { name, unit: true })
                    .collect(),
            );
        }
        index
    }

    /// A value read by a visitor of its own, through `deserialize_any` (`any`) or
    /// `deserialize_map`. Unknown paths are probed first: a pass offers a table with the
    /// probe key only (the refusal names the fields or variants), another offers a list.
    fn walk_probed<'de, V: Visitor<'de>>(self, visitor: V, any: bool) -> Result<V::Value> {
        let probed = self.state.borrow().probed.get(&self.path).copied();
        let path = self.path.clone();
        let Some(probed) = probed else {
            return visitor
                .visit_map(TraceMap {
                    tracer: self,
                    fields: &[PROBE],
                    next: 0,
                })
                .map_err(|e| match e {
                    TraceError::Fields(None, fields) => TraceError::Fields(Some(path), fields),
                    TraceError::Variants(None, names) => TraceError::Variants(Some(path), names),
                    TraceError::Opaque(None) => TraceError::Opaque(Some(path)),
                    other => other,
                });
        };
        match probed.table {
            TableForm::Opaque => {
                self.record(Shape::Any);
                if any {
                    visitor.visit_str("")
                } else {
                    visitor.visit_map(TraceMap {
                        tracer: self,
                        fields: &[],
                        next: 0,
                    })
                }
            }
            TableForm::Fields(_) if any && probed.list.is_none() => {
                visitor.visit_seq(ProbeSeq).map_err(|e| match e {
                    TraceError::List(None, takes) => TraceError::List(Some(path), takes),
                    TraceError::Opaque(None) => TraceError::List(Some(path), false),
                    other => other,
                })
            }
            TableForm::Fields(_) if probed.list == Some(true) => {
                // The list's one item is traced at this path: its keys are the table's.
                let state = self.state;
                let value = visitor.visit_seq(TraceSeq {
                    tracer: self,
                    left: 1,
                })?;
                Tracer { state, path }.record(Shape::TableOrTables);
                Ok(value)
            }
            TableForm::Fields(fields) => {
                self.record(if any {
                    Shape::TextOrTable
                } else {
                    Shape::Table
                });
                self.record_fields(fields);
                visitor.visit_map(TraceMap {
                    tracer: self,
                    fields,
                    next: 0,
                })
            }
            TableForm::Variants(variants) if any && probed.names.0 < variants.len() => {
                let name = variants[probed.names.0];
                let takes = visitor.visit_str::<TraceError>(name).is_ok();
                Err(TraceError::Name(path, takes))
            }
            TableForm::Variants(variants) => {
                let index = self.choose(variants);
                visitor.visit_map(TraceMap {
                    tracer: self,
                    fields: &variants[index..=index],
                    next: 0,
                })
            }
        }
    }
}

macro_rules! number {
    ($($method:ident)*) => {$(
        fn $method<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
            self.record(Shape::Number);
            visitor.visit_f64(1.0)
        }
    )*};
}

macro_rules! count {
    ($($method:ident)*) => {$(
        fn $method<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
            self.record(Shape::Count);
            visitor.visit_u64(1)
        }
    )*};
}

impl<'de> de::Deserializer<'de> for Tracer<'_> {
    type Error = TraceError;

    number!(deserialize_f32 deserialize_f64 deserialize_i8 deserialize_i16 deserialize_i32
        deserialize_i64);
    count!(deserialize_u8 deserialize_u16 deserialize_u32 deserialize_u64);

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
        self.walk_probed(visitor, true)
    }

    fn deserialize_bool<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
        self.record(Shape::Bool);
        visitor.visit_bool(false)
    }

    fn deserialize_char<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
        self.record(Shape::Text);
        visitor.visit_char('a')
    }

    fn deserialize_str<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
        self.record(Shape::Text);
        visitor.visit_str("")
    }

    fn deserialize_string<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
        self.deserialize_str(visitor)
    }

    fn deserialize_bytes<V: Visitor<'de>>(self, _: V) -> Result<V::Value> {
        Err(TraceError::Custom(format!("{}: bytes", self.path)))
    }

    fn deserialize_byte_buf<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
        self.deserialize_bytes(visitor)
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
        visitor.visit_some(self)
    }

    fn deserialize_unit<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
        visitor.visit_unit()
    }

    fn deserialize_unit_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        visitor: V,
    ) -> Result<V::Value> {
        visitor.visit_unit()
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        visitor: V,
    ) -> Result<V::Value> {
        visitor.visit_newtype_struct(self)
    }

    fn deserialize_seq<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
        self.record(Shape::List { len: None });
        visitor.visit_seq(TraceSeq {
            tracer: self.child("N"),
            left: 1,
        })
    }

    fn deserialize_tuple<V: Visitor<'de>>(self, len: usize, visitor: V) -> Result<V::Value> {
        self.record(Shape::List { len: Some(len) });
        visitor.visit_seq(TraceSeq {
            tracer: self.child("N"),
            left: len,
        })
    }

    fn deserialize_tuple_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        len: usize,
        visitor: V,
    ) -> Result<V::Value> {
        self.deserialize_tuple(len, visitor)
    }

    fn deserialize_map<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
        self.walk_probed(visitor, false)
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value> {
        self.record(Shape::Table);
        self.record_fields(fields);
        visitor.visit_map(TraceMap {
            tracer: self,
            fields,
            next: 0,
        })
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _: &'static str,
        variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value> {
        let index = self.choose(variants);
        visitor.visit_enum(TraceEnum {
            tracer: self,
            name: variants[index],
        })
    }

    fn deserialize_identifier<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
        self.deserialize_str(visitor)
    }

    fn deserialize_ignored_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
        visitor.visit_unit()
    }
}

/// A list offered to learn whether a visitor takes one: its first item ends the pass.
struct ProbeSeq;

impl<'de> SeqAccess<'de> for ProbeSeq {
    type Error = TraceError;

    fn next_element_seed<T: DeserializeSeed<'de>>(&mut self, _: T) -> Result<Option<T::Value>> {
        Err(TraceError::List(None, true))
    }
}

struct TraceSeq<'s> {
    tracer: Tracer<'s>,
    left: usize,
}

impl<'de> SeqAccess<'de> for TraceSeq<'_> {
    type Error = TraceError;

    fn next_element_seed<T: DeserializeSeed<'de>>(&mut self, seed: T) -> Result<Option<T::Value>> {
        if self.left == 0 {
            return Ok(None);
        }
        self.left -= 1;
        seed.deserialize(Tracer {
            state: self.tracer.state,
            path: self.tracer.path.clone(),
        })
        .map(Some)
    }
}

/// Offers each of `fields` as a key, with a tracer for its value.
struct TraceMap<'s> {
    tracer: Tracer<'s>,
    fields: &'static [&'static str],
    next: usize,
}

impl<'de> MapAccess<'de> for TraceMap<'_> {
    type Error = TraceError;

    fn next_key_seed<K: DeserializeSeed<'de>>(&mut self, seed: K) -> Result<Option<K::Value>> {
        let Some(&field) = self.fields.get(self.next) else {
            return Ok(None);
        };
        self.next += 1;
        seed.deserialize(KeyName(field)).map(Some)
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value> {
        let field = self.fields[self.next - 1];
        seed.deserialize(self.tracer.child(field))
    }
}

/// A key of a traced table. Only a struct's field identifier may read the probe key; any
/// other reader (a free-form table) makes the value opaque.
struct KeyName(&'static str);

impl<'de> de::Deserializer<'de> for KeyName {
    type Error = TraceError;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
        if self.0 == PROBE {
            return Err(TraceError::Opaque(None));
        }
        visitor.visit_str(self.0)
    }

    fn deserialize_identifier<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value> {
        visitor.visit_str(self.0)
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string
        bytes byte_buf option unit unit_struct newtype_struct seq tuple
        tuple_struct map struct enum ignored_any
    }
}

struct TraceEnum<'s> {
    tracer: Tracer<'s>,
    name: &'static str,
}

impl<'de, 's> EnumAccess<'de> for TraceEnum<'s> {
    type Error = TraceError;
    type Variant = TraceVariant<'s>;

    fn variant_seed<V: DeserializeSeed<'de>>(self, seed: V) -> Result<(V::Value, Self::Variant)> {
        let value = seed.deserialize(self.name.into_deserializer())?;
        Ok((
            value,
            TraceVariant {
                tracer: self.tracer,
                name: self.name,
            },
        ))
    }
}

struct TraceVariant<'s> {
    tracer: Tracer<'s>,
    name: &'static str,
}

impl TraceVariant<'_> {
    /// Marks the variant as one with contents.
    fn has_contents(&self) {
        let mut s = self.tracer.state.borrow_mut();
        if let Some(Shape::OneOf(variants)) = s.schema.shapes.get_mut(&self.tracer.path)
            && let Some(v) = variants.iter_mut().find(|v| v.name == self.name)
        {
            v.unit = false;
        }
    }
}

impl<'de> VariantAccess<'de> for TraceVariant<'_> {
    type Error = TraceError;

    fn unit_variant(self) -> Result<()> {
        Ok(())
    }

    fn newtype_variant_seed<T: DeserializeSeed<'de>>(self, seed: T) -> Result<T::Value> {
        self.has_contents();
        seed.deserialize(self.tracer.child(self.name))
    }

    fn tuple_variant<V: Visitor<'de>>(self, len: usize, visitor: V) -> Result<V::Value> {
        self.has_contents();
        de::Deserializer::deserialize_tuple(self.tracer.child(self.name), len, visitor)
    }

    fn struct_variant<V: Visitor<'de>>(
        self,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value> {
        self.has_contents();
        let child = self.tracer.child(self.name);
        child.record(Shape::Table);
        child.record_fields(fields);
        visitor.visit_map(TraceMap {
            tracer: child,
            fields,
            next: 0,
        })
    }
}
