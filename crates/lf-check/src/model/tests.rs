use super::*;
use crate::interface::Origin;
use std::path::PathBuf;

fn build(text: &str) -> FileModel {
    let parse = lf_syntax::parse(text);
    FileModel::build(&parse.file, text, &NoMachines, Vec::new())
}

fn at<'m>(model: &'m FileModel, text: &str, needle: &str, delta: usize) -> Option<&'m Occurrence> {
    let offset = (text.find(needle).expect("needle in text") + delta) as u32;
    model.at(offset)
}

fn strings(items: &[&str]) -> std::sync::Arc<[String]> {
    items.iter().map(|s| s.to_string()).collect()
}

#[test]
fn occurrences_know_their_roles_and_scopes() {
    let text = "r {\n  port ok child(\"a\").port(\"p\") and parameter.x.y\n  parameterType { { float y; } x; }\n  --> a { port p true -> b }\n  b <- lib { port q -> a } where parameter.x\n}\n";
    let model = build(text);
    let role_at =
        |needle: &str, delta: usize| at(&model, text, needle, delta).map(|o| o.role.clone());
    let r = strings(&["r"]);
    assert_eq!(
        role_at("\"a\"", 1),
        Some(Role::StateRef {
            parent: Some(r.clone()),
            name: "a".into(),
            via: Via::Child
        })
    );
    assert_eq!(
        role_at("\"p\"", 1),
        Some(Role::PortRef {
            parent: Some(r.clone()),
            child: "a".into(),
            name: "p".into()
        })
    );
    assert_eq!(
        role_at("x.y", 2),
        Some(Role::Member {
            scope: Some(r.clone()),
            decl: TypeDeclKind::Parameter,
            fields: strings(&["x", "y"])
        })
    );
    assert_eq!(
        role_at("-> b", 3),
        Some(Role::StateRef {
            parent: Some(r.clone()),
            name: "b".into(),
            via: Via::Target
        })
    );
    assert_eq!(
        role_at("lib", 0),
        Some(Role::LinkTarget {
            link: strings(&["r", "b"]),
            machine: "lib".into()
        })
    );
    assert_eq!(
        role_at("port q", 5),
        Some(Role::LinkPort {
            link: strings(&["r", "b"]),
            machine: Some("lib".into()),
            name: "q".into()
        })
    );
    // The `where` of child b is in the parent's scope.
    assert_eq!(
        role_at("where parameter.x", 16),
        Some(Role::Member {
            scope: Some(r),
            decl: TypeDeclKind::Parameter,
            fields: strings(&["x"])
        })
    );
    assert_eq!(role_at("child", 1), Some(Role::Builtin("child")));
}

#[test]
fn uses_resolve_to_their_definitions_and_unknown_names_to_nothing() {
    let text = "r {\n  port ok child(\"a\").port(\"p\") and parameter.x.y\n  port no child(\"zz\").port(\"p\") or child(\"a\").port(\"nope\") or parameter.x.w\n  parameterType { { float y; } x; }\n  --> a { port p true -> b }\n  b { port q true -> missing }\n}\n";
    let model = build(text);
    let resolved =
        |needle: &str, delta: usize| at(&model, text, needle, delta).map(|o| o.resolved.clone());
    assert_eq!(
        resolved("\"a\").port(\"p\") and", 1),
        Some(Resolved::Local(Def::State(strings(&["r", "a"]))))
    );
    assert_eq!(
        resolved("\"p\") and", 1),
        Some(Resolved::Local(Def::Port {
            state: strings(&["r", "a"]),
            name: "p".into()
        }))
    );
    let field = Resolved::Local(Def::Field {
        state: strings(&["r"]),
        decl: TypeDeclKind::Parameter,
        fields: strings(&["x", "y"]),
    });
    assert_eq!(resolved("x.y", 2), Some(field.clone()));
    // The use and the declaration resolve to the same definition.
    assert_eq!(resolved("float y", 6), Some(field));
    assert_eq!(
        resolved("-> b", 3),
        Some(Resolved::Local(Def::State(strings(&["r", "b"]))))
    );
    assert_eq!(resolved("\"zz\"", 1), Some(Resolved::Unresolved));
    assert_eq!(resolved("\"nope\"", 1), Some(Resolved::Unresolved));
    assert_eq!(resolved("x.w", 2), Some(Resolved::Unresolved));
    assert_eq!(resolved("missing", 0), Some(Resolved::Unresolved));
    let Some(span) = model.declaration(&Def::Port {
        state: strings(&["r", "b"]),
        name: "q".into(),
    }) else {
        panic!("port q has a declaration");
    };
    assert_eq!(&text[span.range()], "q");
}

#[test]
fn member_paths_carry_their_static_types() {
    let text = "r {\n  port ok parameter.pose[2].x > 0 and child(\"a\").result.n == 1\n  parameterType { []{ float x; } pose; }\n  --> a { port p true resultType { int n; } }\n}\n";
    let model = build(text);
    let ty = |needle: &str, delta: usize| {
        at(&model, text, needle, delta).and_then(|o| model.ty(o).cloned())
    };
    assert_eq!(ty(".x >", 1), Some(Ty::Float));
    assert_eq!(
        ty("pose[", 0).map(|t| t.display()),
        Some("[]{ float x; }".to_string())
    );
    assert_eq!(ty(".n ==", 1), Some(Ty::Int));
    assert_eq!(
        at(&model, text, ".n ==", 1).map(|o| o.resolved.clone()),
        Some(Resolved::Local(Def::Field {
            state: strings(&["r", "a"]),
            decl: TypeDeclKind::Result,
            fields: strings(&["n"]),
        }))
    );
}

#[test]
fn child_result_paths_through_members_indexes_and_parens() {
    let text = "r {\n  port ok (child(\"a\").result).p[2].q > 1\n  --> a { port p true }\n  b {} where { v: child(\"a\").result; }\n}\n";
    let model = build(text);
    let role_at =
        |needle: &str, delta: usize| at(&model, text, needle, delta).map(|o| o.role.clone());
    let r = Some(strings(&["r"]));
    let child_result = |fields: &[&str]| Role::ChildResult {
        parent: r.clone(),
        child: "a".into(),
        fields: strings(fields),
    };
    assert_eq!(role_at("result)", 1), Some(child_result(&[])));
    assert_eq!(role_at(".p[", 1), Some(child_result(&["p"])));
    assert_eq!(role_at(".q", 1), Some(child_result(&["p", "q"])));
    // In the `where` of b: the parent's scope, like every `child()` there.
    assert_eq!(role_at("result;", 2), Some(child_result(&[])));
    // `.port` after `child()` stays a builtin, not a result path.
    let text = "r {\n  port ok child(\"a\").port(\"p\")\n  --> a { port p true }\n}\n";
    let model = build(text);
    assert_eq!(
        at(&model, text, ".port", 2).map(|o| o.role.clone()),
        Some(Role::Builtin("port"))
    );
}

#[test]
fn scopes_follow_the_cursor_and_a_where_belongs_to_the_parent() {
    let text = "r {\n  parameterType { int k; }\n  --> a {\n    port p parameter.j > 0\n    parameterType { int j; }\n  } where { j: parameter.k; }\n}\n";
    let model = build(text);
    let offset = |needle: &str| text.find(needle).expect("needle") as u32;
    assert_eq!(
        model.scope_path_at(offset("parameter.j")),
        Some(&strings(&["r", "a"])[..])
    );
    assert_eq!(
        model.scope_path_at(offset("parameter.k")),
        Some(&strings(&["r"])[..])
    );
    let Some(scope) = model.scope_at(offset("parameter.j")) else {
        panic!("a scope inside a");
    };
    assert_eq!(scope.parameter.field("j"), Some(&Ty::Int));
    let Some(root) = model.scope(&strings(&["r"])) else {
        panic!("the root's scope");
    };
    assert_eq!(root.children.len(), 1);
    assert_eq!(
        root.child("a").and_then(|c| c.ports.clone()),
        Some(strings(&["p"]).to_vec())
    );
}

struct OneMachine(MachineInterface);

impl Machines for OneMachine {
    fn interface(&self, target: &str) -> Option<&MachineInterface> {
        (target == self.0.name).then_some(&self.0)
    }
}

#[test]
fn linked_machines_resolve_through_their_interfaces() {
    let lib = OneMachine(MachineInterface {
        name: "lib".into(),
        ports: strings(&["done"]).to_vec(),
        parameter: Ty::empty(),
        result: Ty::Struct(vec![("weight".into(), Ty::Float)]),
        origin: Origin::Library {
            path: PathBuf::from("/lib/lib.json"),
            bundle: None,
        },
    });
    let text = "r {\n  port ok child(\"w\").port(\"done\") and child(\"w\").result.weight > 1 or child(\"w\").port(\"gone\")\n  --> w <- lib { port done -> w }\n}\n";
    let parse = lf_syntax::parse(text);
    let links = vec![(
        "lib".to_string(),
        LinkTarget::Library {
            path: PathBuf::from("/lib/lib.json"),
            bundle: None,
        },
    )];
    let model = FileModel::build(&parse.file, text, &lib, links);
    let resolved =
        |needle: &str, delta: usize| at(&model, text, needle, delta).map(|o| o.resolved.clone());
    let port = Some(Resolved::Linked {
        machine: "lib".into(),
        part: Part::Port("done".into()),
    });
    assert_eq!(resolved("\"done\")", 1), port);
    assert_eq!(resolved("port done ->", 5), port);
    assert_eq!(resolved("\"gone\"", 1), Some(Resolved::Unresolved));
    assert_eq!(
        resolved(".weight", 1),
        Some(Resolved::Linked {
            machine: "lib".into(),
            part: Part::Result(strings(&["weight"]))
        })
    );
    assert_eq!(
        at(&model, text, ".weight", 1).and_then(|o| model.ty(o).cloned()),
        Some(Ty::Float)
    );
    assert!(matches!(
        model.link("lib"),
        Some(LinkTarget::Library { .. })
    ));
}

#[test]
fn a_deferred_model_builds_the_same_occurrences_on_first_use() {
    let lib = OneMachine(MachineInterface {
        name: "lib".into(),
        ports: strings(&["done"]).to_vec(),
        parameter: Ty::Struct(vec![("n".into(), Ty::Int)]),
        result: Ty::Struct(vec![("weight".into(), Ty::Float)]),
        origin: Origin::Library {
            path: PathBuf::from("/lib/lib.json"),
            bundle: None,
        },
    });
    let text = "r {\n  parameterType { int k; }\n  port ok child(\"w\").port(\"done\") and child(\"w\").result.weight > parameter.k -> a\n  --> w <- lib { port done -> a } where { n: 1 }\n  a {\n    action @{ local g = child(\"b\") }@\n    b { port x true }\n  }\n}\n";
    let parse = Arc::new(lf_syntax::parse(text));
    let eager = FileModel::build(&parse.file, text, &lib, Vec::new());
    let deferred = FileModel::build_deferred(parse.clone(), text.into(), &lib, Vec::new());
    assert_eq!(deferred.states().len(), eager.states().len());
    assert_eq!(deferred.scripts().len(), 1);
    assert!(
        deferred.occurrences.get().is_none(),
        "nothing built before the first read"
    );
    assert_eq!(deferred.occurrences(), eager.occurrences());
    // The link resolved through the machine the analysis saw, not a guess.
    assert!(deferred.occurrences().iter().any(|o| o.resolved
        == Resolved::Linked {
            machine: "lib".into(),
            part: Part::Parameter(strings(&["n"])),
        }));
    // A one-shot check's model has scopes but no occurrences.
    let check = FileModel::build_for(&parse.file, text, &lib, Vec::new(), Audience::Check);
    assert!(check.occurrences().is_empty());
    assert_eq!(check.states().len(), eager.states().len());
    assert!(check.scope(&strings(&["r"])).is_some());
    // ... and the references the name rules check, resolved.
    let span = |needle: &str, delta: usize, len: usize| {
        let start = (text.find(needle).expect("needle") + delta) as u32;
        Span::new(start, start + len as u32)
    };
    for model in [&check, &deferred, &eager] {
        // The root has no siblings; `w`'s port leads to its sibling `a`.
        assert_eq!(
            model.resolution(span("-> a\n", 3, 1)),
            Some(&Resolved::Unresolved)
        );
        assert_eq!(
            model.resolution(span("done -> a", 8, 1)),
            Some(&Resolved::Local(Def::State(strings(&["r", "a"]))))
        );
        assert_eq!(
            model.resolution(span("\"done\")", 1, 4)),
            Some(&Resolved::Linked {
                machine: "lib".into(),
                part: Part::Port("done".into()),
            })
        );
    }
    // A script's `child("b")` is the Lua checks' (LF31xx): only the editor's model has it.
    let script_child = span("\"b\")", 1, 1);
    assert_eq!(check.resolution(script_child), None);
    assert_eq!(
        eager.resolution(script_child),
        Some(&Resolved::Local(Def::State(strings(&["r", "a", "b"]))))
    );
}

#[test]
fn a_dynamic_link_result_resolves_into_the_interface_type() {
    let text = "r {\n  port ok child(\"d\").result.v > 0\n  parameterType { { port done resultType { int v; } } target; }\n  --> d <- parameter.target { port done -> d }\n}\n";
    let model = build(text);
    let Some(Resolved::InterfaceResult { span }) =
        at(&model, text, ".v >", 1).map(|o| o.resolved.clone())
    else {
        panic!("the field of an interface's resultType");
    };
    assert_eq!(span.start as usize, text.find("v; }").expect("declaration"));
    assert_eq!(
        at(&model, text, ".v >", 1).and_then(|o| model.ty(o).cloned()),
        Some(Ty::Int)
    );
}

#[test]
fn an_edit_above_a_state_keeps_its_scripts_cached() {
    // The edit moves the state's children; what its script means does not change, so the
    // script's facts are the cached ones (the cache compared positions and missed before).
    let text = "r {\n  a {\n    entry @{ setResult({ ok = child(\"b\").result.v }) }@\n    b { resultType { int v; } }\n  }\n}\n";
    let edited = text.replace("r {\n", "r {\n  port p false\n");
    let facts = |text: &str| {
        let parse = lf_syntax::parse(text);
        let model = FileModel::build(&parse.file, text, &NoMachines, Vec::new());
        model.scripts()[0].facts.clone()
    };
    assert!(Arc::ptr_eq(&facts(text), &facts(&edited)));
}

#[test]
fn permute_puts_each_item_where_its_source_index_says() {
    // Every permutation of 5 items (cycles of every length, fixed points, the identity).
    let mut from: Vec<u32> = (0..5).collect();
    let mut seen = 0;
    loop {
        let mut items: Vec<String> = (0..5).map(|i| format!("item {i}")).collect();
        let expected: Vec<String> = from.iter().map(|&i| items[i as usize].clone()).collect();
        permute(&mut items, &from);
        assert_eq!(items, expected, "from {from:?}");
        seen += 1;
        // The next permutation in lexicographic order.
        let Some(i) = (0..4).rev().find(|&i| from[i] < from[i + 1]) else {
            break;
        };
        let j = (i + 1..5)
            .rev()
            .find(|&j| from[j] > from[i])
            .expect("a larger item");
        from.swap(i, j);
        from[i + 1..].reverse();
    }
    assert_eq!(seen, 120);
}

#[test]
fn occurrences_sort_by_position_stably_and_at_their_size() {
    let occurrence = |start: u32, name: &str| Occurrence {
        span: Span::new(start, start + 1),
        role: Role::LuaGlobal { name: name.into() },
        resolved: Resolved::Unresolved,
    };
    let mut list = Vec::with_capacity(64);
    list.extend([
        occurrence(9, "d"),
        occurrence(2, "a"),
        occurrence(5, "b"),
        occurrence(2, "a again"),
        occurrence(7, "c"),
    ]);
    let sorted = sort_by_position(list);
    let names: Vec<&str> = sorted
        .iter()
        .map(|o| match &o.role {
            Role::LuaGlobal { name } => &**name,
            _ => unreachable!(),
        })
        .collect();
    assert_eq!(names, ["a", "a again", "b", "c", "d"]);
    assert_eq!(sorted.capacity(), 5, "no room kept for 64");
}

/// An editor keeps every occurrence of every open file (600,000 in a 10 MB file): a guard on
/// their size, which names as `String` instead of `Box<str>` had taken from 112 to 144 bytes.
#[test]
fn an_occurrence_stays_small() {
    let (role, resolved) = (size_of::<Role>(), size_of::<Resolved>());
    println!("Role {role} B, Resolved {resolved} B");
    assert!(
        size_of::<Occurrence>() <= 112,
        "{} bytes",
        size_of::<Occurrence>()
    );
}
