"""What `VecTask.__init__` builds before the task's own buffers: the model fitted to the config, the simulation of
the engine `task.sim.physics` resolves to (buffers sized, per-world fields batched), and the cameras.

Each check here runs before any world is allocated, so a config that cannot work is one line, not a failed run.
"""

from __future__ import annotations

import mujoco
import torch

from isaacgym_envs import randomization, terrain
from isaacgym_envs.config import TaskConfig
from isaacgym_envs.sim import BufferSizes, Simulation, estimate_buffer_sizes, make_simulation, resolve_physics
from isaacgym_envs.utils.errors import ConfigError


def fit_model_to_config(mj_model: mujoco.MjModel, cfg: TaskConfig, num_actions: int | None = None) -> None:
    """Set the physics timestep (`sim.dt / sim.substeps`) and check the model has what the config asks of it
    (`num_actions`: the task's action count where it is not the model's actuator count)."""
    mj_model.opt.timestep = cfg.sim.dt / cfg.sim.substeps
    if cfg.terrain.type != "flat" and mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_HFIELD,
                                                        terrain.HFIELD_NAME) < 0:
        raise ConfigError(f"task.terrain.type={cfg.terrain.type!r} is not allowed for {cfg.name}: its create_model "
                          f"does not load its MJCF with VecTask.load_model, which adds the heightfield; allowed: flat")
    if num_actions is not None and num_actions != mj_model.nu:
        if cfg.env.numActions != num_actions:
            raise ConfigError(f"task.env.numActions={cfg.env.numActions} does not match the {num_actions} actions of "
                              f"the {cfg.name} task; allowed: {num_actions}")
    elif cfg.env.numActions != mj_model.nu:
        raise ConfigError(
            f"task.env.numActions={cfg.env.numActions} does not match the {mj_model.nu} actuators of the "
            f"{cfg.name} model; allowed: {mj_model.nu}"
        )


def make_simulation_for(cfg: TaskConfig, mj_model: mujoco.MjModel, sim_device: str,
                        refresh: str) -> tuple[str, Simulation, dict[str, int]]:
    """(engine "warp" or "mujoco", its Simulation of `cfg.env.numEnvs` worlds, the render-only per-world fields of
    visual randomization that the cameras batch)."""
    num_envs = cfg.env.numEnvs
    sizes = BufferSizes(nconmax=cfg.sim.nconmax, njmax=cfg.sim.njmax)
    if sizes.nconmax is None or sizes.njmax is None:  # derive what the config leaves open
        derived = estimate_buffer_sizes(mj_model)
        sizes = BufferSizes(nconmax=sizes.nconmax or derived.nconmax, njmax=sizes.njmax or derived.njmax)
    warp_only = "randomized cameras (task.randomization.camera)" if randomization.camera_fields(
        cfg, mj_model) else None
    physics = resolve_physics(cfg.sim.physics, sim_device, warp_only)
    sim_sizes = randomization.batch_sizes(cfg, mj_model, num_envs)
    # Render-only per-world fields (visual randomization): in the Warp model the ray tracer reads, never in MuJoCo
    # C's per-world MjModels (physics=mujoco renders from its own Warp mirror, built by CameraSensors).
    render_sizes = randomization.render_batch_sizes(cfg, mj_model, num_envs)
    if physics == "warp":
        sim_sizes.update(render_sizes)
    sim = make_simulation(
        physics,
        mj_model,
        num_envs,
        sim_device,
        cfg.sim.substeps,
        buffer_sizes=sizes,
        use_graph=cfg.sim.use_graph,
        refresh=refresh,
        batch_sizes=sim_sizes,
        deterministic=cfg.sim.deterministic,
        threads=cfg.sim.physics_threads,
        mujoco_engine=cfg.sim.mujoco_engine,
    )
    return physics, sim, render_sizes


def make_cameras(cfg: TaskConfig, sim: Simulation, render_sizes: dict[str, int]):
    """The CameraSensors of `task.env.cameras`, rendered after each step's resets; None without cameras (no extra
    work, and the renderer's kernels are never loaded)."""
    if not cfg.env.cameras:
        return None
    from isaacgym_envs.cameras import CameraSensors

    cameras = CameraSensors(sim, cfg.env.cameras, task_name=cfg.name, per_world_fovy=randomization.randomizes_fovy(cfg),
                            use_graph=cfg.sim.use_graph, batch_sizes=render_sizes)
    print(f"cameras: {cameras.description}")
    if cfg.sim.compile_step:
        cameras.render = torch.compiler.disable(cameras.render)
    return cameras


def load_model(path: str, cfg: TaskConfig) -> mujoco.MjModel:
    """The MJCF at `path` compiled, with the rough ground of `task.terrain` in place of its floor plane when that is
    on (`terrain.add_to_spec`)."""
    if cfg.terrain.type == "flat":
        return mujoco.MjModel.from_xml_path(str(path))
    spec = mujoco.MjSpec.from_file(str(path))
    terrain.add_to_spec(spec, cfg.terrain, cfg.name)
    return spec.compile()
