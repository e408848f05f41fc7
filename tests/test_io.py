"""Result files: atomic, ordinary modes; numeric tables with clear errors."""

import os
import stat

import numpy as np
import pytest

from mjtire.io import read_numeric_columns, write_json_atomic, write_text_atomic


def test_atomic_write_replaces_whole_files_with_the_umask_mode(tmp_path):
    p = tmp_path / "sub" / "a.txt"
    write_text_atomic(p, "one\n")
    write_text_atomic(p, "two\n")
    assert p.read_text() == "two\n"
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(p.stat().st_mode) == 0o666 & ~mask
    assert [f.name for f in p.parent.iterdir()] == ["a.txt"]  # no temporary left behind


def test_failed_write_keeps_the_old_file(tmp_path):
    p = tmp_path / "s.json"
    write_json_atomic(p, {"a": 1})
    with pytest.raises(TypeError):
        write_json_atomic(p, {"a": object()})
    assert p.read_text().strip().startswith("{") and '"a": 1' in p.read_text()
    assert len(list(tmp_path.iterdir())) == 1


def test_numeric_table_with_header_and_comments(tmp_path):
    p = tmp_path / "t.csv"
    p.write_text("# measured\nq,C\n1e3, 2e-20\n2e3 3e-21  # tail\n")
    assert np.allclose(read_numeric_columns(p, 2, "table"), [[1e3, 2e-20], [2e3, 3e-21]])


@pytest.mark.parametrize("text, fragment", [("1,2\n3,x\n", ":2:"), ("a,b\nc,d\n", ":2:"), ("# only\n", "no data")])
def test_numeric_table_errors_name_the_line(tmp_path, text, fragment):
    p = tmp_path / "t.csv"
    p.write_text(text)
    with pytest.raises(ValueError, match=fragment):
        read_numeric_columns(p, 2, "table")
