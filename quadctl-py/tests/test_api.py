"""The Python API: errors, shapes, invalid measurements, reset, set_observer, check()."""

import json
import math

import numpy as np
import pytest

import quadctl
from conftest import SPECS, circle, f32_spec, q

P, Z = np.array([0.2, 4.9, 1.9]), np.zeros(3)
BAD_SPEC = 'name = "x"\nsample_time = "fast"\n'


@pytest.fixture
def paper():
    return quadctl.Controller(SPECS / "paper.toml", observer="astsmdo")


def preview_for(c, t=0.0):
    return q(circle(t + c.sample_time * np.arange(c.preview_len)))


def fields(cmd):
    return (cmd.w_cmd.tolist(), cmd.thrust, cmd.moment.tolist(), cmd.eta_c.tolist(), cmd.status)


def test_properties(paper):
    assert paper.sample_time == 0.01
    assert paper.preview_len == 151  # H_p + 1
    assert paper.observer == "astsmdo"
    assert paper.precision == "f64"
    assert paper.name == "paper"
    assert quadctl.Controller(SPECS / "paper.toml").observer == "astsmdo"  # the spec's kind
    robust = quadctl.Controller(str(SPECS / "robust.toml"), observer=None)
    assert robust.preview_len == 151 and robust.observer == "astsmdo"
    assert "paper" in repr(paper)


def test_the_command_fields_are_arrays_floats_and_a_status(paper):
    cmd = paper.step(P, Z, Z, Z, preview_for(paper))
    for name, shape in [("w_cmd", (4,)), ("moment", (3,)), ("eta_c", (3,)), ("force", (3,))]:
        a = getattr(cmd, name)
        assert isinstance(a, np.ndarray) and a.dtype == np.float64 and a.shape == shape, name
    assert isinstance(cmd.thrust, float) and cmd.thrust > 0
    assert cmd.status == "ok" and not cmd.invalid_measurement
    assert cmd.translation.status == "unconstrained"
    assert cmd.translation.d_hat.shape == (3,)
    assert isinstance(cmd.saturated, int)


def test_a_spec_that_requires_a_certification_it_fails_is_refused(tmp_path):
    # The paper's spec is not certified at its 5 kg; with `analysis.require` it must not fly
    # here either, as fly, replay and sweep refuse it.
    text = (SPECS / "paper.toml").read_text() + "\n[analysis]\nrequire = true\n"
    line = text.splitlines().index("require = true") + 1
    path = tmp_path / "required.toml"
    path.write_text(text)
    with pytest.raises(quadctl.SpecError, match=f"required.toml:{line}:.*requires its closed loop certified"):
        quadctl.Controller(path)
    with pytest.raises(quadctl.SpecError, match="requires its closed loop certified"):
        quadctl.Controller.from_toml(text, label="required.toml")


def test_spec_error_carries_the_clis_message(tmp_path, cli):
    bad = tmp_path / "bad.toml"
    bad.write_text(BAD_SPEC)
    with pytest.raises(quadctl.SpecError) as e:
        quadctl.Controller(bad)
    msg = str(e.value)
    assert f"--> {bad}:2:15" in msg, msg
    assert "sample_time = \"fast\"\n  |               ^^^^^^" in msg, msg
    assert msg.endswith("fix them and run again"), msg
    # Word for word what `quadctl check` prints on stderr, but for its `error: ` on the summary.
    r = cli(["check", bad])
    assert r.returncode == 1
    body, _, summary = r.stderr.rstrip("\n").rpartition("\n\nerror: ")
    assert msg == f"{body}\n\n{summary}"


def test_spec_error_from_text_names_its_label():
    with pytest.raises(quadctl.SpecError) as e:
        quadctl.Controller.from_toml(BAD_SPEC)
    assert "<string>:2:15" in str(e.value)
    with pytest.raises(quadctl.SpecError) as e:
        quadctl.Controller.from_toml(BAD_SPEC, label="mine.toml")
    assert "mine.toml:2:15" in str(e.value)
    assert issubclass(quadctl.SpecError, ValueError)


def test_from_toml_is_the_file(paper):
    c = quadctl.Controller.from_toml((SPECS / "paper.toml").read_text(), observer="astsmdo")
    pv = preview_for(c)
    assert fields(c.step(P, Z, Z, Z, pv)) == fields(paper.step(P, Z, Z, Z, pv))


def test_a_design_that_fails_is_a_spec_error_at_its_key():
    text = (SPECS / "paper.toml").read_text()
    start = text.index("[rotation]")
    end = text.index("\n\n", start)
    rotation = "[rotation]\ntref = 0.1\nhp = 10\nhu = 3\nhw = 10\nq = 1.0e4\nr = 1.0e-14\n"
    text = text[:start] + rotation + text[end:]
    line = text[: text.index("[rotation]")].count("\n") + 1
    with pytest.raises(quadctl.SpecError) as e:
        quadctl.Controller.from_toml(text, label="ill.toml")
    assert str(e.value).startswith(f"ill.toml:{line}:"), str(e.value)
    assert "make `rotation.r` larger" in str(e.value)


def test_paths_that_cannot_be_read(tmp_path):
    with pytest.raises(FileNotFoundError, match="check the path"):
        quadctl.Controller(tmp_path / "none.toml")
    with pytest.raises(IsADirectoryError):
        quadctl.Controller(tmp_path)
    with pytest.raises(ValueError, match="unknown observer"):
        quadctl.Controller(SPECS / "paper.toml", observer="kalman")


@pytest.mark.parametrize(
    "which,value",
    [
        ("p", np.zeros(2)),
        ("p", np.zeros((3, 1))),
        ("v", [0.0, 0.0, 0.0, 0.0]),
        ("eta", 1.0),
        ("omega", "abc"),
        ("preview", np.zeros((150, 3))),
        ("preview", np.zeros((152, 3))),
        ("preview", np.zeros((151, 2))),
        ("preview", np.zeros(453)),
        ("preview", [[0.0, 5.0]] * 151),
    ],
)
def test_wrong_shapes_raise_value_error(paper, which, value):
    args = dict(p=P, v=Z, eta=Z, omega=Z, preview=preview_for(paper))
    args[which] = value
    with pytest.raises(ValueError, match=f"`{which}`") as e:
        paper.step(**args)
    assert not isinstance(e.value, quadctl.SpecError)
    # Nothing was stepped: the next step is a first step.
    fresh = quadctl.Controller(SPECS / "paper.toml", observer="astsmdo")
    pv = preview_for(paper)
    assert fields(paper.step(P, Z, Z, Z, pv)) == fields(fresh.step(P, Z, Z, Z, pv))


@pytest.mark.parametrize(
    "which,bad",
    [("p", [math.nan, 4.9, 1.9]), ("v", [0.0, math.inf, 0.0]), ("omega", [0, 0, -math.inf]),
     ("eta", [0.0, math.pi / 2, 0.0]), ("p", [2e5, 0.0, 0.0])],
)
def test_non_finite_or_absurd_gives_the_flagged_safe_command(paper, which, bad):
    pv = preview_for(paper)
    shadow = quadctl.Controller(SPECS / "paper.toml", observer="astsmdo")
    first, first_shadow = paper.step(P, Z, Z, Z, pv), shadow.step(P, Z, Z, Z, pv)
    assert fields(first) == fields(first_shadow)
    args = dict(p=P, v=Z, eta=Z, omega=Z, preview=pv)
    args[which] = np.array(bad, dtype=float)
    safe = paper.step(**args)
    assert safe.status == "invalid_measurement" and safe.invalid_measurement
    # Level hover at the nominal mass (5 kg): T = m g, no moment, no tilt, equal rotors.
    assert safe.thrust == 5.0 * 9.81
    assert safe.moment.tolist() == [0.0, 0.0, 0.0] and safe.eta_c.tolist() == [0.0, 0.0, 0.0]
    assert len(set(safe.w_cmd.tolist())) == 1
    assert safe.translation.status == "invalid_input"
    # The state was not touched: the next step is the shadow's, which never saw the sample.
    p2 = P + 0.01
    assert fields(paper.step(p2, Z, Z, Z, pv)) == fields(shadow.step(p2, Z, Z, Z, pv))


def test_a_non_finite_preview_point_zeroes_the_translational_move(paper):
    pv = preview_for(paper)
    pv[5, 0] = math.nan
    cmd = paper.step(P, Z, Z, Z, pv)
    assert cmd.status == "t_invalid_input"
    assert cmd.translation.du.tolist() == [0.0, 0.0, 0.0]


def test_sequences_and_other_dtypes_give_the_same_bits(paper):
    pv = preview_for(paper)
    other = quadctl.Controller(SPECS / "paper.toml", observer="astsmdo")
    a = paper.step(P, Z, Z, Z, pv)
    b = other.step(P.tolist(), (0, 0, 0), [0.0] * 3, np.zeros(3, dtype=np.int64), pv.tolist())
    assert fields(a) == fields(b)
    # A non-contiguous view and a Fortran-ordered copy read the same points.
    wide = np.zeros((pv.shape[0], 6))
    wide[:, ::2] = pv
    c1 = quadctl.Controller(SPECS / "paper.toml", observer="astsmdo")
    c2 = quadctl.Controller(SPECS / "paper.toml", observer="astsmdo")
    assert fields(c1.step(P, Z, Z, Z, wide[:, ::2])) == fields(a)
    assert fields(c2.step(P[::1], Z, Z, Z, np.asfortranarray(pv))) == fields(a)


def test_reset_reproduces_the_first_step(paper):
    pv = preview_for(paper)
    first = fields(paper.step(P, Z, Z, Z, pv))
    for k in range(20):
        paper.step(P + 0.01 * k, Z + 0.1, Z, Z, preview_for(paper, 0.01 * k))
    assert fields(paper.step(P, Z, Z, Z, pv)) != first
    paper.reset()
    assert fields(paper.step(P, Z, Z, Z, pv)) == first


def test_set_observer(paper):
    pv = preview_for(paper)
    paper.set_observer("stsmdo")
    assert paper.observer == "stsmdo"
    fresh = quadctl.Controller(SPECS / "paper.toml", observer="stsmdo")
    assert fields(paper.step(P, Z, Z, Z, pv)) == fields(fresh.step(P, Z, Z, Z, pv))
    # Mid-flight the observers restart and the MPC carries on: not a fresh controller's step.
    for k in range(10):
        paper.step(P + 0.01 * k, Z, Z, Z, pv)
        fresh.step(P + 0.01 * k, Z, Z, Z, pv)
    paper.set_observer("none")
    none = quadctl.Controller(SPECS / "paper.toml", observer="none")
    a = paper.step(P, Z, Z, Z, pv)
    assert a.translation.d_hat.tolist() == [0.0, 0.0, 0.0]
    assert fields(a) != fields(none.step(P, Z, Z, Z, pv))
    with pytest.raises(ValueError, match="unknown observer"):
        paper.set_observer("ekf")


def test_f32_spec(tmp_path):
    c32 = quadctl.Controller(f32_spec(tmp_path), observer="astsmdo")
    c64 = quadctl.Controller(SPECS / "paper.toml", observer="astsmdo")
    assert c32.precision == "f32"
    pv = preview_for(c64)
    a, b = c32.step(P, Z, Z, Z, pv), c64.step(P, Z, Z, Z, pv)
    assert np.allclose(a.w_cmd, b.w_cmd, rtol=1e-4) and a.w_cmd.tolist() != b.w_cmd.tolist()
    # Widened from f32: every value is a float32 exactly.
    assert (a.w_cmd.astype(np.float32).astype(np.float64) == a.w_cmd).all()


@pytest.mark.parametrize("spec", ["paper.toml", "robust.toml", "paper-constrained.toml"])
def test_check_is_check_json(cli, spec):
    got = quadctl.check(SPECS / spec)
    r = cli(["check", "--json", SPECS / spec])
    want = json.loads(r.stdout)
    assert got.keys() == want.keys()
    assert {"valid", "spec", "closed_loop", "precision", "move_error_bound"} <= got.keys()
    # The same object, the spec's label aside (the CLI was given the same path).
    assert got == want


def test_check_options_and_errors(cli, tmp_path):
    got = quadctl.check(SPECS / "paper.toml", truth_mass=7.0, observer="stsmdo", delay=1)
    r = cli(["check", "--json", "--truth-mass", "7", "--observer", "stsmdo", "--delay", "1",
             SPECS / "paper.toml"])
    assert got == json.loads(r.stdout)
    assert got["closed_loop"]["truth_mass"] == 7.0
    bad = tmp_path / "bad.toml"
    bad.write_text(BAD_SPEC)
    got = quadctl.check(bad)
    assert got == json.loads(cli(["check", "--json", bad]).stdout)
    assert got["valid"] is False and got["closed_loop"] is None
    # One line per error with its place, not just the count.
    assert any(e.startswith(f"{bad}:2:15: sample_time: expected a sample time") for e in got["errors"])
    assert all(e.startswith(f"{bad}:") for e in got["errors"]) and "4 errors" in got["message"]
    with pytest.raises(FileNotFoundError):
        quadctl.check(tmp_path / "none.toml")
    with pytest.raises(ValueError, match="truth-mass"):
        quadctl.check(SPECS / "paper.toml", truth_mass=-1.0)
    for delay in [51, -1]:
        with pytest.raises(ValueError, match="delay"):
            quadctl.check(SPECS / "paper.toml", delay=delay)
    hb = SPECS / "hummingbird.toml"
    got = quadctl.check(hb, circle=(1.5, np.pi / 2))
    assert got == json.loads(cli(["check", "--json", "--circle", f"1.5,{np.pi / 2!r}", hb]).stdout)
    for circle in [(0.0, 1.0), (float("nan"), 1.0), (1.5, 0.0), (1.5, 1e-9), (1.5, 1e9)]:
        with pytest.raises(ValueError, match="radius|Nyquist"):
            quadctl.check(hb, circle=circle)


def test_help_is_readable():
    doc = quadctl.Controller.__doc__
    assert "bit for bit" in doc and "observer" in doc
    assert "preview" in quadctl.Controller.step.__doc__
    assert quadctl.Controller.__text_signature__ == "(path, observer=None)"


def with_yaw(pv, psi):
    return np.column_stack([pv, np.broadcast_to(psi, pv.shape[:1])])


def test_a_yaw_column_commands_the_heading_the_short_way(paper):
    pv = preview_for(paper)
    other = quadctl.Controller(SPECS / "paper.toml", observer="astsmdo")
    plain = paper.step(P, Z, Z, Z, pv)
    assert plain.eta_c[2] == 0.0
    # ψ_d = 2π + 0.3 with the measured yaw at 0: ψ_c = 0.3 (wrapped to the measured branch).
    cmd = other.step(P, Z, Z, Z, with_yaw(pv, 2 * np.pi + 0.3))
    assert cmd.status == "ok"
    assert abs(cmd.eta_c[2] - 0.3) < 1e-12, cmd.eta_c
    assert cmd.rotation.du[2] != plain.rotation.du[2]
    # The translation does not see the yaw.
    assert cmd.translation.du.tolist() == plain.translation.du.tolist()


def test_a_yaw_column_reads_the_same_from_any_layout(paper):
    pv = with_yaw(preview_for(paper), np.linspace(3.0, 3.5, paper.preview_len))
    a = paper.step(P, Z, Z, Z, pv)
    wide = np.zeros((pv.shape[0], 8))
    wide[:, ::2] = pv
    for other in (pv.tolist(), wide[:, ::2], np.asfortranarray(pv)):
        c = quadctl.Controller(SPECS / "paper.toml", observer="astsmdo")
        assert fields(c.step(P, Z, Z, Z, other)) == fields(a)


@pytest.mark.parametrize("shape", [(151, 5), (150, 4), (152, 4), (151, 4, 1), (604,)])
def test_other_preview_shapes_are_refused_naming_both_forms(paper, shape):
    with pytest.raises(ValueError, match=r"`preview` has shape .*expected \(151, 3\) or \(151, 4\)"):
        paper.step(P, Z, Z, Z, np.zeros(shape))
    fresh = quadctl.Controller(SPECS / "paper.toml", observer="astsmdo")
    pv = preview_for(paper)
    assert fields(paper.step(P, Z, Z, Z, pv)) == fields(fresh.step(P, Z, Z, Z, pv))


@pytest.mark.parametrize("bad", [math.nan, math.inf, -1e7])
def test_a_yaw_no_heading_could_be_holds_the_measured_heading(bad):
    # As a step asked to hold the measured heading (ψ = 0.2 here), flagged untrusted.
    eta = np.array([0.0, 0.0, 0.2])
    flagged = quadctl.Controller(SPECS / "paper.toml", observer="astsmdo")
    held = quadctl.Controller(SPECS / "paper.toml", observer="astsmdo")
    pv = with_yaw(preview_for(flagged), 0.5)
    pv[0, 3] = bad
    cmd = flagged.step(P, Z, eta, Z, pv)
    pv[0, 3] = 0.2
    want = held.step(P, Z, eta, Z, pv)
    assert cmd.status == "invalid_preview" and want.status == "ok"
    assert fields(cmd)[:4] == fields(want)[:4]
    assert cmd.eta_c[2] == 0.2 and np.isfinite(cmd.w_cmd).all()


