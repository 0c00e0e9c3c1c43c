"""The rules for the files a command reads and writes, the same as ``pingpong-sim``'s
(``crates/sim/src/files.rs``, ``docs/simulator.md`` "Files").

- **Outputs** are checked before any work (:func:`check_outputs`): each is a regular file or a
  new file in an existing directory (not a directory, a device or ``''``), none is one of the
  run's inputs (also through another spelling or a link), and no two are the same.
- **Writing** goes to a temporary file in the output's own directory that is renamed into place
  when it is complete (:func:`write_text`, :func:`save_figure`): a failed run leaves the old file
  (or none), never half a file.
- **Figures** take their format from the suffix, one of :data:`FIGURE_SUFFIXES`.
"""

from __future__ import annotations

import contextlib
import math
import os
import stat
import tempfile
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np

#: Largest input file, bytes (as the Rust loaders).
MAX_INPUT_BYTES = 256 * 1024 * 1024
#: The figure formats an output path may name.
FIGURE_SUFFIXES = (".png", ".pdf", ".svg")


class FileRuleError(ValueError):
    """An input or output path that breaks the rules above; the message names the path."""


def _resolve_output(path: Path) -> Path:
    if str(path) == "":
        raise FileRuleError("'': an empty output path")
    try:
        st = path.stat()
    except FileNotFoundError:
        parent = path.parent
        if not parent.is_dir():
            raise FileRuleError(f"{path}: its directory does not exist") from None
        return parent.resolve() / path.name
    except OSError as e:
        raise FileRuleError(f"{path}: {e.strerror}") from None
    if not stat.S_ISREG(st.st_mode):
        raise FileRuleError(f"{path}: not a regular file")
    return path.resolve()


def check_outputs(inputs: Sequence[Path | None], outputs: Sequence[Path]) -> None:
    """Refuses outputs that would overwrite an input, are not files, or repeat.

    Raises:
        FileRuleError: the first output that breaks a rule.
    """
    ins = {p.resolve(): p for p in inputs if p is not None and p.exists()}
    seen: set[Path] = set()
    for out in outputs:
        r = _resolve_output(out)
        if r in ins:
            raise FileRuleError(f"{out}: the output would overwrite the input {ins[r]}")
        if r in seen:
            raise FileRuleError(f"{out}: given as two outputs of the run")
        seen.add(r)
        _probe_directory(out)


def _probe_directory(path: Path) -> None:
    """Creates and removes a temporary file beside ``path``: a directory that cannot take the
    output (``/proc``, read-only) fails now, not after the work."""
    try:
        fd, tmp = tempfile.mkstemp(prefix=".pingpong-", suffix=".probe", dir=path.parent)
    except OSError as e:
        raise FileRuleError(f"{path}: cannot write in {path.parent}: {e.strerror or e}") from None
    os.close(fd)
    os.unlink(tmp)


def check_input(path: Path) -> None:
    """Refuses an input that is not a regular file of at most :data:`MAX_INPUT_BYTES`.

    Raises:
        FileRuleError: naming the path.
    """
    try:
        st = path.stat()
    except OSError as e:
        raise FileRuleError(f"{path}: {e.strerror}") from None
    if not stat.S_ISREG(st.st_mode):
        raise FileRuleError(f"{path}: not a regular file")
    if st.st_size > MAX_INPUT_BYTES:
        raise FileRuleError(f"{path}: {st.st_size} bytes, more than the {MAX_INPUT_BYTES} an input may have")


def check_figure_path(path: Path) -> None:
    """Refuses a figure path whose suffix is not a known format.

    Raises:
        FileRuleError: naming the path and the formats.
    """
    if path.suffix.lower() not in FIGURE_SUFFIXES:
        raise FileRuleError(f"{path}: a figure must end in {', '.join(FIGURE_SUFFIXES)}")


@contextlib.contextmanager
def atomic(path: Path) -> Iterator[Path]:
    """A temporary path beside ``path`` (same suffix, ``.pingpong-*``) for the block to write,
    given the umask's permissions and renamed onto ``path`` when the block succeeds; removed
    when it fails."""
    fd, tmp = tempfile.mkstemp(prefix=".pingpong-", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    ok = False
    try:
        yield Path(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
        ok = True
    finally:
        if not ok:
            with contextlib.suppress(OSError):
                os.unlink(tmp)


def write_text(path: Path, text: str) -> None:
    """Writes ``text`` (UTF-8) to ``path`` atomically.

    Raises:
        OSError: the directory is not writable, the disk is full.
    """
    with atomic(Path(path)) as tmp:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())


def save_figure(fig: Any, path: Path, dpi: int) -> None:
    """``fig.savefig`` to ``path`` atomically, in the format of its suffix."""
    p = Path(path)
    check_figure_path(p)
    with atomic(p) as tmp:
        fig.savefig(tmp, dpi=dpi, format=p.suffix.lower().lstrip("."))


def jsonable(x: Any) -> Any:
    """numpy arrays and scalars to lists / Python numbers; NaN and inf to None (strict JSON)."""
    if isinstance(x, np.ndarray):
        return jsonable(x.tolist())
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, np.generic):
        return jsonable(x.item())
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x
