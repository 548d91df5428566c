//! What a state machine offers to the states that link it (spec §4.4): its root's ports,
//! parameterType and resultType, and where it was found.

use crate::services::Catalog;
use crate::ty::Ty;
use std::path::PathBuf;
use std::sync::Arc;

#[derive(Clone, PartialEq, Eq, Debug)]
pub struct MachineInterface {
    /// The root state's name (= the link target).
    pub name: String,
    pub ports: Vec<String>,
    pub parameter: Ty,
    pub result: Ty,
    pub origin: Origin,
}

#[derive(Clone, PartialEq, Eq, Debug)]
pub enum Origin {
    /// A `.lf` file of the workspace, in the bundle named `bundle`.
    Source {
        path: PathBuf,
        bundle: Option<String>,
    },
    /// Compiled JSON on the library path: a loose file, a bundle folder or a `.bundle` archive.
    Library {
        path: PathBuf,
        bundle: Option<String>,
    },
}

/// Looks up the interface of a link target as seen from one bundle.
pub trait Machines {
    fn interface(&self, target: &str) -> Option<&MachineInterface>;

    /// What the bundle's scripts know of services (RaceCom descriptors, worlds), if anything:
    /// the other part of a bundle's surroundings that a file's model resolves against.
    fn services(&self) -> Option<&Arc<Catalog>> {
        None
    }
}
