"""IsaacGymEnvs-style GPU-parallel robot learning on MuJoCo Warp."""

from __future__ import annotations

from pathlib import Path

__version__ = "0.1.0"

ASSETS_DIR = Path(__file__).resolve().parent.parent / "assets"
