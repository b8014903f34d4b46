"""Outputs are written whole or not at all, with the usual file permissions."""

import os
import stat

import pytest

from MTMWorkbench.core.atomic import atomic_write


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    path = tmp_path / "out.txt"
    path.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic_write(path) as handle:
            handle.write("new, half")
            raise RuntimeError("disk full")
    assert path.read_text() == "old"
    assert os.listdir(tmp_path) == ["out.txt"]


def test_outputs_get_the_umask_permissions_not_private_ones(tmp_path):
    old = os.umask(0o022)
    try:
        with atomic_write(tmp_path / "out.txt") as handle:
            handle.write("x")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "out.txt").stat().st_mode) == 0o644


def test_a_writer_that_takes_a_file_name_gets_the_same_guarantees(tmp_path):
    from MTMWorkbench.core.atomic import atomic_path

    target = tmp_path / "torso.step"
    old = os.umask(0o022)
    try:
        with atomic_path(target) as name:
            assert name.endswith("torso.step") and os.path.dirname(name) == str(tmp_path)
            with open(name, "w") as handle:  # as OCC's exportStep writes its file itself
                handle.write("ISO-10303-21;")
        with pytest.raises(RuntimeError):
            with atomic_path(target) as name:
                open(name, "w").close()
                raise RuntimeError("export failed")
    finally:
        os.umask(old)
    assert target.read_text() == "ISO-10303-21;" and os.listdir(tmp_path) == ["torso.step"]
    assert stat.S_IMODE(target.stat().st_mode) == 0o644
