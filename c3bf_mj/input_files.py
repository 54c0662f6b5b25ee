"""Reading the user's input files (scenarios, sweeps) without crashing or blocking.

- only regular files are opened (checked with ``os.stat`` first, so a FIFO or a
  device such as ``/dev/zero`` is refused, never read), at most
  :data:`MAX_BYTES` of them;
- the text must be UTF-8 (a leading byte-order mark is accepted) without NUL
  bytes: binary files are refused;
- YAML is read with :class:`StrictLoader`: PyYAML's safe loader, except that
  ``1e3`` is a number (YAML 1.2, where the 1.1 resolver reads a string) and a
  key written twice in one mapping is an error naming the key and its lines.

Every failure is a :class:`ScenarioError` whose message starts with the path.
"""

from __future__ import annotations

import os
import re
import stat
from pathlib import Path

import yaml

from c3bf_mj.errors import ScenarioError

#: the largest input file read (bytes); scenario and sweep files are a few kB
MAX_BYTES = 1_000_000


def read_text(path: str | Path) -> str:
    """The text of the regular file ``path``; ScenarioError for anything else."""
    path = Path(path)
    try:
        st = os.stat(path)
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read: {exc.strerror or exc}") from None
    if not stat.S_ISREG(st.st_mode):
        raise ScenarioError(f"{path}: cannot read: {_kind(st.st_mode)}, not a regular file")
    if st.st_size > MAX_BYTES:
        raise ScenarioError(f"{path}: cannot read: {st.st_size} bytes is more than the cap of {MAX_BYTES} bytes")
    try:
        # O_NONBLOCK: should the path have become a FIFO since the stat, opening it does not wait
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        with os.fdopen(fd, "rb") as fh:
            if not stat.S_ISREG(os.fstat(fh.fileno()).st_mode):
                raise ScenarioError(f"{path}: cannot read: not a regular file")
            data = fh.read(MAX_BYTES + 1)
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read: {exc.strerror or exc}") from None
    if len(data) > MAX_BYTES:
        raise ScenarioError(f"{path}: cannot read: more than the cap of {MAX_BYTES} bytes")
    return decode(data, path)


def decode(data: bytes, path: str | Path) -> str:
    """UTF-8 text (a leading BOM dropped); ScenarioError for binary or other encodings."""
    nul = data.find(b"\0")
    if nul >= 0:
        raise ScenarioError(f"{path}: a binary file (NUL byte at offset {nul}), not YAML text")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ScenarioError(
            f"{path}: not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start}); save the file as UTF-8"
        ) from None


def _kind(mode: int) -> str:
    for test, name in ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "a special file"


class StrictLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` with YAML 1.2 floats (``1e3``, ``-2E-4``) and no duplicate keys."""

    def construct_mapping(self, node, deep=False):
        first: dict = {}
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue
            key = self.construct_object(key_node, deep=True)
            try:
                seen = key in first
            except TypeError:  # an unhashable key: the base class says so
                continue
            if seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key {key!r} (first written at line {first[key] + 1})", key_node.start_mark)
            first[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep)


_FLOAT = re.compile(
    r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?[0-9][0-9_]*[eE][-+]?[0-9]+
    |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
    |[-+]?[0-9][0-9_]*(?::[0-5]?[0-9])+\.[0-9_]*
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$""",
    re.X,
)
StrictLoader.yaml_implicit_resolvers = {
    first: [(tag, _FLOAT if tag == "tag:yaml.org,2002:float" else regexp) for tag, regexp in resolvers]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}


def load_yaml(path: str | Path):
    """The YAML document in ``path`` (read with :func:`read_text`); ScenarioError with line and column."""
    text = read_text(path)
    try:
        return yaml.load(text, Loader=StrictLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ScenarioError(f"{path}: not valid YAML{where}: {getattr(exc, 'problem', None) or exc}") from None
    except RecursionError:
        raise ScenarioError(f"{path}: not valid YAML: nested too deeply") from None
