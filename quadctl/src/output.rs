//! Writing results: to a file (always atomically, never through a symbolic link, never onto an
//! input) or to stdout, where a closed pipe (`quadctl wind | head`) is a normal end, not an
//! error. The output folder of a run, its manifest and its lock are in [`crate::outdir`].

use std::io::{ErrorKind, Write};
use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::error::{write_error, CliError, CliResult};

/// Write `text` to `path` (atomically, see [`write_atomic`]), or to stdout when `path` is `None`.
pub fn emit(text: &str, path: Option<&Path>) -> CliResult {
    match path {
        Some(p) => write_atomic(p, text.as_bytes()),
        None => stdout(text),
    }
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
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    dir.join(format!(".{name}.{}.tmp", std::process::id()))
}

/// Create the temporary file for `path` (never through a symbolic link: `create_new` refuses
/// an existing name, a link included).
fn create_temporary(path: &Path) -> CliResult<(PathBuf, std::fs::File)> {
    let tmp = temporary(path);
    // A leftover of this process id (a killed earlier run) is ours to replace.
    let _ = std::fs::remove_file(&tmp);
    let file = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&tmp)
        .map_err(|e| write_error(&tmp, &e))?;
    Ok((tmp, file))
}

/// Move a complete temporary file onto `path`. The rename replaces `path` itself: a symbolic
/// link there is replaced, its target is never written.
fn commit(tmp: &Path, file: std::fs::File, path: &Path) -> CliResult {
    let synced = file.sync_all();
    drop(file);
    synced
        .and_then(|()| std::fs::rename(tmp, path))
        .map_err(|e| {
            let _ = std::fs::remove_file(tmp);
            write_error(path, &e)
        })
}

/// Write `bytes` to `path` atomically: a temporary file beside it, synced, then renamed, so a
/// crash or a full disk leaves either the old file or the new one, never a truncated one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> CliResult {
    let (tmp, mut file) = create_temporary(path)?;
    if let Err(e) = file.write_all(bytes) {
        drop(file);
        let _ = std::fs::remove_file(&tmp);
        return Err(write_error(path, &e));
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
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(CliError::failure(format!("cannot write to stdout: {e}"))),
    }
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
/// file renamed onto the path by [`Sink::finish`] (a killed or failed run leaves the old file,
/// or none), or stdout, where a closed pipe ends the output quietly.
pub struct Sink {
    out: Box<dyn Write>,
    path: Option<(PathBuf, PathBuf)>,
    file: Option<std::io::BufWriter<std::fs::File>>,
    closed: bool,
}

impl Sink {
    /// Open `path` for writing, or stdout.
    pub fn open(path: Option<&Path>) -> CliResult<Sink> {
        match path {
            Some(p) => {
                let (tmp, file) = create_temporary(p)?;
                Ok(Sink {
                    out: Box::new(std::io::sink()),
                    path: Some((p.to_path_buf(), tmp)),
                    file: Some(std::io::BufWriter::new(file)),
                    closed: false,
                })
            }
            None => Ok(Sink {
                out: Box::new(std::io::BufWriter::new(std::io::stdout().lock())),
                path: None,
                file: None,
                closed: false,
            }),
        }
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
                    let _ = std::fs::remove_file(&tmp);
                    write_error(&path, e.error())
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
                Some((p, _)) => write_error(p, &e),
                None => CliError::failure(format!("cannot write to stdout: {e}")),
            }),
        }
    }
}

impl Drop for Sink {
    /// A sink dropped before [`Sink::finish`] (an error) removes its temporary file.
    fn drop(&mut self) {
        if let Some((_, tmp)) = &self.path {
            self.file = None;
            let _ = std::fs::remove_file(tmp);
        }
    }
}
