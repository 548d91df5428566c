//! Static types (spec §3.2, §4.2): the semantic form of `parameterType`, `resultType` and
//! `variableType`, whether they come from a `.lf` source or from compiled JSON.

use lf_syntax::ast;

#[derive(Clone, PartialEq, Eq, Debug)]
pub enum Ty {
    Int,
    Float,
    String,
    Bool,
    /// `[N]T` (`length: Some(N)`) or `[]T`.
    Array {
        length: Option<u64>,
        element: Box<Ty>,
    },
    /// Fields in declaration order.
    Struct(Vec<(String, Ty)>),
    /// A state interface (spec §3.6).
    Interface(InterfaceTy),
    /// Not known statically (unresolved links, `service(…)`, errors): fits everything.
    Unknown,
}

#[derive(Clone, PartialEq, Eq, Debug, Default)]
pub struct InterfaceTy {
    pub ports: Vec<String>,
    pub parameter: Option<Box<Ty>>,
    pub result: Option<Box<Ty>>,
    pub variable: Option<Box<Ty>>,
}

impl Ty {
    /// The empty struct, which an absent type declaration means.
    pub fn empty() -> Ty {
        Ty::Struct(Vec::new())
    }

    pub fn from_ast(ty: &ast::Type) -> Ty {
        match &ty.kind {
            ast::TypeKind::Base(base) => match base {
                ast::BaseType::Int => Ty::Int,
                ast::BaseType::Float => Ty::Float,
                ast::BaseType::String => Ty::String,
                ast::BaseType::Bool => Ty::Bool,
            },
            ast::TypeKind::Array { length, element } => Ty::Array {
                length: length.map(|l| l.value),
                element: Box::new(Ty::from_ast(element)),
            },
            ast::TypeKind::Struct(fields) => Ty::Struct(
                fields
                    .iter()
                    .map(|f| (f.name.text.clone(), Ty::from_ast(&f.ty)))
                    .collect(),
            ),
            ast::TypeKind::Interface(members) => {
                let mut interface = InterfaceTy::default();
                for member in members {
                    match member {
                        ast::Member::Port(name) => interface.ports.push(name.text.clone()),
                        ast::Member::TypeDecl(decl) => {
                            let ty = Some(Box::new(Ty::from_ast(&decl.ty)));
                            match decl.kind {
                                ast::TypeDeclKind::Parameter => interface.parameter = ty,
                                ast::TypeDeclKind::Result => interface.result = ty,
                                ast::TypeDeclKind::Variable => interface.variable = ty,
                            }
                        }
                    }
                }
                Ty::Interface(interface)
            }
            ast::TypeKind::Error => Ty::Unknown,
        }
    }

    /// The type as written in `.lf` (`[3]float`, `{ float x; }`), for messages and hovers.
    pub fn display(&self) -> String {
        match self {
            Ty::Int => "int".into(),
            Ty::Float => "float".into(),
            Ty::String => "string".into(),
            Ty::Bool => "bool".into(),
            Ty::Array { length, element } => match length {
                Some(n) => format!("[{n}]{}", element.display()),
                None => format!("[]{}", element.display()),
            },
            Ty::Struct(fields) if fields.is_empty() => "{}".into(),
            Ty::Struct(fields) => {
                let inner: Vec<String> = fields
                    .iter()
                    .map(|(name, ty)| format!("{} {name};", ty.display()))
                    .collect();
                format!("{{ {} }}", inner.join(" "))
            }
            Ty::Interface(interface) => {
                let mut parts: Vec<String> = interface
                    .ports
                    .iter()
                    .map(|p| format!("port {p}"))
                    .collect();
                for (keyword, ty) in [
                    ("parameterType", &interface.parameter),
                    ("resultType", &interface.result),
                    ("variableType", &interface.variable),
                ] {
                    if let Some(ty) = ty {
                        parts.push(format!("{keyword} {}", ty.display()));
                    }
                }
                format!("{{ {} }}", parts.join(" "))
            }
            Ty::Unknown => "unknown".into(),
        }
    }

    /// Like [`Ty::display`], but a struct with more than three fields, or nested in another
    /// type, is abbreviated (`{ float x; float y; … }`, `[]{…}`), so messages stay one line.
    pub fn display_short(&self) -> String {
        self.short(0)
    }

    fn short(&self, depth: usize) -> String {
        match self {
            Ty::Struct(fields) if !fields.is_empty() && depth > 0 => "{…}".into(),
            Ty::Struct(fields) if fields.len() > 3 => {
                let inner: Vec<String> = fields
                    .iter()
                    .take(2)
                    .map(|(name, ty)| format!("{} {name};", ty.short(depth + 1)))
                    .collect();
                format!("{{ {} … }}", inner.join(" "))
            }
            Ty::Struct(fields) if !fields.is_empty() => {
                let inner: Vec<String> = fields
                    .iter()
                    .map(|(name, ty)| format!("{} {name};", ty.short(depth + 1)))
                    .collect();
                format!("{{ {} }}", inner.join(" "))
            }
            Ty::Array { length, element } => match length {
                Some(n) => format!("[{n}]{}", element.short(depth + 1)),
                None => format!("[]{}", element.short(depth + 1)),
            },
            Ty::Interface(_) if depth > 0 => "{ port … }".into(),
            _ => self.display(),
        }
    }

    /// The type of field `name` of a struct.
    pub fn field(&self, name: &str) -> Option<&Ty> {
        match self {
            Ty::Struct(fields) => fields.iter().find(|(n, _)| n == name).map(|(_, ty)| ty),
            _ => None,
        }
    }

    /// The type `fields` lead to inside this struct, going through arrays on the way
    /// (`a[i].b` is the path `a`, `b`).
    pub fn field_path(&self, fields: &[String]) -> Option<&Ty> {
        let mut ty = self;
        for name in fields {
            while let Ty::Array { element, .. } = ty {
                ty = element;
            }
            ty = ty.field(name)?;
        }
        Some(ty)
    }

    /// The fields of a struct (none for other types), for completion.
    pub fn fields(&self) -> &[(String, Ty)] {
        match self {
            Ty::Struct(fields) => fields,
            _ => &[],
        }
    }

    pub fn is_empty_struct(&self) -> bool {
        matches!(self, Ty::Struct(fields) if fields.is_empty())
    }

    pub fn is_unknown(&self) -> bool {
        matches!(self, Ty::Unknown)
    }

    pub fn is_number(&self) -> bool {
        matches!(self, Ty::Int | Ty::Float)
    }

    /// The semantic type of a compiled JSON type (spec §5.1), for library interfaces.
    pub fn from_model(ty: &lf_model::model::Type) -> Ty {
        use lf_model::model::{BaseType, Type};
        match ty {
            Type::Base(base) => match base {
                BaseType::Int => Ty::Int,
                BaseType::Float => Ty::Float,
                BaseType::String => Ty::String,
                BaseType::Bool => Ty::Bool,
            },
            Type::Struct(fields) => Ty::Struct(
                fields
                    .iter()
                    .map(|(name, ty)| (name.to_string(), Ty::from_model(ty)))
                    .collect(),
            ),
            Type::Array {
                length,
                element_type,
            } => Ty::Array {
                length: *length,
                element: Box::new(Ty::from_model(element_type)),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_display_abbreviates_wide_and_nested_structs() {
        let wide = Ty::Struct(
            ["a", "b", "c", "d"]
                .iter()
                .map(|n| (n.to_string(), Ty::Float))
                .collect(),
        );
        assert_eq!(wide.display_short(), "{ float a; float b; … }");
        let nested = Ty::Array {
            length: None,
            element: Box::new(wide.clone()),
        };
        assert_eq!(nested.display_short(), "[]{…}");
        assert_eq!(
            Ty::Array {
                length: Some(3),
                element: Box::new(Ty::Int)
            }
            .display_short(),
            "[3]int"
        );
    }

    #[test]
    fn from_model_reads_a_compiled_library_interface() {
        if lf_test_support::missing_corpus() {
            return;
        }
        let path = lf_test_support::corpus(
            "measure_beer/5.3.0/extracted/statemachines/fe_lib_weight__wait.json",
        );
        let bytes = std::fs::read(&path).unwrap_or_default();
        let Ok(root) = lf_model::read::from_json(&bytes) else {
            panic!("cannot read {}", path.display());
        };
        let interface = lf_model::Interface::of(&root);
        let parameter = Ty::from_model(&interface.parameter_type);
        assert_eq!(parameter.field("timeout"), Some(&Ty::Float));
        assert_eq!(parameter.field("desired_weight"), Some(&Ty::Float));
        assert_eq!(parameter.fields().len(), 2);
        let result = Ty::from_model(&interface.result_type);
        assert_eq!(result.field("error_cause"), Some(&Ty::String));
    }
}
