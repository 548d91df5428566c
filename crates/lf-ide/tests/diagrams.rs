//! The diagrams of the repository's examples and of Franka's own files (the shared corpus), as
//! snapshots of the Mermaid and DOT text. Links find their machines among the `.lf` files of
//! the same folder and of the folders given (a stand-in for lf-check's lookup, which `lfc graph`
//! and the language server use).

use lf_ide::diagram::{self, Format, LinkedMachines};
use std::{collections::HashMap, path::Path};

const REPO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
const RIDE: &str = "the_reference_platform/2_RIDE/statemachines/bundles/ride_tutorial/sources";

/// Root name → root port names of every `.lf` file in `folders`.
struct Folders(HashMap<String, Vec<String>>);

impl Folders {
    fn new(folders: &[&Path]) -> Folders {
        let mut machines = HashMap::new();
        for folder in folders {
            let entries =
                std::fs::read_dir(folder).unwrap_or_else(|e| panic!("{}: {e}", folder.display()));
            for entry in entries {
                let path = entry.expect("directory entry").path();
                if path.extension().is_some_and(|e| e == "lf") {
                    let text = std::fs::read_to_string(&path).expect("read a .lf file");
                    if let Some(root) = lf_syntax::parse(&text).file.root {
                        let ports = root.ports().iter().map(|p| p.name.text.clone()).collect();
                        machines.insert(root.name.text.clone(), ports);
                    }
                }
            }
        }
        Folders(machines)
    }
}

impl LinkedMachines for Folders {
    fn ports(&self, target: &str) -> Option<Vec<String>> {
        self.0.get(target).cloned()
    }
}

fn draw(file: &Path, links: &Folders, format: Format) -> String {
    let text = std::fs::read_to_string(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    let parse = lf_syntax::parse(&text);
    diagram::render(&parse.file, None, format, links).expect("a diagram")
}

#[test]
fn pick_and_place_shows_every_state_and_port() {
    let examples = Path::new(REPO).join("examples");
    let links = Folders::new(&[&examples.join("motion_lib/sources")]);
    let file = examples.join("pick_and_place/sources/pick_and_place.lf");
    let mermaid = draw(&file, &links, Format::Mermaid);
    // The root's ports, and `place`'s `error`, which nothing connects but the root's `Error` reads.
    for line in [
        "state \"Success\" as pick_and_place__port__Success",
        "state \"Error\" as pick_and_place__port__Error",
        "pick_and_place__place --> pick_and_place__port__Error : error",
        "pick_and_place__place --> pick_and_place__port__Success : success",
    ] {
        assert!(mermaid.contains(line), "{line}\n{mermaid}");
    }
    insta::assert_snapshot!("pick_and_place.mermaid", mermaid);
    insta::assert_snapshot!("pick_and_place.dot", draw(&file, &links, Format::Dot));
}

#[test]
fn franka_files_draw_the_ports_their_parents_read() {
    if lf_test_support::missing_corpus() {
        return;
    }
    // The library machines (fe_lib_*) are not in the corpus: links show the ports their bodies
    // connect and the ports their parent reads.
    let links = Folders::new(&[&lf_test_support::corpus(RIDE)]);
    for name in ["plug_in", "plug_in_vision", "plug_in_wrapper"] {
        let mermaid = draw(
            &lf_test_support::corpus(RIDE).join(format!("{name}.lf")),
            &links,
            Format::Mermaid,
        );
        insta::assert_snapshot!(format!("{name}.mermaid"), mermaid);
    }
}
