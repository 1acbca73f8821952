"""Output files (docs/interface.md section 9): every destination checked before any work, every
file written atomically, and no file in a directory of outputs replaced unless encapverify wrote it."""

from __future__ import annotations

import hashlib
import io
import os
import shutil
from collections.abc import Callable
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pytest

from encapverify import outputs
from encapverify.cli import main
from encapverify.errors import UsageError
from encapverify.outputs import MANIFEST
from tests.conftest import EXAMPLES

REF = EXAMPLES / "reference.toml"


def run(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    code = main(list(argv), out=out, err=err)
    return code, out.getvalue(), err.getvalue()


def _refuse_work(*_: Any, **__: Any) -> Any:
    raise AssertionError("the command started its work before checking its outputs")


# the first expensive step of each command: reaching it makes the command exit 70, not 2
WORK = {
    "report": [("encapverify.reporting", "load_source"), ("encapverify.reporting", "build")],
    "bounds": [("encapverify.quantities", "quantities")],
    "simulate": [("encapverify.sim.engine", "simulate")],
    "falsify": [("encapverify.falsifier", "campaign")],
    "experiment": [("encapverify.experiments", "run")],
    "replay": [("encapverify.falsifier", "replay")],
}


@pytest.fixture
def no_work(monkeypatch: pytest.MonkeyPatch) -> None:
    import importlib

    for entries in WORK.values():
        for module, name in entries:
            monkeypatch.setattr(importlib.import_module(module), name, _refuse_work)


def _unwritable(monkeypatch: pytest.MonkeyPatch, directory: Path) -> None:
    """Make ``directory`` read as not writable, also when the tests run as root (who may write anywhere)."""
    real = os.access
    target = os.path.realpath(directory)

    def access(path: Any, mode: int, *a: Any, **k: Any) -> bool:
        if os.path.realpath(path) == target and mode & os.W_OK:
            return False
        return real(path, mode, *a, **k)

    monkeypatch.setattr(os, "access", access)


# --------------------------------------------------------------------------------------
# every writing option, every bad destination: exit 2 before any work

FILE_OPTIONS = {
    # id: (argv with IN and OUT, the option, the suffix OUT must have)
    "report -o .md": (["report", "IN", "-o", "OUT"], "-o", ".md"),
    "report -o .pdf": (["report", "IN", "-o", "OUT"], "-o", ".pdf"),
    "simulate --trace": (["simulate", "IN", "--episodes", "1", "--steps", "2", "--trace", "OUT"], "--trace", ".npz"),
    "simulate --animate": (["simulate", "IN", "--episodes", "1", "--steps", "2", "--animate", "OUT"], "--animate", ".gif"),
    "replay --animate": (["replay", "IN", "--animate", "OUT"], "--animate", ".gif"),
}

DIR_OPTIONS = {
    "bounds --plot": (["bounds", "IN", "--plot", "OUT"], "--plot"),
    "falsify --out": (["falsify", "IN", "--examples", "1", "--shards", "1", "--out", "OUT"], "--out"),
    "experiment --out": (["experiment", "async", "IN", "--runs", "1", "--steps", "2", "--out", "OUT"], "--out"),
}


def _file_case(case: str, tmp: Path, suffix: str, monkeypatch: pytest.MonkeyPatch) -> tuple[Path, Path, str]:
    """(input file, output path, what the message must say) for one bad destination of a file option."""
    inp = tmp / "in.toml"
    shutil.copyfile(REF, inp)
    if case == "missing parent":
        return inp, tmp / "nodir" / f"x{suffix}", f"directory {tmp / 'nodir'} does not exist"
    if case == "existing directory":
        (tmp / f"d{suffix}").mkdir()
        return inp, tmp / f"d{suffix}", "is a directory"
    if case == "parent is a file":
        (tmp / "f").write_text("x")
        return inp, tmp / "f" / f"x{suffix}", f"{tmp / 'f'} is not a directory"
    if case == "unwritable parent":
        (tmp / "ro").mkdir()
        _unwritable(monkeypatch, tmp / "ro")
        return inp, tmp / "ro" / f"x{suffix}", f"directory {tmp / 'ro'} is not writable"
    if case == "same as input":
        same = tmp / f"in{suffix}"
        shutil.copyfile(REF, same)
        return same, same, f"is the input file {same}"
    if case == "link to the input":
        (tmp / f"link{suffix}").symlink_to(inp)
        return inp, tmp / f"link{suffix}", f"is the input file {inp}"
    raise AssertionError(case)


FILE_CASES = ("missing parent", "existing directory", "parent is a file", "unwritable parent", "same as input",
              "link to the input")


@pytest.mark.parametrize("case", FILE_CASES)
@pytest.mark.parametrize("option", list(FILE_OPTIONS))
def test_file_option_refused_before_work(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, no_work: None,
                                         option: str, case: str) -> None:
    argv, flag, suffix = FILE_OPTIONS[option]
    inp, dest, needle = _file_case(case, tmp_path, suffix, monkeypatch)
    before = sorted(p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("*"))
    code, out, err = run(*[{"IN": str(inp), "OUT": str(dest)}.get(a, a) for a in argv])
    assert code == 2, err
    assert f"{flag} {dest}: " in err and needle in err, err
    assert "give a path for the" in err or "write the" in err  # what would be valid
    assert "internal error" not in err and out == ""
    assert sorted(p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("*")) == before


def _dir_case(case: str, tmp: Path, monkeypatch: pytest.MonkeyPatch) -> tuple[Path, Path, str]:
    inp = tmp / "in.toml"
    shutil.copyfile(REF, inp)
    if case == "parent is a file":
        (tmp / "f").write_text("x")
        return inp, tmp / "f" / "sub", f"cannot create it: {tmp / 'f'} is not a directory"
    if case == "a file":
        (tmp / "notes.txt").write_text("x")
        return inp, tmp / "notes.txt", "is a file, not a directory"
    if case == "unwritable":
        (tmp / "ro").mkdir()
        _unwritable(monkeypatch, tmp / "ro")
        return inp, tmp / "ro", f"directory {tmp / 'ro'} is not writable"
    if case == "unwritable parent":
        (tmp / "ro").mkdir()
        _unwritable(monkeypatch, tmp / "ro")
        return inp, tmp / "ro" / "a" / "b", f"cannot create it: directory {tmp / 'ro'} is not writable"
    if case == "same as input":
        return inp, inp, "is a file, not a directory"
    raise AssertionError(case)


@pytest.mark.parametrize("case", ("parent is a file", "a file", "unwritable", "unwritable parent", "same as input"))
@pytest.mark.parametrize("option", list(DIR_OPTIONS))
def test_directory_option_refused_before_work(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, no_work: None,
                                              option: str, case: str) -> None:
    argv, flag = DIR_OPTIONS[option]
    inp, dest, needle = _dir_case(case, tmp_path, monkeypatch)
    before = {p.relative_to(tmp_path).as_posix(): p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()}
    code, out, err = run(*[{"IN": str(inp), "OUT": str(dest)}.get(a, a) for a in argv])
    assert code == 2, err
    assert f"{flag} {dest}: " in err and needle in err, err
    assert "give a directory that exists and is writable, or that can be created" in err
    assert "internal error" not in err and out == ""
    after = {p.relative_to(tmp_path).as_posix(): p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()}
    assert after == before and not (tmp_path / "f" / "sub").exists() and not (tmp_path / "ro" / "a").exists()


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() == 0, reason="root may write into any directory")
def test_really_unwritable_directory_is_refused(tmp_path: Path, no_work: None) -> None:
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        code, _, err = run("simulate", str(REF), "--trace", str(ro / "t.npz"))
        assert code == 2 and f"directory {ro} is not writable" in err
        code, _, err = run("falsify", str(REF), "--out", str(ro))
        assert code == 2 and f"directory {ro} is not writable" in err
    finally:
        ro.chmod(0o700)


def test_device_is_not_a_destination(tmp_path: Path) -> None:
    with pytest.raises(UsageError, match=r"--trace /dev/null: is not a regular file"):
        outputs.check_output("/dev/null", kind="trace", option="--trace")
    with pytest.raises(UsageError, match=r"-o: the path is empty"):
        outputs.check_output("", kind="report")


def test_a_good_destination_is_returned(tmp_path: Path) -> None:
    assert outputs.check_output(tmp_path / "r.md", kind="report", inputs=(REF,)) == tmp_path / "r.md"
    (tmp_path / "r.md").write_text("earlier report")  # an explicitly named file may be replaced
    assert outputs.check_output(tmp_path / "r.md", kind="report", inputs=(REF,)) == tmp_path / "r.md"
    assert outputs.check_output_dir(tmp_path / "new" / "dir", names=("a.csv",)) == tmp_path / "new" / "dir"
    assert not (tmp_path / "new").exists()  # created only when a file is written


# --------------------------------------------------------------------------------------
# atomic writes: an interrupted writer leaves the earlier file whole and no temporary file


def _hidden_temps(d: Path) -> list[str]:
    return sorted(p.name for p in d.iterdir() if ".tmp-" in p.name)


def test_atomic_write_replaces_and_keeps_the_suffix(tmp_path: Path) -> None:
    dest = tmp_path / "trace.npz"
    dest.write_bytes(b"old")
    seen: list[Path] = []
    with outputs.atomic_path(dest) as tmp:
        seen.append(tmp)
        assert tmp.parent == tmp_path and tmp.name.startswith(".trace.tmp-") and tmp.suffix == ".npz"
        tmp.write_bytes(b"new")
        assert dest.read_bytes() == b"old"  # nothing is visible before the block ends
    assert dest.read_bytes() == b"new" and not seen[0].exists() and _hidden_temps(tmp_path) == []
    outputs.atomic_write_text(dest, "text \u00e9")
    assert dest.read_bytes() == "text \u00e9".encode()


@pytest.mark.parametrize("exc", [KeyboardInterrupt, OSError])
def test_interrupted_atomic_write_keeps_the_earlier_file(tmp_path: Path, exc: type[BaseException]) -> None:
    dest = tmp_path / "anim.gif"
    dest.write_bytes(b"GIF89a earlier animation")
    with pytest.raises(exc), outputs.atomic_path(dest) as tmp:
        tmp.write_bytes(b"GIF89a half")
        raise exc()
    assert dest.read_bytes() == b"GIF89a earlier animation"
    assert _hidden_temps(tmp_path) == []


def test_simulate_animate_interrupted_mid_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from matplotlib.animation import PillowWriter

    gif = tmp_path / "run.gif"
    gif.write_bytes(b"GIF89a the previous animation")
    written: list[str] = []

    def finish(self: Any) -> None:  # Pillow's writer, stopped by Ctrl-C after part of the file
        with open(self.outfile, "wb") as f:
            f.write(b"GIF89a\x00\x01")
        written.append(str(self.outfile))
        raise KeyboardInterrupt

    monkeypatch.setattr(PillowWriter, "finish", finish)
    code, _, err = run("simulate", str(REF), "--episodes", "1", "--steps", "3", "--kernel", "numpy", "--animate", str(gif))
    assert code == 130 and "interrupted" in err
    assert written and Path(written[0]).parent == tmp_path and Path(written[0]).name.startswith(".run.tmp-")
    assert gif.read_bytes() == b"GIF89a the previous animation"
    assert _hidden_temps(tmp_path) == []


def test_a_named_link_to_a_file_of_another_suffix_gets_the_whole_output(tmp_path: Path) -> None:
    """``--trace T.npz`` and ``--animate A.gif`` named as symbolic links to files whose names end
    otherwise (or not at all): the file linked to is replaced by the whole trace or animation, in the
    format the name asks, and no temporary file is left. (NumPy adds ``.npz`` to a name without it, and
    matplotlib refuses a suffix it does not know: the temporary file ends in the named suffix.)"""
    import numpy as np

    data, bare, anim = tmp_path / "data.txt", tmp_path / "bare", tmp_path / "data.npz"
    for f in (data, bare, anim):
        f.write_text("user data")
    (tmp_path / "t.npz").symlink_to(data)
    (tmp_path / "u.npz").symlink_to(bare)
    (tmp_path / "a.gif").symlink_to(anim)
    for trace in ("t.npz", "u.npz"):
        code, _, err = run("simulate", str(REF), "--episodes", "1", "--steps", "5", "--kernel", "numpy",
                           "--trace", str(tmp_path / trace))
        assert code == 0, err
    for f in (data, bare):
        with np.load(f) as z:
            assert z["positions"].shape[:2] == (1, 6)
    code, _, err = run("simulate", str(REF), "--episodes", "1", "--steps", "3", "--kernel", "numpy",
                       "--animate", str(tmp_path / "a.gif"))
    assert code == 0, err
    assert anim.read_bytes()[:4] == b"GIF8"
    assert all(p.is_symlink() for p in (tmp_path / "t.npz", tmp_path / "u.npz", tmp_path / "a.gif"))
    assert _hidden_temps(tmp_path) == []



def test_a_file_named_only_by_its_suffix_gets_the_whole_output(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """``--trace .npz`` and ``--animate .gif``: names the suffix check accepts, which ``Path.suffix`` reads as
    no suffix at all; the files get the whole trace and animation, and no temporary file is left."""
    import numpy as np

    monkeypatch.chdir(tmp_path)
    code, _, err = run("simulate", str(REF), "--episodes", "1", "--steps", "3", "--kernel", "numpy",
                       "--trace", ".npz", "--animate", ".gif")
    assert code == 0, err
    with np.load(tmp_path / ".npz") as z:
        assert z["positions"].shape[:2] == (1, 4)
    assert (tmp_path / ".gif").read_bytes()[:4] == b"GIF8"
    assert sorted(p.name for p in tmp_path.iterdir()) == [".gif", ".npz"]


# --------------------------------------------------------------------------------------
# directories of outputs: the manifest


def _sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def test_manifest_lists_what_was_written_and_allows_replacing_it(tmp_path: Path) -> None:
    d = tmp_path / "out"
    outputs.write_in(d, "a.csv", "x,y\n1,2\n")
    assert outputs.read_manifest(d) == {"a.csv": {_sha(b"x,y\n1,2\n")}}
    assert (d / MANIFEST).read_text().splitlines()[-1] == f"{_sha(b'x,y' + bytes([10]) + b'1,2' + bytes([10]))}  a.csv"
    outputs.check_output_dir(d, names=("a.csv", "b.csv"))  # its own file and a free name
    outputs.write_in(d, "a.csv", b"x,y\n3,4\n")
    assert (d / "a.csv").read_bytes() == b"x,y\n3,4\n"
    assert outputs.read_manifest(d) == {"a.csv": {_sha(b"x,y\n3,4\n")}}
    assert sorted(p.name for p in d.iterdir()) == [MANIFEST, "a.csv"]


@pytest.mark.parametrize(("prepare", "needle"), [
    (lambda d: (d / "a.csv").write_bytes(b"mine\n"), "exists and encapverify did not write it"),
    (lambda d: (outputs.write_in(d, "a.csv", "ours\n"), (d / "a.csv").write_bytes(b"edited\n")),
     "was changed after encapverify wrote it"),
    (lambda d: (d / "a.csv").mkdir(), "is a directory"),
    (lambda d: (d / "a.csv").symlink_to(d / "elsewhere"), "is not a regular file encapverify wrote"),
], ids=["foreign", "edited", "directory", "symlink"])
def test_a_file_encapverify_did_not_write_is_never_replaced(tmp_path: Path, prepare: Callable[[Path], Any],
                                                            needle: str) -> None:
    d = tmp_path / "out"
    d.mkdir()
    prepare(d)
    before = {p.name: (p.read_bytes() if p.is_file() and not p.is_symlink() else None) for p in d.iterdir()}
    with pytest.raises(UsageError, match=needle) as info:
        outputs.check_output_dir(d, names=("a.csv",), option="--out")
    assert str(info.value).startswith(f"--out {d}: {d / 'a.csv'} ") and "move it away or choose another directory" in str(info.value)
    with pytest.raises(UsageError, match=needle):
        outputs.write_in(d, "a.csv", "new\n", option="--out")
    after = {p.name: (p.read_bytes() if p.is_file() and not p.is_symlink() else None) for p in d.iterdir()}
    assert after == before


def test_a_file_appearing_during_the_work_is_left_alone(tmp_path: Path) -> None:
    d = tmp_path / "out"
    with pytest.raises(UsageError, match="exists and encapverify did not write it"), outputs.output_in(d, "x.png") as tmp:
        tmp.write_bytes(b"\x89PNG ours")
        (d / "x.png").write_bytes(b"a user's picture")
    assert (d / "x.png").read_bytes() == b"a user's picture"
    assert outputs.read_manifest(d) == {} and _hidden_temps(d) == []


def test_names_that_are_not_plain_file_names_are_refused(tmp_path: Path) -> None:
    for name in ("../escape.toml", "a/b.toml", "x\n.toml", "x\x85.toml", "x\x9b.toml", MANIFEST, "..", "n" * 241):
        with pytest.raises(UsageError, match="not a plain file name"):
            outputs.check_output_dir(tmp_path, names=(name,))
        with pytest.raises(UsageError, match="not a plain file name"):
            outputs.write_in(tmp_path, name, "x")
    assert list(tmp_path.iterdir()) == []


def test_a_mangled_manifest_line_claims_nothing(tmp_path: Path) -> None:
    (tmp_path / "a.csv").write_text("mine")
    (tmp_path / MANIFEST).write_text(f"{_sha(b'mine')} a.csv\nnot a line\n{'0' * 64}  ../a.csv\n")
    assert outputs.read_manifest(tmp_path) == {}
    with pytest.raises(UsageError, match="did not write it"):
        outputs.check_output_dir(tmp_path, names=("a.csv",))


# --------------------------------------------------------------------------------------
# the commands: a user's file with a clashing name is preserved byte for byte


def test_falsify_refuses_a_users_file_with_a_counterexample_name(tmp_path: Path, no_work: None) -> None:
    d = tmp_path / "ce"
    d.mkdir()
    mine = d / "reference.deadlock.1.toml"
    mine.write_bytes(b"# my own notes\n\x00\xff")
    code, out, err = run("falsify", str(REF), "--lemma", "deadlock", "--shards", "2", "--examples", "1", "--out", str(d))
    assert code == 2 and out == ""
    assert f"--out {d}: {mine} exists and encapverify did not write it" in err
    assert mine.read_bytes() == b"# my own notes\n\x00\xff" and sorted(p.name for p in d.iterdir()) == [mine.name]
    # a name the campaign does not use is no obstacle: then the campaign (here refused) starts
    code, _, err = run("falsify", str(REF), "--lemma", "safety", "--shards", "2", "--examples", "1", "--out", str(d))
    assert code == 70 and "started its work" in err


def test_falsify_refuses_a_name_that_leaves_the_directory(tmp_path: Path, no_work: None) -> None:
    bad = tmp_path / "escape.toml"
    bad.write_text('name = "../outside"\n' + REF.read_text().split("\n", 1)[1].replace('name = "reference"\n', ""))
    code, _, err = run("falsify", str(bad), "--lemma", "safety", "--shards", "1", "--out", str(tmp_path / "ce"))
    assert code == 2 and 'escape.toml:1: name: is "../outside"; give a non-empty name' in err, err
    assert not (tmp_path / "ce").exists() and not (tmp_path / "outside.safety.0.toml").exists()
    # a name that the file may not give itself still cannot leave the directory of outputs
    from encapverify import outputs

    with pytest.raises(outputs.UsageError, match="'../outside.safety.0.toml' there: it is not a plain file name"):
        outputs.check_output_dir(str(tmp_path / "ce"), names=["../outside.safety.0.toml"], option="--out")


def test_falsify_save_writes_through_the_manifest(tmp_path: Path) -> None:
    from encapverify.commands.falsify import save

    ce = SimpleNamespace(name="reference.safety.0", text="# a counterexample\n")
    result = SimpleNamespace(shards=[SimpleNamespace(counterexample=ce), SimpleNamespace(counterexample=None)])
    d = tmp_path / "ce"
    assert save(result, str(d)) == {"reference.safety.0": str(d / "reference.safety.0.toml")}
    ce.text = "# found again\n"
    save(result, str(d))  # its own earlier file: replaced
    assert (d / "reference.safety.0.toml").read_text() == "# found again\n"
    (d / "reference.safety.0.toml").write_text("# edited by hand\n")
    with pytest.raises(UsageError, match="was changed after encapverify wrote it"):
        save(result, str(d))
    assert (d / "reference.safety.0.toml").read_text() == "# edited by hand\n"
    assert save(SimpleNamespace(shards=[]), str(tmp_path / "none")) == {} and not (tmp_path / "none").exists()


class _FakeExperiment:
    """What :func:`encapverify.experiments.run` returns, without simulating anything."""

    runs = 0

    def __init__(self) -> None:
        _FakeExperiment.runs += 1
        self.title, self.table, self.episodes, self.steps, self.seconds = "fake", [1], 1, 2, 0.0
        self.paper, self.comparison, self.notes = "p", "c", []

    def render_table(self) -> str:
        return "table"

    def csv(self) -> str:
        return f"panel,run\na,{self.runs}\n"

    def runs_csv(self) -> str:
        return f"episode\n{self.runs}\n"

    def figure(self) -> Any:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(1, 1))
        ax.plot([0, self.runs])
        return fig


def test_experiment_replaces_its_own_outputs_and_refuses_a_users_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import encapverify.experiments as ex

    monkeypatch.setattr(ex, "run", lambda *a, **k: _FakeExperiment())
    d = tmp_path / "exp"
    argv = ("experiment", "async", str(REF), "--out", str(d))
    assert run(*argv)[0] == 0
    first = (d / "async.csv").read_bytes()
    code, out, err = run(*argv)
    assert code == 0, err
    assert (d / "async.csv").read_bytes() != first and f"wrote {d / 'async'}.csv" in out
    names = ("async.csv", "async-runs.csv", "async.png")
    assert outputs.read_manifest(d) == {n: {_sha((d / n).read_bytes())} for n in names}
    mine = d / "async-runs.csv"
    mine.write_bytes(b"episode\nmy own analysis\n")
    monkeypatch.setattr(ex, "run", _refuse_work)
    code, out, err = run(*argv)
    assert code == 2 and f"--out {d}: {mine} was changed after encapverify wrote it" in err
    assert mine.read_bytes() == b"episode\nmy own analysis\n"


def test_experiment_interrupted_mid_png_keeps_the_earlier_png(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from matplotlib.figure import Figure

    import encapverify.experiments as ex

    monkeypatch.setattr(ex, "run", lambda *a, **k: _FakeExperiment())
    d = tmp_path / "exp"
    argv = ("experiment", "async", str(REF), "--out", str(d))
    assert run(*argv)[0] == 0
    png = (d / "async.png").read_bytes()
    real = Figure.savefig

    def savefig(self: Any, fname: Any, *a: Any, **k: Any) -> None:
        with open(fname, "wb") as f:
            f.write(png[:54])
        raise KeyboardInterrupt

    monkeypatch.setattr(Figure, "savefig", savefig)
    code, _, err = run(*argv)
    assert code == 130
    assert (d / "async.png").read_bytes() == png and _hidden_temps(d) == []
    assert outputs.read_manifest(d)["async.png"] == {_sha(png)}
    monkeypatch.setattr(Figure, "savefig", real)
    assert run(*argv)[0] == 0  # the next run may replace it: it is still listed as encapverify's


def test_report_and_bounds_refuse_a_users_figure(tmp_path: Path, no_work: None) -> None:
    figs = tmp_path / "r_files"
    figs.mkdir()
    mine = figs / "dmax_vs_p.png"
    mine.write_bytes(b"my sketch")
    code, _, err = run("report", str(REF), "-o", str(tmp_path / "r.md"))
    assert code == 2 and f"-o {tmp_path / 'r.md'}: figures directory {figs}: {mine} exists and encapverify did not write it" in err
    code, _, err = run("bounds", str(REF), "--plot", str(figs))
    assert code == 2 and f"--plot {figs}: {mine} exists and encapverify did not write it" in err
    assert mine.read_bytes() == b"my sketch" and not (tmp_path / "r.md").exists()
    # trajectory.png is claimed only when the report simulates
    (figs / "dmax_vs_p.png").unlink()
    (figs / "trajectory.png").write_bytes(b"mine too")
    code, _, err = run("report", str(REF), "-o", str(tmp_path / "r.md"), "--simulate", "1")
    assert code == 2 and "trajectory.png exists and encapverify did not write it" in err
    code, _, err = run("report", str(REF), "-o", str(tmp_path / "r.md"))
    assert code == 70 and "started its work" in err
    (tmp_path / "s_files").write_text("a file where the figures go")
    code, _, err = run("report", str(REF), "-o", str(tmp_path / "s.md"))
    assert code == 2 and f"figures directory {tmp_path / 's_files'}: is a file, not a directory" in err


def test_design_plots_are_listed_in_the_manifest(tmp_path: Path) -> None:
    from encapverify import plots
    from encapverify.params import load

    paths = plots.design_plots(load(REF), tmp_path / "plots")
    assert [p.name for p in paths] == list(plots.FILES)
    assert outputs.read_manifest(tmp_path / "plots") == {p.name: {_sha(p.read_bytes())} for p in paths}
    assert sorted(p.name for p in (tmp_path / "plots").iterdir()) == sorted([*plots.FILES, MANIFEST])


@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs a /proc file system")
def test_a_directory_whose_permission_bits_allow_what_the_file_system_refuses_is_refused() -> None:
    """``/proc`` may let its owner write by its bits while no file can be made in it: a probe file
    decides, so an output there is refused before the work (exit 2), not after it (exit 70)."""
    with pytest.raises(UsageError, match="directory /proc is not writable"):
        outputs.check_output("/proc/x.npz", kind="trace", option="--trace")
    code, _, err = run("simulate", str(EXAMPLES / "corrected.toml"), "--episodes", "1", "--steps", "2", "--trace", "/proc/x.npz")
    assert code == 2 and "--trace /proc/x.npz: directory /proc is not writable" in err


def test_the_write_probe_leaves_nothing_behind(tmp_path: Path) -> None:
    out = outputs.check_output(tmp_path / "r.md", kind="report")
    assert out == tmp_path / "r.md" and list(tmp_path.iterdir()) == []


def test_a_directory_where_the_probe_file_cannot_be_made_is_not_writable(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Whatever the user: the permission bits of ``tmp_path`` allow writing, and a probe that cannot
    be made there (as in ``/proc``) still makes the output refused."""
    def refuse(dest: Path, suffix: str) -> Path:
        raise OSError(2, "No such file or directory", str(dest))

    monkeypatch.setattr(outputs, "_temp_beside", refuse)
    with pytest.raises(UsageError, match="is not writable"):
        outputs.check_output(tmp_path / "x.npz", kind="trace", option="--trace")


def test_a_manifest_that_is_a_symbolic_link_is_refused_and_what_it_points_to_kept(tmp_path: Path, no_work: None) -> None:
    """The manifest is rewritten at every output: through a symbolic link that would replace the
    file the link points to (here the user's parameter file). A directory whose manifest is a link is
    refused before any work, by bounds, falsify and the writer itself; and a link that appears while
    a file is being written is replaced by the manifest, never followed."""
    victim = tmp_path / "victim.toml"
    victim.write_text(REF.read_text())
    before = victim.read_bytes()
    d = tmp_path / "plots"
    d.mkdir()
    (d / MANIFEST).symlink_to(victim)
    code, _, err = run("bounds", str(victim), "--plot", str(d))
    assert code == 2 and f"--plot {d}: {d / MANIFEST} is a symbolic link" in err
    code, _, err = run("falsify", str(victim), "--lemma", "safety", "--examples", "1", "--out", str(d))
    assert code == 2 and f"--out {d}: {d / MANIFEST} is a symbolic link" in err
    with pytest.raises(UsageError, match="is a symbolic link"):
        outputs.write_in(d, "a.csv", "x")
    assert victim.read_bytes() == before and (d / MANIFEST).is_symlink() and not (d / "a.csv").exists()
    late = tmp_path / "late"
    with outputs.output_in(late, "a.csv") as tmp:
        tmp.write_text("x")
        (late / MANIFEST).symlink_to(victim)
    assert victim.read_bytes() == before
    assert not (late / MANIFEST).is_symlink() and "a.csv" in outputs.read_manifest(late)
