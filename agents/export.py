"""A trained model's acting part only: ``policy.pt``, the small file a shipped policy is.

An SB3 ``model.zip`` holds everything training needs: for TD3 the actor, two critics, target
copies of all three and Adam's moments for both optimizers, about twelve times the actor's weights
(3.4 MB for a 256×256 actor).  Acting needs only the actor.  :func:`export_policy` writes what
SB3's own ``BasePolicy.save`` writes (the policy's constructor arguments and its ``state_dict``),
without the tensors acting never reads (:data:`TRAINING_ONLY`); :func:`load_policy` rebuilds the
policy and loads them, so its ``predict`` is the model's ``predict`` exactly.

The file is a ``torch.save`` pickle (as SB3's ``policy.pth`` inside a ``model.zip``): load only
files you trust, as with any model.
"""

import importlib
from pathlib import Path

#: ``state_dict`` prefixes of the networks only training uses (SAC's and TD3's critics, TD3's target actor).
TRAINING_ONLY = ("critic.", "critic_target.", "actor_target.")
#: The file name of an exported policy.
POLICY_FILE = "policy.pt"

__all__ = ["POLICY_FILE", "TRAINING_ONLY", "export_policy", "load_policy"]


def export_policy(model, path) -> Path:
    """Write ``model.policy``'s class, constructor arguments and acting weights to ``path`` (``policy.pt``)."""
    import torch as th

    policy = model.policy
    cls = type(policy)
    if not cls.__module__.startswith("stable_baselines3."):
        raise TypeError(f"export_policy: not a Stable-Baselines3 policy: {cls.__module__}.{cls.__qualname__}")
    state = {k: v for k, v in policy.state_dict().items() if not k.startswith(TRAINING_ONLY)}
    path = Path(path)
    th.save(
        {"class": f"{cls.__module__}:{cls.__qualname__}", "data": policy._get_constructor_parameters(), "state": state},
        path,
    )
    return path


def load_policy(path):
    """The SB3 policy of :func:`export_policy`'s file, in evaluation mode on the CPU.

    Raises:
        ValueError: the file names a class outside Stable-Baselines3, or its weights do not fit the
            rebuilt policy (anything missing beyond :data:`TRAINING_ONLY`).
    """
    import torch as th

    saved = th.load(path, map_location="cpu", weights_only=False)
    module, _, name = saved["class"].partition(":")
    if not module.startswith("stable_baselines3."):
        raise ValueError(f"{path}: not a Stable-Baselines3 policy class: {saved['class']!r}")
    policy = getattr(importlib.import_module(module), name)(**saved["data"])
    missing, unexpected = policy.load_state_dict(saved["state"], strict=False)
    missing = [k for k in missing if not k.startswith(TRAINING_ONLY)]
    if missing or unexpected:
        raise ValueError(f"{path}: weights do not fit {saved['class']}: missing {missing}, unexpected {unexpected}")
    policy.set_training_mode(False)
    return policy
