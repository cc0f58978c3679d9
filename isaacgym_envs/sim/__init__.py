"""Physics engines behind one `Simulation` interface: MuJoCo Warp (`warp.py`) and MuJoCo C, stepped by
`mujoco.batch` (`mujoco_batch.py`) or `mujoco.rollout` (`mujoco_c.py`).

`make_simulation(engine, ...)` builds one; each engine module is imported only when it is used, so a MuJoCo C run
never initialises Warp and a Warp run never starts a thread pool.
"""

from __future__ import annotations

import mujoco

from isaacgym_envs.sim.base import (
    BufferSizes,
    Simulation,
    available_cores,
    estimate_buffer_sizes,
    resolve_physics,
    resolve_threads,
)
from isaacgym_envs.utils.engines import (
    ENGINES,
    MUJOCO_ENGINES,
    PHYSICS_ENGINES,
    REFRESH_MODES,
    Engine,
    MujocoEngine,
    RefreshMode,
)

__all__ = ["PHYSICS_ENGINES", "REFRESH_MODES", "BufferSizes", "Simulation", "available_cores",
           "estimate_buffer_sizes", "make_simulation", "resolve_physics", "resolve_threads"]


def make_simulation(
    engine: Engine,
    mj_model: mujoco.MjModel,
    num_worlds: int,
    device: str,
    substeps: int,
    *,
    buffer_sizes: BufferSizes | None = None,
    use_graph: bool = True,
    refresh: RefreshMode = "none",
    batch_sizes: dict[str, int] | None = None,
    deterministic: bool = False,
    threads: int | None = None,
    mujoco_engine: MujocoEngine = "batch",
) -> Simulation:
    """The `Simulation` of `engine` ("warp" or "mujoco", as `resolve_physics` returns). `use_graph`,
    `buffer_sizes` and `deterministic` are MuJoCo Warp's; `threads` (None: every core) and `mujoco_engine` (batch
    or rollout) are MuJoCo C's."""
    if engine == "warp":
        from isaacgym_envs.sim.warp import WarpSimulation

        return WarpSimulation(mj_model, num_worlds, device, substeps, buffer_sizes=buffer_sizes, use_graph=use_graph,
                              refresh=refresh, batch_sizes=batch_sizes, deterministic=deterministic)
    if engine == "mujoco" and mujoco_engine not in MUJOCO_ENGINES:
        raise ValueError(f"mujoco_engine={mujoco_engine!r} is not allowed; allowed: {', '.join(MUJOCO_ENGINES)}")
    if engine == "mujoco" and mujoco_engine == "batch":
        from isaacgym_envs.sim.mujoco_batch import BatchSimulation

        return BatchSimulation(mj_model, num_worlds, device, substeps, refresh=refresh, batch_sizes=batch_sizes,
                               threads=resolve_threads(threads), buffer_sizes=buffer_sizes)
    if engine == "mujoco":
        from isaacgym_envs.sim.mujoco_c import MujocoSimulation

        return MujocoSimulation(mj_model, num_worlds, device, substeps, refresh=refresh, batch_sizes=batch_sizes,
                                threads=resolve_threads(threads), buffer_sizes=buffer_sizes)
    raise ValueError(f"engine {engine!r} is not allowed; allowed: {', '.join(ENGINES)} (resolve_physics picks one)")
