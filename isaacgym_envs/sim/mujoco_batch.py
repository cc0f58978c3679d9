"""MuJoCo C behind `Simulation` on `mujoco.batch.Batch`: every world is one row of Batch's `mjSTATE_INTEGRATION`
state, stepped on Batch's thread pool (one scratch MjData per thread), on the CPU.

What `mujoco.rollout` (`sim/mujoco_c.py`) needed workarounds for comes from the real step here:
- `actuator_force` and `sensordata` are Batch's bound outputs of the last substep (as `mj_step` leaves them);
- the refresh after the substeps is the step's own `stage` (mjSTAGE_VEL for "kinematics", mjSTAGE_ACC for
  "forward"), not a step of a timestep-0 copy of the model;
- the solver's warm start (`qacc_warmstart`) is part of each world's state row, so it carries over between control
  steps instead of starting cold (a reset zeroes it with the rest of the world's state);
- randomized Model fields are Batch's per-world expanded fields (`Batch.expand`), not one MjModel per world.

The state between control steps is what the tasks see: float32 torch views (qpos, qvel, act, ...), as on MuJoCo Warp;
each step copies them into the float64 rows, steps, and rounds the result back. Each world is stepped by one thread
from its own row, so results are bit-identical at any thread count.
"""

from __future__ import annotations

import copy
import warnings

import mujoco
import numpy as np
import torch
from mujoco import batch as mj_batch

from isaacgym_envs.sim.base import (
    BufferSizes,
    HostWorldFunctions,
    Simulation,
    check_engine_params,
    check_model_worlds_fit,
    estimate_buffer_sizes,
    field_floats,
    model_array,
)
from isaacgym_envs.utils.engines import RefreshMode
from isaacgym_envs.utils.errors import ConfigError
from isaacgym_envs.utils.model_names import model_name

_STATE = int(mujoco.mjtState.mjSTATE_INTEGRATION)
_STAGES = {"none": mujoco.mjtStage.mjSTAGE_NONE, "kinematics": mujoco.mjtStage.mjSTAGE_VEL,
           "forward": mujoco.mjtStage.mjSTAGE_ACC}


def bytes_per_world(m: mujoco.MjModel, batch_sizes: dict[str, int] | None = None) -> int:
    """RAM one more world costs on the Batch engine: its float64 state row and bound outputs (sensordata,
    actuator_force), Batch's status and warning counters, the float32 torch views, and the randomized fields' rows
    (float64 in Batch, float32 in torch). The threads' scratch MjData are per thread, not per world; no MjModel is
    per world."""
    float64 = mujoco.mj_stateSize(m, _STATE) + m.nsensordata + m.nu
    float32 = m.nq + m.nv + m.na + 2 * m.nu + m.nsensordata + 6 * m.nbody + 7 * m.nmocap
    fields = field_floats(m, batch_sizes or {})
    batch_own = 4 + 4 * 2 * int(mujoco.mjtWarning.mjNWARNING)  # Batch's status and warning counters (int32)
    return 8 * float64 + 4 * float32 + 12 * fields + batch_own + 1  # + the overflow flag


def _output(batch: mj_batch.Batch, name: str) -> torch.Tensor:
    """A torch view of one of Batch's bound (read-only) outputs, (N, ...) float64; read, never written."""
    with warnings.catch_warnings():  # torch warns that the array is not writable: this view only reads it
        warnings.simplefilter("ignore", UserWarning)
        return torch.from_numpy(batch.bind(name))


class BatchSimulation(HostWorldFunctions, Simulation):
    """`num_worlds` worlds of one MjModel stepped by MuJoCo C's `mujoco.batch.Batch` on `threads` threads.

    MuJoCo Warp's `model`/`data` (and `xpos`/`xquat`) are not available here: each is a one-line ConfigError
    naming the feature, as on the rollout engine.
    """

    engine = "mujoco"
    mujoco_engine = "batch"

    def __init__(
        self,
        mj_model: mujoco.MjModel,
        num_worlds: int,
        device: str,
        substeps: int,
        *,
        threads: int,
        refresh: RefreshMode = "none",
        batch_sizes: dict[str, int] | None = None,
        buffer_sizes: BufferSizes | None = None,
    ) -> None:
        check_engine_params("mujoco", num_worlds, refresh)
        if torch.device(device).type != "cpu":
            raise ConfigError(f"physics=mujoco runs on the CPU but sim_device={device}; allowed: sim_device=cpu")
        self.mj_model = mj_model
        self.num_worlds = num_worlds
        self.substeps = substeps
        self.refresh = refresh
        self.threads = threads
        self.torch_device = torch.device("cpu")
        self.buffer_sizes = buffer_sizes or estimate_buffer_sizes(mj_model)  # reported only: C grows its arena
        self.bytes_per_world = bytes_per_world(mj_model, batch_sizes)
        check_model_worlds_fit(num_worlds, self.bytes_per_world, self.torch_device,
                               f"the {model_name(mj_model)} model on MuJoCo C")
        # The engine's own copy: a non-finite world stays non-finite (the health guard resets and counts it) instead
        # of MuJoCo resetting it silently.
        m = copy.copy(mj_model)
        m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_AUTORESET
        self._model = m
        self._stage = int(_STAGES[refresh])
        n = num_worlds
        self._batch = mj_batch.Batch(m, n, nthread=threads)
        b = self._batch
        self._state = torch.from_numpy(b.state)  # (N, nstate) float64, Batch's live rows
        self._state0 = self._state[0].clone()  # time 0, qpos0, at rest, zero warm start (Batch starts from reset)
        # qpos, qvel, act are consecutive in the state row; their float32 views are what the tasks read and write.
        self._phys64 = self._rows("qpos", m.nq + m.nv + m.na)
        if self._rows("qvel").data_ptr() != self._phys64[:, m.nq:].data_ptr():  # mjtState's order, checked
            raise RuntimeError("mujoco.batch's state rows do not hold qvel right after qpos")
        self._phys32 = self._phys64.float()
        self.qpos = self._phys32[:, :m.nq]
        self.qvel = self._phys32[:, m.nq:m.nq + m.nv]
        self.act = self._phys32[:, m.nq + m.nv:]
        # (N, nv) float64: the solver's warm start, the accelerations of each world's last step (live in the rows;
        # a reset zeroes it). Part of the state: a world copied from another engine copies it too.
        self.qacc_warmstart = self._rows("qacc_warmstart")
        # Inputs: float32 views copied into the rows before each step (ctrl, pushes, mocap poses).
        self.ctrl = torch.zeros(n, m.nu)
        self.xfrc_applied = torch.zeros(n, m.nbody, 6)
        self.mocap_pos = torch.as_tensor(m.body_pos[m.body_mocapid >= 0], dtype=torch.float32).repeat(n, 1, 1)
        self.mocap_quat = torch.as_tensor(m.body_quat[m.body_mocapid >= 0], dtype=torch.float32).repeat(n, 1, 1)
        self._inputs = [(self.ctrl, self._rows("ctrl")), (self.xfrc_applied, self._rows("xfrc_applied"))]
        if m.nmocap:
            self._inputs += [(self.mocap_pos, self._rows("mocap_pos")), (self.mocap_quat, self._rows("mocap_quat"))]
        # Outputs of the real step, bound once so Batch copies them out after every call.
        self._sensordata64 = _output(b, "sensordata")
        self._actuator_force64 = _output(b, "actuator_force")
        self.sensordata = torch.zeros(n, m.nsensordata)
        self.actuator_force = torch.zeros(n, m.nu)
        self._no_overflow = torch.zeros(n, dtype=torch.bool)
        self._status, self._warnings = b.status, b.warning  # Batch's own per-world arrays (counted per world)
        self._batch_fields(m, batch_sizes or {})
        # The copies around each call, (destination, source) numpy views of the same memory: numpy's single-threaded
        # copy, since torch's parallel one waits on its slowest thread (a time slice where other work shares the CPU).
        inputs = [(self._phys64, self._phys32), *((row, view.reshape(row.shape)) for view, row in self._inputs),
                  *((self._expanded[name], field) for name, field in self._fields.items())]
        self._loads = [(row.numpy(), view.numpy()) for row, view in inputs]
        self._unloads = [(view.numpy(), row.numpy()) for view, row in ((self._phys32, self._phys64),
                                                                       (self.sensordata, self._sensordata64),
                                                                       (self.actuator_force, self._actuator_force64))]
        self._scratch: tuple[mujoco.MjModel, mujoco.MjData] | None = None  # per-world Jacobians and mass matrices

    def _rows(self, name: str, size: int | None = None) -> torch.Tensor:
        """The (N, ...) columns of state field `name` in Batch's float64 rows (`size` columns from its start: a run
        of consecutive fields), as a slice of `_state`."""
        view = self._batch.bind(name)
        start = (view.__array_interface__["data"][0] - self._batch.state.__array_interface__["data"][0]) // 8
        if size is not None:
            return self._state[:, start:start + size]
        return self._state[:, start:start + view[0].size].reshape(view.shape)

    # -- what MuJoCo C does not have -------------------------------------------------------------------------------
    def _missing(self, what: str) -> ConfigError:
        return ConfigError(f"{what} is not available on physics=mujoco (its views are the state, the controls and "
                           f"the sensors); allowed: physics=warp, or a sensor in the task's MJCF")

    @property
    def xpos(self) -> torch.Tensor:
        raise self._missing("sim.xpos (body positions)")

    @property
    def xquat(self) -> torch.Tensor:
        raise self._missing("sim.xquat (body orientations)")

    @property
    def model(self):
        raise self._missing("MuJoCo Warp's sim.model (cameras, the batched renderer, Warp-array views)")

    @property
    def data(self):
        raise self._missing("MuJoCo Warp's sim.data (cameras, the batched renderer, Warp-array views)")

    # -- per-world fields (domain randomization) -------------------------------------------------------------------
    def _batch_fields(self, m: mujoco.MjModel, batch_sizes: dict[str, int]) -> None:
        """Batch's expanded field (`Batch.expand`, float64) behind each randomized field ("gravity": `opt.gravity`),
        and the (N, ...) float32 tensor `model_field` hands out for it, copied into the expanded rows before each
        call (`_load`: domain randomization writes the float32 rows in place, on any step)."""
        self._fields: dict[str, torch.Tensor] = {}
        self._expanded: dict[str, torch.Tensor] = {}
        for name in batch_sizes:
            key = "opt.gravity" if name == "gravity" else name
            if key not in mj_batch.MODEL_FIELDS:
                raise ConfigError(f"cannot randomize {name!r} on physics=mujoco: mujoco.batch cannot hold it per "
                                  f"world; allowed: MjModel array fields (geom_friction, body_mass, ...) and gravity")
            expanded = torch.from_numpy(self._batch.expand(key))
            self._expanded[name] = expanded
            self._fields[name] = expanded.float()  # the float32 values exactly, as later writes will be
            expanded.copy_(self._fields[name])

    def model_field(self, name: str) -> torch.Tensor:
        """(N, ...) float32 rows of a randomized Model field ("gravity": `opt.gravity`), written in place by domain
        randomization; a field that is not randomized comes as a (1, ...) copy of the shared model's (read only)."""
        if name in self._fields:
            return self._fields[name]
        if name != "gravity" and not isinstance(getattr(self.mj_model, name, None), np.ndarray):
            raise ConfigError(f"the model has no field {name!r}; allowed: MjModel array fields and gravity")
        return torch.as_tensor(np.array(model_array(self._model, name)), dtype=torch.float32).unsqueeze(0)

    # -- stepping --------------------------------------------------------------------------------------------------
    def _load(self) -> None:
        """The float64 rows from the float32 views (and what a task wrote into them: its resets), and the fields."""
        for row, view in self._loads:
            np.copyto(row, view)

    def _unload(self) -> None:
        for view, row in self._unloads:
            np.copyto(view, row)

    def step(self) -> None:
        """Advance all worlds by `substeps` physics steps on the thread pool (one Batch call)."""
        self._load()
        self._batch.step(nstep=self.substeps, stage=self._stage)
        self._unload()

    def forward(self) -> None:
        """Recompute the sensors and actuator forces of every world from its qpos/qvel (`mj_forward`)."""
        self._load()
        self._batch.forward()
        self._unload()

    # -- Jacobians and mass matrix (end-effector controllers) --------------------------------------------------------
    def _each_world(self, compute) -> None:
        """`compute(world, model, data)` after mj_kinematics and mj_comPos of each world's current qpos (and mocap
        poses), in a scratch MjModel/MjData holding the world's randomized fields."""
        if self._scratch is None:
            self._scratch = (copy.copy(self._model), mujoco.MjData(self._model))
        model, data = self._scratch
        qpos = self.qpos.double().numpy()
        mocap = (self.mocap_pos.double().numpy(), self.mocap_quat.double().numpy()) if self.mj_model.nmocap else None
        fields = {name: field.double().numpy() for name, field in self._fields.items()}
        for world in range(self.num_worlds):
            for name, values in fields.items():
                model_array(model, name)[...] = values[world]
            data.qpos[:] = qpos[world]
            if mocap is not None:
                data.mocap_pos[:], data.mocap_quat[:] = mocap[0][world], mocap[1][world]
            mujoco.mj_kinematics(model, data)
            mujoco.mj_comPos(model, data)
            compute(world, model, data)

    def reset_worlds(self, mask: torch.Tensor) -> None:
        """Reset the worlds where `mask` (num_worlds,) is True: time 0, qpos0, at rest, a cold warm start, no controls
        or pushes."""
        rows = mask.unsqueeze(-1)
        torch.where(rows, self._state0, self._state, out=self._state)
        torch.where(rows, self._phys64.float(), self._phys32, out=self._phys32)
        for view in (self.ctrl, self.sensordata):  # actuator_force keeps the last step's, as on MuJoCo Warp
            view.masked_fill_(rows, 0.0)
        self.xfrc_applied.masked_fill_(rows.unsqueeze(-1), 0.0)

    def close(self) -> None:
        self._batch = None
        self._scratch = None
