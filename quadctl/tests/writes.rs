//! What quadctl writes, driven the way that loses data: a run interrupted or failing while it
//! writes (SIGINT, SIGTERM, SIGKILL, a full disk, `ulimit -f`), outputs that are devices or
//! someone else's files, inputs named as outputs, locks that outlived their run, and input
//! paths that are not files. Each test is one case; the flights are short.
//!
//! Device nodes are made with `mknod` in a temporary folder (never the machine's /dev), and
//! the full-disk case on a 3 MiB tmpfs mounted for it; both need root, as CI has: as root a
//! failing `mknod` or `mount` fails the test, as another user the test says so and passes.
//!
//! `QUADCTL_BIN=/path/to/quadctl cargo test -p quadctl --test writes` runs the same checks
//! against another build of the binary.

mod common;
use common::*;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

/// The hover scenario cut to `seconds`, as `name` in `dir`; `extra` is added to its `[plant]`.
fn scenario(dir: &Path, name: &str, seconds: f64, plant_extra: &str) -> PathBuf {
    let text = std::fs::read_to_string(repo("specs/scenarios/hover.toml")).unwrap();
    let mut out = String::new();
    for line in text.lines() {
        if line.starts_with("duration ") || line.starts_with("duration=") {
            out.push_str(&format!("duration = {seconds:?}\n"));
        } else {
            out.push_str(line);
            out.push('\n');
        }
        if line.starts_with("[plant]") && !plant_extra.is_empty() {
            out.push_str(plant_extra);
            out.push('\n');
        }
    }
    assert!(out.contains(&format!("duration = {seconds:?}")));
    assert!(out.contains(plant_extra));
    write(dir, name, &out)
}

fn fly_cmd(out: &Path, sc: &Path, controllers: &str, extra: &[&str]) -> Command {
    let mut c = quadctl(&["fly", "--json", "--controllers", controllers]);
    c.args(extra)
        .arg("--out")
        .arg(out)
        .arg("--scenario")
        .arg(sc);
    c
}

fn fly(out: &Path, sc: &Path, controllers: &str, extra: &[&str]) -> Output {
    run(fly_cmd(out, sc, controllers, extra))
}

/// The names and sizes `out/manifest.json` lists; panics if it is missing or not JSON.
fn manifest(out: &Path) -> Vec<(String, u64)> {
    let text = std::fs::read_to_string(out.join("manifest.json"))
        .unwrap_or_else(|e| panic!("no manifest in {}: {e}", out.display()));
    let m: serde_json::Value = serde_json::from_str(&text).unwrap();
    m["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            (
                f["name"].as_str().unwrap().to_string(),
                f["bytes"].as_u64().unwrap(),
            )
        })
        .collect()
}

/// The folder holds exactly one complete run: every file the manifest lists, at its size,
/// and the bytes of `before` (a snapshot of a complete run) when given; nothing else, no
/// temporary file, no staging folder, no lock.
fn assert_one_complete_run(out: &Path, before: Option<&[(String, Vec<u8>)]>) {
    let listed = manifest(out);
    for (name, bytes) in &listed {
        let meta = std::fs::metadata(out.join(name))
            .unwrap_or_else(|e| panic!("`{name}` listed but missing: {e}"));
        assert_eq!(
            meta.len(),
            *bytes,
            "`{name}` is not the size the manifest says"
        );
    }
    if let Some(before) = before {
        let mut names: Vec<&String> = listed.iter().map(|(n, _)| n).collect();
        names.sort();
        let old: Vec<&String> = before
            .iter()
            .map(|(n, _)| n)
            .filter(|n| *n != "manifest.json")
            .collect();
        assert_eq!(names, old, "the manifest is not the previous run's");
        for (name, bytes) in before {
            assert_eq!(
                &std::fs::read(out.join(name)).unwrap(),
                bytes,
                "`{name}` of the previous run changed"
            );
        }
    }
    let mut expected: Vec<String> = listed.into_iter().map(|(n, _)| n).collect();
    expected.push("manifest.json".into());
    expected.sort();
    assert_eq!(entries(out), expected, "files in {}", out.display());
}

fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Every file of `dir` with its bytes.
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    entries(dir)
        .into_iter()
        .map(|n| {
            let b = std::fs::read(dir.join(&n)).unwrap();
            (n, b)
        })
        .collect()
}

/// Whether `out` shows a run writing its files: a staging folder or a temporary file.
fn writing(out: &Path) -> bool {
    std::fs::read_dir(out).is_ok_and(|rd| {
        rd.flatten().any(|e| {
            let n = e.file_name().to_string_lossy().into_owned();
            n == ".quadctl-run" || n.ends_with(".tmp")
        })
    })
}

/// Start a long `fly` into `out` (four controllers, `seconds`) and send `signal` as soon as
/// it starts writing; its output once it ended.
fn signal_while_writing(out: &Path, sc: &Path, signal: &str) -> Output {
    let child: Child = fly_cmd(out, sc, "mpc,smdo,stsmdo,astsmdo", &[])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while !writing(out) {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the run never started writing"
        );
        std::thread::sleep(Duration::from_micros(200));
    }
    let status = Command::new("kill")
        .arg(format!("-{signal}"))
        .arg(child.id().to_string())
        .status()
        .unwrap();
    assert!(status.success());
    let o = child.wait_with_output().unwrap();
    assert!(
        !o.status.success(),
        "the run finished before the signal; make it longer: {}",
        stderr(&o)
    );
    o
}

// ------------------------------------------------------------- an interrupted fly --out

fn interrupted_fly_keeps_the_previous_run(signal: &str) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let small = scenario(dir.path(), "small.toml", 0.2, "");
    let o = fly(&out, &small, "mpc", &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let before = snapshot(&out);
    // Long enough that writing its four logs (about 100 MB) takes a while.
    let long = scenario(dir.path(), "long.toml", 400.0, "");
    let o = signal_while_writing(&out, &long, signal);
    if signal != "KILL" {
        let err = stderr(&o);
        assert!(
            err.contains(&format!("interrupted by SIG{signal}")),
            "{err}"
        );
    }
    if signal == "KILL" {
        // Nothing runs at SIGKILL: the next run cleans up, the previous result is whole.
        assert!(writing(&out), "a killed run leaves its unfinished files");
        assert_one_complete_run_ignoring_leftovers(&out, &before);
        let o = fly(&out, &small, "mpc", &[]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert!(
            stderr(&o).contains("unfinished"),
            "the cleanup is named: {}",
            stderr(&o)
        );
        assert_one_complete_run(&out, None);
    } else {
        assert_one_complete_run(&out, Some(&before));
        // And the next run is not refused over files of the interrupted one.
        let o = fly(&out, &small, "mpc,astsmdo", &[]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert_one_complete_run(&out, None);
    }
}

/// [`assert_one_complete_run`] before the next run has cleaned up after a SIGKILL: the
/// previous run's files are whole and listed; the killed run's leftovers are hidden names.
fn assert_one_complete_run_ignoring_leftovers(out: &Path, before: &[(String, Vec<u8>)]) {
    for (name, bytes) in before {
        assert_eq!(
            &std::fs::read(out.join(name)).unwrap_or_default(),
            bytes,
            "`{name}` of the previous run changed or is gone"
        );
    }
    for n in entries(out) {
        assert!(
            before.iter().any(|(b, _)| *b == n) || n.starts_with('.'),
            "`{n}` of the killed run is beside the previous run's files"
        );
    }
}

/// SIGTERM while `fly --out` writes: the previous run stays whole and listed, nothing of the
/// new one is left (no temporary file, no lock), the message says so, and the next run is not
/// refused.
#[test]
fn sigterm_while_fly_writes_keeps_the_previous_run_whole() {
    interrupted_fly_keeps_the_previous_run("TERM");
}

/// The same for SIGINT (Ctrl-C).
#[test]
fn sigint_while_fly_writes_keeps_the_previous_run_whole() {
    interrupted_fly_keeps_the_previous_run("INT");
}

/// SIGKILL cannot be handled: the previous run is whole all the same, and the next run removes
/// what the killed one left, saying so.
#[test]
fn sigkill_while_fly_writes_keeps_the_previous_run_and_the_next_cleans_up() {
    interrupted_fly_keeps_the_previous_run("KILL");
}

/// A run killed while it put its complete files in place (some moved, the old manifest gone)
/// is finished by the next run into the folder, which says so: the folder then holds that run,
/// whole and listed, even when the next run itself stops (here at a FIFO in its way).
#[test]
fn a_switch_cut_short_is_finished_by_the_next_run() {
    let dir = tempfile::tempdir().unwrap();
    let sc = scenario(dir.path(), "small.toml", 0.2, "");
    let out = dir.path().join("out");
    let other = dir.path().join("other");
    for (folder, controllers) in [(&out, "mpc"), (&other, "mpc,astsmdo")] {
        let o = fly(folder, &sc, controllers, &[]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    }
    let completed = snapshot(&other);
    // The state of `out` when the switch to `other`'s run was killed half-way.
    let staging = out.join(".quadctl-run");
    std::fs::create_dir(&staging).unwrap();
    // The marker quadctl writes in each staging folder it makes.
    write(
        &staging,
        ".quadctl-staging",
        "staging folder of quadctl fly, pid 1\n",
    );
    for (name, bytes) in &completed {
        std::fs::write(staging.join(name), bytes).unwrap();
    }
    std::fs::remove_file(out.join("manifest.json")).unwrap();
    std::fs::rename(staging.join("mpc.csv"), out.join("mpc.csv")).unwrap();
    let fifo = out.join("mpc_smdo.csv");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let o = run_limited(fly_cmd(&out, &sc, "smdo", &[]), Duration::from_secs(60));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("finished putting in place"),
        "{}",
        stderr(&o)
    );
    std::fs::remove_file(&fifo).unwrap();
    assert_one_complete_run(&out, Some(&completed));
}

/// A file of the previous run that the user edited since (it is still listed in the
/// manifest) is neither replaced nor deleted without `--force`: the refusal names it and
/// `--force`, before anything flies. An edit that keeps the size is caught by the manifest's
/// hash. With `--force` the run goes ahead.
#[test]
fn fly_never_discards_a_listed_file_that_was_edited_since() {
    let dir = tempfile::tempdir().unwrap();
    let sc = scenario(dir.path(), "small.toml", 0.2, "");
    let out = dir.path().join("out");
    let o = fly(&out, &sc, "mpc,astsmdo", &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // Deleted by a run that does not write it.
    write(&out, "mpc_astsmdo.csv", "my precious notes\n");
    let o = fly(&out, &sc, "mpc", &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("mpc_astsmdo.csv") && err.contains("--force") && err.contains("delete"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("mpc_astsmdo.csv")).unwrap(),
        "my precious notes\n"
    );
    // Replaced by a run that writes it: an edit of the same length.
    let log = out.join("mpc.csv");
    let mut bytes = std::fs::read(&log).unwrap();
    let last = bytes.len() - 2;
    bytes[last] = if bytes[last] == b'7' { b'8' } else { b'7' };
    std::fs::write(&log, &bytes).unwrap();
    let o = fly(&out, &sc, "mpc", &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("mpc.csv"), "{}", stderr(&o));
    assert_eq!(std::fs::read(&log).unwrap(), bytes);
    let o = fly(&out, &sc, "mpc", &["--force"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_ne!(std::fs::read(&log).unwrap(), bytes);
    assert!(!out.join("mpc_astsmdo.csv").exists());
    assert_one_complete_run(&out, None);
}

/// A folder named `.quadctl-run` that quadctl did not make (no marker in it) is never
/// deleted: the run refuses, naming it, and leaves it as it was.
#[test]
fn a_staging_folder_quadctl_did_not_make_is_left_alone() {
    let dir = tempfile::tempdir().unwrap();
    let sc = scenario(dir.path(), "small.toml", 0.2, "");
    let out = dir.path().join("out");
    let staging = out.join(".quadctl-run");
    std::fs::create_dir_all(staging.join("sub")).unwrap();
    write(&staging, "thesis.tex", "thesis");
    let o = fly(&out, &sc, "mpc", &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(".quadctl-run") && !stderr(&o).contains("removed"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        std::fs::read_to_string(staging.join("thesis.tex")).unwrap(),
        "thesis"
    );
    assert!(staging.join("sub").is_dir());
    assert!(!out.join(".quadctl.lock").exists());
    // An empty one holds nothing to lose: removed, and the run goes ahead.
    std::fs::remove_dir_all(&staging).unwrap();
    std::fs::create_dir(&staging).unwrap();
    let o = fly(&out, &sc, "mpc", &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_one_complete_run(&out, None);
}

/// Temporary files that a killed earlier version left in the folder (`.mpc.csv.PID.tmp`) are
/// removed by the next run, `--force` or not.
#[test]
fn leftover_temporary_files_in_the_folder_are_removed_by_the_next_run() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let sc = scenario(dir.path(), "small.toml", 0.2, "");
    let o = fly(&out, &sc, "mpc", &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // A pid that cannot be running.
    write(&out, ".mpc.csv.4294967295.tmp", "half a log");
    write(&out, ".metrics.json.4294967294.tmp", "{");
    let o = fly(&out, &sc, "mpc", &["--force"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(".mpc.csv.4294967295.tmp"),
        "{}",
        stderr(&o)
    );
    assert_one_complete_run(&out, None);
}

/// A full disk (a 3 MiB tmpfs) while the second run writes: it fails naming the disk, the
/// first run stays whole and listed, nothing of the second is left, and a run that fits is not
/// refused afterwards.
#[test]
fn a_full_disk_while_fly_writes_keeps_the_previous_run_whole() {
    if !is_root() {
        eprintln!("not root: mounting a tmpfs needs root; this test checks nothing here");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let mnt = dir.path().join("small-disk");
    std::fs::create_dir(&mnt).unwrap();
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=3m", "tmpfs"])
        .arg(&mnt)
        .status()
        .unwrap();
    assert!(mounted.success(), "as root, a 3 MiB tmpfs must mount");
    struct Unmount(PathBuf);
    impl Drop for Unmount {
        fn drop(&mut self) {
            let _ = Command::new("umount").arg(&self.0).status();
        }
    }
    let _unmount = Unmount(mnt.clone());
    let out = mnt.join("out");
    let small = scenario(dir.path(), "small.toml", 0.2, "");
    let o = fly(&out, &small, "mpc", &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let before = snapshot(&out);
    // About 6 MB of logs and figures: more than is left.
    let big = scenario(dir.path(), "big.toml", 12.0, "");
    let o = fly(&out, &big, "mpc,smdo,stsmdo,astsmdo", &[]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("no space is left"), "{err}");
    assert!(err.contains("is as it was"), "{err}");
    assert_one_complete_run(&out, Some(&before));
    let o = fly(&out, &small, "mpc,astsmdo", &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_one_complete_run(&out, None);
}

/// `ulimit -f` smaller than a log: the run ends with a message naming the limit (not by
/// SIGXFSZ without a word), leaving no lock, no temporary file, and the previous run whole.
#[test]
fn the_file_size_limit_fails_the_run_with_a_message() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let small = scenario(dir.path(), "small.toml", 0.1, "");
    let o = fly(&out, &small, "mpc", &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let before = snapshot(&out);
    let big = scenario(dir.path(), "big.toml", 5.0, "");
    // 400 blocks: 200 or 400 KiB, whichever the shell counts in; the figures are larger.
    let mut cmd = Command::new("sh");
    cmd.arg("-c")
        .arg("ulimit -f 400 && exec \"$@\"")
        .arg("sh")
        .arg(bin())
        .args(["fly", "--json", "--controllers", "mpc,astsmdo", "--out"])
        .arg(&out)
        .arg("--scenario")
        .arg(&big);
    let o = run(cmd);
    assert_eq!(o.status.code(), Some(1), "{:?} {}", o.status, stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("ulimit -f"), "{err}");
    assert_one_complete_run(&out, Some(&before));
}

// ------------------------------------------------------------- outputs that are not files

/// Make a node like /dev/full (char 1:7) at `path`; as root a failure fails the test.
fn mknod_full(path: &Path) -> bool {
    if !is_root() {
        eprintln!("not root: mknod needs root; this test checks nothing here");
        return false;
    }
    let ok = Command::new("mknod")
        .arg(path)
        .args(["c", "1", "7"])
        .status()
        .unwrap()
        .success();
    assert!(ok, "as root, mknod must work");
    true
}

fn is_char_device(path: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_char_device())
}

/// `-o` naming a device (or a symbolic link to one) is refused by every command that writes
/// one file; the node is left as it was.
#[test]
fn an_output_that_is_a_device_is_refused_and_left_alone() {
    let dir = tempfile::tempdir().unwrap();
    let dev = dir.path().join("full");
    if !mknod_full(&dev) {
        return;
    }
    let link = dir.path().join("link-to-full");
    std::os::unix::fs::symlink(&dev, &link).unwrap();
    let spec = write(dir.path(), "spec.toml", &paper_spec());
    for target in [&dev, &link] {
        let mut cases: Vec<Command> = Vec::new();
        let mut c = quadctl(&["wind", "--duration", "1", "-o"]);
        c.arg(target);
        cases.push(c);
        for cmd in ["generate", "export"] {
            let mut c = quadctl(&[cmd]);
            c.arg(&spec).arg("-o").arg(target).arg("--force");
            cases.push(c);
        }
        for c in cases {
            let shown = format!("{c:?}");
            let o = run(c);
            assert_eq!(o.status.code(), Some(2), "{shown}: {}", stderr(&o));
            assert!(
                stderr(&o).contains("character device"),
                "{shown}: {}",
                stderr(&o)
            );
            assert!(is_char_device(&dev), "{shown} replaced the device");
            assert!(
                std::fs::symlink_metadata(&link).is_ok_and(|m| m.file_type().is_symlink()),
                "{shown} replaced the link"
            );
        }
    }
    assert_eq!(entries(dir.path()), ["full", "link-to-full", "spec.toml"]);
}

/// A FIFO or a device where `fly` writes a log is never replaced, not even with `--force`.
#[test]
fn fly_never_replaces_a_fifo_or_a_device_in_its_folder() {
    let dir = tempfile::tempdir().unwrap();
    let sc = scenario(dir.path(), "small.toml", 0.1, "");
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    let fifo = out.join("mpc.csv");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let o = run_limited(
        fly_cmd(&out, &sc, "mpc", &["--force"]),
        Duration::from_secs(60),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("a FIFO"), "{}", stderr(&o));
    use std::os::unix::fs::FileTypeExt;
    assert!(std::fs::symlink_metadata(&fifo)
        .unwrap()
        .file_type()
        .is_fifo());
    std::fs::remove_file(&fifo).unwrap();
    if mknod_full(&out.join("metrics.json")) {
        let o = run(fly_cmd(&out, &sc, "mpc", &["--force"]));
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(is_char_device(&out.join("metrics.json")));
    }
}

/// `generate -o` and `export -o` replace their own earlier output, but not a file someone else
/// wrote without `--force`.
#[test]
fn generate_and_export_refuse_to_overwrite_a_file_they_did_not_write() {
    let dir = tempfile::tempdir().unwrap();
    let spec = write(dir.path(), "spec.toml", &paper_spec());
    for (cmd, name) in [("generate", "out.rs"), ("export", "out.json")] {
        let theirs = write(dir.path(), name, "hand-written, keep\n");
        let o = run({
            let mut c = quadctl(&[cmd]);
            c.arg(&spec).arg("-o").arg(&theirs);
            c
        });
        assert_eq!(o.status.code(), Some(2), "{cmd}: {}", stderr(&o));
        assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
        assert_eq!(
            std::fs::read_to_string(&theirs).unwrap(),
            "hand-written, keep\n"
        );
        // With --force it is replaced; then again without, over its own output.
        for extra in [&["--force"][..], &[]] {
            let o = run({
                let mut c = quadctl(&[cmd]);
                c.arg(&spec).arg("-o").arg(&theirs).args(extra);
                c
            });
            assert_eq!(o.status.code(), Some(0), "{cmd} {extra:?}: {}", stderr(&o));
            assert_ne!(
                std::fs::read_to_string(&theirs).unwrap(),
                "hand-written, keep\n"
            );
        }
    }
}

/// A scenario's `plant.from_spec` is an input: `fly --out` never writes over it, `--force`
/// or not.
#[test]
fn fly_never_overwrites_the_spec_a_scenario_takes_its_plant_from() {
    let dir = tempfile::tempdir().unwrap();
    // The spec is called metrics.json and lives in the output folder.
    let spec = write(dir.path(), "metrics.json", &paper_spec());
    let sc = scenario(dir.path(), "sc.toml", 0.1, "from_spec = \"metrics.json\"");
    for extra in [&[][..], &["--force"]] {
        let o = fly(dir.path(), &sc, "mpc", extra);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("is the input"), "{}", stderr(&o));
        assert_eq!(std::fs::read_to_string(&spec).unwrap(), paper_spec());
    }
}

/// Neither does `sweep --force` (its `sweep.csv` named like the spec) nor `tune -o`.
#[test]
fn sweep_and_tune_never_overwrite_the_spec_a_scenario_takes_its_plant_from() {
    let dir = tempfile::tempdir().unwrap();
    let spec = write(dir.path(), "sweep.csv", &paper_spec());
    let sc = scenario(dir.path(), "sc.toml", 0.1, "from_spec = \"sweep.csv\"");
    let mut cmd = quadctl(&["sweep", "--seeds", "1", "--force", "--out"]);
    cmd.arg(dir.path()).arg("--scenario").arg(&sc);
    let o = run(cmd);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("is the input"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&spec).unwrap(), paper_spec());
    let mut cmd = quadctl(&["tune", "--force", "-o"]);
    cmd.arg(&spec).arg("--scenario").arg(&sc);
    let o = run(cmd);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("is the input"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&spec).unwrap(), paper_spec());
}

/// A mass far from the model's is another vehicle: `sweep --mass-variation` and `tune --mass`
/// refuse it, as `check --truth-mass` does.
#[test]
fn sweep_and_tune_refuse_absurd_masses() {
    let o = run(quadctl(&[
        "sweep",
        "--seeds",
        "1",
        "--mass-variation",
        "0..1e300",
        "--mass-steps",
        "2",
    ]));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("more than 10x"), "{}", stderr(&o));
    let o = run(quadctl(&[
        "tune",
        "--mass",
        "4..1e300",
        "-o",
        "/nonexistent/x.toml",
    ]));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("within 10x"), "{}", stderr(&o));
}

/// An interrupted `wind -o F` (SIGTERM) leaves F as it was and no temporary file; one killed
/// by SIGKILL leaves its temporary file to the next run, which removes it and says so.
#[test]
fn an_interrupted_wind_leaves_no_temporary_file() {
    let dir = tempfile::tempdir().unwrap();
    let f = write(dir.path(), "gusts.csv", "t,u,v,w\nold\n");
    for signal in ["TERM", "KILL"] {
        let child = quadctl(&["wind", "--duration", "5e4", "--dt", "0.001", "-o"])
            .arg(&f)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let start = Instant::now();
        while entries(dir.path()).len() < 2 {
            assert!(start.elapsed() < Duration::from_secs(60));
            std::thread::sleep(Duration::from_millis(5));
        }
        std::thread::sleep(Duration::from_millis(100));
        Command::new("kill")
            .arg(format!("-{signal}"))
            .arg(child.id().to_string())
            .status()
            .unwrap();
        let o = child.wait_with_output().unwrap();
        assert!(!o.status.success());
        assert_eq!(std::fs::read_to_string(&f).unwrap(), "t,u,v,w\nold\n");
        if signal == "TERM" {
            assert_eq!(entries(dir.path()), ["gusts.csv"], "{}", stderr(&o));
            assert!(
                stderr(&o).contains("interrupted by SIGTERM"),
                "{}",
                stderr(&o)
            );
        }
    }
    let o = run({
        let mut c = quadctl(&["wind", "--duration", "1", "--dt", "0.5", "-o"]);
        c.arg(&f);
        c
    });
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("removed"), "{}", stderr(&o));
    assert_eq!(entries(dir.path()), ["gusts.csv"]);
}

// ------------------------------------------------------------- locks

fn proc_line(path: &str) -> String {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .trim()
        .to_string()
}

/// A lock that is empty, or holds no pid, is taken over, with a note saying what was found.
#[test]
fn an_empty_or_garbage_lock_is_taken_over_with_a_note() {
    let dir = tempfile::tempdir().unwrap();
    let sc = scenario(dir.path(), "small.toml", 0.1, "");
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    for (text, said) in [("", "is empty"), ("\0\0garbage\n", "holds no pid")] {
        write(&out, ".quadctl.lock", text);
        let o = fly(&out, &sc, "mpc", &[]);
        assert_eq!(o.status.code(), Some(0), "{text:?}: {}", stderr(&o));
        let err = stderr(&o);
        assert!(
            err.contains(said) && err.contains("taking it over"),
            "{err}"
        );
        assert!(!err.contains('\0'), "raw NUL echoed: {err:?}");
        assert!(!out.join(".quadctl.lock").exists());
    }
}

/// A lock that is a symbolic link (here to a directory of the user's) or a directory is not a
/// lock quadctl wrote: the run refuses, naming what it is, and neither the link nor its target
/// is touched.
#[cfg(unix)]
#[test]
fn a_lock_that_is_a_link_or_a_directory_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let sc = scenario(dir.path(), "small.toml", 0.2, "");
    let important = dir.path().join("important");
    std::fs::create_dir(&important).unwrap();
    write(&important, "data.txt", "data");
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    let lock = out.join(".quadctl.lock");
    std::os::unix::fs::symlink("../important", &lock).unwrap();
    let o = fly(&out, &sc, "mpc", &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("is a symbolic link (to `../important`)")
            && !stderr(&o).contains("empty"),
        "{}",
        stderr(&o)
    );
    assert!(std::fs::symlink_metadata(&lock)
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(entries(&important), ["data.txt"]);
    std::fs::remove_file(&lock).unwrap();
    std::fs::create_dir(&lock).unwrap();
    let o = fly(&out, &sc, "mpc", &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("is a directory"), "{}", stderr(&o));
    assert!(lock.is_dir());
    assert_eq!(entries(&out), [".quadctl.lock"]);
}

/// A lock naming a live pid that is not its run's: another process now has the pid (its start
/// time differs), or the lock predates the last boot. Both are taken over with a note.
#[test]
fn a_lock_whose_pid_was_reused_is_taken_over() {
    let dir = tempfile::tempdir().unwrap();
    let sc = scenario(dir.path(), "small.toml", 0.1, "");
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    let mut sleeper = Command::new("sleep").arg("60").spawn().unwrap();
    let pid = sleeper.id();
    let host = proc_line("/proc/sys/kernel/hostname");
    let boot = proc_line("/proc/sys/kernel/random/boot_id");
    let cases = [
        // The pid's process started at another time than the lock's run.
        (
            format!("pid {pid}\nhost {host}\nboot {boot}\nstart 1\n"),
            "now another process",
        ),
        // Written before the machine last booted.
        (
            format!("pid {pid}\nhost {host}\nboot 00000000-0000-0000-0000-000000000000\nstart 1\n"),
            "before the machine restarted",
        ),
    ];
    for (text, said) in cases {
        write(&out, ".quadctl.lock", &text);
        let o = fly(&out, &sc, "mpc", &[]);
        assert_eq!(o.status.code(), Some(0), "{text}: {}", stderr(&o));
        let err = stderr(&o);
        assert!(
            err.contains(said) && err.contains("taking it over"),
            "{err}"
        );
    }
    // An earlier version's lock (a bare pid) older than the process that has the pid now.
    let lock = write(&out, ".quadctl.lock", &format!("{pid}\n"));
    let hour_ago = std::time::SystemTime::now() - Duration::from_secs(3600);
    std::fs::File::options()
        .write(true)
        .open(&lock)
        .unwrap()
        .set_modified(hour_ago)
        .unwrap();
    let o = fly(&out, &sc, "mpc", &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("pid was reused"), "{}", stderr(&o));
    let _ = sleeper.kill();
    let _ = sleeper.wait();
}

/// The lock a running `fly` holds is not taken over, and the refusal names its pid; a lock of
/// another host names that host and is never taken over.
#[test]
fn a_live_lock_is_respected_and_another_hosts_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let long = scenario(dir.path(), "long.toml", 200.0, "");
    let mut child = fly_cmd(&out, &long, "mpc,smdo,stsmdo,astsmdo", &[])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while !out.join(".quadctl.lock").exists() {
        assert!(start.elapsed() < Duration::from_secs(60));
        std::thread::sleep(Duration::from_millis(2));
    }
    std::thread::sleep(Duration::from_millis(50));
    let sc = scenario(dir.path(), "small.toml", 0.1, "");
    let o = fly(&out, &sc, "mpc", &[]);
    let still = child.try_wait().unwrap().is_none();
    let _ = child.kill();
    let _ = child.wait();
    if still {
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        assert!(
            stderr(&o).contains(&format!("pid {}", child.id())),
            "{}",
            stderr(&o)
        );
    }
    // SIGKILL left the lock; its pid is gone now.
    let other = tempfile::tempdir().unwrap();
    let out = other.path().join("out");
    std::fs::create_dir(&out).unwrap();
    let me = std::process::id();
    write(
        &out,
        ".quadctl.lock",
        &format!("pid {me}\nhost some-other-machine\nboot x\nstart 1\n"),
    );
    let o = fly(&out, &sc, "mpc", &[]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("on host `some-other-machine`"),
        "{}",
        stderr(&o)
    );
    assert!(out.join(".quadctl.lock").exists());
}

// ------------------------------------------------------------- inputs that are not files

/// `plant.from_spec` naming a FIFO, a device, or a file over the 1 MiB cap: refused at the key
/// (exit 1) at once, never read, by fly and sweep alike.
#[test]
fn from_spec_is_read_with_the_limits_of_every_input() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("fifo.toml");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let big = format!("{}\n# {}\n", paper_spec(), "x".repeat(2 << 20));
    write(dir.path(), "big.toml", &big);
    let mut cases = vec![("fifo.toml", "FIFO"), ("big.toml", "at most 1048576 bytes")];
    if is_root() {
        let zero = dir.path().join("zero.toml");
        let ok = Command::new("mknod")
            .arg(&zero)
            .args(["c", "1", "5"])
            .status()
            .unwrap()
            .success();
        assert!(ok, "as root, mknod must work");
        cases.push(("zero.toml", "device"));
    }
    for (name, said) in cases {
        let sc = scenario(
            dir.path(),
            "sc.toml",
            0.1,
            &format!("from_spec = \"{name}\""),
        );
        let out = dir.path().join("out");
        let commands: [Command; 2] = [fly_cmd(&out, &sc, "mpc", &[]), {
            let mut c = quadctl(&["sweep", "--seeds", "1..2", "--controllers", "mpc", "--out"]);
            c.arg(dir.path().join("sweep")).arg("--scenario").arg(&sc);
            c
        }];
        for c in commands {
            let shown = format!("{c:?}");
            let o = run_limited(c, Duration::from_secs(30));
            assert_eq!(o.status.code(), Some(1), "{shown}: {}", stderr(&o));
            let err = stderr(&o);
            assert!(
                err.contains("plant.from_spec") && err.contains(said),
                "{name}: {err}"
            );
        }
    }
}

// ------------------------------------------------------------- numbers of the command line

/// `wind`'s physical options are bounded and the refusal names the range.
#[test]
fn wind_refuses_absurd_options_naming_the_range() {
    for (option, value) in [
        ("--altitude", "1e300"),
        ("--altitude", "-3"),
        ("--w20", "1e300"),
        ("--w20", "-1"),
        ("--airspeed", "1e300"),
    ] {
        let o = run(quadctl(&[
            "wind",
            "--duration",
            "0.1",
            &format!("{option}={value}"),
        ]));
        assert_eq!(o.status.code(), Some(2), "{option} {value}: {}", stderr(&o));
        let err = stderr(&o);
        assert!(
            err.contains(option) && err.contains("give a value in"),
            "{err}"
        );
        assert!(o.stdout.is_empty(), "{option} {value}: rows written");
    }
}

// ------------------------------------------------------------- scenario numbers

/// A plant step that does not divide the spec's sample time is refused before the flight, at
/// `dt`'s line and column.
#[test]
fn a_dt_that_does_not_divide_the_sample_time_is_refused_at_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let sc = scenario(dir.path(), "sc.toml", 0.3, "");
    let text = std::fs::read_to_string(&sc)
        .unwrap()
        .replace("dt = 0.001", "dt = 0.003");
    let line = text.lines().position(|l| l.starts_with("dt = ")).unwrap() + 1;
    std::fs::write(&sc, &text).unwrap();
    let out = dir.path().join("out");
    let o = fly(&out, &sc, "mpc", &[]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains(&format!("sc.toml:{line}:6")), "{err}");
    assert!(err.contains("divides the sample_time 0.01"), "{err}");
    assert!(!out.exists(), "refused before anything was written");
}

/// A `from_spec` path with control bytes is named escaped, never echoed raw.
#[test]
fn a_from_spec_path_with_control_bytes_is_named_escaped() {
    let dir = tempfile::tempdir().unwrap();
    let sc = scenario(
        dir.path(),
        "sc.toml",
        0.1,
        "from_spec = \"a\\u0000\\u001bb.toml\"",
    );
    let o = fly(&dir.path().join("out"), &sc, "mpc", &[]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("plant.from_spec"), "{err}");
    assert!(!err.contains('\0') && !err.contains('\u{1b}'), "{err:?}");
}
