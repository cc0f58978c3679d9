"""Weights & Biases logging that never stops a run: offline without an API key or network, silent on failures.

`WandbLogger.start` opens a run with its files in `<run_dir>/wandb/`. Without an API key it logs offline; if an
online start fails (no network, bad key, server down) it retries offline and prints how to upload later. Every later
wandb call is guarded: the first exception prints one warning and turns the logger off; training goes on.

Scalars reach wandb through `ScalarTee`, which wraps rl_games' tensorboard writer, so wandb gets exactly the
tensorboard scalars (rl_games' and the observer's) at the same x value: env steps (rl_games' `frame`).
"""

from __future__ import annotations

import math
import netrc
import os
from collections.abc import Callable
from typing import Any
from urllib.parse import urlparse

# rl_games logs each reward twice more against epochs and seconds; wandb keeps one x axis (env steps).
_OTHER_AXES = ("/iter", "/time")


def _has_api_key() -> bool:
    """True when wandb could authenticate: WANDB_API_KEY or a netrc entry for the wandb host (`wandb login`)."""
    if os.environ.get("WANDB_API_KEY"):
        return True
    host = urlparse(os.environ.get("WANDB_BASE_URL", "https://api.wandb.ai")).hostname or "api.wandb.ai"
    try:
        return netrc.netrc(os.environ.get("NETRC")).authenticators(host) is not None
    except (FileNotFoundError, netrc.NetrcParseError, OSError):
        return False


def _first_line(error: Exception) -> str:
    text = str(error).strip()
    return text.splitlines()[0][:200] if text else ""


class WandbLogger:
    """One wandb run; scalars are buffered per step and sent as one row when the step advances."""

    def __init__(self, run: Any, offline: bool) -> None:
        self.run = run
        self.offline = offline
        self.step = 0  # wandb steps must not decrease: the largest step sent or pending
        # Set by the training observer: the env-step count (rl_games' `frame`) that a video recorded now belongs to.
        self.frame_counter: Callable[[], int] | None = None
        self._row: dict[str, Any] = {}

    @classmethod
    def start(cls, *, run_dir: str, config: dict | None, project: str, entity: str = "", group: str = "",
              name: str = "", tags: list[str] | None = None, init_timeout_s: float = 30.0) -> WandbLogger | None:
        """Open a run (online if possible, else offline); None if wandb cannot start at all (the run goes on)."""
        try:
            import wandb
        except Exception as error:  # not installed or broken install
            print(f"warning: wandb is not usable ({type(error).__name__}: {error}); continuing without wandb")
            return None
        wandb_dir = os.path.abspath(run_dir)
        os.makedirs(os.path.join(wandb_dir, "wandb"), exist_ok=True)
        kwargs = dict(dir=wandb_dir, project=project or None, entity=entity or None, group=group or None,
                      name=name or None, tags=list(tags or []) or None, config=config or {},
                      reinit="finish_previous")
        mode = os.environ.get("WANDB_MODE", "").lower()
        if mode in ("disabled", "offline", "dryrun"):
            pass
        elif not _has_api_key():
            mode = "offline"
            print("note: wandb found no API key (set WANDB_API_KEY or run `wandb login`); logging offline")
        if mode not in ("offline", "dryrun", "disabled"):
            try:
                settings = wandb.Settings(init_timeout=init_timeout_s)
                return cls(wandb.init(mode="online", settings=settings, **kwargs), offline=False)
            except Exception as error:  # CommError, UsageError, timeouts: all mean "not online now"
                print(f"note: wandb could not start online ({type(error).__name__}: {_first_line(error)}); "
                      f"logging offline")
                mode = "offline"
        try:
            run = wandb.init(mode=mode or "offline", **kwargs)
        except Exception as error:
            print(f"warning: wandb could not start ({type(error).__name__}: {_first_line(error)}); "
                  f"continuing without wandb")
            return None
        logger = cls(run, offline=True)
        if mode != "disabled":
            print(f"wandb: offline run in {logger.sync_dir}; upload it later with `wandb sync {logger.sync_dir}`")
        return logger

    @property
    def sync_dir(self) -> str:
        """The run's folder under `<run_dir>/wandb/` (what `wandb sync` takes)."""
        try:
            return str(self.run.settings.sync_dir)
        except Exception:
            return ""

    def _guard(self, what: str, error: Exception) -> None:
        print(f"warning: wandb {what} failed ({type(error).__name__}: {_first_line(error)}); continuing without wandb")
        self.run = None

    def add_scalar(self, tag: str, value: Any, step: int | None) -> None:
        """Buffer one scalar at `step` (env steps); rows go out when a larger step arrives or at `finish`."""
        if self.run is None or tag.endswith(_OTHER_AXES):
            return
        try:
            value = float(value)
        except (TypeError, ValueError):
            return
        if not math.isfinite(value):
            return
        step = self.step if step is None else int(step)
        if step < self.step:
            return  # wandb drops decreasing steps with a warning; skip quietly instead
        if step > self.step:
            self.flush()
            self.step = step
        self._row[tag] = value

    def log(self, scalars: dict[str, Any], step: int | None = None) -> None:
        for tag, value in scalars.items():
            self.add_scalar(tag, value, step)

    def log_video(self, path: str, key: str = "videos/train", step: int | None = None) -> None:
        """Attach an MP4 at `step` (default: `frame_counter()`, else the current step)."""
        if self.run is None:
            return
        try:
            import wandb

            if step is None and self.frame_counter is not None:
                step = self.frame_counter()
            step = self.step if step is None else max(int(step), self.step)
            if step > self.step or key in self._row:
                self.flush()
                self.step = max(step, self.step + (key in self._row))
            self._row[key] = wandb.Video(path, format="mp4")
        except Exception as error:
            self._guard("video upload", error)

    def flush(self) -> None:
        if self.run is None or not self._row:
            return
        row, self._row = self._row, {}
        try:
            self.run.log(row, step=self.step)
        except Exception as error:
            self._guard("log", error)

    def finish(self) -> None:
        """Send the last row and close the run; prints where an offline run is and how to upload it."""
        if self.run is None:
            return
        self.flush()
        sync_dir = self.sync_dir
        try:
            self.run.finish()
        except Exception as error:
            self._guard("finish", error)
        self.run = None
        if self.offline and sync_dir:
            print(f"wandb: offline run saved in {sync_dir}; upload it with `wandb sync {sync_dir}`")


class ScalarTee:
    """Wraps rl_games' tensorboard writer: every `add_scalar` also goes to wandb; all else passes through."""

    def __init__(self, writer: Any, logger: WandbLogger) -> None:
        self._writer = writer
        self._logger = logger

    def add_scalar(self, tag: str, value: Any, global_step: Any = None, *args: Any, **kwargs: Any) -> None:
        self._writer.add_scalar(tag, value, global_step, *args, **kwargs)
        self._logger.add_scalar(tag, value, global_step)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._writer, name)


def is_main_process() -> bool:
    """False on the non-zero ranks of a torchrun multi-GPU job (only rank 0 logs, records and shows progress)."""
    return os.environ.get("RANK", "0") == "0"


def start_from_config(top: Any, run_dir: str, config: dict | None) -> WandbLogger | None:
    """The run's wandb logger when `wandb_activate=True` (rank 0 only), else None."""
    if not top.wandb_activate or not is_main_process():
        return None
    logger = WandbLogger.start(run_dir=run_dir, config=config, project=top.wandb_project, entity=top.wandb_entity,
                               group=top.wandb_group, name=top.wandb_name or os.path.basename(run_dir),
                               tags=top.wandb_tags)
    if logger is not None and logger.run is not None and top.wandb_logcode_dir:  # as IsaacGymEnvs does
        try:
            logger.run.log_code(root=top.wandb_logcode_dir)
        except Exception as error:
            print(f"warning: wandb log_code({top.wandb_logcode_dir!r}) failed ({type(error).__name__}: "
                  f"{_first_line(error)}); the run goes on without the code")
    return logger
