//! The output folder of a run (`fly --out DIR`): a lock, atomic files, and a manifest.
//!
//! - Lock: `DIR/.quadctl.lock`, created exclusively and holding the process id, removed when the
//!   run ends. A second run into `DIR` meanwhile is refused naming the pid; a lock whose process
//!   is gone (a killed run) is taken over with a note.
//! - Files are written atomically ([`crate::output::write_atomic`]): a symbolic link in `DIR` is
//!   replaced, its target never written; an input of the run is never overwritten.
//! - Manifest: `DIR/manifest.json` lists the run's files and is written last, after every file is
//!   in place; the previous run's manifest is removed before the first file is written, and the
//!   files it lists that the new run does not write are deleted. So a folder's manifest always
//!   names the files of one complete run, and a folder without one holds no complete run.
//!   A file in the way that no manifest of quadctl lists (someone else's) is refused unless
//!   `--force`.

use std::io::ErrorKind;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{CliError, CliResult};
use crate::output;

/// The lock's file name.
pub const LOCK: &str = ".quadctl.lock";
/// The manifest's file name.
pub const MANIFEST: &str = "manifest.json";

/// `manifest.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Manifest {
    /// The command that wrote the folder, `quadctl fly`.
    pub command: String,
    /// quadctl's version.
    pub version: String,
    /// What the run was (spec, scenario, seed, controllers), free-form key/value text.
    pub run: Vec<(String, String)>,
    /// The run's files, in the order written, with their sizes in bytes.
    pub files: Vec<ManifestFile>,
}

/// One file of a manifest.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ManifestFile {
    /// File name inside the folder.
    pub name: String,
    /// Size, bytes.
    pub bytes: u64,
}

/// An output folder being written (holds its lock until dropped).
#[derive(Debug)]
pub struct OutDir {
    dir: PathBuf,
    lock: PathBuf,
    inputs: Vec<PathBuf>,
    files: Vec<ManifestFile>,
}

impl OutDir {
    /// Create `dir` if needed and take its lock.
    pub fn lock(dir: &Path, inputs: &[&Path]) -> CliResult<OutDir> {
        output::create_dir(dir)?;
        let lock = dir.join(LOCK);
        take_lock(&lock, dir)?;
        Ok(OutDir {
            dir: dir.to_path_buf(),
            lock,
            inputs: inputs.iter().map(|p| p.to_path_buf()).collect(),
            files: Vec::new(),
        })
    }

    /// Clear the previous run before writing `names`: remove its manifest and the files it
    /// lists that this run does not write. A file of `names` already there that no manifest
    /// lists is refused unless `force`.
    pub fn begin(&mut self, names: &[String], force: bool) -> CliResult<Vec<String>> {
        let previous = self.check(names, force)?;
        let manifest_path = self.dir.join(MANIFEST);
        if std::fs::symlink_metadata(&manifest_path).is_ok() {
            std::fs::remove_file(&manifest_path)
                .map_err(|e| crate::error::write_error(&manifest_path, &e))?;
        }
        let mut removed = Vec::new();
        for p in previous
            .iter()
            .filter(|p| plain_name(p) && !names.contains(p))
        {
            let path = self.dir.join(p);
            if self.inputs.iter().any(|i| output::same_file(&path, i)) {
                continue;
            }
            if std::fs::remove_file(&path).is_ok() {
                removed.push(p.clone());
            }
        }
        Ok(removed)
    }

    /// Refuse (before any work) to write `names` over files no manifest lists, unless `force`,
    /// or over an input; the previous run's file names.
    pub fn check(&self, names: &[String], force: bool) -> CliResult<Vec<String>> {
        let previous: Vec<String> = match std::fs::read_to_string(self.dir.join(MANIFEST)) {
            Ok(text) => serde_json::from_str::<Manifest>(&text)
                .map(|m| m.files.into_iter().map(|f| f.name).collect())
                .unwrap_or_default(),
            Err(_) => Vec::new(),
        };
        let ours = |n: &str| previous.iter().any(|p| p == n) || n == MANIFEST;
        if !force {
            if let Some(n) = names
                .iter()
                .find(|n| !ours(n) && std::fs::symlink_metadata(self.dir.join(n)).is_ok())
            {
                return Err(CliError::usage(format!(
                    "`{}` exists and is not from an earlier quadctl run (no `{MANIFEST}` lists it); \
                     give another --out, or --force to replace it",
                    self.dir.join(n).display()
                )));
            }
        }
        for n in names {
            output::not_an_input(&self.dir.join(n), &self.input_refs())?;
        }
        Ok(previous)
    }

    fn input_refs(&self) -> Vec<&Path> {
        self.inputs.iter().map(PathBuf::as_path).collect()
    }

    /// The path of `name` in the folder.
    pub fn path(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    /// Write one file atomically and record it for the manifest.
    pub fn write(&mut self, name: &str, bytes: &[u8]) -> CliResult {
        let path = self.dir.join(name);
        output::not_an_input(&path, &self.input_refs())?;
        output::write_atomic(&path, bytes)?;
        self.files.push(ManifestFile {
            name: name.to_string(),
            bytes: bytes.len() as u64,
        });
        Ok(())
    }

    /// Write the manifest (the run is complete) and release the lock.
    pub fn finish(self, run: Vec<(String, String)>) -> CliResult {
        let m = Manifest {
            command: "quadctl fly".into(),
            version: env!("CARGO_PKG_VERSION").into(),
            run,
            files: self.files.clone(),
        };
        let mut text = serde_json::to_string_pretty(&m).unwrap_or_else(|_| "{}".into());
        text.push('\n');
        output::write_atomic(&self.dir.join(MANIFEST), text.as_bytes())
    }
}

impl Drop for OutDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.lock);
    }
}

/// A name inside the folder: no separator, not `.` or `..`.
fn plain_name(n: &str) -> bool {
    !n.is_empty() && n != "." && n != ".." && !n.contains(['/', '\\'])
}

fn take_lock(lock: &Path, dir: &Path) -> CliResult {
    for attempt in 0..2 {
        match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(lock)
        {
            Ok(mut f) => {
                use std::io::Write;
                let _ = writeln!(f, "{}", std::process::id());
                return Ok(());
            }
            Err(e) if e.kind() == ErrorKind::AlreadyExists => {
                let pid = std::fs::read_to_string(lock)
                    .ok()
                    .and_then(|s| s.trim().parse::<u32>().ok());
                // Linux: a lock whose process is gone is stale (a killed run); take it over once.
                let gone = pid.is_some_and(|p| {
                    Path::new("/proc/self").exists() && !Path::new(&format!("/proc/{p}")).exists()
                });
                if gone && attempt == 0 {
                    eprintln!(
                        "note: `{}` was left by a run that is gone (pid {}); taking it over",
                        lock.display(),
                        pid.unwrap_or(0)
                    );
                    let _ = std::fs::remove_file(lock);
                    continue;
                }
                return Err(CliError::failure(format!(
                    "`{}` is in use by another quadctl run ({}lock `{}`); wait for it to finish or \
                     give another --out (delete the lock if no run is going)",
                    dir.display(),
                    pid.map(|p| format!("pid {p}, ")).unwrap_or_default(),
                    lock.display()
                )));
            }
            Err(e) => return Err(crate::error::write_error(lock, &e)),
        }
    }
    Err(CliError::failure(format!(
        "cannot take the lock `{}`; give another --out",
        lock.display()
    )))
}
