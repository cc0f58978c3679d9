"""The `Simulation` interface every task steps through, whichever engine fills it, and what both engines share.

Two engines implement it: MuJoCo Warp (`sim/warp.py`: CUDA, or Warp's CPU device) and MuJoCo C on a thread pool,
the CPU only (`sim/mujoco_batch.py`: `mujoco.batch`; `sim/mujoco_c.py`: `mujoco.rollout`). Tasks read the same
named views (`qpos`, `qvel`, `ctrl`, `sensordata`, ...) as torch tensors and never learn which engine filled them.
This module imports neither engine.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import mujoco
import numpy as np
import torch

from isaacgym_envs import memory
from isaacgym_envs.utils.engines import ENGINES, PHYSICS_ENGINES, REFRESH_MODES, Engine, PhysicsChoice, RefreshMode
from isaacgym_envs.utils.errors import ConfigError


@dataclass(frozen=True)
class BufferSizes:
    """Per-world contact (`nconmax`) and constraint-row (`njmax`) capacities (MuJoCo Warp's fixed buffers)."""

    nconmax: int
    njmax: int


def estimate_buffer_sizes(mj_model: mujoco.MjModel, steps: int = 300, seed: int = 0) -> BufferSizes:
    """Size contact/constraint buffers from a short CPU MuJoCo rollout with random controls, with 2x headroom.

    `njmax` is a strict per-world limit in MuJoCo Warp (rows past it are dropped), so it gets the larger margin.
    """
    data = mujoco.MjData(mj_model)
    rng = np.random.default_rng(seed)
    low, high = mj_model.actuator_ctrlrange[:, 0], mj_model.actuator_ctrlrange[:, 1]
    max_con, max_efc = 0, 0
    for _ in range(steps):
        if mj_model.nu:
            limited = mj_model.actuator_ctrllimited.any()
            data.ctrl[:] = rng.uniform(low, high) if limited else rng.uniform(-1, 1, mj_model.nu)
        mujoco.mj_step(mj_model, data)
        max_con, max_efc = max(max_con, data.ncon), max(max_efc, data.nefc)
    return BufferSizes(nconmax=max(16, 2 * max_con + 8), njmax=max(32, 3 * max_efc + 16))


def available_cores() -> int:
    """CPU cores this process may run on (its affinity mask where the OS has one)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # macOS, Windows
        return os.cpu_count() or 1


def resolve_physics(physics: PhysicsChoice, device: str, warp_only: str | None = None) -> Engine:
    """`physics` ("auto", "warp", "mujoco") on the resolved simulation `device` -> the engine, "warp" or "mujoco".

    auto picks MuJoCo Warp on CUDA and MuJoCo C on the CPU (with a one-line notice), or MuJoCo Warp where the task
    uses `warp_only`, a feature only MuJoCo Warp has (e.g. "cameras"). MuJoCo C steps on the host only, so
    physics=mujoco with a CUDA simulation device is an error (sim_device=cpu rl_device=cuda:0 trains the networks
    on the GPU and the physics on the CPU).
    """
    if physics not in PHYSICS_ENGINES:
        raise ConfigError(f"physics={physics!r} is not allowed; allowed: {', '.join(PHYSICS_ENGINES)}")
    on_cuda = torch.device(device).type == "cuda"
    if physics == "auto":
        if on_cuda:
            return "warp"
        if warp_only:
            print(f"note: physics=auto on the CPU: MuJoCo Warp on Warp's CPU device ({warp_only} need MuJoCo Warp)")
            return "warp"
        print("note: physics=auto on the CPU: MuJoCo C on a thread pool (physics=warp: MuJoCo Warp on Warp's CPU "
              "device)")
        return "mujoco"
    if physics == "mujoco" and warp_only:
        raise ConfigError(f"{warp_only} are not supported on physics=mujoco yet; allowed: physics=warp or auto")
    if physics == "mujoco" and on_cuda:
        raise ConfigError(f"physics=mujoco runs on the CPU but sim_device={device}; allowed: sim_device=cpu (with "
                          f"rl_device={device} for the networks), or physics=warp or auto on {device}")
    return physics


def resolve_threads(threads: int | None) -> int:
    """`physics_threads`: None -> every available core; otherwise a positive count."""
    if threads is None:
        return available_cores()
    if isinstance(threads, bool) or not isinstance(threads, int) or threads <= 0:
        raise ConfigError(f"physics_threads={threads!r} is not allowed: it must be a positive integer, or null "
                          f"for every core ({available_cores()} here)")
    return threads


class HostWorldFunctions:
    """`site_jacobian` and `mass_matrix` through MuJoCo C's functions, one world at a time, and the health bits MuJoCo
    C never sets: the CPU engines' shared part. The engine gives `_each_world(compute)`: `compute(world, model, data)`
    after mj_kinematics and mj_comPos of each world's qpos, in that world's model, and `_no_overflow`, (N,) False."""

    num_worlds: int
    mj_model: mujoco.MjModel
    _no_overflow: torch.Tensor

    def buffer_overflow(self) -> torch.Tensor:
        """Always False: MuJoCo C grows its contact and constraint arena instead of dropping rows."""
        return self._no_overflow

    def diverged(self) -> torch.Tensor:
        """Always False: MuJoCo C resets a world whose accelerations go bad to the model's defaults itself."""
        return self._no_overflow

    def _each_world(self, compute) -> None:
        raise NotImplementedError

    def site_jacobian(self, site_id: int) -> torch.Tensor:
        """(N, 6, nv) Jacobian of site `site_id` at the current qpos (`mj_jacSite` per world), world frame."""
        out = np.zeros((self.num_worlds, 6, self.mj_model.nv))
        self._each_world(lambda world, model, data: mujoco.mj_jacSite(model, data, out[world, :3], out[world, 3:],
                                                                      site_id))
        return torch.from_numpy(out).float()

    def mass_matrix(self) -> torch.Tensor:
        """(N, nv, nv) joint-space inertia at the current qpos (`mj_crb`, `mj_fullM` per world)."""
        out = np.zeros((self.num_worlds, self.mj_model.nv, self.mj_model.nv))

        def full(world: int, model: mujoco.MjModel, data: mujoco.MjData) -> None:
            mujoco.mj_crb(model, data)
            mujoco.mj_fullM(model, data, out[world])

        self._each_world(full)
        return torch.from_numpy(out).float()


class Simulation:
    """`num_worlds` copies of one MuJoCo model stepped together; the interface tasks and VecTask use.

    Views (torch tensors on `torch_device`, float32, one row per world; written in place by the engine each step,
    so a task may bind slices of them once at init):
        qpos (N, nq), qvel (N, nv): the state; a task writes its resets into them.
        ctrl (N, nu): actuator controls held over the substeps.
        actuator_force (N, nu): actuator forces of the last substep.
        sensordata (N, nsensordata): the model's sensors, of the state before the last substep's integration
            (after the substeps too where `refresh` asks for it).
        xfrc_applied (N, nbody, 6): external force and torque at each body's centre of mass, world frame (pushes).
        mocap_pos (N, nmocap, 3), mocap_quat (N, nmocap, 4): poses of the mocap bodies (wxyz), world frame.
    """

    engine: str  # "warp" or "mujoco"
    mj_model: mujoco.MjModel
    num_worlds: int
    substeps: int
    refresh: RefreshMode
    torch_device: torch.device
    buffer_sizes: BufferSizes
    bytes_per_world: int  # the engine's own arrays for one world (estimated from the model, checked before allocating)
    qpos: torch.Tensor
    qvel: torch.Tensor
    ctrl: torch.Tensor
    actuator_force: torch.Tensor
    sensordata: torch.Tensor
    xfrc_applied: torch.Tensor
    mocap_pos: torch.Tensor
    mocap_quat: torch.Tensor

    def step(self) -> None:
        """Advance every world by `substeps` physics steps."""
        raise NotImplementedError

    def forward(self) -> None:
        """Recompute derived quantities (sensors, ...) from qpos/qvel for every world."""
        raise NotImplementedError

    def reset_worlds(self, mask: torch.Tensor) -> None:
        """Reset the worlds where `mask` (num_worlds,) is True to the model defaults (qpos0, zero velocity, ...)."""
        raise NotImplementedError

    def buffer_overflow(self) -> torch.Tensor:
        """(num_worlds,) bool: worlds whose contact/constraint buffers overflowed since their last reset."""
        raise NotImplementedError

    def diverged(self) -> torch.Tensor:
        """(num_worlds,) bool: worlds whose accelerations went bad (NaN, Inf or |qacc| > 1e10, MuJoCo's BADQACC)
        since their last reset, and whose state is therefore meaningless even where it is finite."""
        raise NotImplementedError

    def model_field(self, name: str) -> torch.Tensor:
        """A per-world view of a Model field ("gravity": `opt.gravity`) that domain randomization writes into."""
        raise NotImplementedError

    def site_jacobian(self, site_id: int) -> torch.Tensor:
        """(N, 6, nv) Jacobian of site `site_id` at the current qpos, world frame: rows 0-2 map qvel to the site's
        linear velocity, rows 3-5 to its angular velocity (what an end-effector controller needs)."""
        raise NotImplementedError

    def mass_matrix(self) -> torch.Tensor:
        """(N, nv, nv) joint-space inertia matrix at the current qpos, armature included, dense."""
        raise NotImplementedError

    def close(self) -> None:
        """Release the engine's memory and threads now instead of at garbage collection."""
        raise NotImplementedError


def model_array(m: mujoco.MjModel, name: str) -> np.ndarray | None:
    """The MjModel array a per-world field name stands for ("gravity": `opt.gravity`); None if it has none."""
    return m.opt.gravity if name == "gravity" else getattr(m, name, None)


def field_floats(m: mujoco.MjModel, names) -> int:
    """How many values one world's copy of the Model fields `names` holds (names with no array count 0)."""
    arrays = (model_array(m, name) for name in names)
    return sum(np.asarray(values).size for values in arrays if values is not None)


def check_model_worlds_fit(num_worlds: int, bytes_per_world: float, device: torch.device, whose: str,
                     what: str = "its simulation arrays", held: float = 0) -> None:
    """Right before `num_worlds` worlds are allocated: one line if `bytes_per_world` each (`what`: the engine's own
    arrays for this model, from the model) plus memory.MARGIN for the task's buffers need more than the device has
    available (its free memory on a GPU, available RAM on the CPU), plus the `held` bytes these worlds hold already
    (fewer worlds would free them). Covers every task, one's own included. A lower bound for training: the
    policy's rollout buffers and activations come on top, which the training peaks that `python -m benchmarks
    memory` records for train.py's pre-flight include."""
    if device.type == "cuda":
        available, where = torch.cuda.mem_get_info(device)[0], f"free on {device}"
    else:
        available, where = memory.available_ram_bytes(), "of RAM"
    memory.check_fits(num_worlds, bytes_per_world * memory.MARGIN, None if available is None else available + held,
                      where, whose, f"{what} + {memory.MARGIN - 1:.0%} for the task's buffers; training adds the "
                      f"policy's, measured by python -m benchmarks memory")


def check_engine_params(physics: Engine, num_worlds: int, refresh: RefreshMode) -> None:
    """One-line errors for sizes and modes both engines reject (substeps: `task.sim`'s schema, `SimConfig`)."""
    if num_worlds <= 0:
        raise ConfigError(f"num_envs must be a positive integer, got {num_worlds}")
    if refresh not in REFRESH_MODES:
        raise ValueError(f"refresh={refresh!r} is not allowed; allowed: {', '.join(REFRESH_MODES)}")
    if physics not in ENGINES:
        raise ValueError(f"engine {physics!r} is not resolved; allowed: {', '.join(ENGINES)} (resolve_physics picks "
                         f"one)")
