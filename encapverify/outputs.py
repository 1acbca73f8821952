"""Output files: checked before any work, written atomically, never clobbering a stranger's file.

docs/interface.md section 9. Three kinds of destination:

- A file named on the command line (``report -o``, ``simulate --trace``, ``--animate``):
  :func:`check_output` refuses, before any work, a path whose directory is missing or not
  writable, that is a directory or another non-regular file, or that is one of the command's
  input files. The file is then written with :func:`atomic_path` (or
  :func:`atomic_write_bytes` / :func:`atomic_write_text`): into a hidden temporary file
  ``.STEM.tmp-XXXXXXXX.SUFFIX`` beside it, flushed to disk, then renamed over the
  destination. An error or an interrupt removes the temporary file and leaves the previous
  file as it was.
- A directory of outputs (``falsify --out``, ``experiment --out``, ``bounds --plot``, the
  figures directory of a Markdown report): every file written there is listed, with the
  SHA-256 of its bytes, in the directory's manifest :data:`MANIFEST`. A file of that
  directory is replaced only while it is listed and its bytes are still the ones written;
  any other file of the same name (a user's own, or one edited since) is left alone:
  :func:`check_output_dir` refuses it before any work, and :func:`output_in` refuses it
  again at write time should one appear meanwhile.

Pure helpers: they print nothing; refusals are :class:`~encapverify.errors.UsageError`
(exit status 2).
"""

from __future__ import annotations

import contextlib
import errno
import hashlib
import os
import secrets
import stat
from collections.abc import Iterable, Iterator
from pathlib import Path

from encapverify.errors import CONTROL, UsageError

MANIFEST = ".encapverify-outputs"
"""The manifest of a directory of outputs: one ``SHA256  NAME`` line per file encapverify wrote there."""

_MANIFEST_HEAD = ("# Files encapverify wrote in this directory, one 'SHA-256  name' line each. encapverify\n"
                  "# replaces a file here only while it is listed with its current SHA-256; it leaves every\n"
                  "# other file alone.\n")

StrPath = str | os.PathLike[str]


# --------------------------------------------------------------------------------------
# explicitly named files


def _target(path: Path) -> Path:
    """Where writing ``path`` lands: the file a symbolic link points to, else ``path`` itself."""
    return Path(os.path.realpath(path)) if path.is_symlink() else path


def _same_file(a: Path, b: Path) -> bool:
    try:
        if a.exists() and b.exists():
            return os.path.samefile(a, b)
    except OSError:
        pass
    return os.path.realpath(a) == os.path.realpath(b)


def _writable_dir(d: Path) -> bool:
    """Whether a file can be made in ``d``: the permission bits say so, and a probe file made there
    (and removed at once) confirms it, for directories such as ``/proc`` whose bits allow what the
    file system refuses."""
    if not os.access(d, os.W_OK | os.X_OK):
        return False
    try:
        probe = _temp_beside(d / "encapverify-probe", "")
    except OSError:
        return False
    with contextlib.suppress(OSError):
        probe.unlink()
    return True


def check_output(path: StrPath, *, kind: str, inputs: Iterable[StrPath] = (), option: str = "-o") -> Path:
    """``path`` as a destination for a ``kind`` file (e.g. ``"report"``), named by ``option``;
    raises :class:`UsageError` unless its directory exists and is writable, it is not a
    directory (or another non-regular file) and it is not one of ``inputs``."""
    shown = os.fspath(path)
    what = f"give a path for the {kind} in an existing, writable directory"
    if shown == "":
        raise UsageError(f"{option}: the path is empty; {what}")
    p = Path(shown)
    if p.is_dir():
        raise UsageError(f"{option} {shown}: is a directory; {what}, a file name in it for example")
    dest = _target(p)
    if dest.exists() and not dest.is_file():
        raise UsageError(f"{option} {shown}: is not a regular file (a device, pipe or socket); {what}")
    parent = dest.parent
    if not parent.exists():
        raise UsageError(f"{option} {shown}: directory {parent} does not exist; {what}")
    if not parent.is_dir():
        raise UsageError(f"{option} {shown}: {parent} is not a directory; {what}")
    if not _writable_dir(parent):
        raise UsageError(f"{option} {shown}: directory {parent} is not writable; {what}")
    for inp in inputs:
        if _same_file(dest, Path(inp)):
            raise UsageError(f"{option} {shown}: is the input file {os.fspath(inp)}; "
                             f"write the {kind} to another file")
    return p


def _temp_beside(dest: Path, suffix: str) -> Path:
    """A new, empty, hidden file ``.STEM.tmp-XXXXXXXX.SUFFIX`` in ``dest``'s directory (``suffix`` kept
    last, so writers that go by it, such as matplotlib, Pillow and NumPy, still do)."""
    parent = dest.parent
    for _ in range(100):
        tmp = parent / f".{dest.stem}.tmp-{secrets.token_hex(4)}{suffix}"
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)  # less the umask, as open(path, "w")
        except FileExistsError:
            continue
        os.close(fd)
        return tmp
    raise FileExistsError(errno.EEXIST, "no free temporary name", str(parent))  # pragma: no cover


def _fsync_file(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _fsync_dir(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _remove(path: Path) -> None:
    with contextlib.suppress(FileNotFoundError):
        os.unlink(path)


@contextlib.contextmanager
def atomic_path(path: StrPath, *, follow: bool = True) -> Iterator[Path]:
    """A temporary path beside ``path`` for a writer that opens files itself (``savefig``,
    ``PillowWriter``, ``numpy.savez``); renamed over ``path`` (over the file a symbolic link
    points to, unless ``follow`` is false) when the block ends normally, removed when it raises
    (``KeyboardInterrupt`` included), leaving ``path`` untouched. The temporary path ends in the
    suffix of ``path`` as named, not of a link's target, so that the writer chooses its format by the
    name the command checked and writes the temporary file itself (NumPy would add ``.npz`` to
    another name, and matplotlib refuses a suffix it does not know)."""
    dest = _target(Path(path)) if follow else Path(path)
    name = Path(path).name
    tmp = _temp_beside(dest, name[name.rindex("."):] if "." in name else "")   # ".npz" too, which has no Path.suffix
    try:
        yield tmp
        _fsync_file(tmp)
        os.replace(tmp, dest)
    except BaseException:
        _remove(tmp)
        raise
    _fsync_dir(dest.parent)


def atomic_write_bytes(path: StrPath, data: bytes, *, follow: bool = True) -> Path:
    """Write ``data`` to ``path`` atomically (:func:`atomic_path`, ``follow`` as there); returns ``path``."""
    with atomic_path(path, follow=follow) as tmp, open(tmp, "wb") as f:
        f.write(data)
    return Path(path)


def atomic_write_text(path: StrPath, text: str, encoding: str = "utf-8", *, follow: bool = True) -> Path:
    """Write ``text`` to ``path`` atomically (:func:`atomic_path`, ``follow`` as there); returns ``path``."""
    return atomic_write_bytes(path, text.encode(encoding), follow=follow)


# --------------------------------------------------------------------------------------
# directories of outputs


MAX_NAME_BYTES = 240
"""The longest file name written into a directory of outputs (255, the usual limit, less room for
the temporary file's ``.`` and ``.tmp-XXXXXXXX``)."""

_PLAIN = f"at most {MAX_NAME_BYTES} bytes, no '/', control characters, '.', '..' or {MANIFEST}"


def _plain_name(name: str) -> bool:
    return (name not in ("", ".", "..", MANIFEST) and "/" not in name and os.sep not in name
            and not (os.altsep and os.altsep in name) and not CONTROL.search(name)
            and len(name.encode("utf-8", "surrogateescape")) <= MAX_NAME_BYTES)


def _digest_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def read_manifest(directory: StrPath) -> dict[str, set[str]]:
    """The files the manifest of ``directory`` lists, each with the SHA-256 digests recorded for it
    (empty when there is no manifest; lines that are not ``DIGEST  NAME`` are ignored)."""
    path = Path(directory) / MANIFEST
    try:
        text = path.read_text(encoding="utf-8")
    except (FileNotFoundError, NotADirectoryError, IsADirectoryError, UnicodeDecodeError):
        return {}
    entries: dict[str, set[str]] = {}
    for line in text.splitlines():
        digest, sep, name = line.partition("  ")
        if sep and len(digest) == 64 and all(c in "0123456789abcdef" for c in digest) and _plain_name(name):
            entries.setdefault(name, set()).add(digest)
    return entries


def _mode(path: Path) -> int | None:
    """The mode of ``path`` itself (a symbolic link not followed), or None when nothing is there."""
    try:
        return path.lstat().st_mode
    except FileNotFoundError:
        return None


def _manifest_problem(directory: Path) -> str | None:
    """Why the manifest of ``directory`` cannot be read and rewritten, or None: it must be absent or
    a regular file, not a symbolic link (rewriting one would replace the file it points to)."""
    mode = _mode(directory / MANIFEST)
    if mode is None or stat.S_ISREG(mode):
        return None
    return "is a symbolic link" if stat.S_ISLNK(mode) else "is not a regular file"


def _write_manifest(directory: Path, entries: dict[str, set[str]]) -> None:
    lines = [f"{d}  {name}\n" for name in sorted(entries) for d in sorted(entries[name])]
    atomic_write_text(directory / MANIFEST, _MANIFEST_HEAD + "".join(lines), follow=False)


def _foreign(directory: Path, name: str, entries: dict[str, set[str]]) -> str | None:
    """Why ``directory/name`` must not be replaced, or None when it is free or encapverify's own."""
    path = directory / name
    mode = _mode(path)
    if mode is None:
        return None
    if stat.S_ISDIR(mode):
        return "is a directory"
    if not stat.S_ISREG(mode):
        return "exists and is not a regular file encapverify wrote"
    if name not in entries:
        return f"exists and encapverify did not write it (it is not listed in {directory / MANIFEST})"
    if _digest_file(path) not in entries[name]:
        return "was changed after encapverify wrote it"
    return None


def _refusal(option: str | None, directory: StrPath, path: Path, why: str) -> UsageError:
    head = f"{option} {os.fspath(directory)}: " if option else ""
    return UsageError(f"{head}{path} {why}; encapverify leaves it alone: move it away or choose another directory")


def check_output_dir(path: StrPath, *, names: Iterable[str] = (), option: str = "--out",
                     inputs: Iterable[StrPath] = ()) -> Path:
    """``path`` as a directory of outputs (created when first written to) that will receive the
    files ``names``; raises :class:`UsageError` unless it is, or can be created as, a writable
    directory and each of ``names`` is a plain file name that is absent or encapverify's own."""
    shown = os.fspath(path)
    what = "give a directory that exists and is writable, or that can be created"
    if shown == "":
        raise UsageError(f"{option}: the path is empty; {what}")
    d = Path(shown)
    names = list(names)
    for name in names:
        if not _plain_name(name):
            raise UsageError(f"{option} {shown}: cannot write {name!r} there: it is not a plain file name ({_PLAIN})")
    if d.exists():
        if not d.is_dir():
            raise UsageError(f"{option} {shown}: is a file, not a directory; {what}")
        if not _writable_dir(d):
            raise UsageError(f"{option} {shown}: directory {shown} is not writable; {what}")
        bad = _manifest_problem(d)
        if bad is not None:
            raise UsageError(f"{option} {shown}: {d / MANIFEST} {bad}; encapverify keeps its list of outputs there "
                             f"and leaves it alone: move it away or {what[0].lower()}{what[1:]}")
        entries = read_manifest(d)
        for name in names:
            why = _foreign(d, name, entries)
            if why is not None:
                raise _refusal(option, shown, d / name, why)
            for inp in inputs:
                if (d / name).exists() and _same_file(d / name, Path(inp)):
                    raise UsageError(f"{option} {shown}: {d / name} is the input file; choose another directory")
        return d
    ancestor = d.absolute().parent
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise UsageError(f"{option} {shown}: cannot create it: {ancestor} is not a directory; {what}")
    if not _writable_dir(ancestor):
        raise UsageError(f"{option} {shown}: cannot create it: directory {ancestor} is not writable; {what}")
    return d


@contextlib.contextmanager
def output_in(directory: StrPath, name: str, *, option: str | None = None) -> Iterator[Path]:
    """A temporary path for the file ``name`` of the directory of outputs ``directory`` (created
    if needed). When the block ends normally the file is listed in the manifest and renamed into
    place; when it raises, the temporary file is removed and nothing else changes. Refuses
    (:class:`UsageError`) a ``name`` that another file of that directory holds."""
    if not _plain_name(name):
        raise UsageError(f"cannot write {name!r} into {os.fspath(directory)}: it is not a plain file name ({_PLAIN})")
    d = Path(directory)
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        head = f"{option} {os.fspath(directory)}" if option else os.fspath(directory)
        raise UsageError(f"{head}: cannot create the directory ({exc.strerror})") from None
    bad = _manifest_problem(d)
    if bad is not None:
        raise _refusal(option, directory, d / MANIFEST, bad)
    why = _foreign(d, name, read_manifest(d))
    if why is not None:
        raise _refusal(option, directory, d / name, why)
    dest = d / name
    tmp = _temp_beside(dest, dest.suffix)
    try:
        yield tmp
        _fsync_file(tmp)
        digest = _digest_file(tmp)
        entries = read_manifest(d)
        why = _foreign(d, name, entries)
        if why is not None:  # a file of that name appeared while we worked
            raise _refusal(option, directory, dest, why)
        # listed before the rename (old and new digests), so an interrupt between the two
        # never leaves an unlisted file of ours behind
        entries.setdefault(name, set()).add(digest)
        _write_manifest(d, entries)
        os.replace(tmp, dest)
    except BaseException:
        _remove(tmp)
        raise
    _fsync_dir(d)
    entries[name] = {digest}
    _write_manifest(d, entries)


def write_in(directory: StrPath, name: str, data: bytes | str, *, option: str | None = None) -> Path:
    """Write ``data`` (text as UTF-8) as the file ``name`` of the directory of outputs
    ``directory`` (:func:`output_in`); returns its path."""
    blob = data.encode("utf-8") if isinstance(data, str) else data
    with output_in(directory, name, option=option) as tmp, open(tmp, "wb") as f:
        f.write(blob)
    return Path(directory) / name
