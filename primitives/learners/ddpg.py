"""DDPG (Lillicrap et al. 2016), the thesis's comparison (section 5.3): TD3's rule with its three additions off.

With one critic there is no minimum to take, with ``policy_delay`` 1 the actor and the targets move
on every update, and with ``policy_noise`` 0 the target action is the target actor's own. So DDPG is
``TD3`` run on a config that says so; this module only checks the config.
"""

from __future__ import annotations

from primitives.learners.config import LearnerConfig
from primitives.learners.td3 import TD3

DDPG_SETTINGS = {"n_critics": 1, "policy_delay": 1, "policy_noise": 0.0}
"""What makes TD3 DDPG."""


def check_ddpg_config(config: LearnerConfig) -> None:
    """Refuse a config that is not DDPG, naming each offending field and its required value."""
    wrong = {name: getattr(config, name) for name, value in DDPG_SETTINGS.items() if getattr(config, name) != value}
    if wrong:
        found = ", ".join(f"{name}={value!r}" for name, value in wrong.items())
        needed = ", ".join(f"{name}={DDPG_SETTINGS[name]!r}" for name in wrong)
        raise ValueError(f"DDPG needs {needed}; the config has {found} (use --algo td3 for that)")


def make_ddpg(obs_dim: int, action_dim: int, config: LearnerConfig) -> TD3:
    """A DDPG learner: ``TD3`` with ``DDPG_SETTINGS``, which ``config`` must already hold."""
    check_ddpg_config(config)
    return TD3(obs_dim, action_dim, config)
