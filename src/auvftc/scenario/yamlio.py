"""YAML reading that remembers where every key is, so errors can name the file line.

Scenario, campaign and vehicle files are read with PyYAML's safe loader (no code is
ever executed) after a pass over the parser's event stream that bounds what a file
may cost before anything is built: its size (`MAX_BYTES`), its nesting depth
(`MAX_DEPTH`) and the number of nodes once every alias is expanded (`MAX_NODES`, which
stops "billion laughs" alias bombs and huge inline lists). Duplicate keys in a mapping
are rejected with both line numbers, and keys must be plain scalars.
"""

from __future__ import annotations

import re
from typing import Any

import yaml

__all__ = ["load_yaml_with_lines", "ScenarioError", "format_path", "line_of", "set_path", "MAX_BYTES", "MAX_DEPTH", "MAX_NODES"]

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


MAX_BYTES = 1 << 20  # a scenario or campaign file is a few kB; 1 MiB is far beyond any real one
MAX_DEPTH = 32  # nesting of mappings and lists (real files nest at most about 6 deep)
MAX_NODES = 100_000  # scalars + collections after expanding every alias


def _check_cost(text: str, file: str | None) -> None:
    """Reject a document that is too large, too deep or expands to too many nodes.

    Walks the parser's flat event stream (no recursion, nothing constructed): the
    depth is the number of open collections; an alias counts the expanded node count
    of its anchor, so the total is what constructing and walking the document costs.
    """
    n_bytes = len(text.encode("utf-8", "surrogatepass"))
    if n_bytes > MAX_BYTES:
        raise ScenarioError(f"file is {n_bytes} bytes, above the limit of {MAX_BYTES} bytes for a YAML input", file=file)
    sizes: dict[str, int] = {}  # anchor -> expanded node count
    # open collections: [anchor, node count so far, is a mapping, next scalar is a key, key path element]
    stack: list[list] = []
    total = 0

    def where() -> Path_:  # the key path being read (its first levels: enough to find it)
        return tuple(e[4] for e in stack if e[4] is not None)[:4]

    try:
        for ev in yaml.parse(text, Loader=_SAFE_LOADER):
            if isinstance(ev, yaml.CollectionEndEvent):
                anchor, n = stack.pop()[:2]
            elif isinstance(ev, (yaml.CollectionStartEvent, yaml.ScalarEvent, yaml.AliasEvent)):
                parent = stack[-1] if stack else None
                if parent is not None and not parent[2]:  # an item of a list: its index
                    parent[4] = 0 if parent[4] is None else parent[4] + 1
                if isinstance(ev, yaml.CollectionStartEvent):
                    if len(stack) >= MAX_DEPTH:
                        raise ScenarioError(f"nesting deeper than {MAX_DEPTH} levels", file=file, path=where(), line=ev.start_mark.line + 1)
                    stack.append([ev.anchor, 1, isinstance(ev, yaml.MappingStartEvent), True, None])
                    total += 1
                    continue
                if isinstance(ev, yaml.ScalarEvent):
                    anchor, n = ev.anchor, 1
                    total += 1
                    if parent is not None and parent[2] and parent[3]:
                        parent[4] = ev.value
                else:
                    anchor, n = None, sizes.get(ev.anchor, 1)
                    total += n
            else:
                continue
            # a node is complete: count it into its parent; in a mapping, keys and values alternate
            if anchor is not None:
                sizes[anchor] = n
            if stack:
                top = stack[-1]
                top[1] += n
                if top[2]:
                    top[3] = not top[3]
            if total > MAX_NODES:
                raise ScenarioError(
                    f"the document expands to more than {MAX_NODES} values (aliases counted as often as they are used)",
                    file=file, path=where(), line=ev.start_mark.line + 1,
                )
    except yaml.YAMLError as exc:
        raise _yaml_error(exc, file, where()) from None


def _yaml_error(exc: yaml.YAMLError, file: str | None, path: Path_ = (), lines: dict | None = None) -> ScenarioError:
    """One line for a YAML error: the line, the key being read (`path`, or the deepest key of
    that line in `lines`) and the problem."""
    mark = getattr(exc, "problem_mark", None)
    line = mark.line + 1 if mark is not None else None
    problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
    if lines and line is not None:
        at = [p for p, ln in lines.items() if ln == line]
        path = max(at, key=len) if at else path
    return ScenarioError(f"invalid YAML: {problem}", file=file, path=path, line=line)


def load_yaml_with_lines(text: str, file: str | None = None) -> tuple[Any, dict[Path_, int]]:
    """Parse YAML safely (no code execution) and map every key path to its 1-based line.

    Raises `ScenarioError` for invalid YAML, a document over the size, depth or
    expanded-size limits, a duplicate key (naming both lines) or a non-scalar key.
    """
    _check_cost(text, file)
    try:
        node = yaml.compose(text, Loader=_SAFE_LOADER)
    except yaml.YAMLError as exc:
        raise _yaml_error(exc, file) from None
    lines: dict[Path_, int] = {}

    def walk(n, path: Path_):
        if n is None:
            return
        lines[path] = n.start_mark.line + 1
        if isinstance(n, yaml.MappingNode):
            first: dict[Any, int] = {}
            for k, v in n.value:
                line = k.start_mark.line + 1
                if not isinstance(k, yaml.ScalarNode):
                    raise ScenarioError("a key must be a plain name, not a list or mapping", file=file, path=path, line=line)
                key = k.value
                if key == "<<":
                    raise ScenarioError("merge keys (<<) are not supported; write the keys out", file=file, path=path, line=line)
                if key in first:
                    raise ScenarioError(
                        f"duplicate key {key!r} (first at line {first[key]}, again at line {line})",
                        file=file, path=path + (key,), line=line,
                    )
                first[key] = line
                lines[path + (key,)] = line
                walk(v, path + (key,))
                lines[path + (key,)] = line  # keep the key's own line for the mapping entry
        elif isinstance(n, yaml.SequenceNode):
            for i, v in enumerate(n.value):
                walk(v, path + (i,))

    walk(node, ())
    try:
        data = yaml.load(text, Loader=_SAFE_LOADER)
    except yaml.YAMLError as exc:  # e.g. a tag the safe loader does not construct (!!python/...)
        raise _yaml_error(exc, file, lines=lines) from None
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
