"""physics=mujoco on `mujoco.batch` (`mujoco_engine=batch`, the default): each world is one MjData stepped by
`mj_step`, so its state, warm start and `actuator_force` are those of a plain MuJoCo loop; randomized fields are
Batch's per-world rows; and the engine choice is one config key with a one-line error."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
import torch

from isaacgym_envs import make
from isaacgym_envs.sim import make_simulation
from isaacgym_envs.utils.errors import ConfigError
from tests.conftest import ROOT, run_train


def ant() -> mujoco.MjModel:
    m = mujoco.MjModel.from_xml_path(str(ROOT / "assets" / "ant.xml"))
    m.opt.timestep = 0.0083
    return m


def test_each_world_steps_as_a_plain_mj_step_loop_warm_start_and_forces_included():
    """Three control steps of 2 substeps from rest: qpos, the solver's warm start and actuator_force of every world
    are those of one MjData stepped by mj_step (rounded to float32 between control steps, as the views are)."""
    m, n = ant(), 4
    sim = make_simulation("mujoco", m, n, "cpu", 2, threads=2)
    assert sim.mujoco_engine == "batch"
    ctrl = torch.rand(3, n, m.nu, generator=torch.Generator().manual_seed(0)) * 2 - 1
    for k in range(3):
        sim.ctrl.copy_(ctrl[k])
        sim.step()
    for world in range(n):
        data = mujoco.MjData(m)
        for k in range(3):
            data.qpos[:], data.qvel[:] = data.qpos.astype(np.float32), data.qvel.astype(np.float32)
            data.ctrl[:] = ctrl[k, world].double().numpy()
            for _ in range(2):
                mujoco.mj_step(m, data)
        assert np.array_equal(sim.qpos[world].numpy(), data.qpos.astype(np.float32))
        assert np.array_equal(sim.qacc_warmstart[world].numpy(), data.qacc_warmstart)
        assert np.array_equal(sim.actuator_force[world].numpy(), data.actuator_force.astype(np.float32))
    assert sim.qacc_warmstart.abs().sum() > 0  # the legs touch the floor: the warm start is not trivially zero
    mask = torch.tensor([False, True, False, False])
    sim.reset_worlds(mask)
    assert (sim.qacc_warmstart[1] == 0).all() and (sim.qacc_warmstart[~mask] != 0).any()
    sim.close()


def test_randomized_fields_are_per_world_rows_of_one_batch():
    """A world's own friction and gravity (Batch's expanded fields, written through model_field) change that world
    only; the batch holds no MjModel per world."""
    m, n = ant(), 3
    sim = make_simulation("mujoco", m, n, "cpu", 2, threads=1, batch_sizes={"gravity": n, "geom_friction": n})
    assert sim.model_field("gravity").shape == (n, 3) and sim.model_field("dof_damping").shape[0] == 1
    sim.model_field("gravity")[2] = torch.tensor([0.0, 0.0, 9.81])  # world 2 falls up
    for _ in range(5):
        sim.step()
    assert sim.qvel[2, 2] > 0 > sim.qvel[0, 2] and torch.equal(sim.qpos[0], sim.qpos[1])
    assert not hasattr(sim, "_models")
    sim.close()


@pytest.mark.parametrize("engine", ["batch", "rollout"])
def test_the_engine_is_chosen_by_mujoco_engine(engine):
    task = make(task="Cartpole", num_envs=2, sim_device="cpu", rl_device="cpu",
                overrides=["physics=mujoco", f"mujoco_engine={engine}"])
    try:
        assert task.sim.mujoco_engine == engine and task.cfg.sim.mujoco_engine == engine
    finally:
        task.close()


def test_a_bad_mujoco_engine_is_one_line():
    proc = run_train("task=Cartpole", "num_envs=4", "mujoco_engine=mjx")
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == ["error: mujoco_engine='mjx' is not allowed; allowed: batch, rollout"]
    with pytest.raises(ConfigError, match=r"^task.sim.mujoco_engine='x' is not allowed; allowed: batch, rollout"):
        make(task="Cartpole", num_envs=2, sim_device="cpu", rl_device="cpu", overrides=["+task.sim.mujoco_engine=x"])
