"""MkDocs hook: vehicle provenance tables generated from the bundled vehicle files.

A page line ``<!-- vehicle-provenance: KEY -->`` is replaced by the table of every number
of ``src/auvftc/vehicle/library/KEY.yaml`` with its value, tag (published, derived,
reconstructed, placeholder), source and note, and the list of the file's sources, so the
documentation cannot drift from the data the simulator reads.
"""

from __future__ import annotations

import re
from pathlib import Path

import yaml

LIBRARY = Path(__file__).resolve().parent.parent / "src" / "auvftc" / "vehicle" / "library"
MARKER = re.compile(r"<!--\s*vehicle-provenance:\s*([A-Za-z0-9_]+)\s*-->")


def _items(node, path=""):
    if isinstance(node, dict):
        if "value" in node and "tag" in node:
            yield path, node
            return
        for k, v in node.items():
            if k in ("key", "name", "description", "sources", "dofs"):
                continue
            yield from _items(v, f"{path}.{k}" if path else str(k))


def _cell(text) -> str:
    return " ".join(str(text).split()).replace("|", "\\|")


def _value(v) -> str:
    if isinstance(v, list) and v and isinstance(v[0], list):
        return "<br>".join("[" + ", ".join(f"{x:g}" if isinstance(x, (int, float)) else str(x) for x in row) + "]" for row in v)
    if isinstance(v, list):
        return "[" + ", ".join(f"{x:g}" if isinstance(x, (int, float)) else str(x) for x in v) + "]"
    return f"{v:g}" if isinstance(v, (int, float)) else str(v)


def provenance_markdown(key: str) -> str:
    data = yaml.safe_load((LIBRARY / f"{key}.yaml").read_text(encoding="utf-8"))
    lines = [
        f"**{_cell(data['name'])}** — active DOFs "
        + ", ".join(("x", "y", "z", "φ", "θ", "ψ")[i] for i in data["dofs"]) + ".",
        "",
        _cell(data.get("description", "")),
        "",
        "| quantity | value | tag | source | note |",
        "|---|---|---|---|---|",
    ]
    for path, item in _items(data):
        lines.append(f"| `{path}` | {_value(item['value'])} | {item['tag']} | {item.get('source', '')} | {_cell(item.get('note', ''))} |")
    lines += ["", "Sources named in the file:", ""]
    lines += [f"- **{k}**: {_cell(v)}" for k, v in data.get("sources", {}).items()]
    return "\n".join(lines) + "\n"


def on_page_markdown(markdown: str, page, config, files) -> str:
    return MARKER.sub(lambda m: provenance_markdown(m.group(1)), markdown)
