"""Python commands against the Rust API, bit for bit: a closed-loop flight flown through the
Python package, its measurements and previews replayed through `quadctl replay` (the Rust
`Controller::step` of the same spec; serde_json prints every double exactly), every field
compared with ==."""

import json

import numpy as np
import pytest

import quadctl
from conftest import SPECS, f32_spec, fly, replay_lines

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


def test_the_constrained_flight_meets_its_bounds(tmp_path):
    """The constrained case above is only worth it if the QP is active: the take-off from rest
    saturates the translational move."""
    c = quadctl.Controller(SPECS / "paper-constrained.toml", observer="none")
    flight = fly(c, 60, (0.0, 0.0, 0.0))
    assert any(cmd.translation.status == "optimal" for *_, cmd in flight)
