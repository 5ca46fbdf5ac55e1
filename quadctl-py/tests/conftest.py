"""Shared fixtures: the repository's specs, the `quadctl` CLI (the bit-for-bit oracle) and a
small closed-loop flight that produces realistic measurements."""

import json
import os
import pathlib
import shutil
import subprocess

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
SPECS = REPO / "specs"


def cli_path():
    """The `quadctl` binary: $QUADCTL_BIN, else the workspace's release or debug build, else
    the one on PATH; None when there is none."""
    env = os.environ.get("QUADCTL_BIN")
    if env:
        return pathlib.Path(env)
    for profile in ("release", "debug"):
        p = REPO / "target" / profile / "quadctl"
        if p.is_file():
            return p
    found = shutil.which("quadctl")
    return pathlib.Path(found) if found else None


@pytest.fixture(scope="session")
def cli():
    """Run the CLI: returns a function(args, stdin=None) -> CompletedProcess. Absent, the test
    is skipped on a developer's machine and fails in CI (CI=true), where it must be built."""
    path = cli_path()
    if path is None or not path.is_file():
        msg = (
            "the quadctl CLI is not built: `cargo build --release -p quadctl` "
            "(or set QUADCTL_BIN)"
        )
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail(msg)
        pytest.skip(msg)

    def run(args, cwd=REPO):
        return subprocess.run(
            [str(path), *map(str, args)], cwd=cwd, capture_output=True, text=True, check=False
        )

    return run


def f32_spec(tmp_path, source="paper.toml"):
    """`source` at precision f32, written under tmp_path."""
    text = (SPECS / source).read_text()
    lines = text.splitlines(keepends=True)
    at = next(i for i, l in enumerate(lines) if l.startswith("sample_time"))
    lines.insert(at + 1, 'precision = "f32"\n')
    path = tmp_path / f"{pathlib.Path(source).stem}-f32.toml"
    path.write_text("".join(lines))
    return path


def q(x):
    """Values as the JSON lines carry them exactly: 12 decimals, whose shortest decimal form
    any JSON reader turns back into the same double (mantissa < 2^53, exponent ≤ 22)."""
    return np.round(np.asarray(x, dtype=np.float64), 12) + 0.0


def circle(t, radius=5.0, height=2.0, rate=0.35 / 5.0):
    """The set-point s_p(t) on a horizontal circle (vectorised over t)."""
    t = np.asarray(t, dtype=np.float64)
    return np.stack(
        [radius * np.sin(rate * t), radius * np.cos(rate * t), np.full_like(t, height)], axis=-1
    )


def rot_zyx(eta):
    phi, theta, psi = eta
    cf, sf, ct, st, cp, sp = (
        np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi)
    )
    return np.array(
        [
            [cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf],
            [sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf],
            [-st, ct * sf, ct * cf],
        ]
    )


def fly(controller, steps, p0, v0=(0.0, 0.0, 0.0), truth_mass=7.0, inertia=(0.3125, 0.3125, 0.625),
        invalid=(), setpoint=circle, yaw=None, eta0=(0.0, 0.0, 0.0)):
    """A closed loop: `controller` commands thrust and moment, a rigid body (mass
    `truth_mass`, the spec's inertia) integrates them (Euler, 10 substeps a sample), the
    measurements rounded by `q`. At the steps in `invalid` the measurement is replaced by an
    absurd one (|p| > 1e5 m). The preview is `setpoint` (vectorised over t) and, given `yaw`
    (ψ_d of t, vectorised), its fourth column. Returns [(t, p, v, eta, omega, preview,
    command)]."""
    ts, n = controller.sample_time, controller.preview_len
    j = np.asarray(inertia)
    p, v = np.array(p0, dtype=float), np.array(v0, dtype=float)
    eta, omega = np.array(eta0, dtype=float), np.zeros(3)
    out = []
    for k in range(steps):
        t = k * ts
        times = t + ts * np.arange(n)
        preview = q(setpoint(times))
        if yaw is not None:
            preview = np.column_stack([preview, q(yaw(times))])
        mp, mv, me, mo = q(p), q(v), q(eta), q(omega)
        if k in invalid:
            mp = np.array([2.0e5, mp[1], mp[2]])
        cmd = controller.step(mp, mv, me, mo, preview)
        out.append((t, mp, mv, me, mo, preview, cmd))
        thrust, moment = cmd.thrust, cmd.moment
        h = ts / 10
        for _ in range(10):
            r = rot_zyx(eta)
            a = r[:, 2] * thrust / truth_mass - np.array([0.0, 0.0, 9.81]) - 0.25 / truth_mass * v
            domega = (moment - np.cross(omega, j * omega)) / j
            phi, theta = eta[0], eta[1]
            w = np.array(
                [
                    [1.0, np.sin(phi) * np.tan(theta), np.cos(phi) * np.tan(theta)],
                    [0.0, np.cos(phi), -np.sin(phi)],
                    [0.0, np.sin(phi) / np.cos(theta), np.cos(phi) / np.cos(theta)],
                ]
            )
            p, v = p + h * v, v + h * a
            eta, omega = eta + h * (w @ omega), omega + h * domega
    return out


def replay_lines(flight):
    """The JSON lines `quadctl replay --input` reads, one per sample, with its preview."""
    return "".join(
        json.dumps(
            {
                "t": t,
                "p": p.tolist(),
                "v": v.tolist(),
                "eta": e.tolist(),
                "omega": o.tolist(),
                "preview": pv.tolist(),
            }
        )
        + "\n"
        for t, p, v, e, o, pv, _ in flight
    )
