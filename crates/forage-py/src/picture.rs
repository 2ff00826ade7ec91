//! Pictures of a simulation for Python: the arena as SVG, PNG or an RGB
//! array (forage-view's drawing, the images of `forage snapshot`), and the
//! replay viewer page (`forage.html`, a notebook's `_repr_html_`).

use forage_view::draw::{self, Scene};
use forage_view::replay::{self, Replay};
use numpy::{IntoPyArray, PyArrayMethods};
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyString};

/// The widths an image may have (as `forage snapshot --width`).
const WIDTHS: std::ops::RangeInclusive<u32> = 64..=8192;

/// The scene of `sim` now (no trails: they need the frames before).
pub fn scene_of(sim: &forage_core::Simulation, caption: bool) -> Scene {
    let mut scene = draw::scene(&replay::header_of(sim), &replay::frame_of(sim), &[]);
    if !caption {
        scene.caption = None;
    }
    scene
}

/// The image's title: the scenario, the seed, the time, the deliveries.
pub fn title_of(sim: &forage_core::Simulation) -> String {
    let sc = sim.scenario();
    format!(
        "{} (seed {}) at t = {} s",
        sc.name,
        sc.seed,
        forage_core::time::format(sim.time(), sc.dt)
    )
}

fn check_width(width: u32) -> PyResult<()> {
    if WIDTHS.contains(&width) {
        return Ok(());
    }
    Err(PyValueError::new_err(format!(
        "width must be between {} and {} pixels, got {width}",
        WIDTHS.start(),
        WIDTHS.end()
    )))
}

/// `target` "svg" -> the SVG text, "png" -> PNG bytes, a path ending in
/// .svg or .png -> that file written (None returned).
pub fn snapshot<'py>(
    py: Python<'py>,
    scene: &Scene,
    title: &str,
    target: &Bound<'py, PyAny>,
    width: u32,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    check_width(width)?;
    let named: Option<String> = target
        .cast::<PyString>()
        .ok()
        .map(|s| s.to_string())
        .filter(|s| s == "svg" || s == "png");
    let svg = || draw::to_svg(scene, width, title);
    let png = || draw::to_png(scene, width).map_err(PyRuntimeError::new_err);
    if let Some(format) = named {
        return Ok(Some(if format == "svg" {
            PyString::new(py, &svg()).into_any()
        } else {
            PyBytes::new(py, &png()?).into_any()
        }));
    }
    let path: std::path::PathBuf = py
        .import("os")?
        .call_method1("fspath", (target,))
        .and_then(|p| p.extract())
        .map_err(|_| {
            PyTypeError::new_err("snapshot() takes \"svg\", \"png\" or a path ending in .svg or .png")
        })?;
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    let bytes = match ext.as_str() {
        "svg" => svg().into_bytes(),
        "png" => png()?,
        _ => {
            return Err(PyValueError::new_err(format!(
                "{}: a snapshot is written as .svg or .png (a GIF: sim.record(), then forage.cli([\"snapshot\", REPLAY, \"--gif\", ...]))",
                path.display()
            )))
        }
    };
    forage_scenario::output::write(&path, &bytes).map_err(|e| PyOSError::new_err(e.to_string()))?;
    Ok(None)
}

/// The scene as an (H, W, 3) uint8 numpy array.
pub fn rgb_array<'py>(py: Python<'py>, scene: &Scene, width: u32) -> PyResult<Bound<'py, PyAny>> {
    check_width(width)?;
    let pm = draw::to_pixmap(scene, width).map_err(PyRuntimeError::new_err)?;
    let (w, h) = (pm.width() as usize, pm.height() as usize);
    // The background is opaque, so dropping alpha loses nothing.
    let rgb: Vec<u8> = draw::rgba(&pm)
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect();
    Ok(rgb.into_pyarray(py).reshape([h, w, 3])?.into_any())
}

/// A page inside an iframe (its script must not share the notebook's).
pub fn iframe(page: &str) -> String {
    let escaped = page.replace('&', "&amp;").replace('"', "&quot;");
    format!(
        "<iframe srcdoc=\"{escaped}\" style=\"width: 100%; height: 640px; border: 0\" sandbox=\"allow-scripts\"></iframe>"
    )
}

/// `forage.html(replay, path=None, title=None)`: the self-contained viewer
/// page of a replay (`forage run --html`'s page). `replay` is the bytes
/// of a replay file, its path, or a recording Simulation. With `path`
/// writes the page there and returns None; else returns the page.
#[pyfunction]
#[pyo3(signature = (replay, path = None, title = None))]
pub fn html(
    py: Python<'_>,
    replay: &Bound<'_, PyAny>,
    path: Option<std::path::PathBuf>,
    title: Option<String>,
) -> PyResult<Option<String>> {
    let (bytes, name) = if let Ok(b) = replay.cast::<PyBytes>() {
        (b.as_bytes().to_vec(), "replay".to_string())
    } else if let Ok(sim) = replay.cast::<crate::simulation::Simulation>() {
        (
            sim.call_method0("replay")?.extract::<Vec<u8>>()?,
            "replay".to_string(),
        )
    } else {
        let p: std::path::PathBuf = py
            .import("os")?
            .call_method1("fspath", (replay,))
            .and_then(|p| p.extract())
            .map_err(|_| {
                PyTypeError::new_err(
                    "html() takes a replay's bytes, a replay file's path or a recording Simulation",
                )
            })?;
        let bytes = std::fs::read(&p).map_err(|e| PyOSError::new_err(format!("{}: {e}", p.display())))?;
        (bytes, p.display().to_string())
    };
    // Checked as `forage view` checks it: a damaged replay makes no page.
    let r = Replay::from_bytes(bytes, &name).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let title = title.unwrap_or_else(|| format!("{} (seed {})", r.header.scenario, r.header.seed));
    let page = forage_view::html::replay_page(r.bytes(), &title);
    match path {
        Some(p) => {
            forage_scenario::output::write(&p, page.as_bytes())
                .map_err(|e| PyOSError::new_err(e.to_string()))?;
            Ok(None)
        }
        None => Ok(Some(page)),
    }
}
