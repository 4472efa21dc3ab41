"""Atomic writes: whole files or nothing, with ordinary permissions."""

import os

import pytest

from prlearn.files import FILE_MODE, atomic_write_text, atomic_writer


def test_atomic_writes_get_the_permissions_open_would_give(tmp_path):
    atomic_write_text(tmp_path / "shared.txt", "hello")
    mask = os.umask(0)
    os.umask(mask)
    assert (tmp_path / "shared.txt").stat().st_mode & 0o777 == FILE_MODE == 0o666 & ~mask


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    target = tmp_path / "report.json"
    target.write_text("old")
    with pytest.raises(RuntimeError), atomic_writer(target, "w") as f:
        f.write("half")
        raise RuntimeError("interrupted")
    assert target.read_text() == "old" and list(tmp_path.iterdir()) == [target]
