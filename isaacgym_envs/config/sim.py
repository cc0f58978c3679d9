"""`task.sim`: the time step, the substeps, the graphs and the physics engine (isaacgym_envs/sim/ steps them)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

from isaacgym_envs.config.values import require_positive
from isaacgym_envs.utils.engines import MUJOCO_ENGINES, PHYSICS_ENGINES
from isaacgym_envs.utils.errors import ConfigError


@dataclass
class SimConfig:
    dt: float = 0.0166  # seconds simulated per `sim.step()` (IsaacGymEnvs' value); the MuJoCo timestep is dt / substeps
    substeps: int = 2  # physics steps per `sim.step()`, replayed as one graph
    use_graph: bool = True  # capture the substeps in a Warp graph (CUDA and CPU)
    capture_step: bool = True  # on CUDA, capture the torch work around the physics graph in CUDA graphs
    whole_step_graph: bool = False  # opt-in: one CUDA graph for the whole step (captures on an H100; speed unmeasured)
    deterministic: bool = False  # MuJoCo Warp's bit-reproducible GPU mode (m.opt.deterministic): sorted contacts,
    #                              canonical constraint rows, ordered atomics; costs speed (README "Reproducibility")
    compile_step: bool = False  # torch.compile the torch work before/after the physics (fused kernels; compiles once)
    capture_render: bool = True  # cameras: render inside the captured step (CUDA graph); false: between graphs
    nconmax: Optional[int] = None  # contacts per world; None: derived from a rollout of the model
    njmax: Optional[int] = None  # constraint rows per world (strict); None: derived from a rollout
    max_unstable_fraction: float = 0.01  # stop when more world-steps than this blow up (NaN) or overflow per epoch
    max_qvel: float = 1000.0  # rad/s or m/s: a world with a faster dof has blown up, finite or not (no robot joint
    #                           turns at 1000 rad/s; MuJoCo Warp's heightfield contacts launch legs to 1e4 and more)
    # The engine (the top-level `physics` and `physics_threads` set these): auto: MuJoCo Warp on CUDA, MuJoCo C on the
    # CPU; warp; mujoco (MuJoCo C, CPU only). docs/performance.md "Which physics engine".
    physics: str = "auto"  # one of PHYSICS_ENGINES (utils/engines.py, shared with sim/)
    physics_threads: Optional[int] = None  # MuJoCo C's thread pool; null: every core this process may use
    mujoco_engine: str = "batch"  # physics=mujoco's stepping, one of MUJOCO_ENGINES: batch (mujoco.batch) or rollout

    def __post_init__(self) -> None:
        require_positive("task.sim", dt=self.dt, substeps=self.substeps, max_qvel=self.max_qvel)  # substeps: here only
        check_physics(self.physics, self.physics_threads, "task.sim.", self.mujoco_engine)
        for name in ("nconmax", "njmax"):
            value = getattr(self, name)
            if value is not None and value <= 0:
                raise ConfigError(f"task.sim.{name}={value} is not allowed: it must be > 0 or null (derived)")


def check_physics(physics: str | None, threads: int | None, prefix: str = "", mujoco_engine: str | None = None) -> None:
    """One-line errors for a bad `physics` / `physics_threads` / `mujoco_engine` (None: not given)."""
    if physics is not None and physics not in PHYSICS_ENGINES:
        raise ConfigError(f"{prefix}physics={physics!r} is not allowed; allowed: {', '.join(PHYSICS_ENGINES)}")
    if threads is not None and (isinstance(threads, bool) or threads <= 0):
        raise ConfigError(f"{prefix}physics_threads={threads} is not allowed: it must be a positive integer, or "
                          f"null for every core")
    if mujoco_engine is not None and mujoco_engine not in MUJOCO_ENGINES:
        raise ConfigError(f"{prefix}mujoco_engine={mujoco_engine!r} is not allowed; allowed: "
                          f"{', '.join(MUJOCO_ENGINES)}")
