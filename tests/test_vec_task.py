"""The VecTask contract: masked resets, observations from simulator state, several envs per process."""

from __future__ import annotations

import torch

from conftest import make_task


def test_reset_touches_only_named_worlds(ant):
    ant.reset()
    for _ in range(5):
        ant.step(torch.rand(ant.num_envs, ant.num_actions) * 2 - 1)
    qpos_before = ant.sim.qpos.clone()
    qvel_before = ant.sim.qvel.clone()
    progress_before = ant.progress_buf.clone()
    ant.reset_envs(torch.tensor([2, 5]))
    changed = (ant.sim.qpos != qpos_before).any(-1) | (ant.sim.qvel != qvel_before).any(-1)
    expected = torch.zeros(ant.num_envs, dtype=torch.bool)
    expected[[2, 5]] = True
    assert torch.equal(changed, expected)
    assert torch.all(ant.progress_buf[[2, 5]] == 0)
    others = ~expected
    assert torch.equal(ant.progress_buf[others], progress_before[others])
    # The reset worlds start at the configured height, upright.
    assert torch.allclose(ant.robot.root_pos_w[[2, 5], 2], torch.tensor(ant.env_cfg.startHeight))
    assert torch.allclose(ant.robot.root_quat_w[[2, 5]], torch.tensor([1.0, 0.0, 0.0, 0.0]))


def test_observations_come_from_simulator_state(ant):
    ant.reset()
    ant.compute_observations()
    before = ant.obs_buf.clone()
    ant.robot.root_pos_w[3, 2] += 0.1  # lift world 3's torso through the zero-copy qpos view
    ant.compute_observations()
    changed_rows = (ant.obs_buf != before).any(-1)
    assert changed_rows.tolist() == [i == 3 for i in range(ant.num_envs)]
    assert torch.isclose(ant.obs_buf[3, 0], before[3, 0] + 0.1)


def test_step_outputs_are_finite_and_shaped(ant):
    obs = ant.reset()
    assert obs["obs"].shape == (ant.num_envs, 60)
    for _ in range(20):
        obs, rew, done, extras = ant.step(torch.rand(ant.num_envs, 8) * 2 - 1)
    assert torch.isfinite(obs["obs"]).all() and torch.isfinite(rew).all()
    assert rew.shape == (ant.num_envs,) and done.dtype == torch.bool
    assert extras["time_outs"].shape == (ant.num_envs,)
    terms = ant.reward_terms
    assert torch.allclose(torch.stack(list(terms.values())).sum(0), ant.rew_buf)


def test_episode_time_out_flags_and_resets(cartpole):
    cartpole.reset()
    cartpole.progress_buf.fill_(cartpole.max_episode_length - 1)
    _, _, done, extras = cartpole.step(torch.zeros(cartpole.num_envs, 1))
    assert done.all()
    assert extras["time_outs"].all()  # nobody fell in one step from a near-upright start
    assert (cartpole.progress_buf == 0).all()


def test_physics_moves_the_cart(cartpole):
    cartpole.reset()
    start = cartpole.cart_pos.clone()
    for _ in range(3):  # short and gentle: the pole must not fall (that would reset the world)
        cartpole.step(torch.full((cartpole.num_envs, 1), 0.2))
    assert (cartpole.progress_buf == 3).all()
    assert (cartpole.cart_pos > start + 0.03).all()


def test_two_envs_in_one_process_step_independently(cartpole):
    second = make_task("Cartpole", 4)
    try:
        second.reset()
        cartpole.reset()
        first_before = cartpole.cart_pos.clone()
        second_before = second.cart_pos.clone()
        for _ in range(3):
            second.step(torch.full((4, 1), 0.2))
        assert torch.equal(cartpole.cart_pos, first_before)  # stepping one does not move the other
        assert (second.cart_pos > second_before + 0.03).all()
        for _ in range(3):
            cartpole.step(torch.full((cartpole.num_envs, 1), -0.2))
        assert (cartpole.cart_pos < first_before - 0.03).all()
    finally:
        second.close()
    third = make_task("Cartpole", 4)  # and a new one after closing works too
    third.reset()
    third.step(torch.ones(4, 1))
    assert torch.isfinite(third.obs_buf).all()
    third.close()


def test_seeded_cpu_rollouts_are_identical():
    rollouts = []
    for _ in range(2):
        task = make_task("Cartpole", 4)
        torch.manual_seed(0)
        task.reset()
        for _ in range(30):
            task.step(torch.rand(4, 1) * 2 - 1)
        rollouts.append(task.obs_buf.clone())
        task.close()
    assert torch.equal(rollouts[0], rollouts[1])


def test_compiled_step_matches_eager_step_through_resets():
    """`sim.compile_step` fuses the torch work of the step; it must not change what the step computes."""
    tasks = [make_task("Cartpole", 8, f"task.sim.compile_step={compiled}", episodeLength=6)
             for compiled in (False, True)]
    eager, compiled = tasks
    eager.reset()
    compiled.reset()
    actions = torch.rand(15, 8, 1, generator=torch.Generator().manual_seed(0)) * 2 - 1
    resets = 0
    for step_actions in actions:
        obs_e, rew_e, done_e, _ = eager.step(step_actions)
        obs_e, rew_e, done_e = obs_e["obs"].clone(), rew_e.clone(), done_e.clone()
        obs_c, rew_c, done_c, _ = compiled.step(step_actions)
        torch.testing.assert_close(obs_c["obs"], obs_e, atol=1e-5, rtol=1e-5)
        torch.testing.assert_close(rew_c, rew_e, atol=1e-5, rtol=1e-5)
        assert torch.equal(done_c, done_e)
        resets += int(done_e.sum())
    assert resets >= 8  # every world timed out at least once
    for task in tasks:
        task.close()


def test_unknown_body_or_joint_name_lists_the_models_names(cartpole):
    import pytest

    with pytest.raises(ValueError) as info:
        cartpole.body_id("pole_tip")
    assert str(info.value) == ("Cartpole.body_id: the Cartpole model has no body named 'pole_tip'; its bodies: "
                               "world, cart, pole")
    with pytest.raises(ValueError) as info:
        cartpole._joint_id("hinge2")
    assert str(info.value) == ("Cartpole joint: the Cartpole model has no joint named 'hinge2'; its joints: "
                               "slider, hinge")
