"""MuJoCo Warp behind `Simulation`: model, data, graph-captured substeps and masked resets (CUDA or Warp's CPU).

Each task owns one `Simulation`; there is no module-level state, so several simulations (a multirun, two tasks, a
test suite) live side by side in one process and are released by `close()`.
"""

from __future__ import annotations

import dataclasses
import gc
import os
from collections.abc import Callable

import mujoco
import numpy as np
import torch
import warp as wp

wp.config.log_level = wp.LOG_WARNING  # no banner or per-module load lines


def _init_warp() -> None:
    """Initialise Warp; on machines without CUDA, hide its native 'no CUDA driver' warning (we print our own)."""
    if torch.cuda.is_available():
        wp.init()
        return
    saved = os.dup(2)
    try:
        with open(os.devnull, "w") as devnull:
            os.dup2(devnull.fileno(), 2)
            wp.init()
    finally:
        os.dup2(saved, 2)
        os.close(saved)


_init_warp()

import mujoco_warp as mjw  # noqa: E402  (after Warp is initialised quietly)

from isaacgym_envs.sim.base import (  # noqa: E402
    BufferSizes,
    Simulation,
    check_engine_params,
    check_model_worlds_fit,
    estimate_buffer_sizes,
    field_floats,
)
from isaacgym_envs.utils.engines import RefreshMode  # noqa: E402
from isaacgym_envs.utils.errors import ConfigError  # noqa: E402
from isaacgym_envs.utils.model_names import model_name  # noqa: E402

# Overflow bits that mean "results are wrong": buffers too small. Solver iteration limits are not failures.
_OVERFLOW = mjw.OverflowType
BUFFER_OVERFLOW_BITS = int(
    _OVERFLOW.NEFC | _OVERFLOW.NJMAX_NNZ | _OVERFLOW.BROADPHASE | _OVERFLOW.NARROWPHASE | _OVERFLOW.CCD
)
# MuJoCo's bad-acceleration check (NaN, Inf or |qacc| > mjMAXVAL = 1e10). MuJoCo C resets such a world itself; Warp
# only flags it, and the state it leaves is finite but huge (base speeds of 1e6 m/s on AnymalTerrain's map).
DIVERGED_BITS = int(_OVERFLOW.BADQACC)


class GraphedLaunches:
    """`launch()` (Warp launches on `sim`'s device) run as one Warp graph where it can be.

    Recorded into torch's CUDA graph when torch is capturing the step; eager when `use_graph` is off; otherwise
    captured on first use and replayed. `warm_up()` runs once before the capture and must load every module the
    launches use (a capture records launches, it cannot compile); it defaults to one eager `launch()`.
    """

    def __init__(self, sim: WarpSimulation, launch: Callable[[], None], use_graph: bool,
                 warm_up: Callable[[], None] | None = None) -> None:
        self.sim = sim
        self.launch = launch
        self.use_graph = use_graph
        self.warm_up = warm_up or launch
        self.graph: wp.Graph | None = None

    def __call__(self) -> None:
        sim = self.sim
        with wp.ScopedDevice(sim.wp_device):
            if sim._torch_capturing():
                with sim._torch_stream():
                    self.launch()
                return
            if not self.use_graph:
                self.launch()
                return
            if self.graph is None:
                self.warm_up()
                self.graph = self._capture()
            wp.capture_launch(self.graph)

    def _capture(self) -> wp.Graph:
        """Python's gc stays off during the capture: a collection inside it can free memory the graph points at."""
        gc_was_enabled = gc.isenabled()
        gc.disable()
        try:
            with wp.ScopedCapture() as capture:
                self.launch()
        finally:
            if gc_was_enabled:
                gc.enable()
        return capture.graph

    def release(self) -> None:
        self.graph = None


def array_bytes(obj: object, seen: set[int]) -> int:
    """Bytes of the Warp arrays in `obj` (a Data and its Contact/Constraint dataclasses), each array counted once."""
    if isinstance(obj, wp.array):
        if id(obj) in seen:
            return 0
        seen.add(id(obj))
        return obj.capacity or obj.size * wp.types.type_size_in_bytes(obj.dtype)
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return sum(array_bytes(getattr(obj, field.name), seen) for field in dataclasses.fields(obj))
    if isinstance(obj, (list, tuple)):
        return sum(array_bytes(item, seen) for item in obj)
    return 0


def bytes_per_world(mj_model: mujoco.MjModel, buffer_sizes: BufferSizes, num_worlds: int,
                    batch_sizes: dict[str, int] | None = None) -> int:
    """Device bytes one more world costs: the difference between `mjw.make_data` at 1 and 2 worlds (made on Warp's
    CPU device, a few ms: the sizes do not depend on the device), the Model fields held per world (float32 rows)
    and the reset mask. Every Data array grows linearly with nworld (contacts too: nconmax per world, pooled)."""
    with wp.ScopedDevice("cpu"):
        one, two = (array_bytes(mjw.make_data(mj_model, nworld=n, nconmax=buffer_sizes.nconmax,
                                               njmax=buffer_sizes.njmax), set()) for n in (1, 2))
    per_world = [name for name, size in (batch_sizes or {}).items() if size == num_worlds]  # float32 rows each
    return two - one + 4 * field_floats(mj_model, per_world) + 1


@wp.kernel(enable_backward=False)
def _reset_worlds_kernel(
    mask: wp.array[bool],
    qpos0: wp.array2d[float],
    time: wp.array[float],
    qpos: wp.array2d[float],
    qvel: wp.array2d[float],
    qacc: wp.array2d[float],
    qacc_warmstart: wp.array2d[float],
    qfrc_applied: wp.array2d[float],
    ctrl: wp.array2d[float],
    act: wp.array2d[float],
    act_dot: wp.array2d[float],
    sensordata: wp.array2d[float],
    xfrc_applied: wp.array2d[wp.spatial_vector],
    overflow: wp.array[int],
):
    """The per-world subset of `mjw.reset_data` an RL reset needs, as one kernel defined once.

    `mjw.reset_data` builds its kernels inside the call, which costs ~17 ms of host time per call (measured on
    the CPU device at 64 worlds): too slow for every control step.
    """
    world = wp.tid()
    if not mask[world]:
        return
    time[world] = 0.0
    q0 = world % qpos0.shape[0]
    for i in range(qpos.shape[1]):
        qpos[world, i] = qpos0[q0, i]
    for i in range(qvel.shape[1]):
        qvel[world, i] = 0.0
        qacc[world, i] = 0.0
        qacc_warmstart[world, i] = 0.0
        qfrc_applied[world, i] = 0.0
    for i in range(ctrl.shape[1]):
        ctrl[world, i] = 0.0
    for i in range(act.shape[1]):
        act[world, i] = 0.0
        act_dot[world, i] = 0.0
    for i in range(sensordata.shape[1]):
        sensordata[world, i] = 0.0
    for i in range(xfrc_applied.shape[1]):
        xfrc_applied[world, i] = wp.spatial_vector()
    overflow[world] = 0


@wp.kernel(enable_backward=False)
def _site_point_kernel(site_xpos: wp.array2d[wp.vec3], site: int, point: wp.array[wp.vec3]):
    """Each world's position of one site, the point `mjw.jac` takes."""
    world = wp.tid()
    point[world] = site_xpos[world, site]


class WarpSimulation(Simulation):
    """Owns MuJoCo Warp `Model`/`Data` for `num_worlds` worlds on one Warp device.

    `step()` advances every world by `substeps` physics steps; on CUDA (and on CPU when `use_graph`) the substep
    loop is captured once in a Warp graph and replayed, so a control step costs one launch. The views are
    zero-copy `wp.to_torch` views of `data`; `xpos`/`xquat` (N, nbody, 3/4) and `overflow` besides the interface's.
    """

    engine = "warp"

    def __init__(
        self,
        mj_model: mujoco.MjModel,
        num_worlds: int,
        device: str,
        substeps: int,
        buffer_sizes: BufferSizes | None = None,
        use_graph: bool = True,
        refresh: RefreshMode = "none",
        batch_sizes: dict[str, int] | None = None,
        deterministic: bool = False,
    ) -> None:
        """`batch_sizes`: Model fields (spec starting with '*') to hold per world, as for `mjw.put_model`; the key
        "gravity" batches `opt.gravity`. None or empty: one shared model, as without randomization.
        """
        check_engine_params("warp", num_worlds, refresh)
        self.mj_model = mj_model
        self.num_worlds = num_worlds
        self.substeps = substeps
        self.refresh = refresh
        self.wp_device = wp.get_device(device)
        self.torch_device = torch.device(device)
        self.buffer_sizes = buffer_sizes or estimate_buffer_sizes(mj_model)
        self.bytes_per_world = bytes_per_world(mj_model, self.buffer_sizes, num_worlds, batch_sizes)
        check_model_worlds_fit(num_worlds, self.bytes_per_world, self.torch_device,
                               f"the {model_name(mj_model)} model on MuJoCo Warp")
        self._substep_graph = GraphedLaunches(self, self._substeps, use_graph, warm_up=self._warm_up)
        # The Warp Stream registered with `wp.capture_begin(external=True)` while torch captures a whole step.
        self.capture_stream: wp.Stream | None = None
        with wp.ScopedDevice(self.wp_device):
            batch_sizes = dict(batch_sizes or {})
            gravity_batch = batch_sizes.pop("gravity", 0)
            try:
                self.model = mjw.put_model(mj_model, batch_sizes=batch_sizes or None)
            except ValueError as error:  # a field that cannot be batched: the message names it
                raise ConfigError(f"cannot batch model fields {sorted(batch_sizes)}: {error}") from None
            if gravity_batch:  # put_model keeps Option arrays shared; kernels read gravity[world % shape[0]]
                self.model.opt.gravity = wp.array(np.tile(mj_model.opt.gravity, (gravity_batch, 1)), dtype=wp.vec3)
            # Iteration limits are routine with RL solver settings; buffer overflows and diverging worlds are polled
            # via `overflow` (the health guard resets them and counts them once an epoch, instead of a line per world).
            self.model.opt.warn_overflow = int(_OVERFLOW.ALL) & ~int(
                _OVERFLOW.ITERATIONS | _OVERFLOW.LS_ITERATIONS | _OVERFLOW.BADQACC)
            self.model.opt.deterministic = bool(deterministic)  # before the first capture: it selects kernels
            self.data = mjw.make_data(
                mj_model, nworld=num_worlds, nconmax=self.buffer_sizes.nconmax, njmax=self.buffer_sizes.njmax
            )
            self._reset_mask_wp = wp.zeros(num_worlds, dtype=bool)
        self._reset_mask = wp.to_torch(self._reset_mask_wp)
        # Zero-copy torch views of the state; (num_worlds, size) each.
        self.qpos = wp.to_torch(self.data.qpos)
        self.qvel = wp.to_torch(self.data.qvel)
        self.ctrl = wp.to_torch(self.data.ctrl)
        self.actuator_force = wp.to_torch(self.data.actuator_force)
        self.sensordata = wp.to_torch(self.data.sensordata)
        self.xpos = wp.to_torch(self.data.xpos)
        self.xquat = wp.to_torch(self.data.xquat)
        self.xfrc_applied = wp.to_torch(self.data.xfrc_applied)
        self.mocap_pos = wp.to_torch(self.data.mocap_pos)
        self.mocap_quat = wp.to_torch(self.data.mocap_quat)
        self.overflow = wp.to_torch(self.data.overflow)
        self._site_jacobians: dict[int, tuple] = {}  # site id -> the arrays `site_jacobian` fills (made on first use)
        m = mj_model  # the dense mass matrix's (row, column) of each entry of MuJoCo Warp's CSR lower triangle
        rows = np.repeat(np.arange(m.nv), m.M_rownnz)
        self._mass_index = (torch.as_tensor(rows, device=self.torch_device),
                            torch.as_tensor(m.M_colind.astype(np.int64), device=self.torch_device))

    def model_field(self, name: str) -> torch.Tensor:
        """Zero-copy torch view of a Model field ("gravity": `opt.gravity`), (batch, ...) with batch 1 if shared.

        Write into it in place only (the captured graphs keep the array's pointer).
        """
        array = self.model.opt.gravity if name == "gravity" else getattr(self.model, name)
        return wp.to_torch(array)

    # -- stepping ----------------------------------------------------------------------------------------------
    def _substeps(self) -> None:
        m, d = self.model, self.data
        for _ in range(self.substeps):
            mjw.step(m, d)
        if self.refresh == "kinematics":  # a fraction of a forward pass: no collision, constraints or solve
            mjw.fwd_kinematics(m, d)
            mjw.sensor_pos(m, d)
            mjw.com_vel(m, d)
            mjw.sensor_vel(m, d)
        elif self.refresh == "forward":
            mjw.forward(m, d)

    def step(self) -> None:
        """Advance all worlds by `substeps` physics steps (one launch when graph-captured)."""
        self._substep_graph()

    def _torch_capturing(self) -> bool:
        return self.wp_device.is_cuda and torch.cuda.is_current_stream_capturing()

    def _torch_stream(self) -> wp.ScopedStream:
        """Run Warp work on torch's current (capturing) stream, with no cross-stream events inside the capture."""
        stream = self.capture_stream or wp.stream_from_torch(torch.cuda.current_stream(self.torch_device))
        return wp.ScopedStream(stream, sync_enter=False, sync_exit=False)

    def _warm_up(self) -> None:
        """One eager pass loads every module the substep graph uses; the state is put back as it was."""
        state = (self.qpos.clone(), self.qvel.clone())
        self._substeps()
        self.qpos.copy_(state[0])
        self.qvel.copy_(state[1])
        self.forward()

    def forward(self) -> None:
        """Recompute derived quantities (kinematics, sensors) from qpos/qvel for every world."""
        with wp.ScopedDevice(self.wp_device):
            mjw.forward(self.model, self.data)

    # -- Jacobians and mass matrix (end-effector controllers) --------------------------------------------------------
    def _launch_now(self, launch: Callable[[], None]) -> None:
        """Run Warp launches eagerly, or on torch's stream while torch captures the step."""
        with wp.ScopedDevice(self.wp_device):
            if self._torch_capturing():
                with self._torch_stream():
                    launch()
            else:
                launch()

    def site_jacobian(self, site_id: int) -> torch.Tensor:
        """(N, 6, nv) Jacobian of site `site_id` at the current qpos (`mjw.jac` after kinematics), world frame."""
        if site_id not in self._site_jacobians:
            n, nv = self.num_worlds, self.mj_model.nv
            with wp.ScopedDevice(self.wp_device):
                body = wp.array(np.full(n, self.mj_model.site_bodyid[site_id], dtype=np.int32), dtype=int)
                arrays = (wp.zeros(n, dtype=wp.vec3), body, wp.zeros((n, 3, nv), dtype=float),
                          wp.zeros((n, 3, nv), dtype=float))
            self._site_jacobians[site_id] = (*arrays, *(wp.to_torch(a) for a in arrays[2:]))
        point, body, jacp, jacr, jacp_t, jacr_t = self._site_jacobians[site_id]

        def launch() -> None:
            mjw.kinematics(self.model, self.data)
            mjw.com_pos(self.model, self.data)
            wp.launch(_site_point_kernel, dim=self.num_worlds, inputs=[self.data.site_xpos, site_id], outputs=[point])
            mjw.jac(self.model, self.data, jacp, jacr, point, body)

        self._launch_now(launch)
        return torch.cat([jacp_t, jacr_t], dim=1)

    def mass_matrix(self) -> torch.Tensor:
        """(N, nv, nv) joint-space inertia at the current qpos (`mjw.crb` after kinematics), from its CSR form."""

        def launch() -> None:
            mjw.kinematics(self.model, self.data)
            mjw.com_pos(self.model, self.data)
            mjw.crb(self.model, self.data)

        self._launch_now(launch)
        nv = self.mj_model.nv
        lower = wp.to_torch(self.data.M)  # (N, nC): row by row, the lower triangle with the diagonal
        dense = torch.zeros(self.num_worlds, nv, nv, device=self.torch_device)
        rows, cols = self._mass_index
        dense[:, cols, rows] = lower
        dense[:, rows, cols] = lower
        return dense

    def reset_worlds(self, mask: torch.Tensor) -> None:
        """Reset the worlds where `mask` (num_worlds,) is True to the model defaults (qpos0, zero velocity, ...).

        Derived quantities of those worlds are stale afterwards; callers write their own qpos/qvel next.
        """
        self._reset_mask.copy_(mask)
        d = self.data
        stream = self._torch_stream().stream if self._torch_capturing() else None
        wp.launch(
            _reset_worlds_kernel,
            dim=self.num_worlds,
            inputs=[self._reset_mask_wp, self.model.qpos0],
            outputs=[d.time, d.qpos, d.qvel, d.qacc, d.qacc_warmstart, d.qfrc_applied, d.ctrl, d.act, d.act_dot,
                     d.sensordata, d.xfrc_applied, d.overflow],
            device=self.wp_device,
            stream=stream,
        )

    def buffer_overflow(self) -> torch.Tensor:
        """(num_worlds,) bool: worlds whose contact/constraint buffers overflowed since their last reset."""
        return (self.overflow & BUFFER_OVERFLOW_BITS) != 0

    def diverged(self) -> torch.Tensor:
        """(num_worlds,) bool: worlds whose accelerations went bad (MuJoCo's BADQACC) since their last reset."""
        return (self.overflow & DIVERGED_BITS) != 0

    def close(self) -> None:
        """Release the graph and device arrays now instead of at garbage collection."""
        self._substep_graph.release()
        for name in ("qpos", "qvel", "ctrl", "actuator_force", "sensordata", "xpos", "xquat", "xfrc_applied",
                     "mocap_pos", "mocap_quat", "overflow", "_reset_mask"):
            setattr(self, name, None)
        self._site_jacobians = {}
        self.model = None
        self.data = None
        self._reset_mask_wp = None
        gc.collect()
        if self.wp_device.is_cuda:
            torch.cuda.empty_cache()
