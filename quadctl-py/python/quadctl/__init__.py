"""quadctl: quadrotor MPC + sliding-mode observer controllers compiled from a TOML spec.

A spec's controller is designed and run from memory with the runtime kernels of the compiled
(generated) law, at the spec's precision: every command is bit for bit the Rust
``quadctl_runtime::Controller::step`` of the same spec on the same inputs.

>>> import numpy as np, quadctl
>>> c = quadctl.Controller("specs/paper.toml", observer="astsmdo")
>>> preview = np.tile([0.0, 5.0, 2.0], (c.preview_len, 1))   # s_p(k) ... s_p(k+H_p)
>>> cmd = c.step([0, 5, 2], [0, 0, 0], [0, 0, 0], [0, 0, 0], preview)
>>> cmd.status
'ok'

``quadctl.check(path)`` is ``quadctl check --json path`` as a dict. Spec errors raise
``SpecError`` (a ``ValueError``) with the CLI's message: every error as
`` --> file:line:col``, the line and a caret.
"""

from ._quadctl import Command, Controller, Diagnostics, SpecError, __version__, check

__all__ = ["Command", "Controller", "Diagnostics", "SpecError", "check", "__version__"]
