//! What a compiled machine offers to the states that link it (spec §4.4).

use crate::model::{Root, Type};

/// A machine's interface: its root's port names, parameterType and resultType.
#[derive(Clone, PartialEq, Debug)]
pub struct Interface {
    /// Root port names in priority order.
    pub ports: Vec<String>,
    pub parameter_type: Type,
    pub result_type: Type,
    /// For a root link (`{"link": …}` at the top), the machine it links: its interface is that
    /// machine's, so callers follow this name; `ports` is then empty and both types are the
    /// empty struct.
    pub link: Option<String>,
}

impl Interface {
    pub fn of(root: &Root) -> Interface {
        match root.state() {
            Some(state) => {
                let mut ports: Vec<_> = state.ports.iter().collect();
                ports.sort_by_key(|port| port.priority);
                Interface {
                    ports: ports.into_iter().map(|port| port.name.clone()).collect(),
                    parameter_type: state.parameter_type.clone(),
                    result_type: state.result_type.clone(),
                    link: None,
                }
            }
            None => Interface {
                ports: Vec::new(),
                parameter_type: Type::empty(),
                result_type: Type::empty(),
                link: root.link_target().map(str::to_string),
            },
        }
    }

    /// Whether this interface only points at another machine.
    pub fn is_link(&self) -> bool {
        self.link.is_some()
    }
}
