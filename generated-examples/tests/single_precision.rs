//! The f32 build of the paper spec flies the paper scenario as the f64 one does: the emitted
//! single-precision module (constants and runtime kernels in f32, measurements rounded to
//! f32 at its input) tracks the 100 s orbit with ISE and IAE within 1 % of the f64 module's
//! for MPC and MPC+STSMDO. The chattering observers (SMDO, ASTSMDO) settle into a different
//! switching pattern under any perturbation of their inputs (f64 fed f32-rounded measurements
//! moves ASTSMDO's IAE by ≈ 2 %), so for them the test holds f32 to 25 %.

use quadctl_runtime::{Core, ObserverKind};
use quadctl_sim::{run, Narrow, RunOptions};
use quadctl_spec::Scenario;

// Test fixtures: only their laws and parameters are used here.
#[allow(dead_code)]
mod same {
    include!(concat!(env!("OUT_DIR"), "/same_paper_f64.rs"));
    include!(concat!(env!("OUT_DIR"), "/same_paper_f32.rs"));
}

#[test]
fn f32_tracks_the_paper_orbit_as_f64_does() {
    let scenario = Scenario::paper();
    let options = RunOptions::default();
    for (kind, tol) in [
        (ObserverKind::None, 0.01),
        (ObserverKind::Smdo, 0.25),
        (ObserverKind::Stsmdo, 0.01),
        (ObserverKind::Astsmdo, 0.25),
    ] {
        let mut p64 = same::paper_f64::PARAMS;
        p64.observer.kind = kind;
        let mut p32 = same::paper_f32::PARAMS;
        p32.observer.kind = kind;
        let mut c64 = Core::new(
            p64,
            same::paper_f64::TranslationMpc::new(),
            same::paper_f64::RotationMpc::new(),
        );
        let c32 = Core::new(
            p32,
            same::paper_f32::TranslationMpc::new(),
            same::paper_f32::RotationMpc::new(),
        );
        let mut c32 = Narrow::new(c32, same::paper_f64::TS);
        let a = run(&mut c64, &scenario, &options).expect("flies");
        let b = run(&mut c32, &scenario, &options).expect("flies");
        assert!(
            !a.diverged && !b.diverged,
            "{kind:?}: {:?} {:?}",
            a.reason,
            b.reason
        );
        let (ma, mb) = (&a.metrics, &b.metrics);
        eprintln!(
            "{kind:?}: ISE f64 {:.6} f32 {:.6} ({:+.3e}); IAE f64 {:.6} f32 {:.6} ({:+.3e})",
            ma.ise,
            mb.ise,
            mb.ise / ma.ise - 1.0,
            ma.iae,
            mb.iae,
            mb.iae / ma.iae - 1.0
        );
        assert!(
            (mb.ise - ma.ise).abs() <= tol * ma.ise,
            "{kind:?}: ISE {} (f32) vs {} (f64)",
            mb.ise,
            ma.ise
        );
        assert!(
            (mb.iae - ma.iae).abs() <= tol * ma.iae,
            "{kind:?}: IAE {} (f32) vs {} (f64)",
            mb.iae,
            ma.iae
        );
    }
}
