"""Files written whole or not at all.

Every file poromech writes (NetCDF results, reports, figures, run files) is written to a
temporary file beside its final name, flushed to the disk, and only then renamed onto the
final name (``os.replace``, atomic on POSIX and Windows). A process killed during a write,
a full disk or an error leaves the previous file under the final name untouched and no
half-written file there; the temporary file is removed on an error (a killed process can
leave one behind, named ``.NAME.*.tmp.SUFFIX``, never under the final name).

:func:`replacing` writes one file, :func:`replacing_all` several that belong together (a
fit's report, its page and its run file): none is renamed before all are whole.
"""

from __future__ import annotations

import contextlib
import os
import re
import secrets
from collections.abc import Iterator, Sequence
from pathlib import Path

__all__ = ["WriteError", "is_temporary", "replacing", "replacing_all", "write_bytes", "write_text"]


class WriteError(OSError):
    """A file could not be written: the path, and why (the disk is full, no permission)."""


#: The name of a temporary file: ``.STEM.XXXXXXXX.tmp.SUFFIX``.
_TEMPORARY = re.compile(r"^\..*\.[0-9a-f]{8}\.tmp(\.[^.]+)?$")


def _temporary(path: Path) -> Path:
    # the suffix stays last: writers that infer the format from it (matplotlib) still do
    return path.with_name(f".{path.stem}.{secrets.token_hex(4)}.tmp{path.suffix}")


def is_temporary(path) -> bool:
    """Whether ``path`` names a temporary file of this module (one a killed process left)."""
    return _TEMPORARY.match(Path(path).name) is not None


def _flush(path: Path) -> None:
    with open(path, "rb+") as f:
        os.fsync(f.fileno())


@contextlib.contextmanager
def replacing_all(paths: Sequence[Path]) -> Iterator[list[Path]]:
    """Temporary paths to write, one beside each of ``paths``; on leaving the block without
    an error, each is flushed and renamed onto its path (the old files kept until then).

    Raises
    ------
    WriteError
        Naming the path, for a temporary file that could not be written or flushed, or
        that the block did not create.
    """
    paths = [Path(p) for p in paths]
    temps = [_temporary(p) for p in paths]
    try:
        yield temps
        for path, temp in zip(paths, temps, strict=True):
            if not temp.exists():
                raise WriteError(f"cannot write {str(path)!r}: nothing was written")
            try:
                _flush(temp)
            except OSError as exc:
                raise WriteError(f"cannot write {str(path)!r}: {exc.strerror or exc}") from None
        for path, temp in zip(paths, temps, strict=True):
            os.replace(temp, path)
    except OSError as exc:
        if isinstance(exc, WriteError):
            raise
        target = next((p for p, t in zip(paths, temps, strict=True) if t.exists()), paths[0])
        raise WriteError(f"cannot write {str(target)!r}: {exc.strerror or exc}") from exc
    finally:
        for temp in temps:
            with contextlib.suppress(OSError):
                temp.unlink(missing_ok=True)


@contextlib.contextmanager
def replacing(path) -> Iterator[Path]:
    """A temporary path to write beside ``path``, renamed onto it when the block ends
    without an error (:func:`replacing_all` for one file)."""
    with replacing_all([Path(path)]) as (temp,):
        yield temp


def write_text(path, text: str, encoding: str = "utf-8") -> None:
    """Write ``text`` to ``path`` whole or not at all."""
    with replacing(path) as temp:
        temp.write_text(text, encoding=encoding)


def write_bytes(path, data: bytes) -> None:
    """Write ``data`` to ``path`` whole or not at all."""
    with replacing(path) as temp:
        temp.write_bytes(data)
