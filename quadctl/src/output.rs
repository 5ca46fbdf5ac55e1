//! Writing results: to a file (always atomically, never through a symbolic link, never onto an
//! input, never over a device, FIFO, socket or directory) or to stdout, where a closed pipe
//! (`quadctl wind | head`) is a normal end, not an error. The output folder of a run, its
//! manifest and its lock are in [`crate::outdir`].
//!
//! Every exit path leaves no temporary file: an error removes it, SIGINT, SIGTERM and SIGHUP
//! remove what is registered with [`track`] before the process ends (the signal waits for a
//! [`critical`] section to finish), and a temporary file left by a killed run (SIGKILL) is
//! removed by the next write of the same path. SIGXFSZ (`ulimit -f`) is ignored, so a write
//! past the limit fails with EFBIG and is reported like a full disk.

use std::io::{ErrorKind, Write};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, OnceLock};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::error::{CliError, CliResult};

/// Paths removed when a signal ends the process, in order of registration.
static CLEANUP: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
/// Held by a step that must not be cut in two (one file's write, a folder's switch): the
/// signal's cleanup waits for it.
static CRITICAL: Mutex<()> = Mutex::new(());

fn lock_ignoring_poison<T>(m: &'static Mutex<T>) -> MutexGuard<'static, T> {
    m.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Ignore SIGXFSZ (once per process): a write past `ulimit -f` then fails with EFBIG and gets
/// a message, instead of the process dying without one.
pub fn install() {
    static DONE: OnceLock<()> = OnceLock::new();
    DONE.get_or_init(|| {
        #[cfg(unix)]
        {
            // A handler that only sets an unread flag: the signal's default action (end the
            // process) no longer happens, and the write returns EFBIG.
            let flag = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
            let _ = signal_hook::flag::register(signal_hook::consts::SIGXFSZ, flag);
        }
    });
}

/// Install the handler of SIGINT, SIGTERM and SIGHUP (once per process): a thread that waits
/// for one, removes every path registered with [`track`] (after any [`critical`] section in
/// progress), says so, and ends the process as the signal would have.
fn install_interrupt() {
    static DONE: OnceLock<()> = OnceLock::new();
    DONE.get_or_init(|| {
        #[cfg(unix)]
        {
            use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
            if let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP])
            {
                let _ = std::thread::Builder::new()
                    .name("quadctl-signals".into())
                    .spawn(move || {
                        if let Some(sig) = signals.forever().next() {
                            interrupted(sig);
                        }
                    });
            }
        }
    });
}

#[cfg(unix)]
fn interrupted(sig: i32) {
    let _critical = lock_ignoring_poison(&CRITICAL);
    let paths = std::mem::take(&mut *lock_ignoring_poison(&CLEANUP));
    let mut removed = Vec::new();
    for p in paths.iter().rev() {
        let gone = match std::fs::symlink_metadata(p) {
            Ok(m) if m.is_dir() => std::fs::remove_dir_all(p).is_ok(),
            Ok(_) => std::fs::remove_file(p).is_ok(),
            Err(_) => false,
        };
        if gone {
            removed.push(format!("`{}`", p.display()));
        }
    }
    let name = match sig {
        signal_hook::consts::SIGINT => "SIGINT",
        signal_hook::consts::SIGTERM => "SIGTERM",
        _ => "SIGHUP",
    };
    if removed.is_empty() {
        diag!("error: interrupted by {name}");
    } else {
        diag!(
            "error: interrupted by {name}; nothing of this run was kept (removed {}); earlier results are as they were",
            removed.join(", ")
        );
    }
    // End as the signal would have (the parent sees it); 128 + the signal if that fails.
    let _ = signal_hook::low_level::emulate_default_handler(sig);
    std::process::exit(128 + sig);
}

/// Register `path` (a file or a folder) for removal should a signal end the process.
pub fn track(path: &Path) {
    install_interrupt();
    lock_ignoring_poison(&CLEANUP).push(path.to_path_buf());
}

/// Take `path` off the list of [`track`].
pub fn untrack(path: &Path) {
    let mut list = lock_ignoring_poison(&CLEANUP);
    if let Some(i) = list.iter().rposition(|p| p == path) {
        list.remove(i);
    }
}

/// Hold off the signal's cleanup while the guard lives (one file's write, a folder's switch).
pub fn critical() -> MutexGuard<'static, ()> {
    lock_ignoring_poison(&CRITICAL)
}

/// "cannot write `path`: reason; what to do", with what a full disk or the file size limit
/// asks for.
pub fn write_failure(path: &Path, err: &std::io::Error) -> CliError {
    // ENOSPC and EFBIG have these numbers on Linux, the BSDs and macOS.
    let advice = match err.raw_os_error() {
        Some(28) => "no space is left on its file system; free some or write elsewhere".to_string(),
        Some(27) => "the file would pass this process's file size limit (`ulimit -f`); raise the limit or write elsewhere".to_string(),
        _ => "check that the directory exists and is writable".to_string(),
    };
    CliError::failure(format!(
        "cannot write `{}`: {err}; {advice}",
        path.display()
    ))
}

/// What a non-regular file is, for messages.
fn kind_of(m: &std::fs::Metadata) -> &'static str {
    let t = m.file_type();
    if t.is_dir() {
        return "a directory";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    "not a regular file"
}

/// What `path` is when it is neither missing, nor a regular file, nor a symbolic link to one or
/// a dangling one: `a character device`, `a symbolic link to a FIFO`, ...
pub fn special_kind(path: &Path) -> Option<String> {
    let own = std::fs::symlink_metadata(path).ok()?;
    if own.file_type().is_symlink() {
        let target = std::fs::metadata(path).ok()?;
        return (!target.is_file()).then(|| format!("a symbolic link to {}", kind_of(&target)));
    }
    (!own.is_file()).then(|| kind_of(&own).to_string())
}

/// Refuse an output path that is a directory, device, FIFO or socket, or a symbolic link to
/// one: quadctl replaces only regular files (and symbolic links to them or dangling ones,
/// replacing the link, never writing its target).
pub fn refuse_special(path: &Path) -> CliResult {
    match special_kind(path) {
        None => Ok(()),
        Some(kind) => Err(CliError::usage(format!(
            "`{}` is {kind}: quadctl writes only regular files and never replaces anything else; \
             give the path of a file, or leave out the output path to write to stdout",
            path.display()
        ))),
    }
}

/// Write `text` to `path` (atomically, see [`write_atomic`]), or to stdout when `path` is `None`.
pub fn emit(text: &str, path: Option<&Path>) -> CliResult {
    match path {
        Some(p) => write_atomic(p, text.as_bytes()),
        None => stdout(text),
    }
}

/// [`emit`] for a command's own output file (`generate -o`, `export -o`): an existing file is
/// replaced only when it begins with `signature`, as every file the command writes does (an
/// earlier run's output), or with `force`; anyone else's file is refused.
pub fn emit_owned(
    text: &str,
    path: Option<&Path>,
    signature: &str,
    force: bool,
    what: &str,
) -> CliResult {
    let Some(p) = path else {
        return stdout(text);
    };
    refuse_foreign(p, signature, force, what)?;
    write_atomic(p, text.as_bytes())
}

/// Refuse to replace `path` when it exists and is not the command's own earlier output (it
/// does not begin with `signature`), unless `force`; special files are refused always.
pub fn refuse_foreign(path: &Path, signature: &str, force: bool, what: &str) -> CliResult {
    refuse_special(path)?;
    if !force && std::fs::symlink_metadata(path).is_ok() && !begins_with(path, signature.as_bytes())
    {
        return Err(CliError::usage(format!(
            "`{}` exists and is not {what} (it does not begin with `{}`); give another path, or \
             --force to replace it",
            path.display(),
            signature.escape_debug()
        )));
    }
    Ok(())
}

/// Whether the file at `path` begins with `prefix` (only that many bytes are read).
fn begins_with(path: &Path, prefix: &[u8]) -> bool {
    use std::io::Read;
    let Ok(file) = std::fs::File::open(path) else {
        return false;
    };
    let mut head = Vec::with_capacity(prefix.len());
    file.take(prefix.len() as u64)
        .read_to_end(&mut head)
        .is_ok_and(|_| head == prefix)
}

/// Write `text` to a new file `path` atomically; an existing `path` (a dangling symbolic link
/// included) is refused unless `replace`.
pub fn write_new(path: &Path, text: &str, replace: bool) -> CliResult {
    if std::fs::symlink_metadata(path).is_ok() && !replace {
        return Err(CliError::usage(format!(
            "`{}` exists; give another path or --force to replace it",
            path.display()
        )));
    }
    write_atomic(path, text.as_bytes())
}

/// The temporary file beside `path` that [`write_atomic`] and [`Sink`] write first:
/// `.NAME.PID.tmp` in the same directory, so the rename stays on one file system.
fn temporary(path: &Path) -> PathBuf {
    let (dir, name) = dir_and_name(path);
    dir.join(format!(".{name}.{}.tmp", std::process::id()))
}

fn dir_and_name(path: &Path) -> (PathBuf, String) {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    (dir.to_path_buf(), name)
}

/// Whether process `pid` runs (Linux: `/proc/PID`); `None` where that cannot be told.
pub fn pid_alive(pid: u32) -> Option<bool> {
    if !Path::new("/proc/self").exists() {
        return None;
    }
    Some(Path::new(&format!("/proc/{pid}")).exists())
}

/// Remove the temporary files of `path` (`.NAME.PID.tmp`) that runs no longer running left
/// (killed, SIGKILL included): this process's own and those of pids that are gone. A running
/// process's is left alone.
pub fn remove_leftovers(path: &Path) -> Vec<(PathBuf, u64)> {
    let (dir, name) = dir_and_name(path);
    let prefix = format!(".{name}.");
    let mut removed = Vec::new();
    let Ok(entries) = std::fs::read_dir(&dir) else {
        return removed;
    };
    for entry in entries.flatten() {
        let file = entry.file_name();
        let Some(file) = file.to_str() else { continue };
        let Some(pid) = file
            .strip_prefix(&prefix)
            .and_then(|rest| rest.strip_suffix(".tmp"))
            .and_then(|pid| pid.parse::<u32>().ok())
        else {
            continue;
        };
        let ours = pid == std::process::id();
        if !ours && pid_alive(pid) != Some(false) {
            continue;
        }
        let p = entry.path();
        let Ok(meta) = std::fs::symlink_metadata(&p) else {
            continue;
        };
        if meta.is_file() && std::fs::remove_file(&p).is_ok() && !ours {
            removed.push((p, meta.len()));
        }
    }
    removed
}

/// Create the temporary file for `path` (never through a symbolic link: `create_new` refuses
/// an existing name, a link included), registered for removal on a signal. Leftovers of killed
/// runs beside it are removed first, with a note.
fn create_temporary(path: &Path) -> CliResult<(PathBuf, std::fs::File)> {
    install();
    for (p, bytes) in remove_leftovers(path) {
        diag!(
            "note: removed `{}` ({bytes} bytes), the unfinished output of a run that was killed",
            p.display()
        );
    }
    let tmp = temporary(path);
    track(&tmp);
    let file = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&tmp)
        .map_err(|e| {
            untrack(&tmp);
            write_failure(&tmp, &e)
        })?;
    Ok((tmp, file))
}

/// Remove a temporary file (an error, a refusal) and take it off the signal's list.
fn discard(tmp: &Path) {
    let _ = std::fs::remove_file(tmp);
    untrack(tmp);
}

/// Move a complete temporary file onto `path`. The rename replaces `path` itself: a symbolic
/// link there is replaced, its target is never written. A non-regular file that appeared
/// there meanwhile is not replaced.
fn commit(tmp: &Path, file: std::fs::File, path: &Path) -> CliResult {
    let synced = file.sync_all();
    drop(file);
    if let Err(e) = synced {
        discard(tmp);
        return Err(write_failure(path, &e));
    }
    if let Err(e) = refuse_special(path) {
        discard(tmp);
        return Err(e);
    }
    let _critical = critical();
    let renamed = std::fs::rename(tmp, path);
    discard(tmp);
    renamed.map_err(|e| write_failure(path, &e))
}

/// Write `bytes` to `path` atomically: a temporary file beside it, synced, then renamed, so a
/// crash, a signal or a full disk leaves either the old file or the new one, never a
/// truncated one. A directory, device, FIFO or socket at `path` is refused.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> CliResult {
    refuse_special(path)?;
    let (tmp, mut file) = create_temporary(path)?;
    if let Err(e) = file.write_all(bytes) {
        drop(file);
        discard(&tmp);
        return Err(write_failure(path, &e));
    }
    commit(&tmp, file, path)
}

/// Whether `a` and `b` name the same existing file (hard links and symbolic links included).
pub fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        #[cfg(unix)]
        (Ok(x), Ok(y)) => {
            use std::os::unix::fs::MetadataExt;
            x.dev() == y.dev() && x.ino() == y.ino()
        }
        #[cfg(not(unix))]
        (Ok(_), Ok(_)) => match (a.canonicalize(), b.canonicalize()) {
            (Ok(x), Ok(y)) => x == y,
            _ => false,
        },
        _ => false,
    }
}

/// Refuse to write `out` when it is one of the command's `inputs`.
pub fn not_an_input(out: &Path, inputs: &[&Path]) -> CliResult {
    match inputs.iter().find(|i| same_file(out, i)) {
        Some(i) => Err(CliError::usage(format!(
            "`{}` is the input `{}`; writing it would destroy it: give another output path",
            out.display(),
            i.display()
        ))),
        None => Ok(()),
    }
}

/// Write `text` to stdout; a closed pipe is not an error.
pub fn stdout(text: &str) -> CliResult {
    install();
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(stdout_failure(&e)),
    }
}

fn stdout_failure(e: &std::io::Error) -> CliError {
    let advice = match e.raw_os_error() {
        Some(28) => "; no space is left where it goes",
        Some(27) => "; it passed this process's file size limit (`ulimit -f`)",
        _ => "",
    };
    CliError::failure(format!("cannot write to stdout: {e}{advice}"))
}

/// Create `dir` (and its parents); a dangling symbolic link or a file in its place is named
/// as such.
pub fn create_dir(dir: &Path) -> CliResult {
    if let Ok(m) = std::fs::symlink_metadata(dir) {
        if m.file_type().is_symlink() && std::fs::metadata(dir).is_err() {
            let target = std::fs::read_link(dir)
                .map(|t| format!(" (to `{}`)", t.display()))
                .unwrap_or_default();
            return Err(CliError::usage(format!(
                "the output directory `{}` is a dangling symbolic link{target}; remove it or pick another with --out",
                dir.display()
            )));
        }
        if !dir.is_dir() {
            return Err(CliError::usage(format!(
                "the output directory `{}` is a file, not a directory; pick another with --out",
                dir.display()
            )));
        }
    }
    std::fs::create_dir_all(dir).map_err(|e| {
        CliError::failure(format!(
            "cannot create the output directory `{}`: {e}; pick another with --out",
            dir.display()
        ))
    })
}

/// A progress bar on stderr, hidden when stderr is not a terminal or when `hidden`.
pub fn progress(len: u64, hidden: bool, what: &str) -> ProgressBar {
    use std::io::IsTerminal;
    if hidden || !std::io::stderr().is_terminal() {
        return ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::hidden());
    }
    let bar = ProgressBar::new(len);
    if let Ok(style) =
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} {elapsed_precise} eta {eta}")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(what.to_string());
    bar
}

/// A buffered line sink for long outputs (CSV, JSON lines): a file, written to a temporary
/// file renamed onto the path by [`Sink::finish`] (a failed or interrupted run leaves the old
/// file, or none, and no temporary file), or stdout, where a closed pipe ends the output quietly.
pub struct Sink {
    out: Box<dyn Write>,
    path: Option<(PathBuf, PathBuf)>,
    file: Option<std::io::BufWriter<std::fs::File>>,
    closed: bool,
    /// Flush stdout after every write (a stream a program reads line by line).
    flush_each: bool,
}

impl Sink {
    /// Open `path` for writing, or stdout.
    pub fn open(path: Option<&Path>) -> CliResult<Sink> {
        match path {
            Some(p) => {
                refuse_special(p)?;
                let (tmp, file) = create_temporary(p)?;
                Ok(Sink {
                    out: Box::new(std::io::sink()),
                    path: Some((p.to_path_buf(), tmp)),
                    file: Some(std::io::BufWriter::new(file)),
                    closed: false,
                    flush_each: false,
                })
            }
            None => {
                install();
                Ok(Sink {
                    out: Box::new(std::io::BufWriter::new(std::io::stdout().lock())),
                    path: None,
                    file: None,
                    closed: false,
                    flush_each: false,
                })
            }
        }
    }

    /// The same sink, its stdout flushed after every write when `on` (a file is written whole
    /// at [`Sink::finish`] either way).
    pub fn flush_each(mut self, on: bool) -> Self {
        self.flush_each = on;
        self
    }

    /// Whether the reader went away (stdout only); further writes are dropped.
    pub fn closed(&self) -> bool {
        self.closed
    }

    /// Write one chunk.
    pub fn write(&mut self, text: &str) -> CliResult {
        if self.closed {
            return Ok(());
        }
        let r = match &mut self.file {
            Some(f) => f.write_all(text.as_bytes()),
            None if self.flush_each => self
                .out
                .write_all(text.as_bytes())
                .and_then(|()| self.out.flush()),
            None => self.out.write_all(text.as_bytes()),
        };
        self.check(r)
    }

    /// Flush at the end (and move the file into place).
    pub fn finish(mut self) -> CliResult {
        if self.closed {
            return Ok(());
        }
        match (self.file.take(), self.path.take()) {
            (Some(f), Some((path, tmp))) => {
                let file = f.into_inner().map_err(|e| {
                    discard(&tmp);
                    write_failure(&path, e.error())
                })?;
                commit(&tmp, file, &path)
            }
            _ => {
                let r = self.out.flush();
                self.check(r)
            }
        }
    }

    fn check(&mut self, r: std::io::Result<()>) -> CliResult {
        match r {
            Ok(()) => Ok(()),
            Err(e) if e.kind() == ErrorKind::BrokenPipe && self.path.is_none() => {
                self.closed = true;
                Ok(())
            }
            Err(e) => Err(match &self.path {
                Some((p, _)) => write_failure(p, &e),
                None => stdout_failure(&e),
            }),
        }
    }
}

impl Drop for Sink {
    /// A sink dropped before [`Sink::finish`] (an error) removes its temporary file.
    fn drop(&mut self) {
        if let Some((_, tmp)) = &self.path {
            self.file = None;
            discard(tmp);
        }
    }
}
