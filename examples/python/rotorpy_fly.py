"""Fly RotorPy's Hummingbird with a quadctl controller, against RotorPy's SE3 controller.

    pip install ./quadctl-py rotorpy       # RotorPy is this example's dependency only
    python examples/python/rotorpy_fly.py  # from the repository root

Cases: hover at 1 m in a constant 2.5 m/s wind, RotorPy's circle (r 1.5 m, 0.25 Hz) in calm
air, the same circle at 0.05 Hz, and the first two again with a 20 % payload the controllers do not know of (the vehicle's mass
0.6 kg; the controllers' models keep 0.5 kg). Controllers: RotorPy's SE3Control, quadctl's MPC
alone and MPC + ASTSMDO from specs/hummingbird.toml. quadctl commands RotorPy's motor speeds
(`cmd_motor_speeds`) with its own w_cmd: the spec's `layout = "x"` is RotorPy's rotor numbering,
positions and spins, so quadctl's allocation is the one RotorPy's rotors obey. With
`--abstraction cmd_ctbm` quadctl hands over collective thrust and body moments instead and
RotorPy allocates them itself.

Printed per run: the position error against the time-indexed set-point, |x(t) - x_d(t)|, RMS
and max in cm over the whole flight (the vehicle starts on the set-point, at its velocity), the wall
time of the whole simulation, and the median time of one controller call (for quadctl: the
whole `update`, preview sampling and attitude conversion included, and `Controller.step` alone).
"""

import argparse
import copy
import pathlib
import time

import numpy as np

import quadctl
from rotorpy.controllers.quadrotor_control import SE3Control
from rotorpy.environments import Environment
from rotorpy.trajectories.circular_traj import ThreeDCircularTraj
from rotorpy.trajectories.hover_traj import HoverTraj
from rotorpy.vehicles.hummingbird_params import quad_params
from rotorpy.vehicles.multirotor import Multirotor
from rotorpy.wind.default_winds import ConstantWind, NoWind

REPO = pathlib.Path(__file__).resolve().parents[2]


def euler_zyx(q):
    """RotorPy's quaternion [i, j, k, w] as (roll, pitch, yaw), ZYX."""
    x, y, z, w = q
    roll = np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2.0 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return np.array([roll, pitch, yaw])


class PreviewSampler:
    """s_p(t + i·Ts), i = 0..H_p, from a RotorPy trajectory in one vectorised call.

    RotorPy's circle and hover evaluate numpy expressions of t, so `update` takes an array of
    times; the result is checked once against scalar calls, and a trajectory that does not
    vectorise falls back to one call a point."""

    def __init__(self, trajectory, ts, n):
        self.trajectory, self.offsets = trajectory, ts * np.arange(n)
        probe = 0.37 + self.offsets
        try:
            self.vectorised = True
            fast = self(probe)
        except Exception:  # noqa: BLE001 - any failure means: not vectorisable
            self.vectorised = False
            return
        slow = np.array([trajectory.update(t)["x"] for t in probe])
        self.vectorised = np.allclose(fast, slow, rtol=0, atol=1e-12)

    def __call__(self, times):
        if not self.vectorised:
            return np.array([self.trajectory.update(t)["x"] for t in times], dtype=np.float64)
        x = np.asarray(self.trajectory.update(times)["x"], dtype=np.float64)
        if x.shape == (3,):  # constant set-point (hover); C order is the fast path of step
            return np.tile(x, (len(times), 1))
        return np.ascontiguousarray(x.T)

    def at(self, t):
        return self(t + self.offsets)


class QuadctlController:
    """A quadctl controller behind RotorPy's controller interface (`update(t, state, flat)`)."""

    def __init__(self, spec, observer, trajectory):
        self.c = quadctl.Controller(spec, observer=observer)
        self.preview = PreviewSampler(trajectory, self.c.sample_time, self.c.preview_len)
        self.seconds, self.step_seconds = [], []

    def update(self, t, state, flat_output):
        start = time.perf_counter()
        preview = self.preview.at(t)
        eta = euler_zyx(state["q"])
        s = time.perf_counter()
        cmd = self.c.step(state["x"], state["v"], eta, state["w"], preview)
        self.step_seconds.append(time.perf_counter() - s)
        thrust, moment, speeds = cmd.thrust, cmd.moment, cmd.w_cmd
        self.seconds.append(time.perf_counter() - start)
        return {
            "cmd_thrust": thrust,
            "cmd_moment": moment,
            # quadctl's rotor speeds, rotor i = RotorPy's rotor i (layout "x").
            "cmd_motor_speeds": speeds,
            "cmd_q": np.array([0.0, 0.0, 0.0, 1.0]),
            "cmd_w": np.zeros(3),
            "cmd_v": np.zeros(3),
            "cmd_acc": np.zeros(3),
        }


class TimedSE3(SE3Control):
    """RotorPy's SE3 controller, timed."""

    def __init__(self, params):
        super().__init__(params)
        self.seconds = []

    def update(self, t, state, flat_output):
        start = time.perf_counter()
        out = super().update(t, state, flat_output)
        self.seconds.append(time.perf_counter() - start)
        return out


def fly(case, controller_name, spec, duration, abstraction="cmd_motor_speeds"):
    truth = copy.deepcopy(quad_params)
    truth["mass"] = quad_params["mass"] * case["mass_factor"]
    trajectory = case["trajectory"]()
    if controller_name == "SE3":
        controller = TimedSE3(quad_params)  # the nominal model, as quadctl's spec
    else:
        observer = "none" if controller_name == "MPC" else "astsmdo"
        controller = QuadctlController(spec, observer, trajectory)
    start = trajectory.update(0.0)
    hover = np.sqrt(truth["mass"] * 9.81 / (4 * truth["k_eta"]))
    vehicle = Multirotor(
        truth,
        initial_state={
            "x": np.array(start["x"], dtype=float),
            "v": np.array(start["x_dot"], dtype=float),
            "q": np.array([0.0, 0.0, 0.0, 1.0]),
            "w": np.zeros(3),
            "wind": np.zeros(3),
            "rotor_speeds": np.full(4, hover),
        },
        # SE3Control's outputs fit either abstraction as well.
        control_abstraction=abstraction,
    )
    ts = 0.01
    env = Environment(
        vehicle=vehicle,
        controller=controller,
        trajectory=trajectory,
        wind_profile=case["wind"](),
        sim_rate=round(1 / ts),
        safety_margin=0.25,
    )
    start = time.perf_counter()
    result = env.run(t_final=duration, terminate=False, plot=False, verbose=False)
    wall = time.perf_counter() - start
    error = np.linalg.norm(result["state"]["x"] - result["flat"]["x"], axis=1)
    return {
        "rms_cm": 100 * float(np.sqrt(np.mean(error**2))),
        "max_cm": 100 * float(error.max()),
        "wall_s": wall,
        # Medians: a mean would charge the call that the scheduler preempted with the wait.
        "us_per_call": 1e6 * float(np.median(controller.seconds)),
        "step_us": (
            1e6 * float(np.median(controller.step_seconds))
            if isinstance(controller, QuadctlController)
            else None
        ),
        "exit": str(result["exit"].value) if result.get("exit") is not None else "",
    }


def dryden():
    """RotorPy's Dryden gust (2 m/s mean along x, σ 1 m/s per axis), seeded.

    `rotorpy.wind.dryden_utils` imports torch for its batched models only; the single-vehicle
    model is numpy, so a stand-in `torch` module lets it import without torch installed."""
    import sys
    import types

    if "torch" not in sys.modules:
        try:
            import torch  # noqa: F401
        except ImportError:
            stub = types.ModuleType("torch")
            stub.__getattr__ = lambda name: (lambda *args, **kwargs: None)
            sys.modules["torch"] = stub
    from rotorpy.wind.dryden_winds import DrydenGust

    np.random.seed(1)
    return DrydenGust(dt=0.01, avg_wind=np.array([2.0, 0.0, 0.0]), sig_wind=np.array([1.0, 1.0, 1.0]))


CASES = {
    "hover-wind": dict(
        label="hover at 1 m, 2.5 m/s wind",
        trajectory=lambda: HoverTraj(x0=np.array([0.0, 0.0, 1.0])),
        wind=lambda: ConstantWind(2.5, 0.0, 0.0),
        mass_factor=1.0,
    ),
    "hover-dryden": dict(
        label="hover at 1 m, Dryden (2 m/s mean)",
        trajectory=lambda: HoverTraj(x0=np.array([0.0, 0.0, 1.0])),
        wind=dryden,
        mass_factor=1.0,
    ),
    "circle": dict(
        label="circle r 1.5 m, 0.25 Hz, calm",
        trajectory=lambda: ThreeDCircularTraj(
            center=np.array([0.0, 0.0, 1.0]),
            radius=np.array([1.5, 1.5, 0.0]),
            freq=np.array([0.25, 0.25, 0.0]),
        ),
        wind=NoWind,
        mass_factor=1.0,
    ),
    "circle-slow": dict(
        label="circle r 1.5 m, 0.05 Hz, calm",
        trajectory=lambda: ThreeDCircularTraj(
            center=np.array([0.0, 0.0, 1.0]),
            radius=np.array([1.5, 1.5, 0.0]),
            freq=np.array([0.05, 0.05, 0.0]),
        ),
        wind=NoWind,
        mass_factor=1.0,
    ),
}
CASES["circle-wind"] = dict(
    CASES["circle"], label="circle r 1.5 m, 0.25 Hz, 2.5 m/s wind", wind=lambda: ConstantWind(2.5, 0.0, 0.0)
)
CASES["hover+payload"] = dict(
    CASES["hover-wind"], label="hover at 1 m, calm, +20 % payload", wind=NoWind, mass_factor=1.2
)
CASES["circle+payload"] = dict(
    CASES["circle"], label=CASES["circle"]["label"] + ", +20 % payload", mass_factor=1.2
)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--spec", default=str(REPO / "specs" / "hummingbird.toml"))
    parser.add_argument("--duration", type=float, default=10.0, help="s per flight")
    parser.add_argument("--cases", default=",".join(CASES), help="comma-separated: " + ", ".join(CASES))
    parser.add_argument("--controllers", default="SE3,MPC,MPC+ASTSMDO")
    parser.add_argument(
        "--abstraction",
        default="cmd_motor_speeds",
        choices=["cmd_motor_speeds", "cmd_ctbm"],
        help="what the controllers command: rotor speeds (quadctl's w_cmd) or thrust and moments",
    )
    args = parser.parse_args()
    controllers = args.controllers.split(",")
    print(
        f"spec {args.spec}, {args.duration:g} s per flight, RotorPy at 100 Hz ({args.abstraction})"
    )
    header = (
        f"{'case':<44} {'controller':<12} {'RMS cm':>8} {'max cm':>8} {'wall s':>7} "
        f"{'update us':>10} {'step us':>8}"
    )
    print(header)
    print("-" * len(header))
    for key in args.cases.split(","):
        case = CASES[key]
        for name in controllers:
            r = fly(case, name, args.spec, args.duration, args.abstraction)
            step = f"{r['step_us']:.1f}" if r["step_us"] is not None else "-"
            exit_note = "" if r["exit"].startswith("Timeout") else r["exit"]
            print(
                f"{case['label']:<44} {name:<12} {r['rms_cm']:>8.2f} {r['max_cm']:>8.2f} "
                f"{r['wall_s']:>7.2f} {r['us_per_call']:>10.1f} {step:>8}  {exit_note}",
                flush=True,
            )


if __name__ == "__main__":
    main()
