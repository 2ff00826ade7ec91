//! `forage.Scenario`: a validated scenario and the TOML text it came from,
//! loaded and overridden with forage-scenario's own code, so every error is
//! the forage command's `FILE:LINE:COLUMN: FIELD: MESSAGE`.

use crate::scenario_error;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

/// A scenario: validated, with its TOML text (overrides applied) and the
/// file name its errors name.
#[pyclass(module = "forage", frozen)]
#[derive(Clone)]
pub struct Scenario {
    pub(crate) scenario: forage_core::Scenario,
    pub(crate) text: String,
    pub(crate) origin: String,
}

#[pymethods]
impl Scenario {
    /// A scenario shipped with forage (`forage list` names them).
    #[staticmethod]
    fn builtin(name: &str) -> PyResult<Scenario> {
        let Some(b) = forage_scenario::builtin(name) else {
            let names: Vec<&str> = forage_scenario::builtins().iter().map(|b| b.name).collect();
            return Err(scenario_error(format!(
                "{}: no built-in scenario of that name; built-ins: {}",
                forage_core::text::escape(name),
                names.join(", ")
            )));
        };
        let origin = format!("{}.toml", b.name);
        let scenario = forage_scenario::parse_str(b.text, &origin).map_err(scenario_error)?;
        Ok(Scenario {
            scenario,
            text: b.text.to_string(),
            origin,
        })
    }

    /// A scenario file; errors name it as given, like `forage run PATH`.
    #[staticmethod]
    fn load(path: std::path::PathBuf) -> PyResult<Scenario> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(&path)
            .map_err(|e| scenario_error(format!("{origin}:1:1: cannot read the scenario file: {e}")))?;
        let scenario = forage_scenario::parse_str(&text, &origin).map_err(scenario_error)?;
        Ok(Scenario {
            scenario,
            text,
            origin,
        })
    }

    /// A scenario from TOML text; `name` is the file name errors give.
    #[staticmethod]
    #[pyo3(signature = (text, name = "scenario.toml"))]
    fn from_toml(text: String, name: &str) -> PyResult<Scenario> {
        let scenario = forage_scenario::parse_str(&text, name).map_err(scenario_error)?;
        Ok(Scenario {
            scenario,
            text,
            origin: name.to_string(),
        })
    }

    /// A copy with fields set, e.g. `{"robots.count": 8, "allocation.claims":
    /// "none"}`: the paths and checks of `forage run --set`.
    fn with_overrides(&self, overrides: &Bound<'_, PyDict>) -> PyResult<Scenario> {
        let mut pairs = Vec::with_capacity(overrides.len());
        for (k, v) in overrides.iter() {
            let path: String = k.extract().map_err(|_| {
                PyTypeError::new_err(format!("override keys are field paths (str), got {k:?}"))
            })?;
            let value =
                to_toml(&v).map_err(|why| PyTypeError::new_err(format!("override `{path}`: {why}")))?;
            pairs.push((path, value));
        }
        let (scenario, text) = forage_scenario::parse_with_overrides(&self.text, &self.origin, &pairs)
            .map_err(scenario_error)?;
        Ok(Scenario {
            scenario,
            text,
            origin: self.origin.clone(),
        })
    }

    /// The scenario as TOML (the file's text with the overrides written in).
    fn to_toml(&self) -> String {
        self.text.clone()
    }

    #[getter]
    fn name(&self) -> String {
        self.scenario.name.clone()
    }

    #[getter]
    fn seed(&self) -> u64 {
        self.scenario.seed
    }

    /// The file name errors give (a path, or NAME.toml for a built-in).
    #[getter]
    fn origin(&self) -> String {
        self.origin.clone()
    }

    /// Puck kinds, in id order.
    #[getter]
    fn kinds(&self) -> Vec<String> {
        self.scenario.kinds.iter().map(|k| k.name.clone()).collect()
    }

    /// `allocation.strategy`.
    #[getter]
    fn strategy(&self) -> &'static str {
        self.scenario.allocation.strategy.name()
    }

    /// What a function given "a scenario" makes of `obj` (a Scenario, a
    /// path or a built-in's name); for the Python half.
    #[staticmethod]
    fn _resolve(obj: &Bound<'_, PyAny>) -> PyResult<Scenario> {
        Scenario::resolve(obj)
    }

    /// Pickled as its TOML text and file name (read back with
    /// `Scenario.from_toml`), so it goes to multiprocessing, joblib or Ray.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String, String))> {
        let rebuild = py.import("forage")?.getattr("_scenario_from_pickle")?;
        Ok((rebuild, (self.text.clone(), self.origin.clone())))
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<Scenario>()
            .is_ok_and(|o| o.get().text == self.text && o.get().origin == self.origin)
    }

    fn __hash__(&self) -> u64 {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        (&self.text, &self.origin).hash(&mut h);
        h.finish()
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario({:?}, robots={}, strategy={:?})",
            self.scenario.name,
            self.scenario.robots.count,
            self.scenario.allocation.strategy.name()
        )
    }
}

impl Scenario {
    /// What a function given "a scenario" was given: a `Scenario`, or (as
    /// on the forage command line) a scenario file's path or a built-in's
    /// name, as `str` or `os.PathLike`.
    pub fn resolve(obj: &Bound<'_, PyAny>) -> PyResult<Scenario> {
        if let Ok(sc) = obj.cast::<Scenario>() {
            return Ok(sc.get().clone());
        }
        let os = obj.py().import("os")?;
        let text: String = match os.call_method1("fspath", (obj,)) {
            Ok(p) => p
                .extract()
                .map_err(|_| PyTypeError::new_err("a scenario path must be text (str), not bytes"))?,
            Err(_) => {
                let ty = obj
                    .get_type()
                    .name()
                    .map_or_else(|_| "?".to_string(), |n| n.to_string());
                return Err(PyTypeError::new_err(format!(
                    "expected a forage.Scenario, a scenario file's path or a built-in scenario's name, got {ty}"
                )));
            }
        };
        // As `forage run NAME_OR_PATH` reads it: a file if one is there,
        // else a built-in, else the command's error.
        let (scenario, source) = forage_scenario::load(&text).map_err(scenario_error)?;
        let origin = if std::path::Path::new(&text).exists() {
            text
        } else {
            format!("{}.toml", scenario.name)
        };
        Ok(Scenario {
            scenario,
            text: source,
            origin,
        })
    }
}

/// The largest seed: seeds are unsigned 64-bit integers.
pub const SEED_RANGE: &str = "0..=18446744073709551615 (0 to 2**64 - 1)";

/// A seed from Python: an int in 0..=2^64-1 (a bool or a float is refused:
/// a seed is a whole number, and `True` is no seed).
pub fn seed(obj: &Bound<'_, PyAny>) -> PyResult<u64> {
    if obj.is_instance_of::<PyBool>() || !obj.is_instance_of::<PyInt>() {
        // numpy integers and other objects with __index__ are ints too.
        let index = obj.py().import("operator")?.call_method1("index", (obj,));
        match index {
            Ok(i) if !obj.is_instance_of::<PyBool>() => return seed(&i),
            _ => {
                let ty = obj
                    .get_type()
                    .name()
                    .map_or_else(|_| "?".to_string(), |n| n.to_string());
                return Err(PyTypeError::new_err(format!(
                    "a seed is an int in {SEED_RANGE}, got {ty} {}",
                    obj.repr().map_or_else(|_| "?".to_string(), |r| r.to_string())
                )));
            }
        }
    }
    obj.extract::<u64>().map_err(|_| {
        PyValueError::new_err(format!(
            "a seed is an int in {SEED_RANGE}, got {}",
            obj.repr().map_or_else(|_| "?".to_string(), |r| r.to_string())
        ))
    })
}

/// The built-in scenarios' names, in `forage list` order.
#[pyfunction]
pub fn builtins() -> Vec<&'static str> {
    forage_scenario::builtins().iter().map(|b| b.name).collect()
}

/// A Python value as the TOML value `--set FIELD=VALUE` would read.
pub(crate) fn to_toml(v: &Bound<'_, PyAny>) -> Result<toml::Value, String> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(
            v.extract::<bool>().map_err(|e| e.to_string())?,
        ));
    }
    if v.is_instance_of::<PyInt>() {
        let i: i64 = v
            .extract()
            .map_err(|_| format!("{v} does not fit a TOML integer (64-bit)"))?;
        return Ok(toml::Value::Integer(i));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract::<f64>().map_err(|e| e.to_string())?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(
            v.extract::<String>().map_err(|e| e.to_string())?,
        ));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items: Vec<toml::Value> = v
            .try_iter()
            .map_err(|e| e.to_string())?
            .map(|x| x.map_err(|e| e.to_string()).and_then(|x| to_toml(&x)))
            .collect::<Result<_, _>>()?;
        return Ok(toml::Value::Array(items));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, x) in d.iter() {
            let k: String = k.extract().map_err(|_| "table keys must be str".to_string())?;
            t.insert(k, to_toml(&x)?);
        }
        return Ok(toml::Value::Table(t));
    }
    let ty = v
        .get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into());
    Err(format!(
        "a value of type {ty} has no TOML form; use bool, int, float, str, list or dict"
    ))
}
