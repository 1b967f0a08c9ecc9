//! A stage of the paper's DAG whose physics has not landed yet. It is part of the plan, so
//! `status` and `run` show it, and running it fails plainly; it never writes placeholders.

use serde_json::Value;

use crate::config::Plan;
use crate::pipeline::{Ctx, Output, Stage, StageError};

pub struct Declared {
    pub id: &'static str,
    pub deps: &'static [&'static str],
}

impl Stage<Plan> for Declared {
    fn id(&self) -> &'static str {
        self.id
    }
    fn deps(&self) -> &'static [&'static str] {
        self.deps
    }
    fn code(&self) -> String {
        String::new()
    }
    fn params(&self, _: &Plan) -> Value {
        Value::Null
    }
    fn implemented(&self) -> bool {
        false
    }
    fn run(&self, _: &Ctx<Plan>) -> Result<Vec<Output>, StageError> {
        Err(StageError::NotImplemented)
    }
}
