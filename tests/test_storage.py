"""Output folders: names from input files never leave the folder; checks create nothing; writes are atomic."""

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auvftc.storage import OutputError, atomic_write, check_out_folder, inside, safe_name


@settings(max_examples=300, deadline=None)
@given(st.text(max_size=200))
def test_any_name_becomes_one_component_inside_the_folder(name):
    s = safe_name(name)
    assert s and "/" not in s and "\\" not in s and "\0" not in s and ".." not in s
    assert not s.startswith((".", "-")) and len(s) <= 120
    p = inside(Path("/srv/out"), s + ".nc")
    assert p.parent == Path("/srv/out")


def test_inside_refuses_a_path_that_climbs_out(tmp_path):
    with pytest.raises(OutputError, match="outside the output folder"):
        inside(tmp_path / "out", "../x.nc")


def test_check_out_folder_creates_nothing(tmp_path):
    check_out_folder(tmp_path / "a" / "b" / "c")
    assert list(tmp_path.iterdir()) == []
    (tmp_path / "f").write_text("")
    with pytest.raises(OutputError, match="exists and is not a folder"):
        check_out_folder(tmp_path / "f")
    with pytest.raises(OutputError, match="is a file, not a folder"):
        check_out_folder(tmp_path / "f" / "sub")


def test_atomic_write_leaves_no_temporary_file(tmp_path):
    atomic_write(tmp_path / "x.json", "{}")
    atomic_write(tmp_path / "x.json", b"[1]")
    assert [p.name for p in tmp_path.iterdir()] == ["x.json"] and (tmp_path / "x.json").read_text() == "[1]"
