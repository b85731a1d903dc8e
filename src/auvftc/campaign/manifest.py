"""The manifest of a campaign folder: what produced its rows, and which batches are stored intact.

``manifest.json`` (written atomically when the folder is started) holds the
*determinants* of the rows — the resolved spec (every field but the description),
each method's resolved scenario data, the SHA-256 of every file read to make them
(base and method scenarios, vehicle files, tables), the package version and the batch
size — and their *fingerprint*, the SHA-256 of their canonical JSON. ``--resume``
recomputes the determinants and refuses any difference, naming what changed.

``batches.jsonl`` is the journal of stored batches, one JSON line appended (and
flushed to disk) after each batch file has been renamed into place: batch number,
run indices, row count, and the size and SHA-256 of the Parquet file and of each
time-series file. A batch counts as done only if its line is complete and its files
still have that size and checksum; a missing, truncated or corrupt batch (or one
stored without its line, e.g. killed between the two) is recomputed on resume.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..storage import atomic_write, sha256_file

__all__ = ["FORMAT", "determinants", "fingerprint", "describe_changes", "Manifest", "ManifestError"]

FORMAT = "auvftc-campaign-1"
MANIFEST = "manifest.json"
JOURNAL = "batches.jsonl"


class ManifestError(ValueError):
    """The folder's manifest is missing, unreadable or describes another campaign."""


def _version() -> str:
    from .. import __version__

    return __version__


def determinants(camp, batch_size: int) -> dict[str, Any]:
    """Everything that determines the rows of `camp` run in batches of `batch_size` (JSON-able)."""
    spec = camp.spec.model_dump(mode="json", exclude={"description"})
    spec["batch_size"] = int(batch_size)
    own = str(Path(camp.file).resolve())
    return {
        "spec": spec,
        "scenarios": json.loads(json.dumps(camp.method_data, default=str)),
        "files": {p: hashlib.sha256(t.encode("utf-8")).hexdigest() for p, t in sorted(camp.sources.items()) if p != own},
        "package_version": _version(),
    }


def fingerprint(det: dict) -> str:
    return hashlib.sha256(json.dumps(det, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def _short(v) -> str:
    s = json.dumps(v, sort_keys=True) if not isinstance(v, str) else repr(v)
    return s if len(s) <= 60 else s[:57] + "..."


def _diff(a, b, path: str, out: list[str]) -> None:
    if isinstance(a, dict) and isinstance(b, dict):
        for k in list(a) + [k for k in b if k not in a]:
            p = f"{path}.{k}" if path else str(k)
            if k not in b:
                out.append(f"{p} (removed; was {_short(a[k])})")
            elif k not in a:
                out.append(f"{p} (added: {_short(b[k])})")
            else:
                _diff(a[k], b[k], p, out)
    elif a != b:
        out.append(f"{path} ({_short(a)} → {_short(b)})")


def describe_changes(old: dict, new: dict) -> list[str]:
    """Human-readable differences between two determinants, most specific key first."""
    out: list[str] = []
    _diff(old.get("spec", {}), new.get("spec", {}), "", out)
    for label in dict.fromkeys(list(old.get("scenarios", {})) + list(new.get("scenarios", {}))):
        a, b = old.get("scenarios", {}).get(label), new.get("scenarios", {}).get(label)
        if a is not None and b is not None and a != b:
            sub: list[str] = []
            _diff(a, b, "", sub)
            out += [f"method {label!r} scenario: {s}" for s in sub if not s.startswith(("seed ", "name "))] or [f"method {label!r} scenario"]
    fo, fn = old.get("files", {}), new.get("files", {})
    for p in dict.fromkeys(list(fo) + list(fn)):
        if fo.get(p) != fn.get(p):
            out.append(f"file {p} ({'content changed' if p in fo and p in fn else 'added' if p in fn else 'no longer used'})")
    if old.get("package_version") != new.get("package_version"):
        out.append(f"package version ({old.get('package_version')} → {new.get('package_version')})")
    return out


@dataclass
class Manifest:
    """The manifest of one campaign folder (see the module docstring)."""

    out: Path
    data: dict

    @property
    def fingerprint(self) -> str:
        return self.data["fingerprint"]

    @classmethod
    def create(cls, out: Path, det: dict, *, name: str, n_runs: int, methods: list[str]) -> "Manifest":
        """Start the folder: write manifest.json atomically and an empty journal."""
        out = Path(out)
        data = {"format": FORMAT, "name": name, "fingerprint": fingerprint(det), "n_runs": int(n_runs),
                "methods": list(methods), "determinants": det}
        atomic_write(out / JOURNAL, b"")
        atomic_write(out / MANIFEST, json.dumps(data, indent=1, sort_keys=True) + "\n")
        return cls(out, data)

    @classmethod
    def open(cls, out: Path) -> "Manifest":
        path = Path(out) / MANIFEST
        try:
            data = json.loads(path.read_text())
            if not isinstance(data, dict) or data.get("format") != FORMAT or "fingerprint" not in data:
                raise ValueError("not a campaign manifest")
        except FileNotFoundError:
            raise ManifestError(f"{path}: missing, so the batches in {out} cannot be verified; start over with --force-new, or use another --out") from None
        except (OSError, ValueError) as exc:
            raise ManifestError(f"{path}: unreadable ({exc}); start over with --force-new, or use another --out") from None
        return cls(Path(out), data)

    def check_same(self, det: dict) -> None:
        """Raise `ManifestError` naming every difference if `det` is not what started the folder."""
        if fingerprint(det) == self.fingerprint:
            return
        changes = describe_changes(self.data.get("determinants", {}), det) or ["the fingerprint"]
        raise ManifestError(
            f"--resume: {self.out} was started by a different campaign; changed: {'; '.join(changes)}. "
            "Resume with the original spec, start over in this folder with --force-new, or use another --out"
        )

    # ---- the journal of stored batches

    def records(self) -> dict[int, dict]:
        """Complete journal lines by batch number (a half-written last line is ignored)."""
        out: dict[int, dict] = {}
        try:
            text = (self.out / JOURNAL).read_text()
        except FileNotFoundError:
            return out
        for line in text.splitlines(keepends=True):
            if not line.endswith("\n"):
                break
            try:
                rec = json.loads(line)
                out[int(rec["batch"])] = rec
            except (ValueError, KeyError, TypeError):
                continue
        return out

    def append(self, record: dict) -> None:
        with open(self.out / JOURNAL, "a", encoding="utf-8") as fh:
            fh.write(json.dumps(record, sort_keys=True) + "\n")
            fh.flush()
            os.fsync(fh.fileno())

    def verify(self, plan, n_methods: int, timeseries: bool) -> tuple[set[int], list[tuple[int, str]]]:
        """(batches stored intact, [(batch, what is wrong)] for those to recompute)."""
        recs = self.records()
        done: set[int] = set()
        damaged: list[tuple[int, str]] = []
        for b, idx in enumerate(plan):
            rel = batch_file(b)
            f = self.out / rel
            rec = recs.get(b)
            if rec is None:
                if f.exists():
                    damaged.append((b, f"{rel} has no checksum in the manifest (interrupted while storing)"))
                continue
            problem = _check_file(self.out, rec["file"], rec["bytes"], rec["sha256"])
            if problem is None and (rec.get("runs") != list(idx) or rec.get("rows") != len(idx) * n_methods):
                problem = f"{rel}: the manifest's runs or row count do not match the batch plan"
            if problem is None and timeseries:
                for ts in rec.get("timeseries", {}).values():
                    problem = _check_file(self.out, ts["file"], ts["bytes"], ts["sha256"])
                    if problem:
                        break
                if problem is None and len(rec.get("timeseries", {})) != n_methods:
                    problem = f"{rel}: time series missing from the manifest"
            if problem:
                damaged.append((b, problem))
            else:
                done.add(b)
        return done, damaged


def batch_file(b: int) -> str:
    return f"batches/batch-{b:05d}.parquet"


def file_record(out: Path, rel: str) -> dict:
    p = Path(out) / rel
    return {"file": rel, "bytes": p.stat().st_size, "sha256": sha256_file(p)}


def _check_file(out: Path, rel: str, n_bytes: int, sha: str) -> str | None:
    p = Path(out) / rel
    if not p.is_file():
        return f"{rel} is missing"
    size = p.stat().st_size
    if size != n_bytes:
        return f"{rel} is truncated or overwritten ({size} bytes, {n_bytes} recorded)"
    if sha256_file(p) != sha:
        return f"{rel} is corrupt (its checksum differs from the manifest's)"
    return None
