//! `quadctl._quadctl`, the extension module of the Python package `quadctl`: a spec's
//! controller designed and run from memory (`quadctl_host::InMemoryLaw`, the runtime kernels
//! of the generated module, bit for bit the Rust `Controller::step` of the same spec, or
//! `Controller::step_with_yaw` for a preview with a yaw column) behind
//! numpy arrays, and `quadctl check --json` as a dict.
//!
//! A step from Python costs about as much in the call and its five arguments as in the
//! controller, so the arguments are read without numpy's borrow tracking (a float64 vector
//! element by element, a C-ordered float64 preview in one copy; anything else goes through
//! `numpy.asarray(x, float64)` first), and the command keeps the Rust `Command`, making an
//! array only when a field is read.
#![forbid(unsafe_code)]

use std::path::PathBuf;

use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{
    PyFileNotFoundError, PyIsADirectoryError, PyOSError, PyPermissionError, PyValueError,
};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyString;
use quadctl_host::check::{invalid_json, Check, CheckOptions};
use quadctl_host::{
    InMemoryController, InMemoryError, InMemoryLaw, LoadError, LoadErrorKind, LoadedSpec,
};
use quadctl_runtime::{
    self as rt, CommandStatus, Controller as _, Measurement, ObserverKind, SolveStatus,
};
use quadctl_sim::{LogRow, MAX_ROTORS};

pyo3::create_exception!(
    quadctl,
    SpecError,
    PyValueError,
    "A spec that does not validate or cannot be designed.\n\n\
     The message is the `quadctl` command's: every error rustc-style (` --> file:line:col`, the \
     line, a caret under the value), then a one-line summary."
);

/// A load error as a Python exception: the path's fault as the matching `OSError`, the
/// content's as `SpecError`.
fn load_error(e: LoadError) -> PyErr {
    let report = e.report();
    match (e.kind, e.io) {
        (LoadErrorKind::Usage, _) if e.directory => PyIsADirectoryError::new_err(report),
        (LoadErrorKind::Usage, Some(std::io::ErrorKind::NotFound)) => {
            PyFileNotFoundError::new_err(report)
        }
        (LoadErrorKind::Usage, Some(std::io::ErrorKind::PermissionDenied)) => {
            PyPermissionError::new_err(report)
        }
        (LoadErrorKind::Usage, Some(_)) => PyOSError::new_err(report),
        _ => SpecError::new_err(report),
    }
}

/// The observer kind of a Python argument: `None` for `default`, else its name.
fn observer_kind(name: Option<&str>, default: ObserverKind) -> PyResult<ObserverKind> {
    match name {
        None => Ok(default),
        Some(n) => ObserverKind::parse(n).ok_or_else(|| {
            let names: Vec<&str> = ObserverKind::ALL.iter().map(|k| k.as_str()).collect();
            PyValueError::new_err(format!(
                "unknown observer {n:?}: expected one of {}",
                names.join(", ")
            ))
        }),
    }
}

/// `obj` as a float64 ndarray: itself when it is one, else `numpy.asarray(obj, float64)`.
fn float_array<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if let Ok(a) = obj.cast::<PyArrayDyn<f64>>() {
        return Ok(a.clone());
    }
    static ASARRAY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
    let py = obj.py();
    let asarray = ASARRAY.get_or_try_init(py, || {
        Ok::<_, PyErr>(py.import("numpy")?.getattr("asarray")?.unbind())
    })?;
    let converted = asarray
        .bind(py)
        .call1((obj, numpy::dtype::<f64>(py)))
        .map_err(|e| {
            PyValueError::new_err(format!(
                "`{name}` is not an array of numbers ({})",
                e.value(py)
            ))
        })?;
    Ok(converted.cast_into::<PyArrayDyn<f64>>()?)
}

fn shape_error(name: &str, expected: &str, shape: &[usize]) -> PyErr {
    let got: Vec<String> = shape.iter().map(usize::to_string).collect();
    let got = if got.len() == 1 {
        format!("({},)", got[0])
    } else {
        format!("({})", got.join(", "))
    };
    PyValueError::new_err(format!("`{name}` has shape {got}, expected {expected}"))
}

/// A vector of three floats (an ndarray of shape (3,) or any sequence numpy reads as one).
fn vec3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; 3]> {
    // A float64 vector is read element by element: no borrow (numpy's borrow tracking costs
    // more than the controller's step) and no view.
    if let Ok(a) = obj.cast::<PyArray1<f64>>() {
        if let (Some(x), Some(y), Some(z), None) = (
            a.get_owned([0]),
            a.get_owned([1]),
            a.get_owned([2]),
            a.get_owned([3]),
        ) {
            return Ok([x, y, z]);
        }
    }
    let a = float_array(obj, name)?;
    if a.shape() != [3] {
        return Err(shape_error(name, "(3,)", a.shape()));
    }
    let r = a.try_readonly()?;
    let v = r.as_array();
    Ok([v[[0]], v[[1]], v[[2]]])
}

/// A spec's controller, designed and run from memory.
///
/// The same runtime kernels as the compiled (generated) law of the spec, at the spec's
/// precision (f64, or f32 behind an f64 interface): every command is bit for bit the Rust
/// `quadctl_runtime::Controller::step` of the same spec on the same inputs.
///
/// Args:
///     path: the spec file (TOML; see quadctl-spec/FORMAT.md).
///     observer: "none", "smdo", "stsmdo" or "astsmdo"; default: the spec's `observer.kind`.
///
/// Raises:
///     SpecError: the spec does not validate or cannot be designed (the CLI's message).
///     FileNotFoundError, IsADirectoryError, OSError: the path cannot be read.
///     ValueError: an unknown observer name.
///
/// Example:
///     >>> c = quadctl.Controller("specs/paper.toml", observer="astsmdo")
///     >>> cmd = c.step(p, v, eta, omega, preview)   # preview: (c.preview_len, 3 or 4)
#[pyclass(module = "quadctl", name = "Controller")]
pub struct Controller {
    inner: Inner,
    /// The points of a preview that is not C-contiguous or has a yaw column, reused.
    preview: Vec<[f64; 3]>,
    /// The yaw column of a preview of four columns, reused.
    yaw: Vec<f64>,
    label: String,
    name: String,
}

/// The in-memory controller of the spec's rotor count.
enum Inner {
    Four(InMemoryController<4>),
    Six(InMemoryController<6>),
    Eight(InMemoryController<8>),
}

/// `$body` with `$c` the controller, whatever its rotor count.
macro_rules! each {
    ($inner:expr, $c:ident => $body:expr) => {
        match $inner {
            Inner::Four($c) => $body,
            Inner::Six($c) => $body,
            Inner::Eight($c) => $body,
        }
    };
}

impl Inner {
    fn new(law: &InMemoryLaw, kind: ObserverKind) -> Result<Self, InMemoryError> {
        Ok(match law.rotors() {
            6 => Inner::Six(law.build(kind)?),
            8 => Inner::Eight(law.build(kind)?),
            _ => Inner::Four(law.build(kind)?),
        })
    }
    fn step(&mut self, m: &Measurement, preview: &[[f64; 3]], yaw: &[f64]) -> Command {
        each!(self, c => Command::new(&c.step_with_yaw(m, preview, yaw)))
    }
    fn preview_len(&self) -> usize {
        each!(self, c => c.preview_len())
    }
    fn sample_time(&self) -> f64 {
        each!(self, c => c.sample_time())
    }
    fn reset(&mut self) {
        each!(self, c => c.reset())
    }
    fn set_observer(&mut self, kind: ObserverKind) {
        each!(self, c => c.set_observer(kind))
    }
    fn observer(&self) -> ObserverKind {
        each!(self, c => c.observer())
    }
    fn precision(&self) -> quadctl_spec::Precision {
        each!(self, c => c.precision())
    }
    fn rotors(&self) -> usize {
        match self {
            Inner::Four(_) => 4,
            Inner::Six(_) => 6,
            Inner::Eight(_) => 8,
        }
    }
}

impl Controller {
    fn from_loaded(loaded: &LoadedSpec, observer: Option<&str>) -> PyResult<Self> {
        let kind = observer_kind(observer, loaded.spec.observer.kind)?;
        quadctl_host::certify::required(loaded).map_err(load_error)?;
        let law = InMemoryLaw::load(loaded).map_err(load_error)?;
        let inner = Inner::new(&law, kind)
            .map_err(|e| load_error(quadctl_host::in_memory_error(loaded, e)))?;
        Ok(Controller {
            preview: Vec::with_capacity(inner.preview_len() + 1),
            yaw: Vec::with_capacity(inner.preview_len() + 1),
            inner,
            label: loaded.label.clone(),
            name: loaded.spec.name.clone(),
        })
    }

    /// One step with `preview` (shape (H_p + 1, 3), or (H_p + 1, 4) with the yaw set-point).
    fn step_with(&mut self, m: &Measurement, preview: &Bound<'_, PyAny>) -> PyResult<Command> {
        let n = self.inner.preview_len() + 1;
        let a = float_array(preview, "preview")?;
        match a.shape() {
            [rows, 3] if *rows == n => {}
            [rows, 4] if *rows == n => return self.step_with_yaw(m, &a),
            shape => {
                return Err(shape_error(
                    "preview",
                    &format!(
                        "({n}, 3) or ({n}, 4): s_p(k), s_p(k+1), ..., s_p(k+H_p), each row \
                         [x, y, z] or [x, y, z, yaw]"
                    ),
                    shape,
                ))
            }
        }
        if a.is_c_contiguous() {
            // One copy of the flat data (without numpy's borrow tracking, which costs more than
            // the controller's step), read as points in place.
            let flat = a.to_vec()?;
            let points: &[[f64; 3]] = bytemuck::cast_slice(&flat);
            return Ok(self.inner.step(m, points, &[]));
        }
        // A strided view or Fortran order: row by row into the reused buffer.
        let r = a.try_readonly()?;
        self.preview.clear();
        self.preview.extend(
            r.as_array()
                .outer_iter()
                .map(|row| [row[[0]], row[[1]], row[[2]]]),
        );
        Ok(self.inner.step(m, &self.preview, &[]))
    }

    /// One step with a preview of shape (H_p + 1, 4): rows [x, y, z, ψ_d], split into the
    /// positions and the yaws `Controller::step_with_yaw` takes.
    fn step_with_yaw(
        &mut self,
        m: &Measurement,
        a: &Bound<'_, PyArrayDyn<f64>>,
    ) -> PyResult<Command> {
        self.preview.clear();
        self.yaw.clear();
        if a.is_c_contiguous() {
            // One copy of the flat data, as for three columns.
            let flat = a.to_vec()?;
            for row in flat.chunks_exact(4) {
                if let &[x, y, z, psi] = row {
                    self.preview.push([x, y, z]);
                    self.yaw.push(psi);
                }
            }
        } else {
            let r = a.try_readonly()?;
            for row in r.as_array().outer_iter() {
                self.preview.push([row[[0]], row[[1]], row[[2]]]);
                self.yaw.push(row[[3]]);
            }
        }
        Ok(self.inner.step(m, &self.preview, &self.yaw))
    }
}

#[pymethods]
impl Controller {
    #[new]
    #[pyo3(signature = (path, observer=None))]
    fn new(path: PathBuf, observer: Option<&str>) -> PyResult<Self> {
        let loaded = LoadedSpec::load(&path).map_err(load_error)?;
        Controller::from_loaded(&loaded, observer)
    }

    /// The controller of a spec given as TOML text.
    ///
    /// Args:
    ///     text: the spec.
    ///     observer: as for `Controller(path, observer)`.
    ///     label: the file name its errors carry (default "<string>").
    #[staticmethod]
    #[pyo3(signature = (text, observer=None, label="<string>"))]
    fn from_toml(text: &str, observer: Option<&str>, label: &str) -> PyResult<Self> {
        let loaded = LoadedSpec::from_text(text, label).map_err(load_error)?;
        Controller::from_loaded(&loaded, observer)
    }

    /// One controller step at sample k.
    ///
    /// Args:
    ///     p: position in the inertial frame (z up), m, shape (3,).
    ///     v: inertial velocity, m/s, shape (3,).
    ///     eta: Euler angles (roll, pitch, yaw), ZYX, rad, shape (3,).
    ///     omega: body rates (p, q, r), rad/s, shape (3,).
    ///     preview: the set-point s_p(k), s_p(k+1), ..., s_p(k+H_p), m,
    ///         shape (preview_len, 3); or shape (preview_len, 4), each row
    ///         [x, y, z, yaw] with the yaw set-point psi_d(k+i), rad, unwrapped (the Rust
    ///         `Controller::step_with_yaw`: the attitude command turns the short way to it).
    ///         Three columns are the paper's yaw command 0 (`Controller::step`).
    ///
    /// float64 ndarrays are read as they are; lists, tuples and other dtypes are converted
    /// with numpy.asarray first (slower).
    ///
    /// Returns:
    ///     Command. A measurement that is not finite or absurd (|p| > 1e5 m, |v| > 1e3 m/s,
    ///     |roll|, |pitch| > 1e3 rad, |yaw| > 1e6 rad, |omega| > 1e3 rad/s, |cos(pitch)| < 1e-3) returns the safe command
    ///     (level hover at the nominal mass) with status "invalid_measurement" and leaves the
    ///     controller's state untouched, as the Rust API does. A non-finite preview point gives
    ///     the translational move 0 and status "t_invalid_input"; a yaw set-point that no
    ///     heading could be (not finite, |yaw| > 1e6 rad) holds the measured heading, with
    ///     status "invalid_preview".
    ///
    /// Raises:
    ///     ValueError: an argument of another shape, or not numbers.
    fn step(
        &mut self,
        p: &Bound<'_, PyAny>,
        v: &Bound<'_, PyAny>,
        eta: &Bound<'_, PyAny>,
        omega: &Bound<'_, PyAny>,
        preview: &Bound<'_, PyAny>,
    ) -> PyResult<Command> {
        let m = Measurement {
            p: vec3(p, "p")?,
            v: vec3(v, "v")?,
            eta: vec3(eta, "eta")?,
            omega: vec3(omega, "omega")?,
        };
        self.step_with(&m, preview)
    }

    /// Back to the state after construction (held inputs 0, observers at rest, no warm
    /// start), keeping the current observer kind: the next step repeats the first.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// Switch the observer ("none", "smdo", "stsmdo", "astsmdo"). The observers restart; the
    /// MPC's state (held inputs, warm start) carries on, as `Core::set_observer` in Rust.
    fn set_observer(&mut self, kind: &str) -> PyResult<()> {
        let kind = observer_kind(Some(kind), ObserverKind::None)?;
        self.inner.set_observer(kind);
        Ok(())
    }

    /// The controller's sample time Ts, s.
    #[getter]
    fn sample_time(&self) -> f64 {
        self.inner.sample_time()
    }

    /// The number of preview points a step takes: H_p + 1 (s_p(k) ... s_p(k+H_p)).
    #[getter]
    fn preview_len(&self) -> usize {
        self.inner.preview_len() + 1
    }

    /// The observer kind in use.
    #[getter]
    fn observer(&self) -> &'static str {
        self.inner.observer().as_str()
    }

    /// The precision the controller computes in: "f64" or "f32".
    #[getter]
    fn precision(&self) -> &'static str {
        self.inner.precision().as_str()
    }

    /// The vehicle's rotor count (4, 6 or 8): the length of `Command.w_cmd`.
    #[getter]
    fn rotors(&self) -> usize {
        self.inner.rotors()
    }

    /// The spec's `name`.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    fn __repr__(&self) -> String {
        format!(
            "<quadctl.Controller {:?} from {:?}: observer {}, {}, Ts {} s, preview_len {}>",
            self.name,
            self.label,
            self.observer(),
            self.precision(),
            self.sample_time(),
            self.preview_len()
        )
    }
}

fn array<'py>(py: Python<'py>, a: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, a)
}

/// What the controller commands at a sample. Arrays are made when a field is read.
#[pyclass(module = "quadctl", name = "Command", frozen)]
pub struct Command(rt::Command<f64, MAX_ROTORS>, usize);

impl Command {
    /// The command of a controller of `N` ≤ [`MAX_ROTORS`] rotors, its rotor speeds at the
    /// front of `w_cmd` and their count beside it.
    fn new<const N: usize>(c: &rt::Command<f64, N>) -> Self {
        let mut w_cmd = [0.0; MAX_ROTORS];
        for (w, c) in w_cmd.iter_mut().zip(&c.w_cmd) {
            *w = *c;
        }
        let command = rt::Command {
            w_cmd,
            thrust: c.thrust,
            moment: c.moment,
            eta_c: c.eta_c,
            force: c.force,
            saturated: c.saturated,
            translation: c.translation,
            rotation: c.rotation,
            status: c.status,
            preview_mismatch: c.preview_mismatch,
        };
        Command(command, N.min(MAX_ROTORS))
    }
    /// The rotor speed commands, one per rotor.
    fn rotor_speeds(&self) -> &[f64] {
        self.0.w_cmd.get(..self.1).unwrap_or(&self.0.w_cmd)
    }
}

#[pymethods]
impl Command {
    /// Rotor speed commands, rad/s, after the speed limit, shape (rotors,): (4,) for a
    /// quadrotor, (6,) or (8,) for the spec's six or eight rotors.
    #[getter]
    fn w_cmd<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, self.rotor_speeds())
    }
    /// Thrust magnitude T, N.
    #[getter]
    fn thrust(&self) -> f64 {
        self.0.thrust
    }
    /// Body moment M, N·m, shape (3,).
    #[getter]
    fn moment<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.0.moment)
    }
    /// Attitude command (roll, pitch, yaw), rad, shape (3,); the yaw is 0 without a yaw
    /// set-point.
    #[getter]
    fn eta_c<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.0.eta_c)
    }
    /// Desired force in the inertial frame, N, shape (3,).
    #[getter]
    fn force<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.0.force)
    }
    /// Rotors whose command was clipped (to 0 or the maximum speed), bit i for rotor i + 1.
    #[getter]
    fn saturated(&self) -> u8 {
        self.0.saturated
    }
    /// "ok", "invalid_measurement", "invalid_preview", or the first abnormal solve as
    /// "t_<status>" / "r_<status>" (translation, rotation): the token of `quadctl replay` and
    /// of the simulator's log.
    #[getter]
    fn status(&self) -> String {
        LogRow {
            command_status: self.0.status,
            status_t: self.0.translation.status,
            status_r: self.0.rotation.status,
            preview_mismatch: self.0.preview_mismatch,
            ..LogRow::default()
        }
        .status_token()
    }
    /// Whether this is the safe command returned for an invalid measurement.
    #[getter]
    fn invalid_measurement(&self) -> bool {
        self.0.status == CommandStatus::InvalidMeasurement
    }
    /// The translational MPC's and observer's diagnostics.
    #[getter]
    fn translation(&self) -> Diagnostics {
        Diagnostics(self.0.translation)
    }
    /// The rotational MPC's and observer's diagnostics.
    #[getter]
    fn rotation(&self) -> Diagnostics {
        Diagnostics(self.0.rotation)
    }
    fn __repr__(&self) -> String {
        format!(
            "<quadctl.Command {}: w_cmd {:?}, thrust {}, moment {:?}, eta_c {:?}>",
            self.status(),
            self.rotor_speeds(),
            self.0.thrust,
            self.0.moment,
            self.0.eta_c
        )
    }
}

/// One subsystem's diagnostics at a sample (pseudo-acceleration units: m/s², rad/s²).
#[pyclass(module = "quadctl", name = "Diagnostics", frozen)]
pub struct Diagnostics(rt::SubsystemDiagnostics);

#[pymethods]
impl Diagnostics {
    /// First move Δu(k|k), shape (3,).
    #[getter]
    fn du<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.0.du)
    }
    /// MPC output u_mpc(k) = u_mpc(k−1) + Δu(k|k), shape (3,).
    #[getter]
    fn u_mpc<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.0.u_mpc)
    }
    /// Disturbance estimate d̂, shape (3,).
    #[getter]
    fn d_hat<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.0.d_hat)
    }
    /// Observer gain α1 per axis (SMDO: α; ASTSMDO: the adapted gain), shape (3,).
    #[getter]
    fn alpha1<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.0.alpha1)
    }
    /// Observer gain α2 per axis, shape (3,).
    #[getter]
    fn alpha2<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.0.alpha2)
    }
    /// Sliding variable σ per axis, shape (3,).
    #[getter]
    fn sigma<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.0.sigma)
    }
    /// The MPC's solve: "unconstrained", "optimal", "iteration_limit", "infeasible",
    /// "solver_failed" or "invalid_input".
    #[getter]
    fn status(&self) -> &'static str {
        match self.0.status {
            SolveStatus::Unconstrained => "unconstrained",
            SolveStatus::Optimal { .. } => "optimal",
            SolveStatus::IterationLimit => "iteration_limit",
            SolveStatus::Infeasible => "infeasible",
            SolveStatus::SolverFailed => "solver_failed",
            SolveStatus::InvalidInput => "invalid_input",
        }
    }
    fn __repr__(&self) -> String {
        format!(
            "<quadctl.Diagnostics {}: du {:?}, u_mpc {:?}, d_hat {:?}>",
            self.status(),
            self.0.du,
            self.0.u_mpc,
            self.0.d_hat
        )
    }
}

/// `quadctl check --json FILE` as a dict: validate the spec, design it, analyse its whole loop.
///
/// Args:
///     path: the spec file.
///     truth_mass: the truth mass to analyse at, kg (default: the spec's model mass).
///     observer: the observer whose loop is predicted (default: the spec's).
///     delay: the measurement delay to analyse and certify at, samples (default:
///         `analysis.delay`).
///     circle: (radius m, rate rad/s) of a circle whose tracking error is predicted
///         (`--circle`), reported under "tracking".
///
/// Returns:
///     The object `quadctl check --json` prints: "valid", "spec", "closed_loop",
///     "precision", "move_error_bound", "tracking" (and "errors" when `analysis.require` fails). A spec
///     that does not validate or cannot be designed gives {"valid": False, "errors": [line],
///     "closed_loop": None}, as the CLI prints it; this function does not raise SpecError.
///
/// Raises:
///     FileNotFoundError, IsADirectoryError, OSError: the path cannot be read.
///     ValueError: a truth mass that is not positive, a delay past 50 samples, an unknown
///         observer.
#[pyfunction]
#[pyo3(signature = (path, truth_mass=None, observer=None, delay=None, circle=None))]
fn check(
    py: Python<'_>,
    path: PathBuf,
    truth_mass: Option<f64>,
    observer: Option<&str>,
    delay: Option<i64>,
    circle: Option<(f64, f64)>,
) -> PyResult<Py<PyAny>> {
    let circle = circle.map(|(radius, rate)| quadctl_host::check::Circle { radius, rate });
    // Taken as a signed integer so that a negative one is a ValueError, not an OverflowError.
    let delay = delay
        .map(|d| {
            usize::try_from(d).map_err(|_| {
                PyValueError::new_err(format!(
                    "delay {d}: give a delay in 0..={} samples",
                    quadctl_spec::MAX_ANALYSIS_DELAY
                ))
            })
        })
        .transpose()?;
    let options = CheckOptions {
        truth_mass,
        observer: observer
            .map(|o| observer_kind(Some(o), ObserverKind::None))
            .transpose()?,
        delay,
        circle,
    };
    options
        .validate_truth_mass()
        .map_err(|e| PyValueError::new_err(e.message))?;
    let value = match LoadedSpec::load(&path) {
        Err(e) if e.kind == LoadErrorKind::Usage => return Err(load_error(e)),
        Err(e) => invalid_json(&e),
        Ok(loaded) => match Check::run(&loaded, &options) {
            Ok(c) => c.json(),
            Err(e) if e.kind == LoadErrorKind::Usage => {
                return Err(PyValueError::new_err(e.message))
            }
            Err(e) => invalid_json(&e),
        },
    };
    // Through Python's json: the dict holds exactly what the CLI prints (non-finite as None).
    let text = PyString::new(py, &value.to_string());
    Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
}

/// quadctl: a quadrotor MPC + sliding-mode observer controller compiled from a TOML spec.
#[pymodule]
fn _quadctl(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Controller>()?;
    m.add_class::<Command>()?;
    m.add_class::<Diagnostics>()?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add("SpecError", m.py().get_type::<SpecError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
