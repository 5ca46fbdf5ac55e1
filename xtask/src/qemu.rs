//! Running a firmware image in `qemu-system-arm` and reading what it printed.
//!
//! Every run is `-icount shift=0`: QEMU's virtual clock advances exactly 1 ns per guest
//! instruction, so the SysTick (clocked by the board's system clock) counts instructions at
//! a fixed ratio, which the firmware's calibration loop measures. A second, optional run adds
//! an exec trace with one instruction per translation block, which counts every instruction
//! exactly: [`trace_counts`].

use std::io::{BufRead, BufReader, Read};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use crate::cases::StepBits;

/// The emulator.
pub const QEMU: &str = "qemu-system-arm";
/// Wall-clock limit of one run (the slowest, the f64 take-off on the M4F, emulates about
/// 350 million instructions).
const TIMEOUT: Duration = Duration::from_secs(1200);

/// A CPU and the board QEMU emulates it on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cpu {
    /// Cortex-M4F (single-precision FPU) on the MPS2 AN386.
    M4f,
    /// Cortex-M7 with the double-precision FPU on the MPS2 AN500.
    M7,
}

impl Cpu {
    /// Both, in report order.
    pub const ALL: [Cpu; 2] = [Cpu::M4f, Cpu::M7];

    /// The name in the report.
    pub fn name(self) -> &'static str {
        match self {
            Cpu::M4f => "cortex-m4f",
            Cpu::M7 => "cortex-m7",
        }
    }

    /// QEMU's machine.
    pub fn machine(self) -> &'static str {
        match self {
            Cpu::M4f => "mps2-an386",
            Cpu::M7 => "mps2-an500",
        }
    }

    /// QEMU's CPU model.
    pub fn qemu_cpu(self) -> &'static str {
        match self {
            Cpu::M4f => "cortex-m4",
            Cpu::M7 => "cortex-m7",
        }
    }

    /// The firmware features for the square roots its FPU has: `vsqrt.f32` on both,
    /// `vsqrt.f64` on the M7's double-precision FPU only.
    pub fn fpu_features(self) -> &'static str {
        match self {
            Cpu::M4f => "fpu-sqrt-f32",
            Cpu::M7 => "fpu-sqrt-f32,fpu-sqrt-f64",
        }
    }

    /// The precisions whose square root is the FPU's (see [`Cpu::fpu_features`]).
    pub fn fpu_sqrt_precisions(self) -> &'static [&'static str] {
        match self {
            Cpu::M4f => &["f32"],
            Cpu::M7 => &["f32", "f64"],
        }
    }

    /// rustc's code generation flags for the CPU (the target is thumbv7em-none-eabihf).
    pub fn rustflags(self) -> &'static [&'static str] {
        match self {
            Cpu::M4f => &["-Ctarget-cpu=cortex-m4"],
            // LLVM's cortex-m7 has the double-precision FPv5-D16: f64 arithmetic becomes
            // vadd.f64 / vmul.f64, and no __adddf3 / __muldf3 is linked (the report checks it).
            Cpu::M7 => &["-Ctarget-cpu=cortex-m7"],
        }
    }
}

/// Everything one firmware run printed.
#[derive(Debug, Clone)]
pub struct Output {
    /// Instructions of the calibration loop and the SysTick ticks it took.
    pub calibration: (u64, u64),
    /// (flight, precision, steps) of the `CASE` line.
    pub case: (String, String, usize),
    /// Per step: SysTick ticks and the printed bits.
    pub steps: Vec<(u64, StepBits)>,
    /// Stack peak, bytes.
    pub stack: u64,
}

fn base_command(elf: &Path, cpu: Cpu) -> Command {
    let mut c = Command::new(QEMU);
    c.args(["-M", cpu.machine(), "-cpu", cpu.qemu_cpu()])
        .args(["-nographic", "-semihosting", "-icount", "shift=0"])
        .arg("-kernel")
        .arg(elf)
        .stdin(Stdio::null());
    c
}

/// Run `elf` to its end and parse its output.
pub fn run(elf: &Path, cpu: Cpu) -> Result<Output, String> {
    let text = run_text(elf, cpu)?;
    parse(&text).map_err(|e| format!("{QEMU} -M {}: {e}\noutput:\n{}", cpu.machine(), tail(&text)))
}

/// One `SQRT` line: the FPU's square root against libm's in one precision.
#[derive(Debug, Clone)]
pub struct SqrtCheck {
    /// "f32" or "f64".
    pub precision: String,
    /// Inputs checked.
    pub inputs: u64,
    /// Inputs whose square root differs from libm's.
    pub differing: u64,
}

/// Run the square-root check's image: its `SQRT` lines.
pub fn sqrt_checks(elf: &Path, cpu: Cpu) -> Result<Vec<SqrtCheck>, String> {
    let text = run_text(elf, cpu)?;
    let mut checks = Vec::new();
    let mut ended = false;
    for line in text.lines() {
        let fields: Vec<&str> = line.split_whitespace().collect();
        match fields.as_slice() {
            ["SQRT", precision, inputs, differing] => {
                let n = |f: &str| {
                    f.parse::<u64>()
                        .map_err(|_| format!("unreadable line `{line}`"))
                };
                checks.push(SqrtCheck {
                    precision: precision.to_string(),
                    inputs: n(inputs)?,
                    differing: n(differing)?,
                });
            }
            ["END"] => ended = true,
            _ => {}
        }
    }
    if !ended {
        return Err(format!(
            "the square-root check did not finish (no END line)\noutput:\n{}",
            tail(&text)
        ));
    }
    Ok(checks)
}

/// Run an image to its semihosting exit; what it printed.
fn run_text(elf: &Path, cpu: Cpu) -> Result<String, String> {
    let mut child = base_command(elf, cpu)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot start {QEMU}: {e}"))?;
    let stdout = drain(child.stdout.take());
    let stderr = drain(child.stderr.take());
    let status = wait(&mut child)?;
    let text = stdout.join().unwrap_or_default();
    let errors = stderr.join().unwrap_or_default();
    if !status {
        return Err(format!(
            "{QEMU} -M {} exited with failure\nstdout:\n{}\nstderr:\n{errors}",
            cpu.machine(),
            tail(&text)
        ));
    }
    Ok(text)
}

/// Instructions executed from entering `begin` to entering `end` (both addresses), for the
/// first `steps` steps, counted in QEMU's exec trace with one instruction per block. The run
/// is stopped once they are counted.
pub fn trace_counts(
    elf: &Path,
    cpu: Cpu,
    begin: u64,
    end: u64,
    steps: usize,
) -> Result<Vec<u64>, String> {
    let mut command = base_command(elf, cpu);
    command.args(one_insn_per_block()?);
    command
        .args(["-d", "exec,nochain", "-D", "/dev/stderr"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    let mut child = command
        .spawn()
        .map_err(|e| format!("cannot start {QEMU}: {e}"))?;
    let log = child.stderr.take().ok_or("no trace pipe")?;
    let mut counts = Vec::with_capacity(steps);
    let mut current: Option<u64> = None;
    for line in BufReader::new(log).lines() {
        let Ok(line) = line else { break };
        let Some(pc) = trace_pc(&line) else { continue };
        if pc == begin {
            current = Some(0);
        }
        if let Some(n) = current.as_mut() {
            if pc == end {
                counts.push(*n);
                current = None;
                if counts.len() == steps {
                    break;
                }
            } else {
                *n += 1;
            }
        }
    }
    let _ = child.kill();
    let _ = child.wait();
    if counts.len() < steps {
        return Err(format!(
            "the exec trace of {} showed {} of {steps} steps",
            elf.display(),
            counts.len()
        ));
    }
    Ok(counts)
}

/// The guest pc of an exec trace line: `Trace 0: 0x... [cs_base/pc/flags/cflags] symbol`.
fn trace_pc(line: &str) -> Option<u64> {
    let rest = line.strip_prefix("Trace ")?;
    let inside = rest.split('[').nth(1)?.split(']').next()?;
    u64::from_str_radix(inside.split('/').nth(1)?, 16).ok()
}

/// QEMU's option for single-instruction blocks: `-singlestep` up to 8.0, then
/// `-accel tcg,one-insn-per-tb=on`.
fn one_insn_per_block() -> Result<Vec<&'static str>, String> {
    let out = Command::new(QEMU)
        .arg("--version")
        .output()
        .map_err(|e| format!("cannot start {QEMU}: {e}"))?;
    let text = String::from_utf8_lossy(&out.stdout);
    let version = text
        .split_whitespace()
        .skip_while(|w| *w != "version")
        .nth(1)
        .unwrap_or("0.0");
    let mut parts = version.split('.').map(|p| p.parse::<u32>().unwrap_or(0));
    let (major, minor) = (parts.next().unwrap_or(0), parts.next().unwrap_or(0));
    Ok(if (major, minor) >= (8, 1) {
        vec!["-accel", "tcg,one-insn-per-tb=on"]
    } else {
        vec!["-singlestep"]
    })
}

fn drain(pipe: Option<impl Read + Send + 'static>) -> std::thread::JoinHandle<String> {
    std::thread::spawn(move || {
        let mut s = String::new();
        if let Some(mut p) = pipe {
            let _ = p.read_to_string(&mut s);
        }
        s
    })
}

/// Wait for the child with the time limit; whether it exited with success.
fn wait(child: &mut Child) -> Result<bool, String> {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().map_err(|e| e.to_string())? {
            return Ok(status.success());
        }
        if start.elapsed() > TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!(
                "{QEMU} did not finish within {} s",
                TIMEOUT.as_secs()
            ));
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn tail(text: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    lines[lines.len().saturating_sub(20)..].join("\n")
}

fn parse(text: &str) -> Result<Output, String> {
    let mut calibration = None;
    let mut case = None;
    let mut steps = Vec::new();
    let mut stack = None;
    let mut ended = false;
    for line in text.lines() {
        let fields: Vec<&str> = line.split_whitespace().collect();
        let bad = || format!("unreadable line `{line}`");
        let dec = |i: usize| -> Result<u64, String> {
            fields.get(i).and_then(|f| f.parse().ok()).ok_or_else(bad)
        };
        let hex = |i: usize| -> Result<u64, String> {
            fields
                .get(i)
                .and_then(|f| u64::from_str_radix(f, 16).ok())
                .ok_or_else(bad)
        };
        match fields.first().copied() {
            Some("CAL") => calibration = Some((dec(1)?, dec(2)?)),
            Some("CASE") => {
                let name = fields.get(1).ok_or_else(bad)?.to_string();
                let precision = fields.get(2).ok_or_else(bad)?.to_string();
                case = Some((name, precision, dec(3)? as usize));
            }
            Some("S") => {
                if dec(1)? as usize != steps.len() {
                    return Err(format!("step {} out of order", dec(1)?));
                }
                let bits = StepBits {
                    rotors: [hex(3)?, hex(4)?, hex(5)?, hex(6)?],
                    digest: hex(7)?,
                };
                steps.push((dec(2)?, bits));
            }
            Some("STACK") => stack = Some(dec(1)?),

            Some("END") => ended = true,
            _ => {}
        }
    }
    if !ended {
        return Err("the firmware did not finish (no END line)".into());
    }
    Ok(Output {
        calibration: calibration.ok_or("no CAL line")?,
        case: case.ok_or("no CASE line")?,
        steps,
        stack: stack.ok_or("no STACK line")?,
    })
}
