"""What a Ctrl-C that stops a run prints: one line saying how far the run got, then exit status 130.

Torch-free, so that train.py says the same while torch, the simulator and rl_games are still being imported.
"""

from __future__ import annotations

import sys
from typing import Any, NoReturn


def aborted_line(observer: Any = None, *, playback: bool = False) -> str:
    """The one line a Ctrl-C that aborts leaves. `observer`: the job's `TaskObserver` (its epochs, its checkpoints,
    and `show_progress`, off in playback), None before a job opened; `playback`: a test=True run."""
    if playback or (observer is not None and not observer.show_progress):
        return "aborted (Ctrl-C) during playback" if observer is not None else "aborted (Ctrl-C) before playback began"
    epochs = observer.history[-1]["epoch"] if observer is not None and observer.history else 0
    saved = observer.checkpoints if observer is not None else {}
    if saved.get("interrupted"):  # the first Ctrl-C's save is done: training had stopped
        return f"aborted (Ctrl-C) after training stopped; epoch {epochs} is saved: {saved['interrupted']}"
    latest = saved.get("last") or saved.get("best")
    where = f"during epoch {epochs + 1}, which is not saved" if epochs else "before the first epoch ended"
    return f"aborted (Ctrl-C) {where}; " + (f"latest checkpoint: {latest}" if latest else "no checkpoint was saved")


def exit_aborted(observer: Any = None, *, playback: bool = False) -> NoReturn:
    """A Ctrl-C outside training (start-up, playback, the end of a job): `aborted_line`, exit status 130."""
    print("\n" + aborted_line(observer, playback=playback), file=sys.stderr, flush=True)
    raise SystemExit(130) from None
