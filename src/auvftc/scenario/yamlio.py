"""YAML reading that remembers where every key is, so errors can name the file line."""

from __future__ import annotations

import re
from typing import Any

import yaml

__all__ = ["load_yaml_with_lines", "ScenarioError", "format_path", "line_of", "set_path"]

Path_ = tuple[str | int, ...]


class ScenarioError(ValueError):
    """A scenario (or campaign) file is malformed: names the file, line and key."""

    def __init__(self, message: str, *, file: str | None = None, path: Path_ | str = (), line: int | None = None):
        self.file, self.line, self.message = file, line, message
        self.path = path if isinstance(path, str) else format_path(path)
        where = file or "<scenario>"
        if line is not None:
            where += f":{line}"
        super().__init__(f"{where}: {self.path + ': ' if self.path else ''}{message}")


def format_path(path: Path_) -> str:
    out = ""
    for p in path:
        if isinstance(p, int):
            out += f"[{p}]"
        else:
            out += ("." if out else "") + str(p)
    return out


_PATH_RE = re.compile(r"([A-Za-z_][A-Za-z_0-9]*|\[\d+\])")


def parse_path(text: str) -> Path_:
    out: list[str | int] = []
    for tok in _PATH_RE.findall(text):
        out.append(int(tok[1:-1]) if tok.startswith("[") else tok)
    return tuple(out)


# libyaml's safe loader when PyYAML was built with it (the same documents, ~10x faster)
_SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def load_yaml_with_lines(text: str, file: str | None = None) -> tuple[Any, dict[Path_, int]]:
    """Parse YAML safely (no code execution) and map every key path to its 1-based line."""
    try:
        node = yaml.compose(text, Loader=_SAFE_LOADER)
        data = yaml.load(text, Loader=_SAFE_LOADER)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ScenarioError(f"invalid YAML: {problem}", file=file, line=line) from None
    lines: dict[Path_, int] = {}

    def walk(n, path: Path_):
        if n is None:
            return
        lines[path] = n.start_mark.line + 1
        if isinstance(n, yaml.MappingNode):
            for k, v in n.value:
                key = k.value
                lines[path + (key,)] = k.start_mark.line + 1
                walk_child(v, path + (key,))
        elif isinstance(n, yaml.SequenceNode):
            for i, v in enumerate(n.value):
                walk(v, path + (i,))

    def walk_child(v, path):
        line = lines[path]
        walk(v, path)
        lines[path] = line  # keep the key's own line for the mapping entry

    walk(node, ())
    return data, lines


def line_of(lines: dict[Path_, int], path: Path_) -> int | None:
    """Line of the longest prefix of `path` that exists in the file."""
    for k in range(len(path), -1, -1):
        if path[:k] in lines:
            return lines[path[:k]]
    return None


def set_path(data: dict, path: tuple, value) -> None:
    """Set data[path] in a nested dict/list structure; every step but the last must exist."""
    cur = data
    for i, p in enumerate(path[:-1]):
        try:
            cur = cur[p]
        except (KeyError, IndexError, TypeError):
            raise KeyError(format_path(path[: i + 1])) from None
    last = path[-1]
    if isinstance(cur, list):
        if not isinstance(last, int) or not -len(cur) <= last < len(cur):
            raise KeyError(format_path(path))
    elif not isinstance(cur, dict):
        raise KeyError(format_path(path))
    cur[last] = value
