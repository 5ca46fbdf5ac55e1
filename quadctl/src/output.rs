//! Writing results: to a file or to stdout, where a closed pipe (`quadctl wind | head`) is
//! a normal end, not an error.

use std::io::{ErrorKind, Write};
use std::path::Path;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::error::{write_error, CliError, CliResult};

/// Write `text` to `path`, or to stdout when `path` is `None`.
pub fn emit(text: &str, path: Option<&Path>) -> CliResult {
    match path {
        Some(p) => std::fs::write(p, text).map_err(|e| write_error(p, &e)),
        None => stdout(text),
    }
}

/// Write `text` to a new file `path` atomically (a temporary file beside it, then a rename);
/// an existing `path` is refused unless `replace`.
pub fn write_new(path: &Path, text: &str, replace: bool) -> CliResult {
    if path.exists() && !replace {
        return Err(CliError::usage(format!(
            "`{}` exists; give another path or --force to replace it",
            path.display()
        )));
    }
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    std::fs::write(&tmp, text).map_err(|e| write_error(&tmp, &e))?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        write_error(path, &e)
    })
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

/// Create `dir` (and its parents).
pub fn create_dir(dir: &Path) -> CliResult {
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

/// A buffered line sink for long outputs (CSV, JSON lines): a file, or stdout where a closed
/// pipe ends the output quietly.
pub struct Sink {
    out: Box<dyn Write>,
    path: Option<std::path::PathBuf>,
    closed: bool,
}

impl Sink {
    /// Open `path` for writing, or stdout.
    pub fn open(path: Option<&Path>) -> CliResult<Sink> {
        let out: Box<dyn Write> = match path {
            Some(p) => Box::new(std::io::BufWriter::new(
                std::fs::File::create(p).map_err(|e| write_error(p, &e))?,
            )),
            None => Box::new(std::io::BufWriter::new(std::io::stdout().lock())),
        };
        Ok(Sink {
            out,
            path: path.map(Path::to_path_buf),
            closed: false,
        })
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
        let r = self.out.write_all(text.as_bytes());
        self.check(r)
    }

    /// Flush at the end.
    pub fn finish(mut self) -> CliResult {
        if self.closed {
            return Ok(());
        }
        let r = self.out.flush();
        self.check(r)
    }

    fn check(&mut self, r: std::io::Result<()>) -> CliResult {
        match r {
            Ok(()) => Ok(()),
            Err(e) if e.kind() == ErrorKind::BrokenPipe && self.path.is_none() => {
                self.closed = true;
                Ok(())
            }
            Err(e) => Err(match &self.path {
                Some(p) => write_error(p, &e),
                None => CliError::failure(format!("cannot write to stdout: {e}")),
            }),
        }
    }
}
