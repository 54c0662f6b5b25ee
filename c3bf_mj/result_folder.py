"""A run's results folder ``out_dir/<name>/``: it appears whole, or not at all.

Files go to a hidden staging folder ``.<name>-<pid>-XXXXXXXX/`` beside it while the
run goes (the recording grows there). ``commit`` writes ``trace.npz``,
``summary.json`` and ``scenario.yaml`` (each to a temporary name, then
``os.replace``) and swaps the staging folder into place; ``discard`` removes it.
Both hold SIGINT, SIGTERM and SIGHUP until they are done, so a second Ctrl-C
cannot leave a truncated file or a staging folder behind. A staging folder whose
process is gone (SIGKILL, a power cut) is removed by the next run of that name.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import tempfile
from pathlib import Path
from typing import IO, Callable

from c3bf_mj.errors import C3BFError
from c3bf_mj.signals import deferred


class ResultFolder:
    """``out_dir/<name>/`` written through a hidden staging folder ``path``: old and new
    files of one name never mix, and a crash leaves the old folder."""

    def __init__(self, out_dir: Path, name: str):
        self.final = Path(out_dir) / name
        try:
            self.final.parent.mkdir(parents=True, exist_ok=True)
            remove_stale(self.final.parent, name)
            self.path = Path(tempfile.mkdtemp(prefix=f".{name}-{os.getpid()}-", dir=self.final.parent))
        except OSError as exc:
            raise C3BFError(f"cannot write results to {out_dir}: {exc.strerror or exc}") from None

    def commit(self, result) -> Path:
        """Write ``result`` (a runner.RunResult) and swap the folder into place; returns its path."""
        with deferred():
            write_atomic(self.path / "trace.npz", result.trace.save)
            write_atomic(self.path / "summary.json", _text(json.dumps(result.summary, indent=2) + "\n"))
            write_atomic(self.path / "scenario.yaml", _text(scenario_yaml(result.scenario)))
            if self.final.exists():
                old = self.final.with_name(f".{self.final.name}-old-{os.getpid()}")
                _rmtree(old)
                self.final.rename(old)
                self.path.rename(self.final)
                _rmtree(old)
            else:
                self.path.rename(self.final)
        return self.final

    def discard(self) -> None:
        with deferred():
            _rmtree(self.path)


def writable_folder(folder: Path) -> Path:
    """``folder``, made if missing, after checking a file can be written in it; C3BFError if not
    (so a command fails before its runs, not after)."""
    from c3bf_mj.errors import C3BFError

    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        tempfile.NamedTemporaryFile(dir=folder).close()
    except OSError as exc:
        raise C3BFError(f"cannot write results to {folder}: {exc.strerror or exc}") from None
    return folder


def write_atomic(path: Path, write: Callable[[IO[bytes]], None]) -> None:
    """``write(file)`` into a temporary file beside ``path``, then rename it to ``path``:
    ``path`` is the old file or the whole new one, never a part."""
    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "wb") as fh:
        write(fh)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def _text(s: str) -> Callable[[IO[bytes]], None]:
    return lambda fh: fh.write(s.encode())


def remove_stale(parent: Path, name: str) -> list[Path]:
    """Remove the hidden folders of ``name`` under ``parent`` that no live process
    owns (staging ``.<name>-<pid>-XXXXXXXX``, ``.<name>-old-<pid>``, and the pid-less
    ``.<name>-XXXXXXXX`` of earlier versions); returns what was removed."""
    n = re.escape(name)
    owned = re.compile(rf"\.{n}-(?:old-)?(\d+)(?:-[a-z0-9_]+)?")
    legacy = re.compile(rf"\.{n}-[a-z0-9_]{{8}}")
    gone = []
    for p in parent.glob(f".{name}-*"):
        m = owned.fullmatch(p.name)
        if (m is not None and not _alive(int(m.group(1)))) or (m is None and legacy.fullmatch(p.name)):
            _rmtree(p)
            gone.append(p)
    return gone


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    except (OverflowError, ValueError):  # not a pid at all
        return False
    return True


def scenario_yaml(scn) -> str:
    """The validated scenario, every default filled in, as YAML."""
    import yaml

    return yaml.safe_dump(scn.model_dump(mode="json"), sort_keys=False)


def _rmtree(path: Path) -> None:
    shutil.rmtree(path, ignore_errors=True)
