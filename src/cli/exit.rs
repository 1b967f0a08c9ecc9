//! Exit codes: an error that carries its code, and the two ways a command fails at its edge.

use std::path::Path;

use crate::plan::Plan;

/// An error that carries its exit code.
#[derive(Debug)]
pub struct Exit(pub i32);
impl std::fmt::Display for Exit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "exit {}", self.0)
    }
}
impl std::error::Error for Exit {}

/// Loads a plan; a bad configuration is exit code 2.
pub fn load_plan(path: &Path) -> anyhow::Result<Plan> {
    Plan::load(path).map_err(|e| anyhow::Error::new(Exit(2)).context(e.to_string()))
}

/// A usage error (bad arguments): exit code 2.
pub fn usage(msg: String) -> anyhow::Error {
    anyhow::Error::new(Exit(2)).context(msg)
}
