//! User properties (issue 26): `[[property]]` entries of a world or a test, checked by the
//! engine after every step of every run (`lfc run`, `lfc test`, `lfc explore`, the debugger).
//!
//! ```toml
//! [[property]]
//! name = "the arm never moves fast"             # optional; else the rule's text
//! never = 'service("arm").event("state").speed > 1'        # an LF expression …
//! [[property]]
//! always = '@{ os.clock() < 30 or result.done }@'          # … or Lua in @{ … }@
//! [[property]]
//! eventually = { port = "Success", within = 10 }           # or { state = "place", … }
//! ```
//!
//! A broken property ends the run with an error of kind [`ErrorKind::Property`] that names
//! the property's line in its TOML file, so every tool reports it as it reports other run-time
//! errors and `lfc explore` finds the choices that break it.
//!
//! [`ErrorKind::Property`]: crate::trace::ErrorKind::Property

use crate::source::Location;
use crate::world::{TomlText, WorldError};
use serde::Deserialize;
use toml::Spanned;

/// One validated property.
#[derive(Clone, Debug, PartialEq)]
pub struct Property {
    /// Its `name`, else the rule as written (`never service("arm")…`).
    pub name: String,
    /// The `[[property]]` table's position.
    pub place: Location,
    pub rule: Rule,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Rule {
    /// True after every step.
    Always(Condition),
    /// False after every step.
    Never(Condition),
    /// `target` reached by `within_ms` of virtual time.
    Eventually { target: Target, within_ms: u64 },
}

/// An expression over the root state's scope (`child(…)`, `service(…)`, `parameter`, …).
#[derive(Clone, Debug, PartialEq)]
pub enum Condition {
    /// An LF expression, as a port's condition is written.
    Lf {
        text: String,
        expr: lf_model::model::Expr,
    },
    /// A Lua expression (or, when `expression` is false, a chunk that returns the value), run
    /// in the root's script environment.
    Lua { code: String, expression: bool },
}

#[derive(Clone, Debug, PartialEq)]
pub enum Target {
    /// The root leaves through this port.
    Port(String),
    /// A state, by its path below the root (`place`, `pick.close`), is activated.
    State(String),
}

impl Rule {
    fn describe(&self) -> String {
        match self {
            Rule::Always(c) => format!("always {}", c.text()),
            Rule::Never(c) => format!("never {}", c.text()),
            Rule::Eventually { target, within_ms } => format!(
                "eventually {} within {} s",
                target.describe(),
                crate::trace::seconds(*within_ms)
            ),
        }
    }
}

impl Condition {
    pub fn text(&self) -> &str {
        match self {
            Condition::Lf { text, .. } => text,
            Condition::Lua { code, .. } => code,
        }
    }
}

impl Target {
    pub fn describe(&self) -> String {
        match self {
            Target::Port(port) => format!("port `{port}`"),
            Target::State(state) => format!("state `{state}`"),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The format.

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct PropertyDef {
    name: Option<String>,
    always: Option<Spanned<String>>,
    never: Option<Spanned<String>>,
    eventually: Option<Spanned<EventuallyDef>>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct EventuallyDef {
    port: Option<String>,
    state: Option<String>,
    within: f64,
}

/// Validates one `[[property]]` table.
pub fn property(text: &TomlText, def: Spanned<PropertyDef>) -> Result<Property, WorldError> {
    let offset = def.span().start;
    let def = def.into_inner();
    let given = [
        ("always", def.always.is_some()),
        ("never", def.never.is_some()),
        ("eventually", def.eventually.is_some()),
    ];
    let count = given.iter().filter(|(_, set)| *set).count();
    if count != 1 {
        let what = if count == 0 {
            "needs one of"
        } else {
            "gives more than one of"
        };
        return Err(text.error(
            offset,
            format!("`property` {what} `always`, `never`, `eventually`"),
        ));
    }
    let rule = if let Some(source) = def.always {
        Rule::Always(condition(text, "always", &source)?)
    } else if let Some(source) = def.never {
        Rule::Never(condition(text, "never", &source)?)
    } else {
        let eventually = def.eventually.expect("one of the three is given");
        let at = eventually.span().start;
        let eventually = eventually.into_inner();
        let target = match (eventually.port, eventually.state) {
            (Some(port), None) if !port.trim().is_empty() => Target::Port(port),
            (None, Some(state)) if !state.trim().is_empty() => Target::State(state),
            _ => return Err(text.error(
                at,
                "`eventually` needs one non-empty `port` (a root port) or `state` (a state path)",
            )),
        };
        if !eventually.within.is_finite() || eventually.within < 0.0 {
            return Err(text.error(at, "`eventually.within` must be a number of seconds ≥ 0"));
        }
        Rule::Eventually {
            target,
            within_ms: (eventually.within * 1000.0).round() as u64,
        }
    };
    Ok(Property {
        name: def.name.unwrap_or_else(|| rule.describe()),
        place: text.location(offset),
        rule,
    })
}

/// An LF expression, or Lua between `@{` and `}@`; errors at their position in the string.
fn condition(
    text: &TomlText,
    key: &str,
    source: &Spanned<String>,
) -> Result<Condition, WorldError> {
    let written = source.get_ref().trim();
    let at = source.span().start;
    if let Some(code) = written
        .strip_prefix("@{")
        .and_then(|rest| rest.strip_suffix("}@"))
    {
        let code = code.trim().to_string();
        let chunk = format!("=property:{key}");
        let expression = crate::lua::syntax_error(&format!("return ({code})"), &chunk).is_none();
        if !expression {
            if let Some((_, message)) = crate::lua::syntax_error(&code, &chunk) {
                return Err(text.error(at, format!("Lua in `property.{key}`: {message}")));
            }
        }
        return Ok(Condition::Lua { code, expression });
    }
    let expr = crate::expr::parse(written)
        .map_err(|why| text.error(at, format!("`property.{key}`: {why} (in `{written}`)")))?;
    Ok(Condition::Lf {
        text: written.to_string(),
        expr,
    })
}

/// The message of a broken property (the run's error).
pub fn broken(property: &Property, why: &str) -> String {
    format!("property `{}` broken: {why}", property.name)
}
