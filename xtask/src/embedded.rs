//! `cargo xtask embedded [--json] [--trace-steps N]`: the firmware on a Cortex-M4F and a
//! Cortex-M7 in QEMU, against the host.
//!
//! For every CPU and case ([`Case`]) it builds `firmware/` in release for thumbv7em-none-eabihf
//! with the CPU's flags, reads the sizes and symbols of the image, runs it in QEMU, and
//! compares every step's command bits with the host build of the same controller on the same
//! flight. Instructions per step are SysTick ticks times the instructions a tick (calibrated by
//! the firmware's loop of known length, under `-icount shift=0`); the first N steps are also
//! counted exactly in QEMU's exec trace, and both counts must agree within a tick.
//!
//! Exit status: failure when any row's commands differ from the host's, a panic path is
//! linked, the two instruction counts disagree, or a build or run fails. The targets
//! are benchmark figures: reported and flagged, not a failure.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::cases::{Case, StepBits};
use crate::elf::Elf;
use crate::qemu::{self, Cpu};
use crate::report::{self, Row, TraceCheck};

/// The Rust target of both CPUs.
pub const TARGET: &str = "thumbv7em-none-eabihf";
/// Link arguments of every firmware build (as in `firmware/.cargo/config.toml`).
const LINK_FLAGS: [&str; 2] = ["-Clink-arg=-Tlink.x", "-Clink-arg=--nmagic"];
/// Steps counted in the exec trace unless `--trace-steps` says otherwise.
const TRACE_STEPS: usize = 3;
/// Most instructions (SysTick figure) the traced steps may add up to: the trace logs a line
/// an instruction, about a million a second, so longer steps are not traced.
const TRACE_BUDGET: u64 = 2_000_000;
/// Instructions outside the step that both windows may count differently (the SysTick
/// reads, the marker calls).
const WINDOW_SLACK: u64 = 16;

/// Command-line options.
#[derive(Debug, Clone)]
pub struct Options {
    /// Print JSON instead of the table.
    pub json: bool,
    /// Steps per row counted exactly in the exec trace (0: none).
    pub trace_steps: usize,
}

impl Options {
    /// Parse the arguments after `embedded`.
    pub fn parse(args: &[String]) -> Result<Options, String> {
        let mut o = Options {
            json: false,
            trace_steps: TRACE_STEPS,
        };
        let mut it = args.iter();
        while let Some(a) = it.next() {
            match a.as_str() {
                "--json" => o.json = true,
                "--trace-steps" => {
                    o.trace_steps = it
                        .next()
                        .and_then(|n| n.parse().ok())
                        .ok_or("--trace-steps needs a number of steps")?;
                }
                other => {
                    return Err(format!(
                        "unknown option `{other}` (--json, --trace-steps N)"
                    ))
                }
            }
        }
        Ok(o)
    }
}

/// Build, run and compare every row; print the report. `Ok(false)` when a check failed.
pub fn run(root: &Path, options: &Options) -> Result<bool, String> {
    preflight()?;
    let target_dir = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"));
    let mut rows = Vec::new();
    let mut sqrt_checks: Vec<(Cpu, Vec<qemu::SqrtCheck>)> = Vec::new();
    for case in Case::ALL {
        let host = case.host();
        for cpu in Cpu::ALL {
            eprintln!(
                "embedded: {} {} {} ...",
                cpu.name(),
                case.precision(),
                case.feature()
            );
            let (elf_path, check_path) = build(root, &target_dir, cpu, case)?;
            if !sqrt_checks.iter().any(|(c, _)| *c == cpu) {
                sqrt_checks.push((cpu, qemu::sqrt_checks(&check_path, cpu)?));
            }
            let checks = sqrt_checks
                .iter()
                .find(|(c, _)| *c == cpu)
                .map(|(_, v)| v.clone())
                .unwrap_or_default();
            let elf = Elf::read(&elf_path)?;
            let output = qemu::run(&elf_path, cpu)?;
            let steps = options.trace_steps.min(output.steps.len());
            let estimate = traced_estimate(&output, steps);
            let trace = if steps > 0 && estimate <= TRACE_BUDGET {
                let begin = elf
                    .address("firmware_step_begin")
                    .ok_or("no symbol firmware_step_begin")?;
                let end = elf
                    .address("firmware_step_end")
                    .ok_or("no symbol firmware_step_end")?;
                if begin == end {
                    return Err("the step markers were folded into one function".into());
                }
                Some(qemu::trace_counts(&elf_path, cpu, begin, end, steps)?)
            } else {
                None
            };
            rows.push(row(cpu, case, &elf, &output, &host, trace, checks)?);
        }
    }
    let ok = rows.iter().all(Row::passed);
    if options.json {
        println!("{}", report::json(&rows));
    } else {
        print!("{}", report::table(&rows));
    }
    Ok(ok)
}

/// The SysTick instruction figure of the first `steps` steps, added up.
fn traced_estimate(output: &qemu::Output, steps: usize) -> u64 {
    let (instructions, ticks) = output.calibration;
    let ticks_sum: u64 = output.steps.iter().take(steps).map(|(t, _)| t).sum();
    ticks_sum.saturating_mul(instructions / ticks.max(1))
}

/// The emulator and the Rust target must be there; say how to get them if not.
fn preflight() -> Result<(), String> {
    let qemu_ok = Command::new(qemu::QEMU)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !qemu_ok {
        return Err(format!(
            "{} not found: install it (Debian: apt-get install qemu-system-arm)",
            qemu::QEMU
        ));
    }
    let libdir = Command::new(std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into()))
        .args(["--print", "target-libdir", "--target", TARGET])
        .output()
        .map_err(|e| format!("cannot run rustc: {e}"))?;
    let dir = PathBuf::from(String::from_utf8_lossy(&libdir.stdout).trim());
    if !libdir.status.success() || !has_core(&dir) {
        return Err(format!(
            "the Rust target {TARGET} is not installed: rustup target add {TARGET}"
        ));
    }
    Ok(())
}

/// Whether `dir` holds a `libcore-*.rlib`.
fn has_core(dir: &Path) -> bool {
    std::fs::read_dir(dir).is_ok_and(|entries| {
        entries
            .filter_map(Result::ok)
            .any(|e| e.file_name().to_string_lossy().starts_with("libcore-"))
    })
}

/// The firmware's cargo profile for a row (`firmware/Cargo.toml`): `release-size` for the f64
/// take-off on the M4F, where f64 is soft float and the image at opt-level 3 is past 96 KB of
/// flash; `release` for every other row.
fn profile(cpu: Cpu, case: Case) -> &'static str {
    match (cpu, case) {
        (Cpu::M4f, Case::Takeoff) => "release-size",
        _ => "release",
    }
}

/// Build the firmware for `cpu` with `case`'s feature, the CPU's square roots and the row's
/// profile ([`profile`]); the paths of copies of the stepping image and of the square-root
/// check's image.
fn build(
    root: &Path,
    target_dir: &Path,
    cpu: Cpu,
    case: Case,
) -> Result<(PathBuf, PathBuf), String> {
    let dir = target_dir.join("firmware").join(cpu.name());
    let profile = profile(cpu, case);
    let flags: Vec<&str> = cpu.rustflags().iter().copied().chain(LINK_FLAGS).collect();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = Command::new(cargo)
        .current_dir(root.join("firmware"))
        .args(["build", "--quiet", "--target", TARGET, "--profile", profile])
        .arg("--features")
        .arg(format!("{},{}", case.feature(), cpu.fpu_features()))
        .env("CARGO_TARGET_DIR", &dir)
        .env("CARGO_ENCODED_RUSTFLAGS", flags.join("\u{1f}"))
        .env_remove("RUSTFLAGS")
        .status()
        .map_err(|e| format!("cannot run cargo: {e}"))?;
    if !status.success() {
        return Err(format!(
            "building the firmware ({}, feature {}) failed",
            cpu.name(),
            case.feature()
        ));
    }
    let release = dir.join(TARGET).join(profile);
    let copy = |name: &str, to: String| -> Result<PathBuf, String> {
        let built = release.join(name);
        let to = dir.join(to);
        std::fs::copy(&built, &to).map_err(|e| format!("{}: {e}", built.display()))?;
        Ok(to)
    };
    Ok((
        copy("firmware", format!("firmware-{}.elf", case.feature()))?,
        copy("sqrt-check", "sqrt-check.elf".into())?,
    ))
}

fn row(
    cpu: Cpu,
    case: Case,
    elf: &Elf,
    output: &qemu::Output,
    host: &[StepBits],
    trace: Option<Vec<u64>>,
    sqrt_checks: Vec<qemu::SqrtCheck>,
) -> Result<Row, String> {
    let (cal_instructions, cal_ticks) = output.calibration;
    if cal_ticks == 0 {
        return Err("the calibration loop took no SysTick tick".into());
    }
    let per_tick = (cal_instructions + cal_ticks / 2) / cal_ticks;
    let instructions: Vec<u64> = output.steps.iter().map(|(t, _)| t * per_tick).collect();
    let printed: Vec<StepBits> = output.steps.iter().map(|(_, b)| *b).collect();
    let first_mismatch = if printed.len() != host.len() {
        Some(printed.len().min(host.len()))
    } else {
        printed.iter().zip(host).position(|(a, b)| a != b)
    };
    let trace = trace.map(|exact| {
        let max_difference = exact
            .iter()
            .zip(&instructions)
            .map(|(e, t)| e.abs_diff(*t))
            .max()
            .unwrap_or(0);
        TraceCheck {
            agrees: max_difference <= per_tick + WINDOW_SLACK,
            max_difference,
            exact,
        }
    });
    let sequence_bytes: u64 = elf
        .symbols
        .iter()
        .filter(|s| s.name.starts_with(firmware::SEQUENCE_SYMBOL_PREFIX))
        .map(|s| s.size)
        .sum();
    let panic_symbols = elf
        .symbols
        .iter()
        .filter(|s| s.name.contains("panic") || s.name == "rust_begin_unwind")
        .map(|s| s.name.clone())
        .collect();
    let any = |names: &[&str]| names.iter().any(|n| elf.has(n));
    Ok(Row {
        cpu,
        case,
        steps: output.steps.len(),
        per_tick,
        instructions,
        trace,
        flash: elf.section(".text") + elf.section(".rodata") - sequence_bytes,
        ram: elf.section(".data") + elf.section(".bss") + elf.section(".uninit"),
        stack: output.stack,
        sequence_bytes,
        soft_f64: any(&["__adddf3", "__aeabi_dadd", "__muldf3", "__aeabi_dmul"]),
        soft_f32: any(&["__addsf3", "__aeabi_fadd", "__mulsf3", "__aeabi_fmul"]),
        panic_symbols,
        first_mismatch,
        printed_case: output.case.clone(),
        sqrt_checks,
    })
}
