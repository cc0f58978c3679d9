"""MuJoCo C behind `Simulation` with `mujoco_engine=rollout`: every world stepped by `mujoco.rollout` on a
persistent thread pool (one MjData per thread), on the CPU. The default engine is `mujoco_batch.py` (`mujoco.batch`),
which needs none of the workarounds below.

The state between control steps is what the tasks see: float32 torch views (qpos, qvel, act), as on MuJoCo Warp, so
writing a saved state back restores it exactly. Each step computes in float64 from it (`mujoco.rollout`'s
FULLPHYSICS layout: time, qpos, qvel, act, ...) and rounds the result to float32. `rollout` returns only the state
and the sensors:
`actuator_force` is computed from the state at the start of the last substep (affine actuators on joints, what every
task here uses), and a refresh after the substeps is one more rollout step of a copy of the model whose timestep is 0
(a forward pass that leaves the state where it is). Each world is stepped by one thread from its own state, so the
result does not depend on the thread count; each control step's solver starts cold (`rollout` does not return the
warm start).
"""

from __future__ import annotations

import copy

import mujoco
import numpy as np
import torch
from mujoco import rollout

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

_FULL = int(mujoco.mjtState.mjSTATE_FULLPHYSICS)
_CTRL = int(mujoco.mjtState.mjSTATE_CTRL)
_XFRC = int(mujoco.mjtState.mjSTATE_XFRC_APPLIED)
_MOCAP = int(mujoco.mjtState.mjSTATE_MOCAP_POS) | int(mujoco.mjtState.mjSTATE_MOCAP_QUAT)


def state_offsets(mj_model: mujoco.MjModel, spec: int = _FULL) -> dict[str, tuple[int, int]]:
    """mjtState bit name (e.g. "QPOS") -> (offset, size) of its block in a state vector of `spec`."""
    bits = sorted((int(v), k.removeprefix("mjSTATE_")) for k, v in mujoco.mjtState.__members__.items()
                  if int(v) and int(v) & (int(v) - 1) == 0 and int(v) & spec)
    offsets, start = {}, 0
    for bit, name in bits:
        size = mujoco.mj_stateSize(mj_model, bit)
        offsets[name] = (start, size)
        start += size
    return offsets


def bytes_per_world(m: mujoco.MjModel, substeps: int, batch_sizes: dict[str, int] | None = None) -> int:
    """RAM one more world costs on MuJoCo C: the per-world buffers `MujocoSimulation` allocates (the thread pool's
    MjData are per thread, not per world), and with randomized fields each world's own MjModel and its timestep-0
    copy (`mj_sizeModel` each) and the fields' float32 rows (twice: the values and the last synced copy)."""
    nstate = mujoco.mj_stateSize(m, _FULL)
    base = _CTRL | (_MOCAP if m.nmocap else 0)
    controls = [mujoco.mj_stateSize(m, spec) for spec in (base, base | _XFRC)]
    float64 = (nstate + m.nv  # the rollout's input state and warm start
               + substeps * (sum(controls) + nstate + m.nsensordata)  # controls and outputs of every substep
               + (nstate if substeps == 1 else 0)  # the state the last substep started from
               + controls[0] + nstate + m.nsensordata)  # the refresh's control, state and sensors
    float32 = m.nq + m.nv + m.na + 3 * m.nu + m.nsensordata + 6 * m.nbody + 7 * m.nmocap  # the views
    per_world = 8 * float64 + 4 * float32 + 1 + 2 * 8  # + the overflow flag and two model lists' pointers
    if batch_sizes:
        per_world += 2 * mujoco.mj_sizeModel(m) + 2 * 4 * field_floats(m, batch_sizes)
    return per_world


class _ActuatorForce:
    """`actuator_force` in torch from a state and the controls, for affine actuators without dynamics on hinge or
    slide joints (MuJoCo's `mj_fwdActuation` for those): gain(length, velocity) * clamp(ctrl) + bias(length,
    velocity), clamped to the force range. `unsupported` names what it cannot compute (None: everything)."""

    def __init__(self, m: mujoco.MjModel) -> None:
        gains = {int(mujoco.mjtGain.mjGAIN_FIXED), int(mujoco.mjtGain.mjGAIN_AFFINE)}
        biases = {int(mujoco.mjtBias.mjBIAS_NONE), int(mujoco.mjtBias.mjBIAS_AFFINE)}
        joint_types = {int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)}
        problems = []
        for i in range(m.nu):
            name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, i) or f"#{i}"
            joint = int(m.actuator_trnid[i, 0])
            if (int(m.actuator_dyntype[i]) != int(mujoco.mjtDyn.mjDYN_NONE) or int(m.actuator_gaintype[i]) not in gains
                    or int(m.actuator_biastype[i]) not in biases
                    or int(m.actuator_trntype[i]) != int(mujoco.mjtTrn.mjTRN_JOINT)
                    or int(m.jnt_type[joint]) not in joint_types):
                problems.append(name)
        self.unsupported = ", ".join(problems) or None
        if self.unsupported:
            return
        f64 = torch.float64
        joints = m.actuator_trnid[:, 0]
        self.qadr = torch.as_tensor(m.jnt_qposadr[joints], dtype=torch.long)
        self.dadr = torch.as_tensor(m.jnt_dofadr[joints], dtype=torch.long)
        self.gear = torch.as_tensor(m.actuator_gear[:, 0], dtype=f64)
        affine_gain = torch.as_tensor(m.actuator_gaintype == int(mujoco.mjtGain.mjGAIN_AFFINE), dtype=f64)
        self.gain = torch.as_tensor(m.actuator_gainprm[:, :3], dtype=f64)
        self.gain[:, 1:] *= affine_gain.unsqueeze(-1)
        affine_bias = torch.as_tensor(m.actuator_biastype == int(mujoco.mjtBias.mjBIAS_AFFINE), dtype=f64)
        self.bias = torch.as_tensor(m.actuator_biasprm[:, :3], dtype=f64) * affine_bias.unsqueeze(-1)
        clamp_ctrl = not m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CLAMPCTRL
        inf = torch.full((m.nu,), float("inf"), dtype=f64)
        ctrl_limited = torch.as_tensor(m.actuator_ctrllimited.astype(bool)) & clamp_ctrl
        self.ctrl_low = torch.where(ctrl_limited, torch.as_tensor(m.actuator_ctrlrange[:, 0]), -inf)
        self.ctrl_high = torch.where(ctrl_limited, torch.as_tensor(m.actuator_ctrlrange[:, 1]), inf)
        force_limited = torch.as_tensor(m.actuator_forcelimited.astype(bool))
        self.force_low = torch.where(force_limited, torch.as_tensor(m.actuator_forcerange[:, 0]), -inf)
        self.force_high = torch.where(force_limited, torch.as_tensor(m.actuator_forcerange[:, 1]), inf)
        self.disabled = bool(m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_ACTUATION)

    def __call__(self, qpos: torch.Tensor, qvel: torch.Tensor, ctrl: torch.Tensor, out: torch.Tensor) -> None:
        """qpos (N, nq), qvel (N, nv) float64 and ctrl (N, nu) -> `out` (N, nu) float32, in place."""
        if self.disabled:
            out.zero_()
            return
        length = qpos[:, self.qadr] * self.gear
        velocity = qvel[:, self.dadr] * self.gear
        control = torch.clamp(ctrl.double(), self.ctrl_low, self.ctrl_high)
        gain = self.gain[:, 0] + self.gain[:, 1] * length + self.gain[:, 2] * velocity
        bias = self.bias[:, 0] + self.bias[:, 1] * length + self.bias[:, 2] * velocity
        out.copy_(torch.clamp(gain * control + bias, self.force_low, self.force_high))


class MujocoSimulation(HostWorldFunctions, Simulation):
    """`num_worlds` worlds of one MjModel stepped by MuJoCo C on `threads` threads (`mujoco.rollout`).

    MuJoCo Warp's `model`/`data` (and `xpos`/`xquat`) are not available here: each is a one-line ConfigError
    naming the feature. Randomized Model fields give each world its own MjModel copy.
    """

    engine = "mujoco"
    mujoco_engine = "rollout"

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
        self.bytes_per_world = bytes_per_world(mj_model, substeps, batch_sizes)
        check_model_worlds_fit(num_worlds, self.bytes_per_world, self.torch_device,
                               f"the {model_name(mj_model)} model on MuJoCo C")
        # The engine's own copy: a non-finite world stays non-finite (the health guard resets and counts it) instead
        # of MuJoCo resetting it silently.
        m = copy.copy(mj_model)
        m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_AUTORESET
        self._model = m
        self._refresh_model = copy.copy(m)  # timestep 0: one step is a forward pass that leaves the state as it is
        self._refresh_model.opt.timestep = 0.0
        n, nq, nv, na = num_worlds, m.nq, m.nv, m.na
        offsets = state_offsets(m)
        self._nstate = mujoco.mj_stateSize(m, _FULL)
        data = mujoco.MjData(m)
        state0 = np.empty(self._nstate)
        mujoco.mj_getState(m, data, state0, _FULL)
        self._state0 = torch.from_numpy(state0)  # (nstate,) float64: time 0, qpos0, at rest
        self._state = np.tile(state0, (n, 1))  # (N, nstate) float64, rollout's input
        self._state_t = torch.from_numpy(self._state)
        start = offsets["QPOS"][0]
        self._phys64 = self._state_t[:, start:start + nq + nv + na]  # qpos, qvel, act: consecutive in FULLPHYSICS
        self._phys32 = self._phys64.float()
        self.qpos = self._phys32[:, :nq]
        self.qvel = self._phys32[:, nq:nq + nv]
        self.act = self._phys32[:, nq + nv:]
        self.ctrl = torch.zeros(n, m.nu)
        self._actuator_force = torch.zeros(n, m.nu)
        self.sensordata = torch.zeros(n, m.nsensordata)
        self.xfrc_applied = torch.zeros(n, m.nbody, 6)
        self.mocap_pos = torch.as_tensor(m.body_pos[m.body_mocapid >= 0], dtype=torch.float32).repeat(n, 1, 1)
        self.mocap_quat = torch.as_tensor(m.body_quat[m.body_mocapid >= 0], dtype=torch.float32).repeat(n, 1, 1)
        self._no_overflow = torch.zeros(n, dtype=torch.bool)
        self._force = _ActuatorForce(m)
        # rollout's buffers: controls (N, substeps, ncontrol) and outputs (N, substeps, ...), float64.
        # Torch views of them are made here once: the step then moves no data between numpy and torch objects.
        # The controls: ctrl, xfrc_applied only while some world is pushed, and the mocap poses where there are any.
        base = _CTRL | (_MOCAP if m.nmocap else 0)
        self._specs = (base, base | _XFRC)
        self._control = {spec: np.zeros((n, substeps, mujoco.mj_stateSize(m, spec))) for spec in self._specs}
        self._control_t = {spec: torch.from_numpy(array) for spec, array in self._control.items()}
        self._xfrc_np = self.xfrc_applied.numpy()
        self._pushed = False  # the last step sent xfrc_applied (so the threads' MjData hold some)
        # Every world's solver starts from zero: without it, a thread's MjData would hand the warm start of the
        # world it stepped last to the next one, and results would depend on the thread count and chunking.
        self._warmstart = np.zeros((n, m.nv))
        self._out_state = np.empty((n, substeps, self._nstate))
        self._out_state_t = torch.from_numpy(self._out_state)
        # The state the last substep started from (for `actuator_force`): rollout's output, or a copy of the input.
        self._force_state = self._out_state_t[:, -2] if substeps > 1 else torch.zeros_like(self._state_t)
        self._forces_pending = False
        self._force_ctrl = torch.zeros(n, m.nu)
        self._out_sensors = np.empty((n, substeps, m.nsensordata))
        self._out_sensors_t = torch.from_numpy(self._out_sensors)
        self._refresh_control = np.zeros((n, 1, mujoco.mj_stateSize(m, self._specs[0])))
        self._refresh_control_t = torch.from_numpy(self._refresh_control)
        self._refresh_state = np.empty((n, 1, self._nstate))
        self._refresh_sensors = np.empty((n, 1, m.nsensordata))
        self._refresh_sensors_t = torch.from_numpy(self._refresh_sensors)
        start = offsets["QPOS"][0]
        self._qpos_cols = slice(start, start + nq)
        self._qvel_cols = slice(start + nq, start + nq + nv)
        self._batch_fields(m, batch_sizes or {})
        self._datas = [mujoco.MjData(m) for _ in range(threads)]
        self._pool = rollout.Rollout(nthread=threads)

    # -- what MuJoCo C does not have -------------------------------------------------------------------------------
    def _missing(self, what: str) -> ConfigError:
        return ConfigError(f"{what} is not available on physics=mujoco (MuJoCo C returns state and sensors only); "
                           f"allowed: physics=warp, or a sensor in the task's MJCF")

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

    # -- per-world models (domain randomization) ------------------------------------------------------------------
    def _batch_fields(self, m: mujoco.MjModel, batch_sizes: dict[str, int]) -> None:
        """One MjModel per world where fields are randomized ("gravity": `opt.gravity`), else one shared model.

        `model_field` hands out (N, ...) float32 tensors of those fields; before each step the worlds whose rows
        changed since the last step (on MuJoCo C: those that were reset or resampled) get the new values written
        into their own MjModel, so the loop runs over the changed worlds only.
        """
        n = self.num_worlds
        self._fields: dict[str, torch.Tensor] = {}
        self._synced: dict[str, torch.Tensor] = {}
        for name in batch_sizes:
            if name != "gravity" and not isinstance(getattr(m, name, None), np.ndarray):
                raise ConfigError(f"cannot randomize {name!r} on physics=mujoco: MjModel has no such array field; "
                                  f"allowed: MjModel array fields (geom_friction, body_mass, ...) and gravity")
            field = torch.as_tensor(np.array(model_array(m, name)), dtype=torch.float32)
            self._fields[name] = field.unsqueeze(0).repeat(n, *([1] * field.dim()))
            self._synced[name] = self._fields[name].numpy().copy()  # numpy: the sync touches no torch tensor
        self._fields_np = {name: field.numpy() for name, field in self._fields.items()}
        if not batch_sizes:
            self._models = [m] * n
            self._refresh_models = [self._refresh_model] * n
            return
        self._models = [copy.copy(m) for _ in range(n)]
        self._refresh_models = []  # made on the first forward pass (`_refresh_sensors_now`)
        for name, values in self._fields_np.items():  # the float32 values exactly, as later writes will be
            for model, row in zip(self._models, values):
                model_array(model, name)[...] = row

    def _sync_fields(self) -> None:
        """Write the randomized rows that changed since the last step into the worlds' own MjModels."""
        for name, values in self._fields_np.items():
            synced = self._synced[name]
            changed = np.flatnonzero((values != synced).reshape(len(values), -1).any(1))
            for world in changed:  # the worlds reset or resampled this step, not every world
                model_array(self._models[world], name)[...] = values[world]
                if self._refresh_models:
                    model_array(self._refresh_models[world], name)[...] = values[world]
            synced[changed] = values[changed]

    def model_field(self, name: str) -> torch.Tensor:
        """(N, ...) float32 rows of a randomized Model field ("gravity": `opt.gravity`), written in place by domain
        randomization; a field that is not randomized comes as a (1, ...) copy of the shared model's (read only)."""
        if name in self._fields:
            return self._fields[name]
        if name != "gravity" and not isinstance(getattr(self.mj_model, name, None), np.ndarray):
            raise ConfigError(f"the model has no field {name!r}; allowed: MjModel array fields and gravity")
        return torch.as_tensor(np.array(model_array(self._model, name)), dtype=torch.float32).unsqueeze(0)

    # -- stepping --------------------------------------------------------------------------------------------------
    def _merge_views(self) -> None:
        """The float64 rollout input from the float32 views (and what a task wrote into them: its resets)."""
        self._phys64.copy_(self._phys32)

    def _controls(self) -> tuple[int, np.ndarray]:
        """The control spec and (N, substeps, ncontrol) controls, in mjtState order (ctrl, xfrc, mocap)."""
        spec = self._specs[1] if self._xfrc_np.any() else self._specs[0]
        if self._pushed and not spec & _XFRC:  # rollout leaves inputs outside the spec as the thread's MjData has them
            for data in self._datas:
                data.xfrc_applied[:] = 0.0
        self._pushed = bool(spec & _XFRC)
        self._fill_controls(spec)
        return spec, self._control[spec]

    def _fill_controls(self, spec: int) -> None:
        control, start = self._control_t[spec], 0
        parts = (self.ctrl, self.xfrc_applied if spec & _XFRC else None, self.mocap_pos if spec & _MOCAP else None,
                 self.mocap_quat if spec & _MOCAP else None)
        for part in parts:
            if part is not None:
                size = part[0].numel()
                control[:, :, start:start + size].copy_(part.flatten(1).unsqueeze(1))
                start += size

    def step(self) -> None:
        """Advance all worlds by `substeps` physics steps on the thread pool (one rollout call)."""
        self._merge_views()
        if self._fields:
            self._sync_fields()
        spec, control = self._controls()
        self._pool.rollout(self._models, self._datas, self._state, control, control_spec=spec, skip_checks=True,
                           nstep=self.substeps, initial_warmstart=self._warmstart, state=self._out_state,
                           sensordata=self._out_sensors)
        # Forces of the last substep come from the state it started from, computed when a task first reads them.
        if self.substeps == 1:
            self._force_state.copy_(self._state_t)
        self._force_ctrl.copy_(self.ctrl)
        self._forces_pending = True
        self._state_t.copy_(self._out_state_t[:, -1])
        self._phys32.copy_(self._phys64)
        self.sensordata.copy_(self._out_sensors_t[:, -1])
        if self.refresh != "none":
            self._refresh_sensors_now()

    def _forces_from(self, state: torch.Tensor) -> None:
        self._force(state[:, self._qpos_cols], state[:, self._qvel_cols], self._force_ctrl, self._actuator_force)
        self._forces_pending = False

    def _refresh_sensors_now(self) -> None:
        """Sensors of the current state: one step of the timestep-0 model (a forward pass)."""
        if not self.mj_model.nsensordata:
            return
        if not self._refresh_models:  # per-world models, first forward pass: copies of them, timestep 0
            self._refresh_models = [copy.copy(model) for model in self._models]
            for model in self._refresh_models:
                model.opt.timestep = 0.0
        self._fill_controls(self._specs[0])
        self._refresh_control_t.copy_(self._control_t[self._specs[0]][:, :1])  # ctrl and mocap poses
        self._pool.rollout(self._refresh_models, self._datas, self._state, self._refresh_control,
                           control_spec=self._specs[0], skip_checks=True, nstep=1, initial_warmstart=self._warmstart,
                           state=self._refresh_state, sensordata=self._refresh_sensors)
        self.sensordata.copy_(self._refresh_sensors_t[:, 0])

    def forward(self) -> None:
        """Recompute the sensors (and actuator forces) of every world from its qpos/qvel."""
        self._merge_views()
        if self._fields:
            self._sync_fields()
        if self._force.unsupported is None:
            self._force_ctrl.copy_(self.ctrl)
            self._forces_from(self._state_t)
        self._refresh_sensors_now()

    @property
    def actuator_force(self) -> torch.Tensor:
        """(N, nu) actuator forces of the last substep (affine actuators on hinge/slide joints only)."""
        if self._force.unsupported is not None:
            raise self._missing(f"sim.actuator_force of actuators {self._force.unsupported} (dynamics, a "
                                f"non-affine gain or bias, or a non-joint transmission)")
        if self._forces_pending:
            self._forces_from(self._force_state)
        return self._actuator_force

    # -- Jacobians and mass matrix (end-effector controllers) --------------------------------------------------------
    def _each_world(self, compute) -> None:
        """`compute(world, model, data)` after mj_kinematics and mj_comPos of each world's current qpos (and mocap
        poses), in the first thread's MjData as scratch, with the world's own model where fields are randomized."""
        if self._fields:
            self._sync_fields()
        data, qpos = self._datas[0], self.qpos.double().numpy()
        mocap = (self.mocap_pos.double().numpy(), self.mocap_quat.double().numpy()) if self.mj_model.nmocap else None
        for world, model in enumerate(self._models):
            data.qpos[:] = qpos[world]
            if mocap is not None:
                data.mocap_pos[:], data.mocap_quat[:] = mocap[0][world], mocap[1][world]
            mujoco.mj_kinematics(model, data)
            mujoco.mj_comPos(model, data)
            compute(world, model, data)

    def reset_worlds(self, mask: torch.Tensor) -> None:
        """Reset the worlds where `mask` (num_worlds,) is True: time 0, qpos0, at rest, no controls or pushes."""
        rows = mask.unsqueeze(-1)
        self._state_t.copy_(torch.where(rows, self._state0, self._state_t))
        self._phys32.copy_(torch.where(rows, self._phys64.float(), self._phys32))
        for view in (self.ctrl, self.sensordata):  # actuator_force keeps the last step's, as on MuJoCo Warp
            view.masked_fill_(rows, 0.0)
        self.xfrc_applied.masked_fill_(rows.unsqueeze(-1), 0.0)

    def close(self) -> None:
        if getattr(self, "_pool", None) is not None:
            self._pool.close()
            self._pool = None
        self._datas = []
        self._models = []
        self._refresh_models = []
