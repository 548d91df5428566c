//! The compiled model of spec §5.1: what `statemachines/<Root>.json` holds, separate from the AST.
//!
//! Every type serializes with serde in the key order of §5.1 (the order of Franka's files);
//! user-keyed maps ([`Map`]) keep their insertion order. `lf_model::write::to_json` prints the
//! exact bytes (aeson-style numbers); `lf_model::read::from_json` reads them back with paths in
//! its errors. `Deserialize` goes through the same reader.

use serde::ser::{SerializeMap, SerializeSeq};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// An ordered map with string keys (`children`, `struct`, `structType`, `clientData`).
#[derive(Clone, PartialEq, Debug)]
pub struct Map<T> {
    entries: Vec<(String, T)>,
}

impl<T> Default for Map<T> {
    fn default() -> Self {
        Map {
            entries: Vec::new(),
        }
    }
}

impl<T> Map<T> {
    pub fn new() -> Self {
        Map::default()
    }

    /// Adds an entry; an existing key keeps its place and gets the new value.
    pub fn insert(&mut self, key: impl Into<String>, value: T) {
        let key = key.into();
        match self.entries.iter_mut().find(|(k, _)| *k == key) {
            Some(slot) => slot.1 = value,
            None => self.entries.push((key, value)),
        }
    }

    pub fn get(&self, key: &str) -> Option<&T> {
        self.entries.iter().find(|(k, _)| k == key).map(|(_, v)| v)
    }

    pub fn contains_key(&self, key: &str) -> bool {
        self.get(key).is_some()
    }

    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    pub fn iter(&self) -> impl Iterator<Item = (&str, &T)> {
        self.entries.iter().map(|(k, v)| (k.as_str(), v))
    }

    pub fn keys(&self) -> impl Iterator<Item = &str> {
        self.entries.iter().map(|(k, _)| k.as_str())
    }

    pub fn values(&self) -> impl Iterator<Item = &T> {
        self.entries.iter().map(|(_, v)| v)
    }
}

impl<T> FromIterator<(String, T)> for Map<T> {
    fn from_iter<I: IntoIterator<Item = (String, T)>>(iter: I) -> Self {
        let mut map = Map::new();
        for (k, v) in iter {
            map.insert(k, v);
        }
        map
    }
}

impl<T> IntoIterator for Map<T> {
    type Item = (String, T);
    type IntoIter = std::vec::IntoIter<(String, T)>;
    fn into_iter(self) -> Self::IntoIter {
        self.entries.into_iter()
    }
}

/// `clientData`: Desk metadata, keys in source order.
pub type ClientData = Map<Expr>;

/// A compiled state machine file.
#[derive(Clone, PartialEq, Debug)]
pub struct Root {
    /// The root's `where` value (its default parameter); `{"struct": {}}` when absent.
    pub parameter: Expr,
    pub body: Body,
    pub client_data: ClientData,
}

/// What a root or a non-barrier child is: an inline state or a link to another machine.
#[derive(Clone, PartialEq, Debug)]
pub enum Body {
    State(Box<State>),
    /// `"link": "<target machine>"`.
    Link(String),
}

impl Root {
    /// The inline root state, `None` for a root link.
    pub fn state(&self) -> Option<&State> {
        match &self.body {
            Body::State(state) => Some(state),
            Body::Link(_) => None,
        }
    }

    /// The target of a root link (`app <- lib {…}`), which callers follow to find the interface.
    pub fn link_target(&self) -> Option<&str> {
        match &self.body {
            Body::Link(target) => Some(target),
            Body::State(_) => None,
        }
    }
}

/// An inline state.
#[derive(Clone, PartialEq, Debug)]
pub struct State {
    pub entry: Option<String>,
    pub variable_type: Type,
    pub children: Map<Child>,
    pub exit: Option<String>,
    pub connections: Vec<Connection>,
    pub actions: Vec<Action>,
    pub ports: Vec<Port>,
    pub result_type: Type,
    pub parameter_type: Type,
    /// The child marked `-->`.
    pub first: Option<String>,
}

impl Default for State {
    fn default() -> Self {
        State {
            entry: None,
            variable_type: Type::empty(),
            children: Map::new(),
            exit: None,
            connections: Vec::new(),
            actions: Vec::new(),
            ports: Vec::new(),
            result_type: Type::empty(),
            parameter_type: Type::empty(),
            first: None,
        }
    }
}

/// An entry of `children`.
#[derive(Clone, PartialEq, Debug)]
pub enum Child {
    /// An inline state or a link, with the parameter its `where` gives.
    Machine {
        parameter: Expr,
        body: Body,
        client_data: ClientData,
    },
    /// `{"barrier": null, "clientData": {}}`.
    Barrier { client_data: ClientData },
}

#[derive(Clone, PartialEq, Debug)]
pub struct Port {
    pub condition: Expr,
    pub priority: u64,
    pub name: String,
}

#[derive(Clone, PartialEq, Debug)]
pub struct Action {
    pub condition: Expr,
    /// The dedented Lua text (spec §5.5).
    pub function: String,
}

/// An edge in a state's `connections`: a port connection, or a barrier edge (no `port`).
#[derive(Clone, PartialEq, Debug)]
pub struct Connection {
    pub source: String,
    pub destination: String,
    pub port: Option<String>,
}

#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum BaseType {
    Int,
    Float,
    String,
    Bool,
}

impl BaseType {
    pub fn as_str(self) -> &'static str {
        match self {
            BaseType::Int => "int",
            BaseType::Float => "float",
            BaseType::String => "string",
            BaseType::Bool => "bool",
        }
    }

    pub fn from_name(name: &str) -> Option<BaseType> {
        Some(match name {
            "int" => BaseType::Int,
            "float" => BaseType::Float,
            "string" => BaseType::String,
            "bool" => BaseType::Bool,
            _ => return None,
        })
    }
}

#[derive(Clone, PartialEq, Debug)]
pub enum Type {
    /// `{"baseType": "float"}`.
    Base(BaseType),
    /// `{"structType": {name: Type}}`.
    Struct(Map<Type>),
    /// `{"arrayType": {"length": N|null, "elementType": T}}`.
    Array {
        length: Option<u64>,
        element_type: Box<Type>,
    },
}

impl Type {
    /// The empty struct, what an absent type declaration compiles to.
    pub fn empty() -> Type {
        Type::Struct(Map::new())
    }

    pub fn is_empty_struct(&self) -> bool {
        matches!(self, Type::Struct(fields) if fields.is_empty())
    }
}

#[derive(Clone, PartialEq, Debug)]
pub enum Expr {
    /// `nil`.
    Null,
    Float(f64),
    String(String),
    Bool(bool),
    Struct(Map<Expr>),
    Array(Vec<Expr>),
    AccessPath(Path),
    /// A call; operators are calls of `{"identifier": "<op>"}`.
    Funcall {
        access_path: Path,
        arguments: Vec<Expr>,
    },
}

impl Expr {
    /// `{"struct": {}}`, the parameter of a state without `where`.
    pub fn empty_struct() -> Expr {
        Expr::Struct(Map::new())
    }
}

#[derive(Clone, PartialEq, Debug)]
pub enum Path {
    /// `{"identifier": "x"}`.
    Identifier(String),
    /// `{"name": "m", "expression": E}`: `E.m`.
    Member { name: String, expression: Box<Expr> },
    /// `{"index": I, "expression": E}`: `E[I]`.
    Index {
        index: Box<Expr>,
        expression: Box<Expr>,
    },
}

// ---------------------------------------------------------------------------------------------
// Serialization, in the key order of §5.1.

impl<T: Serialize> Serialize for Map<T> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.entries.len()))?;
        for (k, v) in &self.entries {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

/// Serializes `{"key": value}` with one entry.
struct Single<'a, V: ?Sized>(&'static str, &'a V);

impl<V: Serialize + ?Sized> Serialize for Single<'_, V> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(1))?;
        map.serialize_entry(self.0, self.1)?;
        map.end()
    }
}

fn serialize_machine<S: Serializer>(
    serializer: S,
    parameter: &Expr,
    body: &Body,
    client_data: &ClientData,
) -> Result<S::Ok, S::Error> {
    let mut map = serializer.serialize_map(Some(3))?;
    map.serialize_entry("parameter", parameter)?;
    match body {
        Body::State(state) => map.serialize_entry("state", state)?,
        Body::Link(target) => map.serialize_entry("link", target)?,
    }
    map.serialize_entry("clientData", client_data)?;
    map.end()
}

impl Serialize for Root {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serialize_machine(serializer, &self.parameter, &self.body, &self.client_data)
    }
}

impl Serialize for Child {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            Child::Machine {
                parameter,
                body,
                client_data,
            } => serialize_machine(serializer, parameter, body, client_data),
            Child::Barrier { client_data } => {
                let mut map = serializer.serialize_map(Some(2))?;
                map.serialize_entry("barrier", &())?;
                map.serialize_entry("clientData", client_data)?;
                map.end()
            }
        }
    }
}

impl Serialize for State {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(10))?;
        map.serialize_entry("entry", &self.entry)?;
        map.serialize_entry("variableType", &self.variable_type)?;
        map.serialize_entry("children", &self.children)?;
        map.serialize_entry("exit", &self.exit)?;
        map.serialize_entry("connections", &self.connections)?;
        map.serialize_entry("actions", &self.actions)?;
        map.serialize_entry("ports", &self.ports)?;
        map.serialize_entry("resultType", &self.result_type)?;
        map.serialize_entry("parameterType", &self.parameter_type)?;
        map.serialize_entry("first", &self.first)?;
        map.end()
    }
}

impl Serialize for Port {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(3))?;
        map.serialize_entry("condition", &self.condition)?;
        map.serialize_entry("priority", &self.priority)?;
        map.serialize_entry("name", &self.name)?;
        map.end()
    }
}

impl Serialize for Action {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(2))?;
        map.serialize_entry("condition", &self.condition)?;
        map.serialize_entry("function", &self.function)?;
        map.end()
    }
}

impl Serialize for Connection {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let len = if self.port.is_some() { 3 } else { 2 };
        let mut map = serializer.serialize_map(Some(len))?;
        map.serialize_entry("source", &self.source)?;
        map.serialize_entry("destination", &self.destination)?;
        if let Some(port) = &self.port {
            map.serialize_entry("port", port)?;
        }
        map.end()
    }
}

impl Serialize for BaseType {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.as_str())
    }
}

/// The inner object of `arrayType`.
struct ArrayTypeBody<'a>(Option<u64>, &'a Type);

impl Serialize for ArrayTypeBody<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(2))?;
        map.serialize_entry("length", &self.0)?;
        map.serialize_entry("elementType", self.1)?;
        map.end()
    }
}

impl Serialize for Type {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            Type::Base(base) => Single("baseType", base).serialize(serializer),
            Type::Struct(fields) => Single("structType", fields).serialize(serializer),
            Type::Array {
                length,
                element_type,
            } => Single("arrayType", &ArrayTypeBody(*length, element_type)).serialize(serializer),
        }
    }
}

/// The inner object of `funcall`.
struct FuncallBody<'a>(&'a Path, &'a [Expr]);

impl Serialize for FuncallBody<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(2))?;
        map.serialize_entry("accessPath", self.0)?;
        map.serialize_entry("arguments", self.1)?;
        map.end()
    }
}

/// A JSON array of expressions (so that `Vec<Expr>` needs no extra impl).
struct Items<'a>(&'a [Expr]);

impl Serialize for Items<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut seq = serializer.serialize_seq(Some(self.0.len()))?;
        for item in self.0 {
            seq.serialize_element(item)?;
        }
        seq.end()
    }
}

impl Serialize for Expr {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            Expr::Null => serializer.serialize_unit(),
            Expr::Float(value) => Single("float", value).serialize(serializer),
            Expr::String(value) => Single("string", value).serialize(serializer),
            Expr::Bool(value) => Single("bool", value).serialize(serializer),
            Expr::Struct(fields) => Single("struct", fields).serialize(serializer),
            Expr::Array(items) => Single("array", &Items(items)).serialize(serializer),
            Expr::AccessPath(path) => Single("accessPath", path).serialize(serializer),
            Expr::Funcall {
                access_path,
                arguments,
            } => Single("funcall", &FuncallBody(access_path, arguments)).serialize(serializer),
        }
    }
}

impl Serialize for Path {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            Path::Identifier(name) => Single("identifier", name).serialize(serializer),
            Path::Member { name, expression } => {
                let mut map = serializer.serialize_map(Some(2))?;
                map.serialize_entry("name", name)?;
                map.serialize_entry("expression", expression)?;
                map.end()
            }
            Path::Index { index, expression } => {
                let mut map = serializer.serialize_map(Some(2))?;
                map.serialize_entry("index", index)?;
                map.serialize_entry("expression", expression)?;
                map.end()
            }
        }
    }
}

impl<'de> Deserialize<'de> for Root {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let value = serde_json::Value::deserialize(deserializer)?;
        crate::read::from_value(&value).map_err(serde::de::Error::custom)
    }
}
