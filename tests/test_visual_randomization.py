"""Visual randomization (`task.randomization.visual`): per-world geom colours, lights and textures in the batched
renderer's model, on the CPU (MuJoCo Warp's ray tracer on Warp's CPU device).

CartpoleCamera at 32x32 with 4 worlds: a plain task, one with colours randomized on MuJoCo C (the CPU default, which
renders from its own Warp mirror) and its twin on MuJoCo Warp; the light and texture tests build their own.
"""

from __future__ import annotations

import mujoco
import pytest
import torch

from isaacgym_envs import ASSETS_DIR
from isaacgym_envs.config import RandomizationConfig, merge_into_schema
from isaacgym_envs.randomization import render_batch_sizes
from isaacgym_envs.render import BatchedFrameRenderer
from isaacgym_envs.tasks import task_class
from isaacgym_envs.tasks.cartpole_camera import CartpoleCamera
from isaacgym_envs.utils.errors import ConfigError

from conftest import make_task, run_train
from test_no_host_sync import host_syncs_forbidden

N, SIZE = 4, 32
CAMERA = {"name": "front", "width": SIZE, "height": SIZE, "modalities": ["rgb", "segmentation"]}
ENTRIES = ("color", "light_intensity", "light_direction", "light_position")
# Every other randomization off, so only the appearance varies.
QUIET = {"physics": {name: {"enabled": False} for name in RandomizationConfig().physics}, "push": {"enabled": False},
         "action_noise_std": 0.0, "action_latency": 0}


def visual(**entries) -> dict:
    """A `task.randomization.visual` with only the named entries on (each a RandomParamConfig dict)."""
    out = {"enabled": True, **{name: {"enabled": False} for name in ENTRIES}}
    for name, value in entries.items():
        out[name] = dict(value, enabled=True) if name in ENTRIES else value
    return out


def task_values(randomization: dict | None, physics: str = "auto") -> dict:
    values = {"env": {"numEnvs": N, "cameras": [CAMERA], "observations": ["front/rgb"]}, "sim": {"physics": physics}}
    if randomization is not None:
        values.update(randomize=True, randomization={**QUIET, "visual": randomization})
    return values


def build(randomization: dict | None, physics: str = "auto", cls: type = CartpoleCamera, seed: int = 0):
    cfg = merge_into_schema(cls.config_class, task_values(randomization, physics), "task", "test")
    return cls(cfg, "cpu", "cpu", seed=seed)


COLORS = visual(color={"range": [-0.4, 0.4]})


@pytest.fixture(scope="module")
def plain():
    task = build(None)
    yield task
    task.close()


@pytest.fixture(scope="module")
def colored():
    task = build(COLORS)
    task.reset()
    yield task
    task.close()


@pytest.fixture(scope="module")
def colored_warp():
    task = build(COLORS, physics="warp")
    task.reset()
    yield task
    task.close()


def pose(task, cart: float = 0.3, pole: float = 0.2) -> dict[str, torch.Tensor]:
    """Every world at rest in the same state, rendered; returns copies of the images."""
    task.dof_pos.copy_(torch.tensor([cart, pole]).expand(N, 2))
    task.dof_vel.zero_()
    task.cameras.render()
    return {k: v.clone() for k, v in task.cameras.images["front"].items()}


def all_differ(images: torch.Tensor) -> bool:
    return all(not torch.equal(images[a], images[b]) for a in range(len(images)) for b in range(a + 1, len(images)))


def all_equal(images: torch.Tensor) -> bool:
    return all(torch.equal(images[0], images[w]) for w in range(1, len(images)))


def test_off_by_default(plain):
    assert RandomizationConfig().visual.enabled is False
    shipped = make_task("CartpoleCamera", 2, "task.env.cameras.0.width=16", "task.env.cameras.0.height=16")
    try:
        assert shipped.cfg.randomize is False and shipped.randomizer is None
        assert render_batch_sizes(shipped.cfg, shipped.mj_model, 2) == {}
        assert shipped.cameras.model_field("geom_rgba").shape[0] == 1  # one shared colour table, as before
    finally:
        shipped.close()
    assert plain.cameras.model_field("geom_rgba").shape[0] == 1


def test_worlds_in_one_state_render_their_own_colours(plain, colored):
    same, varied = pose(plain), pose(colored)
    assert all_equal(same["rgb"])
    assert all_differ(varied["rgb"])
    assert torch.equal(varied["segmentation"], same["segmentation"])  # only the colours changed, not the geometry
    rgba = colored.cameras.model_field("geom_rgba")  # (N, ngeom, 4) in the renderer's model (MuJoCo C's mirror)
    nominal = torch.as_tensor(colored.mj_model.geom_rgba)
    assert rgba.shape == (N, colored.mj_model.ngeom, 4)
    assert ((rgba[..., :3] - nominal[:, :3]).abs() <= 0.4 + 1e-6).all() and torch.equal(rgba[..., 3], nominal[:, 3]
                                                                                         .expand(N, -1))
    scalars = colored.randomizer.log_scalars()
    assert -0.4 <= scalars["randomization/visual_color_min"] < scalars["randomization/visual_color_max"] <= 0.4


def test_identity_ranges_render_bit_identical_images(plain):
    """Batching the render fields and writing nominal values back changes no pixel: all entries on, zero width."""
    identity = build(visual(color={"range": [0.0, 0.0]}, light_intensity={"range": [1.0, 1.0]},
                            light_direction={"range": [0.0, 0.0]}, light_position={"range": [0.0, 0.0]}))
    try:
        identity.reset()
        assert identity.cameras.model_field("light_dir").shape[0] == N
        for cart, pole in ((0.0, 0.0), (1.0, -0.4)):
            assert torch.equal(pose(identity, cart, pole)["rgb"], pose(plain, cart, pole)["rgb"])
    finally:
        identity.close()


def test_light_intensity_sets_each_worlds_brightness(plain):
    lit = build(visual(light_intensity={"range": [0.0, 2.0]}))
    try:
        lit.reset()
        factor = lit.randomizer.visual.light_intensity[:, 0]  # (N,) one light
        nominal = torch.as_tensor(lit.mj_model.light_diffuse[0], dtype=torch.float32)
        assert torch.allclose(lit.cameras.model_field("light_diffuse")[:, 0], factor[:, None] * nominal)
        brightness = pose(lit)["rgb"].float().mean((1, 2, 3))
        assert torch.equal(torch.argsort(brightness), torch.argsort(factor))  # brighter light, brighter image
        assert all_equal(pose(plain)["rgb"])
    finally:
        lit.close()


def test_light_direction_and_position_move_the_light():
    moved = build(visual(light_direction={"range": [-30.0, 30.0]}, light_position={"range": [-1.0, 1.0]}))
    try:
        moved.reset()
        images = pose(moved)
        assert all_differ(images["rgb"]) and all_equal(images["segmentation"])
        direction = moved.cameras.model_field("light_dir")[:, 0]  # (N, 3)
        nominal = torch.as_tensor(moved.mj_model.light_dir[0], dtype=torch.float32)
        cos = torch.nn.functional.normalize(direction, dim=-1) @ torch.nn.functional.normalize(nominal, dim=0)
        assert (cos < 1 - 1e-4).all() and (cos > 0.5).all()  # turned, by less than sqrt(3) x 30 degrees
        offset = moved.cameras.model_field("light_pos")[:, 0] - torch.as_tensor(moved.mj_model.light_pos[0])
        assert (offset.abs() <= 1.0 + 1e-6).all() and (offset.abs() > 0).any()
    finally:
        moved.close()


def test_same_seed_draws_the_same_on_both_engines_and_a_reset_redraws(colored, colored_warp):
    assert colored.physics == "mujoco" and colored_warp.physics == "warp"
    fields_c, fields_w = colored.cameras.model_field("geom_rgba"), colored_warp.cameras.model_field("geom_rgba")
    assert torch.equal(fields_c, fields_w)
    assert torch.equal(pose(colored)["rgb"], pose(colored_warp)["rgb"])
    before = fields_c.clone()
    colored.reset_envs(torch.tensor([True, False, False, False]))  # world 0's new episode draws new colours
    assert not torch.equal(fields_c[0], before[0]) and torch.equal(fields_c[1:], before[1:])
    colored.generator.manual_seed(0)
    colored.reset_envs(torch.ones(N, dtype=torch.bool))
    assert torch.equal(fields_c, before)  # the task's seeded generator: the same seed, the same draws
    colored.generator.manual_seed(1)
    colored.reset_envs(torch.ones(N, dtype=torch.bool))
    assert not torch.equal(fields_c, before)
    colored.generator.manual_seed(0)
    colored.reset_envs(torch.ones(N, dtype=torch.bool))


@pytest.mark.parametrize("engine", ["mujoco", "warp"])
def test_grid_video_shows_each_worlds_colours(engine, plain, colored, colored_warp):
    task = colored if engine == "mujoco" else colored_warp
    for which, check in ((task, all_differ), (plain, all_equal)):
        renderer = BatchedFrameRenderer(which, width=128, height=96, grid=N)
        try:
            pose(which)
            frame = torch.as_tensor(renderer.render())
            h, w = renderer.tile_h, renderer.tile_w
            tiles = torch.stack([frame[r * h:(r + 1) * h, c * w:(c + 1) * w] for r in range(renderer.rows)
                                 for c in range(renderer.cols)])[:N]
            assert check(tiles)
            assert float(tiles.float().std()) > 0
        finally:
            renderer.close()


def test_a_step_with_visual_randomization_makes_no_host_sync(colored):
    colored.reset()
    colored.progress_buf[0] = colored.max_episode_length - 1  # a reset (and its draws) inside the guarded steps
    with host_syncs_forbidden():
        for _ in range(2):
            colored.step(torch.zeros(N, 1))


class TexturedCartpoleCamera(CartpoleCamera):
    """CartpoleCamera with a textured backdrop and three textures a world may draw for it."""

    def create_model(self) -> mujoco.MjModel:
        spec = mujoco.MjSpec.from_file(str(ASSETS_DIR / "cartpole_camera.xml"))
        builtin = mujoco.mjtBuiltin
        for name, kind, rgb1, rgb2 in (("checker", builtin.mjBUILTIN_CHECKER, [1, 1, 1], [0, 0, 0]),
                                       ("gradient", builtin.mjBUILTIN_GRADIENT, [0.2, 0.8, 0.2], [0, 0, 0.5]),
                                       ("flat", builtin.mjBUILTIN_FLAT, [0.9, 0.1, 0.9], [0, 0, 0])):
            spec.add_texture(name=name, type=mujoco.mjtTexture.mjTEXTURE_2D, builtin=kind, width=64, height=64,
                             rgb1=rgb1, rgb2=rgb2)
        material = spec.add_material(name="backdrop", texrepeat=[4, 4])
        textures = list(material.textures)
        textures[int(mujoco.mjtTextureRole.mjTEXROLE_RGB)] = "checker"
        material.textures = textures
        spec.worldbody.add_geom(name="backdrop", type=mujoco.mjtGeom.mjGEOM_BOX, pos=[0, 1.5, 2], size=[4, 0.05, 2],
                                material="backdrop", contype=0, conaffinity=0)
        return spec.compile()


def test_textures_vary_per_world():
    textured = build(visual(textures={"enabled": True}), cls=TexturedCartpoleCamera)
    try:
        textured.reset()
        texid = textured.cameras.model_field("mat_texid")[:, 0, int(mujoco.mjtTextureRole.mjTEXROLE_RGB)]  # (N,)
        assert set(texid.tolist()) <= {0, 1, 2} and len(set(texid.tolist())) > 1
        rgb = pose(textured)["rgb"]
        for a in range(N):
            for b in range(a + 1, N):
                assert torch.equal(rgb[a], rgb[b]) == bool(texid[a] == texid[b])  # the texture is all that varies
    finally:
        textured.close()


def visual_error(randomization: dict, name: str = "CartpoleCamera") -> str:
    cls = task_class(name)
    values = task_values(randomization)
    if name != "CartpoleCamera":
        values["env"] = {"numEnvs": 2}
    with pytest.raises(ConfigError) as info:
        cfg = merge_into_schema(cls.config_class, values, "task", "test")
        cls(cfg, "cpu", "cpu", seed=0).close()
    message = str(info.value)
    assert "\n" not in message
    return message


def test_bad_visual_configs_are_one_line_errors():
    key = "task.randomization.visual"
    assert visual_error(visual(color={"range": [0.3, -0.3]})) == (
        f"{key}.color.range=[0.3, -0.3] is not allowed: it must be [low, high], low <= high (test)")
    assert visual_error(visual(color={"range": [0.0, 2.0], "operation": "absolute"})).startswith(
        f"{key}.color.range=[0.0, 2.0] is not allowed with operation absolute: a colour channel must be in [0, 1]")
    assert visual_error(visual(light_intensity={"range": [-1.0, 1.0]})).startswith(
        f"{key}.light_intensity.range=[-1.0, 1.0] is not allowed: a scaling factor must be >= 0")
    assert visual_error(visual(light_direction={"range": [-5.0, 5.0], "operation": "scaling"})).startswith(
        f"{key}.light_direction.operation='scaling' is not allowed; allowed: additive")
    assert visual_error(visual(color={"range": [0.0, 0.1], "distribution": "normal"})).startswith(
        f"{key}.color.distribution='normal' is not allowed; allowed: uniform, loguniform, gaussian")
    assert visual_error(dict(visual(color={"range": [0.0, 0.1]}), geoms=["mast"])).startswith(
        f"{key}.geoms: the CartpoleCamera model has no geom named 'mast'; its geoms: rail, rail_view")
    assert visual_error(visual(textures={"enabled": True})) == (
        f"{key}.textures.enabled=true but the CartpoleCamera model has no material with a texture; allowed: a "
        f"model with <material texture=...>, or textures.enabled=false")
    assert visual_error(visual()) == (f"{key}.enabled=true but every entry (color, light_intensity, "
                                      f"light_direction, light_position, textures) is disabled")
    assert visual_error(visual(color={"range": [0.0, 0.1]}), name="Cartpole").startswith(
        f"{key}.enabled=true but task.env.cameras is empty")


def test_train_py_stops_a_bad_visual_range_with_one_line():
    proc = run_train("task=CartpoleCamera", "num_envs=2", "randomize=True",
                     "task.randomization.visual.light_intensity.range=[2.0,1.0]")
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == [
        "error: task.randomization.visual.light_intensity.range=[2.0, 1.0] is not allowed: it must be [low, high], "
        "low <= high (cfg/task/CartpoleCamera.yaml)"]
