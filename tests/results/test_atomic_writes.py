"""Files are written whole or not at all (poromech._files): a write killed at any point
leaves the previous file under its name, never a corrupt one."""

import os
import random
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import poromech as pm
from poromech import _files

#: A writer that makes a 40 MB solution, writes it once as a reference, says so, then
#: writes it over and over onto the target until it is killed.
WRITER = """
import sys
import numpy as np
import poromech as pm

target, reference = sys.argv[1], sys.argv[2]
sol = pm.solve(pm.model("linear"), pm.Consolidation(-0.5), 1.0, np.linspace(0, 1, 500),
               method="finite-volume", cells=800)
sol.to_netcdf(reference)
print("writing", flush=True)
while True:
    sol.to_netcdf(target)
    print("wrote", flush=True)
"""
KILLS = 6
WAIT = 120  # seconds for the writer to solve and write its reference (about 2 s quiet)


def _small():
    return pm.solve(pm.model("linear"), pm.Consolidation(-0.2), 0.5, [0.0, 0.1, 0.5])


@pytest.mark.slow
def test_a_solution_write_killed_at_random_points_keeps_the_old_file_or_the_new(tmp_path):
    old = _small()
    target, reference = tmp_path / "run.nc", tmp_path / "reference.nc"
    rng = random.Random(20261225)
    outcomes = set()
    for _ in range(KILLS):
        old.to_netcdf(target)
        writer = subprocess.Popen(
            [sys.executable, "-c", WRITER, str(target), str(reference)],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        try:
            start = time.monotonic()
            line = writer.stdout.readline()  # blocks until the writer is writing
            assert line.strip() == "writing", (line, writer.stderr.read())
            assert time.monotonic() - start < WAIT, f"waited over {WAIT} s for the writer"
            time.sleep(rng.uniform(0.0, 2.5))  # about two writes' worth: any point of one
            writer.send_signal(signal.SIGKILL)
        finally:
            writer.kill()
            writer.wait(timeout=30)
        completed = writer.stdout.read().split().count("wrote")  # writes renamed onto it
        back = pm.read_netcdf(target)  # whole: the old solution or the new one
        if back.t.size == old.t.size:
            assert completed == 0 and back == old
            outcomes.add("old")
        else:
            assert back == pm.read_netcdf(reference)
            outcomes.add("new")
        others = {p.name for p in tmp_path.iterdir()} - {target.name, reference.name}
        assert all(_files.is_temporary(tmp_path / name) for name in others), others
        for name in others:  # a killed write's temporary: hidden, never the final name
            (tmp_path / name).unlink()
    assert outcomes, "no kill was checked"


def test_a_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path):
    path = tmp_path / "report.md"
    path.write_text("old", encoding="utf-8")

    class Fault(Exception):
        pass

    with pytest.raises(Fault):
        with _files.replacing(path) as temp:
            temp.write_text("half", encoding="utf-8")
            raise Fault
    assert path.read_text(encoding="utf-8") == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["report.md"]


def test_files_that_belong_together_are_renamed_only_when_all_are_whole(tmp_path):
    paths = [tmp_path / "a.md", tmp_path / "a.html", tmp_path / "a.toml"]
    for p in paths:
        p.write_text("old", encoding="utf-8")
    with pytest.raises(KeyboardInterrupt):
        with _files.replacing_all(paths) as temps:
            temps[0].write_text("new", encoding="utf-8")
            temps[1].write_text("new", encoding="utf-8")
            raise KeyboardInterrupt  # Ctrl-C between the second and the third
    assert [p.read_text(encoding="utf-8") for p in paths] == ["old"] * 3
    with _files.replacing_all(paths) as temps:
        for t in temps:
            t.write_text("new", encoding="utf-8")
    assert [p.read_text(encoding="utf-8") for p in paths] == ["new"] * 3
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(p.name for p in paths)


def test_a_write_that_cannot_happen_names_the_path(tmp_path):
    with pytest.raises(OSError, match=r"cannot write '.*missing/run.nc'"):
        _small().to_netcdf(tmp_path / "missing" / "run.nc")
    with pytest.raises(_files.WriteError, match=r"nothing was written"):
        with _files.replacing(tmp_path / "empty.txt"):
            pass


def test_a_temporary_name_keeps_the_suffix_and_is_recognised(tmp_path):
    temp = _files._temporary(tmp_path / "fig04.png")
    assert temp.suffix == ".png" and temp.name.startswith(".fig04.")
    assert _files.is_temporary(temp) and not _files.is_temporary(tmp_path / "fig04.png")
    assert not _files.is_temporary(tmp_path / ".hidden.nc")


@pytest.mark.skipif(not hasattr(os, "statvfs"), reason="needs a POSIX file system")
def test_a_full_disk_is_one_error_naming_the_file_and_keeps_the_old_one(tmp_path, monkeypatch):
    path = tmp_path / "run.nc"
    old = _small()
    old.to_netcdf(path)
    real = os.fsync

    def full(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", full)
    with pytest.raises(_files.WriteError, match=r"cannot write '.*run.nc': No space left"):
        old.to_netcdf(path)
    monkeypatch.setattr(os, "fsync", real)
    assert pm.read_netcdf(path) == old
    assert [p.name for p in tmp_path.iterdir()] == ["run.nc"]
    np.testing.assert_array_equal(pm.read_netcdf(path).delta, old.delta)
