"""The mixed map in the tasks (issue #38 items 3 and 6): the height scan against MuJoCo's ray casts, the curriculum
relative to a commanded distance, IsaacGymEnvs' terrain block through its own YAML layout, and a step of every floor
task on it on both engines with no host sync.
"""

from __future__ import annotations

import shutil

import mujoco
import numpy as np
import pytest
import torch

from isaacgym_envs import compose, make, terrain
from isaacgym_envs.utils.errors import ConfigError
from tests.conftest import ROOT

N = 8
# 3 levels x 8 columns (one or two of each type, stepping stones included) of 5 x 4 m, a 1 m border
MIXED = ["task.terrain.type=mixed", "task.terrain.numLevels=3", "task.terrain.numTerrains=8",
         "task.terrain.mapLength=4.0", "task.terrain.mapWidth=5.0", "task.terrain.borderSize=1.0",
         "task.terrain.terrainProportions=[0.125,0.125,0.25,0.25,0.125,0.125]"]


def build(task: str, physics: str = "mujoco", *overrides: str, num_envs: int = N):
    return make(task=task, num_envs=num_envs, sim_device="cpu", rl_device="cpu", seed=0,
                overrides=[f"physics={physics}", *MIXED, *overrides])


@pytest.fixture(scope="module")
def ant():
    task = build("Ant")
    yield task
    task.close()


# -- the height scan ---------------------------------------------------------------------------------------------------
def _random_bases(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(n, 3) positions over the map's tiles and (n, 4) w x y z orientations: any yaw, roll and pitch up to 0.3 rad."""
    pos = np.column_stack([rng.uniform(-19.0, 19.0, n), rng.uniform(-5.5, 5.5, n), rng.uniform(0.3, 1.0, n)])
    quats = np.zeros((n, 4))
    for k, (yaw, pitch, roll) in enumerate(zip(rng.uniform(-np.pi, np.pi, n), *rng.uniform(-0.3, 0.3, (2, n)))):
        parts = [np.zeros(4) for _ in range(3)]
        for part, axis, angle in zip(parts, np.eye(3)[::-1], (yaw, pitch, roll)):
            mujoco.mju_axisAngle2Quat(part, axis, angle)
        yaw_pitch = np.zeros(4)
        mujoco.mju_mulQuat(yaw_pitch, parts[0], parts[1])
        mujoco.mju_mulQuat(quats[k], yaw_pitch, parts[2])
    return pos, quats


def _scan_points_w(pos: np.ndarray, quats: np.ndarray) -> np.ndarray:
    """(n, P, 2) IsaacGymEnvs' measured points around each base, turned with MuJoCo by the yaw-only quaternion
    (quat_apply_yaw: x and y parts zeroed, renormalized), float64."""
    grid = np.array([[x, y, 0.0] for x in terrain.MEASURED_POINTS_X for y in terrain.MEASURED_POINTS_Y])
    out = np.zeros((len(pos), len(grid), 2))
    for k, quat in enumerate(quats):
        yaw = np.array([quat[0], 0.0, 0.0, quat[3]]) / np.hypot(quat[0], quat[3])
        for p, point in enumerate(grid):
            turned = np.zeros(3)
            mujoco.mju_rotVecQuat(turned, point, yaw)
            out[k, p] = pos[k, :2] + turned[:2]
    return out


def _ray_heights(model: mujoco.MjModel, xy: np.ndarray) -> np.ndarray:
    """The ground's z under each point of `xy` (..., 2): a ray cast straight down onto the heightfield (MuJoCo C)."""
    data = mujoco.MjData(model)
    data.qpos[:3] = [500.0, 500.0, 5.0]  # the robot off the map, out of the rays' way
    mujoco.mj_forward(model, data)
    geom = np.zeros(1, np.int32)
    flat = xy.reshape(-1, 2)
    hits = [20.0 - mujoco.mj_ray(model, data, np.array([x, y, 20.0]), np.array([0.0, 0.0, -1.0]), None, 1, -1, geom)
            for x, y in flat]
    return np.array(hits).reshape(xy.shape[:-1])


def test_the_exact_height_scan_is_what_ray_casts_find(ant):
    """At 24 random base poses (any yaw, tilted), the 140 points of IsaacGymEnvs' grid: root z minus the ground
    under each point as a ray cast down onto MuJoCo's heightfield finds it, with the points turned by MuJoCo's
    rotation of the yaw-only quaternion. The scan's float32 points are a few um off the float64 ones, which moves
    the height on a hole's wall (10 m over a 0.1 m cell): the tolerance grows with the ground's slope there."""
    pos, quats = _random_bases(np.random.default_rng(0), 24)
    points = _scan_points_w(pos, quats)
    ground = _ray_heights(ant.mj_model, points)
    expected = pos[:, 2:3] - ground
    scan = ant.terrain.height_scan(torch.tensor(pos, dtype=torch.float32), torch.tensor(quats, dtype=torch.float32),
                                   terrain.MEASURED_POINTS_X, terrain.MEASURED_POINTS_Y, sampling="exact")
    assert scan.shape == (24, 140)
    step = 1e-5  # m
    slope = np.maximum(*(np.abs(_ray_heights(ant.mj_model, points + offset) - ground) / step
                         for offset in ([step, 0.0], [0.0, step])))
    error = np.abs(scan.numpy() - expected)
    assert (error <= 2e-5 + 1e-5 * slope).all(), error.max()
    assert float(np.median(error)) < 1e-6 and (slope < 10).mean() > 0.9
    assert np.ptp(expected) > 1.0  # the points saw pits, stairs and holes, not only flat ground


@pytest.mark.parametrize("sampling, neighbours", [("isaacgymenvs", [(1, 1)]), ("legged_gym", [(1, 0), (0, 1)])])
def test_the_default_height_scan_reads_height_samples_as_isaacgymenvs(ant, sampling, neighbours):
    """IsaacGymEnvs 1.5.1's get_heights: the sample at each point's truncated grid index (ray casts at the samples
    give their heights), and the lower of it and the sample one up and right (legged_gym: the lower of it and the
    samples one right and one up). Points within 1e-3 samples of a grid line are left out (float32 vs float64)."""
    model = ant.mj_model
    pos, quats = _random_bases(np.random.default_rng(1), 24)
    points = _scan_points_w(pos, quats)
    hfield = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, terrain.HFIELD_NAME)
    size = model.hfield_size[0]
    origin = model.geom_pos[hfield, :2] - size[:2]
    spacing = 2 * size[:2] / (np.array([model.hfield_ncol[0], model.hfield_nrow[0]]) - 1)
    index = (points - origin) / spacing
    clear = (np.abs(index - np.round(index)) > 1e-3).all(-1)
    node = np.trunc(index)
    samples = [_ray_heights(model, origin + (node + offset) * spacing) for offset in [(0, 0), *neighbours]]
    expected = pos[:, 2:3] - np.minimum.reduce(samples)
    scan = ant.terrain.height_scan(torch.tensor(pos, dtype=torch.float32), torch.tensor(quats, dtype=torch.float32),
                                   terrain.MEASURED_POINTS_X, terrain.MEASURED_POINTS_Y, sampling=sampling)
    assert clear.mean() > 0.95
    np.testing.assert_allclose(scan.numpy()[clear], expected[clear], atol=5e-5)


def test_the_scan_turns_with_the_base_and_takes_tensors(ant):
    pos = torch.tensor([[0.3, 0.4, 0.6]] * 2)
    quarter = torch.tensor([[1.0, 0.0, 0.0, 0.0], [np.cos(np.pi / 4), 0.0, 0.0, np.sin(np.pi / 4)]],
                           dtype=torch.float32)
    x, y = torch.tensor([0.5, 1.0]), torch.tensor([0.0])
    turned = ant.terrain.height_scan(pos, quarter, x, y, sampling="exact")
    ahead = ant.terrain.grid.height_at(torch.tensor([[0.8, 0.4], [1.3, 0.4], [0.3, 0.9], [0.3, 1.4]]))
    torch.testing.assert_close(turned.flatten(), 0.6 - ahead)  # +x in the base's frame is +y after a quarter turn
    with pytest.raises(ValueError, match="sampling='bilinear' is not allowed; allowed: isaacgymenvs, legged_gym"):
        ant.terrain.height_scan(pos, quarter, x, y, sampling="bilinear")


@pytest.mark.parametrize("sampling", ["exact", "isaacgymenvs", "legged_gym"])
def test_a_world_gone_non_finite_reads_the_maps_edge_not_outside_it(ant, sampling):
    # A NaN base position once became an out-of-range index: on CUDA a device-side assert that ended the training
    # (AnymalTerrain, 4096 worlds, H200). Its scan must stay inside the map until the health check resets it.
    pos = torch.tensor([[float("nan"), 0.4, 0.6], [float("inf"), float("-inf"), 0.6], [0.3, 0.4, 0.6]])
    quat = torch.tensor([[1.0, 0.0, 0.0, 0.0]] * 3)
    scan = ant.terrain.height_scan(pos, quat, terrain.MEASURED_POINTS_X, terrain.MEASURED_POINTS_Y, sampling=sampling)
    assert scan.shape == (3, len(terrain.MEASURED_POINTS_X) * len(terrain.MEASURED_POINTS_Y))
    assert torch.isfinite(scan[1:]).all()
    reference = ant.terrain.height_scan(pos[2:], quat[2:], terrain.MEASURED_POINTS_X, terrain.MEASURED_POINTS_Y,
                                        sampling=sampling)
    torch.testing.assert_close(scan[2:], reference)


# -- the curriculum ----------------------------------------------------------------------------------------------------
CASES = {  # world: (level, distance walked m, commanded distance m, finished, fell)
    "walked past half a tile": (1, 2.5, 10.0, True, False),  # up (mapLength / 2 = 2 m), though short of 0.25 x 10
    "short of a quarter of the command": (1, 1.0, 8.0, True, False),  # down
    "a quarter of a short command": (1, 1.0, 2.0, True, False),  # stays
    "short at level 0": (0, 1.0, 8.0, True, False),  # stays: no level below
    "told to stand": (1, 0.0, 0.0, True, False),  # stays
    "passed the last level": (2, 2.5, 10.0, True, False),  # a random level
    "fell after walking far": (1, 2.5, 10.0, True, True),  # up: the commanded rule ignores falls
    "never stepped": (1, 0.0, 8.0, False, False),  # stays
}


def _set_up(ant, cases: dict) -> tuple[torch.Tensor, ...]:
    t = ant.terrain
    level, distance, command, finished, fell = (torch.tensor(v) for v in zip(*cases.values()))
    t.level.copy_(level)
    t.spawn_xy_w.copy_(t.grid.tile_centre[t.level, t.tile])
    ant.robot.root_pos_w[:, :2] = t.spawn_xy_w + torch.stack([distance, torch.zeros(N)], -1)
    return command, finished, fell


def test_the_curriculum_moves_levels_relative_to_the_commanded_distance(ant):
    ant.reset()
    t = ant.terrain
    tiles = t.tile.clone()
    command, finished, fell = _set_up(ant, CASES)
    ant.pop_log_scalars()
    t.reset(torch.ones(N, dtype=torch.bool), finished, fell, command)
    level = dict(zip(CASES, t.level.tolist()))
    assert level["walked past half a tile"] == 2 and level["fell after walking far"] == 2
    assert level["short of a quarter of the command"] == 0
    assert level["a quarter of a short command"] == 1 and level["short at level 0"] == 0
    assert level["told to stand"] == 1 and level["never stepped"] == 1
    assert 0 <= level["passed the last level"] < 3
    scalars = ant.pop_log_scalars()
    assert scalars["terrain/level_ups"] == 3.0 and scalars["terrain/level_downs"] == 1.0
    present = {terrain.TYPE_NAMES[k] for k in t.terrain_type().tolist()}
    assert {key for key in scalars if key.startswith("terrain/level_mean/")} == {f"terrain/level_mean/{name}"
                                                                                  for name in present}
    assert torch.equal(t.tile, tiles)  # a world keeps its column, its terrain type (IsaacGymEnvs)
    torch.testing.assert_close(t.start_pos_w[:, :2], t.grid.tile_centre[t.level, t.tile])


def test_without_a_commanded_distance_the_promote_distance_rule_holds(ant):
    """The same episodes with no command (Ant, Humanoid): 2.5 m is short of promote_distance (3 m), so nobody moves
    up, and only the fall short of it moves down."""
    ant.reset()
    _, finished, fell = _set_up(ant, CASES)
    ant.terrain.reset(torch.ones(N, dtype=torch.bool), finished, fell)
    level = dict(zip(CASES, ant.terrain.level.tolist()))
    assert level["walked past half a tile"] == 1 and level["short of a quarter of the command"] == 1
    assert level["fell after walking far"] == 0 and level["passed the last level"] == 2


def test_vec_task_passes_the_tasks_commanded_distance(ant, monkeypatch):
    ant.reset()
    command, finished, fell = _set_up(ant, CASES)
    monkeypatch.setattr(ant, "commanded_distance", lambda: command)
    ant.progress_buf.copy_(finished.long() * 50)
    ant.reset_buf.copy_(fell)
    ant.timeout_buf.copy_(~fell)
    ant.reset_envs(torch.ones(N, dtype=torch.bool))
    level = dict(zip(CASES, ant.terrain.level.tolist()))
    assert level["walked past half a tile"] == 2 and level["short of a quarter of the command"] == 0


def test_on_the_mixed_map_a_world_walks_onto_other_levels_until_the_maps_edge(ant):
    ant.reset()
    t = ant.terrain
    t.level.fill_(0)
    ant.robot.root_pos_w[:, :2] = t.grid.tile_centre[2, t.tile]  # on the tile two levels up: still on its patch
    assert not bool(t.off_patch().any())
    ant.robot.root_pos_w[:, 1] = t.grid.origin[1] + 0.9  # within border (1 m) of the map's edge
    assert bool(t.off_patch().all())


# -- IsaacGymEnvs' files -----------------------------------------------------------------------------------------------
# IsaacGymEnvs 1.5.1's isaacgymenvs/cfg/task/AnymalTerrain.yaml, its `env.terrain` block as it stands there
ANYMAL_TERRAIN_BLOCK = """
  terrain:
    terrainType: trimesh # none, plane, or trimesh
    staticFriction: 1.0  # [-]
    dynamicFriction: 1.0  # [-]
    restitution: 0.        # [-]
    # rough terrain only:
    curriculum: true
    maxInitMapLevel: 0
    mapLength: 8.
    mapWidth: 8.
    numLevels: 10
    numTerrains: 20
    # terrain types: [smooth slope, rough slope, stairs up, stairs down, discrete]
    terrainProportions: [0.1, 0.1, 0.35, 0.25, 0.2]
    # tri mesh only:
    slopeTreshold: 0.5
"""


@pytest.fixture()
def ige_dir(tmp_path):
    """IsaacGymEnvs' Ant.yaml with AnymalTerrain's terrain block in its `env:`, as a user's config folder."""
    cfg = tmp_path / "cfg"
    shutil.copytree(ROOT / "tests" / "isaacgymenvs_1_5_1" / "cfg", cfg)
    text = (cfg / "task" / "IgeAnt.yaml").read_text()
    (cfg / "task" / "IgeAntTerrain.yaml").write_text(text.replace("\nenv:\n", "\nenv:" + ANYMAL_TERRAIN_BLOCK, 1))
    return cfg


def test_isaacgymenvs_terrain_block_composes_unchanged(ige_dir):
    config = compose(["task=IgeAntTerrain", "train=IgeAntPPO", "num_envs=8"], config_dirs=[ige_dir])
    t = config.task.terrain
    assert (t.type, t.numLevels, t.numTerrains, t.mapLength, t.mapWidth, t.maxInitMapLevel) == ("mixed", 10, 20, 8.0,
                                                                                             8.0, 0)
    assert t.terrainProportions == [0.1, 0.1, 0.35, 0.25, 0.2] and t.curriculum and t.staticFriction == 1.0
    notes = "\n".join(config.notes)
    for key in ("dynamicFriction=1.0", "restitution=0", "slopeTreshold=0.5"):
        assert f"note: task.env.terrain.{key} (" in notes
    plane = compose(["task=IgeAntTerrain", "train=IgeAntPPO", "task.env.terrain.terrainType=plane",
                     "task.env.terrain.numLevels=4"], config_dirs=[ige_dir]).task.terrain
    assert plane.type == "flat" and plane.numLevels == 4  # IsaacGymEnvs' command-line keys


@pytest.mark.parametrize("override, message", [
    ("task.env.terrain.terrainType=none", "task.env.terrain.terrainType='none' ("),
    ("task.env.terrain.dynamicFriction=0.5", "task.env.terrain.dynamicFriction=0.5 ("),
    ("task.env.terrain.restitution=0.3", "task.env.terrain.restitution=0.3 ("),
])
def test_what_mujoco_cannot_mean_is_a_one_line_error(ige_dir, override, message):
    with pytest.raises(ConfigError, match=message.replace("(", r"\(").replace(".", r"\.")):
        compose(["task=IgeAntTerrain", "train=IgeAntPPO", override], config_dirs=[ige_dir])


# -- every floor task, both engines -----------------------------------------------------------------------------------
@pytest.mark.parametrize("task_name", ["Ant", "Humanoid"])
def test_every_floor_task_stands_on_the_mixed_map(task_name):
    task = build(task_name, num_envs=4)
    try:
        task.reset()
        t = task.terrain
        torch.testing.assert_close(task.robot.root_pos_w[:, :2], t.grid.tile_centre[t.level, t.tile])
        task.step(torch.zeros(4, task.num_actions))
        assert task.mj_model.nhfield == 1 and bool(torch.isfinite(task.sim.qpos).all())
    finally:
        task.close()


@pytest.mark.parametrize("physics", ["mujoco", "warp"])
def test_a_step_on_the_mixed_map_makes_no_host_sync(physics):
    """The CPU stand-in for CUDA-graph capture of a step on the mixed map: height lookups, map-edge time-outs, the
    commanded-distance curriculum at reset and the height scan read nothing back to the host."""
    from test_no_host_sync import host_syncs_forbidden

    task = build("Ant", physics, "randomize=True", num_envs=4)
    try:
        task.reset()
        command = torch.full((4,), 8.0)
        task.commanded_distance = lambda: command
        scan = task.terrain.height_scan(task.robot.root_pos_w, task.robot.root_quat_w, terrain.MEASURED_POINTS_X,
                                        terrain.MEASURED_POINTS_Y)  # the first call builds the grid
        actions = torch.rand(task.num_envs, task.num_actions) * 2 - 1
        task.progress_buf[0] = task.max_episode_length - 1  # world 0 times out in the guarded steps
        task.terrain.level[1] = 0
        task.robot.root_pos_w[1, 0] += 3.0  # world 1 walks 3 m: its time-out at the step's end promotes it
        task.progress_buf[1] = task.max_episode_length - 1
        with host_syncs_forbidden():
            for _ in range(3):
                task.step(actions)
                scan = task.terrain.height_scan(task.robot.root_pos_w, task.robot.root_quat_w,
                                                terrain.MEASURED_POINTS_X, terrain.MEASURED_POINTS_Y)
        assert int(task.progress_buf[0]) == 2 and int(task.terrain.level[1]) == 1
        assert scan.shape == (4, 140) and bool(torch.isfinite(scan).all())
    finally:
        task.close()
