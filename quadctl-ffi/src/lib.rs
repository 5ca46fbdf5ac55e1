//! quadctl-ffi: a quadctl controller behind a C ABI, as a `staticlib` with a generated header.
//!
//! The build script compiles one spec (`QUADCTL_SPEC`, default `specs/paper.toml`) into the
//! module [`spec`], at the spec's precision (or `QUADCTL_PRECISION`), and writes `quadctl.h`
//! for it. The library holds [`POOL_SIZE`] controllers in static storage (`QUADCTL_POOL_SIZE`,
//! default 1): no allocation, no initialisation call, nothing for C to size. C claims one with
//! [`quadctl_open`], which gives a handle (a small integer, not a pointer), steps it with
//! [`quadctl_step`] (or [`quadctl_step_yaw`], with a yaw set-point) and gives it back with
//! [`quadctl_close`]. The spec's rotor count, 4, 6 or 8, is the library's ([`ROTORS`],
//! `QUADCTL_ROTORS` in C): the length of the command's `w_cmd`. Null or misaligned pointers, a
//! preview of the wrong length, a bad handle and a concurrent call on the same controller are
//! error codes ([`Status`]), never undefined behaviour. `docs/c-abi.md` has the C side.
//!
//! The commands are those of the Rust API ([`quadctl_runtime::Controller::step`] and
//! [`quadctl_runtime::Controller::step_with_yaw`] on [`spec::controller()`]) bit for bit; the
//! crate's tests check it from C programs.
//!
//! The same functions called from Rust, a step of the paper controller at hover:
//!
//! ```
//! use quadctl_ffi::abi::{Command, Measurement, Status, COMMAND_OK};
//! use quadctl_ffi::{quadctl_close, quadctl_open, quadctl_step, Real, PREVIEW_POINTS};
//!
//! let mut handle = 0;
//! // SAFETY: a valid, aligned place for the handle.
//! assert_eq!(unsafe { quadctl_open(&mut handle) }, Status::Ok as i32);
//!
//! let hover: [Real; 3] = [0.0, 5.0, 2.0];
//! let measurement = Measurement { p: hover, ..Measurement::default() };
//! let preview = [hover; PREVIEW_POINTS];
//! let mut command = Command::default();
//! // SAFETY: the pointers are valid and aligned; the preview holds `PREVIEW_POINTS` points.
//! let status = unsafe {
//!     quadctl_step(handle, &measurement, preview.as_flattened().as_ptr(), preview.len(), &mut command)
//! };
//! assert_eq!(status, Status::Ok as i32);
//! assert_eq!(command.status, COMMAND_OK);
//! assert!(command.w_cmd.iter().all(|w| *w > 0.0));
//!
//! // A preview one point short is refused, and the controller does not step.
//! // SAFETY: as above, with one point fewer.
//! let status =
//!     unsafe { quadctl_step(handle, &measurement, preview.as_flattened().as_ptr(), 1, &mut command) };
//! assert_eq!(Status::from_code(status), Some(Status::PreviewLength));
//!
//! assert_eq!(quadctl_close(handle), Status::Ok as i32);
//! assert_eq!(quadctl_close(handle), Status::BadHandle as i32);
//! ```
//!
//! `no_std` on every target; on hosted ones the library links `std`, whose panic handler a
//! `staticlib` needs and no path of the controller reaches. On bare metal the feature
//! `panic-handler` (default) provides one that traps.
#![no_std]
#![warn(missing_docs)]
#![deny(unsafe_op_in_unsafe_fn, clippy::undocumented_unsafe_blocks)]
// No panic paths: indexing through iterators or `get`, no unwrap or expect.
#![cfg_attr(
    not(test),
    deny(
        clippy::indexing_slicing,
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic
    )
)]

#[cfg(not(target_os = "none"))]
extern crate std;

pub mod abi;
mod pool;

include!(concat!(env!("OUT_DIR"), "/settings.rs"));
include!(concat!(env!("OUT_DIR"), "/spec.rs"));

use core::ffi::c_char;

use abi::{Command, Measurement, Status};
use quadctl_runtime::{Controller, ObserverKind};

/// Points of the preview a step takes, H_p + 1 (`QUADCTL_PREVIEW_POINTS` in C).
pub const PREVIEW_POINTS: usize = spec::TRANSLATION_HP + 1;

// The counts the build script admits; `saturated` has a bit for each rotor. That `ROTORS` is
// the generated controller's count is checked by the types (`abi::Command::from`).
const _: () = assert!(ROTORS == 4 || ROTORS == 6 || ROTORS == 8);

/// The handle no controller has (`QUADCTL_INVALID_HANDLE`).
pub const INVALID_HANDLE: u32 = 0;

/// The C header for this build's settings (also `OUT_DIR/quadctl.h`).
pub const HEADER: &str = include_str!(concat!(env!("OUT_DIR"), "/quadctl.h"));

fn code(result: Result<(), Status>) -> i32 {
    match result {
        Ok(()) => Status::Ok as i32,
        Err(s) => s as i32,
    }
}

/// `Err(Null)` or `Err(Misaligned)` unless `p` may be dereferenced as a `T` as far as its
/// address tells.
fn check_ptr<T>(p: *const T) -> Result<(), Status> {
    if p.is_null() {
        Err(Status::Null)
    } else if !p.is_aligned() {
        Err(Status::Misaligned)
    } else {
        Ok(())
    }
}

/// `QUADCTL_ABI_VERSION` of the header the library was built with.
#[no_mangle]
pub extern "C" fn quadctl_abi_version() -> u32 {
    ABI_VERSION
}

/// `QUADCTL_SPEC_ID` of the header the library was built with.
#[no_mangle]
pub extern "C" fn quadctl_spec_id() -> u64 {
    SPEC_ID
}

/// Ts, s.
#[no_mangle]
pub extern "C" fn quadctl_sample_time() -> f64 {
    spec::TS
}

/// H_p: a step takes H_p + 1 preview points.
#[no_mangle]
pub extern "C" fn quadctl_preview_len() -> u32 {
    // Always fits: codegen refuses a horizon whose constants exceed 2 MiB long before.
    u32::try_from(spec::TRANSLATION_HP).unwrap_or(u32::MAX)
}

/// Controllers in the pool.
#[no_mangle]
pub extern "C" fn quadctl_pool_size() -> u32 {
    // At most 255 (checked at build time).
    u32::try_from(POOL_SIZE).unwrap_or(u32::MAX)
}

/// Rotors the controller commands: the length of `w_cmd` ([`ROTORS`], 4, 6 or 8).
#[no_mangle]
pub extern "C" fn quadctl_rotors() -> u32 {
    // 4, 6 or 8 (checked at build time).
    u32::try_from(ROTORS).unwrap_or(u32::MAX)
}

/// Claim a controller of the pool, at rest, and write its handle to `*handle`.
///
/// # Safety
/// `handle`, when not null and aligned, must be valid for a write of a `u32`.
#[no_mangle]
pub unsafe extern "C" fn quadctl_open(handle: *mut u32) -> i32 {
    code(check_ptr(handle).and_then(|()| {
        let h = pool::open()?;
        // SAFETY: not null and aligned (checked above), valid for writes (the caller's
        // contract).
        unsafe { handle.write(h) };
        Ok(())
    }))
}

/// Give the controller of `handle` back to the pool; the handle is invalid from now on.
#[no_mangle]
pub extern "C" fn quadctl_close(handle: u32) -> i32 {
    code(pool::close(handle))
}

/// One step of the controller of `handle`: [`Controller::step`] with the measurement and the
/// preview, the command written to `*command`.
///
/// Errors, in this order: [`Status::Null`], [`Status::Misaligned`] (any pointer),
/// [`Status::PreviewLength`] (`preview_points` ≠ [`PREVIEW_POINTS`]), [`Status::BadHandle`],
/// [`Status::Busy`]; on an error the controller does not step and `*command` is not written.
///
/// # Safety
/// When not null and aligned, `measurement` must be valid for a read of a [`Measurement`],
/// `preview` for reads of `3 * preview_points` reals (point i at `preview[3 * i..3 * i + 3]`),
/// neither written during the call, and
/// `command` valid for a write of a [`Command`] (it may overlap the inputs).
#[no_mangle]
pub unsafe extern "C" fn quadctl_step(
    handle: u32,
    measurement: *const Measurement,
    preview: *const Real,
    preview_points: usize,
    command: *mut Command,
) -> i32 {
    // SAFETY: the caller's contract is `checked_step`'s, without a yaw preview.
    unsafe { checked_step(handle, measurement, preview, preview_points, None, command) }
}

/// One step with a yaw set-point: [`Controller::step_with_yaw`] with the measurement, the
/// preview and the yaw preview `yaw` (ψ_d(k), ψ_d(k+1), …, ψ_d(k+H_p), rad, unwrapped), the
/// command written to `*command`.
///
/// Errors, in this order: [`Status::Null`], [`Status::Misaligned`] (any pointer),
/// [`Status::PreviewLength`] (`preview_points` or `yaw_points` ≠ [`PREVIEW_POINTS`]),
/// [`Status::BadHandle`], [`Status::Busy`]; on an error the controller does not step and
/// `*command` is not written.
///
/// # Safety
/// As [`quadctl_step`]; besides, when not null and aligned, `yaw` must be valid for reads of
/// `yaw_points` reals, not written during the call (`command` may overlap it too).
#[no_mangle]
pub unsafe extern "C" fn quadctl_step_yaw(
    handle: u32,
    measurement: *const Measurement,
    preview: *const Real,
    preview_points: usize,
    yaw: *const Real,
    yaw_points: usize,
    command: *mut Command,
) -> i32 {
    // SAFETY: the caller's contract is `checked_step`'s, with the yaw preview.
    unsafe {
        checked_step(
            handle,
            measurement,
            preview,
            preview_points,
            Some((yaw, yaw_points)),
            command,
        )
    }
}

/// [`quadctl_step`] (`yaw` = `None`) and [`quadctl_step_yaw`] (`Some((yaw, yaw_points))`).
///
/// # Safety
/// When not null and aligned, `measurement` must be valid for a read of a [`Measurement`],
/// `preview` for reads of `3 * preview_points` reals, the yaw pointer for reads of
/// `yaw_points` reals, none written during the call, and `command` valid for a write of a
/// [`Command`].
unsafe fn checked_step(
    handle: u32,
    measurement: *const Measurement,
    preview: *const Real,
    preview_points: usize,
    yaw: Option<(*const Real, usize)>,
    command: *mut Command,
) -> i32 {
    let length = |n: usize| {
        if n == PREVIEW_POINTS {
            Ok(())
        } else {
            Err(Status::PreviewLength)
        }
    };
    let checked = check_ptr(measurement)
        .and(check_ptr(preview))
        .and(yaw.map_or(Ok(()), |(y, _)| check_ptr(y)))
        .and(check_ptr(command.cast_const()))
        .and(length(preview_points))
        .and(yaw.map_or(Ok(()), |(_, n)| length(n)));
    code(checked.and_then(|()| {
        let mut held = pool::hold(handle)?;
        // SAFETY: not null and aligned (checked above), valid for reads (the caller's
        // contract); read by value, so no reference into C memory outlives this line.
        let m = quadctl_runtime::Measurement::from(unsafe { &measurement.read() });
        // SAFETY: not null and aligned for `Real`, so for `[Real; 3]` (same alignment)
        // (checked); `PREVIEW_POINTS` points of three reals (checked: a few KiB at most, far
        // below isize::MAX) valid for reads without writes during the call (the caller's
        // contract).
        let preview =
            unsafe { core::slice::from_raw_parts(preview.cast::<[Real; 3]>(), preview_points) };
        let out = match yaw {
            None => held.controller().step(&m, preview),
            Some((yaw, yaw_points)) => {
                // SAFETY: not null and aligned (checked); `PREVIEW_POINTS` reals (checked)
                // valid for reads without writes during the call (the caller's contract).
                let yaw = unsafe { core::slice::from_raw_parts(yaw, yaw_points) };
                held.controller().step_with_yaw(&m, preview, yaw)
            }
        };
        let out = Command::from(&out);
        // SAFETY: not null and aligned (checked), valid for writes (the caller's contract);
        // the inputs are not used past the step, so a `command` that overlaps them is fine.
        unsafe { command.write(out) };
        Ok(())
    }))
}

/// The safe command of the controller of `handle` (level hover at the nominal mass, status
/// [`abi::COMMAND_INVALID_MEASUREMENT`]) into `*command`; the controller's state is not touched.
///
/// # Safety
/// `command`, when not null and aligned, must be valid for a write of a [`Command`].
#[no_mangle]
pub unsafe extern "C" fn quadctl_safe_command(handle: u32, command: *mut Command) -> i32 {
    code(check_ptr(command.cast_const()).and_then(|()| {
        let mut held = pool::hold(handle)?;
        let out = Command::from(&held.controller().safe_command());
        // SAFETY: not null and aligned (checked above), valid for writes (the caller's
        // contract).
        unsafe { command.write(out) };
        Ok(())
    }))
}

/// Back to the state after [`quadctl_open`], keeping the observer kind ([`Controller::reset`]).
#[no_mangle]
pub extern "C" fn quadctl_reset(handle: u32) -> i32 {
    code(pool::hold(handle).map(|mut held| held.controller().reset()))
}

/// Switch the observer (`kind`: 0 none, 1 SMDO, 2 STSMDO, 3 ASTSMDO, the order of
/// [`ObserverKind::ALL`]); resets both observers.
#[no_mangle]
pub extern "C" fn quadctl_set_observer(handle: u32, kind: u32) -> i32 {
    let kind = usize::try_from(kind)
        .ok()
        .and_then(|i| ObserverKind::ALL.get(i).copied())
        .ok_or(Status::InvalidArgument);
    code(
        kind.and_then(|kind| {
            pool::hold(handle).map(|mut held| held.controller().set_observer(kind))
        }),
    )
}

/// The name of a status code's C constant (`"QUADCTL_OK"`, ...), `"unknown"` for a code the
/// API never returns; a static, NUL-terminated string.
#[no_mangle]
pub extern "C" fn quadctl_status_str(status: i32) -> *const c_char {
    match Status::from_code(status) {
        Some(s) => s.name().as_ptr(),
        None => c"unknown".as_ptr(),
    }
}

/// On bare metal, a panic traps: no path of the controller panics, and a `staticlib` needs a
/// handler all the same.
#[cfg(all(target_os = "none", feature = "panic-handler"))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    #[cfg(target_arch = "arm")]
    // SAFETY: `udf` raises an undefined-instruction fault (a HardFault on Cortex-M) and never
    // returns; it touches no memory.
    unsafe {
        core::arch::asm!("udf #0", options(noreturn, nomem, nostack))
    }
    #[cfg(not(target_arch = "arm"))]
    loop {
        core::hint::spin_loop();
    }
}
