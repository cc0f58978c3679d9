"""IsaacGymEnvs-style GPU-parallel robot learning on MuJoCo Warp.

`isaacgym_envs.make(task="Ant", num_envs=64)` builds a task, `isaacgym_envs.compose([...])` a validated config
(docs/api.md). Both load on first use: importing the package imports neither Hydra, torch nor the simulator.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

__version__ = "0.1.0"

ASSETS_DIR = Path(__file__).resolve().parent.parent / "assets"

__all__ = ["ASSETS_DIR", "compose", "make"]


def __getattr__(name: str) -> Any:
    if name in ("compose", "make"):
        from isaacgym_envs import api

        return getattr(api, name)
    raise AttributeError(f"module 'isaacgym_envs' has no attribute {name!r}")
