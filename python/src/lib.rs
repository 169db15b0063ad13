//! `comply._comply`: the Python face of the comply library (re-exported by `comply/__init__.py`).
//!
//! Reports come back as the dicts `json.load` makes of the files the CLI writes (the library's
//! serde types, through `json.loads`), so a notebook and a shell script see the same keys and
//! numbers. Errors are `comply.BadInput` (the caller's to fix) or `comply.Error` (its base:
//! comply's own), with the library's one sentence naming the file, line and key. Sampling,
//! building, campaigns and batch queries run with the GIL released.

use comply::map::ResolutionMethod;
use comply::{Backend, BuildOptions, SampleOptions, SimOptions};
use numpy::ndarray::{Array1, Array2, ArrayView2, Axis};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray2};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};
use std::path::PathBuf;

create_exception!(
    comply,
    Error,
    PyException,
    "A comply call failed; the message is the library's sentence saying what and where."
);
create_exception!(
    comply,
    BadInput,
    Error,
    "The input is at fault (a task key, a file, an option): the message names the file, line and key."
);

/// A library error as the Python exception of its kind.
fn to_py(e: comply::Error) -> PyErr {
    if e.is_bad_input() {
        BadInput::new_err(e.to_string())
    } else {
        Error::new_err(e.to_string())
    }
}

/// `value` (a serde type) as the Python object `json.loads` makes of its JSON.
fn to_python<'py>(py: Python<'py>, value: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| Error::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// Issues each sentence as a `comply.ComplyWarning` (a `UserWarning`).
fn warn_all(py: Python<'_>, warnings: &[String]) -> PyResult<()> {
    if warnings.is_empty() {
        return Ok(());
    }
    let category = py.import("comply")?.getattr("ComplyWarning")?;
    let module = py.import("warnings")?;
    for w in warnings {
        module.call_method1("warn", (w.as_str(), &category, 2))?;
    }
    Ok(())
}

fn backend(name: &str) -> PyResult<Backend> {
    match name {
        "auto" => Ok(Backend::Auto),
        "gpu" => Ok(Backend::Gpu),
        "cpu" => Ok(Backend::Cpu),
        other => Err(BadInput::new_err(format!(
            "backend `{other}`: expected `auto`, `gpu` or `cpu`"
        ))),
    }
}

fn sampling(
    samples: Option<u64>,
    seed: Option<u32>,
    backend_name: &str,
) -> PyResult<SampleOptions> {
    Ok(SampleOptions {
        samples,
        seed,
        backend: backend(backend_name)?,
        ..Default::default()
    })
}

/// A validated task file.
#[pyclass(module = "comply", frozen)]
struct Task {
    task: comply::Task,
}

#[pymethods]
impl Task {
    /// Reads and validates the task file at `path`; mesh paths are relative to its folder.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Task> {
        let task = comply::Task::load(&path).map_err(to_py)?;
        warn_all(py, &task.warnings)?;
        Ok(Task { task })
    }

    /// Validates task-file text; mesh paths are relative to `base_dir`.
    #[staticmethod]
    #[pyo3(signature = (text, base_dir = PathBuf::from(".")))]
    fn from_toml(py: Python<'_>, text: &str, base_dir: PathBuf) -> PyResult<Task> {
        let task = comply::Task::from_toml(text, &base_dir).map_err(to_py)?;
        warn_all(py, &task.warnings)?;
        Ok(Task { task })
    }

    /// The task's `name`.
    #[getter]
    fn name(&self) -> &str {
        &self.task.name
    }

    /// The task's fingerprint: a map is matched to its task by it.
    #[getter]
    fn fingerprint(&self) -> &str {
        &self.task.fingerprint
    }

    /// The task file (for text, `base_dir/<task text>`).
    #[getter]
    fn file(&self) -> PathBuf {
        self.task.file.clone()
    }

    /// Samples the task; returns the report `comply sample --report` writes, as a dict.
    #[pyo3(signature = (samples = None, seed = None, backend = "auto"))]
    fn sample<'py>(
        &self,
        py: Python<'py>,
        samples: Option<u64>,
        seed: Option<u32>,
        backend: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let options = sampling(samples, seed, backend)?;
        let run = py
            .detach(|| comply::sample(&self.task, &options))
            .map_err(to_py)?;
        warn_all(py, &run.warnings)?;
        to_python(py, &run.report)
    }

    /// Samples, solves and builds the compliance map; its build report is `Map.report`.
    /// `rollouts`: closed-loop rollouts per state and action (default: the task's
    /// `build.rollouts`); `rollout_states`: the most model states they explore (default: the
    /// task's `build.rollout_states`).
    #[pyo3(signature = (samples = None, seed = None, backend = "auto", cell = None, margin = None, rollouts = None, rollout_states = None))]
    #[allow(
        clippy::too_many_arguments,
        reason = "keyword arguments of one Python call"
    )]
    fn build(
        &self,
        py: Python<'_>,
        samples: Option<u64>,
        seed: Option<u32>,
        backend: &str,
        cell: Option<f64>,
        margin: Option<f64>,
        rollouts: Option<usize>,
        rollout_states: Option<usize>,
    ) -> PyResult<Map> {
        let defaults = BuildOptions::default();
        let options = BuildOptions {
            sampling: sampling(samples, seed, backend)?,
            cell,
            margin: margin.unwrap_or(defaults.margin),
            rollouts,
            rollout_states,
            ..defaults
        };
        let built = py
            .detach(|| comply::build(&self.task, &options))
            .map_err(to_py)?;
        warn_all(py, &built.warnings)?;
        let report =
            serde_json::to_string(&built.report).map_err(|e| Error::new_err(e.to_string()))?;
        Ok(Map {
            map: built.map,
            report: Some(report),
        })
    }

    /// Runs `trials` closed-loop trials under `map`, or without one the `baseline` (`"push"`,
    /// the nominal motion, `"spiral"`, the spiral search, or `"tilt"`, the tilt insertion) on
    /// the same seeds, at the task's friction or at `friction` (a map built at one μ checked
    /// at another); returns the campaign report (`comply simulate --report`) as a dict.
    #[pyo3(signature = (map = None, trials = 100, seed = None, baseline = "push", friction = None))]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        map: Option<PyRef<'py, Map>>,
        trials: u64,
        seed: Option<u32>,
        baseline: &str,
        friction: Option<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let baseline = comply::sim::Baseline::parse(baseline).ok_or_else(|| {
            to_py(comply::Error::bad_input(format!(
                "baseline `{baseline}`: must be `push`, `spiral` or `tilt`"
            )))
        })?;
        let options = SimOptions {
            trials,
            seed,
            baseline,
            friction,
        };
        let map = map.as_deref().map(|m| &m.map);
        let report = py
            .detach(|| comply::simulate(&self.task, map, &options))
            .map_err(to_py)?;
        to_python(py, &report)
    }

    /// The `top` most frequent states of `report` (a dict from `sample`, `Map.report`, or
    /// `json.load` of a report file of this task) drawn on the parts, each at its first
    /// representative touch with its principal contacts highlighted: the image's bytes
    /// (`format` `"png"` or `"svg"`), as `comply plot --states` writes them.
    #[pyo3(signature = (report, top = 12, format = "png"))]
    fn draw_states<'py>(
        &self,
        py: Python<'py>,
        report: &Bound<'py, PyAny>,
        top: usize,
        format: &str,
    ) -> PyResult<Bound<'py, PyBytes>> {
        let format = comply::picture::Format::from_name(format).ok_or_else(|| {
            to_py(comply::Error::bad_input(format!(
                "format `{format}`: a picture is `png` or `svg`"
            )))
        })?;
        let text: String = py
            .import("json")?
            .call_method1("dumps", (report,))?
            .extract()?;
        let report = comply::Report::from_json(text.as_bytes(), "the report").map_err(to_py)?;
        let bytes = py
            .detach(|| comply::picture::state_grid(&self.task, &report, top, format))
            .map_err(to_py)?;
        Ok(PyBytes::new(py, &bytes))
    }

    /// Trial `trial` of the campaign `simulate` would run with these arguments, animated: the
    /// parts every few control periods with the contacts highlighted and the sensed force as an
    /// arrow; the file's bytes (`format` `"gif"` or `"svg"`), as `comply simulate --animate`
    /// writes them.
    #[pyo3(signature = (map = None, trial = 0, seed = None, baseline = "push", format = "gif", friction = None))]
    #[allow(
        clippy::too_many_arguments,
        reason = "Python keyword arguments, each with its default"
    )]
    fn animate<'py>(
        &self,
        py: Python<'py>,
        map: Option<PyRef<'py, Map>>,
        trial: u64,
        seed: Option<u32>,
        baseline: &str,
        format: &str,
        friction: Option<f64>,
    ) -> PyResult<Bound<'py, PyBytes>> {
        let format = comply::picture::AnimationFormat::from_name(format).ok_or_else(|| {
            to_py(comply::Error::bad_input(format!(
                "format `{format}`: an animation is `gif` or `svg`"
            )))
        })?;
        let baseline = comply::sim::Baseline::parse(baseline).ok_or_else(|| {
            to_py(comply::Error::bad_input(format!(
                "baseline `{baseline}`: must be `push`, `spiral` or `tilt`"
            )))
        })?;
        let options = SimOptions {
            trials: trial.saturating_add(1),
            seed,
            baseline,
            friction,
        };
        let map = map.as_deref().map(|m| &m.map);
        let bytes = py
            .detach(|| {
                let run = comply::simulate_trial(&self.task, map, &options, trial)?;
                comply::picture::trial_animation(&self.task, &run, trial, format)
            })
            .map_err(to_py)?;
        Ok(PyBytes::new(py, &bytes))
    }

    /// What loading did that the user may want to know, one sentence each (a mesh's repair:
    /// `…: welded 2 vertices, split 18 triangles at T-junctions`), as the CLI's `note:` lines.
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.task.notes.clone()
    }

    /// Every vertex, edge and face of the parts by the labels contacts use (`comply features
    /// --json`): a list of dicts.
    fn features<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &comply::features(&self.task))
    }

    fn __repr__(&self) -> String {
        format!(
            "Task(name={:?}, file={:?})",
            self.task.name,
            self.task.file.display().to_string()
        )
    }
}

/// A compliance map: sensed wrench → corrective twist.
#[pyclass(module = "comply", frozen)]
struct Map {
    map: comply::Map,
    /// The build report's JSON, for a map built in this process.
    report: Option<String>,
}

/// The answer to `Map.query`.
#[pyclass(module = "comply", frozen, get_all)]
struct Hit {
    /// The state's report id (its rank by count: it changes with the samples).
    state: u32,
    /// The state's key, derived from its contacts: the same in every run of the task.
    key: String,
    /// The corrective twist `[vx, vy, vz, wx, wy, wz]` (m/s, rad/s), or None (unrecoverable).
    twist: Option<[f64; 6]>,
    /// Scaled distance (N) to the state's nearest representative wrench.
    distance: f64,
    /// That representative wrench `[fx, fy, fz, mx, my, mz]` (N, N·m).
    signature: [f64; 6],
    /// Whether the wrench lies within the state's region.
    inside: bool,
    /// Whether the state's wrench cone, rather than one of its points, explains the wrench.
    cone: bool,
    /// Whether states with different commands explain it.
    ambiguous: bool,
    /// `"joint"`, `"majority"` or `"simplest"` for an ambiguous wrench, else None.
    resolution: Option<&'static str>,
    /// `"transition"`, `"track"`, `"hold"` or `"unrecoverable"`.
    command: &'static str,
    /// The next state of a transition, else None.
    next: Option<u32>,
    /// `[(state, weight), …]`, most likely first.
    candidates: Vec<(u32, f64)>,
}

#[pymethods]
impl Hit {
    fn __repr__(&self) -> String {
        let py_bool = |b: bool| if b { "True" } else { "False" };
        let twist = self.twist.map_or("None".to_string(), |t| {
            let parts: Vec<String> = t.iter().map(|x| format!("{x:.6}")).collect();
            format!("({})", parts.join(", "))
        });
        let candidates: Vec<String> = self
            .candidates
            .iter()
            .map(|(s, w)| format!("({s}, {w:.4})"))
            .collect();
        format!(
            "Hit(state={}, key='{}', command='{}', twist={twist}, distance={:.6}, inside={}, ambiguous={}, candidates=[{}])",
            self.state,
            self.key,
            self.command,
            self.distance,
            py_bool(self.inside),
            py_bool(self.ambiguous),
            candidates.join(", ")
        )
    }
}

fn method_name(m: ResolutionMethod) -> &'static str {
    match m {
        ResolutionMethod::Joint => "joint",
        ResolutionMethod::Majority => "majority",
        ResolutionMethod::Simplest => "simplest",
    }
}

/// Six finite numbers, or the sentence saying which is not.
fn finite_wrench(w: &[f64], row: Option<usize>) -> PyResult<[f64; 6]> {
    let at = row.map_or(String::new(), |r| format!(" (row {r})"));
    let w: [f64; 6] = w.try_into().map_err(|_| {
        BadInput::new_err(format!(
            "a wrench{at} is six numbers fx, fy, fz, mx, my, mz; got {}",
            w.len()
        ))
    })?;
    if let Some(k) = w.iter().position(|x| !x.is_finite()) {
        return Err(BadInput::new_err(format!(
            "wrench{at} component {k} is {}: a wrench is six finite numbers",
            w[k]
        )));
    }
    Ok(w)
}

/// Columns of `Map.query_batch`'s answer, filled row by row.
struct Batch {
    state: Array1<i64>,
    twist: Array2<f64>,
    distance: Array1<f64>,
    inside: Array1<bool>,
    ambiguous: Array1<bool>,
    candidates: Array2<i64>,
    weights: Array2<f64>,
}

impl Batch {
    fn new(n: usize) -> Self {
        let k = comply::map::MAX_CANDIDATES;
        Batch {
            state: Array1::from_elem(n, -1),
            twist: Array2::from_elem((n, 6), f64::NAN),
            distance: Array1::from_elem(n, f64::NAN),
            inside: Array1::from_elem(n, false),
            ambiguous: Array1::from_elem(n, false),
            candidates: Array2::from_elem((n, k), -1),
            weights: Array2::zeros((n, k)),
        }
    }
}

/// A chunk of a [`Batch`]'s rows, as row-major slices: `state[i]`, `twist[6 i + k]`, ….
struct Rows<'a> {
    state: &'a mut [i64],
    twist: &'a mut [f64],
    distance: &'a mut [f64],
    inside: &'a mut [bool],
    ambiguous: &'a mut [bool],
    candidates: &'a mut [i64],
    weights: &'a mut [f64],
}

impl Rows<'_> {
    /// Answers the wrenches `w` (this chunk's rows, in order).
    fn answer(&mut self, map: &comply::Map, w: ArrayView2<'_, f64>) {
        let k = comply::map::MAX_CANDIDATES;
        for (i, row) in w.axis_iter(Axis(0)).enumerate() {
            let q: [f64; 6] = std::array::from_fn(|j| row[j]);
            let Some(h) = map.query(&q) else { continue };
            self.state[i] = i64::from(h.state.0);
            if let Some(t) = h.twist {
                self.twist[6 * i..6 * i + 6].copy_from_slice(t.as_slice());
            }
            self.distance[i] = h.distance;
            self.inside[i] = h.inside;
            self.ambiguous[i] = h.ambiguous;
            for (j, c) in h.candidates.as_slice().iter().enumerate() {
                self.candidates[k * i + j] = i64::from(c.state.0);
                self.weights[k * i + j] = c.weight;
            }
        }
    }
}

/// Why `as_slice_mut` cannot fail on [`Batch`]'s arrays.
const CONTIGUOUS: &str = "a new array is in standard layout";

/// Rows per parallel task of a batch query.
const CHUNK: usize = 4096;

#[pymethods]
impl Map {
    /// Reads a `.cmap` file; a missing, foreign or damaged file raises `comply.BadInput`.
    #[staticmethod]
    fn read(py: Python<'_>, path: PathBuf) -> PyResult<Map> {
        let map = py.detach(|| comply::Map::read(&path)).map_err(to_py)?;
        Ok(Map { map, report: None })
    }

    /// Writes the map to a `.cmap` file (atomically).
    fn write(&self, path: PathBuf) -> PyResult<()> {
        self.map.write(&path).map_err(to_py)
    }

    /// The build report (`comply build --report`) as a dict, for a map built by `Task.build`;
    /// None for a map read from a file.
    #[getter]
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        match &self.report {
            None => Ok(None),
            Some(text) => Ok(Some(py.import("json")?.call_method1("loads", (text,))?)),
        }
    }

    /// The task the map was built for.
    #[getter]
    fn task(&self) -> &str {
        &self.map.body().meta.task
    }

    /// The side of the map's cells in the scaled wrench space `[f; m/L]` (N).
    #[getter]
    fn cell(&self) -> f64 {
        self.map.body().cell
    }

    /// The length scale `L` (m): `S = diag(1, 1, 1, L, L, L)`.
    #[getter]
    fn length_scale(&self) -> f64 {
        self.map.body().meta.length_scale
    }

    /// The force-sensor error bound: the sensor ball's radius (scaled N).
    #[getter]
    fn sensor_radius(&self) -> f64 {
        self.map.body().meta.sensor_radius
    }

    /// Occupied cells.
    #[getter]
    fn entries(&self) -> usize {
        self.map.entries()
    }

    /// The representative contact wrenches `[f; m]` (N, N·m) as an `(M, 6)` array, and their
    /// states as an `(M,)` array.
    fn points<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<i64>>) {
        let body = self.map.body();
        let scale = self.map.scale();
        let mut w = Array2::zeros((body.points.len(), 6));
        for (i, p) in body.points.iter().enumerate() {
            let u = scale.unscale_wrench(&comply::math::Wrench::from(*p));
            for k in 0..6 {
                w[[i, k]] = u[k];
            }
        }
        let s: Array1<i64> = body.point_states.iter().map(|s| i64::from(s.0)).collect();
        (w.into_pyarray(py), s.into_pyarray(py))
    }

    /// The command for the sensed wrench `w` = `(fx, fy, fz, mx, my, mz)` (N, N·m, world axes
    /// about the reference point): a `Hit`, or None when no state's region reaches it.
    fn query(&self, w: Vec<f64>) -> PyResult<Option<Hit>> {
        let w = finite_wrench(&w, None)?;
        Ok(self.map.query(&w).map(|h| {
            let command = &self.map.state(h.state).command;
            Hit {
                state: h.state.0,
                key: self.map.state(h.state).key(),
                twist: h.twist.map(Into::into),
                distance: h.distance,
                signature: h.signature.into(),
                inside: h.inside,
                cone: h.cone,
                ambiguous: h.ambiguous,
                resolution: h.resolution.map(method_name),
                command: command.kind(),
                next: command.next().map(|n| n.0),
                candidates: h
                    .candidates
                    .as_slice()
                    .iter()
                    .map(|c| (c.state.0, c.weight))
                    .collect(),
            }
        }))
    }

    /// `query` for every row of an `(N, 6)` float64 array, in parallel with the GIL released.
    /// Returns a dict of arrays: `state` (N,) int64, -1 where no entry; `twist` (N, 6), NaN where
    /// no entry or no command; `distance` (N,), NaN where no entry; `inside`, `ambiguous` (N,)
    /// bool; `candidates` (N, 8) int64, -1 padded; `weights` (N, 8), 0 padded.
    fn query_batch<'py>(
        &self,
        py: Python<'py>,
        w: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let view = w.as_array();
        if view.ncols() != 6 {
            return Err(BadInput::new_err(format!(
                "wrenches are an (N, 6) array of fx, fy, fz, mx, my, mz; got shape {:?}",
                view.shape()
            )));
        }
        if let Some((row, _)) = view
            .axis_iter(Axis(0))
            .enumerate()
            .find(|(_, r)| r.iter().any(|x| !x.is_finite()))
        {
            let r = view.row(row).to_vec();
            finite_wrench(&r, Some(row))?;
        }
        let mut out = Batch::new(view.nrows());
        py.detach(|| {
            use rayon::prelude::*;
            let k = comply::map::MAX_CANDIDATES;
            let chunks = out
                .state
                .as_slice_mut()
                .expect(CONTIGUOUS)
                .par_chunks_mut(CHUNK)
                .zip(
                    out.twist
                        .as_slice_mut()
                        .expect(CONTIGUOUS)
                        .par_chunks_mut(6 * CHUNK),
                )
                .zip(
                    out.distance
                        .as_slice_mut()
                        .expect(CONTIGUOUS)
                        .par_chunks_mut(CHUNK),
                )
                .zip(
                    out.inside
                        .as_slice_mut()
                        .expect(CONTIGUOUS)
                        .par_chunks_mut(CHUNK),
                )
                .zip(
                    out.ambiguous
                        .as_slice_mut()
                        .expect(CONTIGUOUS)
                        .par_chunks_mut(CHUNK),
                )
                .zip(
                    out.candidates
                        .as_slice_mut()
                        .expect(CONTIGUOUS)
                        .par_chunks_mut(k * CHUNK),
                )
                .zip(
                    out.weights
                        .as_slice_mut()
                        .expect(CONTIGUOUS)
                        .par_chunks_mut(k * CHUNK),
                );
            chunks.enumerate().for_each(
                |(
                    c,
                    ((((((state, twist), distance), inside), ambiguous), candidates), weights),
                )| {
                    let start = c * CHUNK;
                    let rows = view.slice(numpy::ndarray::s![start..start + state.len(), ..]);
                    Rows {
                        state,
                        twist,
                        distance,
                        inside,
                        ambiguous,
                        candidates,
                        weights,
                    }
                    .answer(&self.map, rows);
                },
            );
        });
        let d = PyDict::new(py);
        d.set_item("state", out.state.into_pyarray(py))?;
        d.set_item("twist", out.twist.into_pyarray(py))?;
        d.set_item("distance", out.distance.into_pyarray(py))?;
        d.set_item("inside", out.inside.into_pyarray(py))?;
        d.set_item("ambiguous", out.ambiguous.into_pyarray(py))?;
        d.set_item("candidates", out.candidates.into_pyarray(py))?;
        d.set_item("weights", out.weights.into_pyarray(py))?;
        Ok(d)
    }

    /// The map's states as the build report lists them: a list of dicts (id, form, contacts,
    /// count, goal, command, next).
    fn states<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for s in &self.map.body().states {
            let d = PyDict::new(py);
            d.set_item("id", s.id.0)?;
            d.set_item("form", &s.form)?;
            d.set_item("contacts", &s.contacts)?;
            d.set_item("count", s.count)?;
            d.set_item("goal", s.goal)?;
            d.set_item("command", s.command.kind())?;
            d.set_item("next", s.command.next().map(|n| n.0))?;
            list.append(d)?;
        }
        Ok(list)
    }

    fn __repr__(&self) -> String {
        let meta = &self.map.body().meta;
        format!(
            "Map(task={:?}, entries={}, states={}, samples={})",
            meta.task,
            self.map.entries(),
            self.map.body().states.len(),
            meta.samples
        )
    }
}

/// The compiled half of the `comply` package.
#[pymodule]
fn _comply(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Task>()?;
    m.add_class::<Map>()?;
    m.add_class::<Hit>()?;
    m.add("Error", m.py().get_type::<Error>())?;
    m.add("BadInput", m.py().get_type::<BadInput>())?;
    m.add("__version__", comply::VERSION)?;
    Ok(())
}
