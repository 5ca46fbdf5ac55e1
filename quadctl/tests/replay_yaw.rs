//! `quadctl replay` with a yaw set-point: previews of points `[x, y, z, ψ]`, and a scenario's
//! `trajectory.yaw` for lines without a preview, against the Rust API
//! (`Controller::step_with_yaw` of the same spec's in-memory law) bit for bit; points of three
//! stay `Controller::step`; a line mixing the two is refused and leaves the state untouched.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::Command as Process;

use quadctl_host::{InMemoryController, InMemoryLaw, LoadedSpec};
use quadctl_runtime::{Command, Controller, Measurement};
use quadctl_sim::trajectory::YawTrack;
use quadctl_sim::{AnyTrajectory, Trajectory};
use serde_json::{json, Value};

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(path)
}

const SPEC: &str = "specs/hummingbird.toml";
const SCENARIO: &str = "specs/scenarios/hummingbird-circle-yaw.toml";
const STEPS: usize = 60;

/// The Rust controller `replay --spec SPEC` flies (the spec's observer).
fn rust_controller() -> InMemoryController {
    let loaded = LoadedSpec::load(&repo(SPEC)).expect("the spec loads");
    let law = InMemoryLaw::load(&loaded).expect("the spec designs");
    law.build(loaded.spec.observer.kind).expect("four rotors")
}

/// ψ wrapped to (−π, π], as an attitude estimator reports it.
fn wrap(psi: f64) -> f64 {
    psi.sin().atan2(psi.cos())
}

/// The yaw set-point at sample j: rising through +π at j ≈ 11, unwrapped.
fn psi_d(j: usize) -> f64 {
    2.6 + 0.05 * j as f64
}

/// Sample k: a measurement near the circle with the measured yaw lagging the set-point by 0.1
/// rad (wrapped, so measured and desired yaw lie on either side of ±π for a while), and its
/// position preview s_p(k+i) with ψ_d(k+i).
fn sample(k: usize, ts: f64, hp: usize) -> (f64, Measurement, Vec<[f64; 3]>, Vec<f64>) {
    let t = k as f64 * ts;
    let circle = |t: f64| {
        let a = PI / 2.0 * t;
        [1.5 * a.sin(), 1.5 * a.cos(), 1.0]
    };
    let c = circle(t);
    let m = Measurement {
        p: [c[0] + 0.01, c[1] - 0.02, c[2] + 0.005 * (k % 3) as f64],
        v: [
            2.3 * (PI / 2.0 * t).cos(),
            -2.3 * (PI / 2.0 * t).sin(),
            0.01,
        ],
        eta: [0.01, -0.02, wrap(psi_d(k) - 0.1)],
        omega: [0.0, 0.01, 1.5],
    };
    let points = (0..=hp).map(|i| circle(t + i as f64 * ts)).collect();
    let yaw = (0..=hp).map(|i| psi_d(k + i)).collect();
    (t, m, points, yaw)
}

/// A request line; with `yaw`, points of four.
fn request(t: f64, m: &Measurement, points: Option<&[[f64; 3]]>, yaw: Option<&[f64]>) -> String {
    let mut line = json!({"t": t, "p": m.p, "v": m.v, "eta": m.eta, "omega": m.omega});
    if let Some(points) = points {
        let preview: Vec<Value> = match yaw {
            Some(yaw) => points
                .iter()
                .zip(yaw)
                .map(|(p, y)| json!([p[0], p[1], p[2], y]))
                .collect(),
            None => points.iter().map(|p| json!(p)).collect(),
        };
        line["preview"] = Value::Array(preview);
    }
    line.to_string()
}

/// Replay `lines` (written to a file) with `args`: (exit code, answers, stderr).
fn replay(args: &[&str], lines: &[String]) -> (Option<i32>, Vec<Value>, String) {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in.jsonl");
    std::fs::write(&input, lines.join("\n") + "\n").unwrap();
    let out = Process::new(env!("CARGO_BIN_EXE_quadctl"))
        .current_dir(repo(""))
        .arg("replay")
        .args(args)
        .arg("--input")
        .arg(&input)
        .output()
        .expect("quadctl runs");
    let answers = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("not JSON ({e}): {l}")))
        .collect();
    (
        out.status.code(),
        answers,
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

/// Every number of an answer equals the Rust command's, exactly.
fn assert_same(answer: &Value, c: &Command, what: &str) {
    assert_eq!(floats(&answer["w_cmd"]), c.w_cmd, "{what}: w_cmd");
    assert_eq!(answer["thrust"].as_f64(), Some(c.thrust), "{what}: thrust");
    assert_eq!(floats(&answer["moment"]), c.moment, "{what}: moment");
    assert_eq!(floats(&answer["eta_c"]), c.eta_c, "{what}: eta_c");
    for (name, d) in [("translation", &c.translation), ("rotation", &c.rotation)] {
        assert_eq!(floats(&answer[name]["du"]), d.du, "{what}: {name}.du");
        assert_eq!(
            floats(&answer[name]["u_mpc"]),
            d.u_mpc,
            "{what}: {name}.u_mpc"
        );
        assert_eq!(
            floats(&answer[name]["d_hat"]),
            d.d_hat,
            "{what}: {name}.d_hat"
        );
    }
}

/// Points of four through a yaw that rises through +π while the measured yaw is wrapped:
/// every answer is `step_with_yaw`'s, bit for bit; the same lines with points of three are
/// `step`'s, and command another heading.
#[test]
fn points_of_four_are_step_with_yaw_bit_for_bit() {
    let mut with_yaw = rust_controller();
    let mut without = rust_controller();
    let (ts, hp) = (with_yaw.sample_time(), with_yaw.preview_len());
    let mut four = Vec::new();
    let mut three = Vec::new();
    let mut expected_yaw = Vec::new();
    let mut expected = Vec::new();
    for k in 0..STEPS {
        let (t, m, points, yaw) = sample(k, ts, hp);
        four.push(request(t, &m, Some(&points), Some(&yaw)));
        three.push(request(t, &m, Some(&points), None));
        expected_yaw.push(with_yaw.step_with_yaw(&m, &points, &yaw));
        expected.push(without.step(&m, &points));
    }
    let (code, answers, err) = replay(&["--spec", SPEC], &four);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(answers.len(), STEPS);
    for (k, (a, c)) in answers.iter().zip(&expected_yaw).enumerate() {
        assert_eq!(a["status"], "ok", "sample {k}: {a}");
        assert_same(a, c, &format!("yaw, sample {k}"));
        // ψ_c is the set-point nearest the measured yaw: within π of it, on the set-point's
        // heading (the feed-forward lead picks ψ_d a few samples ahead).
        let psi = wrap(psi_d(k) - 0.1);
        assert!((c.eta_c[2] - psi).abs() <= PI, "sample {k}: {:?}", c.eta_c);
    }
    // The heading command went past +π while the measured yaw was below it, and to the far
    // side once the measured yaw wrapped to −π: the short way each time.
    assert!(expected_yaw.iter().any(|c| c.eta_c[2] > PI));
    assert!(expected_yaw.iter().any(|c| c.eta_c[2] < -2.0));

    let (code, answers, err) = replay(&["--spec", SPEC], &three);
    assert_eq!(code, Some(0), "{err}");
    for (k, (a, c)) in answers.iter().zip(&expected).enumerate() {
        assert_same(a, c, &format!("no yaw, sample {k}"));
        assert_eq!(c.eta_c[2], 0.0, "the paper's ψ_c = 0");
    }
}

/// A line whose points are not all of one length is answered with an error at `"preview"`
/// naming the first point that differs, and does not step the controller: the stream goes on
/// from the state the last good line left.
#[test]
fn mixed_point_lengths_are_refused_and_the_stream_goes_on() {
    let mut rust = rust_controller();
    let (ts, hp) = (rust.sample_time(), rust.preview_len());
    let mut lines = Vec::new();
    let mut expected = Vec::new();
    for k in 0..4 {
        let (t, m, points, yaw) = sample(k, ts, hp);
        if k == 2 {
            // Point 7 loses its yaw.
            let mut line: Value =
                serde_json::from_str(&request(t, &m, Some(&points), Some(&yaw))).unwrap();
            line["preview"][7] = json!(points[7]);
            lines.push(line.to_string());
            continue;
        }
        lines.push(request(t, &m, Some(&points), Some(&yaw)));
        expected.push(rust.step_with_yaw(&m, &points, &yaw));
    }
    let (code, answers, err) = replay(&["--spec", SPEC], &lines);
    assert_eq!(code, Some(1), "{err}");
    assert_eq!(answers.len(), 4);
    let bad = &answers[2];
    assert_eq!(bad["line"], 3, "{bad}");
    let msg = bad["error"].as_str().unwrap();
    assert!(
        msg.contains("point 7 (s_p(k+7)) has 3 numbers but point 0 has 4"),
        "{msg}"
    );
    let col = usize::try_from(bad["column"].as_u64().unwrap()).unwrap();
    assert_eq!(&lines[2][col - 1..col + 8], "\"preview\"", "{bad}");
    assert!(err.contains("in.jsonl:3:"), "{err}");
    for (a, c) in [&answers[0], &answers[1], &answers[3]]
        .into_iter()
        .zip(&expected)
    {
        assert_same(a, c, &format!("line {}", a["line"]));
    }
}

/// Lines without a preview under a scenario with `trajectory.yaw` fly its yaw preview, as the
/// simulator gives it to the controller.
#[test]
fn a_scenario_yaw_drives_lines_without_a_preview() {
    let scenario = quadctl_spec::load_scenario(&repo(SCENARIO)).expect("the scenario loads");
    let trajectory = AnyTrajectory::from_spec(&scenario.trajectory);
    let mut track = YawTrack::new(scenario.yaw, &trajectory);
    let mut rust = rust_controller();
    let (ts, hp) = (rust.sample_time(), rust.preview_len());
    let (mut points, mut yaw) = (Vec::new(), Vec::new());
    let mut lines = Vec::new();
    let mut expected = Vec::new();
    // Over the first lap, through the heading −π at t = 2 s.
    for k in (0..STEPS).map(|k| 5 * k) {
        let (t, m, _, _) = sample(k, ts, hp);
        lines.push(request(t, &m, None, None));
        trajectory.preview(t, ts, hp, &mut points);
        track.preview(&trajectory, t, ts, hp, &mut yaw);
        assert_eq!(yaw.len(), hp + 1);
        expected.push(rust.step_with_yaw(&m, &points, &yaw));
    }
    let (code, answers, err) = replay(&["--spec", SPEC, "--scenario", SCENARIO], &lines);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(answers.len(), lines.len());
    for (k, (a, c)) in answers.iter().zip(&expected).enumerate() {
        assert_same(a, c, &format!("line {}", k + 1));
    }
    assert!(expected.iter().any(|c| c.eta_c[2] != 0.0));
}
