//! `quadctl merge`: the CSVs of `quadctl sweep --shard i/n` back into the `sweep.csv` and the
//! summary table the unsharded sweep writes.
//!
//! Each file's first line states its sweep and shard ([`Identity`]): the files must state one
//! sweep (the line without its shard alike) and shards 1/n … n/n once each; every row must be a
//! run of that sweep (number below its runs, in its file's shard, with the seed, Δm and
//! controller of that number in the fixed order, `mass` = nominal + Δm, the line's impl) with
//! plausible values (finite, non-negative metrics, counts within `samples`); and together the
//! rows must hold every run once. The output is the sweep's line without the shard, the header
//! and the rows, sorted by run and copied verbatim: byte-identical to the unsharded sweep's.
//! Inputs are read through [`read_bounded`]: regular files only, [`MAX_INPUT_BYTES`] in all.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use clap::ValueEnum;

use crate::cli::{ControllerArg, MergeArgs};
use crate::commands::sweep::{self, Identity, Job, Outcome, CSV_HEADER};
use crate::error::{read_error, CliError, CliResult};
use crate::output;
use crate::tables::{self, Metrics};
use quadctl_sim::Rotors;
use quadctl_spec::Refusal;

/// The most bytes the files of one merge hold together (a sweep of `sweep`'s 10 000 000 runs
/// takes about 2.5 GB); the help states it.
pub const MAX_INPUT_BYTES: u64 = 4 << 30;

/// The most controller samples a row may count: far past any flight, and small enough that the
/// counts' sums cannot overflow.
const MAX_SAMPLES: u64 = 1 << 53;

/// One data row and where it came from.
struct Row {
    outcome: Outcome,
    text: String,
    file: usize,
    line: usize,
}

/// A value as an error message shows it: control and bidi characters escaped, at most 40
/// characters of it.
pub(crate) fn shown(s: &str) -> String {
    let mut out: String = s.chars().take(40).flat_map(char::escape_debug).collect();
    out = out
        .chars()
        .flat_map(|c| match c {
            '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}' => c.escape_unicode().collect(),
            _ => vec![c],
        })
        .collect();
    if s.chars().nth(40).is_some() {
        out.push('…');
    }
    out
}

/// Read one input whole: a regular file (or a symbolic link to one), of at most `budget`
/// bytes, in UTF-8. A FIFO, device, socket or directory is refused without being opened, and
/// nothing past the budget is read whatever the file claims.
fn read_bounded(path: &Path, budget: u64) -> CliResult<String> {
    let refuse = |what: String| {
        CliError::failure(format!(
            "`{}` is {what}; give the sweep-i-of-n.csv files of `quadctl sweep`",
            path.display()
        ))
    };
    if let Some(kind) = output::special_kind(path) {
        return Err(refuse(format!("{kind}, not a sweep CSV")));
    }
    let too_large = |size: String| {
        refuse(format!(
            "{size}, past the {MAX_INPUT_BYTES} bytes the files of one merge may hold together"
        ))
    };
    quadctl_spec::read_regular(path, budget).map_err(|refusal| match refusal {
        Refusal::Unreadable(_, e) => read_error("sweep CSV", path, &e),
        Refusal::Special(kind) => refuse(format!("{kind}, not a sweep CSV")),
        Refusal::TooLarge(Some(size)) => too_large(format!("{size} bytes")),
        Refusal::TooLarge(None) => too_large("longer than it said".to_string()),
        Refusal::NotUtf8 { offset, .. } => {
            refuse(format!("not UTF-8 text (invalid byte at offset {offset})"))
        }
    })
}

/// Run `quadctl merge`.
pub fn run(args: MergeArgs) -> CliResult {
    let files = &args.files;
    let path = args.out.join("sweep.csv");
    let inputs: Vec<&Path> = files.iter().map(PathBuf::as_path).collect();
    output::not_an_input(&path, &inputs)?;

    let mut budget = MAX_INPUT_BYTES;
    let mut rows: Vec<Row> = Vec::new();
    // The first file's sweep, and each file's shard (i, n).
    let mut sweep_of: Option<Identity> = None;
    let mut sweep_rotors: Option<usize> = None;
    let mut shards: Vec<(usize, usize)> = Vec::new();
    for (file, path) in files.iter().enumerate() {
        let text = read_bounded(path, budget)?;
        budget -= text.len() as u64;
        let mut lines = text.lines();
        let id = Identity::parse(lines.next().unwrap_or("")).map_err(|m| bad(path, 1, m))?;
        let (i, n) = id.shard.map_or((1, 1), |s| (s.index, s.count));
        if let Some((ni, nn)) = shard_of(path) {
            if (ni, nn) != (i, n) {
                return Err(bad(
                    path,
                    1,
                    format!(
                        "the file is named shard {ni}/{nn}'s but its line says {}",
                        match id.shard {
                            Some(_) => format!("shard {i}/{n}"),
                            None => "the whole sweep".to_string(),
                        }
                    ),
                ));
            }
        }
        match &sweep_of {
            None => sweep_of = Some(id.whole()),
            Some(first) => {
                if let Some((theirs, ours)) = difference(first, &id.whole()) {
                    return Err(bad(
                        path,
                        1,
                        format!(
                            "another sweep: `{theirs}`, where `{}`:1 has `{ours}`",
                            files[0].display()
                        ),
                    ));
                }
            }
        }
        let first = sweep_of.as_ref().map_or(&id, |f| f);
        let header = lines.next().unwrap_or_default();
        let Some(rotors) = sweep::header_rotors(header) else {
            return Err(bad(
                path,
                2,
                format!(
                    "the header is not a quadctl sweep's `{CSV_HEADER}` (with `,f5,f6` or \
                     `,f5,f6,f7,f8` after it for six or eight rotors)"
                ),
            ));
        };
        match sweep_rotors {
            None => sweep_rotors = Some(rotors),
            Some(first) if first != rotors => {
                return Err(bad(
                    path,
                    2,
                    format!(
                        "a sweep of {rotors} rotors, where `{}`:2 has {first}",
                        files[0].display()
                    ),
                ));
            }
            Some(_) => {}
        }
        shards.push((i, n));
        for (k, line) in lines.enumerate() {
            let line_no = k + 3;
            let (outcome, implementation) =
                parse_row_of(line, rotors).map_err(|m| bad(path, line_no, m))?;
            check_row(first, (i, n), line, &outcome, &implementation)
                .map_err(|m| bad(path, line_no, m))?;
            rows.push(Row {
                outcome,
                text: line.to_string(),
                file,
                line: line_no,
            });
        }
    }
    let Some(identity) = sweep_of else {
        return Err(CliError::usage("give the sweep CSVs to merge"));
    };
    check_shards(files, &shards)?;
    rows.sort_by_key(|r| r.outcome.job.index);
    check_runs(files, &rows, &identity, shards[0].1)?;

    let outcomes: Vec<Outcome> = rows.iter().map(|r| r.outcome).collect();
    let rotors = sweep_rotors.unwrap_or(4);
    let mut csv = format!("{}\n{}\n", identity.line(), sweep::csv_header(rotors));
    for r in &rows {
        csv.push_str(&r.text);
        csv.push('\n');
    }
    output::create_dir(&args.out)?;
    output::write_new(&path, &csv, args.force)?;

    let mut text = format!(
        "quadctl merge: {} runs from {} files, Δm {:?} kg, {} implementation\n\n",
        rows.len(),
        files.len(),
        identity.masses,
        identity.implementation,
    );
    text.push_str(&sweep::summary(
        &outcomes,
        &identity.controllers,
        &identity.masses,
    ));
    let _ = writeln!(text, "\nwrote {}", path.display());
    output::stdout(&text)?;
    sweep::degraded_error(&outcomes).map_or(Ok(()), Err)
}

/// An inconsistent input: "`file`:line: what".
fn bad(path: &Path, line: usize, what: String) -> CliError {
    CliError::failure(format!(
        "`{}`:{line}: {what}; merge only the shards of one sweep",
        path.display()
    ))
}

/// The first field of the line in which sweep `b` differs from `a`: (`key=b`, `key=a`).
fn difference(a: &Identity, b: &Identity) -> Option<(String, String)> {
    let (la, lb) = (a.line(), b.line());
    la.split(' ')
        .zip(lb.split(' '))
        .find(|(x, y)| x != y)
        .map(|(x, y)| (shown(y), shown(x)))
}

/// `(i, n)` of a file named `sweep-i-of-n.csv`.
fn shard_of(path: &Path) -> Option<(usize, usize)> {
    let name = path.file_name()?.to_str()?;
    let (i, n) = name
        .strip_prefix("sweep-")?
        .strip_suffix(".csv")?
        .split_once("-of-")?;
    let (i, n) = (i.parse().ok()?, n.parse().ok()?);
    (1..=n).contains(&i).then_some((i, n))
}

/// One row against its sweep and its file's shard (i, n): a run of the sweep, of that shard,
/// the k-th of the fixed order, its `mass` the nominal mass + Δm, the sweep's impl.
fn check_row(
    id: &Identity,
    (i, n): (usize, usize),
    line: &str,
    o: &Outcome,
    implementation: &str,
) -> Result<(), String> {
    let k = o.job.index;
    let Some(expected) = id.job(k) else {
        return Err(format!(
            "run {k}, but the sweep has runs 0 to {}",
            id.runs - 1
        ));
    };
    if k % n != i - 1 {
        return Err(format!(
            "run {k} is not shard {i}/{n}'s (it holds the runs k with k mod {n} = {})",
            i - 1
        ));
    }
    let j = &o.job;
    if (j.seed, j.delta_mass.to_bits(), j.controller)
        != (
            expected.seed,
            expected.delta_mass.to_bits(),
            expected.controller,
        )
    {
        return Err(format!(
            "run {k} is seed {}, Δm {} kg, {}, but the sweep's run {k} is seed {}, Δm {} kg, {} \
             (the order is seed, then mass, then controller)",
            j.seed,
            j.delta_mass,
            tables::label(j.controller),
            expected.seed,
            expected.delta_mass,
            tables::label(expected.controller)
        ));
    }
    let mass = line.split(',').nth(3).unwrap_or("");
    let m = id.mass + j.delta_mass;
    if mass.trim().parse::<f64>().map(f64::to_bits) != Ok(m.to_bits()) {
        return Err(format!(
            "mass `{}` kg, but the sweep's nominal {} kg + Δm {} kg is {m} kg",
            shown(mass),
            id.mass,
            j.delta_mass
        ));
    }
    if implementation != id.implementation {
        return Err(format!(
            "the `{}` implementation, but the sweep's line says `{}`",
            shown(implementation),
            id.implementation
        ));
    }
    Ok(())
}

/// Every file states the same n, no shard twice, and all n are given.
fn check_shards(files: &[PathBuf], shards: &[(usize, usize)]) -> CliResult {
    let n = shards[0].1;
    let mut seen: Vec<Option<usize>> = vec![None; n];
    for (file, &(i, m)) in shards.iter().enumerate() {
        if m != n {
            return Err(bad(
                &files[file],
                1,
                format!(
                    "shard {i}/{m}, but `{}` is of {n} shards",
                    files[0].display()
                ),
            ));
        }
        if let Some(other) = seen[i - 1].replace(file) {
            return Err(bad(
                &files[file],
                1,
                format!(
                    "shard {i}/{n}, as `{}` is; give each shard once",
                    files[other].display()
                ),
            ));
        }
    }
    if let Some(i) = seen.iter().position(Option::is_none) {
        let i = i + 1;
        return Err(CliError::failure(format!(
            "shard {i}/{n} (`sweep-{i}-of-{n}.csv`) is missing; give all {n} shards of the sweep"
        )));
    }
    Ok(())
}

/// The sorted rows are runs 0 … N − 1 of the sweep, each once.
fn check_runs(files: &[PathBuf], rows: &[Row], id: &Identity, n: usize) -> CliResult {
    let at = |r: &Row| format!("`{}`:{}", files[r.file].display(), r.line);
    for pair in rows.windows(2) {
        if pair[0].outcome.job.index == pair[1].outcome.job.index {
            return Err(CliError::failure(format!(
                "{}: run {} is also at {}; give each shard once, flown once",
                at(&pair[1]),
                pair[1].outcome.job.index,
                at(&pair[0])
            )));
        }
    }
    // Every index is below N and none repeats: the first k whose row is not run k is missing.
    let missing = (0..id.runs).find(|&k| rows.get(k).is_none_or(|r| r.outcome.job.index != k));
    if let Some(job) = missing.and_then(|k| id.job(k)) {
        let k = job.index;
        return Err(CliError::failure(format!(
            "run {k} (seed {}, Δm {} kg, {}; shard {}/{n}'s) is missing: the files hold {} of \
             the sweep's {} runs; give every shard, complete",
            job.seed,
            job.delta_mass,
            tables::label(job.controller),
            k % n + 1,
            rows.len(),
            id.runs
        )));
    }
    Ok(())
}

/// [`parse_row_of`] for a quadrotor's sweep (the columns of [`CSV_HEADER`]).
#[cfg(test)]
pub(crate) fn parse_row(line: &str) -> Result<(Outcome, String), String> {
    parse_row_of(line, 4)
}

/// One data row of a sweep of `rotors` rotors (the columns of [`sweep::csv_header`]) and its
/// `impl` column: every column parses, the metrics are finite and non-negative, the counts are
/// at most `samples` (at most [`MAX_SAMPLES`]) and `degraded` agrees with them. A message
/// shows a bad value escaped and shortened ([`shown`]).
pub(crate) fn parse_row_of(line: &str, rotors: usize) -> Result<(Outcome, String), String> {
    let cols: Vec<&str> = line.split(',').collect();
    let header = sweep::csv_header(rotors);
    let names: Vec<&str> = header.split(',').collect();
    if cols.len() != names.len() {
        return Err(format!(
            "{} columns, expected the header's {}",
            cols.len(),
            names.len()
        ));
    }
    let col = |k: usize| cols[k].trim();
    let num = |k: usize| -> Result<f64, String> {
        col(k)
            .parse::<f64>()
            .map_err(|_| format!("`{}` ({}) is not a number", shown(col(k)), names[k]))
    };
    // A metric: finite and ≥ 0 (integrals of squares and magnitudes, errors, times).
    let metric = |k: usize| -> Result<f64, String> {
        let x = num(k)?;
        if x.is_finite() && x >= 0.0 {
            Ok(x)
        } else {
            Err(format!(
                "`{}` ({}) is not a finite number ≥ 0, as every metric of a run is",
                shown(col(k)),
                names[k]
            ))
        }
    };
    let int = |k: usize| -> Result<u64, String> {
        col(k)
            .parse::<u64>()
            .map_err(|_| format!("`{}` ({}) is not a whole number", shown(col(k)), names[k]))
    };
    let flag = |k: usize| -> Result<bool, String> {
        match col(k) {
            "true" => Ok(true),
            "false" => Ok(false),
            other => Err(format!(
                "`{}` ({}) is not true or false",
                shown(other),
                names[k]
            )),
        }
    };
    let index = usize::try_from(int(0)?).map_err(|_| "run number too large".to_string())?;
    let seed = int(1)?;
    let delta_mass = num(2)?;
    if !delta_mass.is_finite() {
        return Err(format!(
            "`{}` (delta_mass) is not a finite number",
            shown(col(2))
        ));
    }
    let controller = ControllerArg::value_variants()
        .iter()
        .copied()
        .find(|c| tables::label(*c) == col(4))
        .ok_or_else(|| format!("`{}` is not a controller", shown(col(4))))?;
    num(3)?; // The total mass is checked against the sweep's nominal mass by the caller.
    let implementation = col(5);
    if implementation.is_empty() {
        return Err("the impl column is empty".to_string());
    }
    let diverged = flag(15)?;
    let ripple = match col(16) {
        "" => None,
        _ => Some(metric(16)?),
    };
    let counts = quadctl_sim::SampleCounts {
        samples: int(17)?,
        failed_solves: int(18)?,
        iteration_limits: int(19)?,
        invalid_measurements: int(20)?,
        invalid_previews: int(21)?,
        clipped: int(22)?,
    };
    if counts.samples > MAX_SAMPLES {
        return Err(format!(
            "{} samples, more than the {MAX_SAMPLES} a run may count",
            counts.samples
        ));
    }
    for (name, x) in [
        ("failed_solves", counts.failed_solves),
        ("iteration_limits", counts.iteration_limits),
        ("invalid_measurements", counts.invalid_measurements),
        ("invalid_previews", counts.invalid_previews),
        ("clipped", counts.clipped),
    ] {
        if x > counts.samples {
            return Err(format!(
                "{x} {name}, more than the run's {} samples",
                counts.samples
            ));
        }
    }
    let degraded = flag(23)?;
    if degraded != counts.degraded() {
        return Err(format!(
            "`degraded` is {degraded} but the counts make it {}",
            counts.degraded()
        ));
    }
    // Both or neither: a run too short to measure the tracking error has both cells empty.
    let tracking = match (col(24), col(25)) {
        ("", "") => None,
        ("", _) | (_, "") => {
            return Err(
                "one of tracking_rms and tracking_max is empty: a run has both or neither"
                    .to_string(),
            )
        }
        _ => {
            let (rms, max) = (metric(24)?, metric(25)?);
            // An RMS is at most the largest value (up to the rounding of its sum).
            if rms > max * (1.0 + 1e-9) {
                return Err(format!(
                    "tracking_rms {rms} is above tracking_max {max}: an RMS is at most the largest"
                ));
            }
            Some((rms, max))
        }
    };
    let outcome = Outcome {
        job: Job {
            index,
            seed,
            delta_mass,
            controller,
        },
        metrics: Metrics {
            ise: metric(6)?,
            iae: metric(7)?,
            er: metric(8)?,
            rotor: {
                // f1..f4 at 9..=12, the rotors past the fourth after the other columns.
                let base = CSV_HEADER.split(',').count();
                let ks = (9..=12).chain(base..base + rotors.saturating_sub(4));
                let f = ks.map(metric).collect::<Result<Vec<f64>, String>>()?;
                Rotors::from_slice(&f)
            },
            ripple,
            tracking,
            diverged,
            counts,
        },
        max_error: metric(13)?,
        t_end: metric(14)?,
    };
    Ok((outcome, implementation.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_names() {
        assert_eq!(shard_of(Path::new("out/sweep-2-of-3.csv")), Some((2, 3)));
        assert_eq!(shard_of(Path::new("sweep.csv")), None);
        assert_eq!(shard_of(Path::new("sweep-4-of-3.csv")), None);
        assert_eq!(shard_of(Path::new("sweep-0-of-3.csv")), None);
    }

    #[test]
    fn a_row_parses_back() {
        let (o, imp) = parse_row(
            "3,2,0.5,7.5,mpc+astsmdo,generated,1,2,3,4,5,6,7,0.1,1,false,,100,2,0,0,0,5,true,,",
        )
        .unwrap();
        assert_eq!(imp, "generated");
        assert_eq!((o.job.index, o.job.seed, o.job.delta_mass), (3, 2, 0.5));
        assert_eq!(o.job.controller, ControllerArg::Astsmdo);
        assert_eq!(o.metrics.ripple, None);
        assert_eq!(
            (o.metrics.counts.failed_solves, o.metrics.counts.clipped),
            (2, 5)
        );
        assert!(o.metrics.degraded());
        assert!(parse_row(
            "3,2,0.5,7.5,mpc+astsmdo,generated,1,2,3,4,5,6,7,0.1,1,false,,100,2,0,0,0,5,false,,"
        )
        .is_err());
        assert!(parse_row("3,2").is_err());
        assert!(parse_row("3,2,0.5,7.5,pid,generated,1,2,3,4,5,6,7,0.1,1,false,").is_err());
    }

    #[test]
    fn implausible_values_are_refused() {
        let row = |col: usize, v: &str| {
            let mut c: Vec<&str> =
                "0,1,0,5,mpc,generated,1,2,3,4,5,6,7,0.1,1,false,0.5,100,0,0,0,0,0,false,0.01,0.02"
                    .split(',')
                    .collect();
            c[col] = v;
            c.join(",")
        };
        assert!(parse_row(&row(0, "0")).is_ok());
        assert_eq!(
            parse_row(&row(0, "0")).unwrap().0.metrics.tracking,
            Some((0.01, 0.02))
        );
        assert!(parse_row(&row(24, "")).is_err());
        assert!(parse_row(&row(25, "0.001")).is_err());
        for col in [6, 7, 8, 9, 12, 13, 14, 16, 24, 25] {
            for v in ["NaN", "inf", "-1", "-1e308"] {
                let e = parse_row(&row(col, v)).unwrap_err();
                assert!(e.contains("finite number ≥ 0"), "{col} {v}: {e}");
            }
        }
        assert!(parse_row(&row(2, "NaN")).is_err());
        assert!(parse_row(&row(18, "101"))
            .unwrap_err()
            .contains("more than"));
        let e = parse_row(&row(4, &format!("\u{1b}[2J{}", "x".repeat(500)))).unwrap_err();
        assert!(!e.contains('\u{1b}') && e.len() < 200, "{e}");
    }
}
