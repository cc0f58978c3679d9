"""Rough ground (`task.terrain.type=rough`, issue #28 item 2): the heightfield, heights above it, worlds kept on
their tiles, the curriculum, and both engines on it.
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest
import torch
import warp as wp

from isaacgym_envs import make, terrain
from isaacgym_envs.config import TerrainConfig
from isaacgym_envs.sim import make_simulation
from isaacgym_envs.utils.errors import ConfigError
from tests.conftest import run_train

N = 8
# A small map: 3 levels x 2 tiles of 4 m, difficulty 0, 0.5, 1 with bumps up to 0.3 m.
SMALL = TerrainConfig(type="rough", levels=3, tiles=2, tile_size=[4.0, 4.0], max_height=0.3, border=0.5,
                      promote_distance=1.5)
SMALL_OVERRIDES = ["task.terrain.type=rough", "task.terrain.levels=3", "task.terrain.tiles=2",
                   "task.terrain.tile_size=[4.0,4.0]", "task.terrain.max_height=0.3", "task.terrain.border=0.5",
                   "task.terrain.promote_distance=1.5"]


def build(task: str, physics: str = "mujoco", *overrides: str, num_envs: int = N, seed: int = 0):
    return make(task=task, num_envs=num_envs, sim_device="cpu", rl_device="cpu", seed=seed,
                overrides=[f"physics={physics}", *SMALL_OVERRIDES, *overrides])


@pytest.fixture(scope="module")
def ant():
    task = build("Ant")
    yield task
    task.close()


# -- the heightfield --------------------------------------------------------------------------------------------------
def test_the_heightfield_is_in_the_model_with_the_requested_size_and_difficulty(ant):
    m = ant.mj_model
    hfield = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_HFIELD, terrain.HFIELD_NAME)
    assert m.nhfield == 1 and hfield == 0
    np.testing.assert_allclose(m.hfield_size[0, :2], [2 * 4.0 / 2, 3 * 4.0 / 2])  # tiles x 4 m by levels x 4 m
    assert (m.hfield_nrow[0], m.hfield_ncol[0]) == (3 * 40 + 1, 2 * 40 + 1)  # 0.1 m cells
    heights = ant.terrain.grid.heights
    for level, difficulty in enumerate([0.0, 0.5, 1.0]):
        rows = heights[level * 40 + 1:(level + 1) * 40]  # the level's own rows (edges are shared with neighbours)
        assert float(rows.min()) >= 0.0
        assert float(rows.max()) <= difficulty * 0.3 + 1e-6
        if difficulty > 0:
            assert float(rows.max()) > 0.8 * difficulty * 0.3  # the bumps use the range
    floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    assert m.geom_contype[floor] == 0 and m.geom_conaffinity[floor] == 0  # the plane no longer collides


def test_flat_is_the_default_and_adds_nothing():
    task = make(task="Ant", num_envs=2, sim_device="cpu", rl_device="cpu", overrides=["physics=mujoco"])
    try:
        assert task.cfg.terrain.type == "flat" and task.terrain is None and task.mj_model.nhfield == 0
        robot = task.robot
        assert robot.height().data_ptr() == robot.root_pos_w[:, 2].data_ptr()  # the same view: nothing computed
    finally:
        task.close()


def test_ground_height_is_exactly_mujocos_heightfield(ant):
    """`height_at` against a ray cast straight down onto the heightfield (MuJoCo C), at random points of the map."""
    m = ant.mj_model
    data = mujoco.MjData(m)
    data.qpos[:3] = [100.0, 100.0, 5.0]  # the robot off the map, out of the rays' way
    mujoco.mj_forward(m, data)
    rng = np.random.default_rng(0)
    points = rng.uniform([-3.9, -5.9], [3.9, 5.9], (200, 2))
    geom = np.zeros(1, np.int32)
    ray = [10.0 - mujoco.mj_ray(m, data, np.array([x, y, 10.0]), np.array([0.0, 0.0, -1.0]), None, 1, -1, geom)
           for x, y in points]
    ours = ant.terrain.grid.height_at(torch.tensor(points, dtype=torch.float32))
    np.testing.assert_allclose(ours.numpy(), ray, atol=1e-5)


@pytest.mark.parametrize("engine", ["mujoco", "warp"])
def test_a_dropped_ball_rests_on_the_heightfield_not_on_the_plane(engine):
    """Six worlds drop a small ball at different points of a 0.2 m-bump map: each comes to rest on the ground
    under it (its lowest point within 3 mm of `height_at` there: the contact is along the slope's normal and a
    little soft), not at z = 0."""
    cfg = dataclasses.replace(SMALL, levels=2, tiles=1, difficulty=[1.0, 1.0], max_height=0.2, promote_distance=1.0)
    radius = 0.03
    spec = mujoco.MjSpec.from_string(f"""<mujoco><option timestep="0.004"/><worldbody>
        <geom name="floor" type="plane" size="0 0 0.1"/><body name="ball" pos="0 0 1"><freejoint/>
        <geom type="sphere" size="{radius}" mass="0.1" condim="6" friction="1 0.05 0.05"/></body>
        </worldbody></mujoco>""")
    terrain.add_to_spec(spec, cfg, "drop")
    m = spec.compile()
    grid = terrain.TerrainGrid(cfg, m, torch.device("cpu"))
    sim = make_simulation(engine, m, 6, "cpu", 1)
    xy = torch.tensor([[-0.7, -3.1], [0.3, -2.2], [1.1, -0.4], [-1.3, 0.6], [0.2, 1.7], [1.5, 3.2]])
    sim.qpos[:, :2] = xy
    sim.qpos[:, 2] = grid.height_at(xy) + 0.2
    sim.qpos[:, 3] = 1.0
    for _ in range(500):  # 2 s
        sim.step()
    ground = grid.height_at(sim.qpos[:, :2])
    assert float(ground.min()) > 0.05  # the ground under every ball is well above the plane
    gap = sim.qpos[:, 2] - radius - ground
    assert float(gap.abs().max()) < 3e-3, gap
    assert float(sim.qvel[:, :3].norm(dim=-1).max()) < 0.02  # at rest
    sim.close()


# -- heights and tiles ------------------------------------------------------------------------------------------------
def test_a_torso_low_over_a_hill_has_fallen(ant):
    """On a hill the torso's world z is above terminationHeight while it lies 0.1 m over the ground: the
    termination uses the height above the ground under it, and the observation reports that height."""
    ant.reset()
    hill = 0.25
    ant.terrain.grid.heights += hill  # raise the whole map (the physics is not stepped here)
    try:
        ant.robot.root_pos_w[:, 2] = ant.terrain.ground_height() + 0.1
        assert bool((ant.robot.root_pos_w[:, 2] > ant.env_cfg.terminationHeight).all())
        ant.compute_reward()
        assert bool(ant.reset_buf.all())
        ant.compute_observations()
        torch.testing.assert_close(ant.obs_buf[:, ant.obs_slices["torso_height"]].squeeze(-1), torch.full((N,), 0.1))
    finally:
        ant.terrain.grid.heights -= hill


def test_worlds_spawn_on_their_tile_above_its_ground(ant):
    ant.reset()
    grid = ant.terrain.grid
    centre = grid.tile_centre[ant.terrain.level, ant.terrain.tile]
    torch.testing.assert_close(ant.robot.root_pos_w[:, :2], centre)
    clearance = ant.robot.root_pos_w[:, 2] - grid.spawn_height[ant.terrain.level, ant.terrain.tile]
    torch.testing.assert_close(clearance, torch.full((N,), ant.env_cfg.startHeight))


def test_worlds_never_leave_their_levels_row(ant):
    """Every root is driven at 4 m/s in its own direction for 300 control steps (MuJoCo C): an episode ends (as a
    time-out) at the border of its level's row of tiles, so after every step each root is on its own level's row,
    the border was hit, and a root going along x crossed onto the row's next tile (the same difficulty)."""
    ant.reset()
    angle = torch.arange(N) * (2 * torch.pi / N)
    velocity = 4.0 * torch.stack([torch.cos(angle), torch.sin(angle)], -1)
    grid = ant.terrain.grid
    border_ends, crossed = 0, 0
    for _ in range(300):
        ant.robot.root_lin_vel_w[:, :2] = velocity
        _, _, dones, extras = ant.step(torch.zeros(N, ant.num_actions))
        level = ant.terrain.level
        low = grid.tile_centre[level, 0] - grid.tile_size / 2  # the corners of each world's row
        high = grid.tile_centre[level, -1] + grid.tile_size / 2
        xy = ant.robot.root_pos_w[:, :2]
        assert bool(((xy > low) & (xy < high)).all())
        off_spawn_tile = (xy - ant.terrain.spawn_xy_w).abs() > grid.tile_size / 2
        crossed += int((off_spawn_tile[:, 0] & ~off_spawn_tile[:, 1]).sum())
        border_ends += int((extras["time_outs"] & (ant.progress_buf == 0)).sum())
    assert border_ends >= N  # each world reached its border at least once
    assert crossed > 0


# -- difficulty 0 and the curriculum -----------------------------------------------------------------------------------
SHAPES_XML = """<mujoco><option timestep="0.004"/><worldbody><geom name="floor" type="plane" size="0 0 0.1"/>
<body pos="0 0 0.3" euler="20 30 0"><freejoint/><geom type="box" size="0.1 0.07 0.05" mass="1"/></body>
<body pos="1 0 0.3" euler="20 30 0"><freejoint/><geom type="capsule" size="0.04 0.1" mass="1"/></body>
<body pos="0 1 0.3"><freejoint/><geom type="sphere" size="0.05" mass="1"/></body>
</worldbody></mujoco>"""


def test_difficulty_zero_is_the_flat_ground():
    """At difficulty 0 the heightfield is the plane z = 0: its heights are all 0, and a box, a capsule and a sphere
    dropped tumbling onto it come to rest at the heights they rest at on the flat floor (within 0.5 mm; where they
    end up in x, y differs, as the tumble is chaotic), MuJoCo C."""
    cfg = dataclasses.replace(SMALL, difficulty=[0.0, 0.0])
    spec = mujoco.MjSpec.from_string(SHAPES_XML)
    terrain.add_to_spec(spec, cfg, "shapes")
    rough, flat = spec.compile(), mujoco.MjModel.from_xml_string(SHAPES_XML)
    assert float(terrain.TerrainGrid(cfg, rough, torch.device("cpu")).heights.abs().max()) == 0.0
    rest = []
    for model in (flat, rough):
        sim = make_simulation("mujoco", model, 1, "cpu", 1)
        for _ in range(250):  # 1 s
            sim.step()
        rest.append(sim.qpos[0, [2, 9, 16]].clone())
        assert float(sim.qvel[0, [2, 8, 14]].abs().max()) < 1e-2  # settled vertically (the capsule may roll)
        sim.close()
    np.testing.assert_allclose(rest[0], [0.05, 0.04, 0.05], atol=1e-3)  # half the box, the capsule's radius, ...
    np.testing.assert_allclose(rest[1], rest[0], atol=5e-4)


def test_the_curriculum_promotes_worlds_that_walk_and_demotes_those_that_fall(ant):
    ant.reset()
    t = ant.terrain
    t.level.copy_(torch.tensor([0, 1, 1, 2, 0, 1, 2, 1]))
    walked = torch.tensor([True, True, False, True, False, False, False, False])
    fell = torch.tensor([False, False, True, False, True, False, True, False])
    offset = torch.where(walked, 1.6, 0.5)  # promote_distance is 1.5 m
    ant.robot.root_pos_w[:, 0] = t.spawn_xy_w[:, 0] + offset
    ant.robot.root_pos_w[:, 1] = t.spawn_xy_w[:, 1]
    ant.progress_buf.fill_(50)
    ant.reset_buf.copy_(fell)
    ant.timeout_buf.copy_(~fell)
    mask = torch.ones(N, dtype=torch.bool)
    mask[7] = False  # not reset: keeps its level
    before = ant.pop_log_scalars()["terrain/difficulty_mean"]
    ant.reset_envs(mask)
    level = t.level.tolist()
    assert level[0] == 1 and level[1] == 2  # walked far enough: up
    assert level[2] == 0 and level[4] == 0 and level[6] == 1  # fell short: down (never below 0)
    assert level[5] == 1 and level[7] == 1  # timed out short of it / not reset: unchanged
    assert 0 <= level[3] < 3  # passed the last level: a random one
    scalars = ant.pop_log_scalars()
    # Moves only: world 4 fell at level 0 and stays there, so it is no level_down (worlds 2 and 6 are).
    assert scalars["terrain/level_ups"] == 3.0 and scalars["terrain/level_downs"] == 2.0
    assert scalars["terrain/difficulty_mean"] == pytest.approx(float(t.difficulty().mean()))
    assert before == pytest.approx(float(torch.tensor([0, 1, 1, 2, 0, 1, 2, 1]).float().mean() / 2))
    torch.testing.assert_close(ant.robot.root_pos_w[mask, :2], t.grid.tile_centre[t.level, t.tile][mask])


def test_without_curriculum_levels_are_drawn_at_random():
    task = build("Ant", "mujoco", "task.terrain.curriculum=false", num_envs=64)
    try:
        task.reset()
        assert set(task.terrain.level.tolist()) == {0, 1, 2}
    finally:
        task.close()


def test_a_resumed_run_puts_its_worlds_back_on_the_checkpoints_levels(ant):
    """get_env_state / set_env_state (rl_games saves and restores them with the checkpoint): the levels and tiles
    come back and the next reset spawns every world there; another num_envs draws from the saved (level, tile)
    pairs; a flat-ground run skips the terrain part with a note."""
    ant.reset()
    ant.terrain.level.copy_(torch.tensor([2, 2, 1, 2, 0, 2, 1, 2]))
    state = ant.get_env_state()
    saved = list(zip(state["terrain"]["level"].tolist(), state["terrain"]["tile"].tolist()))
    resumed = build("Ant", seed=1)
    wider = build("Ant", num_envs=32, seed=2)
    flat = make(task="Ant", num_envs=N, sim_device="cpu", rl_device="cpu", overrides=["physics=mujoco"])
    try:
        assert resumed.terrain.level.tolist() != [2, 2, 1, 2, 0, 2, 1, 2]  # a fresh run starts at level 0
        resumed.set_env_state(state)
        resumed.reset()  # rl_games resets every world before a resumed run's first step
        t = resumed.terrain
        assert t.level.tolist() == [2, 2, 1, 2, 0, 2, 1, 2]
        torch.testing.assert_close(resumed.robot.root_pos_w[:, :2], t.grid.tile_centre[t.level, t.tile])
        wider.set_env_state(state)
        pairs = set(zip(wider.terrain.level.tolist(), wider.terrain.tile.tolist()))
        assert pairs <= set(saved) and len({level for level, _ in pairs}) > 1
        flat.set_env_state(state)  # prints a note, changes nothing
        assert flat.get_env_state() == {}
    finally:
        for task in (resumed, wider, flat):
            task.close()


# -- both engines ------------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("engine", ["batch", "rollout"])
def test_one_step_on_rough_ground_agrees_between_engines(engine):
    """Ant on the middle level (0.15 m bumps): 20 control steps, each from the MuJoCo C world's state (and its tile)
    copied into the Warp world. The engines find the same heightfield contacts except that MuJoCo Warp keeps at most
    a few per geom pair where MuJoCo C keeps one per touched prism, so they differ by millimetres where a foot spans
    several prisms: most world-steps agree to 2 mm in qpos (70% measured on the batch engine), every one to 10 cm."""
    mujoco_c, warp = build("Ant", "mujoco", f"mujoco_engine={engine}", num_envs=4), build("Ant", "warp", num_envs=4)
    try:
        for task in (mujoco_c, warp):
            task.terrain.level.fill_(1)
            task.reset()
        torch.testing.assert_close(warp.sim.qpos, mujoco_c.sim.qpos, rtol=0, atol=0)  # the same tiles and draws
        generator = torch.Generator().manual_seed(1)
        errors = []
        for _ in range(20):
            for attribute in ("progress_buf", "actions", "potentials", "prev_potentials"):
                getattr(warp, attribute).copy_(getattr(mujoco_c, attribute))
            for attribute in ("level", "tile", "spawn_xy_w", "start_pos_w"):
                getattr(warp.terrain, attribute).copy_(getattr(mujoco_c.terrain, attribute))
            warp.sim.qpos.copy_(mujoco_c.sim.qpos)
            warp.sim.qvel.copy_(mujoco_c.sim.qvel)
            if hasattr(mujoco_c.sim, "qacc_warmstart"):  # the batch engine's solver warm start: the state's too
                wp.to_torch(warp.sim.data.qacc_warmstart).copy_(mujoco_c.sim.qacc_warmstart)
            actions = torch.rand(4, warp.num_actions, generator=generator) * 2 - 1
            _, _, done_c, _ = mujoco_c.step(actions)
            _, _, done_w, _ = warp.step(actions)
            same = ~(done_c | done_w)  # a reset draws a new tile and pose: compare the stepped worlds
            errors.append((warp.sim.qpos - mujoco_c.sim.qpos).abs().amax(-1)[same])
        errors = torch.cat(errors)
        # The largest measured: 6.3 cm on the batch engine, whose solver starts warm (as Warp's); under 5 cm on rollout
        assert errors.numel() >= 40 and float(errors.max()) < 0.1, errors
        assert float((errors < 2e-3).float().mean()) >= 0.6, errors
    finally:
        mujoco_c.close()
        warp.close()


# -- config errors -----------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("values, message", [
    ({"type": "hills"}, "task.terrain.type='hills' is not allowed; allowed: flat, rough"),
    ({"difficulty": [0.5, 1.5]}, "task.terrain.difficulty=[0.5, 1.5] is not allowed"),
    ({"tile_size": [1.5, 8.0]}, "task.terrain.tile_size=[1.5, 8.0] is not allowed"),
    ({"start_level": 10}, "task.terrain.start_level=10 is not allowed: it must be in 0..9"),
    ({"promote_distance": 28}, "task.terrain.promote_distance=28 is not allowed: it must be at most 27 m"),
])
def test_bad_terrain_values_are_one_line_errors(values, message):
    with pytest.raises(ConfigError, match=message.replace("[", r"\[").replace("]", r"\]").replace(".", r"\.")):
        TerrainConfig(**values)


def test_rough_ground_on_a_task_without_a_floor_is_one_line_through_train_py():
    """The same override as on Ant (no `+`: the task's YAML has a terrain block), answered by its schema before the
    model is built, in words a user knows (not VecTask internals)."""
    result = run_train("task=Cartpole", "num_envs=2", "max_iterations=1", "physics=mujoco", "task.terrain.type=rough")
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [
        "error: task.terrain.type='rough' is not allowed for Cartpole: its model has no floor for the ground to "
        "replace; allowed: flat (cfg/task/Cartpole.yaml)"]


@pytest.mark.parametrize("physics", ["mujoco", "warp"])
def test_a_step_on_rough_ground_makes_no_host_sync(physics):
    """The CPU stand-in for CUDA-graph capture of the rough-ground step: height lookups, tile-border time-outs and
    the curriculum's moves at reset read nothing back to the host (with randomization on too)."""
    from test_no_host_sync import host_syncs_forbidden

    task = build("Ant", physics, "randomize=True", num_envs=4)
    try:
        task.reset()
        actions = torch.rand(task.num_envs, task.num_actions) * 2 - 1
        task.progress_buf[0] = task.max_episode_length - 1  # world 0 times out in the guarded steps
        task.terrain.level[1] = 0
        task.robot.root_pos_w[1, 0] += 6.0  # world 1 past its row's border: a time-out there, and a promotion
        with host_syncs_forbidden():
            for _ in range(3):
                task.step(actions)
        assert int(task.progress_buf[0]) == 2 and int(task.progress_buf[1]) == 2
        assert int(task.terrain.level[1]) == 1
    finally:
        task.close()
