"""Run directories: made only where they can be written, written without half-finished files, found again by name.

- Storage failures (read-only dir, a file where a folder should be, disk full) become one `OutputError` line that
  names the path and the cause (train.py prints it and exits 2); no traceback, no partial file left behind.
- `runs/<experiment>` is a symlink to the newest run of that experiment that saved a checkpoint, replaced
  atomically, so `checkpoint=runs/Humanoid/nn/Humanoid.pth` (the IsaacGymEnvs habit) finds it while every run keeps
  its own timestamped dir.
- `checkpoint=` paths that are directories or missing get a one-line answer listing the checkpoints there are.
"""

from __future__ import annotations

import errno
import functools
import glob
import os
import sys
import tempfile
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


@functools.cache
def default_file_mode() -> int:
    """The mode `open()` would give a new file (0o666 less the umask); mkstemp's own is 0o600. Read once (reading
    the umask means setting it for a moment), at the first write of the process."""
    umask = os.umask(0o022)
    os.umask(umask)
    return 0o666 & ~umask


def write_text_atomic(path: str, text: str) -> None:
    """Write `text` via a temporary file in the same folder and a rename: a full disk leaves the old file or none."""
    folder = os.path.dirname(os.path.abspath(path))
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(prefix=".tmp_", suffix="_" + os.path.basename(path), dir=folder)
        os.fchmod(fd, default_file_mode())
        with os.fdopen(fd, "w", newline="") as f:
            f.write(text)
        os.replace(tmp, path)
    except OSError as error:
        if tmp is not None and os.path.exists(tmp):
            os.unlink(tmp)
        raise storage_error(path, error) from None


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


def _pth_files(folder: str) -> list[str]:
    """The .pth files in `folder` (or in its nn/, for a run dir), newest first."""
    found = glob.glob(os.path.join(glob.escape(folder), "*.pth"))
    found += glob.glob(os.path.join(glob.escape(folder), "nn", "*.pth"))
    return sorted(found, key=os.path.getmtime, reverse=True)


def _listing(paths: list[str], limit: int = 6) -> str:
    names = ", ".join(paths[:limit])
    return names + (f" and {len(paths) - limit} more" if len(paths) > limit else "")


def check_checkpoint_path(path: str) -> None:
    """One line if `checkpoint=path` is a directory or missing, saying which checkpoints there are instead."""
    if os.path.isdir(path):
        found = _pth_files(path)
        inside = f"the checkpoints in it: {_listing(found)}" if found else "it holds no .pth file"
        raise ConfigError(f"checkpoint={path!r} is a directory, not a checkpoint file; {inside}")
    if os.path.isfile(path):
        return
    hint = _newest_run_hint(path)
    raise ConfigError(f"checkpoint={path!r} not found" + (f"; {hint}" if hint else ""))


def _newest_run_hint(path: str) -> str:
    """For `runs/<experiment>/nn/<file>` (no link yet, e.g. runs made before there was one): the newest
    `runs/<experiment>_*/nn/<file>` there is."""
    parts = os.path.normpath(path).split(os.sep)
    if len(parts) < 3 or parts[-2] != "nn":
        return ""
    runs, experiment, name = os.sep.join(parts[:-3]) or ".", parts[-3], parts[-1]
    candidates = glob.glob(os.path.join(glob.escape(runs), glob.escape(experiment) + "_*", "nn", glob.escape(name)))
    if not candidates:
        return ""
    newest = max(candidates, key=os.path.getmtime)
    return f"the newest run of experiment '{experiment}' has {newest}"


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
