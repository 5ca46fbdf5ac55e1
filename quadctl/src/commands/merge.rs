//! `quadctl merge`: the CSVs of `quadctl sweep --shard i/n` back into the `sweep.csv` and the
//! summary table the unsharded sweep writes.
//!
//! The CSV does not record the sweep's size, so completeness is checked from what it holds: a
//! file named `sweep-i-of-n.csv` may hold only the runs k with k mod n = i − 1, every shard
//! 1/n … n/n must be given, the run numbers must be 0..N without a gap or a repeat, N must be
//! seeds × masses × controllers, and run k must be the k-th of that fixed order. Rows are
//! copied verbatim (sorted by run), so the merged file is byte-identical to an unsharded one.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use clap::ValueEnum;

use crate::cli::{ControllerArg, MergeArgs};
use crate::commands::sweep::{self, Job, Outcome, CSV_HEADER};
use crate::error::{read_error, CliError, CliResult};
use crate::output;
use crate::tables::{self, Metrics};

/// One data row and where it came from.
struct Row {
    outcome: Outcome,
    implementation: String,
    text: String,
    file: usize,
    line: usize,
}

/// Run `quadctl merge`.
pub fn run(args: MergeArgs) -> CliResult {
    let files = &args.files;
    let mut rows: Vec<Row> = Vec::new();
    let mut shards: Vec<(usize, usize, usize)> = Vec::new(); // (i, n, file)
    for (file, path) in files.iter().enumerate() {
        let text = std::fs::read_to_string(path).map_err(|e| read_error("sweep CSV", path, &e))?;
        let mut lines = text.lines();
        let header = lines.next().unwrap_or("");
        if header != CSV_HEADER {
            return Err(bad(
                path,
                1,
                format!(
                    "the header is not a quadctl sweep's `{CSV_HEADER}`{}",
                    if file > 0 {
                        format!(" (as in `{}`)", files[0].display())
                    } else {
                        String::new()
                    }
                ),
            ));
        }
        let shard = shard_of(path);
        if let Some((i, n)) = shard {
            shards.push((i, n, file));
        }
        for (k, line) in lines.enumerate() {
            let line_no = k + 2;
            let (outcome, implementation) = parse_row(line).map_err(|m| bad(path, line_no, m))?;
            if let Some((i, n)) = shard {
                if outcome.job.index % n != i - 1 {
                    return Err(bad(
                        path,
                        line_no,
                        format!(
                            "run {} is not shard {i}/{n}'s (it holds the runs k with k mod {n} = {})",
                            outcome.job.index,
                            i - 1
                        ),
                    ));
                }
            }
            rows.push(Row {
                outcome,
                implementation,
                text: line.to_string(),
                file,
                line: line_no,
            });
        }
    }
    check_shards(files, &shards)?;
    if rows.is_empty() {
        return Err(CliError::failure(
            "the files hold no runs, only headers; merge the CSVs of a sweep that ran",
        ));
    }
    rows.sort_by_key(|r| r.outcome.job.index);
    check_runs(files, &rows, &shards)?;

    let outcomes: Vec<Outcome> = rows.iter().map(|r| r.outcome).collect();
    let mut controllers: Vec<ControllerArg> = Vec::new();
    let mut masses: Vec<f64> = Vec::new();
    for o in &outcomes {
        if !controllers.contains(&o.job.controller) {
            controllers.push(o.job.controller);
        }
        if !masses.contains(&o.job.delta_mass) {
            masses.push(o.job.delta_mass);
        }
    }

    let mut csv = format!("{CSV_HEADER}\n");
    for r in &rows {
        csv.push_str(&r.text);
        csv.push('\n');
    }
    output::create_dir(&args.out)?;
    let path = args.out.join("sweep.csv");
    output::write_new(&path, &csv, args.force)?;

    let mut text = format!(
        "quadctl merge: {} runs from {} files, Δm {:?} kg, {} implementation\n\n",
        rows.len(),
        files.len(),
        masses,
        rows[0].implementation,
    );
    text.push_str(&sweep::summary(&outcomes, &controllers, &masses));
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

/// Every named shard claims the same n, none twice, and all n are given.
fn check_shards(files: &[PathBuf], shards: &[(usize, usize, usize)]) -> CliResult {
    let Some(&(_, n, first)) = shards.first() else {
        return Ok(());
    };
    let mut seen: HashMap<usize, usize> = HashMap::new();
    for &(i, m, file) in shards {
        if m != n {
            return Err(CliError::failure(format!(
                "`{}` is shard {i}/{m} but `{}` is of {n} shards; merge only the shards of one sweep",
                files[file].display(),
                files[first].display()
            )));
        }
        if let Some(other) = seen.insert(i, file) {
            return Err(CliError::failure(format!(
                "`{}` and `{}` are both shard {i}/{n}; give each shard once",
                files[other].display(),
                files[file].display()
            )));
        }
    }
    if let Some(i) = (1..=n).find(|i| !seen.contains_key(i)) {
        return Err(CliError::failure(format!(
            "shard {i}/{n} (`sweep-{i}-of-{n}.csv`) is missing; give all {n} shards of the sweep"
        )));
    }
    Ok(())
}

/// The sorted runs are 0..N once each, all of one implementation, and in the sweep's order.
fn check_runs(files: &[PathBuf], rows: &[Row], shards: &[(usize, usize, usize)]) -> CliResult {
    let at = |r: &Row| format!("`{}`:{}", files[r.file].display(), r.line);
    for pair in rows.windows(2) {
        if pair[0].outcome.job.index == pair[1].outcome.job.index {
            return Err(CliError::failure(format!(
                "{}: run {} is also at {}; give each shard once",
                at(&pair[1]),
                pair[1].outcome.job.index,
                at(&pair[0])
            )));
        }
    }
    if let Some((k, r)) = rows
        .iter()
        .enumerate()
        .find(|(k, r)| r.outcome.job.index != *k)
    {
        let owner = shards
            .first()
            .map(|&(_, n, _)| format!(" (shard {}/{n}'s)", k % n + 1))
            .unwrap_or_default();
        return Err(CliError::failure(format!(
            "run {k}{owner} is missing: the next run is {} at {}; give every shard, complete",
            r.outcome.job.index,
            at(r)
        )));
    }
    if let Some(r) = rows
        .iter()
        .find(|r| r.implementation != rows[0].implementation)
    {
        return Err(CliError::failure(format!(
            "{}: the {} implementation, but {} is the {}; merge only the shards of one sweep",
            at(r),
            r.implementation,
            at(&rows[0]),
            rows[0].implementation
        )));
    }
    // The fixed order: run k = (seed · masses + mass) · controllers + controller.
    let distinct = |f: &dyn Fn(&Job) -> u64| {
        let mut v: Vec<u64> = Vec::new();
        for r in rows {
            let x = f(&r.outcome.job);
            if !v.contains(&x) {
                v.push(x);
            }
        }
        v
    };
    let seeds = distinct(&|j| j.seed);
    let masses = distinct(&|j| j.delta_mass.to_bits());
    let controllers = distinct(&|j| j.controller as u64);
    let (m, c) = (masses.len(), controllers.len());
    for (k, r) in rows.iter().enumerate() {
        let j = &r.outcome.job;
        let expected = (seeds[k / (m * c)], masses[k / c % m], controllers[k % c]);
        if (j.seed, j.delta_mass.to_bits(), j.controller as u64) != expected {
            return Err(CliError::failure(format!(
                "{}: run {k} is not the {k}-th of the sweep's order (seed, then mass, then \
                 controller); merge only the shards of one sweep",
                at(r)
            )));
        }
    }
    let expected = seeds.len() * m * c;
    if rows.len() != expected {
        return Err(CliError::failure(format!(
            "the files hold {} runs, but their {} seeds × {m} masses × {c} controllers make \
             {expected}: runs after {} are missing; give every shard, complete",
            rows.len(),
            seeds.len(),
            rows.len().saturating_sub(1)
        )));
    }
    Ok(())
}

/// One data row of `sweep.csv` (the columns of [`CSV_HEADER`]) and its `impl` column.
fn parse_row(line: &str) -> Result<(Outcome, String), String> {
    let cols: Vec<&str> = line.split(',').collect();
    let names: Vec<&str> = CSV_HEADER.split(',').collect();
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
            .map_err(|_| format!("`{}` ({}) is not a number", col(k), names[k]))
    };
    let int = |k: usize| -> Result<u64, String> {
        col(k)
            .parse::<u64>()
            .map_err(|_| format!("`{}` ({}) is not a whole number", col(k), names[k]))
    };
    let controller = ControllerArg::value_variants()
        .iter()
        .copied()
        .find(|c| tables::label(*c) == col(4))
        .ok_or_else(|| format!("`{}` is not a controller", col(4)))?;
    let diverged = match col(15) {
        "true" => true,
        "false" => false,
        other => return Err(format!("`{other}` (diverged) is not true or false")),
    };
    let ripple = match col(16) {
        "" => None,
        _ => Some(num(16)?),
    };
    num(3)?; // The total mass is derived from Δm; only its syntax is checked.
    let counts = quadctl_sim::SampleCounts {
        samples: int(17)?,
        failed_solves: int(18)?,
        iteration_limits: int(19)?,
        invalid_measurements: int(20)?,
        invalid_previews: int(21)?,
        clipped: int(22)?,
    };
    let degraded = match col(23) {
        "true" => true,
        "false" => false,
        other => return Err(format!("`{other}` (degraded) is not true or false")),
    };
    if degraded != counts.degraded() {
        return Err(format!(
            "`degraded` is {degraded} but the counts make it {}",
            counts.degraded()
        ));
    }
    let outcome = Outcome {
        job: Job {
            index: usize::try_from(int(0)?).map_err(|_| "run number too large".to_string())?,
            seed: int(1)?,
            delta_mass: num(2)?,
            controller,
        },
        metrics: Metrics {
            ise: num(6)?,
            iae: num(7)?,
            er: num(8)?,
            rotor: [num(9)?, num(10)?, num(11)?, num(12)?],
            ripple,
            diverged,
            counts,
        },
        max_error: num(13)?,
        t_end: num(14)?,
    };
    Ok((outcome, col(5).to_string()))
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
            "3,2,0.5,7.5,mpc+astsmdo,generated,1,2,3,4,5,6,7,0.1,1,false,,100,2,0,0,0,5,true",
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
            "3,2,0.5,7.5,mpc+astsmdo,generated,1,2,3,4,5,6,7,0.1,1,false,,100,2,0,0,0,5,false"
        )
        .is_err());
        assert!(parse_row("3,2").is_err());
        assert!(parse_row("3,2,0.5,7.5,pid,generated,1,2,3,4,5,6,7,0.1,1,false,").is_err());
    }
}
