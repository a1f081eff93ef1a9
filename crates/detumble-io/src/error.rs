//! Input errors of every file Detumble reads. Each message is one line naming the file, the
//! element and the reason, so the CLI can print it as is and exit with code 2.

use detumble_core::ModelError;
use thiserror::Error;

/// A file could not be turned into a model or state.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum LoadError {
    /// The file could not be read.
    #[error("{file}: cannot read: {reason}")]
    Read {
        /// Path.
        file: String,
        /// OS error text.
        reason: String,
    },
    /// The file is not well-formed URDF (or not URDF at all).
    #[error("{file}: not a valid URDF: {reason}")]
    Urdf {
        /// Path.
        file: String,
        /// Parser message (first line).
        reason: String,
    },
    /// The link/joint structure is unusable.
    #[error("{file}: {element}: {reason}")]
    Structure {
        /// Path.
        file: String,
        /// `link 'x'` or `joint 'y'` or `robot`.
        element: String,
        /// Why.
        reason: String,
    },
    /// A body or joint is not physically valid.
    #[error("{file}: {source}")]
    Model {
        /// Path.
        file: String,
        /// What is wrong.
        #[source]
        source: ModelError,
    },
    /// A URDF element is misplaced, duplicated, incomplete or over a count limit. Found by the
    /// scan that runs before the URDF parser, so the line is known.
    #[error("{file}:{line}: {element}: {reason}")]
    Element {
        /// Path.
        file: String,
        /// 1-based line of the element's start tag.
        line: u64,
        /// `link 'x'`, `joint 'y' <origin>`, `robot`, or `<tag>` outside a named element.
        element: String,
        /// Why.
        reason: String,
    },
    /// An attribute of a URDF element is missing, malformed or out of range.
    #[error("{file}:{line}: {element}: attribute '{attribute}': {reason}")]
    Attribute {
        /// Path.
        file: String,
        /// 1-based line of the element's start tag.
        line: u64,
        /// `link 'x' <inertial><mass>`, `joint 'y'`, ...
        element: String,
        /// Attribute name.
        attribute: String,
        /// Why (quotes the offending value, shortened).
        reason: String,
    },
    /// An input is larger than its size limit; checked before it is parsed, so no input can
    /// exhaust the stack or the memory.
    #[error("{file}: larger than {limit}, the size limit for this input")]
    TooLarge {
        /// Path.
        file: String,
        /// The limit, human-readable (`4 MiB (4194304 bytes)`).
        limit: String,
    },
    /// A TOML/JSON syntax or schema error at a known place (`file:line:col`).
    #[error("{location}: {reason}")]
    Syntax {
        /// `file:line:col` or `file`.
        location: String,
        /// Parser message (names the key).
        reason: String,
    },
    /// A field of a JSON/TOML input is missing, malformed or out of range.
    #[error("{file}: field '{field}': {reason}")]
    Field {
        /// Path.
        file: String,
        /// Field name.
        field: String,
        /// Why.
        reason: String,
    },
}

/// First line of a possibly multi-line parser message, so errors stay one line.
pub(crate) fn first_line(s: &str) -> String {
    s.lines().next().unwrap_or("").trim().to_string()
}
