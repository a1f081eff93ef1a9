//! `detumble._detumble`: the compiled part of the `detumble` Python package.
//!
//! Thin adapters from Python objects to the Rust crates and back; every number comes from
//! `detumble-core`, every file format and validation from `detumble-io`, every picture from
//! `detumble-viz`. The Python side (`python/detumble/__init__.py`) adds the `Scenario` mapping
//! and the `Result` class around what this module returns.
//!
//! - [`model`]: `Model.from_urdf`, `Model.inspect` (the JSON of `detumble inspect`, matrices
//!   as 2-D numpy arrays).
//! - [`scenario`]: `load_scenario`, the scenario document and its dotted-path edits.
//! - [`run`]: `run` (the loop of `detumble run` with the GIL released, into a claimed output
//!   directory, the CSV files then read back, or with the rows kept in memory), the rows as
//!   numpy columns.
//! - [`sweep`]: `sweep` (the campaign of `detumble sweep` with the GIL released), the results
//!   table as numpy columns.
//! - [`controller`]: a Python callable as a [`detumble_core::control::Controller`].
//! - [`convert`]: JSON/TOML values to Python and back, with the error messages that name keys.
#![forbid(unsafe_code)]

mod controller;
mod convert;
mod errors;
mod model;
mod run;
mod scenario;
mod sweep;

use pyo3::prelude::*;

/// The compiled part of the `detumble` package (use `import detumble`).
#[pymodule]
fn _detumble(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<model::Model>()?;
    m.add_class::<scenario::RawScenario>()?;
    m.add_function(wrap_pyfunction!(scenario::load_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::read_results, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add(
        "BUILTIN_CONTROLLERS",
        ["hybrid", "pid", "impedance", "none", "joint_hold"],
    )?;
    Ok(())
}
