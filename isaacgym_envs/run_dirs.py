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
import io
import os
import pickle
import sys
import tempfile
import zipfile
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
    no_best = _no_best_checkpoint_yet(path)
    if no_best:
        raise ConfigError(f"checkpoint={path!r} not found: {no_best}")
    hint = _newest_run_hint(path)
    raise ConfigError(f"checkpoint={path!r} not found" + (f"; {hint}" if hint else ""))


class _Stub:
    """Stands in for any class of a checkpoint's pickle other than plain containers (tensors, NumPy scalars)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        pass

    def __setstate__(self, state: Any) -> None:
        pass

    def __call__(self, *args: Any, **kwargs: Any) -> _Stub:
        return _Stub()


class _IdentityUnpickler(pickle.Unpickler):
    """Unpickles a torch zip checkpoint's data.pkl with every tensor and foreign object stubbed: the plain dicts,
    lists, strings and numbers (the task identity) come back as they are, and nothing is imported."""

    def find_class(self, module: str, name: str) -> Any:
        if module in ("collections", "builtins") and name in ("OrderedDict", "set", "frozenset", "slice"):
            return super().find_class(module, name)
        return _Stub()

    def persistent_load(self, pid: Any) -> Any:
        return None


def read_task_identity(path: str) -> dict | None:
    """The task identity a checkpoint of this project records (`task_info`, or rsl_rl's `infos`: name, num_obs,
    num_actions), read without torch (~ms: the zip's data.pkl with tensors stubbed); None when there is none or the
    file is not a torch zip checkpoint (torch.load judges it later)."""
    try:
        with zipfile.ZipFile(path) as archive:
            name = next((n for n in archive.namelist() if n.endswith("/data.pkl") or n == "data.pkl"), None)
            if name is None:
                return None
            state = _IdentityUnpickler(io.BytesIO(archive.read(name))).load()
    except Exception:  # not a zip, a damaged pickle: left to torch.load's own message
        return None
    info = (state.get("task_info") or state.get("infos")) if isinstance(state, dict) else None
    return info if isinstance(info, dict) and isinstance(info.get("name"), str) else None


def check_checkpoint_task(path: str, task_name: str, num_actions: Any,
                          env_value: Callable[[str], Any] | None = None) -> None:
    """One line if `checkpoint=path` was made for another task or action count, or with other values of the task.env
    keys that decide the observation (its `observation_config`; `env_value(key)`: this run's value, None where the
    config does not set it), before the task module loads."""
    info = read_task_identity(path)
    if info is None:
        return
    if info["name"] != task_name:
        raise ConfigError(f"checkpoint={path!r} was made for task {info['name']}, not {task_name}")
    if isinstance(num_actions, int) and info.get("num_actions") not in (None, num_actions):
        raise ConfigError(f"checkpoint={path!r} expects {info['num_actions']} actions; task {task_name} has "
                          f"{num_actions} (task.env.numActions)")
    recorded = info.get("observation_config")
    if not isinstance(recorded, dict) or env_value is None:
        return
    state_only = recorded.get("observations", ["state"]) == ["state"]  # num_obs is the policy's input size
    size = f" ({info['num_obs']} observations)" if state_only and isinstance(info.get("num_obs"), int) else ""
    for key, saved in recorded.items():
        current = env_value(key)
        if current is not None and current != saved:
            raise ConfigError(
                f"checkpoint={path!r} was trained with task.env.{key}={override_value(saved)}{size}; this run has "
                f"task.env.{key}={override_value(current)}: add task.env.{key}={override_value(saved)} to load it")


def override_value(value: Any) -> str:
    """A plain value as a Hydra command-line override writes it: [a,b] for lists, true/false, null."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(override_value(v) for v in value) + "]"
    return str(value)


def _no_best_checkpoint_yet(path: str) -> str:
    """For `<run>/nn/<name>.pth` (the best checkpoint) in a run dir that holds other checkpoints but not that one:
    why (rl_games writes it only once the mean reward improves at or after epoch `save_best_after`) and what it has.
    Never an older run's file: `runs/<experiment>` names the newest run, and the user asked for that one."""
    folder = os.path.dirname(path) or "."
    if os.path.basename(os.path.normpath(folder)) != "nn" or os.path.basename(path).startswith("last_"):
        return ""
    found = _pth_files(folder)
    if not found:
        return ""
    run_dir = os.path.dirname(os.path.normpath(folder))
    real = os.path.basename(os.path.realpath(run_dir))
    which = f"run {real}" + (f" (the newest of experiment '{os.path.basename(run_dir)}', {run_dir} links to it)"
                             if os.path.islink(run_dir) else "")
    after = _saved_value(os.path.join(run_dir, "config.yaml"), "train.params.config.save_best_after")
    when = (f"from epoch save_best_after={after} on (train.params.config.save_best_after)" if after is not None
            else "after train.params.config.save_best_after epochs")
    return (f"{which} has no best checkpoint yet: rl_games writes {os.path.basename(path)} when the mean episode "
            f"reward improves, {when}; its checkpoints: {_listing(found)}")


def _saved_value(config_yaml: str, key: str) -> Any:
    """`key` of a run's saved config.yaml, or None (no file, or no such key)."""
    if not os.path.isfile(config_yaml):
        return None
    from omegaconf import OmegaConf

    try:
        return OmegaConf.select(OmegaConf.load(config_yaml), key, default=None)
    except Exception:  # a damaged config.yaml only loses the hint
        return None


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
