"""The registry of environment facts: complete, consistent with Gymnasium's registry and with the environments."""

import copy
import importlib
import inspect
import pickle
import re
import warnings

import gymnasium as gym
import numpy as np
import pytest
from env_checks import check_checkers
from gymnasium.vector import AutoresetMode

import gear_env  # noqa: F401  (registers the ids)
from gear_env.envs import ACTUATOR_ID, DROP_TEST_ID, RETRACTION_ID
from gear_env.registry import ENVS, VERSIONS, EnvSpec, spec
from gear_env.speed import RANDOMIZED_RANGES

SPECS = list(VERSIONS.values())


def test_names_ids_and_order():
    assert list(ENVS) == ["DropTest", "Retraction", "Actuator"]
    ids = ["gear_env/DropTest-v0", "gear_env/Retraction-v0", "gear_env/Actuator-v0"]
    assert [env.id for env in ENVS.values()] == ids == [DROP_TEST_ID, RETRACTION_ID, ACTUATOR_ID]
    assert all(isinstance(env, EnvSpec) and VERSIONS[env.id] is env for env in SPECS)
    assert all(env.version == 0 and env.id.endswith("-v0") for env in ENVS.values())
    assert all(env.id.endswith(f"-v{env.version}") and env.name in ENVS for env in SPECS)
    assert ENVS["DropTest"].entry_point == "gear_env.envs.drop_test:DropTestEnv"
    assert ENVS["DropTest"].vector_entry_point == "gear_env.envs.drop_test:DropTestVectorEnv"
    assert [env.speed_action for env in ENVS.values()] == [0.0, 0.3, 0.5]


def test_every_registered_gear_env_id_is_in_the_registry():
    registered = {env_id for env_id in gym.registry if env_id.startswith("gear_env/")}
    assert registered == {env.id for env in SPECS}


@pytest.mark.parametrize("env", SPECS, ids=lambda env: env.id)
def test_episode_length_matches_gymnasium_and_the_environment(env):
    assert env.max_episode_steps == gym.spec(env.id).max_episode_steps
    assert gym.spec(env.id).entry_point == env.entry_point
    assert gym.spec(env.id).vector_entry_point == env.vector_entry_point
    assert env.env_module() is importlib.import_module(f"gear_env.envs.{env.module}")
    assert env.env_class is getattr(env.env_module(), env.single)
    assert env.vector_class is getattr(env.env_module(), env.vector)
    single = gym.make(env.id)
    assert single.unwrapped.config == env.default_config
    assert single.unwrapped.core.duration_steps == env.max_episode_steps
    single.reset(seed=0)
    action = np.full(1, env.speed_action, dtype=np.float32)
    for step in range(1, env.max_episode_steps + 1):
        _, _, terminated, truncated, info = single.step(action)
        # The speed timing relies on the fixed action keeping the episode going to its end.
        assert not terminated
        assert truncated == (step == env.max_episode_steps)
    assert "metrics" in info
    vector = gym.make_vec(env.id, num_envs=2)
    assert vector.unwrapped.max_episode_steps == env.max_episode_steps
    vector.close()


def test_today_s_episode_lengths():
    assert [env.max_episode_steps for env in ENVS.values()] == [1500, 1200, 931]


def test_spec_by_name_and_id():
    for env in SPECS:
        assert spec(env.id) is env
        assert spec(env.name) is ENVS[env.name] and spec(env.name).version == 0


def test_unknown_name_lists_the_known_ones():
    with pytest.raises(ValueError, match="DropTest.*Retraction.*Actuator"):
        spec("Pendulum-v1")
    with pytest.raises(ValueError, match="unknown environment 'droptest'"):
        spec("droptest")


@pytest.mark.parametrize("env", SPECS, ids=lambda env: env.id)
def test_every_registered_id_passes_both_checkers(env):
    # Each environment's own tests run the checkers on its randomized scenarios too; this one makes sure a new
    # id cannot be registered without them.
    check_checkers(env.id, {})


def test_probe_makes_a_one_member_env_and_names_keywords_the_env_does_not_take():
    probe = spec("gear_env/DropTest-v1").probe(max_episode_steps=10)
    try:
        assert probe.num_envs == 1 and probe.unwrapped.max_episode_steps == 10
    finally:
        probe.close()
    with pytest.raises(ValueError, match=r"env_kwargs \{'bogus': 1\} are not arguments of gear_env/DropTest-v0"):
        spec("DropTest").probe(bogus=1)


@pytest.mark.parametrize("env", SPECS, ids=lambda env: env.id)
def test_the_core_s_own_keywords_are_refused_by_name(env):
    # record=False once reached the single env's core and failed at the episode's end, where info["metrics"] needs
    # the record; the vector env raised a TypeError of a repeated keyword.
    with pytest.raises(ValueError, match="'record' is set by the environment.*info\\['metrics'\\]"):
        gym.make(env.id, record=False)
    with pytest.raises(ValueError, match="'capacity' is set by the environment.*record_metrics=False"):
        gym.make_vec(env.id, num_envs=2, capacity=10)
    with pytest.raises(ValueError, match="'record' is set by the environment.*record_metrics=False"):
        gym.make_vec(env.id, num_envs=2, record=False)


def test_a_keyword_the_environment_does_not_take_is_named_with_what_it_takes():
    # Before: "DropTestSimulator.__init__() got an unexpected keyword argument", an internal class and no list.
    with pytest.raises(TypeError, match=r"'sink_rate' \(did you mean 'sink_rate_range'\?\); it takes config, "):
        gym.make("gear_env/DropTest-v0", sink_rate=(2.5, 3.5))
    with pytest.raises(TypeError, match=r"'ambient_temperature_range' \(an argument of the in-service drop test"):
        gym.make("gear_env/DropTest-v0", ambient_temperature_range=(250.0, 300.0))
    with pytest.raises(TypeError, match=r"'lock_penaltie' \(did you mean 'lock_penalty'\?\); it takes num_envs, "):
        gym.make_vec("gear_env/Retraction-v1", num_envs=2, lock_penaltie=1.0)


#: What each environment class's docstring states, as Gymnasium's classic-control classes do (what ``help`` shows).
DOC_SECTIONS = ("## Description", "## Observation Space", "## Arguments", "| Num |", "```python", "gym.make(")


@pytest.mark.parametrize("env", SPECS, ids=lambda env: env.id)
def test_the_environment_class_documents_itself(env):
    doc = inspect.getdoc(env.env_class)
    missing = [section for section in DOC_SECTIONS if section not in doc]
    assert not missing, f"{env.single}'s docstring lacks {missing}"
    assert f'"{env.id}"' in doc  # its example makes this id
    if env.version == 0:  # v1 classes refer to their v0's for what they share
        for section in ("## Action Space", "## Rewards", "## Starting State", "## Episode End", "## Information"):
            assert section in doc, f"{env.single} lacks {section}"


@pytest.mark.parametrize("env", SPECS, ids=lambda env: env.id)
def test_the_environment_class_examples_run(env, capsys):  # capsys: the examples print
    blocks = re.findall(r"```python\n(.*?)```", inspect.getdoc(env.env_class), flags=re.S)
    assert blocks
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # a -v0 id's upgrade notice
        for block in blocks:
            exec(compile(block, f"{env.single} docstring", "exec"), {})


@pytest.mark.parametrize("env", SPECS, ids=lambda env: env.id)
def test_single_and_vector_take_the_same_seeds(env):
    single = gym.make(env.id)
    vector = gym.make_vec(env.id, num_envs=2)
    for bad in (-1, 1.5, "3", True, np.array(5)):
        with pytest.raises(ValueError, match="non-negative int"):
            single.reset(seed=bad)
        with pytest.raises(ValueError, match="non-negative int"):
            vector.reset(seed=bad)
    with pytest.raises(ValueError, match=r"seed\[1\]"):
        vector.reset(seed=[1, -2])
    # A NumPy integer is an integer: both take it as the int it is.
    first, _ = single.reset(seed=np.int64(7))
    again, _ = single.reset(seed=7)
    np.testing.assert_array_equal(first, again)
    batch, _ = vector.reset(seed=np.int64(7))
    np.testing.assert_array_equal(batch[0], first)
    vector.close()


@pytest.mark.parametrize("env", SPECS, ids=lambda env: env.id)
def test_a_config_of_another_type_is_refused_by_name(env):
    """Before anything reads it (the vector envs and DropTest-v1 read its duration first: AttributeError)."""
    other = {"DropTest": "Retraction", "Retraction": "Actuator", "Actuator": "DropTest"}[env.name]
    for bad in ("x", VERSIONS[f"gear_env/{other}-v0"].vector_class.Simulator.DEFAULT_CONFIG):
        with pytest.raises(ValueError, match=r"^config must be an? \w+Config, got"):
            gym.make(env.id, config=bad)
        with pytest.raises(ValueError, match=r"^config must be an? \w+Config, got"):
            gym.make_vec(env.id, num_envs=2, config=bad)


@pytest.mark.parametrize("env", SPECS, ids=lambda env: env.id)
def test_a_bad_recording_capacity_or_a_huge_range_bound_is_named(env):
    simulator = env.vector_class.Simulator
    for bad in (0, 2.5, True, "3"):
        with pytest.raises(ValueError, match="^capacity must be"):
            simulator(1, capacity=bad)
    keyword = next(iter(simulator.KNOB_RANGES.values()))
    with pytest.raises(ValueError, match=f"^{keyword} must be"):
        gym.make_vec(env.id, num_envs=2, **{keyword: (0, 10**400)})  # OverflowError before


@pytest.mark.parametrize("env", SPECS, ids=lambda env: env.id)
def test_a_bad_number_of_environments_is_named(env):
    for bad in (0, 2.0, True):
        with pytest.raises(ValueError, match=r"^num_envs must be"):
            gym.make_vec(env.id, num_envs=bad)


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
@pytest.mark.parametrize("env", SPECS, ids=lambda env: env.id)
def test_stepped_before_any_reset_the_autoreset_draws_unseeded(env, mode):
    """Built at the nominal start, a vector env may be stepped before any reset; its first autoreset then draws
    from a fresh unseeded generator, as ``reset(seed=None)`` makes (it drew from ``None``: AttributeError)."""
    vector = gym.make_vec(env.id, num_envs=2, max_episode_steps=2, autoreset_mode=mode, **RANDOMIZED_RANGES[env.name])
    core = vector.unwrapped.core
    for _ in range(3):  # ends at the second step; the third (NEXT_STEP) or the second (SAME_STEP) restarts
        vector.step(np.zeros((2, 1), dtype=np.float32))
    assert all(config is not core.nominal for config in core.configs)  # drawn
    vector.close()


@pytest.mark.parametrize("env", SPECS, ids=lambda env: env.id)
def test_a_copy_steps_its_own_arrays(env):
    # The step over every member calls the kernel with the arguments kept from the first such step. A copy
    # must keep its own, of its own arrays: the kept call is not pickled (its machine code cannot be), and a
    # deep copy's arguments must be the copy's arrays, not the original's.
    original = gym.make(env.id).unwrapped
    original.reset(seed=4)
    action = np.array([env.speed_action], dtype=np.float32)
    for _ in range(5):
        original.step(action)
    state = original.core.state.copy()
    for twin in (pickle.loads(pickle.dumps(original)), copy.deepcopy(original)):
        for _ in range(5):
            twin.step(action)
        np.testing.assert_array_equal(original.core.state, state)
        assert not np.array_equal(twin.core.state, state)
        _, arguments = twin.core._every_member_call
        assert any(argument is twin.core.state for argument in arguments)
        assert not any(argument is original.core.state for argument in arguments)
    # The kept entry steps as the dispatcher does (a masked step goes through the dispatcher).
    kept, dispatched = original.core, copy.deepcopy(original).core
    for _ in range(5):
        for core, mask in ((kept, None), (dispatched, dispatched.all_members)):
            core.set_command_one(env.speed_action)
            core.step(mask)
    for name in ("state", "obs", "sensed", "reward", "terminated", "trajectory"):
        np.testing.assert_array_equal(getattr(kept, name), getattr(dispatched, name), err_msg=name)


@pytest.mark.parametrize("env", SPECS, ids=lambda env: env.id)
def test_the_recording_grows_past_its_capacity(env):
    # A buffer that grows is a new array: the kept arguments of the step must follow it.
    core = gym.make(env.id).unwrapped.core
    small, large = (type(core)(1, core.config, capacity=capacity) for capacity in (2, None))
    for simulator in (small, large):
        simulator.reset_members(simulator.all_members, [simulator.nominal])
        for _ in range(20):
            simulator.set_command_one(env.speed_action)
            simulator.step()
    assert small.trajectory.shape[0] >= 21
    np.testing.assert_array_equal(small.trajectory[:21], large.trajectory[:21])
    assert np.abs(large.trajectory[1:21]).sum() > 0.0


@pytest.mark.parametrize("env", SPECS, ids=lambda env: env.id)
def test_the_info_is_the_sensed_row_by_key(env):
    single = gym.make(env.id).unwrapped
    single.reset(seed=2)
    _, _, _, _, info = single.step(np.array([env.speed_action], dtype=np.float32))
    core = single.core
    expected = dict(zip(core.INFO_KEYS, core.sensed[0].tolist(), strict=True))
    assert list(info) == list(expected) and info == expected
    with pytest.raises(ValueError, match="values to unpack"):
        core._info_of(core.sensed[0, 1:].tolist())
