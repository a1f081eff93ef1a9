//! `detumble.Model`: a chaser read from URDF, and `Model.inspect`, the report of
//! `detumble inspect` for one state (same keys, values and conventions).

use crate::convert::{bad_key, json_to_py, py_to_json_numbers};
use crate::errors;
use detumble_core::ChaserModel;
use detumble_core::model::JointKind;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// The state fields of fixed length.
const FIXED: [(&str, usize); 7] = [
    ("R0", 3),
    ("quat_wxyz", 4),
    ("v0", 3),
    ("w0", 3),
    ("F_h", 6),
    ("F0", 3),
    ("N0", 3),
];

/// A chaser model: a base (the URDF's root link) carrying a serial arm of revolute and
/// prismatic joints, optionally with an end tip. SI units; the base frame is the root link's.
///
/// Build it with ``Model.from_urdf(path, tip=None)``.
#[pyclass(module = "detumble", frozen)]
pub struct Model {
    pub(crate) model: ChaserModel,
    file: String,
}

#[pymethods]
impl Model {
    /// Reads a chaser from a URDF file (root link = base). ``tip`` names the link that marks
    /// the end tip: with it, ``inspect`` adds the tip quantities (``J_b``, ``J_m``, ``J_star``,
    /// ``H_star``, ``c_star``, ``x_gh_dot``, ``tip_position``, ``tip_rotation``).
    ///
    /// Raises ``FileNotFoundError`` for a missing file and ``ValueError`` (naming the file,
    /// line, element and reason, as ``detumble inspect`` prints it) for a bad one.
    #[staticmethod]
    #[pyo3(signature = (path, tip=None))]
    fn from_urdf(py: Python<'_>, path: PathBuf, tip: Option<String>) -> PyResult<Self> {
        let file = path.display().to_string();
        let model = py
            .detach(|| detumble_io::urdf::load_chaser(&path, tip.as_deref()))
            .map_err(errors::load)?;
        Ok(Self { model, file })
    }

    /// Number of joints n (the length of ``q``, ``qd`` and ``tau``).
    #[getter]
    fn n_joints(&self) -> usize {
        self.model.n()
    }

    /// Joint names, base to tip (the order of ``q``, ``qd``, ``tau``).
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joints.iter().map(|j| j.name.clone()).collect()
    }

    /// Joint kinds, base to tip: ``"revolute"`` (q in rad, tau in N m) or ``"prismatic"``
    /// (q in m, tau in N).
    #[getter]
    fn joint_kinds(&self) -> Vec<&'static str> {
        self.model
            .joints
            .iter()
            .map(|j| match j.kind {
                JointKind::Revolute => "revolute",
                JointKind::Prismatic => "prismatic",
            })
            .collect()
    }

    /// Total mass of base and links, kg.
    #[getter]
    fn mass(&self) -> f64 {
        self.model.total_mass
    }

    /// The robot's name (URDF ``<robot name>``).
    #[getter]
    fn name(&self) -> &str {
        &self.model.name
    }

    /// The base link's name.
    #[getter]
    fn base_name(&self) -> &str {
        &self.model.base_name
    }

    /// The tip's name, or None without a tip.
    #[getter]
    fn tip(&self) -> Option<&str> {
        self.model.tip.as_ref().map(|t| t.name.as_str())
    }

    /// The file the model was read from.
    #[getter]
    fn path(&self) -> &str {
        &self.file
    }

    /// Every quantity of the paper's eqs. 1-8 for one state: the report of
    /// ``detumble inspect`` as a dict (same keys, values and conventions; matrices as 2-D
    /// float64 arrays, vectors as 1-D ones, nested ``fd`` and ``momentum`` dicts).
    ///
    /// ``state`` holds the state file's fields, SI units, inertial frame, SpaceDyn
    /// convention: ``R0`` (base CoM position, m), ``quat_wxyz`` (base attitude, unit
    /// quaternion w, x, y, z, base -> inertial), ``q`` (joint positions, rad or m), ``v0``
    /// (base CoM velocity, m/s), ``w0`` (base angular velocity, rad/s), ``qd`` (joint rates),
    /// and optionally ``tau`` (joint torques, N m or N), ``F_h`` (tip wrench [force; moment]
    /// at the tip point, N and N m), ``F0`` (force on the base at its CoM, N), ``N0`` (moment
    /// on the base, N m); absent or None means zero.
    ///
    /// Raises ``ValueError`` naming the key for an unknown or missing key, a wrong length or
    /// a non-finite or out-of-range value (the messages of ``detumble inspect``, with
    /// ``state`` as the file name).
    fn inspect<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let d = state
            .cast::<PyDict>()
            .map_err(|_| PyTypeError::new_err("state must be a dict"))?;
        let mut obj = serde_json::Map::new();
        for (k, v) in d.iter() {
            let key: String = k
                .extract()
                .map_err(|_| PyTypeError::new_err("state's keys must be strings"))?;
            let val = py_to_json_numbers(&v).map_err(|b| bad_key("state: ", &key, b))?;
            // serde's message for a fixed-size array of the wrong length names no field.
            if let (Some(a), Some((_, len))) =
                (val.as_array(), FIXED.iter().find(|(f, _)| *f == key))
            {
                if a.len() != *len {
                    return Err(errors::value(
                        "state",
                        format!("field '{key}': has {} entries, it must have {len}", a.len()),
                    ));
                }
            }
            // None means "absent" (the optional fields' default).
            if !val.is_null() {
                obj.insert(key, val);
            }
        }
        let text = serde_json::Value::Object(obj).to_string();
        let (s, loads) =
            detumble_io::inspect::parse_state(&text, "state", &self.model).map_err(errors::load)?;
        let report = detumble_io::inspect::report(&self.model, &s, &loads)
            .map_err(|e| errors::value("state", e))?;
        json_to_py(py, &report, true)
    }

    fn __repr__(&self) -> String {
        format!(
            "Model(name={:?}, n_joints={}, mass={} kg, tip={}, path={:?})",
            self.model.name,
            self.model.n(),
            self.model.total_mass,
            self.model
                .tip
                .as_ref()
                .map_or("None".into(), |t| format!("{:?}", t.name)),
            self.file
        )
    }
}
