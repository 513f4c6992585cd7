"""Outputs are written as a shell redirect would, but never half-written (DESIGN.md, Additions:
writing outputs). Regular files atomically with the old mode or the umask's; devices, FIFOs and
symlinks written through; nothing created when a command fails."""

from __future__ import annotations

import os
import stat
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from rapidgen.errors import UserError
from rapidgen.fileio import (
    atomic_write_files,
    atomic_write_text,
    check_output_dir,
    check_output_file,
    read_text_file,
    staging_dir,
)

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "own_path"
IS_ROOT = hasattr(os, "geteuid") and os.geteuid() == 0

def _fifo_reader(fifo: Path) -> tuple[threading.Thread, list[bytes]]:
    """Make the FIFO ``fifo`` and start a thread that reads it to the end into the list."""
    os.mkfifo(fifo)
    got: list[bytes] = []

    def reader() -> None:
        with open(fifo, "rb") as fh:
            got.append(fh.read())

    t = threading.Thread(target=reader)
    t.start()
    return t, got


def _mode(p: Path) -> int:
    return stat.S_IMODE(os.stat(p).st_mode)


@pytest.mark.parametrize("mask", [0o022, 0o077, 0o002])
def test_new_file_honours_the_umask(tmp_path: Path, mask: int) -> None:
    old = os.umask(mask)
    try:
        atomic_write_text(tmp_path / "new.txt", "x")
    finally:
        os.umask(old)
    assert _mode(tmp_path / "new.txt") == 0o666 & ~mask


def test_existing_file_keeps_its_mode(tmp_path: Path) -> None:
    f = tmp_path / "kept.txt"
    f.write_text("old")
    os.chmod(f, 0o640)
    atomic_write_text(f, "new")
    assert f.read_text() == "new" and _mode(f) == 0o640


def test_symlink_is_followed_and_stays_a_link(tmp_path: Path) -> None:
    target = tmp_path / "real.txt"
    target.write_text("old")
    link = tmp_path / "link.txt"
    link.symlink_to(target)
    atomic_write_text(link, "new")
    assert link.is_symlink() and target.read_text() == "new"
    dangling = tmp_path / "dangling.txt"
    dangling.symlink_to(tmp_path / "made.txt")
    atomic_write_text(dangling, "made")
    assert dangling.is_symlink() and (tmp_path / "made.txt").read_text() == "made"


def test_dev_null_is_written_through_not_replaced() -> None:
    before = os.stat("/dev/null")
    atomic_write_text("/dev/null", "discarded")
    after = os.stat("/dev/null")
    assert stat.S_ISCHR(after.st_mode) and after.st_ino == before.st_ino


def test_fifo_is_written_through(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe"
    t, got = _fifo_reader(fifo)
    atomic_write_text(fifo, "through the pipe\n")
    t.join(10)
    assert got == [b"through the pipe\n"]
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)


def test_failed_group_write_leaves_nothing(tmp_path: Path) -> None:
    blocker = tmp_path / "afile"
    blocker.write_text("x")
    good = tmp_path / "good.txt"
    with pytest.raises(UserError):
        atomic_write_files({good: "a", blocker / "below" / "bad.txt": "b"})
    assert not good.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]


def test_staging_dir_creates_nothing_on_failure(tmp_path: Path) -> None:
    out = tmp_path / "new" / "deeper"
    with pytest.raises(RuntimeError), staging_dir(out) as tmp:
        (tmp / "a.txt").write_text("a")
        raise RuntimeError("the command failed")
    assert list(tmp_path.iterdir()) == []
    with staging_dir(out) as tmp:
        (tmp / "a.txt").write_text("a")
        (tmp / "sub").mkdir()
        (tmp / "sub" / "b.txt").write_text("b")
    assert (out / "a.txt").read_text() == "a" and (out / "sub" / "b.txt").read_text() == "b"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["new"]


def test_staging_dir_keeps_other_files_of_an_existing_dir(tmp_path: Path) -> None:
    (tmp_path / "mine.txt").write_text("mine")
    with pytest.raises(KeyboardInterrupt), staging_dir(tmp_path) as tmp:
        (tmp / "mine.txt").write_text("replaced?")
        raise KeyboardInterrupt
    assert (tmp_path / "mine.txt").read_text() == "mine"
    assert [p.name for p in tmp_path.iterdir()] == ["mine.txt"]


@pytest.mark.parametrize(("name", "words"), [
    ("", "name is empty"), ("adir", "is a directory"), ("afile/x.json", "is not a directory"),
    ("missing/x.json", "does not exist")])
def test_output_file_checks(tmp_path: Path, name: str, words: str) -> None:
    (tmp_path / "adir").mkdir()
    (tmp_path / "afile").write_text("x")
    target = str(tmp_path / name) if name else ""
    with pytest.raises(UserError, match=words):
        check_output_file(target)


@pytest.mark.skipif(IS_ROOT, reason="root writes into read-only directories")
def test_read_only_directory_is_refused_before_the_work(tmp_path: Path) -> None:
    ro = tmp_path / "ro"
    ro.mkdir()
    os.chmod(ro, 0o555)
    try:
        with pytest.raises(UserError, match="not writable"):
            check_output_file(ro / "model.json")
        with pytest.raises(UserError, match="permission denied"):
            check_output_dir(ro)
    finally:
        os.chmod(ro, 0o755)


def test_output_dir_checks(tmp_path: Path) -> None:
    (tmp_path / "afile").write_text("x")
    with pytest.raises(UserError, match="not a directory"):
        check_output_dir(tmp_path / "afile")
    with pytest.raises(UserError, match="is a file"):
        check_output_dir(tmp_path / "afile" / "sub")
    with pytest.raises(UserError, match="empty"):
        check_output_dir("")
    check_output_dir(tmp_path / "new" / "sub")
    assert not (tmp_path / "new").exists()


def test_read_text_file_words(tmp_path: Path) -> None:
    (tmp_path / "bom.mod").write_bytes(b"\xef\xbb\xbfMODULE M\nENDMODULE\n")
    assert read_text_file(tmp_path / "bom.mod").startswith("MODULE")
    (tmp_path / "bin").write_bytes(b"\x7fELF\x00\x01")
    with pytest.raises(UserError, match="binary file"):
        read_text_file(tmp_path / "bin")
    (tmp_path / "latin.mod").write_bytes(b"! caf\xe9\n")
    with pytest.raises(UserError, match="not UTF-8"):
        read_text_file(tmp_path / "latin.mod")
    assert read_text_file(tmp_path / "latin.mod", latin1_fallback=True) == "! caf\xe9\n"
    with pytest.raises(UserError, match="does not exist"):
        read_text_file(tmp_path / "nope")
    with pytest.raises(UserError, match="is a directory"):
        read_text_file(tmp_path)


def _rapidgen(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "rapidgen", *args], capture_output=True,
                          text=True, check=False, timeout=300)


def test_fit_to_dev_null_and_through_a_symlink_like_a_redirect(tmp_path: Path) -> None:
    args = ["fit", "--path", str(EXAMPLES / "side_panel.csv"), "--tool",
            str(EXAMPLES / "my_gun.tooldata"), "--samples", "100", "--force", "-q"]
    res = _rapidgen(*args, "-o", "/dev/null")
    assert res.returncode == 0, res.stderr
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)
    real = tmp_path / "models" / "side.json"
    real.parent.mkdir()
    real.write_text("old")
    os.chmod(real, 0o640)
    link = tmp_path / "side.json"
    link.symlink_to(real)
    res = _rapidgen(*args, "-o", str(link))
    assert res.returncode == 0, res.stderr
    assert link.is_symlink() and real.read_text().startswith("{") and _mode(real) == 0o640


def test_run_log_to_a_fifo_is_written_through(tmp_path: Path) -> None:
    fifo = tmp_path / "joints.csv"
    t, got = _fifo_reader(fifo)
    res = _rapidgen("run", str(EXAMPLES / "TacoPanel.mod"), "--log", str(fifo))
    t.join(60)
    assert res.returncode == 0, res.stderr
    assert got and got[0].startswith(b"t,j1,")
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)
