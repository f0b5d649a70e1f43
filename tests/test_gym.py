"""The Gymnasium environment of target tracking (snakelab.tasks.gym, thesis §6.3)."""

from __future__ import annotations

import math
import subprocess
import sys
import warnings

import numpy as np
import pytest

from snakelab.tasks.tracking import TrackingParams, tracking_reward

SHORT = TrackingParams(max_steps=30)


@pytest.fixture(scope="module")
def gym():
    return pytest.importorskip("gymnasium", reason="the Gymnasium environment needs the 'gym' "
                               "extra: pip install 'snakelab[gym]'")


@pytest.fixture(scope="module")
def tg(gym):
    import snakelab.tasks.gym as tg

    return tg


def test_snakelab_tasks_imports_without_gymnasium():
    code = ("import sys\n"
            "class Block:\n"
            "    def find_spec(self, name, path=None, target=None):\n"
            "        if name.split('.')[0] == 'gymnasium':\n"
            "            raise ImportError('blocked')\n"
            "sys.meta_path.insert(0, Block())\n"
            "import snakelab.tasks\n"
            "assert 'gymnasium' not in sys.modules\n"
            "try:\n"
            "    import snakelab.tasks.gym\n"
            "except ImportError as exc:\n"
            "    assert \"snakelab[gym]\" in str(exc), exc\n"
            "else:\n"
            "    raise AssertionError('snakelab.tasks.gym imported without gymnasium')\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr


@pytest.mark.parametrize("observation, action", [("image", "bias"), ("rates", "bias+frequency")])
def test_check_env_passes_without_warnings(gym, tg, observation, action):
    from gymnasium.utils.env_checker import check_env

    env = gym.make(tg.ENV_ID, observation=observation, action=action, params=SHORT,
                   render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    env.close()


def test_spaces_follow_the_task(gym, tg):
    env = tg.TrackingEnv(observation="rates", action="bias+frequency", params=SHORT)
    assert env.observation_space.shape == (4, 16) and env.observation_space.dtype == np.float32
    assert env.observation_space.high.max() == pytest.approx(300.0)
    c_max = env.radius_limit.c_max                   # l_e/(N·r_min), eq. 3.15 with r_min = 1 m
    np.testing.assert_allclose(env.action_space.low, [-c_max, 0.0], rtol=1e-6)
    np.testing.assert_allclose(env.action_space.high, [c_max, 0.75], rtol=1e-6)
    obs, info = env.reset(seed=0)
    assert obs.max() > 0                              # the target is in view at the start
    image = tg.TrackingEnv(params=SHORT)
    assert image.observation_space.shape == (64, 64, 3)
    assert image.observation_space.dtype == np.uint8
    assert image.action_space.shape == (1,)


def test_same_seed_same_episode_and_the_sides_alternate(gym, tg):
    def episode(env, seed, steps=25):
        obs, info = env.reset(seed=seed)
        out = [obs]
        for k in range(steps):
            obs, r, term, trunc, info = env.step(np.array([0.1 * math.sin(0.3 * k)], np.float32))
            out += [obs, r]
        return out, info["side"]

    a, side_a = episode(tg.TrackingEnv(params=SHORT), 7)
    b, side_b = episode(tg.TrackingEnv(params=SHORT), 7)
    assert side_a == side_b
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)
    env = tg.TrackingEnv(params=SHORT)
    sides = [env.reset(seed=3)[1]["side"]] + [env.reset()[1]["side"] for _ in range(3)]
    assert sides[1:] == [-sides[0], sides[0], -sides[0]]     # balanced, as the task alternates
    seeded = {env.reset(seed=s)[1]["side"] for s in range(8)}
    assert seeded == {-1, 1}                                  # the first side comes from the seed
    plain = tg.TrackingEnv(params=TrackingParams(max_steps=30, alternate=False))
    assert {plain.reset(seed=s)[1]["side"] for s in range(4)} == {1}


def test_reward_is_one_minus_the_task_reward_and_the_step_limit_truncates(gym, tg):
    env = tg.TrackingEnv(observation="rates", params=TrackingParams(max_steps=12))
    env.reset(seed=0)
    for k in range(12):
        obs, r, term, trunc, info = env.step(np.zeros(1, np.float32))
        d = info["offset"]
        assert not math.isnan(d)                         # in view while running straight
        assert r == pytest.approx(1.0 - abs(tracking_reward(d, 8.0)))
        assert 0.0 < r <= 1.0
        assert term is False and trunc is (k == 11)
    assert info["termination"] == "step limit"
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(1, np.float32))


def test_losing_the_target_terminates(gym, tg):
    env = tg.TrackingEnv(action="bias+frequency", params=TrackingParams(max_steps=200))
    env.reset(seed=0)
    bend = np.array([env.max_bias, 0.0], np.float32)      # coil up on the spot: the head turns away
    for k in range(200):
        obs, r, term, trunc, info = env.step(bend)
        if term or trunc:
            break
    assert term and not trunc and info["termination"] == "target lost"
    assert k < 100 and math.isnan(info["offset"]) and r < 0.05


def test_the_action_goes_through_the_radius_limit_to_the_gait(gym, tg):
    env = tg.TrackingEnv(action="bias+frequency", params=SHORT)
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([1e-4, 0.4], np.float32))
    assert info["bias"] == pytest.approx(env.radius_limit.c_min)      # r ≤ 25 m
    assert info["frequency"] == pytest.approx(0.4)
    gait = env.stack.gait.params
    assert gait.bias == pytest.approx(env.radius_limit.c_min)
    assert gait.temporal_frequency == pytest.approx(2 * math.pi * 0.4)
    _, _, _, _, info = env.step(np.array([5.0, 9.0], np.float32))   # clipped to the box
    assert info["bias"] == pytest.approx(env.max_bias, rel=1e-6)
    assert info["frequency"] == pytest.approx(0.75, rel=1e-6)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(3))
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.nan, 0.2]))
    paced = tg.TrackingEnv(params=SHORT)                 # "bias": the speed stage sets f
    paced.reset(seed=0)
    _, _, _, _, info = paced.step(np.zeros(1, np.float32))
    assert paced.pace.f_min <= info["frequency"] <= paced.pace.f_max


def test_render_is_a_top_view(gym, tg):
    env = tg.TrackingEnv(params=SHORT, render_mode="rgb_array", render_size=(160, 120))
    assert env.render() is None                          # nothing before the first reset
    env.reset(seed=0)
    env.step(np.zeros(1, np.float32))
    frame = env.render()
    assert frame.shape == (120, 160, 3) and frame.dtype == np.uint8
    red = (frame[..., 0] > 200) & (frame[..., 1] < 80) & (frame[..., 2] < 80)
    assert red.sum() > 10                                # the target is drawn
    assert tg.TrackingEnv(params=SHORT).render() is None  # render_mode None


def test_bad_arguments_are_named(gym, tg):
    with pytest.raises(ValueError, match="observation"):
        tg.TrackingEnv(observation="pixels")
    with pytest.raises(ValueError, match="action"):
        tg.TrackingEnv(action="frequency")
    with pytest.raises(ValueError, match="render_mode"):
        tg.TrackingEnv(render_mode="human")
    with pytest.raises(ValueError, match="track"):
        tg.TrackingEnv(track="spiral")
    with pytest.raises(TypeError, match="params"):
        tg.TrackingEnv(params={"max_steps": 10})
    with pytest.raises(ValueError, match="alternate"):
        tg.TrackingEnv(track=lambda t: np.stack([0.3 * np.asarray(t, float),
                                                 0 * np.asarray(t, float)], axis=-1))
    with pytest.raises(ValueError, match="frequency_max"):
        tg.TrackingEnv(frequency_max=0.0)


def test_registered_ids_and_built_in_tracks(gym, tg):
    assert tg.ENV_ID in gym.registry
    env = gym.make("snakelab.tasks.gym:snakelab/TargetTracking-v0", track="zigzag", params=SHORT)
    obs, _ = env.reset(seed=1)
    assert obs.shape == (64, 64, 3)
    env.close()


def test_the_dev_extra_installs_gymnasium_so_ci_runs_these_tests():
    import tomllib
    from pathlib import Path

    project = tomllib.loads((Path(__file__).resolve().parents[1] / "pyproject.toml").read_text())
    extras = project["project"]["optional-dependencies"]
    assert any(d.startswith("gymnasium>=") for d in extras["gym"])
    assert "snakelab[gym]" in extras["dev"]


def test_a_string_action_is_a_clear_type_error(tg):
    """Found by trying unseen cases: step('a') failed with numpy's 'could not convert string
    to float'."""
    env = tg.TrackingEnv(observation="rates", params=SHORT)
    env.reset(seed=0)
    with pytest.raises(TypeError, match="action must be numbers"):
        env.step("a")


def test_an_r_min_whose_turn_the_gait_cannot_take_is_refused(tg):
    """Found by a probe: r_min = 0.2 m gave an action box of ±1.51 rad that the gait refused in
    step() (amplitude + |bias| > π/2), r_min = 1e-6 one of ±301,371 rad."""
    for r_min in (0.2, 1e-6):
        with pytest.raises(ValueError, match=r"r_min must be ≥ .* m for this gait"):
            tg.TrackingEnv(params=SHORT, r_min=r_min)
    env = tg.TrackingEnv(params=SHORT, r_min=0.5)
    env.reset(seed=0)
    env.step(np.array([env.max_bias], np.float32))


def test_an_action_that_is_not_numbers_is_a_type_error(tg):
    """Found by a probe: step("0.1") ran, step(True) gave the largest bias, step(None) said
    'must be finite'."""
    env = tg.TrackingEnv(params=SHORT)
    env.reset(seed=0)
    for bad in ("0.1", True, None, [True]):
        with pytest.raises(TypeError, match="action must be numbers"):
            env.step(bad)
    env.step(np.array([0.0], np.float32))


def test_the_env_checks_its_render_size_camera_and_encoder_when_built(tg):
    """Found by a probe: render_size=(100,) failed in render(), a CameraParams as camera in an
    AttributeError, a 40×40 grid only at reset()."""
    from snakelab.coding import MaskEncoder
    from snakelab.sim2d import CameraParams

    for size in ((100,), (100, 50, 7), 100):
        with pytest.raises((ValueError, TypeError), match="render_size"):
            tg.TrackingEnv(params=SHORT, render_size=size)
    with pytest.raises(TypeError, match="camera must be a Camera"):
        tg.TrackingEnv(params=SHORT, camera=CameraParams())
    with pytest.raises(ValueError, match=r"grid \(40, 40\) must split"):
        tg.TrackingEnv(params=SHORT, encoder=MaskEncoder(grid=(40, 40)))
