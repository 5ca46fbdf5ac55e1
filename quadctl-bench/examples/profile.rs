//! Run one bench case many times, untimed, for a profiler:
//!
//! `valgrind --tool=callgrind --toggle-collect='*Controller>::step' \
//!     target/release/examples/profile generated_step 2000`
//!
//! Cases: generated_step, generated_step_constrained_inactive,
//! generated_step_constrained_active, bare_kernel (toggle on `*BareKernel*call*`),
//! qp_take_off_warm and qp_take_off_cold (toggle on `*solve_qp*`; one pass is the whole 30 s
//! take-off, 3000 samples, sample 0 included). The fixtures are recorded first (3 s of each
//! flight; the QP cases record the whole take-off).

use quadctl_bench::timing::Case;
use quadctl_bench::Fixtures;

fn repeat<C: Case>(case: &mut C, calls: usize) {
    let mut i = 0;
    case.rewind();
    for _ in 0..calls {
        if i >= case.pass_len() {
            case.rewind();
            i = 0;
        }
        case.call(i);
        i += 1;
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map_or("generated_step", String::as_str);
    let calls = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1000);
    if let Some(cold) = match name {
        "qp_take_off_warm" => Some(false),
        "qp_take_off_cold" => Some(true),
        _ => None,
    } {
        match quadctl_bench::qp_replay::record_takeoff(None) {
            Ok(flight) => repeat(
                &mut quadctl_bench::qp_replay::QpReplay::new(&flight, cold),
                calls,
            ),
            Err(e) => {
                eprintln!("error: {e}");
                std::process::exit(1);
            }
        }
        return;
    }
    let f = match Fixtures::record(3.0, 3.0, quadctl_bench::DEFAULT_WINDOW) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    match name {
        "generated_step" => repeat(&mut f.generated_step(), calls),
        "generated_step_constrained_inactive" => repeat(&mut f.constrained_inactive(), calls),
        "generated_step_constrained_active" => repeat(&mut f.constrained_active(), calls),
        "bare_kernel" => repeat(&mut f.bare_kernel(), calls),
        other => eprintln!("unknown case {other}"),
    }
}
