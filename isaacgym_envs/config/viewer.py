"""`viewer`: what watches a run (cfg/viewer/*.yaml; docs/viewer.md). gl: MuJoCo's window on env 0 where
`headless=False` and a display allow; web: MuJoCo Studio's browser client drawing a batch of worlds."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, get_args

from isaacgym_envs.config.values import require_positive
from isaacgym_envs.utils.errors import ConfigError

ViewerKind = Literal["gl", "web"]
VIEWER_KINDS: tuple[ViewerKind, ...] = get_args(ViewerKind)
# The interfaces MuJoCo Studio's server can listen on: loopback only (reach it from elsewhere over `ssh -L`), or all.
LOCAL_HOSTS = ("127.0.0.1", "localhost")
ALL_HOSTS = ("0.0.0.0", "::")
VIEWER_HOSTS = LOCAL_HOSTS + ALL_HOSTS


@dataclass
class ViewerConfig:
    """`viewer=gl` (default) or `viewer=web`; host, port, worlds and fps are the web viewer's."""

    kind: str = "gl"  # gl: MuJoCo's window (headless=False); web: MuJoCo Studio in a browser, also headless
    host: str = "127.0.0.1"  # 127.0.0.1: this machine only (ssh -L from elsewhere); 0.0.0.0: every interface
    port: int = 8080  # the page's port; 0: the first free one from 8080
    worlds: int = 4  # worlds 0..worlds-1 shown at first (the page's Batch panel picks others)
    fps: float = 10.0  # training: updates sent and the page's UI frames per second; playback: every step, 60
    realtime: bool = True  # playback: hold each control step to the task's dt, so motion plays at its real speed

    def __post_init__(self) -> None:
        if self.kind not in VIEWER_KINDS:
            raise ConfigError(f"viewer={self.kind!r} is not allowed; allowed: {', '.join(VIEWER_KINDS)}")
        if self.host not in VIEWER_HOSTS:
            raise ConfigError(f"viewer.host={self.host!r} is not allowed; allowed: {', '.join(VIEWER_HOSTS)} "
                              f"(MuJoCo Studio listens on loopback or on every interface)")
        if not 0 <= self.port <= 65535:
            raise ConfigError(f"viewer.port={self.port} is not allowed: it must be in 0..65535 (0: the first free "
                              f"port from 8080)")
        require_positive("viewer", worlds=self.worlds, fps=self.fps)

    @property
    def private(self) -> bool:
        """Whether the server listens on loopback only (MuJoCo Studio's `ViewerConfig.private`)."""
        return self.host in LOCAL_HOSTS
