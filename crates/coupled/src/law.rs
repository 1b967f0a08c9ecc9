//! The choice of tyre law, on its own so the configuration can name it without reaching the
//! coupled solver.

use serde::{Deserialize, Serialize};

/// The tyre law (`coupled.contact`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactLaw {
    /// P = max(0, k delta + c delta'): the wheel lifts off instead of pulling.
    #[default]
    Unilateral,
    /// P = k delta + c delta', negative values included (linear-contact studies).
    Linear,
}
