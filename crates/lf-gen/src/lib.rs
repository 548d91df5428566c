//! Deterministic generators of corpus-like Lingua Franka input for benchmarks and stress tests.
//!
//! The output imitates the reference files: roots with Desk clientData, nested parameter types
//! (structs in arrays in structs), inline children with ports, actions and entry/exit Lua
//! scripts, links with `where` blocks, barriers, and comments. The same arguments always give the
//! same text (a xorshift generator, no global state).
//!
//! [`state_machine`] and [`workspace`] only promise valid syntax (their names and types are
//! random, so `lfc check` reports hundreds of diagnostics per 200 KB). [`clean_state_machine`]
//! and [`clean_workspace`] produce what a finished app looks like: zero diagnostics, which the
//! language-server latency benchmark needs (it publishes diagnostics on every edit).

mod clean;

pub use clean::{clean_state_machine, clean_workspace};

use std::fmt::Write as _;
use std::io;
use std::path::Path;

/// A small xorshift64* generator: deterministic, dependency-free, good enough for shapes.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        // Avoid the all-zero state and decorrelate nearby seeds.
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0xD1B5_4A32_D192_ED03 | 1)
    }

    pub fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// A number in `0..n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n.max(1) as u64) as usize
    }

    pub fn chance(&mut self, percent: usize) -> bool {
        self.below(100) < percent
    }

    pub fn pick<'a>(&mut self, items: &[&'a str]) -> &'a str {
        items[self.below(items.len())]
    }
}

/// Field and state name stems (shared with the clean generator).
pub(crate) const WORDS: &[&str] = &[
    "pose",
    "force",
    "speed",
    "gripper",
    "width",
    "offset",
    "target",
    "socket",
    "tolerance",
    "impedance",
    "stiffness",
    "duration",
    "timeout",
    "velocity",
    "frame",
    "mass",
    "load",
    "angle",
];
pub(crate) const SERVICES: &[&str] = &["robot", "arm", "gripper", "vision", "safety"];
pub(crate) const EVENTS: &[&str] = &["sensor_data", "state", "settings", "status", "result"];
const LIBRARIES: &[&str] = &[
    "fe_lib_robot__wait",
    "fe_lib_robot__move_via",
    "fe_lib_gripper__grasp",
    "fe_lib_robot__set_configuration",
    "fe_lib_weight__wait",
];

/// A valid `.lf` source whose root is `name`, about `target_bytes` long (at least one child).
/// Links go to library-style names that a workspace would not resolve.
pub fn state_machine(name: &str, target_bytes: usize, seed: u64) -> String {
    let targets: Vec<String> = LIBRARIES.iter().map(|s| s.to_string()).collect();
    machine(name, target_bytes, seed, &targets)
}

/// A folder of `bundles` bundles with `files` sources each. Links only point at machines of
/// earlier files (so there are no cycles) and every bundle lists the bundles it links into as
/// dependencies, so all links resolve within the workspace.
pub fn workspace(
    dir: &Path,
    bundles: usize,
    files: usize,
    bytes_per_file: usize,
    seed: u64,
) -> io::Result<()> {
    let name = |target: &String| target.clone();
    write_workspace(dir, bundles, files, seed, name, |name, seed, targets| {
        let text = machine(name, bytes_per_file, seed, targets);
        (text, name.to_string())
    })
}

/// The layout both workspace generators share: `bundles` folders `bundle_B` of `files` sources
/// `machine_B_F.lf`. Each machine links up to four machines of earlier files (no cycles), and
/// each bundle's manifest lists the bundles it links into. `make(name, seed, targets)` writes
/// one source and returns what later machines link to; `name_of` names such a target.
pub(crate) fn write_workspace<T: Clone>(
    dir: &Path,
    bundles: usize,
    files: usize,
    seed: u64,
    name_of: impl Fn(&T) -> String,
    mut make: impl FnMut(&str, u64, &[T]) -> (String, T),
) -> io::Result<()> {
    let mut rng = Rng::new(seed);
    let mut earlier: Vec<(usize, T)> = Vec::new();
    for bundle in 0..bundles {
        let bundle_name = format!("bundle_{bundle}");
        let sources = dir.join(&bundle_name).join("sources");
        std::fs::create_dir_all(&sources)?;
        let mut dependencies = std::collections::BTreeSet::new();
        for file in 0..files {
            let name = format!("machine_{bundle}_{file}");
            let mut targets: Vec<T> = Vec::new();
            for _ in 0..earlier.len().min(4) {
                let (target_bundle, target) = &earlier[rng.below(earlier.len())];
                if !targets.iter().any(|t| name_of(t) == name_of(target)) {
                    targets.push(target.clone());
                    if *target_bundle != bundle {
                        dependencies.insert(format!("bundle_{target_bundle}"));
                    }
                }
            }
            let (text, linkable) = make(&name, rng.next_u64(), &targets);
            std::fs::write(sources.join(format!("{name}.lf")), text)?;
            earlier.push((bundle, linkable));
        }
        let deps: Vec<String> = dependencies.iter().map(|d| format!("\"{d}\"")).collect();
        let manifest = format!(
            "{{\n  \"version\": \"1.{bundle}\",\n  \"dependencies\": [{}]\n}}\n",
            deps.join(", ")
        );
        std::fs::write(dir.join(&bundle_name).join("manifest.json"), manifest)?;
    }
    Ok(())
}

struct Writer {
    out: String,
    rng: Rng,
    links: Vec<String>,
}

enum Kind {
    Inline,
    Link,
    Barrier,
}

fn machine(name: &str, target_bytes: usize, seed: u64, links: &[String]) -> String {
    let mut w = Writer {
        out: String::with_capacity(target_bytes + 4096),
        rng: Rng::new(seed),
        links: links.to_vec(),
    };
    let _ = writeln!(w.out, "-- Generated by lf-gen (seed {seed}).");
    let _ = writeln!(w.out, "{name} {{");
    // Pick the children first so ports and barriers only target siblings that exist.
    let estimate = (target_bytes / 900).max(2);
    let kinds: Vec<Kind> = (0..estimate)
        .map(|i| {
            let roll = w.rng.below(10);
            if i == 0 || roll < 5 {
                Kind::Inline
            } else if roll < 8 && !w.links.is_empty() {
                Kind::Link
            } else if roll < 9 {
                Kind::Barrier
            } else {
                Kind::Inline
            }
        })
        .collect();
    let children: Vec<String> = (0..kinds.len()).map(|i| format!("step_{i}")).collect();

    let _ = writeln!(
        w.out,
        "  port Success child(\"{}\").port(\"done\")",
        children[children.len() - 1]
    );
    let _ = write!(w.out, "  port Error child(\"step_0\").port(\"error\")");
    for child in children.iter().skip(1).take(3) {
        let _ = write!(
            w.out,
            " or\n             child(\"{child}\").port(\"error\")"
        );
    }
    w.out.push_str("\n\n");
    w.client_data(name);
    w.out.push_str("\n  parameterType ");
    w.struct_type(2, 1);
    w.out
        .push_str("\n  resultType {\n    string error_cause;\n  }\n\n");

    for (i, kind) in kinds.iter().enumerate() {
        let next = &children[(i + 1) % children.len()];
        let after = &children[(i + 2) % children.len()];
        let first = if i == 0 { "--> " } else { "" };
        if w.rng.chance(40) {
            let _ = writeln!(
                w.out,
                "  -- {} the {}",
                w.rng.pick(WORDS),
                w.rng.pick(WORDS)
            );
        }
        match kind {
            Kind::Inline => w.inline_state(first, &children[i], next, 1, 2),
            Kind::Link => {
                let target = w.links[w.rng.below(w.links.len())].clone();
                let _ = writeln!(w.out, "  {first}{} <- {target} {{", children[i]);
                let _ = writeln!(w.out, "    port success -> {next}");
                if w.rng.chance(50) {
                    let _ = writeln!(w.out, "    port error -> {after}");
                }
                w.out.push_str("  } where ");
                w.value(2, 1);
                w.out.push_str("\n\n");
            }
            Kind::Barrier => {
                let _ = writeln!(
                    w.out,
                    "  {first}barrier {} {{\n    -> {next}\n    -> {after}\n  }}\n",
                    children[i]
                );
            }
        }
        if w.out.len() >= target_bytes && i + 1 < kinds.len() {
            // Stop early but keep targets valid: the rest become small inline states.
            for (j, child) in children.iter().enumerate().skip(i + 1) {
                let next = &children[(j + 1) % children.len()];
                let _ = writeln!(
                    w.out,
                    "  {child} {{\n    port done result ~= nil -> {next}\n    port error false\n    resultType bool\n  }}\n"
                );
            }
            break;
        }
    }
    let mut budget = 0;
    while w.out.len() + 400 < target_bytes && budget < 100_000 {
        // Pad with root actions until the target size is reached.
        budget += 1;
        let child = &children[w.rng.below(children.len())];
        let _ = write!(w.out, "  action child(\"{child}\").port(\"error\") ");
        w.script(2);
        w.out.push('\n');
    }
    w.out.push_str("} where ");
    w.value(2, 1);
    w.out.push('\n');
    w.out
}

impl Writer {
    fn indent(&mut self, depth: usize) {
        for _ in 0..depth {
            self.out.push_str("  ");
        }
    }

    fn client_data(&mut self, name: &str) {
        let color = self.rng.below(0xFF_FFFF);
        let _ = writeln!(
            self.out,
            "  clientData {{\n    type: \"app\";\n    name: \"{name}\";\n    color: \"#{color:06x}\";\n    tags: [\"generated\", \"{}\"];\n    requiredParameters: [{{ source: {}; localParameter: {}; }}];",
            self.rng.pick(WORDS),
            self.rng.pick(WORDS),
            self.rng.pick(WORDS),
        );
        self.out.push_str("    description: @{\n");
        for _ in 0..1 + self.rng.below(3) {
            let _ = writeln!(
                self.out,
                "      Moves the {} to the {} within the given {}.",
                self.rng.pick(WORDS),
                self.rng.pick(WORDS),
                self.rng.pick(WORDS)
            );
        }
        self.out.push_str("    }@;\n  }\n");
    }

    /// `{ T name; … }` with nested arrays and structs.
    fn struct_type(&mut self, depth: usize, nesting: usize) {
        self.out.push_str("{\n");
        let fields = 2 + self.rng.below(5);
        for f in 0..fields {
            self.indent(depth);
            match self.rng.below(7) {
                0 | 1 => self.out.push_str("float"),
                2 => self.out.push_str("int"),
                3 => self.out.push_str("bool"),
                4 => {
                    let n = [3, 6, 7, 16][self.rng.below(4)];
                    let _ = write!(self.out, "[{n}]float");
                }
                _ if nesting < 3 => {
                    if self.rng.chance(50) {
                        self.out.push_str("[]");
                    }
                    self.struct_type(depth + 1, nesting + 1);
                }
                _ => self.out.push_str("string"),
            }
            let _ = writeln!(self.out, " {}_{f};", self.rng.pick(WORDS));
        }
        self.indent(depth - 1);
        self.out.push('}');
    }

    /// A where value: numbers, arrays, nested struct literals, parameter paths.
    fn value(&mut self, depth: usize, nesting: usize) {
        match self.rng.below(6) {
            0 => {
                let _ = write!(self.out, "{}", self.rng.below(100) as f64 / 8.0);
            }
            1 => {
                let _ = write!(self.out, "parameter.{}", self.rng.pick(WORDS));
            }
            2 => {
                self.out.push('[');
                for i in 0..3 + self.rng.below(5) {
                    if i > 0 {
                        self.out.push_str(", ");
                    }
                    let _ = write!(self.out, "{}", self.rng.below(2000) as f64 / 1000.0);
                }
                self.out.push(']');
            }
            _ if nesting < 4 => {
                self.out.push_str("{\n");
                for f in 0..1 + self.rng.below(4) {
                    self.indent(depth);
                    let _ = write!(self.out, "{}_{f}: ", self.rng.pick(WORDS));
                    self.value(depth + 1, nesting + 1);
                    self.out.push_str(";\n");
                }
                self.indent(depth - 1);
                self.out.push('}');
            }
            _ => {
                let _ = write!(self.out, "\"{}\"", self.rng.pick(WORDS));
            }
        }
    }

    fn condition(&mut self) -> String {
        let service = self.rng.pick(SERVICES);
        let event = self.rng.pick(EVENTS);
        match self.rng.below(4) {
            0 => "result ~= nil and result".to_string(),
            1 => format!("service(\"{service}\").event(\"{event}\") ~= nil"),
            2 => format!(
                "parameter.{} < {}",
                self.rng.pick(WORDS),
                self.rng.below(50)
            ),
            _ => format!("not service(\"{service}\").operation(\"{event}\").status == \"success\""),
        }
    }

    /// A multi-line Lua block, indented like the reference files.
    fn script(&mut self, depth: usize) {
        self.out.push_str("@{\n");
        let lines = 3 + self.rng.below(9);
        let var = self.rng.pick(WORDS);
        self.indent(depth + 1);
        let _ = writeln!(
            self.out,
            "local {var} = service(\"{}\").event(\"{}\")",
            self.rng.pick(SERVICES),
            self.rng.pick(EVENTS)
        );
        for l in 0..lines {
            self.indent(depth + 1);
            match self.rng.below(5) {
                0 => {
                    let _ = writeln!(
                        self.out,
                        "local x{l} = math.abs(parameter.{}[{}] - {var}.{}[{}])",
                        self.rng.pick(WORDS),
                        1 + self.rng.below(16),
                        self.rng.pick(WORDS),
                        1 + self.rng.below(16)
                    );
                }
                1 => {
                    let _ = writeln!(
                        self.out,
                        "-- {} the {} (\"}}\" and -- are text here)",
                        self.rng.pick(WORDS),
                        self.rng.pick(WORDS)
                    );
                }
                2 => {
                    let _ = writeln!(
                        self.out,
                        "if {var} ~= nil and {var}.{} > {} then setResult({{ error_cause = \"{} too high\" }}) end",
                        self.rng.pick(WORDS),
                        self.rng.below(100),
                        self.rng.pick(WORDS)
                    );
                }
                3 => {
                    let _ = writeln!(
                        self.out,
                        "for i = 1, {} do {var}.{}[i] = i * {} end",
                        2 + self.rng.below(6),
                        self.rng.pick(WORDS),
                        self.rng.below(10)
                    );
                }
                _ => {
                    let _ = writeln!(self.out, "setResult({var})");
                }
            }
        }
        self.indent(depth);
        self.out.push_str("}@");
    }

    fn inline_state(&mut self, first: &str, name: &str, next: &str, depth: usize, room: usize) {
        self.indent(depth);
        let _ = writeln!(self.out, "{first}{name} {{");
        self.indent(depth + 1);
        let condition = self.condition();
        let _ = writeln!(self.out, "port done {condition} -> {next}");
        self.indent(depth + 1);
        let (word, limit, condition) = (self.rng.pick(WORDS), self.rng.below(90), self.condition());
        let _ = writeln!(
            self.out,
            "port error parameter.{word} > {limit} or\n{}{condition}",
            "  ".repeat(depth + 3)
        );
        if self.rng.chance(60) {
            self.indent(depth + 1);
            self.out.push_str("parameterType ");
            self.struct_type(depth + 2, 2);
            self.out.push('\n');
        }
        self.indent(depth + 1);
        self.out.push_str(if self.rng.chance(50) {
            "resultType bool\n"
        } else {
            "resultType {\n"
        });
        if self.out.ends_with("{\n") {
            self.indent(depth + 2);
            self.out.push_str("string error_cause;\n");
            self.indent(depth + 1);
            self.out.push_str("}\n");
        }
        if self.rng.chance(40) {
            self.indent(depth + 1);
            self.out.push_str("entry ");
            self.script(depth + 1);
            self.out.push('\n');
        }
        self.indent(depth + 1);
        let condition = self.condition();
        let _ = write!(self.out, "action {condition} ");
        self.script(depth + 1);
        self.out.push('\n');
        if self.rng.chance(30) {
            self.indent(depth + 1);
            self.out.push_str("exit ");
            self.script(depth + 1);
            self.out.push('\n');
        }
        if room > 1 && self.rng.chance(25) {
            // A nested machine of its own: one first child with a port back to itself.
            self.out.push('\n');
            self.inline_state("--> ", "inner", "inner", depth + 1, room - 1);
        }
        self.indent(depth);
        self.out.push_str("} where ");
        self.value(depth + 1, 1);
        self.out.push_str("\n\n");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deterministic_and_sized() {
        let a = state_machine("bench", 50_000, 7);
        let b = state_machine("bench", 50_000, 7);
        assert_eq!(a, b);
        assert!(a.len() >= 50_000 && a.len() < 60_000, "{}", a.len());
        assert_ne!(a, state_machine("bench", 50_000, 8));
    }
}
