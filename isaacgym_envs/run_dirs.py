"""Run directories: made only where they can be written, written without half-finished files, found again by name.

- Storage failures (read-only dir, a file where a folder should be, disk full) become one `OutputError` line that
  names the path and the cause (train.py prints it and exits 2); no traceback, no partial file left behind.
- `runs/<experiment>` is a symlink to the newest run of that experiment that saved a checkpoint, replaced
  atomically, so `checkpoint=runs/Humanoid/nn/Humanoid.pth` (the IsaacGymEnvs habit) finds it while every run keeps
  its own timestamped dir (`isaacgym_envs.checkpoints` finds checkpoints in them).
"""

from __future__ import annotations

import errno
import functools
import os
import sys
import tempfile
from collections.abc import Callable
from typing import Any

from hydra.experimental.callback import Callback

from isaacgym_envs.utils.errors import ConfigError

CAUSES = {
    errno.ENOSPC: "no space left on device (disk full)",
    errno.EDQUOT: "disk quota exceeded",
    errno.EROFS: "read-only file system",
    errno.EACCES: "permission denied",
    errno.EPERM: "permission denied",
    errno.ENOTDIR: "a path component is a file, not a directory",
    errno.EISDIR: "it is a directory",
    errno.EEXIST: "a file of that name exists",
    errno.ENAMETOOLONG: "file name too long",
}
STORAGE_ERRNOS = frozenset(CAUSES) - {errno.EISDIR, errno.EEXIST}


class OutputError(ConfigError):
    """The run could not write an output: one line naming the path and the cause."""


def storage_error(path: str, error: OSError, what: str = "write") -> OutputError:
    """`cannot write '<path>': no space left on device (disk full)`, for any OSError of a write to `path`."""
    cause = CAUSES.get(error.errno) or (error.strerror or type(error).__name__).lower()
    if error.errno == errno.ENOTDIR:
        blocker = _first_file_on_the_way(path)
        if blocker:
            cause = f"'{blocker}' is a file, not a directory"
    return OutputError(f"cannot {what} '{path}': {cause}")


def is_storage_error(error: BaseException) -> bool:
    return isinstance(error, OSError) and error.errno in STORAGE_ERRNOS


def _first_file_on_the_way(path: str) -> str | None:
    """The first existing non-directory among the parents of `path` (what makes mkdir fail with ENOTDIR)."""
    parts = os.path.abspath(path).split(os.sep)
    for i in range(2, len(parts)):
        prefix = os.sep.join(parts[:i])
        if os.path.exists(prefix) and not os.path.isdir(prefix):
            return prefix
    return None


def check_output_dir(path: str, what: str = "run dir") -> None:
    """Fail with one line if `path` cannot be created or written, without creating anything.

    Looks at `path` if it exists, else at its nearest existing parent: that must be a directory this process may
    write into, on a file system mounted read-write.
    """
    target = os.path.abspath(path)
    existing = target
    while not os.path.lexists(existing):
        existing = os.path.dirname(existing)
    if not os.path.isdir(existing):
        cause = "it is a file" if existing == target else f"'{existing}' is a file, not a directory"
        raise OutputError(f"cannot create the {what} '{path}': {cause}")
    if _read_only_mount(existing):
        raise OutputError(f"cannot create the {what} '{path}': '{existing}' is on a read-only file system")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise OutputError(f"cannot create the {what} '{path}': '{existing}' is not writable (permission denied)")


def _read_only_mount(path: str) -> bool:
    try:
        return bool(os.statvfs(path).f_flag & os.ST_RDONLY)
    except OSError:
        return False


def make_run_dir(path: str) -> str:
    """Create the run dir (and parents) after `check_output_dir`; storage failures become one OutputError line."""
    check_output_dir(path)
    try:
        os.makedirs(path, exist_ok=True)
    except OSError as error:
        raise storage_error(path, error, "create") from None
    return path


HYDRA_FILES = (os.path.join(".hydra", "config.yaml"), os.path.join(".hydra", "hydra.yaml"),
               os.path.join(".hydra", "overrides.yaml"), "config.yaml")


def remove_unused_run_dir(path: str) -> bool:
    """Remove a run dir that holds only what a job writes before training starts (Hydra's .hydra/, config.yaml,
    empty folders), so that a mistake found while the task is built (too many worlds, ...) leaves no run dir; its
    parents below the working directory (`runs/`) go too where that leaves them empty. Any other file keeps the
    whole dir. True if removed."""
    if not os.path.isdir(path) or os.path.islink(path):
        return False
    files = [os.path.relpath(os.path.join(root, name), path) for root, _, names in os.walk(path) for name in names]
    if any(name not in HYDRA_FILES for name in files):
        return False
    try:  # another rank of a torchrun job may be removing it too: what is gone already is fine
        for name in files:
            os.remove(os.path.join(path, name))
        for root, _, _ in sorted(os.walk(path), key=lambda entry: -len(entry[0])):  # deepest first
            os.rmdir(root)
        cwd, parent = os.getcwd(), os.path.dirname(os.path.abspath(path))
        while parent.startswith(cwd + os.sep) and not os.listdir(parent):
            os.rmdir(parent)
            parent = os.path.dirname(parent)
    except OSError:
        return False
    return True


@functools.cache
def default_file_mode() -> int:
    """The mode `open()` would give a new file (0o666 less the umask); mkstemp's own is 0o600. Read once (reading
    the umask means setting it for a moment), at the first write of the process."""
    umask = os.umask(0o022)
    os.umask(umask)
    return 0o666 & ~umask


def write_atomic(path: str, write: Callable[[str], None], *, fsync: bool = False) -> None:
    """`write(tmp)` writes the whole file at `tmp`, a temporary path in `path`'s folder (made if missing), which is
    then renamed to `path`: a full disk or a kill leaves the old file or none, never half of one, and no temporary
    file. `fsync`: on disk before the rename (checkpoints: a power cut keeps them too). A failed write (disk full,
    a read-only dir) raises one `OutputError` line naming `path` and the cause; the previous file is untouched."""
    folder = os.path.dirname(os.path.abspath(path))
    tmp = None
    try:
        os.makedirs(folder, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=".tmp_", suffix="_" + os.path.basename(path), dir=folder)
        os.fchmod(fd, default_file_mode())  # as a plain open() would (mkstemp's 0o600 hides it from the group)
        os.close(fd)
        write(tmp)
        if fsync:
            with open(tmp, "rb") as f:
                os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException as error:
        if tmp is not None and os.path.exists(tmp):
            os.unlink(tmp)
        if isinstance(error, OSError):
            raise storage_error(path, error) from None
        raise


def write_text_atomic(path: str, text: str) -> None:
    """`text` written as one file, whole or not at all (`write_atomic`)."""

    def write(tmp: str) -> None:
        with open(tmp, "w", newline="") as f:
            f.write(text)

    write_atomic(path, write)


def append_line(path: str, line: str) -> None:
    """Append one line; if the write fails (disk full) the file is cut back to its previous end, never half a line."""
    with open(path, "a") as f:
        end = f.tell()
        try:
            f.write(line + "\n")
            f.flush()
        except OSError as error:
            try:
                f.truncate(end)
            except OSError:
                pass
            raise storage_error(path, error) from None


def latest_link_path(run_dir: str, experiment: str) -> str | None:
    """`<runs>/<experiment>` for a run dir named `<experiment>_<timestamp>` (the default); None for other names."""
    run_dir = os.path.abspath(run_dir)
    if not experiment or not os.path.basename(run_dir).startswith(experiment + "_"):
        return None
    return os.path.join(os.path.dirname(run_dir), experiment)


def update_latest_link(run_dir: str, experiment: str) -> str | None:
    """Point `<runs>/<experiment>` at `run_dir`, atomically (a new link under a temporary name, then a rename over
    the old one): a reader sees the old run or the new one, never no link. Returns the link's path, or None when the
    run dir is not named `<experiment>_*` or `<runs>/<experiment>` is a real directory (left alone)."""
    link = latest_link_path(run_dir, experiment)
    if link is None or (os.path.lexists(link) and not os.path.islink(link)):
        return None
    target = os.path.basename(os.path.abspath(run_dir))  # relative: the runs dir can be moved or mounted elsewhere
    if os.path.islink(link) and os.readlink(link) == target:
        return link
    tmp = os.path.join(os.path.dirname(link), f".{experiment}.link-{os.getpid()}")
    try:
        if os.path.lexists(tmp):
            os.unlink(tmp)
        os.symlink(target, tmp)
        os.replace(tmp, link)
    except OSError as error:  # a file system without symlinks: the run itself is fine
        if os.path.lexists(tmp):
            os.unlink(tmp)
        print(f"note: could not point {link} at this run ({error.strerror or error})", file=sys.stderr)
        return None
    return link


class RunDirCheck(Callback):
    """Hydra callback: check that the run (or sweep) dir can be written before Hydra creates it, so a read-only dir
    or a dir under a file is one line (exit 2) instead of Hydra's traceback from its mkdir."""

    def on_run_start(self, config: Any, **kwargs: Any) -> None:
        self._check(str(config.hydra.run.dir), "run dir")

    def on_multirun_start(self, config: Any, **kwargs: Any) -> None:
        self._check(str(config.hydra.sweep.dir), "sweep dir")

    @staticmethod
    def _check(path: str, what: str) -> None:
        try:
            check_output_dir(path, what)
        except OutputError as error:
            print(f"error: {error}", file=sys.stderr)
            sys.exit(2)
