//! The one table of built-in names (spec §4.1): what an expression may start with, the members
//! after them, and the Lua functions a script sees, each with the text an editor shows for it.
//! The checker's unknown-name rule (LF1015), the language server's hovers, highlighting and
//! completion all read this table.

/// Where a built-in name is written.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Place {
    /// Starts a condition or a non-root `where` (`parameter`, `child(…)`, …).
    Root,
    /// After a dot: `.port("p")`, `.operation("o")`, `.event("e")`.
    Member,
    /// A function of the Lua scripts (`setResult`).
    Lua,
}

#[derive(Debug)]
pub struct Builtin {
    pub name: &'static str,
    pub place: Place,
    /// Offered by completion where an expression starts (`parent` is not: its meaning is
    /// unknown).
    pub completes: bool,
    /// Markdown for hovers and completion details.
    pub doc: &'static str,
}

pub const BUILTINS: &[Builtin] = &[
    Builtin {
        name: "parameter",
        place: Place::Root,
        completes: true,
        doc: "`parameter` — the state's input, of its `parameterType`, given by the `where` after it. Read-only.",
    },
    Builtin {
        name: "result",
        place: Place::Root,
        completes: true,
        doc: "`result` — the state's output, of its `resultType`, set from Lua with `setResult(v)`.",
    },
    Builtin {
        name: "variable",
        place: Place::Root,
        completes: true,
        doc: "`variable` — the state's private value, of its `variableType`; survives re-activation.",
    },
    Builtin {
        name: "child",
        place: Place::Root,
        completes: true,
        doc: "`child(\"x\")` — the child state `x` of the current scope. Use `.port(\"p\")` to test whether its port `p` fired and `.result` to read its result.",
    },
    Builtin {
        name: "service",
        place: Place::Root,
        completes: true,
        doc: "`service(\"s\")` — an external service node; `.operation(\"o\")` starts a call, `.event(\"e\")` reads its latest event. Inside scripts, names and types come from the RaceCom descriptors (`.op`/`.ev`) of the workspace; a world in `tests/` that binds the service makes other names a warning (LF3112).",
    },
    Builtin {
        name: "parent",
        place: Place::Root,
        completes: false,
        doc: "`parent` — listed by Franka's editor grammar; its meaning is unknown and it is not typed.",
    },
    Builtin {
        name: "port",
        place: Place::Member,
        completes: false,
        doc: "`.port(\"p\")` — `true` once port `p` of the child fired (a `bool`).",
    },
    Builtin {
        name: "operation",
        place: Place::Member,
        completes: false,
        doc: "`service(s).operation(\"o\")` — an operation of a service; `.call(req)` in Lua starts it, `.status`, `.result` and `.error` observe it.",
    },
    Builtin {
        name: "event",
        place: Place::Member,
        completes: false,
        doc: "`service(s).event(\"e\")` — the latest value a service published on event `e`, or `nil`.",
    },
    Builtin {
        name: "setResult",
        place: Place::Lua,
        completes: false,
        doc: "`setResult(v)` (Lua) — sets the state's `result`; `nil` clears it.",
    },
    Builtin {
        name: "setVariable",
        place: Place::Lua,
        completes: false,
        doc: "`setVariable(v)` (Lua) — sets the state's `variable`, of its `variableType`.",
    },
    Builtin {
        name: "print",
        place: Place::Lua,
        completes: false,
        doc: "`print(v, …)` (Lua) — prints its arguments to the robot's log; tables print as structures.",
    },
    Builtin {
        name: "printf",
        place: Place::Lua,
        completes: false,
        doc: "`printf(fmt, …)` (Lua) — prints `fmt` with `%1`, `%2`, … replaced by the arguments after it.",
    },
    Builtin {
        name: "abs",
        place: Place::Lua,
        completes: false,
        doc: "`abs(x)` (Lua) — the absolute value of the number `x`.",
    },
];

/// The built-in called `name`.
pub fn builtin(name: &str) -> Option<&'static Builtin> {
    BUILTINS.iter().find(|b| b.name == name)
}

/// The names a condition or non-root `where` may start with.
pub fn roots() -> impl Iterator<Item = &'static Builtin> {
    BUILTINS.iter().filter(|b| b.place == Place::Root)
}

/// Whether an expression may start with `name`.
pub fn is_root(name: &str) -> bool {
    builtin(name).is_some_and(|b| b.place == Place::Root)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_documented() {
        for (i, b) in BUILTINS.iter().enumerate() {
            assert!(
                BUILTINS[..i].iter().all(|other| other.name != b.name),
                "{}",
                b.name
            );
            assert!(b.doc.starts_with(&format!("`{}", b.name)) || b.doc.contains(b.name));
        }
        assert!(is_root("child") && !is_root("port") && !is_root("setResult"));
        assert_eq!(roots().count(), 6);
    }
}
