//! The machine a report was measured on.

/// CPU, core count and build profile of the measuring process.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Machine {
    /// CPU model (`model name` of /proc/cpuinfo; `unknown` elsewhere).
    pub cpu: String,
    /// Logical CPUs listed in /proc/cpuinfo (0 when unknown).
    pub logical_cpus: usize,
    /// CPUs this process may run on (`std::thread::available_parallelism`).
    pub available_parallelism: usize,
    /// Target architecture and OS.
    pub target: String,
    /// `release` or `debug` (debug builds are not meaningful timings).
    pub profile: String,
    /// Square roots of the runtime: `std` (vectorisable intrinsic) or `libm`.
    pub sqrt: String,
}

impl Machine {
    /// The current machine.
    pub fn current() -> Self {
        let cpuinfo = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
        let (cpu, logical_cpus) = parse_cpuinfo(&cpuinfo);
        Machine {
            cpu,
            logical_cpus,
            available_parallelism: std::thread::available_parallelism().map_or(0, |n| n.get()),
            target: format!("{}-{}", std::env::consts::ARCH, std::env::consts::OS),
            profile: if cfg!(debug_assertions) {
                "debug"
            } else {
                "release"
            }
            .to_string(),
            sqrt: if quadctl_runtime::STD_SQRT {
                "std"
            } else {
                "libm"
            }
            .to_string(),
        }
    }
}

/// The first `model name` (or `Processor`/`cpu model`, as ARM and others spell it) and the
/// number of `processor` entries.
pub fn parse_cpuinfo(text: &str) -> (String, usize) {
    let mut model = None;
    let mut count = 0;
    for line in text.lines() {
        let Some((key, value)) = line.split_once(':') else {
            continue;
        };
        let key = key.trim();
        if key == "processor" {
            count += 1;
        }
        if model.is_none() && matches!(key, "model name" | "Processor" | "cpu model") {
            model = Some(value.trim().to_string());
        }
    }
    (model.unwrap_or_else(|| "unknown".to_string()), count)
}

impl std::fmt::Display for Machine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} ({} logical CPUs, {} available), {}, {} build, runtime square roots: {}",
            self.cpu,
            self.logical_cpus,
            self.available_parallelism,
            self.target,
            self.profile,
            self.sqrt
        )
    }
}
