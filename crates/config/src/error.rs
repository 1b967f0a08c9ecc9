use std::path::PathBuf;

use thiserror::Error;

/// A configuration that cannot be used. Every variant names the key, the value and what is
/// allowed; the CLI maps all of them to exit code 2 before anything is written.
#[derive(Debug, Error)]
pub enum ConfigError {
    #[error("cannot read {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error("{path}: {message}")]
    Parse { path: PathBuf, message: String },
    #[error("{path}: `{key}` = {value}: {allowed}")]
    Invalid { path: PathBuf, key: String, value: String, allowed: String },
}
