//! Semantically clean generation: sources that `lfc check` accepts without a single diagnostic.
//!
//! [`state_machine`](crate::state_machine) only guarantees valid *syntax*; its conditions and
//! `where` values name fields at random, so a 200 KB machine carries hundreds of diagnostics.
//! Real, finished apps carry none, and the language-server latency benchmark publishes
//! diagnostics on every edit, so it needs input that looks like a finished app. "Clean" means:
//!
//! - every `parameter…` path in a condition, `where` or script names a declared field, indexes
//!   stay inside fixed array lengths, `result` is only read where a resultType is declared;
//! - every `child("x").port("p")` names a child and one of its ports (never a barrier's);
//! - every `where` value fits the parameterType of its state: literals of the field's type,
//!   parent parameter paths of the same type or earlier siblings' results of the same type, all
//!   fields given (the root's `where` holds constants only);
//! - every child is reached (first child, a port or a barrier leads to it), every link resolves
//!   (only [`clean_workspace`] emits links, to machines of earlier files, with the bundles they
//!   come from listed as dependencies) and link bodies only connect the target's ports;
//! - no constant conditions (no LF1013 / LF2017 hints), no comparisons across types, valid Lua.
//!
//! The element mix follows the reference files and the syntactic generator: Desk clientData on
//! the root, nested parameter types (structs in arrays in structs, fixed float arrays), inline
//! children with ports, multi-line conditions, barriers, nested first children, entry/exit/action
//! Lua, comments. The same arguments always give the same text.

use crate::{Rng, EVENTS, SERVICES, WORDS};
use std::fmt::Write as _;
use std::io;
use std::path::Path;

const OPERATIONS: &[&str] = &["move", "grasp", "home", "detect", "stop"];
const LENGTHS: &[usize] = &[3, 6, 7, 16];

/// A semantically clean `.lf` source whose root is `name`, about `target_bytes` long (within a
/// few percent from 2 KB up); see the module documentation for what clean means. It holds no
/// links, because a single file has nothing to link to: use [`clean_workspace`] for those.
pub fn clean_state_machine(name: &str, target_bytes: usize, seed: u64) -> String {
    sized(name, target_bytes, seed, &[]).0
}

/// The first of a few deterministic attempts that lands within 5% of `target_bytes` (small
/// targets vary most: one state more or less is a tenth of 2 KB), else the closest one.
fn sized(name: &str, target_bytes: usize, seed: u64, links: &[Machine]) -> (String, Ty) {
    let mut best: Option<(String, Ty)> = None;
    for attempt in 0..16u64 {
        let mut g = Gen::new(
            seed.wrapping_add(attempt.wrapping_mul(0x9E37_79B9)),
            target_bytes,
        );
        let (text, param) = g.machine(name, target_bytes, seed, links);
        let miss = text.len().abs_diff(target_bytes);
        if miss * 20 <= target_bytes {
            return (text, param);
        }
        if best
            .as_ref()
            .is_none_or(|(b, _)| miss < b.len().abs_diff(target_bytes))
        {
            best = Some((text, param));
        }
    }
    best.unwrap_or_else(|| (String::new(), Ty::Struct(Vec::new())))
}

/// A folder of `bundles` bundles with `files` clean sources each, checking without diagnostics
/// as a whole. Machines link to machines of earlier files (no cycles) with `where` values that
/// fit the target's parameterType and body ports that the target has (`Success`); every bundle
/// lists the bundles it links into as dependencies.
pub fn clean_workspace(
    dir: &Path,
    bundles: usize,
    files: usize,
    bytes_per_file: usize,
    seed: u64,
) -> io::Result<()> {
    let name = |machine: &Machine| machine.name.clone();
    crate::write_workspace(dir, bundles, files, seed, name, |name, seed, targets| {
        let (text, param) = sized(name, bytes_per_file, seed, targets);
        let name = name.to_string();
        (text, Machine { name, param })
    })
}

/// The static types the generator declares (no interfaces).
#[derive(Clone, Debug, PartialEq)]
enum Ty {
    Int,
    Float,
    Str,
    Bool,
    Array(Option<usize>, Box<Ty>),
    Struct(Vec<(String, Ty)>),
}

impl Ty {
    fn fields(&self) -> &[(String, Ty)] {
        match self {
            Ty::Struct(fields) => fields,
            _ => &[],
        }
    }

    fn is_number(&self) -> bool {
        matches!(self, Ty::Int | Ty::Float)
    }
}

/// What a link needs to know about an earlier machine: its name and root parameterType (its
/// ports are always `Success` and `Error`, its result `{ string error_cause; }`).
#[derive(Clone, Debug)]
struct Machine {
    name: String,
    param: Ty,
}

/// A child as its parent's conditions and its siblings' `where` values see it.
#[derive(Clone, Debug)]
struct Child {
    name: String,
    /// `None` for barriers: no ports, no result.
    ports: Option<(&'static str, &'static str)>,
    result: Option<Ty>,
}

/// The names a state's conditions and scripts may use.
struct Scope {
    /// `parameter.…` paths with their types (struct fields, recursively).
    paths: Vec<(String, Ty)>,
    result: Option<Ty>,
    children: Vec<Child>,
}

impl Scope {
    fn new(param: &Ty, result: Option<Ty>) -> Scope {
        let mut paths = Vec::new();
        collect_paths(param, "parameter", &mut paths);
        Scope {
            paths,
            result,
            children: Vec::new(),
        }
    }

    /// Number-typed reads: number fields and elements of fixed number arrays.
    fn numbers(&self) -> Vec<(String, &Ty)> {
        let mut out = Vec::new();
        for (path, ty) in &self.paths {
            match ty {
                Ty::Int | Ty::Float => out.push((path.clone(), ty)),
                Ty::Array(Some(n), element) if element.is_number() => {
                    out.push((format!("{path}[{}]", 1 + (path.len() % n)), &**element))
                }
                _ => {}
            }
        }
        out
    }

    fn bools(&self) -> Vec<&str> {
        self.paths
            .iter()
            .filter(|(_, ty)| *ty == Ty::Bool)
            .map(|(path, _)| path.as_str())
            .collect()
    }

    fn arrays(&self) -> Vec<(&str, usize)> {
        self.paths
            .iter()
            .filter_map(|(path, ty)| match ty {
                Ty::Array(Some(n), element) if element.is_number() => Some((path.as_str(), *n)),
                _ => None,
            })
            .collect()
    }
}

fn collect_paths(ty: &Ty, prefix: &str, out: &mut Vec<(String, Ty)>) {
    for (name, field) in ty.fields() {
        let path = format!("{prefix}.{name}");
        out.push((path.clone(), field.clone()));
        collect_paths(field, &path, out);
    }
}

/// Where a `where` value may take data from besides literals: the parent's parameter paths and
/// the results of earlier siblings.
struct Sources<'a> {
    paths: &'a [(String, Ty)],
    results: Vec<(String, Ty)>,
}

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Inline,
    Link,
    Barrier,
}

struct Gen {
    rng: Rng,
    /// Small targets (a few KB) get fewer fields and shorter states.
    small: bool,
}

impl Gen {
    fn new(seed: u64, target_bytes: usize) -> Gen {
        Gen {
            rng: Rng::new(seed ^ 0xC1EA_4000),
            small: target_bytes < 12_000,
        }
    }

    /// The source text and the root's parameterType.
    fn machine(
        &mut self,
        name: &str,
        target_bytes: usize,
        seed: u64,
        links: &[Machine],
    ) -> (String, Ty) {
        let root_param = if self.small {
            self.struct_ty(2, 2, 4)
        } else {
            self.struct_ty(1, 4, 8)
        };
        let root_result = error_cause();
        let mut head = String::new();
        let _ = writeln!(
            head,
            "-- Generated by lf-gen --clean (seed {seed}): checks without diagnostics."
        );
        let _ = writeln!(head, "{name} {{");
        let mut body = String::new();
        body.push('\n');
        self.client_data(&mut body, name, &root_param);
        body.push_str("\n  parameterType ");
        self.write_ty(&mut body, &root_param, 2, true);
        body.push_str("\n\n  resultType ");
        self.write_ty(&mut body, &root_result, 2, false);
        body.push_str("\n\n");
        let mut tail = String::from("} where ");
        self.value(&mut tail, &root_param, 1, None);
        tail.push('\n');

        let mut scope = Scope::new(&root_param, Some(root_result));
        let fixed = head.len() + body.len() + tail.len() + 250;
        let budget = target_bytes.saturating_sub(fixed);
        let mut children = String::new();
        let estimate = if self.small { 700 } else { 1300 };
        let mut needed = 0;
        let mut i = 0;
        let mut previous = Kind::Barrier;
        loop {
            let average = children.len().checked_div(i).unwrap_or(estimate);
            // Keep room for the closing states that the last arrows need.
            if children.len() + average + average / 2 > budget {
                break;
            }
            let roll = self.rng.below(10);
            let kind = if i > 0 && previous != Kind::Barrier && roll == 0 {
                Kind::Barrier
            } else if !links.is_empty() && roll < 4 {
                Kind::Link
            } else {
                Kind::Inline
            };
            let step = format!("step_{i}");
            let next = format!("step_{}", i + 1);
            if self.rng.chance(35) {
                let _ = writeln!(
                    children,
                    "  -- {} the {}",
                    self.rng
                        .pick(&["check", "move to", "hold", "measure", "adjust"]),
                    self.rng.pick(WORDS)
                );
            }
            let first = if i == 0 { "--> " } else { "" };
            let child = match kind {
                Kind::Barrier => {
                    let after = format!("step_{}", i + 2);
                    let _ = writeln!(
                        children,
                        "  barrier {step} {{\n    -> {next}\n    -> {after}\n  }}\n"
                    );
                    needed = i + 2;
                    Child {
                        name: step,
                        ports: None,
                        result: None,
                    }
                }
                Kind::Link => {
                    let target = &links[self.rng.below(links.len())];
                    let _ = writeln!(children, "  {first}{step} <- {} {{", target.name);
                    let _ = writeln!(children, "    port Success -> {next}");
                    children.push_str("  }");
                    if !target.param.fields().is_empty() {
                        children.push_str(" where ");
                        let sources = sources(&scope);
                        self.value(&mut children, &target.param, 2, Some(&sources));
                    }
                    children.push_str("\n\n");
                    needed = needed.max(i + 1);
                    Child {
                        name: step,
                        ports: Some(("Success", "Error")),
                        result: Some(error_cause()),
                    }
                }
                Kind::Inline => {
                    needed = needed.max(i + 1);
                    let room = if self.small { 1 } else { 2 };
                    self.inline_state(
                        &mut children,
                        first,
                        &step,
                        Some(&next),
                        &scope,
                        1,
                        room,
                        false,
                    )
                }
            };
            scope.children.push(child);
            previous = kind;
            i += 1;
        }
        // Close the chain: the states the last arrows lead to, the last one ending the app;
        // lean states extend it while more than one still fits in the target size.
        let fixed = head.len() + body.len() + tail.len() + 250;
        let mut lean = (0usize, 0usize);
        let mut j = i;
        while j <= needed {
            let average = lean.0.checked_div(lean.1).unwrap_or(300);
            if j == needed && fixed + children.len() + 2 * average < target_bytes {
                needed += 1;
            }
            let step = format!("step_{j}");
            let next = format!("step_{}", j + 1);
            let first = if j == 0 { "--> " } else { "" };
            let next = (j < needed).then_some(next.as_str());
            let before = children.len();
            let child = self.inline_state(&mut children, first, &step, next, &scope, 1, 1, true);
            lean = (lean.0 + children.len() - before, lean.1 + 1);
            scope.children.push(child);
            j += 1;
        }

        let ports = root_ports(&scope.children);
        let mut actions = String::new();
        let mut budget = 0;
        let start = self.rng.below(100);
        let with_ports: Vec<&Child> = scope
            .children
            .iter()
            .filter(|c| c.ports.is_some())
            .collect();
        while head.len()
            + ports.len()
            + body.len()
            + children.len()
            + actions.len()
            + tail.len()
            + 90
            < target_bytes
            && budget < 100_000
        {
            // Fill up with what the reference roots end with: actions that report failures.
            budget += 1;
            let child = with_ports[(start + budget) % with_ports.len()];
            let (_, error) = child.ports.unwrap_or(("done", "error"));
            let _ = writeln!(
                actions,
                "  action child(\"{}\").port(\"{error}\") @{{\n    setResult({{ error_cause = \"{} failed: {} out of range\" }})\n  }}@",
                child.name,
                child.name,
                self.rng.pick(WORDS)
            );
        }
        let mut out = head;
        out.push_str(&ports);
        out.push_str(&body);
        out.push_str(&children);
        out.push_str(&actions);
        out.push_str(&tail);
        (out, root_param)
    }

    fn indent(out: &mut String, depth: usize) {
        for _ in 0..depth {
            out.push_str("  ");
        }
    }

    fn client_data(&mut self, out: &mut String, name: &str, param: &Ty) {
        let color = self.rng.below(0xFF_FFFF);
        let local = param.fields().first().map_or("pose", |(f, _)| f.as_str());
        let _ = writeln!(
            out,
            "  clientData {{\n    type: \"app\";\n    name: \"{name}\";\n    color: \"#{color:06x}\";\n    tags: [\"generated\", \"{}\"];\n    requiredParameters: [{{ source: {local}; localParameter: {local}; }}];",
            self.rng.pick(WORDS),
        );
        out.push_str("    description: @{\n");
        for _ in 0..1 + self.rng.below(3) {
            let _ = writeln!(
                out,
                "      Moves the {} to the {} within the given {}.",
                self.rng.pick(WORDS),
                self.rng.pick(WORDS),
                self.rng.pick(WORDS)
            );
        }
        out.push_str("    }@;\n  }\n");
    }

    /// `count` distinct field names.
    fn names(&mut self, count: usize) -> Vec<String> {
        let mut names: Vec<String> = Vec::new();
        while names.len() < count.min(WORDS.len()) {
            let word = self.rng.pick(WORDS);
            if !names.iter().any(|n| n == word) {
                names.push(word.to_string());
            }
        }
        names
    }

    /// A struct of `min..=max` fields with nested arrays and structs below `nesting` 3.
    fn struct_ty(&mut self, nesting: usize, min: usize, max: usize) -> Ty {
        let count = min + self.rng.below(max - min + 1);
        let names = self.names(count);
        let fields = names
            .into_iter()
            .map(|name| {
                let ty = match self.rng.below(8) {
                    0 | 1 => Ty::Float,
                    2 => Ty::Int,
                    3 => Ty::Bool,
                    4 => Ty::Array(
                        Some(LENGTHS[self.rng.below(LENGTHS.len())]),
                        Box::new(Ty::Float),
                    ),
                    5 if self.rng.chance(30) => Ty::Array(Some(6), Box::new(Ty::Int)),
                    6 | 7 if nesting < 3 => {
                        let inner = self.struct_ty(nesting + 1, 2, 4);
                        if self.rng.chance(40) {
                            Ty::Array(None, Box::new(inner))
                        } else {
                            inner
                        }
                    }
                    _ => Ty::Str,
                };
                (name, ty)
            })
            .collect();
        Ty::Struct(fields)
    }

    fn write_ty(&mut self, out: &mut String, ty: &Ty, depth: usize, comments: bool) {
        match ty {
            Ty::Int => out.push_str("int"),
            Ty::Float => out.push_str("float"),
            Ty::Str => out.push_str("string"),
            Ty::Bool => out.push_str("bool"),
            Ty::Array(length, element) => {
                match length {
                    Some(n) => {
                        let _ = write!(out, "[{n}]");
                    }
                    None => out.push_str("[]"),
                }
                self.write_ty(out, element, depth, false);
            }
            Ty::Struct(fields) => {
                out.push_str("{\n");
                for (name, field) in fields {
                    if comments && self.rng.chance(20) {
                        Self::indent(out, depth);
                        let _ = writeln!(out, "-- {name} of the {}", self.rng.pick(WORDS));
                    }
                    Self::indent(out, depth);
                    self.write_ty(out, field, depth + 1, false);
                    let _ = writeln!(out, " {name};");
                }
                Self::indent(out, depth - 1);
                out.push('}');
            }
        }
    }

    /// A value that fits `ty`: from `sources` when one has the same type, else a literal.
    fn value(&mut self, out: &mut String, ty: &Ty, depth: usize, sources: Option<&Sources>) {
        if let Some(sources) = sources {
            let candidates: Vec<String> = sources
                .paths
                .iter()
                .chain(&sources.results)
                .filter(|(_, t)| t == ty)
                .map(|(path, _)| path.clone())
                .collect();
            if !candidates.is_empty() && self.rng.chance(40) {
                out.push_str(&candidates[self.rng.below(candidates.len())]);
                return;
            }
        }
        match ty {
            Ty::Int => {
                let _ = write!(out, "{}", self.rng.below(2000));
            }
            Ty::Float => {
                let _ = write!(out, "{}", self.rng.below(2000) as f64 / 100.0);
            }
            Ty::Str => {
                let _ = write!(out, "\"{}\"", self.rng.pick(WORDS));
            }
            Ty::Bool => out.push_str(if self.rng.chance(50) { "true" } else { "false" }),
            Ty::Array(length, element) => {
                let n = length.unwrap_or(1 + self.rng.below(3));
                out.push('[');
                for k in 0..n {
                    if k > 0 {
                        out.push_str(", ");
                    }
                    self.value(out, element, depth + 1, None);
                }
                out.push(']');
            }
            Ty::Struct(fields) if fields.is_empty() => out.push_str("{}"),
            Ty::Struct(fields) => {
                out.push_str("{\n");
                for (name, field) in fields {
                    Self::indent(out, depth);
                    let _ = write!(out, "{name}: ");
                    self.value(out, field, depth + 1, sources);
                    out.push_str(";\n");
                }
                Self::indent(out, depth - 1);
                out.push('}');
            }
        }
    }

    /// A condition over `scope` that is neither constant nor ill-typed.
    fn condition(&mut self, scope: &Scope) -> String {
        let numbers = scope.numbers();
        let bools = scope.bools();
        let ported: Vec<&Child> = scope
            .children
            .iter()
            .filter(|c| c.ports.is_some())
            .collect();
        loop {
            match self.rng.below(7) {
                0 => {
                    return format!(
                        "service(\"{}\").event(\"{}\") ~= nil",
                        self.rng.pick(SERVICES),
                        self.rng.pick(EVENTS)
                    )
                }
                1 => {
                    return format!(
                        "service(\"{}\").operation(\"{}\").status == \"{}\"",
                        self.rng.pick(SERVICES),
                        self.rng.pick(OPERATIONS),
                        self.rng.pick(&["success", "error"])
                    )
                }
                2 | 3 if !numbers.is_empty() => {
                    let (path, ty) = &numbers[self.rng.below(numbers.len())];
                    let op = self.rng.pick(&["<", ">", "<=", ">="]);
                    return if **ty == Ty::Int {
                        format!("{path} {op} {}", self.rng.below(100))
                    } else {
                        format!("{path} {op} {}", self.rng.below(400) as f64 / 8.0)
                    };
                }
                4 if !bools.is_empty() => {
                    let path = bools[self.rng.below(bools.len())];
                    return if self.rng.chance(50) {
                        path.to_string()
                    } else {
                        format!("not {path}")
                    };
                }
                5 => match &scope.result {
                    Some(Ty::Bool) => return "result ~= nil and result".to_string(),
                    Some(Ty::Float) => {
                        return format!("result ~= nil and result > {}", self.rng.below(50))
                    }
                    Some(Ty::Struct(_)) => return "result ~= nil".to_string(),
                    _ => {}
                },
                6 if !ported.is_empty() => {
                    let child = ported[self.rng.below(ported.len())];
                    let (done, error) = child.ports.unwrap_or(("done", "error"));
                    let port = if self.rng.chance(50) { done } else { error };
                    return format!("child(\"{}\").port(\"{port}\")", child.name);
                }
                _ => {}
            }
        }
    }

    /// One or two conditions, the second on its own line as in the reference files.
    fn long_condition(&mut self, scope: &Scope, depth: usize) -> String {
        let first = self.condition(scope);
        if self.rng.chance(40) {
            let second = self.condition(scope);
            let op = if self.rng.chance(70) { "or" } else { "and" };
            // Continuation lines line up with the first condition (`port error ` is 11 wide).
            format!("{first} {op}\n{}{second}", " ".repeat(2 * depth + 11))
        } else {
            first
        }
    }

    /// A multi-line Lua block that reads declared parameters and sets a result of the state's
    /// resultType.
    fn script(&mut self, out: &mut String, depth: usize, scope: &Scope) {
        out.push_str("@{\n");
        let lines = if self.small {
            1 + self.rng.below(3)
        } else {
            2 + self.rng.below(6)
        };
        let var = self.rng.pick(WORDS);
        let numbers = scope.numbers();
        let arrays = scope.arrays();
        Self::indent(out, depth + 1);
        let _ = writeln!(
            out,
            "local {var} = service(\"{}\").event(\"{}\")",
            self.rng.pick(SERVICES),
            self.rng.pick(EVENTS)
        );
        for l in 0..lines {
            Self::indent(out, depth + 1);
            match self.rng.below(5) {
                0 if !numbers.is_empty() => {
                    let (path, _) = &numbers[self.rng.below(numbers.len())];
                    let _ = writeln!(
                        out,
                        "local d{l} = math.abs({path} - {var}.{})",
                        self.rng.pick(WORDS)
                    );
                }
                1 => {
                    let _ = writeln!(
                        out,
                        "-- {} the {} (\"}}\" and -- are text here)",
                        self.rng.pick(WORDS),
                        self.rng.pick(WORDS)
                    );
                }
                2 => {
                    let set = self.set_result(scope, var);
                    let _ = writeln!(
                        out,
                        "if {var} ~= nil and {var}.{} > {} then {set} end",
                        self.rng.pick(WORDS),
                        self.rng.below(100)
                    );
                }
                3 if !arrays.is_empty() => {
                    let (path, n) = arrays[self.rng.below(arrays.len())];
                    let _ = writeln!(out, "local sum{l} = 0");
                    Self::indent(out, depth + 1);
                    let _ = writeln!(out, "for i = 1, {n} do sum{l} = sum{l} + {path}[i] end");
                }
                _ => {
                    let set = self.set_result(scope, var);
                    let _ = writeln!(out, "{set}");
                }
            }
        }
        Self::indent(out, depth);
        out.push_str("}@");
    }

    fn set_result(&mut self, scope: &Scope, var: &str) -> String {
        match &scope.result {
            Some(Ty::Bool) => format!("setResult({var}.{} ~= nil)", self.rng.pick(WORDS)),
            Some(Ty::Float) => format!("setResult({var}.{})", self.rng.pick(WORDS)),
            Some(_) => format!(
                "setResult({{ error_cause = \"{} too high\" }})",
                self.rng.pick(WORDS)
            ),
            None => format!("print(\"{} \" .. tostring({var}))", self.rng.pick(WORDS)),
        }
    }

    /// An inline child of the state whose scope is `parent`; `lean` for the closing states.
    #[allow(clippy::too_many_arguments)]
    fn inline_state(
        &mut self,
        out: &mut String,
        first: &str,
        name: &str,
        next: Option<&str>,
        parent: &Scope,
        depth: usize,
        room: usize,
        lean: bool,
    ) -> Child {
        // The parameter: a copy of a parent struct (passed whole), a new struct, or none.
        let structs: Vec<&(String, Ty)> = parent
            .paths
            .iter()
            .filter(|(_, ty)| matches!(ty, Ty::Struct(f) if !f.is_empty()))
            .collect();
        let (param, whole) = if !structs.is_empty() && self.rng.chance(20) {
            let (path, ty) = structs[self.rng.below(structs.len())];
            (ty.clone(), Some(path.clone()))
        } else if self.rng.chance(if lean || self.small { 35 } else { 60 }) {
            let max = if lean || self.small { 3 } else { 6 };
            (self.struct_ty(2, 1, max), None)
        } else {
            (Ty::Struct(Vec::new()), None)
        };
        let result = match self.rng.below(10) {
            0..=3 => Ty::Bool,
            4 => Ty::Float,
            _ => error_cause(),
        };
        let mut scope = Scope::new(&param, Some(result.clone()));
        let mut inner = String::new();
        if room > 1 && !lean && self.rng.chance(25) {
            // A nested machine of its own, started as this state's first child.
            inner.push('\n');
            let child = self.inline_state(
                &mut inner,
                "--> ",
                "inner",
                None,
                &scope,
                depth + 1,
                room - 1,
                false,
            );
            scope.children.push(child);
        }
        let d = depth;
        Self::indent(out, d);
        let _ = writeln!(out, "{first}{name} {{");
        Self::indent(out, d + 1);
        let done = self.condition(&scope);
        match next {
            Some(next) => {
                let _ = writeln!(out, "port done {done} -> {next}");
            }
            None => {
                let _ = writeln!(out, "port done {done}");
            }
        }
        Self::indent(out, d + 1);
        let error = self.long_condition(&scope, d + 1);
        let _ = writeln!(out, "port error {error}");
        if !param.fields().is_empty() {
            Self::indent(out, d + 1);
            out.push_str("parameterType ");
            self.write_ty(out, &param, d + 2, false);
            out.push('\n');
        }
        Self::indent(out, d + 1);
        out.push_str("resultType ");
        self.write_ty(out, &result, d + 2, false);
        out.push('\n');
        if !lean && self.rng.chance(40) {
            Self::indent(out, d + 1);
            out.push_str("entry ");
            self.script(out, d + 1, &scope);
            out.push('\n');
        }
        Self::indent(out, d + 1);
        let condition = self.condition(&scope);
        let _ = write!(out, "action {condition} ");
        self.script(out, d + 1, &scope);
        out.push('\n');
        if !lean && self.rng.chance(30) {
            Self::indent(out, d + 1);
            out.push_str("exit ");
            self.script(out, d + 1, &scope);
            out.push('\n');
        }
        out.push_str(&inner);
        Self::indent(out, d);
        out.push('}');
        if let Some(path) = whole {
            let _ = write!(out, " where {path}");
        } else if !param.fields().is_empty() {
            out.push_str(" where ");
            let sources = sources(parent);
            self.value(out, &param, d + 1, Some(&sources));
        }
        out.push_str("\n\n");
        Child {
            name: name.to_string(),
            ports: Some(("done", "error")),
            result: Some(result),
        }
    }
}

fn error_cause() -> Ty {
    Ty::Struct(vec![("error_cause".to_string(), Ty::Str)])
}

fn sources(scope: &Scope) -> Sources<'_> {
    Sources {
        paths: &scope.paths,
        results: scope
            .children
            .iter()
            .filter(|c| c.ports.is_some())
            .filter_map(|c| {
                c.result
                    .clone()
                    .map(|r| (format!("child(\"{}\").result", c.name), r))
            })
            .collect(),
    }
}

/// `Success` when the last child is done, `Error` when one of the first children fails.
fn root_ports(children: &[Child]) -> String {
    let mut out = String::new();
    if let Some(last) = children.iter().rev().find(|c| c.ports.is_some()) {
        let (done, _) = last.ports.unwrap_or(("done", "error"));
        let _ = writeln!(
            out,
            "  port Success child(\"{}\").port(\"{done}\")",
            last.name
        );
    }
    let failing: Vec<String> = children
        .iter()
        .filter_map(|c| {
            c.ports
                .map(|(_, error)| format!("child(\"{}\").port(\"{error}\")", c.name))
        })
        .take(4)
        .collect();
    let _ = writeln!(out, "  port Error {}", failing.join(" or\n             "));
    out
}
