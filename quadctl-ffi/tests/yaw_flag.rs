//! A yaw set-point that is no heading, through the C ABI: the command holds the measured
//! heading and says so in its status, as the Rust `Command::preview_mismatch` does.

use quadctl_ffi::abi::{Command, Measurement, Status, COMMAND_INVALID_PREVIEW, COMMAND_OK};
use quadctl_ffi::{quadctl_close, quadctl_open, quadctl_step_yaw, Real, PREVIEW_POINTS};

/// One step at hover facing 0.2 rad, with every yaw point `psi`.
fn step(psi: Real) -> Command {
    let mut handle = 0;
    // SAFETY: a valid, aligned place for the handle.
    assert_eq!(unsafe { quadctl_open(&mut handle) }, Status::Ok as i32);
    let hover: [Real; 3] = [0.0, 5.0, 2.0];
    let measurement = Measurement {
        p: hover,
        eta: [0.0, 0.0, 0.2],
        ..Measurement::default()
    };
    let preview = [hover; PREVIEW_POINTS];
    let yaw = [psi; PREVIEW_POINTS];
    let mut command = Command::default();
    // SAFETY: valid, aligned pointers; the preview and the yaw hold `PREVIEW_POINTS` points.
    let status = unsafe {
        quadctl_step_yaw(
            handle,
            &measurement,
            preview.as_flattened().as_ptr(),
            preview.len(),
            yaw.as_ptr(),
            yaw.len(),
            &mut command,
        )
    };
    assert_eq!(status, Status::Ok as i32);
    assert_eq!(quadctl_close(handle), Status::Ok as i32);
    command
}

#[test]
fn a_yaw_that_is_no_heading_is_flagged_and_the_heading_held() {
    let good = step(0.2);
    assert_eq!(good.status, COMMAND_OK);
    for bad in [Real::NAN, Real::INFINITY, -1e7] {
        let cmd = step(bad);
        assert_eq!(cmd.status, COMMAND_INVALID_PREVIEW, "yaw {bad}");
        // Held: the same command as asking for the measured heading, 0.2 rad.
        assert_eq!(cmd.eta_c, good.eta_c, "yaw {bad}");
        assert_eq!(cmd.w_cmd, good.w_cmd, "yaw {bad}");
    }
}
