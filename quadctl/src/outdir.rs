//! The output folder of a run (`fly --out DIR`): a lock, a staging folder, and a manifest.
//!
//! - Lock: `DIR/.quadctl.lock`, created exclusively, naming the host, the boot, the process id
//!   and the process's start time; removed when the run ends. A second run into `DIR` meanwhile
//!   is refused naming the pid. A lock is taken over, with a note saying why, when its run
//!   cannot be going: its pid is gone, or now belongs to a process that started later than the
//!   run (a reused pid), or it was written before the machine last booted, or it is empty or
//!   holds no pid (a run killed as it started). A lock of another host is never taken over.
//! - Staging: the run's files are written to `DIR/.quadctl-run/`, each synced; nothing in `DIR`
//!   changes while they are written, so a failed or interrupted run (an error, a full disk,
//!   `ulimit -f`, SIGINT, SIGTERM, SIGKILL) leaves the previous run as it was. The folder
//!   holds a marker, [`STAGING_MARKER`], from the moment it is made: a folder of that name
//!   without it is not quadctl's and is never deleted (an empty one is, it holds nothing).
//! - Switch: the new manifest is written into the staging folder last; from then on the new
//!   run is complete, and the switch is only renames and deletions: the previous run's files
//!   that the new one does not write are deleted, its manifest removed, the new files renamed
//!   into `DIR`, the new manifest last. A switch cut short is finished by the next run; a
//!   staging folder without a manifest is an unfinished run and is deleted.
//! - So `DIR/manifest.json` always names the files of one complete run, and every file it
//!   lists is that run's. A file in the way that no manifest lists (someone else's) is refused
//!   unless `--force`, and so is a file it lists whose content changed since (its size or its
//!   hash is not the manifest's: someone edited it); a directory, device, FIFO or socket in
//!   the way always; an input of the run is never written.

use std::io::{ErrorKind, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{CliError, CliResult};
use crate::fnv::{self, fnv1a};
use crate::output;

/// The lock's file name.
pub const LOCK: &str = ".quadctl.lock";
/// The manifest's file name.
pub const MANIFEST: &str = "manifest.json";
/// The staging folder's name.
pub const STAGING: &str = ".quadctl-run";
/// The file in a staging folder that says quadctl made it.
pub const STAGING_MARKER: &str = ".quadctl-staging";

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
    /// FNV-1a 64-bit hash of its content, 16 hex digits ([`content_hash`]); absent in the
    /// manifests of earlier versions, whose files are judged by their size alone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fnv1a64: Option<String>,
}

/// Where a run stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    /// Nothing written yet.
    Idle,
    /// Files being written to the staging folder: dropping it removes them.
    Staging,
    /// The switch began (the staged run is complete): a failure leaves it for the next run.
    Switching,
    /// The new run is in place.
    Done,
}

/// An output folder being written (holds its lock until dropped).
#[derive(Debug)]
pub struct OutDir {
    dir: PathBuf,
    lock: PathBuf,
    staging: PathBuf,
    inputs: Vec<PathBuf>,
    files: Vec<ManifestFile>,
    phase: Phase,
    /// `--force`: files in the way, someone else's or changed since the manifest, may go.
    force: bool,
}

impl OutDir {
    /// Create `dir` if needed, take its lock, and finish or discard what an interrupted run
    /// left (a staging folder, temporary files), saying what was done.
    pub fn lock(dir: &Path, inputs: &[&Path]) -> CliResult<OutDir> {
        output::install();
        output::create_dir(dir)?;
        let lock = dir.join(LOCK);
        {
            let _critical = output::critical();
            take_lock(&lock, dir)?;
            output::track(&lock);
        }
        let mut out = OutDir {
            dir: dir.to_path_buf(),
            lock,
            staging: dir.join(STAGING),
            inputs: inputs.iter().map(|p| p.to_path_buf()).collect(),
            files: Vec::new(),
            phase: Phase::Idle,
            force: false,
        };
        out.recover()?;
        Ok(out)
    }

    /// A staging folder of an interrupted run: finished when its manifest was written (the run
    /// was complete), deleted otherwise.
    fn recover(&mut self) -> CliResult {
        let Ok(meta) = std::fs::symlink_metadata(&self.staging) else {
            return Ok(());
        };
        if !meta.is_dir() {
            return Err(CliError::usage(format!(
                "`{}` is in the way of quadctl's staging folder and is not one; move it away or \
                 give another --out",
                self.staging.display()
            )));
        }
        let marked =
            std::fs::symlink_metadata(self.staging.join(STAGING_MARKER)).is_ok_and(|m| m.is_file());
        if !marked {
            // Empty: a run killed as it made the folder; nothing to lose.
            if std::fs::remove_dir(&self.staging).is_ok() {
                diag!(
                    "note: removed `{}`, the unfinished (empty) staging folder of a run killed as \
                     it made it; the previous run in {} is as it was",
                    self.staging.display(),
                    self.dir.display()
                );
                return Ok(());
            }
            return Err(CliError::usage(format!(
                "`{}` is in the way of quadctl's staging folder and is not one (it has no \
                 `{STAGING_MARKER}`, which quadctl writes in every staging folder it makes, so \
                 quadctl does not delete it); move it away or give another --out",
                self.staging.display()
            )));
        }
        // A staged run is complete when its manifest was written and every file it lists is
        // in the staging folder or, moved by a switch cut short, in the folder.
        let complete = read_manifest(&self.staging.join(MANIFEST)).filter(|m| {
            m.files.iter().all(|f| {
                plain_name(&f.name)
                    && [self.staging.join(&f.name), self.dir.join(&f.name)]
                        .iter()
                        .any(|p| std::fs::symlink_metadata(p).is_ok_and(|m| m.len() == f.bytes))
            })
        });
        match complete {
            Some(m) => {
                let _critical = output::critical();
                self.phase = Phase::Switching;
                let removed = self.switch(&m)?;
                self.phase = Phase::Done;
                diag!(
                    "note: finished putting in place the run an interrupted quadctl had completed \
                     in {} ({} files){}",
                    self.dir.display(),
                    m.files.len(),
                    removed_note(&removed)
                );
                self.phase = Phase::Idle;
            }
            None => {
                let (n, bytes) = tree_size(&self.staging);
                std::fs::remove_dir_all(&self.staging).map_err(|e| {
                    CliError::failure(format!(
                        "cannot remove `{}`, the unfinished files of an interrupted run: {e}; \
                         remove it by hand",
                        self.staging.display()
                    ))
                })?;
                diag!(
                    "note: removed `{}` ({n} files, {bytes} bytes), the unfinished files of an \
                     interrupted run; the previous run in {} is as it was",
                    self.staging.display(),
                    self.dir.display()
                );
            }
        }
        Ok(())
    }

    /// Refuse (before any work) to write `names` over files no manifest lists, unless `force`,
    /// over a directory, device, FIFO or socket, or over an input; and remove the temporary
    /// files that killed runs of an earlier quadctl left for these names.
    pub fn prepare(&self, names: &[String], force: bool) -> CliResult {
        let listed = self.previous_files();
        if !force {
            for f in &listed {
                let Some(how) = self.changed(f) else { continue };
                let fate = if names.contains(&f.name) {
                    "replace"
                } else {
                    "delete"
                };
                return Err(CliError::usage(format!(
                    "`{}` changed since the run that wrote it ({how}); this run would {fate} it: \
                     move it away or give another --out, or --force to {fate} it",
                    self.dir.join(&f.name).display()
                )));
            }
        }
        let previous: Vec<String> = listed.into_iter().map(|f| f.name).collect();
        let ours = |n: &str| previous.iter().any(|p| p == n) || n == MANIFEST;
        for n in names.iter().map(String::as_str).chain([MANIFEST]) {
            let path = self.dir.join(n);
            if let Some(kind) = output::special_kind(&path) {
                return Err(CliError::usage(format!(
                    "`{}` is {kind}, where this run writes a file; quadctl never replaces one: \
                     move it away or give another --out",
                    path.display()
                )));
            }
            output::not_an_input(&path, &self.input_refs())?;
            if !force && !ours(n) && std::fs::symlink_metadata(&path).is_ok() {
                return Err(CliError::usage(format!(
                    "`{}` exists and is not from an earlier quadctl run (no `{MANIFEST}` lists it); \
                     give another --out, or --force to replace it",
                    path.display()
                )));
            }
            for (p, bytes) in output::remove_leftovers(&path) {
                diag!(
                    "note: removed `{}` ({bytes} bytes), the unfinished file of a run that was killed",
                    p.display()
                );
            }
        }
        Ok(())
    }

    /// The previous run's files (none without a readable manifest).
    fn previous_files(&self) -> Vec<ManifestFile> {
        read_manifest(&self.dir.join(MANIFEST))
            .map(|m| m.files)
            .unwrap_or_default()
    }

    /// How the previous run's file `f` in the folder differs from what its manifest says, or
    /// `None` when it is as written (or gone, or not a regular file: a link is replaced, its
    /// target never written).
    fn changed(&self, f: &ManifestFile) -> Option<String> {
        if !plain_name(&f.name) || f.name == MANIFEST {
            return None;
        }
        let path = self.dir.join(&f.name);
        let meta = std::fs::symlink_metadata(&path).ok()?;
        if !meta.is_file() {
            return None;
        }
        if meta.len() != f.bytes {
            return Some(format!(
                "it has {} bytes, the manifest lists {}",
                meta.len(),
                f.bytes
            ));
        }
        let listed = f.fnv1a64.as_deref()?;
        match file_hash(&path) {
            Ok(now) if now == listed => None,
            Ok(_) => Some("its content is not the one the manifest lists".into()),
            Err(e) => Some(format!("it cannot be read to compare: {e}")),
        }
    }

    fn input_refs(&self) -> Vec<&Path> {
        self.inputs.iter().map(PathBuf::as_path).collect()
    }

    /// The path of `name` in the folder.
    pub fn path(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    /// Start writing `names` (checked again, see [`OutDir::prepare`]): an empty staging folder.
    pub fn begin(&mut self, names: &[String], force: bool) -> CliResult {
        self.prepare(names, force)?;
        self.force = force;
        {
            // Created, marked and registered as one step: a signal in between would leave it
            // behind.
            let _critical = output::critical();
            std::fs::create_dir(&self.staging)
                .map_err(|e| output::write_failure(&self.staging, &e))?;
            let marker = self.staging.join(STAGING_MARKER);
            if let Err(e) = std::fs::write(
                &marker,
                format!(
                    "staging folder of quadctl fly, pid {}\n",
                    std::process::id()
                ),
            ) {
                let _ = std::fs::remove_file(&marker);
                let _ = std::fs::remove_dir(&self.staging);
                return Err(output::write_failure(&marker, &e));
            }
            output::track(&self.staging);
        }
        self.phase = Phase::Staging;
        Ok(())
    }

    /// Write one file of the run (into the staging folder, synced) and record it for the
    /// manifest.
    pub fn write(&mut self, name: &str, bytes: &[u8]) -> CliResult {
        if self.phase != Phase::Staging || !plain_name(name) {
            return Err(CliError::failure(format!(
                "internal: `{name}` written outside a run's staging; this is a bug in quadctl"
            )));
        }
        let shown = self.dir.join(name);
        let _critical = output::critical();
        std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(self.staging.join(name))
            .and_then(|mut f| f.write_all(bytes).and_then(|()| f.sync_all()))
            .map_err(|e| self.unfinished(&shown, &e))?;
        self.files.push(ManifestFile {
            name: name.to_string(),
            bytes: bytes.len() as u64,
            fnv1a64: Some(content_hash(bytes)),
        });
        Ok(())
    }

    /// A write of the run failed: nothing of it is kept, the previous run stays.
    fn unfinished(&self, path: &Path, e: &std::io::Error) -> CliError {
        let mut err = output::write_failure(path, e);
        err.message.push_str(&format!(
            "; nothing of this run was kept, the previous run in {} is as it was",
            self.dir.display()
        ));
        err
    }

    /// Write the manifest (the run is complete), put the run in place of the previous one, and
    /// release the lock. Returns the previous run's files that were deleted.
    pub fn finish(mut self, run: Vec<(String, String)>) -> CliResult<Vec<String>> {
        let m = Manifest {
            command: "quadctl fly".into(),
            version: env!("CARGO_PKG_VERSION").into(),
            run,
            files: self.files.clone(),
        };
        let mut text = serde_json::to_string_pretty(&m).unwrap_or_else(|_| "{}".into());
        text.push('\n');
        let _critical = output::critical();
        let staged = self.staging.join(MANIFEST);
        std::fs::File::create(&staged)
            .and_then(|mut f| f.write_all(text.as_bytes()).and_then(|()| f.sync_all()))
            .and_then(|()| sync_dir(&self.staging))
            .map_err(|e| self.unfinished(&self.dir.join(MANIFEST), &e))?;
        // From here on the staged run is complete: a failure leaves it for the next run.
        self.phase = Phase::Switching;
        output::untrack(&self.staging);
        let removed = self.switch(&m)?;
        self.phase = Phase::Done;
        Ok(removed)
    }

    /// Put the complete run staged with manifest `m` in place: delete the previous run's files
    /// it does not write, remove the previous manifest, move the files, the manifest last.
    /// Only renames and deletions, each safe to repeat, so a switch cut short is finished by
    /// running it again.
    fn switch(&self, m: &Manifest) -> CliResult<Vec<String>> {
        let manifest = self.dir.join(MANIFEST);
        let new: Vec<&str> = m.files.iter().map(|f| f.name.as_str()).collect();
        let previous = self.previous_files();
        // Edited while this run flew (checked before it started): kept, or refused below.
        let changed: Vec<&str> = previous
            .iter()
            .filter(|f| !self.force && self.changed(f).is_some())
            .map(|f| f.name.as_str())
            .collect();
        let mut removed = Vec::new();
        for p in previous.iter().map(|f| &f.name) {
            if !plain_name(p) || new.contains(&p.as_str()) || p == MANIFEST {
                continue;
            }
            let path = self.dir.join(p);
            let regular = std::fs::symlink_metadata(&path).is_ok_and(|m| !m.is_dir());
            if !regular
                || changed.contains(&p.as_str())
                || self.inputs.iter().any(|i| output::same_file(&path, i))
            {
                continue;
            }
            if std::fs::remove_file(&path).is_ok() {
                removed.push(p.clone());
            }
        }
        let cut_short = |what: &Path, e: &std::io::Error| {
            CliError::failure(format!(
                "cannot put `{}` in place: {e}; the complete run waits in `{}`, and the next \
                 `quadctl fly --out {}` finishes putting it in place",
                what.display(),
                self.staging.display(),
                self.dir.display()
            ))
        };
        match std::fs::remove_file(&manifest) {
            Err(e) if e.kind() != ErrorKind::NotFound => return Err(cut_short(&manifest, &e)),
            _ => {}
        }
        for name in new.iter().filter(|n| plain_name(n)) {
            let from = self.staging.join(name);
            let to = self.dir.join(name);
            if std::fs::symlink_metadata(&from).is_err() {
                if std::fs::symlink_metadata(&to).is_ok() {
                    continue; // moved by the switch that was cut short
                }
                return Err(CliError::failure(format!(
                    "`{}` of the staged run is missing; run `quadctl fly --out {}` again",
                    from.display(),
                    self.dir.display()
                )));
            }
            if output::special_kind(&to).is_some()
                || changed.contains(name)
                || self.inputs.iter().any(|i| output::same_file(&to, i))
            {
                return Err(CliError::failure(format!(
                    "`{}` became a non-regular file or an input of this run, or was edited, \
                     while it flew; the complete run waits in `{}`: move `{}` away and run again",
                    to.display(),
                    self.staging.display(),
                    to.display()
                )));
            }
            std::fs::rename(&from, &to).map_err(|e| cut_short(&to, &e))?;
        }
        std::fs::rename(self.staging.join(MANIFEST), &manifest)
            .map_err(|e| cut_short(&manifest, &e))?;
        let _ = std::fs::remove_dir_all(&self.staging);
        let _ = sync_dir(&self.dir);
        Ok(removed)
    }
}

impl Drop for OutDir {
    fn drop(&mut self) {
        if self.phase == Phase::Staging {
            let _critical = output::critical();
            let _ = std::fs::remove_dir_all(&self.staging);
            output::untrack(&self.staging);
        }
        let _ = std::fs::remove_file(&self.lock);
        output::untrack(&self.lock);
    }
}

/// "; removed `a`, `b` of the previous run", or nothing.
pub fn removed_note(removed: &[String]) -> String {
    if removed.is_empty() {
        return String::new();
    }
    let list: Vec<String> = removed.iter().map(|r| format!("`{r}`")).collect();
    format!("; removed {} of the previous run", list.join(", "))
}

/// A manifest of quadctl's at `path`, if there is one that parses (at most 1 MiB is read).
fn read_manifest(path: &Path) -> Option<Manifest> {
    use std::io::Read;
    let meta = std::fs::symlink_metadata(path).ok()?;
    if !meta.is_file() || meta.len() > 1 << 20 {
        return None;
    }
    let mut text = String::new();
    std::fs::File::open(path)
        .ok()?
        .take(1 << 20)
        .read_to_string(&mut text)
        .ok()?;
    serde_json::from_str::<Manifest>(&text).ok()
}

/// Files and bytes under `dir`, one level (the staging folder has no subfolders), its
/// [`STAGING_MARKER`] not counted.
fn tree_size(dir: &Path) -> (usize, u64) {
    std::fs::read_dir(dir).map_or((0, 0), |entries| {
        entries
            .flatten()
            .filter(|e| e.file_name() != STAGING_MARKER)
            .filter_map(|e| e.metadata().ok())
            .fold((0, 0), |(n, b), m| (n + 1, b + m.len()))
    })
}

/// The FNV-1a 64-bit hash of `bytes`, 16 lower-case hex digits: what a manifest records to
/// tell a file edited since from the one the run wrote (a check against accidents, not an
/// adversary).
pub fn content_hash(bytes: &[u8]) -> String {
    format!("{:016x}", fnv1a(fnv::OFFSET, bytes))
}

/// [`content_hash`] of the file at `path`, read in chunks.
fn file_hash(path: &Path) -> std::io::Result<String> {
    use std::io::Read;
    let mut file = std::fs::File::open(path)?;
    let mut buf = vec![0u8; 1 << 16];
    let mut h = fnv::OFFSET;
    loop {
        let n = file.read(&mut buf)?;
        if n == 0 {
            return Ok(format!("{h:016x}"));
        }
        h = fnv1a(h, &buf[..n]);
    }
}

/// Sync a directory's entries (renames and creations in it) to disk.
fn sync_dir(dir: &Path) -> std::io::Result<()> {
    #[cfg(unix)]
    {
        std::fs::File::open(dir)?.sync_all()
    }
    #[cfg(not(unix))]
    {
        let _ = dir;
        Ok(())
    }
}

/// A name inside the folder: no separator, not `.` or `..`.
fn plain_name(n: &str) -> bool {
    !n.is_empty() && n != "." && n != ".." && !n.contains(['/', '\\'])
}

// ------------------------------------------------------------------------------- the lock

/// Who holds a lock, as its file says.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
struct Holder {
    pid: u32,
    host: Option<String>,
    boot: Option<String>,
    /// The process's start, clock ticks after boot (`/proc/PID/stat`, field 22).
    start: Option<u64>,
}

impl Holder {
    /// This process.
    fn me() -> Holder {
        let pid = std::process::id();
        Holder {
            pid,
            host: read_proc("/proc/sys/kernel/hostname"),
            boot: read_proc("/proc/sys/kernel/random/boot_id"),
            start: start_ticks(pid),
        }
    }

    fn text(&self) -> String {
        let mut t = format!("pid {}\n", self.pid);
        for (k, v) in [("host", &self.host), ("boot", &self.boot)] {
            if let Some(v) = v {
                t.push_str(&format!("{k} {v}\n"));
            }
        }
        if let Some(s) = self.start {
            t.push_str(&format!("start {s}\n"));
        }
        t
    }

    /// `pid N` (the current format) with `host`, `boot`, `start` lines, or a bare pid (the
    /// format of earlier versions). `None`: no pid in it.
    fn parse(text: &str) -> Option<Holder> {
        let text = text.trim();
        if let Ok(pid) = text.parse::<u32>() {
            return Some(Holder {
                pid,
                ..Holder::default()
            });
        }
        let mut h = Holder::default();
        let mut pid = None;
        for line in text.lines() {
            let (k, v) = line.trim().split_once(' ')?;
            let v = v.trim();
            match k {
                "pid" => pid = Some(v.parse().ok()?),
                "host" => h.host = Some(v.to_string()),
                "boot" => h.boot = Some(v.to_string()),
                "start" => h.start = Some(v.parse().ok()?),
                _ => {}
            }
        }
        h.pid = pid?;
        Some(h)
    }
}

/// The first line of a small `/proc` file.
fn read_proc(path: &str) -> Option<String> {
    let text = std::fs::read_to_string(path).ok()?;
    let line = text.lines().next()?.trim();
    (!line.is_empty()).then(|| line.to_string())
}

/// When process `pid` started, clock ticks after boot (Linux).
fn start_ticks(pid: u32) -> Option<u64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name (field 2) may hold spaces and parentheses: count from the last `)`.
    let rest = &stat[stat.rfind(')')? + 1..];
    rest.split_whitespace().nth(19)?.parse().ok()
}

/// When process `pid` started, seconds since the epoch (boot time + start ticks at Linux's
/// fixed USER_HZ of 100).
fn start_epoch(pid: u32) -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/stat").ok()?;
    let btime: f64 = stat
        .lines()
        .find_map(|l| l.strip_prefix("btime "))?
        .trim()
        .parse()
        .ok()?;
    Some(btime + start_ticks(pid)? as f64 / 100.0)
}

/// Why a lock's run cannot be going, or `None` when it may be.
fn stale_reason(lock: &Path, text: &str, me: &Holder) -> Option<String> {
    if text.trim().is_empty() {
        return Some("is empty (a run was killed as it took it)".into());
    }
    let Some(h) = Holder::parse(text) else {
        return Some(format!("holds no pid (it reads {})", shown(text)));
    };
    if h.host.is_some() && me.host.is_some() && h.host != me.host {
        return None; // another machine's run: its pids are not ours to judge
    }
    if h.boot.is_some() && me.boot.is_some() && h.boot != me.boot {
        return Some(format!(
            "was left by pid {} before the machine restarted",
            h.pid
        ));
    }
    if h.pid == me.pid {
        return Some(format!(
            "names pid {}, this very process, which holds no lock",
            h.pid
        ));
    }
    match output::pid_alive(h.pid) {
        Some(false) => return Some(format!("was left by a run that is gone (pid {})", h.pid)),
        None => return None,
        Some(true) => {}
    }
    match h.start {
        Some(start) => {
            if start_ticks(h.pid).is_some_and(|now| now != start) {
                return Some(format!(
                    "names pid {}, which is now another process (the pid was reused)",
                    h.pid
                ));
            }
        }
        None => {
            // An earlier version's lock has no start time: a process that started after the
            // lock was last written cannot be its run.
            let written = std::fs::metadata(lock)
                .and_then(|m| m.modified())
                .ok()
                .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
                .map(|d| d.as_secs_f64());
            if let (Some(written), Some(started)) = (written, start_epoch(h.pid)) {
                if started > written + 1.0 {
                    return Some(format!(
                        "names pid {}, which is now a process started after the lock was written \
                         (the pid was reused)",
                        h.pid
                    ));
                }
            }
        }
    }
    None
}

/// A lock's text for a message: its first 40 characters, control characters escaped.
fn shown(text: &str) -> String {
    let cut: String = text.chars().take(40).collect();
    let more = if text.chars().count() > 40 { "…" } else { "" };
    format!("\"{}{more}\"", cut.escape_debug())
}

/// How long a lock that is empty or holds no pid may be a run's that is writing it this very
/// moment: only an older one is judged.
const LOCK_GRACE: std::time::Duration = std::time::Duration::from_millis(500);

fn take_lock(lock: &Path, dir: &Path) -> CliResult {
    let me = Holder::me();
    for _attempt in 0..4 {
        match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(lock)
        {
            Ok(mut f) => {
                return f
                    .write_all(me.text().as_bytes())
                    .and_then(|()| f.sync_all())
                    .map_err(|e| {
                        drop(f);
                        let _ = std::fs::remove_file(lock);
                        output::write_failure(lock, &e)
                    });
            }
            Err(e) if e.kind() == ErrorKind::AlreadyExists => {
                refuse_foreign_lock(lock)?;
                let text = read_lock(lock);
                let young = std::fs::metadata(lock)
                    .and_then(|m| m.modified())
                    .ok()
                    .and_then(|t| t.elapsed().ok())
                    .is_some_and(|age| age < LOCK_GRACE);
                if young && Holder::parse(&text).is_none() {
                    // Possibly a run writing its lock right now: look again in a moment.
                    std::thread::sleep(LOCK_GRACE);
                    continue;
                }
                match stale_reason(lock, &text, &me) {
                    Some(why) => {
                        if take_over(lock, &text) {
                            diag!("note: the lock `{}` {why}; taking it over", lock.display());
                        }
                        continue;
                    }
                    None => {
                        let holder = Holder::parse(&text);
                        let who = match &holder {
                            Some(h) => match (&h.host, &me.host) {
                                (Some(theirs), Some(mine)) if theirs != mine => {
                                    format!("pid {} on host `{theirs}`, ", h.pid)
                                }
                                _ => format!("pid {}, ", h.pid),
                            },
                            None => String::new(),
                        };
                        return Err(CliError::failure(format!(
                            "`{}` is in use by another quadctl run ({who}lock `{}`); wait for it \
                             to finish or give another --out (delete the lock if no run is going)",
                            dir.display(),
                            lock.display()
                        )));
                    }
                }
            }
            Err(e) => return Err(output::write_failure(lock, &e)),
        }
    }
    Err(CliError::failure(format!(
        "cannot take the lock `{}`: other runs keep taking it; give another --out",
        lock.display()
    )))
}

/// A lock is a regular file quadctl wrote: anything else at its name (a symbolic link, a
/// directory, a FIFO) is not judged, taken over or followed, but refused by name.
fn refuse_foreign_lock(lock: &Path) -> CliResult {
    let Ok(meta) = std::fs::symlink_metadata(lock) else {
        return Ok(()); // gone meanwhile: the next attempt creates it
    };
    if meta.is_file() {
        return Ok(());
    }
    let what = if meta.file_type().is_symlink() {
        let target = std::fs::read_link(lock)
            .map(|t| format!(" (to `{}`)", t.display()))
            .unwrap_or_default();
        format!("a symbolic link{target}")
    } else if meta.is_dir() {
        "a directory".to_string()
    } else {
        "not a regular file".to_string()
    };
    Err(CliError::usage(format!(
        "`{}` is {what}, not a lock quadctl writes (quadctl neither follows nor removes it); \
         move it away or give another --out",
        lock.display()
    )))
}

/// A lock's text (at most 4 KiB of it; unreadable counts as empty).
fn read_lock(lock: &Path) -> String {
    use std::io::Read;
    let mut bytes = Vec::new();
    let _ = std::fs::File::open(lock).and_then(|f| f.take(4096).read_to_end(&mut bytes));
    String::from_utf8_lossy(&bytes).into_owned()
}

/// Remove a stale lock that still says `text`: moved aside first and checked, so a run that
/// took it over meanwhile keeps its own. Whether this call removed it.
fn take_over(lock: &Path, text: &str) -> bool {
    let aside = lock.with_file_name(format!("{LOCK}.{}.stale", std::process::id()));
    if std::fs::rename(lock, &aside).is_err() {
        return false;
    }
    if read_lock(&aside) == text {
        let _ = std::fs::remove_file(&aside);
        return true;
    }
    // Another run's fresh lock: give it back (unless a third run took the name meanwhile).
    if std::fs::hard_link(&aside, lock).is_ok() {
        let _ = std::fs::remove_file(&aside);
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lock_reads_back_as_written_and_old_locks_are_a_bare_pid() {
        let h = Holder {
            pid: 42,
            host: Some("box".into()),
            boot: Some("b-1".into()),
            start: Some(77),
        };
        assert_eq!(Holder::parse(&h.text()), Some(h));
        assert_eq!(Holder::parse("123\n").map(|h| h.pid), Some(123));
        assert_eq!(Holder::parse(""), None);
        assert_eq!(Holder::parse("garbage\0\n"), None);
        assert_eq!(Holder::parse("pid x\n"), None);
    }

    /// The published FNV-1a 64 test vectors, and the chunked file hash agrees with the one of
    /// the bytes across a chunk boundary.
    #[test]
    fn the_content_hash_is_fnv1a_64() {
        assert_eq!(content_hash(b""), "cbf29ce484222325");
        assert_eq!(content_hash(b"a"), "af63dc4c8601ec8c");
        assert_eq!(content_hash(b"foobar"), "85944171f73967e8");
        let dir = tempfile::tempdir().unwrap();
        let bytes: Vec<u8> = (0..200_000u32).map(|i| (i % 251) as u8).collect();
        let path = dir.path().join("f");
        std::fs::write(&path, &bytes).unwrap();
        assert_eq!(file_hash(&path).unwrap(), content_hash(&bytes));
    }

    #[test]
    fn this_process_has_a_start_time_on_linux() {
        if Path::new("/proc/self/stat").exists() {
            assert!(start_ticks(std::process::id()).is_some());
            assert!(start_epoch(std::process::id()).is_some());
        }
    }
}
