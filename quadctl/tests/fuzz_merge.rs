//! `quadctl merge` on whole edited sweeps, through the binary: a valid sweep of seeds × masses
//! × controllers, split into `sweep-i-of-n.csv` shards or left whole, then rows dropped,
//! duplicated or swapped, columns set to NaN, inf, negative or huge values, headers and file
//! names altered. Never a panic (exit 70): a merge succeeds (0, or 3 when degraded) or is
//! refused (1) with one line on stderr.
//!
//! Counts: `QUADCTL_FUZZ_CASES` × 0.001 processes when set (docs/fuzz.md), else 40.

use std::path::Path;

use assert_cmd::Command;
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use quadctl_fuzz::cases;

const HEADER: &str = "run,seed,delta_mass,mass,controller,impl,ise,iae,er,f1,f2,f3,f4,\
max_error,t_end,diverged,ripple,samples,failed_solves,iteration_limits,invalid_measurements,\
invalid_previews,clipped,degraded,tracking_rms,tracking_max";

const CONTROLLERS: [&str; 4] = ["mpc", "mpc+smdo", "mpc+stsmdo", "mpc+astsmdo"];

/// The rows of a sweep in its fixed order (seed, then mass, then controller).
fn sweep(seeds: usize, masses: usize, controllers: usize) -> Vec<String> {
    let mut rows = Vec::new();
    for s in 0..seeds {
        for m in 0..masses {
            for c in CONTROLLERS.iter().take(controllers) {
                let dm = m as f64 * 0.5;
                rows.push(format!(
                    "{},{},{dm},{},{},generated,0.05,0.4,1.2,10,11,12,13,0.2,60,false,0.8,\
                     6000,0,0,0,0,0,false,0.03,0.09",
                    rows.len(),
                    s + 1,
                    5.0 + dm,
                    c
                ));
            }
        }
    }
    rows
}

/// The sweep's first line (`sweep::Identity`) for `sweep(seeds, masses, controllers)`; a
/// shard's file adds ` shard=i/n`.
fn sweep_line(seeds: usize, masses: usize, controllers: usize) -> String {
    const ZERO: &str = "0000000000000000";
    let dm: Vec<String> = (0..masses).map(|m| (m as f64 * 0.5).to_string()).collect();
    format!(
        "# quadctl sweep: quadctl=0.1.0 spec=fnv1a64:{ZERO} scenario=fnv1a64:{ZERO} mass=5 \
         seeds=1..{} delta_mass={} controllers={} impl=generated runs={}",
        seeds + 1,
        dm.join(";"),
        CONTROLLERS[..controllers].join(";"),
        seeds * masses * controllers
    )
}

/// An edit of the sweep's rows or files.
#[derive(Debug, Clone)]
enum Edit {
    DropRow(usize),
    DuplicateRow(usize),
    SwapRows(usize, usize),
    Column(usize, usize, &'static str),
    Header(&'static str),
}

const VALUES: &[&str] = &[
    "",
    "NaN",
    "nan",
    "inf",
    "-inf",
    "-1",
    "-0",
    "1e309",
    "0",
    "1",
    "2",
    "3",
    "99",
    "18446744073709551616",
    "mpc",
    "mpc+smdo",
    "mpc+astsmdo",
    "reference",
    "true",
    "false",
    "0.5",
    "\u{1b}[2J",
];

/// Values of the run, seed, Δm and controller columns.
const KEYS: &[&str] = &[
    "0",
    "1",
    "2",
    "3",
    "4",
    "5",
    "0.5",
    "mpc",
    "mpc+smdo",
    "mpc+stsmdo",
    "mpc+astsmdo",
];

const HEADERS: &[&str] = &["", "run,seed", "RUN,seed", "\u{feff}run"];

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        2 => any::<usize>().prop_map(Edit::DropRow),
        2 => any::<usize>().prop_map(Edit::DuplicateRow),
        2 => (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Edit::SwapRows(a, b)),
        4 => (any::<usize>(), 0usize..26, proptest::sample::select(VALUES)).prop_map(|(r, c, v)| Edit::Column(r, c, v)),
        // The columns that place a run in the sweep's order, with values that keep it valid
        // or move it to another place.
        4 => (any::<usize>(), proptest::sample::select(&[0usize, 1, 2, 4][..]), proptest::sample::select(KEYS))
            .prop_map(|(r, c, v)| Edit::Column(r, c, v)),
        1 => proptest::sample::select(HEADERS).prop_map(Edit::Header),
    ]
}

#[derive(Debug, Clone)]
struct Case {
    seeds: usize,
    masses: usize,
    controllers: usize,
    shards: usize,
    misname: bool,
    edits: Vec<Edit>,
}

fn case() -> impl Strategy<Value = Case> {
    (
        1usize..4,
        1usize..3,
        1usize..5,
        1usize..4,
        proptest::bool::weighted(0.1),
        proptest::collection::vec(edit(), 0..4),
    )
        .prop_map(
            |(seeds, masses, controllers, shards, misname, edits)| Case {
                seeds,
                masses,
                controllers,
                shards,
                misname,
                edits,
            },
        )
}

/// The files of a case: (name, text).
fn files(c: &Case) -> Vec<(String, String)> {
    let mut rows = sweep(c.seeds, c.masses, c.controllers);
    let mut header = HEADER.to_string();
    for e in &c.edits {
        let n = rows.len().max(1);
        match e {
            Edit::DropRow(i) if !rows.is_empty() => {
                rows.remove(i % n);
            }
            Edit::DuplicateRow(i) if !rows.is_empty() => {
                let r = rows[i % n].clone();
                rows.push(r);
            }
            Edit::SwapRows(a, b) if !rows.is_empty() => rows.swap(a % n, b % n),
            Edit::Column(r, col, v) if !rows.is_empty() => {
                let mut cols: Vec<String> = rows[r % n].split(',').map(str::to_string).collect();
                let k = col % cols.len();
                cols[k] = (*v).to_string();
                rows[r % n] = cols.join(",");
            }
            Edit::Header(h) => header = format!("{h}{}", &HEADER[h.len().min(HEADER.len())..]),
            _ => {}
        }
    }
    // Row k goes to shard k mod n (by the row's own run column when it parses).
    let mut out: Vec<(String, String)> = (0..c.shards)
        .map(|i| {
            let name = if c.shards == 1 {
                "sweep.csv".to_string()
            } else if c.misname && i == 0 {
                format!("sweep-{}-of-{}.csv", c.shards + 1, c.shards)
            } else {
                format!("sweep-{}-of-{}.csv", i + 1, c.shards)
            };
            let line = sweep_line(c.seeds, c.masses, c.controllers);
            let shard = match c.shards {
                1 => String::new(),
                n => format!(" shard={}/{n}", i + 1),
            };
            (name, format!("{line}{shard}\n{header}\n"))
        })
        .collect();
    for (k, r) in rows.iter().enumerate() {
        let run = r
            .split(',')
            .next()
            .and_then(|x| x.parse::<usize>().ok())
            .unwrap_or(k);
        let f = &mut out[run % c.shards].1;
        f.push_str(r);
        f.push('\n');
    }
    out
}

/// Merge the files of `c` in a fresh directory; the exit code and stderr.
fn merge(c: &Case, dir: &Path) -> (i32, String) {
    let mut cmd = Command::cargo_bin("quadctl").expect("the quadctl binary");
    cmd.arg("merge");
    for (name, text) in files(c) {
        let p = dir.join(&name);
        std::fs::write(&p, text).expect("write a shard");
        cmd.arg(p);
    }
    cmd.arg("--out").arg(dir.join("out")).arg("--force");
    let out = cmd.output().expect("quadctl runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn fuzz_merge_files() {
    let config = ProptestConfig {
        cases: cases(40, 0.001),
        failure_persistence: None,
        max_shrink_iters: 256,
        ..ProptestConfig::default()
    };
    let result = quadctl_fuzz::runner(config).run(&case(), |c| {
        let dir = tempfile::tempdir().map_err(|e| TestCaseError::fail(e.to_string()))?;
        let (code, stderr) = merge(&c, dir.path());
        prop_assert!(
            [0, 1, 3].contains(&code),
            "exit {code}: {stderr}\nfiles: {:?}",
            files(&c)
        );
        prop_assert!(!stderr.contains("internal error"), "{stderr}");
        Ok(())
    });
    if let Err(e) = result {
        panic!("merge_files: {e}");
    }
}

/// The minimal sweep the fuzz found: three runs of one seed and mass whose controllers are
/// mpc, mpc+smdo, mpc. Two controllers make runs 0..2 of seed 1; run 2 has no seed of its
/// own, and the order check indexed past the seeds (exit 70). Refused now, by name.
#[test]
fn merge_check_runs_out_of_bounds() {
    let row = |k: usize, c: &str| {
        format!("{k},1,2,7,{c},generated,0.05,0.4,1.2,10,11,12,13,0.2,60,false,0.8,6000,0,0,0,0,0,false")
    };
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("sweep.csv");
    std::fs::write(
        &csv,
        format!(
            "{}\n{HEADER}\n{}\n{}\n{}\n",
            sweep_line(1, 1, 2).replace("delta_mass=0", "delta_mass=2"),
            row(0, "mpc"),
            row(1, "mpc+smdo"),
            row(2, "mpc")
        ),
    )
    .unwrap();
    let out = Command::cargo_bin("quadctl")
        .unwrap()
        .arg("merge")
        .arg(&csv)
        .arg("--out")
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(!stderr.contains("internal error"), "{stderr}");
}

/// The generator makes valid sweeps: unedited, sharded or not, they merge (exit 0).
#[test]
fn unedited_sweeps_merge() {
    for shards in 1..=3 {
        let c = Case {
            seeds: 2,
            masses: 2,
            controllers: 2,
            shards,
            misname: false,
            edits: vec![],
        };
        let dir = tempfile::tempdir().unwrap();
        let (code, stderr) = merge(&c, dir.path());
        assert_eq!(code, 0, "{shards} shards: {stderr}");
    }
}
