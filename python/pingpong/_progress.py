"""Progress bars (tqdm, imported lazily) for the CLI's long runs: on stderr, only on a terminal.

Off when stderr is not a TTY, with ``--no-progress``, or when the environment variable
``PINGPONG_NO_PROGRESS`` is set to anything but ``""`` or ``"0"``.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from typing import Any

#: The environment variable that turns the bars off.
ENV_OFF = "PINGPONG_NO_PROGRESS"


def wanted(flag: bool = True) -> bool:
    """``flag`` unless :data:`ENV_OFF` turns the bars off (the TTY check is tqdm's)."""
    return flag and os.environ.get(ENV_OFF, "") in ("", "0")


def bar(total: int, desc: str, enabled: bool = True, unit: str = "ball") -> Any:
    """A tqdm bar on stderr, disabled when not ``enabled`` or when stderr is not a TTY."""
    from tqdm import tqdm

    return tqdm(
        total=total,
        desc=desc,
        unit=unit,
        file=sys.stderr,
        disable=None if wanted(enabled) else True,
        leave=False,
        dynamic_ncols=True,
    )


def trial_updater(b: Any) -> Callable[[int], None]:
    """A ``progress`` callback for :func:`pingpong.sim.run_trials` moving ``b`` to the count done."""

    def update(done: int) -> None:
        b.update(done - b.n)

    return update
