//! docs/scale-out.md, run for real. The scripts and manifests it shows are the files in
//! docs/scale-out/ (checked here on every `cargo test`); the ignored tests run them:
//!
//! - on a single-node Slurm cluster this file starts (munged, slurmctld and slurmd as child
//!   processes, a `slurm.conf` in a temporary directory, stopped on drop): the documented array
//!   and merge, byte for byte against the unsharded sweep, then a cancelled task, a task that
//!   exits non-zero, the reruns, and the scripts' refusals;
//! - `kubernetes-validate` (PyPI; it carries the API schemas and runs offline) on the manifests.
//!
//! They need root, Debian's `slurm-wlm` and `munge`, and `kubernetes-validate`:
//! `bash .ci/scale-out.sh` installs them and runs these tests, failing when one cannot be had.

use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(path)
}

fn scripts() -> PathBuf {
    repo("docs/scale-out")
}

/// Run `cmd`, panicking with its output when it cannot be started.
fn output(cmd: &mut Command) -> Output {
    cmd.output()
        .unwrap_or_else(|e| panic!("cannot run {cmd:?}: {e}"))
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

// ---------------------------------------------------------------- the doc shows the files

/// Each file of docs/scale-out/ is shown in docs/scale-out.md, verbatim: the fenced block right
/// after the line that links it (`` [`docs/scale-out/NAME`](scale-out/NAME): ``).
#[test]
fn the_doc_shows_each_script_and_manifest_verbatim() {
    let doc = fs::read_to_string(repo("docs/scale-out.md")).unwrap();
    let lines: Vec<&str> = doc.lines().collect();
    let mut names: Vec<String> = fs::read_dir(scripts())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert!(names.len() >= 5, "{names:?}");
    for name in names {
        let link = format!("[`docs/scale-out/{name}`](scale-out/{name}):");
        let at = lines
            .iter()
            .position(|l| l.trim_end() == link)
            .unwrap_or_else(|| panic!("docs/scale-out.md has no line `{link}`"));
        assert!(
            lines[at + 1].is_empty() && lines[at + 2].starts_with("```"),
            "`{link}` is not followed by a blank line and a fenced block"
        );
        let end = at
            + 3
            + lines[at + 3..]
                .iter()
                .position(|l| *l == "```")
                .expect("a closing fence");
        let shown: String = lines[at + 3..end]
            .iter()
            .map(|l| format!("{l}\n"))
            .collect();
        let file = fs::read_to_string(scripts().join(&name)).unwrap();
        assert_eq!(shown, file, "docs/scale-out.md shows another {name}");
    }
}

// ---------------------------------------------------------------- Kubernetes

/// The manifests validate, strictly (no unknown field), against the API schema of the oldest
/// Kubernetes the doc names (1.29, for `backoffLimitPerIndex`) and of the newest the validator
/// carries; and the validator is not blind: a misspelt field is refused.
#[test]
#[ignore = "needs kubernetes-validate (PyPI): bash .ci/scale-out.sh"]
fn kubernetes_manifests_validate_against_the_api_schema() {
    let tool =
        std::env::var_os("KUBERNETES_VALIDATE").unwrap_or_else(|| "kubernetes-validate".into());
    let validate = |files: &[PathBuf], version: Option<&str>| {
        let mut cmd = Command::new(&tool);
        cmd.args(["--strict", "--no-warn"]);
        if let Some(v) = version {
            cmd.args(["--kubernetes-version", v]);
        }
        output(cmd.args(files))
    };
    let manifests = [
        scripts().join("sweep-job.yaml"),
        scripts().join("merge-job.yaml"),
    ];
    for version in [Some("1.29.0"), None] {
        let out = validate(&manifests, version);
        assert!(
            out.status.success(),
            "kubernetes-validate {version:?}:\n{}{}",
            text(&out.stdout),
            text(&out.stderr)
        );
        // Three resources: the claim and two Jobs.
        assert_eq!(
            text(&out.stdout).matches(" passed for resource ").count(),
            3
        );
    }
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.yaml");
    let good = fs::read_to_string(&manifests[0]).unwrap();
    let misspelt = good.replace("completionMode:", "completionMod:");
    assert_ne!(misspelt, good);
    fs::write(&bad, misspelt).unwrap();
    let out = validate(&[bad], None);
    assert!(!out.status.success(), "a misspelt field passed");
    assert!(
        text(&out.stdout).contains("completionMod"),
        "{}",
        text(&out.stdout)
    );
}

// ---------------------------------------------------------------- a Slurm cluster of one node

/// munged, slurmctld and slurmd, started in a temporary directory; killed on drop.
struct Cluster {
    dir: tempfile::TempDir,
    conf: PathBuf,
    daemons: Vec<(&'static str, Child)>,
}

/// A free TCP port on the loopback (free when asked; nothing else here binds ports).
fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

fn wait_for(what: &str, timeout: Duration, mut ready: impl FnMut() -> bool) -> bool {
    let start = Instant::now();
    while start.elapsed() < timeout {
        if ready() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(250));
    }
    eprintln!("timed out after {timeout:?} waiting for {what}");
    false
}

impl Cluster {
    fn start() -> Cluster {
        let uid = output(Command::new("id").arg("-u"));
        assert_eq!(
            text(&uid.stdout).trim(),
            "0",
            "slurmd runs jobs as their user and needs root: run as root (bash .ci/scale-out.sh)"
        );
        for tool in [
            "munged",
            "slurmctld",
            "slurmd",
            "sbatch",
            "scontrol",
            "sinfo",
        ] {
            assert!(
                Command::new("sh")
                    .args(["-c", &format!("command -v {tool}")])
                    .stdout(Stdio::null())
                    .status()
                    .unwrap()
                    .success(),
                "`{tool}` is not installed: apt-get install slurm-wlm munge (bash .ci/scale-out.sh)"
            );
        }
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        for sub in ["munge", "state", "spool"] {
            fs::create_dir(d.join(sub)).unwrap();
        }
        // munged refuses a key or socket directory others may write to.
        set_mode(&d.join("munge"), 0o711);
        let key = d.join("munge/munge.key");
        let mut bytes = vec![0u8; 1024];
        fs::File::open("/dev/urandom")
            .unwrap()
            .read_exact(&mut bytes)
            .unwrap();
        fs::write(&key, bytes).unwrap();
        set_mode(&key, 0o400);
        let socket = d.join("munge/munge.sock");

        // The node as slurmd sees it (name = `hostname -s`, CPUs, memory), on the loopback.
        let probe = output(Command::new("slurmd").arg("-C"));
        let node = text(&probe.stdout)
            .lines()
            .next()
            .filter(|l| l.starts_with("NodeName="))
            .unwrap_or_else(|| panic!("slurmd -C printed no node:\n{}", text(&probe.stderr)))
            .to_string();
        let host = node["NodeName=".len()..]
            .split_whitespace()
            .next()
            .unwrap()
            .to_string();
        let p = |s: &str| d.join(s).display().to_string();
        let conf = format!(
            "ClusterName=quadctltest\n\
             SlurmctldHost={host}(127.0.0.1)\n\
             SlurmctldPort={ctld}\n\
             SlurmdPort={slurmd}\n\
             SlurmUser=root\n\
             SlurmdUser=root\n\
             AuthType=auth/munge\n\
             AuthInfo=socket={socket}\n\
             CredType=cred/munge\n\
             StateSaveLocation={state}\n\
             SlurmdSpoolDir={spool}\n\
             SlurmctldPidFile={ctld_pid}\n\
             SlurmdPidFile={slurmd_pid}\n\
             SlurmctldLogFile={ctld_log}\n\
             SlurmdLogFile={slurmd_log}\n\
             ProctrackType=proctrack/linuxproc\n\
             TaskPlugin=task/none\n\
             SelectType=select/cons_tres\n\
             SelectTypeParameters=CR_Core\n\
             SchedulerType=sched/builtin\n\
             MpiDefault=none\n\
             ReturnToService=2\n\
             JobAcctGatherType=jobacct_gather/none\n\
             AccountingStorageType=accounting_storage/none\n\
             JobCompType=jobcomp/none\n\
             {node} NodeAddr=127.0.0.1 State=UNKNOWN\n\
             PartitionName=test Nodes={host} Default=YES MaxTime=INFINITE State=UP\n",
            ctld = free_port(),
            slurmd = free_port(),
            socket = socket.display(),
            state = p("state"),
            spool = p("spool"),
            ctld_pid = p("slurmctld.pid"),
            slurmd_pid = p("slurmd.pid"),
            ctld_log = p("slurmctld.log"),
            slurmd_log = p("slurmd.log"),
        );
        let conf_path = d.join("slurm.conf");
        fs::write(&conf_path, conf).unwrap();

        let mut cluster = Cluster {
            conf: conf_path,
            daemons: Vec::new(),
            dir,
        };
        let d = cluster.dir.path().to_path_buf();
        let mut munged = Command::new("munged");
        munged
            .arg("--foreground")
            .arg("--force")
            .arg(format!("--key-file={}", key.display()))
            .arg(format!("--socket={}", socket.display()))
            .arg(format!(
                "--pid-file={}",
                d.join("munge/munged.pid").display()
            ))
            .arg(format!(
                "--log-file={}",
                d.join("munge/munged.log").display()
            ))
            .arg(format!(
                "--seed-file={}",
                d.join("munge/munged.seed").display()
            ));
        cluster.spawn("munged", &mut munged);
        if !wait_for("munged's socket", Duration::from_secs(20), || {
            socket.exists()
        }) {
            panic!("munged did not start\n{}", cluster.logs());
        }
        let mut ctld = Command::new("slurmctld");
        ctld.args(["-D", "-i"]);
        cluster.spawn("slurmctld", &mut ctld);
        let mut slurmd = Command::new("slurmd");
        slurmd.arg("-D");
        cluster.spawn("slurmd", &mut slurmd);
        let idle = wait_for("the node to be idle", Duration::from_secs(60), || {
            let out = cluster.slurm("sinfo").args(["-h", "-o", "%T"]).output();
            out.is_ok_and(|o| text(&o.stdout).trim() == "idle")
        });
        if !idle {
            panic!("the Slurm node did not come up idle\n{}", cluster.logs());
        }
        cluster
    }

    /// Start a daemon with its stdout and stderr in `<name>.out`.
    fn spawn(&mut self, name: &'static str, cmd: &mut Command) {
        let log = fs::File::create(self.dir.path().join(format!("{name}.out"))).unwrap();
        let child = cmd
            .env("SLURM_CONF", &self.conf)
            .stdin(Stdio::null())
            .stdout(log.try_clone().unwrap())
            .stderr(log)
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start {name}: {e}"));
        self.daemons.push((name, child));
        // A daemon that exits at once (bad config, port taken) is reported here, not as a
        // timeout later.
        std::thread::sleep(Duration::from_millis(300));
        let (_, child) = self.daemons.last_mut().unwrap();
        if let Ok(Some(status)) = child.try_wait() {
            panic!("{name} exited at start ({status})\n{}", self.logs());
        }
    }

    /// A Slurm client command of this cluster.
    fn slurm(&self, program: &str) -> Command {
        let mut cmd = Command::new(program);
        cmd.env("SLURM_CONF", &self.conf);
        cmd
    }

    /// The tails of the daemons' logs, for a failure's message.
    fn logs(&self) -> String {
        let mut s = String::new();
        for name in [
            "munged.out",
            "munge/munged.log",
            "slurmctld.out",
            "slurmctld.log",
            "slurmd.out",
            "slurmd.log",
        ] {
            if let Ok(t) = fs::read_to_string(self.dir.path().join(name)) {
                let lines: Vec<&str> = t.lines().collect();
                let tail = lines[lines.len().saturating_sub(15)..].join("\n");
                s.push_str(&format!("--- {name}\n{tail}\n"));
            }
        }
        s
    }

    /// Every record `scontrol show job -o ID` prints (one per array task once they split).
    fn records(&self, id: &str) -> Vec<Record> {
        let out = output(self.slurm("scontrol").args(["show", "job", "-o", id]));
        assert!(
            out.status.success(),
            "scontrol show job {id}: {}",
            text(&out.stderr)
        );
        text(&out.stdout).lines().map(Record::parse).collect()
    }

    /// Wait until every record of job `id` has ended; return them.
    fn wait_ended(&self, id: &str) -> Vec<Record> {
        self.wait_ended_within(id, Duration::from_secs(180))
    }

    fn wait_ended_within(&self, id: &str, timeout: Duration) -> Vec<Record> {
        let mut last = Vec::new();
        let ended = wait_for(&format!("job {id} to end"), timeout, || {
            last = self.records(id);
            last.iter().all(Record::ended)
        });
        assert!(ended, "job {id} did not end: {last:#?}\n{}", self.logs());
        last
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        // Jobs still running (a failed assertion) go first, so no slurmstepd outlives the test.
        let _ = self
            .slurm("scancel")
            .args(["--user=root", "--full"])
            .output();
        for (_, child) in self.daemons.iter_mut().rev() {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

fn set_mode(path: &Path, mode: u32) {
    use std::os::unix::fs::PermissionsExt;
    fs::set_permissions(path, fs::Permissions::from_mode(mode)).unwrap();
}

/// One job (or array task) as `scontrol show job -o` describes it.
#[derive(Debug, Clone)]
struct Record {
    task: Option<String>,
    state: String,
    reason: String,
    exit: String,
}

impl Record {
    fn parse(line: &str) -> Record {
        let field = |key: &str| {
            line.split_whitespace()
                .find_map(|kv| kv.strip_prefix(key)?.strip_prefix('='))
                .map(str::to_string)
        };
        Record {
            task: field("ArrayTaskId"),
            state: field("JobState").unwrap_or_default(),
            reason: field("Reason").unwrap_or_default(),
            exit: field("ExitCode").unwrap_or_default(),
        }
    }

    fn ended(&self) -> bool {
        !matches!(
            self.state.as_str(),
            "PENDING" | "RUNNING" | "CONFIGURING" | "COMPLETING" | "SUSPENDED" | "REQUEUED"
        )
    }
}

/// The state of array task `task` among `records`.
fn task_state(records: &[Record], task: usize) -> &Record {
    records
        .iter()
        .find(|r| r.task.as_deref() == Some(&task.to_string()))
        .unwrap_or_else(|| panic!("no record of task {task}: {records:#?}"))
}

// ---------------------------------------------------------------- the documented sweep on it

/// The sweep the test scales out: 2 seeds × 2 masses × 4 controllers = 16 runs of 1 s.
const SHARDS: usize = 4;
const SEEDS: &str = "1..3";
const MASSES: &str = "0..2";
const MASS_STEPS: &str = "2";
const RUNS: usize = 16;

/// One sweep's directories: `shared` (SHARED of the scripts: spec, scenario, shards, results)
/// and `submit` (where sbatch is run, holding `logs/`).
struct Run {
    shared: PathBuf,
    submit: PathBuf,
}

impl Run {
    fn new(root: &Path, name: &str) -> Run {
        let shared = root.join(name).join("shared");
        let submit = root.join(name).join("submit");
        fs::create_dir_all(&shared).unwrap();
        fs::create_dir_all(submit.join("logs")).unwrap();
        fs::copy(repo("specs/paper.toml"), shared.join("spec.toml")).unwrap();
        let scenario = quadctl_spec::PAPER_SCENARIO.replace("duration = 100.0", "duration = 1.0");
        assert_ne!(
            scenario,
            quadctl_spec::PAPER_SCENARIO,
            "the duration line moved"
        );
        fs::write(shared.join("scenario.toml"), scenario).unwrap();
        Run { shared, submit }
    }

    /// A command run from `submit` with the scripts' environment (binary, paths, sweep size).
    fn command(&self, cluster: &Cluster, program: &str) -> Command {
        let mut cmd = cluster.slurm(program);
        cmd.current_dir(&self.submit)
            .env("QUADCTL", env!("CARGO_BIN_EXE_quadctl"))
            .env("SHARED", &self.shared)
            .env("SEEDS", SEEDS)
            .env("MASSES", MASSES)
            .env("MASS_STEPS", MASS_STEPS)
            .env("SHARDS", SHARDS.to_string());
        cmd
    }

    /// `submit.sh` with `extra` sbatch options (a 2-core node: one CPU per task): the array's
    /// and the merge's job IDs.
    fn submit(&self, cluster: &Cluster, extra: &[&str]) -> (String, String) {
        let out = output(
            self.command(cluster, "bash")
                .arg(scripts().join("submit.sh"))
                .arg("--cpus-per-task=1")
                .args(extra),
        );
        let said = text(&out.stdout);
        assert!(
            out.status.success(),
            "submit.sh: {said}{}",
            text(&out.stderr)
        );
        // "sweep array A, merge M"
        let ids: Vec<&str> = said
            .trim()
            .strip_prefix("sweep array ")
            .and_then(|s| s.split_once(", merge "))
            .map(|(a, m)| vec![a, m])
            .unwrap_or_else(|| panic!("submit.sh said `{said}`"));
        (ids[0].to_string(), ids[1].to_string())
    }

    /// `sbatch --wait --export=ALL,SHARDS=n [args] SCRIPT` (SHARDS given as the doc's rerun
    /// recipe gives it, not inherited), its exit status and what sbatch printed.
    fn sbatch_wait(&self, cluster: &Cluster, args: &[&str], script: &str) -> Output {
        output(
            self.command(cluster, "sbatch")
                .env_remove("SHARDS")
                .args(["--wait", "--cpus-per-task=1"])
                .arg(format!("--export=ALL,SHARDS={SHARDS}"))
                .args(args)
                .arg(scripts().join(script)),
        )
    }

    /// `sbatch --parsable --export=ALL,SHARDS=n [args] SCRIPT`: the job's ID.
    fn sbatch(&self, cluster: &Cluster, args: &[&str], script: &str) -> String {
        let out = output(
            self.command(cluster, "sbatch")
                .env_remove("SHARDS")
                .args(["--parsable", "--cpus-per-task=1"])
                .arg(format!("--export=ALL,SHARDS={SHARDS}"))
                .args(args)
                .arg(scripts().join(script)),
        );
        assert!(
            out.status.success(),
            "sbatch {args:?}: {}",
            text(&out.stderr)
        );
        text(&out.stdout)
            .trim()
            .split(';')
            .next()
            .unwrap()
            .to_string()
    }

    fn shard(&self, i: usize) -> PathBuf {
        self.shared
            .join(format!("shards/sweep-{i}-of-{SHARDS}.csv"))
    }

    fn merged(&self) -> PathBuf {
        self.shared.join("results/sweep.csv")
    }

    /// The names in `shards/`.
    fn shard_files(&self) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(self.shared.join("shards"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    /// The log files under `submit/logs` whose name starts with `prefix`, concatenated.
    fn logs(&self, prefix: &str) -> String {
        let mut s = String::new();
        for e in fs::read_dir(self.submit.join("logs")).unwrap() {
            let e = e.unwrap();
            if e.file_name().to_string_lossy().starts_with(prefix) {
                s.push_str(&fs::read_to_string(e.path()).unwrap());
            }
        }
        s
    }
}

/// The run numbers in a shard's CSV.
fn runs_of(csv: &Path) -> Vec<usize> {
    fs::read_to_string(csv)
        .unwrap_or_else(|e| panic!("{}: {e}", csv.display()))
        .lines()
        .skip(2) // the sweep's line and the header
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect()
}

/// Shard i/SHARDS's runs, in order.
fn shard_runs(i: usize) -> Vec<usize> {
    (0..RUNS).filter(|k| k % SHARDS == i - 1).collect()
}

/// The unsharded sweep's `sweep.csv`, flown here without Slurm.
fn unsharded(run: &Run) -> Vec<u8> {
    let out_dir = run.shared.join("unsharded");
    let out = output(
        Command::new(env!("CARGO_BIN_EXE_quadctl"))
            .args(["sweep", "--seeds", SEEDS, "--mass-variation", MASSES])
            .args(["--mass-steps", MASS_STEPS, "--spec"])
            .arg(run.shared.join("spec.toml"))
            .arg("--scenario")
            .arg(run.shared.join("scenario.toml"))
            .arg("--out")
            .arg(&out_dir),
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let csv = fs::read(out_dir.join("sweep.csv")).unwrap();
    assert_eq!(text(&csv).lines().count(), RUNS + 2, "{}", text(&csv));
    csv
}

/// The merge ended, cancelled by Slurm because a task of its array failed, without running.
fn assert_merge_cancelled(cluster: &Cluster, run: &Run, merge: &str) {
    // Slurm cancels it within seconds; one left pending (no --kill-on-invalid-dep) fails here.
    let m = cluster.wait_ended_within(merge, Duration::from_secs(60));
    assert_eq!(m.len(), 1);
    assert_eq!(
        (m[0].state.as_str(), m[0].reason.as_str()),
        ("CANCELLED", "DependencyNeverSatisfied"),
        "{m:#?}"
    );
    assert!(!run.merged().exists(), "the merge wrote a sweep.csv");
    assert_eq!(run.logs("merge-"), "", "the merge ran");
}

#[test]
#[ignore = "needs root, slurm-wlm and munge (Debian): bash .ci/scale-out.sh"]
fn slurm_array_sweep_is_the_unsharded_sweep_and_a_failed_task_is_rerun() {
    let started = Instant::now();
    let cluster = Cluster::start();
    let root = cluster.dir.path().join("runs");

    // 1. The documented submission: every task completes, then the merge, byte for byte.
    let run = Run::new(&root, "whole");
    let expected = unsharded(&run);
    let (array, merge) = run.submit(&cluster, &[]);
    let m = cluster.wait_ended(&merge);
    assert_eq!(
        (m[0].state.as_str(), m[0].exit.as_str()),
        ("COMPLETED", "0:0"),
        "{m:#?}\n{}",
        run.logs("")
    );
    let tasks = cluster.wait_ended(&array);
    for i in 1..=SHARDS {
        assert_eq!(task_state(&tasks, i).state, "COMPLETED", "{tasks:#?}");
        assert_eq!(runs_of(&run.shard(i)), shard_runs(i), "shard {i}");
    }
    assert_eq!(run.shard_files().len(), SHARDS, "{:?}", run.shard_files());
    let merged = fs::read(run.merged()).unwrap();
    assert_eq!(text(&merged), text(&expected));
    assert_eq!(merged, expected, "byte for byte");
    let log = run.logs("merge-");
    assert!(
        log.contains(&format!("quadctl merge: {RUNS} runs from {SHARDS} files")),
        "{log}"
    );

    // 2. A task cancelled (scancel) before it ran: the merge is cancelled, not left pending;
    //    the rerun recipe flies that shard of the whole sweep and a second merge completes it.
    let run = Run::new(&root, "cancelled");
    let (array, merge) = run.submit(&cluster, &["--hold"]);
    for args in [
        vec!["scancel".to_string(), format!("{array}_3")],
        vec!["scontrol".into(), "release".into(), array.clone()],
        vec!["scontrol".into(), "release".into(), merge.clone()],
    ] {
        let out = output(cluster.slurm(&args[0]).args(&args[1..]));
        assert!(out.status.success(), "{args:?}: {}", text(&out.stderr));
    }
    assert_merge_cancelled(&cluster, &run, &merge);
    let tasks = cluster.wait_ended(&array);
    // A task cancelled while pending in the array's record leaves no record of its own.
    assert!(
        tasks
            .iter()
            .all(|r| r.task.as_deref() != Some("3") || r.state == "CANCELLED"),
        "{tasks:#?}"
    );
    for i in [1, 2, 4] {
        assert_eq!(task_state(&tasks, i).state, "COMPLETED", "{tasks:#?}");
    }
    assert!(!run.shard(3).exists());
    let shards = SHARDS.to_string();
    // The doc's recipe: the rerun, then the merge again, after it.
    let rerun = run.sbatch(&cluster, &["--array=3"], "sweep.sbatch");
    let after = format!("--dependency=afterok:{rerun}");
    let merge = run.sbatch_wait(
        &cluster,
        &[&after, "--kill-on-invalid-dep=yes"],
        "merge.sbatch",
    );
    assert!(merge.status.success(), "{}", run.logs(""));
    assert_eq!(cluster.wait_ended(&rerun)[0].state, "COMPLETED");
    assert_eq!(
        runs_of(&run.shard(3)),
        shard_runs(3),
        "the rerun is shard 3/{shards}"
    );
    assert_eq!(run.shard_files().len(), SHARDS, "{:?}", run.shard_files());
    assert_eq!(fs::read(run.merged()).unwrap(), expected, "byte for byte");

    // 3. A task that exits non-zero (its CSV cannot be written: a directory is in the way):
    //    the merge is cancelled; the cause removed, the task rerun twice, the shard holds its
    //    runs once and the merge completes the sweep.
    let run = Run::new(&root, "failed");
    fs::create_dir_all(run.shard(2)).unwrap();
    let (array, merge) = run.submit(&cluster, &[]);
    assert_merge_cancelled(&cluster, &run, &merge);
    let tasks = cluster.wait_ended(&array);
    let failed = task_state(&tasks, 2);
    assert_eq!(failed.state, "FAILED", "{tasks:#?}");
    assert_ne!(failed.exit, "0:0", "{tasks:#?}");
    for i in [1, 3, 4] {
        assert_eq!(task_state(&tasks, i).state, "COMPLETED", "{tasks:#?}");
    }
    let log = run.logs(&format!("sweep-{array}-2."));
    assert!(log.contains(&format!("sweep-2-of-{shards}.csv")), "{log}");
    fs::remove_dir(run.shard(2)).unwrap();
    let rerun = run.sbatch_wait(&cluster, &["--array=2"], "sweep.sbatch");
    assert!(rerun.status.success(), "{}", run.logs("sweep-"));
    assert_eq!(runs_of(&run.shard(2)), shard_runs(2), "shard 2, once");
    let rerun = run.sbatch(&cluster, &["--array=2"], "sweep.sbatch");
    let after = format!("--dependency=afterok:{rerun}");
    let merge = run.sbatch_wait(
        &cluster,
        &[&after, "--kill-on-invalid-dep=yes"],
        "merge.sbatch",
    );
    assert!(merge.status.success(), "{}", run.logs(""));
    assert_eq!(runs_of(&run.shard(2)), shard_runs(2), "shard 2, still once");
    assert_eq!(run.shard_files().len(), SHARDS, "{:?}", run.shard_files());
    assert_eq!(fs::read(run.merged()).unwrap(), expected, "byte for byte");

    // 4. The script refuses, before flying anything, a task outside 1..=SHARDS and a task
    //    submitted without SHARDS (the array's bounds alone do not make a shard).
    let run = Run::new(&root, "refused");
    let out = run.sbatch_wait(&cluster, &["--array=5"], "sweep.sbatch");
    assert!(!out.status.success());
    assert!(
        run.logs("sweep-")
            .contains(&format!("array task 5 is not a shard of SHARDS={shards}")),
        "{}",
        run.logs("sweep-")
    );
    fs::remove_dir_all(run.submit.join("logs")).unwrap();
    fs::create_dir(run.submit.join("logs")).unwrap();
    let out = output(
        run.command(&cluster, "sbatch")
            .env_remove("SHARDS")
            .args(["--wait", "--cpus-per-task=1", "--array=3"])
            .arg(scripts().join("sweep.sbatch")),
    );
    assert!(!out.status.success());
    assert!(
        run.logs("sweep-").contains("set SHARDS"),
        "{}",
        run.logs("sweep-")
    );
    assert!(!run.shared.join("shards").exists(), "a refused task flew");

    eprintln!("the Slurm scenarios took {:?}", started.elapsed());
}

// ---------------------------------------------------------------- tune, sharded

/// `quadctl tune` with these options and `more`, from `dir`; its output.
fn tune(dir: &Path, more: &[&str]) -> Output {
    output(
        Command::new(env!("CARGO_BIN_EXE_quadctl"))
            .current_dir(dir)
            .args(["tune", "--quiet", "--keep", "1"])
            .args(more),
    )
}

/// The documented sharded tune (every shard, then `--from-shards`) writes the unsharded
/// search's spec byte for byte; a missing shard, another search's shard and a truncated shard
/// are refused, naming the file, and nothing is written.
#[test]
#[ignore = "about two minutes in release (five analyses of the grid): bash .ci/scale-out.sh"]
fn tune_shards_finish_to_the_unsharded_spec() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fs::create_dir(d.join("whole")).unwrap();
    fs::create_dir(d.join("merged")).unwrap();
    let out = tune(d, &["--out", "whole/robust.toml"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    for i in 1..=2 {
        let out = tune(d, &["--shard", &format!("{i}/2")]);
        assert!(out.status.success(), "{}", text(&out.stderr));
        assert!(
            text(&out.stdout).contains(&format!("shard {i}/2:")),
            "{}",
            text(&out.stdout)
        );
    }
    assert!(!d.join("specs/robust.toml").exists(), "a shard wrote --out");
    let shards = ["tune-shards/tune-1-of-2.csv", "tune-shards/tune-2-of-2.csv"];
    let mut finish = vec!["--out", "merged/robust.toml", "--from-shards"];
    finish.extend(shards);
    let out = tune(d, &finish);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let whole = fs::read(d.join("whole/robust.toml")).unwrap();
    let merged = fs::read(d.join("merged/robust.toml")).unwrap();
    assert_eq!(text(&merged), text(&whole));
    assert_eq!(merged, whole, "byte for byte");

    let refused = |args: &[&str], says: &str| {
        let mut all = vec!["--out", "refused.toml", "--from-shards"];
        all.extend(args);
        let out = tune(d, &all);
        assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
        assert!(text(&out.stderr).contains(says), "{}", text(&out.stderr));
        assert!(!d.join("refused.toml").exists());
    };
    refused(&shards[1..], "shard 1/2 (`tune-1-of-2.csv`) is missing");
    // Another search: the flights of --delay 2 are not those of --delay 3.
    let other =
        fs::read_to_string(d.join(shards[0]))
            .unwrap()
            .replacen(", delay 3,", ", delay 2,", 1);
    fs::create_dir(d.join("other")).unwrap();
    fs::write(d.join("other/tune-1-of-2.csv"), other).unwrap();
    refused(
        &["other/tune-1-of-2.csv", shards[1]],
        "other/tune-1-of-2.csv`:1: the flights of another search",
    );
    // A truncated shard: its last row lost (found once the analysis gave the jobs).
    let text_1 = fs::read_to_string(d.join(shards[0])).unwrap();
    let cut = text_1.trim_end().rsplit_once('\n').unwrap().0.to_string() + "\n";
    fs::create_dir(d.join("cut")).unwrap();
    fs::write(d.join("cut/tune-1-of-2.csv"), cut).unwrap();
    refused(
        &["cut/tune-1-of-2.csv", shards[1]],
        "is missing: the file is truncated",
    );
}
