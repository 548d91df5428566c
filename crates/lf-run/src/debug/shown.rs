//! Lua values as a debugger shows them (issue 24): a graph, not a [`Value`]. Tables are kept by
//! reference in one list, so a table seen twice (shared, or a cycle) is one entry and a client
//! expands it as deep as it likes; functions, the robot's operation objects and the read-only
//! views of `parameter` are shown for what they are instead of failing to convert.

use crate::lua::PRELUDE_CHUNK;
use crate::value::Value;
use mlua::{Lua, Table};
use std::collections::{HashMap, VecDeque};

/// At most this many tables are taken from one stop (the rest show as `<table, not read>`).
const MAX_TABLES: usize = 20_000;
/// At most this many fields of one table are taken.
pub const MAX_FIELDS: usize = 10_000;

/// One value: data as it is, a table by its index in [`Shown::tables`].
#[derive(Clone, PartialEq, Debug)]
pub enum Item {
    /// `nil`, a boolean, a number or a string.
    Data(Value),
    Table(usize),
    /// A function, described (`function (line 3)`, `builtin function`).
    Function(String),
    /// Anything else (a userdata, a coroutine), by its Lua type.
    Other(&'static str),
}

/// A table key as the debugger shows it.
#[derive(Clone, PartialEq, Eq, Debug, PartialOrd, Ord)]
pub enum Key {
    Index(i64),
    Name(String),
    /// A key that is neither (a boolean, a float, a table), described.
    Other(String),
}

/// What a table is.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum TableKind {
    Table,
    /// `service(s).operation(o)`: its `status`, `result` and `error` read as a script reads them.
    Operation,
    /// A read-only view (`parameter` and the tables in it).
    ReadOnly,
}

#[derive(Clone, PartialEq, Debug)]
pub struct ShownTable {
    pub kind: TableKind,
    /// Indices 1…n first, then names in order, then other keys.
    pub fields: Vec<(Key, Item)>,
    /// Fields left out past [`MAX_FIELDS`].
    pub left_out: usize,
}

/// The tables items refer to.
#[derive(Clone, PartialEq, Debug, Default)]
pub struct Shown {
    pub tables: Vec<ShownTable>,
}

impl Item {
    /// The Lua type name.
    pub fn type_name(&self) -> &'static str {
        match self {
            Item::Data(Value::Nil) => "nil",
            Item::Data(Value::Bool(_)) => "boolean",
            Item::Data(Value::Number(_)) => "number",
            Item::Data(Value::String(_)) => "string",
            Item::Data(_) | Item::Table(_) => "table",
            Item::Function(_) => "function",
            Item::Other(name) => name,
        }
    }

    /// Lua's truth: everything but `nil` and `false`.
    pub fn truthy(&self) -> bool {
        !matches!(self, Item::Data(Value::Nil | Value::Bool(false)))
    }
}

impl Shown {
    /// `value` as an item, its arrays and structs added as tables.
    pub fn add_value(&mut self, value: &Value) -> Item {
        let fields: Vec<(Key, &Value)> = match value {
            Value::Array(items) => items
                .iter()
                .enumerate()
                .map(|(i, v)| (Key::Index(i as i64 + 1), v))
                .collect(),
            Value::Struct(fields) => fields
                .iter()
                .map(|(n, v)| (Key::Name(n.clone()), v))
                .collect(),
            data => return Item::Data(data.clone()),
        };
        let index = self.tables.len();
        self.tables.push(ShownTable {
            kind: TableKind::Table,
            fields: Vec::new(),
            left_out: 0,
        });
        let fields = fields
            .into_iter()
            .map(|(k, v)| (k, self.add_value(v)))
            .collect();
        self.tables[index].fields = fields;
        Item::Table(index)
    }

    /// The item as a run-time value, when it is data: `None` for a function, a cycle, a
    /// table with keys that are neither 1…n nor names, or one not read whole.
    pub fn plain(&self, item: &Item) -> Option<Value> {
        self.plain_depth(item, 0)
    }

    fn plain_depth(&self, item: &Item, depth: usize) -> Option<Value> {
        let index = match item {
            Item::Data(value) => return Some(value.clone()),
            Item::Table(index) => *index,
            Item::Function(_) | Item::Other(_) => return None,
        };
        // A cycle goes deeper than any data.
        let table = self
            .tables
            .get(index)
            .filter(|t| depth < 64 && t.left_out == 0)?;
        let fields = table.fields.iter().filter(|(k, _)| {
            !(table.kind == TableKind::Operation && *k == Key::Name("call".into()))
        });
        let is_array = !table.fields.is_empty()
            && table
                .fields
                .iter()
                .enumerate()
                .all(|(i, (k, _))| *k == Key::Index(i as i64 + 1));
        if is_array {
            return fields
                .map(|(_, v)| self.plain_depth(v, depth + 1))
                .collect::<Option<Vec<_>>>()
                .map(Value::Array);
        }
        fields
            .map(|(k, v)| match k {
                Key::Name(name) => Some((name.clone(), self.plain_depth(v, depth + 1)?)),
                _ => None,
            })
            .collect::<Option<Vec<_>>>()
            .map(Value::Struct)
    }

    /// A one-line summary of the item, as a variables view shows it: data as `lfc run` prints
    /// it, an operation as its data after `operation`, other tables by their size.
    pub fn summary(&self, item: &Item) -> String {
        match item {
            Item::Data(value) => value.to_string(),
            Item::Function(text) => text.clone(),
            Item::Other(name) => format!("<{name}>"),
            Item::Table(index) => {
                let Some(table) = self.tables.get(*index) else {
                    return "<table, not read>".into();
                };
                let plain = self.plain(item);
                match (table.kind, plain) {
                    (TableKind::Operation, Some(data)) => format!("operation {data}"),
                    (TableKind::Table | TableKind::ReadOnly, Some(data)) => data.to_string(),
                    (kind, None) => {
                        let what = match kind {
                            TableKind::Operation => "operation",
                            _ => "table",
                        };
                        match table.fields.len() + table.left_out {
                            1 => format!("{what} {{1 field}}"),
                            n => format!("{what} {{{n} fields}}"),
                        }
                    }
                }
            }
        }
    }
}

/// Reads Lua values into a [`Shown`] graph, each table once (by identity), breadth first.
pub(crate) struct Reader<'a> {
    lua: &'a Lua,
    shown: &'a mut Shown,
    seen: HashMap<*const std::ffi::c_void, usize>,
    queue: VecDeque<(usize, Table)>,
}

impl<'a> Reader<'a> {
    pub(crate) fn new(lua: &'a Lua, shown: &'a mut Shown) -> Self {
        Reader {
            lua,
            shown,
            seen: HashMap::new(),
            queue: VecDeque::new(),
        }
    }

    /// The item for `value`; its tables are read by [`Reader::finish`].
    pub(crate) fn item(&mut self, value: &mlua::Value) -> Item {
        match value {
            mlua::Value::Nil => Item::Data(Value::Nil),
            mlua::Value::Boolean(b) => Item::Data(Value::Bool(*b)),
            mlua::Value::Integer(i) => Item::Data(Value::Number(*i as f64)),
            mlua::Value::Number(n) => Item::Data(Value::Number(*n)),
            mlua::Value::String(s) => Item::Data(Value::String(s.to_string_lossy().to_string())),
            mlua::Value::Function(f) => {
                let info = f.info();
                Item::Function(match (info.what, info.line_defined) {
                    ("C", _) => "builtin function".into(),
                    (_, Some(line)) if info.source.as_deref() != Some(PRELUDE_CHUNK) => {
                        format!("function (line {line})")
                    }
                    _ => "function".into(),
                })
            }
            mlua::Value::Table(table) => {
                let pointer = table.to_pointer();
                if let Some(index) = self.seen.get(&pointer) {
                    return Item::Table(*index);
                }
                if self.shown.tables.len() >= MAX_TABLES {
                    return Item::Table(usize::MAX);
                }
                let index = self.shown.tables.len();
                self.shown.tables.push(ShownTable {
                    kind: TableKind::Table,
                    fields: Vec::new(),
                    left_out: 0,
                });
                self.seen.insert(pointer, index);
                self.queue.push_back((index, table.clone()));
                Item::Table(index)
            }
            other => Item::Other(other.type_name()),
        }
    }

    /// Reads the fields of every table met so far (and of those they hold).
    pub(crate) fn finish(mut self) {
        while let Some((index, table)) = self.queue.pop_front() {
            let (kind, pairs) = read_table(self.lua, &table);
            let left_out = pairs.len().saturating_sub(MAX_FIELDS);
            let mut fields: Vec<(Key, Item)> = pairs
                .into_iter()
                .take(MAX_FIELDS)
                .map(|(k, v)| (self.key(&k), self.item(&v)))
                .collect();
            fields.sort_by(|a, b| a.0.cmp(&b.0));
            let entry = &mut self.shown.tables[index];
            entry.kind = kind;
            entry.fields = fields;
            entry.left_out = left_out;
        }
    }

    fn key(&self, key: &mlua::Value) -> Key {
        match key {
            mlua::Value::Integer(i) => Key::Index(*i),
            mlua::Value::String(s) => Key::Name(s.to_string_lossy().to_string()),
            mlua::Value::Number(n) => Key::Other(n.to_string()),
            mlua::Value::Boolean(b) => Key::Other(b.to_string()),
            other => Key::Other(format!("<{}>", other.type_name())),
        }
    }
}

/// A table's pairs as a script sees them: a read-only view through its `__pairs`, an operation
/// with the fields its `__index` gives, anything else raw (no metamethod of user code runs).
fn read_table(lua: &Lua, table: &Table) -> (TableKind, Vec<(mlua::Value, mlua::Value)>) {
    let mut pairs = Vec::new();
    let _ = table.for_each(|k: mlua::Value, v: mlua::Value| {
        pairs.push((k, v));
        Ok(())
    });
    let Some(meta) = table.metatable() else {
        return (TableKind::Table, pairs);
    };
    if let Ok(mlua::Value::Function(iterate)) = meta.raw_get::<mlua::Value>("__pairs") {
        if let Some(view) = view_pairs(table, &iterate) {
            return (TableKind::ReadOnly, view);
        }
    }
    let is_operation = matches!(
        table.raw_get::<mlua::Value>("call"),
        Ok(mlua::Value::Function(_))
    ) && matches!(
        meta.raw_get::<mlua::Value>("__index"),
        Ok(mlua::Value::Function(_))
    );
    if is_operation {
        for field in ["status", "result", "error"] {
            if let (Ok(value), Ok(key)) =
                (table.get::<mlua::Value>(field), lua.create_string(field))
            {
                pairs.push((mlua::Value::String(key), value));
            }
        }
        return (TableKind::Operation, pairs);
    }
    (TableKind::Table, pairs)
}

/// A view's pairs through its `__pairs` (the prelude's read-only views: no user code).
fn view_pairs(table: &Table, iterate: &mlua::Function) -> Option<Vec<(mlua::Value, mlua::Value)>> {
    let (next, state, mut key): (mlua::Function, mlua::Value, mlua::Value) =
        iterate.call(table.clone()).ok()?;
    let mut pairs = Vec::new();
    while pairs.len() <= MAX_FIELDS {
        let (k, v): (mlua::Value, mlua::Value) = next.call((state.clone(), key)).ok()?;
        if k.is_nil() {
            break;
        }
        key = k.clone();
        pairs.push((k, v));
    }
    Some(pairs)
}
