//! `quadctl sweep`'s files and `quadctl merge`'s checks: the sweep's first line, shards of one
//! sweep covering it exactly once, plausible values, the bounded reading of the inputs, and
//! neither command writing over what it must not.

mod common;
use common::*;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Duration;

const HEADER: &str = "run,seed,delta_mass,mass,controller,impl,ise,iae,er,f1,f2,f3,f4,\
max_error,t_end,diverged,ripple,samples,failed_solves,iteration_limits,invalid_measurements,\
invalid_previews,clipped,degraded,tracking_rms,tracking_max";

/// `quadctl ARGS` with its address space limited to 4 GB, so that a merge reading without a
/// bound fails (allocation failure) instead of exhausting the machine.
fn quadctl_limited(args: &[&std::ffi::OsStr]) -> Command {
    let mut c = Command::new("sh");
    c.arg("-c")
        .arg("ulimit -v 4000000 && exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_quadctl"))
        .args(args);
    c
}

/// The paper's scenario for `seconds`, its tracking error scored from the start (so that the
/// short flights fill the tracking columns).
fn scenario(dir: &Path, name: &str, seconds: f64) -> PathBuf {
    let text = quadctl_spec::PAPER_SCENARIO
        .replace("duration = 100.0", &format!("duration = {seconds:?}"))
        + "\n[metrics]\ntracking_from = 0.0\n";
    assert_ne!(
        text,
        quadctl_spec::PAPER_SCENARIO,
        "the duration line moved"
    );
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// `quadctl sweep` of `scenario` with `args` into `out` (one shard when `shard`); its output.
fn sweep_cmd(scenario: &Path, args: &[&str], out: &Path, shard: Option<&str>) -> Command {
    let mut c = quadctl(&[]);
    c.arg("sweep").args(args).arg("--scenario").arg(scenario);
    c.arg("--out").arg(out);
    if let Some(s) = shard {
        c.args(["--shard", s]);
    }
    c
}

/// A sweep that must succeed.
fn sweep(scenario: &Path, args: &[&str], out: &Path, shard: Option<&str>) {
    let o = run(sweep_cmd(scenario, args, out, shard));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

/// Every shard i/n of a sweep into `out`; the files.
fn shards(scenario: &Path, args: &[&str], out: &Path, n: usize) -> Vec<PathBuf> {
    (1..=n)
        .map(|i| {
            sweep(scenario, args, out, Some(&format!("{i}/{n}")));
            out.join(format!("sweep-{i}-of-{n}.csv"))
        })
        .collect()
}

fn merge(files: &[PathBuf], out: &Path, force: bool) -> Output {
    let mut c = quadctl(&[]);
    c.arg("merge").args(files).arg("--out").arg(out);
    if force {
        c.arg("--force");
    }
    run(c)
}

/// A merge that must be refused (exit 1), write nothing and say all of `said`.
fn refused(files: &[PathBuf], out: &Path, said: &[&str]) {
    let o = merge(files, out, true);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{files:?}: {err}");
    for s in said {
        assert!(err.contains(s), "`{s}` not in: {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
    assert!(!out.join("sweep.csv").exists(), "a refused merge wrote");
}

/// Rewrite the rows of a sweep CSV: `f(run, row)` gives the new row, or `None` to drop it.
/// Lines that are not rows (the first column not a run number) are kept.
fn edit_rows(path: &Path, f: impl Fn(usize, &str) -> Option<String>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut out = String::new();
    for line in text.lines() {
        let new = match line.split(',').next().and_then(|r| r.parse::<usize>().ok()) {
            Some(run) => f(run, line),
            None => Some(line.to_string()),
        };
        if let Some(l) = new {
            out.push_str(&l);
            out.push('\n');
        }
    }
    std::fs::write(path, out).unwrap();
}

/// `line` with column `col` set to `value`.
fn with_column(line: &str, col: usize, value: &str) -> String {
    let mut cols: Vec<&str> = line.split(',').collect();
    cols[col] = value;
    cols.join(",")
}

fn column_of(name: &str) -> usize {
    HEADER.split(',').position(|h| h == name).unwrap()
}

// ------------------------------------------------------------------ the files' line

#[test]
fn merged_is_the_unsharded_sweep_line_and_all() {
    let dir = tempfile::tempdir().unwrap();
    let sc = scenario(dir.path(), "sc.toml", 0.5);
    let args = [
        "--seeds",
        "3..5",
        "--mass-variation",
        "0..1",
        "--mass-steps",
        "2",
        "--controllers",
        "mpc,astsmdo",
    ];
    let whole = dir.path().join("whole");
    sweep(&sc, &args, &whole, None);
    let files = shards(&sc, &args, &dir.path().join("shards"), 3);
    let merged = dir.path().join("merged");
    let o = merge(&files, &merged, false);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let expected = std::fs::read_to_string(whole.join("sweep.csv")).unwrap();
    let got = std::fs::read_to_string(merged.join("sweep.csv")).unwrap();
    assert_eq!(got, expected, "byte for byte");

    let mut lines = expected.lines();
    let first = lines.next().unwrap();
    assert!(first.starts_with("# quadctl sweep: quadctl="), "{first}");
    for field in [
        "seeds=3..5",
        "delta_mass=0;1",
        "controllers=mpc;mpc+astsmdo",
        "impl=generated",
        "runs=8",
        "mass=5",
    ] {
        assert!(first.contains(field), "{field} not in {first}");
    }
    assert!(!first.contains("shard="), "{first}");
    assert_eq!(lines.next(), Some(HEADER));
    // Every run has its tracking RMS and max, RMS ≤ max.
    let (rms, max) = (column_of("tracking_rms"), column_of("tracking_max"));
    for row in expected.lines().skip(2) {
        let cols: Vec<&str> = row.split(',').collect();
        let (r, m): (f64, f64) = (cols[rms].parse().unwrap(), cols[max].parse().unwrap());
        assert!(r > 0.0 && r <= m, "{row}");
    }
    for (i, f) in files.iter().enumerate() {
        let text = std::fs::read_to_string(f).unwrap();
        let line = text.lines().next().unwrap();
        assert_eq!(line, format!("{first} shard={}/3", i + 1));
    }
}

// ------------------------------------------------------------------ what sweep replaces

#[test]
fn sweep_refuses_to_replace_a_file_it_did_not_write() {
    let dir = tempfile::tempdir().unwrap();
    let sc = scenario(dir.path(), "sc.toml", 0.2);
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    let args = ["--seeds", "1..2", "--controllers", "mpc"];
    for (name, shard) in [("sweep.csv", None), ("sweep-1-of-2.csv", Some("1/2"))] {
        let theirs = out.join(name);
        std::fs::write(&theirs, "someone's notes\n").unwrap();
        let o = run(sweep_cmd(&sc, &args, &out, shard));
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(
            err.contains(name) && err.contains("--force") && err.contains("not a sweep's"),
            "{err}"
        );
        // Refused before flying: no summary.
        assert!(
            o.stdout.is_empty(),
            "{}",
            String::from_utf8_lossy(&o.stdout)
        );
        assert_eq!(
            std::fs::read_to_string(&theirs).unwrap(),
            "someone's notes\n"
        );
        // With --force it is replaced; a sweep's own file is replaced without.
        let mut forced = sweep_cmd(&sc, &args, &out, shard);
        forced.arg("--force");
        let o = run(forced);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert!(std::fs::read_to_string(&theirs)
            .unwrap()
            .starts_with("# quadctl sweep:"));
        sweep(&sc, &args, &out, shard);
    }
    // A sweep.csv of an older quadctl (its header, without the tracking columns, first) is a
    // sweep's too.
    let older = HEADER.strip_suffix(",tracking_rms,tracking_max").unwrap();
    std::fs::write(out.join("sweep.csv"), format!("{older}\n")).unwrap();
    sweep(&sc, &args, &out, None);
}

// ------------------------------------------------------------------ what merge writes over

#[test]
fn merge_refuses_to_write_onto_its_input_even_with_force() {
    let dir = tempfile::tempdir().unwrap();
    let sc = scenario(dir.path(), "sc.toml", 0.2);
    let d = dir.path().join("d");
    sweep(&sc, &["--seeds", "1..3", "--controllers", "mpc"], &d, None);
    let input = d.join("sweep.csv");
    let before = std::fs::read(&input).unwrap();
    // The file itself, and a hard link to it.
    let link = dir.path().join("link.csv");
    std::fs::hard_link(&input, &link).unwrap();
    for given in [&input, &link] {
        let o = merge(std::slice::from_ref(given), &d, true);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains("is the input"), "{err}");
    }
    assert_eq!(std::fs::read(&input).unwrap(), before);
}

// ------------------------------------------------------------------ one sweep, exactly once

#[test]
fn merge_refuses_shards_of_different_sweeps() {
    let dir = tempfile::tempdir().unwrap();
    let sc = scenario(dir.path(), "sc.toml", 0.2);
    let a = shards(
        &sc,
        &["--seeds", "1..5", "--controllers", "mpc"],
        &dir.path().join("a"),
        2,
    );
    // Seeds 101..105: merged with a's shard 1/2 the runs would be seeds 1, 102, 3, 104.
    let b = shards(
        &sc,
        &["--seeds", "101..105", "--controllers", "mpc"],
        &dir.path().join("b"),
        2,
    );
    refused(
        &[a[0].clone(), b[1].clone()],
        &dir.path().join("m1"),
        &["sweep-2-of-2.csv`:1", "seeds=101..105", "seeds=1..5"],
    );
    // The same seeds over another scenario, or with other controllers.
    let other = scenario(dir.path(), "other.toml", 0.3);
    let c = shards(
        &other,
        &["--seeds", "1..5", "--controllers", "mpc"],
        &dir.path().join("c"),
        2,
    );
    refused(
        &[a[0].clone(), c[1].clone()],
        &dir.path().join("m2"),
        &["c/sweep-2-of-2.csv`:1", "scenario=fnv1a64:"],
    );
    let d = shards(
        &sc,
        &["--seeds", "1..5", "--controllers", "mpc,smdo"],
        &dir.path().join("d"),
        2,
    );
    refused(
        &[a[0].clone(), d[1].clone()],
        &dir.path().join("m3"),
        &["d/sweep-2-of-2.csv`:1", "controllers=mpc;mpc+smdo"],
    );
    // A shard's file renamed to another shard's name.
    let renamed = dir.path().join("renamed");
    std::fs::create_dir(&renamed).unwrap();
    std::fs::copy(&a[0], renamed.join("sweep-2-of-2.csv")).unwrap();
    refused(
        &[a[0].clone(), renamed.join("sweep-2-of-2.csv")],
        &dir.path().join("m4"),
        &["renamed/sweep-2-of-2.csv`:1", "line says shard 1/2"],
    );
}

#[test]
fn merge_refuses_a_sweep_with_its_last_seed_or_row_removed() {
    let dir = tempfile::tempdir().unwrap();
    let sc = scenario(dir.path(), "sc.toml", 0.2);
    let args = ["--seeds", "1..4", "--controllers", "mpc"];
    // The last seed's rows removed from every shard: what is left looks like seeds 1..3.
    let files = shards(&sc, &args, &dir.path().join("s"), 2);
    let seed = column_of("seed");
    for f in &files {
        edit_rows(f, |_, l| {
            (l.split(',').nth(seed) != Some("3")).then(|| l.to_string())
        });
    }
    refused(
        &files,
        &dir.path().join("m1"),
        &[
            "run 2 (seed 3",
            "is missing",
            "the files hold 2 of the sweep's 3 runs",
        ],
    );
    // The unsharded sweep's last row removed.
    let whole = dir.path().join("w");
    sweep(&sc, &args, &whole, None);
    let csv = whole.join("sweep.csv");
    edit_rows(&csv, |run, l| (run != 2).then(|| l.to_string()));
    refused(
        &[csv],
        &dir.path().join("m2"),
        &["run 2 (seed 3", "missing"],
    );
}

#[test]
fn merge_refuses_two_runs_of_one_seed_mass_and_controller_without_panicking() {
    let dir = tempfile::tempdir().unwrap();
    let sc = scenario(dir.path(), "sc.toml", 0.2);
    let whole = dir.path().join("w");
    sweep(
        &sc,
        &["--seeds", "1..3", "--controllers", "mpc,smdo"],
        &whole,
        None,
    );
    // Runs 0..2 as seed 1 mpc, seed 1 smdo, seed 1 mpc: run 3 dropped, run 2's seed made 1.
    let csv = whole.join("sweep.csv");
    edit_rows(&csv, |run, l| match run {
        2 => Some(with_column(l, column_of("seed"), "1")),
        3 => None,
        _ => Some(l.to_string()),
    });
    refused(
        &[csv],
        &dir.path().join("m"),
        &[
            "sweep.csv`:5",
            "run 2 is seed 1",
            "the sweep's run 2 is seed 2",
        ],
    );
}

// ------------------------------------------------------------------ plausible values

#[test]
fn merge_refuses_non_finite_and_negative_metrics() {
    let dir = tempfile::tempdir().unwrap();
    let sc = scenario(dir.path(), "sc.toml", 0.2);
    let files = shards(
        &sc,
        &["--seeds", "1..3", "--controllers", "mpc"],
        &dir.path().join("s"),
        2,
    );
    let original = std::fs::read_to_string(&files[1]).unwrap();
    let mut n = 0;
    for name in [
        "ise",
        "iae",
        "er",
        "f1",
        "f4",
        "max_error",
        "t_end",
        "ripple",
        "tracking_rms",
        "tracking_max",
    ] {
        for value in ["NaN", "inf", "-inf", "-1e308", "-0.5"] {
            std::fs::write(&files[1], &original).unwrap();
            edit_rows(&files[1], |run, l| {
                Some(match run {
                    1 => with_column(l, column_of(name), value),
                    _ => l.to_string(),
                })
            });
            n += 1;
            refused(
                &files,
                &dir.path().join(format!("m{n}")),
                &[
                    "sweep-2-of-2.csv`:3",
                    &format!("`{value}` ({name})"),
                    "finite number ≥ 0",
                ],
            );
        }
    }
    // Counts past the samples.
    std::fs::write(&files[1], &original).unwrap();
    edit_rows(&files[1], |run, l| {
        Some(match run {
            1 => with_column(l, column_of("clipped"), "1000000"),
            _ => l.to_string(),
        })
    });
    refused(
        &files,
        &dir.path().join("counts"),
        &[
            "sweep-2-of-2.csv`:3",
            "1000000 clipped, more than the run's",
        ],
    );
}

#[test]
fn merge_refuses_a_mass_inconsistent_with_delta_mass() {
    let dir = tempfile::tempdir().unwrap();
    let sc = scenario(dir.path(), "sc.toml", 0.2);
    let whole = dir.path().join("w");
    sweep(
        &sc,
        &[
            "--seeds",
            "1..2",
            "--controllers",
            "mpc",
            "--mass-variation",
            "0..1",
            "--mass-steps",
            "2",
        ],
        &whole,
        None,
    );
    let csv = whole.join("sweep.csv");
    // Run 1 is Δm 1 kg on the paper's 5 kg: mass 6, not 7.
    edit_rows(&csv, |run, l| {
        Some(match run {
            1 => with_column(l, column_of("mass"), "7"),
            _ => l.to_string(),
        })
    });
    refused(
        &[csv],
        &dir.path().join("m"),
        &[
            "sweep.csv`:4",
            "mass `7` kg",
            "nominal 5 kg + Δm 1 kg is 6 kg",
        ],
    );
}

// ------------------------------------------------------------------ what merge reads

fn mkfifo(path: &Path) {
    let ok = Command::new("mkfifo").arg(path).status().unwrap().success();
    assert!(ok, "mkfifo {}", path.display());
}

#[test]
fn merge_refuses_a_fifo_unread() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("sweep-1-of-1.csv");
    mkfifo(&fifo);
    let link = dir.path().join("link.csv");
    std::os::unix::fs::symlink(&fifo, &link).unwrap();
    for (given, said) in [(&fifo, "is a FIFO"), (&link, "a symbolic link to a FIFO")] {
        let mut c = quadctl(&[]);
        c.arg("merge")
            .arg(given)
            .arg("--out")
            .arg(dir.path().join("out"));
        // Nothing writes the FIFO: a merge that opened it would wait for ever.
        let o = run_limited(c, Duration::from_secs(20));
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(
            err.contains(said) && err.contains("not a sweep CSV"),
            "{err}"
        );
    }
}

#[test]
fn merge_refuses_a_device_unread() {
    let dir = tempfile::tempdir().unwrap();
    // A character device like /dev/zero (1, 5), made here: endless zeros.
    let zero = dir.path().join("sweep.csv");
    let made = Command::new("mknod")
        .arg(&zero)
        .args(["c", "1", "5"])
        .status()
        .unwrap()
        .success();
    assert!(made, "mknod (needs root) {}", zero.display());
    let o = run_limited(
        quadctl_limited(&[
            "merge".as_ref(),
            zero.as_os_str(),
            "--out".as_ref(),
            dir.path().join("out").as_os_str(),
        ]),
        Duration::from_secs(30),
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("is a character device"), "{err}");
}

#[test]
fn merge_refuses_files_past_its_size_cap_and_says_the_cap() {
    let dir = tempfile::tempdir().unwrap();
    // Sparse: 5 GiB of zeros that take no disk space.
    let big = dir.path().join("sweep.csv");
    std::fs::File::create(&big)
        .unwrap()
        .set_len(5 << 30)
        .unwrap();
    let o = run_limited(
        quadctl_limited(&[
            "merge".as_ref(),
            big.as_os_str(),
            "--out".as_ref(),
            dir.path().join("out").as_os_str(),
        ]),
        Duration::from_secs(30),
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("5368709120 bytes") && err.contains("4294967296 bytes"),
        "{err}"
    );
    let help = run({
        let mut c = quadctl(&[]);
        c.args(["merge", "--help"]);
        c
    });
    let text = String::from_utf8_lossy(&help.stdout);
    assert!(text.contains("at most 4 GiB"), "{text}");
}
