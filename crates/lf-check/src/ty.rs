//! Static types (spec §3.2, §4.2): the semantic form of `parameterType`, `resultType` and
//! `variableType`, whether they come from a `.lf` source or from compiled JSON.

use lf_syntax::ast;

#[derive(Clone, PartialEq, Debug)]
pub enum Ty {
    Int,
    Float,
    String,
    Bool,
    /// `[N]T` (`length: Some(N)`) or `[]T`.
    Array { length: Option<u64>, element: Box<Ty> },
    /// Fields in declaration order.
    Struct(Vec<(String, Ty)>),
    /// A state interface (spec §3.6).
    Interface(InterfaceTy),
    /// Not known statically (unresolved links, `service(…)`, errors): fits everything.
    Unknown,
}

#[derive(Clone, PartialEq, Debug, Default)]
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
                fields.iter().map(|f| (f.name.text.clone(), Ty::from_ast(&f.ty))).collect(),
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
                let inner: Vec<String> =
                    fields.iter().map(|(name, ty)| format!("{} {name};", ty.display())).collect();
                format!("{{ {} }}", inner.join(" "))
            }
            Ty::Interface(interface) => {
                let mut parts: Vec<String> =
                    interface.ports.iter().map(|p| format!("port {p}")).collect();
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
}
