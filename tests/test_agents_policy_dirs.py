"""Policy directories: the env id a directory holds is checked where a policy is picked by name or written over,
and a policy directory's training seeds reach the benchmark from every registration path."""

import json
import shutil
from pathlib import Path

import pytest

pytest.importorskip("stable_baselines3")
pytest.importorskip("torch")

import agents  # noqa: E402
from agents import evaluate as agent_evaluate  # noqa: E402
from agents import ship  # noqa: E402
from agents.policy import POLICY_DIR  # noqa: E402

pytestmark = pytest.mark.usefixtures("one_torch_thread", "restore_agent_registry")

SHIPPED = POLICY_DIR / "DropTest_sac"  # gear_env/DropTest-v0's
V1 = "gear_env/DropTest-v1"


def _copy(folder: Path, env_id: str | None = None) -> Path:
    """A copy of the shipped DropTest policy's files in ``folder``, its ``train.json`` saying ``env_id``."""
    folder.mkdir(parents=True)
    for name in ("policy.pt", "vecnormalize.pkl", "train.json"):
        shutil.copy(SHIPPED / name, folder / name)
    if env_id is not None:
        meta = json.loads((folder / "train.json").read_text())
        (folder / "train.json").write_text(json.dumps(dict(meta, env_id=env_id)))
    return folder


@pytest.fixture
def policy_dir(tmp_path, monkeypatch):
    """An empty ``agents/policies/`` in ``tmp_path`` (nothing written into the package's)."""
    folder = tmp_path / "policies"
    folder.mkdir()
    monkeypatch.setattr(agents.policy, "POLICY_DIR", folder)
    monkeypatch.setattr(agents, "POLICY_DIR", folder)
    return folder


def test_a_shipped_name_is_not_another_versions_policy():
    assert agents.load("sac", env_id="gear_env/DropTest-v0").env_id == "gear_env/DropTest-v0"
    assert agents.load("sac", env_id="DropTest").env_id == "gear_env/DropTest-v0"  # a name is its -v0
    with pytest.raises(ValueError, match=r"trained on 'gear_env/DropTest-v0', not on the requested env_id='gear_"):
        agents.load("sac", env_id=V1)
    with pytest.raises(ValueError, match="requested env_id"):
        agents.load(SHIPPED, env_id=V1)


def test_the_plugin_refuses_a_directory_holding_another_versions_policy(policy_dir):
    _copy(policy_dir / "DropTest_sac", V1)
    with pytest.raises(ValueError, match=r"DropTest_sac: the policy was trained on 'gear_env/DropTest-v1'"):
        agents.register_agents()


def _result(source: Path) -> dict:
    """What :func:`agents.ship.check` returns, without running the benchmark."""
    return {"policy": agents.load(source), "figures": {}, "targets": []}


def test_two_shipped_policies_of_one_algorithm_and_environment_get_two_labels(policy_dir):
    """A -v1 policy shipped with --dest beside the -v0 one: agent:sac and agent:sac-2, as register_agents labels
    the sources it is given (the second replaced the first)."""
    _copy(policy_dir / "DropTest_sac")
    _copy(policy_dir / "DropTest-v1_sac", V1)
    assert agents.shipped_agents() == [("sac", policy_dir / "DropTest_sac"), ("sac-2", policy_dir / "DropTest-v1_sac")]
    assert agents.register_agents() == ["agent:sac", "agent:sac-2"]


def test_ship_refuses_a_directory_of_another_env_id(tmp_path, policy_dir):
    v1 = _copy(tmp_path / "v1_run", V1)
    # The default destination DropTest_sac is -v0's, even when nothing is shipped there yet.
    with pytest.raises(ValueError, match="pass --dest DIR"):
        ship.ship(v1, _result(v1))
    assert not (policy_dir / "DropTest_sac").exists()
    held = _copy(policy_dir / "DropTest_sac")
    before = (held / "train.json").read_text()
    with pytest.raises(ValueError, match="holds a policy of gear_env/DropTest-v0"):
        ship.ship(v1, _result(v1), dest=held)
    assert (held / "train.json").read_text() == before
    # On the command line, a usage error before the benchmark runs.
    with pytest.raises(SystemExit) as exit_info:
        ship.main([str(v1), "--dest", str(held)])
    assert exit_info.value.code == 2
    # An explicit destination of its own is fine.
    assert json.loads((ship.ship(v1, _result(v1), dest=tmp_path / "v1") / "train.json").read_text())["env_id"] == V1


def test_ship_replacing_a_policy_leaves_none_of_its_files(tmp_path, policy_dir):
    source = _copy(tmp_path / "run")
    held = _copy(policy_dir / "DropTest_sac")
    _copy(held / "seeds" / "seed0")  # the previous policy's training seeds
    (held / "model.zip").write_bytes(b"stale")
    dest = ship.ship(source, _result(source))
    assert dest == held
    assert sorted(p.name for p in dest.iterdir()) == ["policy.pt", "train.json", "vecnormalize.pkl"]
    assert agents.policy_seeds(dest) == {}
    with pytest.raises(ValueError, match="which holds it"):
        ship.ship(dest, _result(dest))


def _seeded(folder: Path) -> Path:
    """A policy directory with two training seeds, ``seeds/seed0`` and ``seeds/seed1``."""
    _copy(folder)
    for seed in (0, 1):
        _copy(folder / "seeds" / f"seed{seed}")
    return folder


def test_evaluate_registers_a_policy_directorys_seeds(tmp_path, policy_dir, monkeypatch):
    from baselines import benchmark
    from baselines.controller import AGENT_LOADERS

    folder = _seeded(tmp_path / "DropTest_sac")
    _seeded(policy_dir / "DropTest_sac")
    seen = {}

    def run(envs, controllers, out, **kwargs):  # the benchmark's loaders as it would find them, without running it
        seen.update({name: AGENT_LOADERS[name.split(":", 1)[1]] for name in controllers if name.startswith("agent:")})
        out.mkdir(parents=True, exist_ok=True)
        return {"targets": [], "files": []}

    monkeypatch.setattr(benchmark, "run", run)
    for sources, name, held in (
        (None, "agent:sac", policy_dir / "DropTest_sac"),  # the shipped policies
        ([("mine", folder)], "agent:mine", folder),  # --agent mine=DIR
    ):
        seen.clear()
        agent_evaluate.evaluate(sources, baselines=[], out=tmp_path / "out", plots=False, progress=False)
        factories = seen[name].seed_factories
        assert [(f.seed, f.path) for f in factories] == [(s, held / "seeds" / f"seed{s}") for s in (0, 1)], name
