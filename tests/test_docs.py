"""The documentation: every tutorial's code blocks run, and the site builds in strict mode."""

import importlib.util
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TUTORIALS = sorted(p for p in (ROOT / "docs" / "tutorials").glob("*.md") if p.name != "index.md")
FENCE = re.compile(r"(?P<skip><!-- not-executed -->\s*\n)?```(?P<lang>[a-z]*)[^\n]*\n(?P<body>.*?)\n```", re.S)


def code_blocks(text: str) -> list[tuple[str, str]]:
    """(language, code) of every fenced block not marked ``<!-- not-executed -->``."""
    return [(m["lang"], m["body"]) for m in FENCE.finditer(text) if not m["skip"] and m["lang"] in ("python", "bash")]


def as_script(blocks) -> str:
    """One Python script: python blocks as they are, each `auvftc ...` shell line as a checked subprocess."""
    out = ["import subprocess, sys", "def _sh(cmd):",
           "    print('$', cmd, flush=True)",
           "    subprocess.run(cmd.replace('auvftc ', shlex_quote(sys.executable) + ' -m auvftc.cli ', 1), shell=True, check=True)",
           "from shlex import quote as shlex_quote"]
    for lang, body in blocks:
        if lang == "python":
            out.append(body)
            continue
        for line in body.splitlines():
            line = line.split(" #")[0].strip()
            if line:
                assert line.startswith("auvftc "), f"shell blocks of the tutorials may only run auvftc: {line!r}"
                out.append(f"_sh({line!r})")
    return "\n".join(out) + "\n"


def test_fence_parser_sees_blocks_and_skips_marked_ones():
    text = "a\n```python\nx = 1\n```\n<!-- not-executed -->\n```bash\nrm -rf /\n```\n```bash\nauvftc list scenarios\n```\n"
    assert code_blocks(text) == [("python", "x = 1"), ("bash", "auvftc list scenarios")]


@pytest.mark.parametrize("page", TUTORIALS, ids=[p.stem for p in TUTORIALS])
def test_tutorial_code_runs(page, tmp_path):
    blocks = code_blocks(page.read_text(encoding="utf-8"))
    assert blocks, f"{page.name}: no code blocks"
    (tmp_path / "tutorial_body.py").write_text(as_script(blocks), encoding="utf-8")
    # the launcher guards the body: worker processes started by "spawn" (Dask's nanny) re-import
    # the main module, and must not re-run the tutorial
    script = tmp_path / "tutorial.py"
    script.write_text('if __name__ == "__main__":\n'
                      '    exec(compile(open("tutorial_body.py", encoding="utf-8").read(), "tutorial_body.py", "exec"),'
                      ' {"__name__": "__main__"})\n', encoding="utf-8")
    env = {**__import__("os").environ, "MPLBACKEND": "Agg", "PYTHONPATH": str(ROOT / "src")}
    proc = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, env=env, timeout=900)
    assert proc.returncode == 0, f"{page.name} failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"


@pytest.mark.skipif(importlib.util.find_spec("mkdocs") is None, reason="mkdocs not installed (pip install -e '.[docs]')")
def test_mkdocs_strict_build(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--quiet", "--site-dir", str(tmp_path / "site")],
                          cwd=ROOT, capture_output=True, text=True, timeout=600,
                          env={**__import__("os").environ, "NO_MKDOCS_2_WARNING": "1", "PYTHONPATH": str(ROOT / "src")})
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    site = tmp_path / "site"
    html = (site / "vehicles" / "torpedo_70kg" / "index.html").read_text(encoding="utf-8")
    assert "rigid_body.mass" in html and "reconstructed" in html  # the provenance table was generated
    assert "--runs" in (site / "cli" / "index.html").read_text(encoding="utf-8")  # the CLI reference was generated
