//! The build settings of quadctl-ffi (which spec, which precision, how many controllers) and
//! the C header they give. Shared by the build script and by the test that keeps the checked-in
//! `include/quadctl.h` equal to the header of the default settings.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use quadctl_spec::{Precision, Spec};

/// Version of the C interface: the structs' layouts and the functions' signatures. Raised on any
/// change a C program compiled against an older header would misread; not for an addition
/// (a new function or constant) that leaves every layout and signature as it was. A layout
/// that follows the build's settings (`quadctl_real`, `w_cmd[QUADCTL_ROTORS]`) is told by
/// `QUADCTL_SPEC_ID`, not by this version.
pub const ABI_VERSION: u32 = 1;
/// The spec when `QUADCTL_SPEC` is unset, relative to the workspace root.
pub const DEFAULT_SPEC: &str = "specs/paper.toml";
/// Controllers in the pool when `QUADCTL_POOL_SIZE` is unset: a vehicle flies one.
pub const DEFAULT_POOL_SIZE: usize = 1;
/// Largest pool: a handle keeps the slot index in its low 8 bits.
pub const MAX_POOL_SIZE: usize = 255;
/// The rotor counts a library can be built for (the runtime's and codegen's): `w_cmd` holds
/// that many speeds, and `saturated` (32 bits) has a bit for each.
pub const ROTOR_COUNTS: [usize; 3] = [4, 6, 8];

/// The environment variables the build reads.
pub const ENV_SPEC: &str = "QUADCTL_SPEC";
/// See [`ENV_SPEC`].
pub const ENV_PRECISION: &str = "QUADCTL_PRECISION";
/// See [`ENV_SPEC`].
pub const ENV_POOL_SIZE: &str = "QUADCTL_POOL_SIZE";
/// See [`ENV_SPEC`].
pub const ENV_HEADER_OUT: &str = "QUADCTL_HEADER_OUT";

/// The status codes of the C API: name (after `QUADCTL_`), value, meaning. The library's
/// `Status` has the same values (the C test checks every one).
pub const STATUSES: [(&str, i32, &str); 8] = [
    ("OK", 0, "Done; the output was written."),
    ("ERR_NULL", -1, "A required pointer is null."),
    (
        "ERR_MISALIGNED",
        -2,
        "A pointer is not aligned for its type (quadctl_real for the preview).",
    ),
    (
        "ERR_PREVIEW_LENGTH",
        -3,
        "The preview (or the yaw preview) does not hold exactly QUADCTL_PREVIEW_POINTS points.",
    ),
    (
        "ERR_BAD_HANDLE",
        -4,
        "The handle is not that of an open controller (never opened, closed, or out of range).",
    ),
    (
        "ERR_BUSY",
        -5,
        "Another call on the same controller is in progress (another thread or an interrupt).",
    ),
    (
        "ERR_POOL_EXHAUSTED",
        -6,
        "Every controller of the pool is open (QUADCTL_POOL_SIZE).",
    ),
    (
        "ERR_INVALID_ARGUMENT",
        -7,
        "An argument is out of its range (an observer kind that does not exist).",
    ),
];

/// What the library is built from.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// The spec path as given (`QUADCTL_SPEC`, or [`DEFAULT_SPEC`]), for the header's comment.
    pub spec_label: String,
    /// The spec's `name`.
    pub name: String,
    /// FNV-1a of the spec file (carriage returns dropped) and the precision.
    pub spec_id: u64,
    /// The precision of the controller and of the C API's `quadctl_real`.
    pub precision: Precision,
    /// Ts, s.
    pub sample_time: f64,
    /// The translational H_p: a step takes H_p + 1 preview points.
    pub hp: usize,
    /// Controllers in the pool.
    pub pool_size: usize,
    /// Rotors the controller commands (the spec's `vehicle.layout` or `[[vehicle.rotor]]`
    /// tables): the length of `w_cmd`.
    pub rotors: usize,
}

/// The spec file `QUADCTL_SPEC` names (`value`), relative to the workspace `root` unless
/// absolute, and its label.
pub fn spec_path(root: &Path, value: Option<&str>) -> (PathBuf, String) {
    let label = value.unwrap_or(DEFAULT_SPEC).to_string();
    let path = Path::new(&label);
    let path = if path.is_absolute() {
        path.to_path_buf()
    } else {
        root.join(path)
    };
    (path, label)
}

/// `QUADCTL_PRECISION`: unset or empty follows the spec; `f32` or `f64` overrides it.
pub fn precision_override(value: Option<&str>) -> Result<Option<Precision>, String> {
    match value.map(str::trim) {
        None | Some("") => Ok(None),
        Some("f64") => Ok(Some(Precision::F64)),
        Some("f32") => Ok(Some(Precision::F32)),
        Some(other) => Err(format!(
            "{ENV_PRECISION}=`{other}`: expected `f32` or `f64` (or unset: the spec's precision)"
        )),
    }
}

/// `QUADCTL_POOL_SIZE`: unset or empty gives [`DEFAULT_POOL_SIZE`]; else 1 ..= [`MAX_POOL_SIZE`].
pub fn pool_size(value: Option<&str>) -> Result<usize, String> {
    match value.map(str::trim) {
        None | Some("") => Ok(DEFAULT_POOL_SIZE),
        Some(text) => match text.parse::<usize>() {
            Ok(n) if (1..=MAX_POOL_SIZE).contains(&n) => Ok(n),
            _ => Err(format!(
                "{ENV_POOL_SIZE}=`{text}`: expected a whole number from 1 to {MAX_POOL_SIZE}"
            )),
        },
    }
}

/// The rotor count of a library built from `spec` (`label`, the spec as given): one of
/// [`ROTOR_COUNTS`], or an error naming the spec and the key.
pub fn rotor_count(spec: &Spec, label: &str) -> Result<usize, String> {
    let n = spec.vehicle.rotors.len();
    if ROTOR_COUNTS.contains(&n) {
        Ok(n)
    } else {
        Err(format!(
            "{ENV_SPEC}=`{label}`: `vehicle.rotor`: the C interface takes 4, 6 or 8 rotors, \
             not {n}"
        ))
    }
}

/// The settings of a loaded spec: `source` is the spec file's bytes, `precision` what the
/// library is built at (the spec's own unless overridden). The rotor count is the spec's
/// (see [`rotor_count`] for the counts a build accepts).
pub fn settings(
    spec: &Spec,
    label: &str,
    source: &[u8],
    precision: Precision,
    pool_size: usize,
) -> Settings {
    let mut hash = Fnv::new();
    for b in source.iter().filter(|b| **b != b'\r') {
        hash.byte(*b);
    }
    hash.byte(0);
    for b in precision.as_str().bytes() {
        hash.byte(b);
    }
    Settings {
        spec_label: label.to_string(),
        name: spec.name.clone(),
        spec_id: hash.0,
        precision,
        sample_time: spec.sample_time,
        hp: spec.translation.hp,
        pool_size,
        rotors: spec.vehicle.rotors.len(),
    }
}

/// The settings of a build with nothing set: [`DEFAULT_SPEC`] at its own precision,
/// [`DEFAULT_POOL_SIZE`] controllers.
pub fn default_settings(root: &Path) -> Result<Settings, String> {
    let (path, label) = spec_path(root, None);
    let source = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let spec = quadctl_spec::load_spec(&path).map_err(|e| format!("{e:?}"))?;
    let precision = spec.precision;
    Ok(settings(
        &spec,
        &label,
        &source,
        precision,
        DEFAULT_POOL_SIZE,
    ))
}

/// FNV-1a, 64 bits.
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    fn byte(&mut self, b: u8) {
        self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
    }
}

/// Bytes of `quadctl_measurement`, `quadctl_subsystem` and `quadctl_command` for a real of
/// `real` bytes and `rotors` rotors (no padding: every field is a real or a 32-bit word, two
/// 16-bit words together, and the 32-bit words come in pairs).
pub fn layout_sizes(real: usize, rotors: usize) -> (usize, usize, usize) {
    let subsystem = 18 * real + 8;
    (
        12 * real,
        subsystem,
        (rotors + 10) * real + 2 * subsystem + 8,
    )
}

/// The C header for `s`.
pub fn header(s: &Settings) -> String {
    let (real, real_size, float) = match s.precision {
        Precision::F32 => ("float", 4, 1),
        Precision::F64 => ("double", 8, 0),
    };
    let (m_size, sub_size, cmd_size) = layout_sizes(real_size, s.rotors);
    let mut statuses = String::new();
    for (i, (name, value, doc)) in STATUSES.iter().enumerate() {
        let comma = if i + 1 < STATUSES.len() { "," } else { "" };
        // Infallible: writing to a String.
        let _ = writeln!(
            statuses,
            "    /** {doc} */\n    QUADCTL_{name} = {value}{comma}"
        );
    }
    let name = &s.name;
    let label = &s.spec_label;
    let precision = s.precision.as_str();
    let id = s.spec_id;
    let ts = s.sample_time;
    let hp = s.hp;
    let points = s.hp + 1;
    let pool = s.pool_size;
    let rotors = s.rotors;
    format!(
        r#"/* @generated by quadctl-ffi's build script from {label} (controller "{name}", {precision});
 * do not edit. docs/c-abi.md describes the interface.
 *
 * quadctl.h: a quadctl controller (MPC + sliding-mode disturbance observer) behind a C ABI.
 * The library holds QUADCTL_POOL_SIZE controllers in static storage: no malloc, no
 * initialisation call. quadctl_open claims one and gives a handle (a small integer, not a
 * pointer); quadctl_step (or quadctl_step_yaw, with a yaw set-point) steps it once every
 * QUADCTL_SAMPLE_TIME seconds; quadctl_close gives it back. Every function returns a
 * quadctl_status; a bad pointer, a wrong preview length, a bad handle or a concurrent call on
 * the same controller is an error code, and on any code but QUADCTL_OK the outputs are left
 * as they were.
 *
 * Frames (docs/model.md): inertial frame with z up, body frame with z along the thrust,
 * Euler angles (roll, pitch, yaw) in the ZYX order; SI units (m, m/s, rad, rad/s, N, N m). */
#ifndef QUADCTL_H
#define QUADCTL_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {{
#endif

/** Version of this interface; quadctl_abi_version() gives the library's. */
#define QUADCTL_ABI_VERSION {ABI_VERSION}u
/** The spec's name. */
#define QUADCTL_SPEC_NAME "{name}"
/** The spec file and precision the library was built from; quadctl_spec_id() gives the
 * library's. A header and library that disagree come from different builds. */
#define QUADCTL_SPEC_ID UINT64_C(0x{id:016x})
/** 1 when quadctl_real is float (precision "f32"), 0 when it is double. */
#define QUADCTL_REAL_IS_FLOAT {float}
/** Sample time Ts, s: call quadctl_step once every Ts. */
#define QUADCTL_SAMPLE_TIME {ts:?}
/** H_p, the translational MPC's prediction horizon, in samples. */
#define QUADCTL_PREVIEW_LEN {hp}
/** Points of the set-point preview a step takes: s_p(k), s_p(k+1), ..., s_p(k+H_p). */
#define QUADCTL_PREVIEW_POINTS {points}
/** Controllers the library holds (the build's QUADCTL_POOL_SIZE). */
#define QUADCTL_POOL_SIZE {pool}
/** Rotors the controller commands, 4, 6 or 8 (the spec's vehicle.layout or [[vehicle.rotor]]
 * tables): quadctl_command.w_cmd holds this many speeds. */
#define QUADCTL_ROTORS {rotors}
/** No controller: quadctl_open never gives it, so a handle variable can start at it. */
#define QUADCTL_INVALID_HANDLE 0u

/** The controller's float type. */
typedef {real} quadctl_real;
/** An open controller: a small integer (slot and generation), not a pointer. A closed
 * controller's handle stays invalid even after its slot is opened again. */
typedef uint32_t quadctl_handle;
/** What a function returns: QUADCTL_OK or one of the negative error codes below. A fixed-size
 * integer, not the enum type, so that the ABI does not depend on the C compiler's enum size. */
typedef int32_t quadctl_status;

/** Status codes. */
enum {{
{statuses}}};

/** Observer kinds (quadctl_set_observer). */
enum {{
    /** MPC alone. */
    QUADCTL_OBSERVER_NONE = 0,
    /** First-order sliding-mode observer. */
    QUADCTL_OBSERVER_SMDO = 1,
    /** Super-twisting observer. */
    QUADCTL_OBSERVER_STSMDO = 2,
    /** Adaptive super-twisting observer. */
    QUADCTL_OBSERVER_ASTSMDO = 3
}};

/** Solve statuses (quadctl_subsystem.solve_status). */
enum {{
    /** Unconstrained optimum. */
    QUADCTL_SOLVE_UNCONSTRAINED = 0,
    /** Constrained optimum; active and iterations are set. */
    QUADCTL_SOLVE_OPTIMAL = 1,
    /** Iteration cap hit; the clipped unconstrained move was used. */
    QUADCTL_SOLVE_ITERATION_LIMIT = 2,
    /** Bounds contradict u(k-1); the fallback was used. */
    QUADCTL_SOLVE_INFEASIBLE = 3,
    /** A general-purpose solver failed (not in generated controllers). */
    QUADCTL_SOLVE_SOLVER_FAILED = 4,
    /** Inputs not finite; a zero move was applied and the state kept. */
    QUADCTL_SOLVE_INVALID_INPUT = 5
}};

/** Command statuses (quadctl_command.status). */
enum {{
    /** Normal operation. */
    QUADCTL_COMMAND_OK = 0,
    /** The measurement was not finite or absurd: the command is the safe one (level hover at
     * the nominal mass) and the controller's state was left untouched. */
    QUADCTL_COMMAND_INVALID_MEASUREMENT = 1,
    /** The yaw set-point was no heading (not finite, or past +-1e6 rad): the measured heading
     * was held; a command to fly, not to trust. */
    QUADCTL_COMMAND_INVALID_PREVIEW = 2
}};

/** What the controller measures at a sample. */
typedef struct quadctl_measurement {{
    /** Position in the inertial frame (z up), m. */
    quadctl_real p[3];
    /** Inertial velocity, m/s. */
    quadctl_real v[3];
    /** Euler angles (roll, pitch, yaw), ZYX, rad; the yaw unwrapped (continuous). */
    quadctl_real eta[3];
    /** Body rates (p, q, r), rad/s. */
    quadctl_real omega[3];
}} quadctl_measurement;

/** Diagnostics of one subsystem (translation or rotation) at one sample. */
typedef struct quadctl_subsystem {{
    /** First move du(k|k). */
    quadctl_real du[3];
    /** MPC output u_mpc(k) = u_mpc(k-1) + du(k|k). */
    quadctl_real u_mpc[3];
    /** Disturbance estimate (pseudo-acceleration units). */
    quadctl_real d_hat[3];
    /** Observer gain alpha1 per axis. */
    quadctl_real alpha1[3];
    /** Observer gain alpha2 per axis. */
    quadctl_real alpha2[3];
    /** Sliding variable sigma per axis. */
    quadctl_real sigma[3];
    /** QUADCTL_SOLVE_*. */
    uint32_t solve_status;
    /** Active constraints at the optimum (QUADCTL_SOLVE_OPTIMAL), else 0. */
    uint16_t active;
    /** Solver iterations (QUADCTL_SOLVE_OPTIMAL), else 0. */
    uint16_t iterations;
}} quadctl_subsystem;

/** What the controller commands at a sample (held until the next one). */
typedef struct quadctl_command {{
    /** Rotor speed commands, rad/s, after the speed limit; w_cmd[i] is rotor i+1 of the spec
     * (rotor order: docs/c-abi.md). */
    quadctl_real w_cmd[QUADCTL_ROTORS];
    /** Thrust magnitude T, N. */
    quadctl_real thrust;
    /** Body moment M, N m. */
    quadctl_real moment[3];
    /** Attitude command (roll, pitch, yaw), rad; the yaw is 0 from quadctl_step, the
     * commanded heading from quadctl_step_yaw. */
    quadctl_real eta_c[3];
    /** Desired force in the inertial frame, N. */
    quadctl_real force[3];
    /** Translational diagnostics. */
    quadctl_subsystem translation;
    /** Rotational diagnostics. */
    quadctl_subsystem rotation;
    /** QUADCTL_COMMAND_*. */
    uint32_t status;
    /** Rotors whose requested force was out of range, bit i for rotor i+1 (bits from
     * QUADCTL_ROTORS up are 0): 4 rotors clip it to 0 or the limit; 6 or 8 shed the yaw
     * first, then clip (docs/model.md, "Rotor allocation"). */
    uint32_t saturated;
}} quadctl_command;

#if defined(__cplusplus)
#define QUADCTL_STATIC_ASSERT(c, m) static_assert(c, m);
#elif defined(__STDC_VERSION__) && __STDC_VERSION__ >= 201112L
#define QUADCTL_STATIC_ASSERT(c, m) _Static_assert(c, m);
#else /* C99: no static assertions */
#define QUADCTL_STATIC_ASSERT(c, m)
#endif
QUADCTL_STATIC_ASSERT(sizeof(quadctl_measurement) == {m_size}, "quadctl_measurement layout")
QUADCTL_STATIC_ASSERT(sizeof(quadctl_subsystem) == {sub_size}, "quadctl_subsystem layout")
QUADCTL_STATIC_ASSERT(sizeof(quadctl_command) == {cmd_size}, "quadctl_command layout")

/** QUADCTL_ABI_VERSION of the header the library was built with. */
uint32_t quadctl_abi_version(void);

/** QUADCTL_SPEC_ID of the header the library was built with. */
uint64_t quadctl_spec_id(void);

/** Ts, s (QUADCTL_SAMPLE_TIME). */
double quadctl_sample_time(void);

/** H_p (QUADCTL_PREVIEW_LEN); a step takes H_p + 1 points. */
uint32_t quadctl_preview_len(void);

/** Controllers in the pool (QUADCTL_POOL_SIZE). */
uint32_t quadctl_pool_size(void);

/** Rotors the controller commands (QUADCTL_ROTORS), the length of quadctl_command.w_cmd. */
uint32_t quadctl_rotors(void);

/** Claim a controller of the pool, at rest (u(k-1) = 0, observers reset, the spec's observer),
 * and write its handle to *handle.
 * QUADCTL_ERR_NULL, QUADCTL_ERR_MISALIGNED: handle; QUADCTL_ERR_POOL_EXHAUSTED: every
 * controller is open. */
quadctl_status quadctl_open(quadctl_handle *handle);

/** Give the controller back to the pool; its handle is invalid from now on.
 * QUADCTL_ERR_BAD_HANDLE, QUADCTL_ERR_BUSY. */
quadctl_status quadctl_close(quadctl_handle handle);

/** One controller step at sample k. preview holds preview_points points, which must be
 * QUADCTL_PREVIEW_POINTS, as 3 * preview_points reals x, y, z, x, y, z, ...: point 0 is
 * s_p(k), point i is s_p(k+i), in the inertial frame, m (a quadctl_real sp[N][3] passes as
 * sp[k] or &sp[k][0]). On QUADCTL_OK the command is in *command; a measurement that is not
 * finite or absurd still gives QUADCTL_OK, with the safe command and command->status =
 * QUADCTL_COMMAND_INVALID_MEASUREMENT. *command may overlap the inputs.
 * Errors, checked in this order: QUADCTL_ERR_NULL, QUADCTL_ERR_MISALIGNED (any pointer),
 * QUADCTL_ERR_PREVIEW_LENGTH, QUADCTL_ERR_BAD_HANDLE, QUADCTL_ERR_BUSY; the controller does not
 * step on an error. */
quadctl_status quadctl_step(quadctl_handle handle,
                            const quadctl_measurement *measurement,
                            const quadctl_real *preview,
                            size_t preview_points,
                            quadctl_command *command);

/** quadctl_step with a yaw set-point. yaw holds yaw_points reals, which must be
 * QUADCTL_PREVIEW_POINTS: yaw[i] is the desired heading psi_d(k+i), rad, unwrapped (it may run
 * past +-pi; the attitude command turns the short way to it, docs/model.md "Yaw set-point").
 * preview is as for quadctl_step; command->eta_c[2] is the commanded heading. *command may
 * overlap the inputs.
 * Errors, checked in this order: QUADCTL_ERR_NULL, QUADCTL_ERR_MISALIGNED (any pointer),
 * QUADCTL_ERR_PREVIEW_LENGTH (preview_points or yaw_points), QUADCTL_ERR_BAD_HANDLE,
 * QUADCTL_ERR_BUSY; the controller does not step on an error. */
quadctl_status quadctl_step_yaw(quadctl_handle handle,
                                const quadctl_measurement *measurement,
                                const quadctl_real *preview,
                                size_t preview_points,
                                const quadctl_real *yaw,
                                size_t yaw_points,
                                quadctl_command *command);

/** The safe command (level hover at the nominal mass, status
 * QUADCTL_COMMAND_INVALID_MEASUREMENT), what a flight stack can fly when it has no valid
 * measurement; the controller's state is not touched.
 * QUADCTL_ERR_NULL, QUADCTL_ERR_MISALIGNED, QUADCTL_ERR_BAD_HANDLE, QUADCTL_ERR_BUSY. */
quadctl_status quadctl_safe_command(quadctl_handle handle, quadctl_command *command);

/** Back to the state after quadctl_open (u(k-1) = 0, observers at rest), keeping the observer
 * kind. QUADCTL_ERR_BAD_HANDLE, QUADCTL_ERR_BUSY. */
quadctl_status quadctl_reset(quadctl_handle handle);

/** Switch the observer (QUADCTL_OBSERVER_*); resets both observers.
 * QUADCTL_ERR_INVALID_ARGUMENT, QUADCTL_ERR_BAD_HANDLE, QUADCTL_ERR_BUSY. */
quadctl_status quadctl_set_observer(quadctl_handle handle, uint32_t kind);

/** A status code's name ("QUADCTL_OK", ...; "unknown" for any other value), a static string. */
const char *quadctl_status_str(quadctl_status status);

#ifdef __cplusplus
}}
#endif

#endif /* QUADCTL_H */
"#
    )
}
