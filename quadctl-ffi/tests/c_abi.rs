//! The C ABI from C: `tests/c/flight.c`, compiled by the system C compiler against this build's
//! staticlib and header, steps the controller through the firmware's recorded paper flight
//! (`firmware/src/sequence.rs`, written by `cargo xtask record`) once per observer and prints
//! every command's bits; they must be those of the Rust API (`Controller::step` on
//! `spec::controller()`) on the same inputs, bit for bit. The program also takes every error
//! path and prints the status it got.

use std::path::{Path, PathBuf};
use std::process::Command;

use quadctl_ffi::abi::Status;
use quadctl_ffi::{spec, Real, PREVIEW_POINTS};
use quadctl_runtime::{
    Command as RustCommand, CommandStatus, Controller, ObserverKind, Real as _, SolveStatus,
    SubsystemDiagnostics,
};

#[path = "../../firmware/src/sequence.rs"]
#[rustfmt::skip]
#[allow(clippy::large_const_arrays, dead_code)]
mod sequence;

/// The sample whose measurement is made NaN: the safe command, the state left as it was.
const INVALID_STEP: usize = 50;

/// The staticlib cargo built for this test: the newest `libquadctl_ffi-<hash>.a` in the test's
/// own `target/<profile>/deps` (cargo builds the lib with every crate type for the tests, but
/// copies it to `target/<profile>/` only for `cargo build`). The program's check of the spec id
/// and pool size below tells a staticlib of other settings.
fn staticlib() -> PathBuf {
    let exe = std::env::current_exe().expect("the test's path");
    let deps = exe
        .parent()
        .expect("the test binary sits in target/<profile>/deps");
    let (prefix, suffix) = if cfg!(windows) {
        ("quadctl_ffi-", ".lib")
    } else {
        ("libquadctl_ffi-", ".a")
    };
    let newest = std::fs::read_dir(deps)
        .expect("read the deps directory")
        .filter_map(Result::ok)
        .filter(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            name.starts_with(prefix) && name.ends_with(suffix)
        })
        .filter_map(|e| Some((e.metadata().ok()?.modified().ok()?, e.path())))
        .max();
    match newest {
        Some((_, path)) => path,
        None => panic!(
            "no {prefix}*{suffix} in {}: cargo builds it with the test (crate-type staticlib)",
            deps.display()
        ),
    }
}

/// What a staticlib that links std needs from the system (`--print native-static-libs`).
fn native_libs() -> &'static [&'static str] {
    if cfg!(target_os = "linux") {
        &[
            "-lgcc_s",
            "-lutil",
            "-lrt",
            "-lpthread",
            "-lm",
            "-ldl",
            "-lc",
        ]
    } else if cfg!(target_os = "macos") {
        &["-lSystem", "-lc", "-lm"]
    } else {
        panic!("this test knows the native libraries of Linux and macOS only")
    }
}

/// A fresh directory for this test's files.
fn work_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("quadctl-ffi")
        .join(format!("{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create the work directory");
    dir
}

fn compiler(var: &str, default: &str) -> String {
    std::env::var(var)
        .ok()
        .filter(|c| !c.is_empty())
        .unwrap_or_else(|| default.to_string())
}

fn run(cmd: &mut Command) -> String {
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("cannot run {cmd:?}: {e}"));
    assert!(
        out.status.success(),
        "{cmd:?} failed ({}):\n{}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("UTF-8 output")
}

/// The bits of a real as the C program prints them.
fn bits(x: Real) -> String {
    // `Real` is f32 or f64: widen exactly, print the bits of the original width.
    let wide = x.to_f64();
    if std::mem::size_of::<Real>() == 4 {
        format!("{:08x}", (wide as f32).to_bits())
    } else {
        format!("{:016x}", wide.to_bits())
    }
}

fn solve_words(s: SolveStatus) -> (u32, u16, u16) {
    match s {
        SolveStatus::Unconstrained => (0, 0, 0),
        SolveStatus::Optimal { active, iterations } => (1, active, iterations),
        SolveStatus::IterationLimit => (2, 0, 0),
        SolveStatus::Infeasible => (3, 0, 0),
        SolveStatus::SolverFailed => (4, 0, 0),
        SolveStatus::InvalidInput => (5, 0, 0),
    }
}

fn subsystem_words(d: &SubsystemDiagnostics<Real>, out: &mut Vec<String>) {
    for a in [&d.du, &d.u_mpc, &d.d_hat, &d.alpha1, &d.alpha2, &d.sigma] {
        out.extend(a.iter().map(|x| bits(*x)));
    }
    let (kind, active, iterations) = solve_words(d.status);
    out.extend([kind.to_string(), active.to_string(), iterations.to_string()]);
}

/// A Rust command in the C program's words, straight from the runtime's `Command` (not through
/// the crate's conversion, which the comparison tests too).
fn command_words<const N: usize>(c: &RustCommand<Real, N>) -> String {
    let mut w = Vec::new();
    w.extend(c.w_cmd.iter().map(|x| bits(*x)));
    w.push(bits(c.thrust));
    for a in [&c.moment, &c.eta_c, &c.force] {
        w.extend(a.iter().map(|x| bits(*x)));
    }
    subsystem_words(&c.translation, &mut w);
    subsystem_words(&c.rotation, &mut w);
    let status = match c.status {
        CommandStatus::Ok => 0,
        CommandStatus::InvalidMeasurement => 1,
    };
    w.push(status.to_string());
    w.push(c.saturated.to_string());
    w.join(" ")
}

/// The recorded flight in `Real`, rounded to nearest for an f32 build, with a NaN at
/// [`INVALID_STEP`]; as many steps as have a full preview.
fn flight() -> (Vec<[Real; 12]>, Vec<[Real; 3]>) {
    let narrow = |x: f64| Real::from_f64(x);
    let points: Vec<[Real; 3]> = sequence::PAPER_SETPOINTS
        .iter()
        .map(|p| p.map(narrow))
        .collect();
    let steps = sequence::PAPER_STEPS.min((points.len() + 1).saturating_sub(PREVIEW_POINTS));
    assert!(
        steps > INVALID_STEP + 10,
        "the recorded flight has too few set-points for H_p = {}",
        PREVIEW_POINTS - 1
    );
    let mut ms: Vec<[Real; 12]> = sequence::PAPER_MEASUREMENTS[..steps]
        .iter()
        .map(|m| m.map(narrow))
        .collect();
    ms[INVALID_STEP][4] = Real::from_f64(f64::NAN);
    (ms, points)
}

fn input_file(ms: &[[Real; 12]], points: &[[Real; 3]]) -> String {
    let mut s = format!("{} {}\n", ms.len(), points.len());
    for row in ms {
        s.push_str(&row.iter().map(|x| bits(*x)).collect::<Vec<_>>().join(" "));
        s.push('\n');
    }
    for row in points {
        s.push_str(&row.iter().map(|x| bits(*x)).collect::<Vec<_>>().join(" "));
        s.push('\n');
    }
    s
}

/// The roll rate of the C program's saturating step (`ROLL_RATE` in `tests/c/flight.c`).
const ROLL_RATE: f64 = 30.0;

/// What the Rust API gives for the same flight, in the C program's lines, and (the third) the
/// saturating step after the flight.
fn rust_lines(ms: &[[Real; 12]], points: &[[Real; 3]]) -> (String, Vec<String>, String) {
    let mut c = spec::controller();
    let safe = format!("SAFE {}", command_words(&c.safe_command()));
    let mut lines = Vec::new();
    // The spec's observer, then every kind in the order of ObserverKind::ALL.
    let runs = std::iter::once(None).chain(ObserverKind::ALL.into_iter().map(Some));
    for (run, kind) in runs.enumerate() {
        if let Some(kind) = kind {
            c.set_observer(kind);
            c.reset();
        }
        for (k, m) in ms.iter().enumerate() {
            let m = quadctl_runtime::Measurement {
                p: [m[0], m[1], m[2]],
                v: [m[3], m[4], m[5]],
                eta: [m[6], m[7], m[8]],
                omega: [m[9], m[10], m[11]],
            };
            let cmd = c.step(&m, &points[k..k + PREVIEW_POINTS]);
            assert!(!cmd.preview_mismatch);
            lines.push(format!("S {run} {k} {}", command_words(&cmd)));
        }
    }
    let m = &ms[0];
    let rolling = quadctl_runtime::Measurement {
        p: [m[0], m[1], m[2]],
        v: [m[3], m[4], m[5]],
        eta: [m[6], m[7], m[8]],
        omega: [Real::from_f64(ROLL_RATE), m[10], m[11]],
    };
    c.reset();
    let cmd = c.step(&rolling, &points[..PREVIEW_POINTS]);
    let saturating = format!("X {}", command_words(&cmd));
    (safe, lines, saturating)
}

/// The rotor count of the spec this build is of (`SPEC_FILE`, relative to the workspace root
/// unless absolute), read by the spec loader rather than the build script; checked against
/// `QUADCTL_EXPECT_ROTORS` when that is set (`.ci/ffi.sh` sets it for its six-rotor build, so
/// that a build of another spec cannot pass for it).
fn spec_rotors() -> usize {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let path = root.join(quadctl_ffi::SPEC_FILE);
    let spec = quadctl_spec::load_spec(&path).unwrap_or_else(|e| panic!("{e:?}"));
    let n = spec.vehicle.rotors.len();
    if let Some(want) = std::env::var("QUADCTL_EXPECT_ROTORS")
        .ok()
        .filter(|v| !v.is_empty())
    {
        assert_eq!(
            n.to_string(),
            want,
            "{}: QUADCTL_EXPECT_ROTORS",
            quadctl_ffi::SPEC_FILE
        );
    }
    n
}

#[test]
fn c_program_gives_the_rust_commands_bit_for_bit() {
    let dir = work_dir("flight");
    std::fs::write(dir.join("quadctl.h"), quadctl_ffi::HEADER).unwrap();
    let exe = dir.join("flight");
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/c/flight.c");
    run(Command::new(compiler("CC", "cc"))
        .args([
            "-std=c11",
            "-O2",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
        ])
        .arg("-I")
        .arg(&dir)
        .arg(&source)
        .arg(staticlib())
        .args(native_libs())
        .arg("-o")
        .arg(&exe));

    let (ms, points) = flight();
    let input = dir.join("input.txt");
    std::fs::write(&input, input_file(&ms, &points)).unwrap();
    let out = run(Command::new(&exe).arg(&input));
    let lines: Vec<&str> = out.lines().collect();

    // The header's constants are the library's, and the layouts are Rust's.
    let k = |name: &str| -> String {
        let prefix = format!("K {name} ");
        lines
            .iter()
            .find_map(|l| l.strip_prefix(&prefix))
            .unwrap_or_else(|| panic!("no line {prefix:?}"))
            .to_string()
    };
    let lib = format!(
        "the staticlib linked ({}) is not this build's",
        staticlib().display()
    );
    let abi = quadctl_ffi::ABI_VERSION;
    assert_eq!(k("abi_version"), format!("{abi} {abi}"));
    let id = format!("{:016x}", quadctl_ffi::SPEC_ID);
    assert_eq!(k("spec_id"), format!("{id} {id}"), "{lib}");
    let hp = PREVIEW_POINTS - 1;
    assert_eq!(hp, spec::controller().preview_len());
    assert_eq!(k("preview_len"), format!("{hp} {hp}"));
    assert_eq!(k("preview_points"), PREVIEW_POINTS.to_string());
    let pool = quadctl_ffi::POOL_SIZE;
    assert_eq!(k("pool_size"), format!("{pool} {pool}"), "{lib}");
    // The rotor count: the header's, the library's and w_cmd's length, the spec's.
    let rotors = quadctl_ffi::ROTORS;
    assert_eq!(k("rotors"), format!("{rotors} {rotors} {rotors}"), "{lib}");
    assert_eq!(
        rotors,
        spec_rotors(),
        "ROTORS is not the spec's rotor count"
    );
    let ts: Vec<f64> = k("sample_time")
        .split(' ')
        .map(|t| t.parse().unwrap())
        .collect();
    assert_eq!(ts, vec![spec::TS, spec::TS]);
    assert_eq!(k("real_size"), std::mem::size_of::<Real>().to_string());
    use quadctl_ffi::abi::{Command as C, Measurement as M, Subsystem as S};
    use std::mem::{offset_of, size_of};
    assert_eq!(
        k("sizeof"),
        format!("{} {} {}", size_of::<M>(), size_of::<S>(), size_of::<C>())
    );
    let offsets = [
        offset_of!(M, omega),
        offset_of!(S, sigma),
        offset_of!(S, solve_status),
        offset_of!(S, active),
        offset_of!(S, iterations),
        offset_of!(C, thrust),
        offset_of!(C, force),
        offset_of!(C, translation),
        offset_of!(C, rotation),
        offset_of!(C, status),
        offset_of!(C, saturated),
    ];
    let offsets: Vec<String> = offsets.iter().map(usize::to_string).collect();
    assert_eq!(k("offsets"), offsets.join(" "));
    let statuses: Vec<String> = Status::ALL
        .iter()
        .map(|s| (*s as i32).to_string())
        .collect();
    assert_eq!(k("statuses"), statuses.join(" "));
    assert_eq!(k("observers"), "0 1 2 3");
    assert_eq!(k("solves"), "0 1 2 3 4 5");
    assert_eq!(k("commands"), "0 1");
    assert_eq!(k("unknown_status"), "unknown");
    assert_eq!(k("opened"), pool.to_string());
    assert_eq!(k("handle_reused"), "0");

    // Every error path gave its code, under its name.
    let expected = [
        ("open_null", Status::Null),
        ("open_misaligned", Status::Misaligned),
        ("open_exhausted", Status::PoolExhausted),
        ("close_closed", Status::BadHandle),
        ("step_stale_handle", Status::BadHandle),
        ("step_invalid_handle", Status::BadHandle),
        ("step_index_out_of_range", Status::BadHandle),
        ("set_observer_out_of_range", Status::InvalidArgument),
        ("reset_invalid_handle", Status::BadHandle),
        ("safe_null", Status::Null),
        ("step_null_measurement", Status::Null),
        ("step_null_preview", Status::Null),
        ("step_null_command", Status::Null),
        ("step_misaligned_measurement", Status::Misaligned),
        ("step_misaligned_preview", Status::Misaligned),
        ("step_misaligned_command", Status::Misaligned),
        ("step_preview_short", Status::PreviewLength),
        ("step_preview_long", Status::PreviewLength),
        ("step_preview_empty", Status::PreviewLength),
        ("step_closed", Status::BadHandle),
    ];
    for (what, status) in expected {
        let prefix = format!("E {what} ");
        let got: Vec<&str> = lines
            .iter()
            .filter_map(|l| l.strip_prefix(&prefix))
            .collect();
        // The in-flight error paths run once per observer run.
        assert!(!got.is_empty(), "no line for {what}");
        let want = format!(
            "{} {}",
            status as i32,
            status.name().to_str().expect("ASCII")
        );
        for g in got {
            assert_eq!(g, want, "{what}");
        }
    }

    // The commands, bit for bit.
    let (safe, rust, saturating) = rust_lines(&ms, &points);
    let c_safe = lines
        .iter()
        .find(|l| l.starts_with("SAFE "))
        .expect("a SAFE line");
    assert_eq!(*c_safe, safe, "the safe command");
    let c_steps: Vec<&str> = lines
        .iter()
        .copied()
        .filter(|l| l.starts_with("S "))
        .collect();
    assert_eq!(c_steps.len(), rust.len(), "steps printed");
    for (c, r) in c_steps.iter().zip(&rust) {
        assert_eq!(*c, r.as_str(), "C and Rust commands differ");
    }
    // Each line holds every rotor's speed ("S run k", the rotors, thrust, moment, eta_c, force,
    // two subsystems of 18 reals and 3 words, status, saturated), and each rotor's moves: the
    // bits compared are not a constant or a zero in some slot.
    for c in &c_steps {
        assert_eq!(c.split(' ').count(), 3 + rotors + 10 + 2 * 21 + 2, "{c}");
    }
    for r in 0..rotors {
        let speeds: std::collections::HashSet<&str> = c_steps
            .iter()
            .map(|l| l.split(' ').nth(3 + r).unwrap())
            .collect();
        assert!(
            speeds.len() > ms.len(),
            "rotor {} takes {} speeds",
            r + 1,
            speeds.len()
        );
    }

    // The comparison is not between constant lines: the commands move and the observers
    // differ; the run with the spec's own observer is the run that switched to it and reset.
    let per_run = ms.len();
    let body = |l: &&str| l.splitn(4, ' ').nth(3).unwrap().to_string();
    let distinct: std::collections::HashSet<String> = c_steps.iter().map(body).collect();
    assert!(
        distinct.len() > 3 * per_run,
        "{} distinct commands",
        distinct.len()
    );
    let own = ObserverKind::ALL
        .iter()
        .position(|k| *k == spec::PARAMS.observer.kind)
        .unwrap();
    let run = |r: usize| -> Vec<String> {
        c_steps[r * per_run..(r + 1) * per_run]
            .iter()
            .map(body)
            .collect()
    };
    assert_eq!(
        run(0),
        run(own + 1),
        "the spec's observer, fresh and after a reset"
    );
    let invalid = c_steps[INVALID_STEP].rsplit(' ').nth(1).unwrap();
    assert_eq!(invalid, "1", "status of the NaN sample");

    // Saturation: the mask is Rust's, has a bit for a rotor past the fourth when there is one,
    // and none past the last.
    let c_saturating = lines
        .iter()
        .find(|l| l.starts_with("X "))
        .expect("an X line");
    assert_eq!(*c_saturating, saturating, "the saturating step");
    let mask: u32 = c_saturating.rsplit(' ').next().unwrap().parse().unwrap();
    assert_ne!(mask, 0, "no rotor saturated rolling at {ROLL_RATE} rad/s");
    assert_eq!(mask >> rotors, 0, "mask {mask:#x} past rotor {rotors}");
    if rotors > 4 {
        assert_ne!(mask >> 4, 0, "mask {mask:#x}: no rotor past the fourth");
    }
}

/// ψ_d at set-point j of the yaw flight: a turn up (2π) and swinging ±0.4 rad around it, so
/// the controller must take it to the measured yaw's branch (near 0) the short way.
fn yaw_at(j: usize) -> Real {
    Real::from_f64(2.0 * std::f64::consts::PI + 0.4 * (0.02 * j as f64).sin())
}

#[test]
fn c_program_with_yaw_gives_step_with_yaw_bit_for_bit() {
    let dir = work_dir("yaw");
    std::fs::write(dir.join("quadctl.h"), quadctl_ffi::HEADER).unwrap();
    let exe = dir.join("yaw");
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/c/yaw.c");
    run(Command::new(compiler("CC", "cc"))
        .args([
            "-std=c11",
            "-O2",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
        ])
        .arg("-I")
        .arg(&dir)
        .arg(&source)
        .arg(staticlib())
        .args(native_libs())
        .arg("-o")
        .arg(&exe));

    let (ms, points) = flight();
    let yaw: Vec<Real> = (0..points.len()).map(yaw_at).collect();
    let mut text = format!("{} {}\n", ms.len(), points.len());
    for row in &ms {
        text.push_str(&row.iter().map(|x| bits(*x)).collect::<Vec<_>>().join(" "));
        text.push('\n');
    }
    for (p, y) in points.iter().zip(&yaw) {
        let words: Vec<String> = p.iter().chain([y]).map(|x| bits(*x)).collect();
        text.push_str(&words.join(" "));
        text.push('\n');
    }
    let input = dir.join("input.txt");
    std::fs::write(&input, text).unwrap();
    let out = run(Command::new(&exe).arg(&input));
    let lines: Vec<&str> = out.lines().collect();
    let id = format!("{:016x}", quadctl_ffi::SPEC_ID);
    assert!(
        lines.contains(&format!("K spec_id {id} {id}").as_str()),
        "the staticlib linked ({}) is not this build's",
        staticlib().display()
    );

    let expected = [
        ("yaw_null", Status::Null),
        ("yaw_misaligned", Status::Misaligned),
        ("yaw_short", Status::PreviewLength),
        ("yaw_long", Status::PreviewLength),
        ("yaw_empty", Status::PreviewLength),
        ("yaw_preview_short", Status::PreviewLength),
        ("yaw_null_measurement", Status::Null),
        ("yaw_null_command", Status::Null),
        ("yaw_invalid_handle", Status::BadHandle),
        ("yaw_closed", Status::BadHandle),
    ];
    for (what, status) in expected {
        let line = format!(
            "E {what} {} {}",
            status as i32,
            status.name().to_str().expect("ASCII")
        );
        assert!(lines.contains(&line.as_str()), "no `{line}` in:\n{out}");
    }

    // The Rust API on the same inputs: step_with_yaw, and step for contrast.
    let mut c = spec::controller();
    let mut plain = spec::controller();
    let mut rust = Vec::new();
    let mut differs = 0;
    let mut headings = Vec::new();
    for (k, m) in ms.iter().enumerate() {
        let m = quadctl_runtime::Measurement {
            p: [m[0], m[1], m[2]],
            v: [m[3], m[4], m[5]],
            eta: [m[6], m[7], m[8]],
            omega: [m[9], m[10], m[11]],
        };
        let preview = &points[k..k + PREVIEW_POINTS];
        let cmd = c.step_with_yaw(&m, preview, &yaw[k..k + PREVIEW_POINTS]);
        let words = command_words(&cmd);
        if words != command_words(&plain.step(&m, preview)) {
            differs += 1;
        }
        if k != INVALID_STEP {
            headings.push(cmd.eta_c[2].to_f64());
        }
        rust.push(format!("S {k} {words}"));
    }
    let c_steps: Vec<&str> = lines
        .iter()
        .copied()
        .filter(|l| l.starts_with("S "))
        .collect();
    assert_eq!(c_steps.len(), rust.len(), "steps printed");
    for (c, r) in c_steps.iter().zip(&rust) {
        assert_eq!(*c, r.as_str(), "C and Rust commands differ");
    }
    // The yaw mattered (every valid sample's command differs from step's; the safe command
    // may too, by the diagnostics it carries), and the heading commanded is the set-point on
    // the measured yaw's branch, not a turn up.
    assert!(
        differs >= ms.len() - 1,
        "{differs} commands that the yaw changed"
    );
    let (lo, hi) = headings
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &h| {
            (lo.min(h), hi.max(h))
        });
    assert!(
        lo < -0.1 && hi > 0.1 && lo > -0.5 && hi < 0.5,
        "ψ_c in [{lo}, {hi}]"
    );
}

#[test]
fn header_compiles_as_c99_and_cpp() {
    let dir = work_dir("syntax");
    let header = dir.join("quadctl.h");
    std::fs::write(&header, quadctl_ffi::HEADER).unwrap();
    let probe = dir.join("probe.c");
    std::fs::write(
        &probe,
        "#include \"quadctl.h\"\nint probe(void) { return QUADCTL_PREVIEW_POINTS; }\n",
    )
    .unwrap();
    run(Command::new(compiler("CC", "cc"))
        .args([
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
            "-fsyntax-only",
        ])
        .arg("-I")
        .arg(&dir)
        .arg(&probe));
    // C++ (a PX4 module is C++), when a C++ compiler is there.
    let cxx = compiler("CXX", "c++");
    if Command::new(&cxx).arg("--version").output().is_ok() {
        run(Command::new(&cxx)
            .args([
                "-std=c++11",
                "-Wall",
                "-Wextra",
                "-Werror",
                "-pedantic",
                "-fsyntax-only",
                "-x",
                "c++",
            ])
            .arg("-I")
            .arg(&dir)
            .arg(&probe));
    } else {
        eprintln!("no C++ compiler ({cxx}): the header's C++ check is skipped");
    }
}

/// The C block after `marker` in docs/c-abi.md.
fn docs_block(marker: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("docs/c-abi.md");
    let text = std::fs::read_to_string(&path).expect("docs/c-abi.md");
    let after = text
        .split_once(marker)
        .unwrap_or_else(|| panic!("no {marker} in docs/c-abi.md"))
        .1;
    let code = after
        .split_once("```c\n")
        .and_then(|(_, rest)| rest.split_once("\n```"))
        .unwrap_or_else(|| panic!("no C block after {marker}"))
        .0;
    format!("{code}\n")
}

#[test]
fn docs_example_compiles_and_runs() {
    let dir = work_dir("example");
    std::fs::write(dir.join("quadctl.h"), quadctl_ffi::HEADER).unwrap();
    let source = dir.join("example.c");
    std::fs::write(&source, docs_block("<!-- c-abi-example -->")).unwrap();
    let exe = dir.join("example");
    run(Command::new(compiler("CC", "cc"))
        .args(["-std=c11", "-Wall", "-Wextra", "-Werror", "-pedantic"])
        .arg("-I")
        .arg(&dir)
        .arg(&source)
        .arg(staticlib())
        .args(native_libs())
        .arg("-o")
        .arg(&exe));
    let out = run(&mut Command::new(&exe));
    assert!(out.starts_with("T = "), "{out}");
}

/// The quaternion of ZYX Euler angles, (w, x, y, z), body to earth: qz(ψ)·qy(θ)·qx(φ).
fn quaternion(phi: f64, theta: f64, psi: f64) -> [f64; 4] {
    let (sp, cp) = (phi / 2.0).sin_cos();
    let (st, ct) = (theta / 2.0).sin_cos();
    let (ss, cs) = (psi / 2.0).sin_cos();
    [
        cs * ct * cp + ss * st * sp,
        cs * ct * sp - ss * st * cp,
        cs * st * cp + ss * ct * sp,
        ss * ct * cp - cs * st * sp,
    ]
}

#[test]
fn docs_quaternion_recipe_gives_our_angles() {
    // (φ, θ, ψ) in order: the yaw runs through ±π and on, so it must come back unwrapped.
    let angles: Vec<[f64; 3]> = (0..40)
        .map(|i| {
            let t = f64::from(i);
            [0.3 * (0.7 * t).sin(), -0.4 * (0.5 * t).cos(), 2.5 + 0.1 * t]
        })
        .collect();
    let literal = |qs: &[[f64; 4]]| -> String {
        qs.iter()
            .map(|q| format!("{{{:.9}f, {:.9}f, {:.9}f, {:.9}f}}", q[0], q[1], q[2], q[3]))
            .collect::<Vec<_>>()
            .join(",\n")
    };
    let ours: Vec<[f64; 4]> = angles
        .iter()
        .map(|a| quaternion(a[0], a[1], a[2]))
        .collect();
    // The same attitudes seen from NED / FRD: (φ, −θ, −ψ), turned back by the table's row.
    let ned: Vec<[f64; 4]> = angles
        .iter()
        .map(|a| quaternion(a[0], -a[1], -a[2]))
        .collect();
    let program = format!(
        "#define _USE_MATH_DEFINES\n#include <math.h>\n#include <stdio.h>\n#ifndef M_PI\n\
         #define M_PI 3.14159265358979323846\n#endif\n{code}\n\
         static const float ours[][4] = {{{ours}}};\n\
         static const float ned[][4] = {{{ned}}};\n\
         int main(void) {{\n\
         float eta[3], yaw = (float){psi0}, yaw_ned = (float){psi0};\n\
         int i;\n\
         for (i = 0; i < {n}; i++) {{\n\
           const float *q = ned[i];\n\
           const float turned[4] = {{q[0], q[1], -q[2], -q[3]}};\n\
           quat_to_eta(ours[i], eta, &yaw);\n\
           printf(\"%.9g %.9g %.9g\", eta[0], eta[1], eta[2]);\n\
           quat_to_eta(turned, eta, &yaw_ned);\n\
           printf(\" %.9g %.9g %.9g\\n\", eta[0], eta[1], eta[2]);\n\
         }}\n\
         return 0;\n\
         }}\n",
        code = docs_block("<!-- c-abi-quat -->"),
        ours = literal(&ours),
        ned = literal(&ned),
        psi0 = angles[0][2],
        n = angles.len(),
    );
    let dir = work_dir("quat");
    let source = dir.join("quat.c");
    std::fs::write(&source, program).unwrap();
    let exe = dir.join("quat");
    run(Command::new(compiler("CC", "cc"))
        .args([
            "-std=c11",
            "-D_DEFAULT_SOURCE",
            "-Wall",
            "-Wextra",
            "-Werror",
        ])
        .arg(&source)
        .arg("-lm")
        .arg("-o")
        .arg(&exe));
    let out = run(&mut Command::new(&exe));
    let rows: Vec<Vec<f64>> = out
        .lines()
        .map(|l| l.split(' ').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), angles.len());
    assert!(angles.last().unwrap()[2] > std::f64::consts::PI + 1.0);
    for (row, a) in rows.iter().zip(&angles) {
        for i in 0..3 {
            // float arithmetic: within 1e-5 rad (the yaw, beyond π, a little more).
            assert!((row[i] - a[i]).abs() < 2e-5, "{row:?} vs {a:?}");
            assert!(
                (row[3 + i] - a[i]).abs() < 2e-5,
                "NED row: {row:?} vs {a:?}"
            );
        }
    }
}
