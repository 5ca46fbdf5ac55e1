"""Python commands against the Rust API, bit for bit: a closed-loop flight flown through the
Python package, its measurements and previews replayed through `quadctl replay` (the Rust
`Controller::step` of the same spec; serde_json prints every double exactly), every field
compared with ==."""

import json

import numpy as np
import pytest

import quadctl
from conftest import SPECS, circle, f32_spec, fly, replay_lines

# (spec, observer, start, truth mass): the paper spec around its orbit with the 7 kg truth,
# the constrained spec taking off from rest at the origin (its bounds active), and the f32
# build of the paper spec.
CASES = [
    ("paper.toml", "none", (0.2, 4.9, 1.9), 7.0),
    ("paper.toml", "smdo", (0.2, 4.9, 1.9), 7.0),
    ("paper.toml", "stsmdo", (0.2, 4.9, 1.9), 7.0),
    ("paper.toml", "astsmdo", (0.2, 4.9, 1.9), 7.0),
    ("robust.toml", "astsmdo", (0.2, 4.9, 1.9), 7.0),
    ("paper-constrained.toml", "none", (0.0, 0.0, 0.0), 7.0),
    ("paper-constrained.toml", "astsmdo", (0.0, 0.0, 0.0), 7.0),
    ("f32:paper.toml", "astsmdo", (0.2, 4.9, 1.9), 7.0),
    ("f32:paper.toml", "stsmdo", (0.2, 4.9, 1.9), 7.0),
]
STEPS = 300
# Two absurd measurements (under the 1 % at which `replay` calls a run degraded).
INVALID = (40, 120)


def spec_path(name, tmp_path):
    if name.startswith("f32:"):
        return f32_spec(tmp_path, name[4:])
    return SPECS / name


@pytest.mark.parametrize("spec,observer,start,truth", CASES, ids=[f"{c[0]}-{c[1]}" for c in CASES])
def test_commands_equal_the_rust_api_bit_for_bit(cli, tmp_path, spec, observer, start, truth):
    path = spec_path(spec, tmp_path)
    c = quadctl.Controller(path, observer=observer)
    flight = fly(c, STEPS, start, truth_mass=truth, invalid=INVALID)
    lines = tmp_path / "flight.jsonl"
    lines.write_text(replay_lines(flight))
    r = cli(["replay", "--spec", path, "--observer", observer, "--input", lines])
    assert r.returncode == 0, r.stderr
    out = [json.loads(l) for l in r.stdout.splitlines()]
    assert len(out) == STEPS
    statuses = set()
    for k, ((_, *_, cmd), rust) in enumerate(zip(flight, out)):
        # Exact equality of doubles, element by element (NaN would fail: there is none).
        assert cmd.w_cmd.tolist() == rust["w_cmd"], k
        assert cmd.thrust == rust["thrust"], k
        assert cmd.moment.tolist() == rust["moment"], k
        assert cmd.eta_c.tolist() == rust["eta_c"], k
        assert cmd.status == rust["status"], k
        for sub in ("translation", "rotation"):
            d = getattr(cmd, sub)
            assert d.du.tolist() == rust[sub]["du"], (k, sub)
            assert d.u_mpc.tolist() == rust[sub]["u_mpc"], (k, sub)
            assert d.d_hat.tolist() == rust[sub]["d_hat"], (k, sub)
        statuses.add(cmd.status)
    assert [out[k]["status"] for k in INVALID] == ["invalid_measurement"] * len(INVALID)
    # The flight is not trivial: it moves, and the observers estimate something.
    assert out[-1]["w_cmd"] != out[0]["w_cmd"]
    if observer != "none":
        assert any(v != 0.0 for v in out[-1]["translation"]["d_hat"])
    assert c.precision == ("f32" if spec.startswith("f32:") else "f64")


def fields(cmd):
    """Every number replay prints for a command, and its status."""
    out = [cmd.w_cmd.tolist(), cmd.thrust, cmd.moment.tolist(), cmd.eta_c.tolist(), cmd.status]
    for sub in (cmd.translation, cmd.rotation):
        out += [sub.du.tolist(), sub.u_mpc.tolist(), sub.d_hat.tolist()]
    return out


def replay_fields(answer):
    out = [answer["w_cmd"], answer["thrust"], answer["moment"], answer["eta_c"], answer["status"]]
    for sub in ("translation", "rotation"):
        out += [answer[sub]["du"], answer[sub]["u_mpc"], answer[sub]["d_hat"]]
    return out


# The hummingbird on its fast circle (r 1.5 m, π/2 rad/s; the acceleration feed-forward, which
# takes ψ_d a lead ahead) with a yaw set-point rising at 1 rad/s through +π, while the measured
# yaw (continuous) starts 2π below it: the command must turn the short way, on the measured
# branch.
HB_RATE = np.pi / 2
HB_INERTIA = (3.65e-3, 3.68e-3, 7.03e-3)


def hb_circle(t):
    return circle(t, radius=1.5, height=1.0, rate=HB_RATE)


def hb_yaw(t):
    return 2.8 + 1.0 * np.asarray(t, dtype=np.float64)


@pytest.mark.parametrize("observer", ["none", "astsmdo"])
def test_a_yaw_column_equals_replays_points_of_four_bit_for_bit(cli, tmp_path, observer):
    path = SPECS / "hummingbird.toml"
    c = quadctl.Controller(path, observer=observer)
    start, v0 = (0.0, 1.5, 1.0), (1.5 * HB_RATE, 0.0, 0.0)
    flight = fly(c, STEPS, start, v0, truth_mass=0.55, inertia=HB_INERTIA, invalid=INVALID,
                 setpoint=hb_circle, yaw=hb_yaw, eta0=(0.0, 0.0, 2.8 - 2 * np.pi))
    assert all(pv.shape == (c.preview_len, 4) for *_, pv, _ in flight)
    lines = tmp_path / "flight.jsonl"
    lines.write_text(replay_lines(flight))
    r = cli(["replay", "--spec", path, "--observer", observer, "--input", lines])
    assert r.returncode == 0, r.stderr
    out = [json.loads(l) for l in r.stdout.splitlines()]
    assert len(out) == STEPS
    for k, ((*_, cmd), rust) in enumerate(zip(flight, out)):
        assert fields(cmd) == replay_fields(rust), k
    assert [out[k]["status"] for k in INVALID] == ["invalid_measurement"] * len(INVALID)
    valid = [(pv, cmd) for k, (*_, pv, cmd) in enumerate(flight) if k not in INVALID]
    # ψ_d runs from 2.8 past π to 5.8 and the measured yaw from 2.8 − 2π: the commands are on
    # the measured heading's branch reduced to a half turn, so they pass from +π to −π with
    # it, and each is ψ_d(k + lead) modulo 2π (lead: feedforward_lead = 0.1 s, 10 samples).
    psi_c = np.array([cmd.eta_c[2] for _, cmd in valid])
    assert np.abs(psi_c).max() < np.pi + 0.5 and psi_c.min() < -2.5 and psi_c.max() > 3.0
    gap = [np.angle(np.exp(1j * (cmd.eta_c[2] - pv[10, 3]))) for pv, cmd in valid]
    assert np.abs(gap).max() < 1e-9, np.abs(gap).max()
    # The vehicle turned with it: the last measured yaw is the set-point's, 2π below.
    t, _, _, eta, *_ = flight[-1]
    assert abs(eta[2] + 2 * np.pi - hb_yaw(t)) < 0.1, (eta[2], hb_yaw(t))


def test_the_constrained_flight_meets_its_bounds(tmp_path):
    """The constrained case above is only worth it if the QP is active: the take-off from rest
    saturates the translational move."""
    c = quadctl.Controller(SPECS / "paper-constrained.toml", observer="none")
    flight = fly(c, 60, (0.0, 0.0, 0.0))
    assert any(cmd.translation.status == "optimal" for *_, cmd in flight)


def test_a_hexarotors_six_commands_equal_replays_bit_for_bit(cli, tmp_path):
    """Six rotors (`layout = "hex-x"`): `w_cmd` has six entries, each the Rust API's."""
    path = SPECS / "hexarotor.toml"
    c = quadctl.Controller(path, observer="astsmdo")
    assert c.rotors == 6
    start, v0 = (0.0, 1.5, 1.0), (1.5 * HB_RATE, 0.0, 0.0)
    flight = fly(c, STEPS, start, v0, truth_mass=0.55, inertia=HB_INERTIA, invalid=INVALID,
                 setpoint=hb_circle)
    lines = tmp_path / "flight.jsonl"
    lines.write_text(replay_lines(flight))
    r = cli(["replay", "--spec", path, "--input", lines])
    assert r.returncode == 0, r.stderr
    out = [json.loads(l) for l in r.stdout.splitlines()]
    assert len(out) == STEPS
    for k, ((*_, cmd), rust) in enumerate(zip(flight, out)):
        assert cmd.w_cmd.shape == (6,), k
        assert fields(cmd) == replay_fields(rust), k
    # It flew the circle: the last position is within 10 cm of the set-point.
    t, p, *_ = flight[-1]
    assert np.linalg.norm(p - hb_circle(t)) < 0.1, (p, hb_circle(t))
