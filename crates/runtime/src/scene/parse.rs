//! Scene file (JSON) -> validated parts, every error with its file, line:column and JSON path.
//!
//! The text is parsed by `jsonc-parser` in strict mode (no comments, trailing commas, single
//! quotes, ...): unlike serde_json it keeps the byte range of every value, which is what the
//! errors need; it also limits nesting depth. The AST is then read field by field here.

mod geometry;
mod shapes;

use shapes::Shapes;

use std::collections::HashMap;
use std::fmt;
use std::ops::Range;
use std::sync::{Arc, OnceLock};

use jsonc_parser::CollectOptions;
use jsonc_parser::ast::{self, Value};
use jsonc_parser::common::Ranged;

use super::{Attribute, Location, Object, ObjectIndex, SceneError, SceneErrorKind};
use secc_model::loc::{Loc, Located};
use secc_model::suggest::{closest, help_or};

/// A scene file's content, validated, before the graph is built.
pub(crate) struct Parts {
    pub name: String,
    pub objects: Vec<Object>,
    pub supports: Vec<Option<ObjectIndex>>,
    pub contacts: Vec<(ObjectIndex, ObjectIndex)>,
    pub tolerance: f64,
    /// Unit length.
    pub up: nalgebra::Vector3<f64>,
    /// The tools the robot has, when the scene says.
    pub tools: Option<Vec<Attribute>>,
}

const ROOT_FIELDS: [&str; 6] = ["name", "objects", "touches", "tolerance", "up", "tools"];
const OBJECT_FIELDS: [&str; 6] = ["id", "name", "on", "attributes", "shape", "pose"];

/// Parses and validates a scene file.
pub(super) fn parse(text: &str, file: &str) -> Result<Parts, SceneError> {
    let ctx = Ctx::new(file, text);
    let root = ctx.json()?;
    ctx.scene(&root)
}

/// A JSON path, built on the stack while walking the document and formatted only for errors.
#[derive(Clone, Copy)]
enum JsonPath<'p> {
    Root,
    Field(&'p JsonPath<'p>, &'p str),
    Index(&'p JsonPath<'p>, usize),
}

impl fmt::Display for JsonPath<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            JsonPath::Root => f.write_str("$"),
            JsonPath::Field(JsonPath::Root, key) => write_key(f, key, false),
            JsonPath::Field(parent, key) => {
                write!(f, "{parent}")?;
                write_key(f, key, true)
            }
            JsonPath::Index(parent, i) => write!(f, "{parent}[{i}]"),
        }
    }
}

fn write_key(f: &mut fmt::Formatter<'_>, key: &str, dot: bool) -> fmt::Result {
    let plain = !key.is_empty() && key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    match (plain, dot) {
        (true, true) => write!(f, ".{key}"),
        (true, false) => f.write_str(key),
        (false, _) => write!(f, "[{key:?}]"),
    }
}

/// The file being read: its name, text and line starts.
struct Ctx<'t> {
    file: &'t str,
    text: &'t str,
    /// The text shared by the error's place, made on the first error only: a valid file is
    /// never copied, and however many values are checked it is copied at most once.
    shared: OnceLock<Arc<str>>,
    line_starts: Vec<usize>,
    /// The last location asked for, (byte offset, column): locations come mostly in file
    /// order, so counting on from there keeps a scene written on one line linear.
    last: std::cell::Cell<(usize, usize)>,
}

impl<'t> Ctx<'t> {
    fn new(file: &'t str, text: &'t str) -> Ctx<'t> {
        let line_starts = std::iter::once(0)
            .chain(text.match_indices('\n').map(|(i, _)| i + 1))
            .collect();
        Ctx {
            file,
            text,
            shared: OnceLock::new(),
            line_starts,
            last: std::cell::Cell::new((0, 1)),
        }
    }

    /// Line and column (in characters, 1-based) of a byte offset.
    fn loc(&self, offset: usize) -> Location {
        let offset = offset.min(self.text.len());
        let line = self.line_starts.partition_point(|&s| s <= offset).max(1);
        let start = self.line_starts[line - 1];
        let (last, last_column) = self.last.get();
        let (from, base) = if (start..=offset).contains(&last) {
            (last, last_column)
        } else {
            (start, 1)
        };
        let column = self
            .text
            .get(from..offset)
            .map_or(base, |s| base + s.chars().count());
        self.last.set((offset, column));
        Location { line, column }
    }

    fn json(&self) -> Result<Value<'t>, SceneError> {
        let parsed = jsonc_parser::parse_to_ast(
            self.text,
            &CollectOptions::default(),
            &secc_model::limits::strict_json(),
        )
        .map_err(|e| {
            let range = e.range();
            self.invalid_json(
                range.start..range.end,
                lowercase_first(&e.kind().to_string()),
            )
        })?;
        parsed.value.ok_or_else(|| {
            let end = self.text.len();
            self.invalid_json(end..end, "the file holds no JSON value".into())
        })
    }

    fn invalid_json(&self, span: Range<usize>, message: String) -> SceneError {
        let path = path_at(self.text, span.start);
        self.located(span, path, SceneErrorKind::InvalidJson { message })
    }

    fn scene(&self, root: &Value<'t>) -> Result<Parts, SceneError> {
        let path = JsonPath::Root;
        let obj = self.object(root, path)?;
        let [name, objects, touches, tolerance, up, tools] = self.fields(obj, path, ROOT_FIELDS)?;
        let tools = tools
            .map(|v| self.names(v, JsonPath::Field(&path, "tools"), "tool"))
            .transpose()?;
        let name = self.required(name, obj, path, "name")?;
        let name = self
            .string(name, JsonPath::Field(&path, "name"))?
            .to_string();
        let tolerance = match tolerance {
            Some(v) => self.tolerance(v, JsonPath::Field(&path, "tolerance"))?,
            None => super::DEFAULT_TOLERANCE,
        };
        let up = match up {
            Some(v) => self.up(v, JsonPath::Field(&path, "up"))?,
            None => nalgebra::Vector3::z(),
        };
        let objects_value = self.required(objects, obj, path, "objects")?;
        let objects_path = JsonPath::Field(&path, "objects");
        let object_values = self.array(objects_value, objects_path, "an array of objects")?;
        let declared = self.objects(object_values, objects_path)?;
        let ids = self.id_table(&declared, objects_path)?;
        let mut supports = self.supports(&declared, &ids, objects_path)?;
        let touches_path = JsonPath::Field(&path, "touches");
        let listed = touches
            .map(|value| self.contacts(value, touches_path, &ids, &supports))
            .transpose()?;
        let contacts = if self.has_geometry(&declared, objects_path)? {
            let shapes = Shapes {
                declared: &declared,
                objects: objects_path,
                touches: touches.map(|v| (v, touches_path)),
                tolerance,
                up,
            };
            self.with_shapes(&shapes, &mut supports, listed.as_deref())?
        } else {
            listed
                .unwrap_or_default()
                .into_iter()
                .map(|l| l.pair)
                .collect()
        };
        Ok(Parts {
            name,
            objects: declared.into_iter().map(|d| d.object).collect(),
            supports,
            contacts,
            tolerance,
            up,
            tools,
        })
    }

    fn objects<'v>(
        &self,
        values: &'v [Value<'t>],
        path: JsonPath,
    ) -> Result<Vec<Declared<'v>>, SceneError> {
        values
            .iter()
            .enumerate()
            .map(|(i, value)| self.declared(value, JsonPath::Index(&path, i)))
            .collect()
    }

    fn declared<'v>(
        &self,
        value: &'v Value<'t>,
        path: JsonPath,
    ) -> Result<Declared<'v>, SceneError> {
        let obj = self.object(value, path)?;
        let [id, name, on, attributes, shape, pose] = self.fields(obj, path, OBJECT_FIELDS)?;
        let id_value = self.required(id, obj, path, "id")?;
        let id_path = JsonPath::Field(&path, "id");
        let id = self.string(id_value, id_path)?;
        if !valid_id(id) {
            return Err(self.at(
                span(id_value),
                id_path,
                SceneErrorKind::InvalidId { id: id.to_string() },
            ));
        }
        let name = name
            .map(|v| {
                self.string(v, JsonPath::Field(&path, "name"))
                    .map(str::to_string)
            })
            .transpose()?;
        let on = on
            .map(|v| {
                self.string(v, JsonPath::Field(&path, "on"))
                    .map(|s| (s, span(v)))
            })
            .transpose()?;
        let attributes = attributes
            .map(|v| self.attributes(v, JsonPath::Field(&path, "attributes")))
            .transpose()?;
        let shape = shape
            .map(|v| self.shape(v, JsonPath::Field(&path, "shape")))
            .transpose()?;
        let pose_span = pose.map_or_else(|| span(obj), span);
        let pose = pose
            .map(|v| self.pose(v, JsonPath::Field(&path, "pose")))
            .transpose()?;
        Ok(Declared {
            object: Object {
                id: id.to_string(),
                name,
                attributes,
                shape,
                pose,
                at: self.loc(obj.range.start),
            },
            span: span(obj),
            id_span: span(id_value),
            pose_span,
            on,
        })
    }

    fn attributes(&self, value: &Value<'t>, path: JsonPath) -> Result<Vec<Attribute>, SceneError> {
        self.names(value, path, "attribute")
    }

    /// An array of distinct names (attributes of an object, the scene's tools), each located.
    fn names(
        &self,
        value: &Value<'t>,
        path: JsonPath,
        kind: &'static str,
    ) -> Result<Vec<Attribute>, SceneError> {
        let expected = if kind == "tool" {
            "an array of tool names"
        } else {
            "an array of attribute names"
        };
        let values = self.array(value, path, expected)?;
        let mut list: Vec<Attribute> = Vec::with_capacity(values.len());
        for (i, v) in values.iter().enumerate() {
            let item_path = JsonPath::Index(&path, i);
            let name = self.string(v, item_path)?;
            if list.iter().any(|a| a.name == name) {
                return Err(self.at(
                    span(v),
                    item_path,
                    SceneErrorKind::DuplicateAttribute {
                        kind,
                        attribute: name.to_string(),
                    },
                ));
            }
            list.push(Attribute {
                name: name.to_string(),
                at: self.loc(v.range().start),
            });
        }
        Ok(list)
    }

    /// Id -> index, rejecting duplicates.
    fn id_table<'d>(
        &self,
        declared: &'d [Declared<'_>],
        path: JsonPath,
    ) -> Result<HashMap<&'d str, ObjectIndex>, SceneError> {
        let mut ids: HashMap<&str, ObjectIndex> = HashMap::with_capacity(declared.len());
        for (i, d) in declared.iter().enumerate() {
            let index = ObjectIndex(u32::try_from(i).unwrap_or(u32::MAX));
            if let Some(first) = ids.insert(d.object.id.as_str(), index) {
                let first = declared[first.get()].object.at;
                let object_path = JsonPath::Index(&path, i);
                let id_path = JsonPath::Field(&object_path, "id");
                return Err(self.at(
                    d.id_span.clone(),
                    id_path,
                    SceneErrorKind::DuplicateId {
                        id: d.object.id.clone(),
                        first_line: first.line,
                        first_column: first.column,
                    },
                ));
            }
        }
        Ok(ids)
    }

    /// Resolves every `on`, rejecting unknown ids, self-supports and cycles.
    fn supports(
        &self,
        declared: &[Declared<'_>],
        ids: &HashMap<&str, ObjectIndex>,
        path: JsonPath,
    ) -> Result<Vec<Option<ObjectIndex>>, SceneError> {
        let mut supports = Vec::with_capacity(declared.len());
        for (i, d) in declared.iter().enumerate() {
            let Some((on, on_span)) = d.on.clone() else {
                supports.push(None);
                continue;
            };
            let object_path = JsonPath::Index(&path, i);
            let on_path = JsonPath::Field(&object_path, "on");
            let support = self.resolve(on, on_span.clone(), on_path, ids)?;
            if support.get() == i {
                return Err(self.at(
                    on_span,
                    on_path,
                    SceneErrorKind::SelfSupport { id: on.to_string() },
                ));
            }
            supports.push(Some(support));
        }
        if let Some(cycle) = support_cycle(&supports) {
            let first = cycle[0].get();
            let text = cycle
                .iter()
                .chain(std::iter::once(&cycle[0]))
                .map(|o| format!("`{}`", declared[o.get()].object.id))
                .collect::<Vec<_>>()
                .join(" -> ");
            let object_path = JsonPath::Index(&path, first);
            let on_span = declared[first].on.clone().map_or(0..0, |(_, s)| s);
            return Err(self.at(
                on_span,
                JsonPath::Field(&object_path, "on"),
                SceneErrorKind::SupportCycle { cycle: text },
            ));
        }
        Ok(supports)
    }

    fn contacts(
        &self,
        value: &Value<'t>,
        path: JsonPath,
        ids: &HashMap<&str, ObjectIndex>,
        supports: &[Option<ObjectIndex>],
    ) -> Result<Vec<Listed>, SceneError> {
        let pairs = self.array(value, path, "an array of contact pairs")?;
        let mut seen: HashMap<(ObjectIndex, ObjectIndex), usize> =
            HashMap::with_capacity(pairs.len());
        let mut contacts = Vec::with_capacity(pairs.len());
        for (i, pair) in pairs.iter().enumerate() {
            let pair_path = JsonPath::Index(&path, i);
            let items = self.array(pair, pair_path, "a pair of object ids")?;
            let pair_span = span(pair);
            if items.len() != 2 {
                return Err(self.at(
                    pair_span,
                    pair_path,
                    SceneErrorKind::ContactArity { len: items.len() },
                ));
            }
            let mut ends = [ObjectIndex(0); 2];
            let mut names = [""; 2];
            for (j, item) in items.iter().enumerate() {
                let item_path = JsonPath::Index(&pair_path, j);
                names[j] = self.string(item, item_path)?;
                ends[j] = self.resolve(names[j], span(item), item_path, ids)?;
            }
            let [a, b] = ends;
            if a == b {
                return Err(self.at(
                    pair_span,
                    pair_path,
                    SceneErrorKind::SelfContact {
                        id: names[0].to_string(),
                    },
                ));
            }
            let earlier = if let Some(&k) = seen.get(&(a.min(b), a.max(b))) {
                Some(format!("listed at `{}`", JsonPath::Index(&path, k)))
            } else if supports[a.get()] == Some(b) || supports[b.get()] == Some(a) {
                let resting = if supports[a.get()] == Some(b) { a } else { b };
                Some(format!("implied by `objects[{}].on`", resting.get()))
            } else {
                None
            };
            if let Some(earlier) = earlier {
                return Err(self.at(
                    pair_span,
                    pair_path,
                    SceneErrorKind::DuplicateContact {
                        pair: format!("`{}`–`{}`", names[0], names[1]),
                        earlier,
                    },
                ));
            }
            seen.insert((a.min(b), a.max(b)), i);
            contacts.push(Listed {
                pair: (a, b),
                span: pair_span,
            });
        }
        Ok(contacts)
    }

    fn resolve(
        &self,
        id: &str,
        span: Range<usize>,
        path: JsonPath,
        ids: &HashMap<&str, ObjectIndex>,
    ) -> Result<ObjectIndex, SceneError> {
        ids.get(id).copied().ok_or_else(|| {
            // The suggestion does not depend on the map's order: ties go by name.
            let help = help_or(id, ids.keys().copied(), || {
                format!("declare `{id}` in `objects`, or fix the spelling")
            });
            self.at(
                span,
                path,
                SceneErrorKind::UnknownId {
                    id: id.to_string(),
                    help,
                },
            )
        })
    }

    /// The fields of an object, in the order of `names`; rejects unknown and repeated fields.
    fn fields<'v, const N: usize>(
        &self,
        obj: &'v ast::Object<'t>,
        path: JsonPath,
        names: [&'static str; N],
    ) -> Result<[Option<&'v Value<'t>>; N], SceneError> {
        let mut found: [Option<&'v Value<'t>>; N] = [None; N];
        for prop in &obj.properties {
            let key = prop.name.as_str();
            let key_span = span(&prop.name);
            let field_path = JsonPath::Field(&path, key);
            self.no_control_characters(key_span.clone(), field_path)?;
            let Some(slot) = names.iter().position(|&n| n == key) else {
                let help = unknown_field_help(key, &names);
                return Err(self.at(
                    key_span,
                    field_path,
                    SceneErrorKind::UnknownField {
                        field: key.to_string(),
                        help,
                    },
                ));
            };
            if found[slot].is_some() {
                return Err(self.at(
                    key_span,
                    field_path,
                    SceneErrorKind::DuplicateField {
                        field: key.to_string(),
                    },
                ));
            }
            found[slot] = Some(&prop.value);
        }
        Ok(found)
    }

    fn required<'v>(
        &self,
        value: Option<&'v Value<'t>>,
        obj: &ast::Object<'t>,
        path: JsonPath,
        field: &'static str,
    ) -> Result<&'v Value<'t>, SceneError> {
        value.ok_or_else(|| self.at(span(obj), path, SceneErrorKind::MissingField { field }))
    }

    fn object<'v>(
        &self,
        value: &'v Value<'t>,
        path: JsonPath,
    ) -> Result<&'v ast::Object<'t>, SceneError> {
        match value {
            Value::Object(obj) => Ok(obj),
            other => Err(self.wrong_type(other, path, "an object")),
        }
    }

    fn array<'v>(
        &self,
        value: &'v Value<'t>,
        path: JsonPath,
        expected: &'static str,
    ) -> Result<&'v [Value<'t>], SceneError> {
        match value {
            Value::Array(array) => Ok(&array.elements),
            other => Err(self.wrong_type(other, path, expected)),
        }
    }

    fn string<'v>(&self, value: &'v Value<'t>, path: JsonPath) -> Result<&'v str, SceneError> {
        match value {
            Value::StringLit(s) => {
                self.no_control_characters(span(s), path)?;
                Ok(s.value.as_ref())
            }
            other => Err(self.wrong_type(other, path, "a string")),
        }
    }

    /// JSON forbids raw control characters in strings; the parser lets them through.
    fn no_control_characters(&self, span: Range<usize>, path: JsonPath) -> Result<(), SceneError> {
        let raw = self.text.get(span.clone()).unwrap_or("");
        match raw.bytes().position(|b| b < 0x20) {
            None => Ok(()),
            Some(i) => {
                // The character itself: one byte, as every control character is.
                let at = span.start + i;
                Err(self.at(
                    at..at + 1,
                    path,
                    SceneErrorKind::InvalidJson {
                        message:
                            "control character in a string; write it as an escape (`\\n`, `\\t`)"
                                .into(),
                    },
                ))
            }
        }
    }

    fn wrong_type(&self, value: &Value<'t>, path: JsonPath, expected: &'static str) -> SceneError {
        let found = type_name(value);
        self.at(
            span(value),
            path,
            SceneErrorKind::WrongType { expected, found },
        )
    }

    /// `kind` at the value spanning `span` (byte range), whose JSON path is `path`.
    fn at(&self, span: Range<usize>, path: JsonPath, kind: SceneErrorKind) -> SceneError {
        self.located(span, path.to_string(), kind)
    }

    /// `kind` at `span` with the text drawn under it. Only the span's first line is
    /// underlined: an object or array that spans lines is marked where it opens, not drawn
    /// whole.
    fn located(&self, span: Range<usize>, path: String, kind: SceneErrorKind) -> SceneError {
        let text = self.shared.get_or_init(|| Arc::from(self.text)).clone();
        let end = self
            .text
            .get(span.start..span.end)
            .and_then(|s| s.find('\n'))
            .map_or(span.end, |newline| span.start + newline);
        Located::new(
            kind,
            Loc::in_text(self.file, text, span.start..end).with_path(path),
        )
    }
}

/// A `touches` pair as listed, with the byte range of the pair.
struct Listed {
    pair: (ObjectIndex, ObjectIndex),
    span: Range<usize>,
}

/// An object as declared, with the byte ranges its errors point at.
struct Declared<'v> {
    object: Object,
    /// The object's `{...}`.
    span: Range<usize>,
    /// Its `id` value.
    id_span: Range<usize>,
    /// Its `pose` value (the object when it has none).
    pose_span: Range<usize>,
    /// The `on` id and its value's range.
    on: Option<(&'v str, Range<usize>)>,
}

/// The byte range of a value (or a key) in the text.
fn span(value: &impl Ranged) -> Range<usize> {
    let range = value.range();
    range.start..range.end
}

fn valid_id(id: &str) -> bool {
    !id.is_empty()
        && id
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'))
}

fn type_name(value: &Value<'_>) -> &'static str {
    match value {
        Value::StringLit(_) => "a string",
        Value::NumberLit(_) => "a number",
        Value::BooleanLit(_) => "a boolean",
        Value::Object(_) => "an object",
        Value::Array(_) => "an array",
        Value::NullKeyword(_) => "null",
    }
}

fn unknown_field_help(key: &str, allowed: &[&str]) -> String {
    let list = allowed
        .iter()
        .map(|f| format!("`{f}`"))
        .collect::<Vec<_>>()
        .join(", ");
    match closest(key, allowed.iter().copied()) {
        Some(near) => format!("did you mean `{near}`? the fields here are {list}"),
        None => format!("the fields here are {list}"),
    }
}

fn lowercase_first(message: &str) -> String {
    let mut chars = message.chars();
    match chars.next() {
        Some(first) => first.to_lowercase().chain(chars).collect(),
        None => String::new(),
    }
}

/// The first support cycle in file order, starting at its object with the lowest index.
fn support_cycle(supports: &[Option<ObjectIndex>]) -> Option<Vec<ObjectIndex>> {
    // 0 unvisited, 1 on the current walk, 2 finished: each object has at most one support, so a
    // walk is a path and a cycle shows as a step onto the current walk.
    let mut state = vec![0u8; supports.len()];
    let mut walk = Vec::new();
    for start in 0..supports.len() {
        let mut at = Some(ObjectIndex(start as u32));
        walk.clear();
        while let Some(o) = at {
            match state[o.get()] {
                0 => {
                    state[o.get()] = 1;
                    walk.push(o);
                    at = supports[o.get()];
                }
                1 => {
                    let from = walk.iter().position(|&w| w == o).unwrap_or(0);
                    let mut cycle = walk[from..].to_vec();
                    let lowest = cycle
                        .iter()
                        .enumerate()
                        .min_by_key(|(_, c)| **c)
                        .map_or(0, |(i, _)| i);
                    cycle.rotate_left(lowest);
                    return Some(cycle);
                }
                _ => break,
            }
        }
        for &w in &walk {
            state[w.get()] = 2;
        }
    }
    None
}

/// The JSON path of the innermost container open at `offset`, for syntax errors (the parser
/// gives only a position). A forgiving scan: it only tracks brackets, keys and commas.
fn path_at(text: &str, offset: usize) -> String {
    enum Frame {
        Object {
            key: Option<String>,
            after_colon: bool,
        },
        Array {
            index: usize,
        },
    }
    let mut stack: Vec<Frame> = Vec::new();
    let bytes = text.as_bytes();
    let end = offset.min(bytes.len());
    let mut i = 0;
    while i < end {
        match bytes[i] {
            b'{' => stack.push(Frame::Object {
                key: None,
                after_colon: false,
            }),
            b'[' => stack.push(Frame::Array { index: 0 }),
            b'}' | b']' => {
                stack.pop();
            }
            b',' => match stack.last_mut() {
                Some(Frame::Array { index }) => *index += 1,
                Some(Frame::Object { key, after_colon }) => {
                    *key = None;
                    *after_colon = false;
                }
                None => {}
            },
            b':' => {
                if let Some(Frame::Object { after_colon, .. }) = stack.last_mut() {
                    *after_colon = true;
                }
            }
            b'"' => {
                let start = i + 1;
                i += 1;
                while i < end && bytes[i] != b'"' {
                    i += if bytes[i] == b'\\' { 2 } else { 1 };
                }
                if let Some(Frame::Object {
                    key,
                    after_colon: false,
                }) = stack.last_mut()
                {
                    *key = text.get(start..i.min(end)).map(str::to_string);
                }
            }
            _ => {}
        }
        i += 1;
    }
    let mut path = String::from("$");
    for frame in &stack {
        match frame {
            Frame::Object { key: Some(key), .. } => {
                if path == "$" {
                    path.clear();
                } else {
                    path.push('.');
                }
                path.push_str(key);
            }
            Frame::Object { key: None, .. } => break,
            Frame::Array { index } => path.push_str(&format!("[{index}]")),
        }
    }
    path
}
