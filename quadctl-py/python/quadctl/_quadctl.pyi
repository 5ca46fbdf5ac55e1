"""Type stubs of the extension module (quadctl-py/src/lib.rs)."""

import os
from typing import Any, Literal, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str

ObserverName = Literal["none", "smdo", "stsmdo", "astsmdo"]
Vector = Union[npt.ArrayLike, Sequence[float]]

class SpecError(ValueError):
    """A spec that does not validate or cannot be designed; the message is the CLI's."""

class Diagnostics:
    """One subsystem's diagnostics at a sample (m/s² or rad/s²)."""

    @property
    def du(self) -> npt.NDArray[np.float64]: ...
    @property
    def u_mpc(self) -> npt.NDArray[np.float64]: ...
    @property
    def d_hat(self) -> npt.NDArray[np.float64]: ...
    @property
    def alpha1(self) -> npt.NDArray[np.float64]: ...
    @property
    def alpha2(self) -> npt.NDArray[np.float64]: ...
    @property
    def sigma(self) -> npt.NDArray[np.float64]: ...
    @property
    def status(
        self,
    ) -> Literal[
        "unconstrained", "optimal", "iteration_limit", "infeasible", "solver_failed", "invalid_input"
    ]: ...

class Command:
    """What the controller commands at a sample."""

    @property
    def w_cmd(self) -> npt.NDArray[np.float64]:
        """Rotor speed commands, rad/s, shape (rotors,): (4,), (6,) or (8,)."""
    @property
    def thrust(self) -> float:
        """Thrust magnitude, N."""
    @property
    def moment(self) -> npt.NDArray[np.float64]:
        """Body moment, N·m, shape (3,)."""
    @property
    def eta_c(self) -> npt.NDArray[np.float64]:
        """Attitude command (roll, pitch, yaw), rad, shape (3,); yaw 0 without a yaw set-point."""
    @property
    def force(self) -> npt.NDArray[np.float64]:
        """Desired force in the inertial frame, N, shape (3,)."""
    @property
    def saturated(self) -> int:
        """Clipped rotors, bit i for rotor i + 1."""
    @property
    def status(self) -> str:
        """"ok", "invalid_measurement", "invalid_preview", "t_<solve>" or "r_<solve>"."""
    @property
    def invalid_measurement(self) -> bool: ...
    @property
    def translation(self) -> Diagnostics: ...
    @property
    def rotation(self) -> Diagnostics: ...

class Controller:
    """A spec's controller, designed and run from memory (bit for bit the compiled law)."""

    def __init__(
        self, path: Union[str, os.PathLike[str]], observer: ObserverName | None = None
    ) -> None: ...
    @staticmethod
    def from_toml(
        text: str, observer: ObserverName | None = None, label: str = "<string>"
    ) -> Controller: ...
    def step(
        self, p: Vector, v: Vector, eta: Vector, omega: Vector, preview: npt.ArrayLike
    ) -> Command:
        """One step; preview has shape (preview_len, 3): s_p(k) ... s_p(k+H_p), or
        (preview_len, 4) with the yaw set-point psi_d(k+i) (rad, unwrapped) as a 4th column."""
    def reset(self) -> None: ...
    def set_observer(self, kind: ObserverName) -> None: ...
    @property
    def sample_time(self) -> float:
        """Ts, s."""
    @property
    def preview_len(self) -> int:
        """H_p + 1."""
    @property
    def observer(self) -> ObserverName: ...
    @property
    def precision(self) -> Literal["f64", "f32"]: ...
    @property
    def rotors(self) -> int:
        """The vehicle's rotor count (4, 6 or 8): the length of `Command.w_cmd`."""
    @property
    def name(self) -> str: ...

def check(
    path: Union[str, os.PathLike[str]],
    truth_mass: float | None = None,
    observer: ObserverName | None = None,
    delay: int | None = None,
    circle: tuple[float, float] | None = None,
) -> dict[str, Any]:
    """`quadctl check --json path` as a dict."""
