"""Every hyperparameter of a PPO run, as one frozen dataclass, and how it becomes rsl-rl-lib's runner config."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Any, ClassVar

from primitives.learners.hyperparameters import Hyperparameters, check, hyperparameter

VECTORIZATIONS = ("auto", "sync", "async", "fleet")
"""How the worlds are stepped: chosen by the machine, single envs in this process, single envs one subprocess
each, or all cars in one PyBullet world (``DiffDriveVectorEnv``; ``primitives.learners.ppo.vec_env``)."""
SCHEDULES = ("adaptive", "fixed")
"""Learning-rate schedules of rsl-rl-lib's PPO."""
ACTIVATIONS = ("elu", "relu", "tanh", "selu", "gelu", "swish")
"""Critic activations (a subset of rsl-rl-lib's)."""


@dataclass(frozen=True)
class PPOConfig(Hyperparameters):
    """The hyperparameters of one PPO run; a preset is one of these (``PrimitiveSpec.presets[...]["ppo"]``).

    Steps are environment steps summed over all worlds, as for TD3 and DDPG, so the three learners
    are compared at the same ``total_steps``. One PPO iteration collects ``num_envs x
    num_steps_per_env`` steps, then runs ``num_learning_epochs x num_mini_batches`` updates.
    """

    label: ClassVar[str] = "PPO hyperparameter"
    added_fields: ClassVar[dict[str, Any]] = {"encoder": "identity"}

    seed: int = hyperparameter(
        0, "seed of every random stream: networks, action sampling, minibatches, the worlds (world i gets seed + i)"
    )
    total_steps: int = hyperparameter(
        200_000, "environment steps of the whole run, rounded up to whole iterations (as TD3's table-4 budget)"
    )
    num_envs: int = hyperparameter(
        4, "copies of the world stepped together (4: the fastest collection on 2 cores, benchmarks/ppo_collection.py)"
    )
    vectorization: str = hyperparameter(
        "auto",
        "sync (one process), async (a subprocess per world), fleet (every car in one PyBullet world, "
        "DiffDriveVectorEnv) or auto (async when cores outnumber worlds, else sync); sync and async give the same "
        "numbers, fleet the same first observations and the same episodes in distribution. The presets keep auto: "
        "with 4 worlds on 2 cores fleet collected 0.54-1.03x sync's steps/s (benchmarks/ppo_collection.py), "
        "physics dominating the step",
    )
    num_steps_per_env: int = hyperparameter(256, "steps collected per world per iteration (the rollout length)")
    num_learning_epochs: int = hyperparameter(5, "passes over each rollout")
    num_mini_batches: int = hyperparameter(4, "minibatches per pass")
    clip_param: float = hyperparameter(0.2, "PPO ratio clip epsilon (also clips the value loss)")
    gamma: float = hyperparameter(0.99, "discount factor")
    lam: float = hyperparameter(0.95, "GAE lambda")
    value_loss_coef: float = hyperparameter(1.0, "weight of the value loss")
    entropy_coef: float = hyperparameter(0.005, "weight of the entropy bonus")
    learning_rate: float = hyperparameter(3e-4, "Adam learning rate (the start value when the schedule is adaptive)")
    max_grad_norm: float = hyperparameter(1.0, "gradient norm clip of actor and critic")
    schedule: str = hyperparameter(
        "fixed",
        "fixed, or adaptive (the learning rate follows desired_kl; with minibatches this small it sinks to 1e-5)",
    )
    desired_kl: float = hyperparameter(0.01, "target KL divergence per update of the adaptive schedule")
    use_clipped_value_loss: bool = hyperparameter(True, "clip the value update like the policy update")
    init_noise_std: float = hyperparameter(
        0.5, "initial std of the Gaussian around the actor's mean (learned; actions are clipped to [-1, 1] by the env)"
    )
    encoder: str = hyperparameter(
        "identity", "fixed observation encoder in front of the actor (primitives.learners.encoders), part of the export"
    )
    hidden_dims: tuple[int, int] = hyperparameter(
        (400, 300), "actor widths: obs -> first (ReLU) -> second (tanh) -> action mean (tanh), the project's Actor"
    )
    critic_hidden_dims: tuple[int, ...] = hyperparameter((400, 300), "critic widths")
    critic_activation: str = hyperparameter("elu", "critic activation")
    normalize_obs: bool = hyperparameter(
        True, "running mean/std observation normalisation of actor and critic (folded into the exported actor)"
    )
    eval_every: int = hyperparameter(
        10_000, "environment steps between deterministic evaluations, rounded to whole iterations"
    )
    eval_episodes: int = hyperparameter(10, "episodes per evaluation (section 5.1)")
    torch_threads: int = hyperparameter(1, "torch intra-op threads (results depend on it, so it is part of the config)")
    keep_checkpoints: int = hyperparameter(2, "how many of the newest checkpoints to keep on disk")

    def __post_init__(self) -> None:
        for name in ("total_steps", "num_envs", "num_steps_per_env", "num_learning_epochs", "num_mini_batches",
                     "eval_every", "eval_episodes", "torch_threads", "keep_checkpoints"):
            _check(name, getattr(self, name), getattr(self, name) >= 1, ">= 1")
        _check("seed", self.seed, self.seed >= 0, ">= 0")
        for name in ("gamma", "lam"):
            _check(name, getattr(self, name), 0.0 <= getattr(self, name) <= 1.0, "in [0, 1]")
        for name in ("clip_param", "learning_rate", "max_grad_norm", "desired_kl", "init_noise_std"):
            _check(name, getattr(self, name), getattr(self, name) > 0.0, "> 0")
        for name in ("value_loss_coef", "entropy_coef"):
            _check(name, getattr(self, name), getattr(self, name) >= 0.0, ">= 0")
        _check("vectorization", self.vectorization, self.vectorization in VECTORIZATIONS, f"one of {VECTORIZATIONS}")
        _check("schedule", self.schedule, self.schedule in SCHEDULES, f"one of {SCHEDULES}")
        _check("critic_activation", self.critic_activation, self.critic_activation in ACTIVATIONS,
               f"one of {ACTIVATIONS}")
        ok = len(self.hidden_dims) == 2 and all(int(h) >= 1 for h in self.hidden_dims)
        _check("hidden_dims", self.hidden_dims, ok, "two positive widths (the Actor's), e.g. 400,300")
        ok = len(self.critic_hidden_dims) >= 1 and all(int(h) >= 1 for h in self.critic_hidden_dims)
        _check("critic_hidden_dims", self.critic_hidden_dims, ok, "one or more positive widths, e.g. 400,300")
        batch = self.num_envs * self.num_steps_per_env
        _check("num_mini_batches", self.num_mini_batches, self.num_mini_batches <= batch,
               f"<= num_envs x num_steps_per_env = {batch}")
        object.__setattr__(self, "hidden_dims", tuple(int(h) for h in self.hidden_dims))
        object.__setattr__(self, "critic_hidden_dims", tuple(int(h) for h in self.critic_hidden_dims))

    # -- derived sizes ---------------------------------------------------------------------------
    @property
    def steps_per_iteration(self) -> int:
        """Environment steps one iteration collects: ``num_envs x num_steps_per_env``."""
        return self.num_envs * self.num_steps_per_env

    @property
    def iterations(self) -> int:
        """Iterations of the whole run: ``ceil(total_steps / steps_per_iteration)``."""
        return math.ceil(self.total_steps / self.steps_per_iteration)

    @property
    def iterations_per_eval(self) -> int:
        """Iterations between evaluations (at least 1)."""
        return max(1, round(self.eval_every / self.steps_per_iteration))

    def vector_kind(self) -> str:
        """How ``make_world_vec_env`` steps the worlds: "sync", "async" or "fleet".

        "auto" is "async" when cores outnumber worlds, else "sync" (it never picks "fleet", which needs a
        primitive with a vectorised env).
        """
        if self.vectorization == "auto":
            return "async" if 1 < self.num_envs < (os.cpu_count() or 1) else "sync"
        return self.vectorization

    def use_subprocesses(self) -> bool:
        """Whether the worlds run in subprocesses (``vector_kind() == "async"``)."""
        return self.vector_kind() == "async"

    # -- rsl-rl-lib ------------------------------------------------------------------------------
    def runner_cfg(self, actor_class: type, distribution_class: type, algorithm_class: type,
                   critic_class: type) -> dict[str, Any]:
        """The ``train_cfg`` dict of rsl-rl-lib 5.x's ``OnPolicyRunner``, classes passed as objects.

        One observation group, ``"policy"`` (the 414 values), feeds both actor and critic.
        """
        return {
            "num_steps_per_env": self.num_steps_per_env,
            "save_interval": 10**9,  # the trainer checkpoints after every evaluation instead
            "check_for_nan": True,
            "obs_groups": {"actor": ["policy"], "critic": ["policy"]},
            "algorithm": {
                "class_name": algorithm_class,
                "num_learning_epochs": self.num_learning_epochs,
                "num_mini_batches": self.num_mini_batches,
                "clip_param": self.clip_param,
                "gamma": self.gamma,
                "lam": self.lam,
                "value_loss_coef": self.value_loss_coef,
                "entropy_coef": self.entropy_coef,
                "learning_rate": self.learning_rate,
                "max_grad_norm": self.max_grad_norm,
                "use_clipped_value_loss": self.use_clipped_value_loss,
                "schedule": self.schedule,
                "desired_kl": self.desired_kl,
            },
            "actor": {
                "class_name": actor_class,
                "hidden_dims": list(self.hidden_dims),
                "obs_normalization": self.normalize_obs,
                "encoder": self.encoder,
                "distribution_cfg": {"class_name": distribution_class, "init_std": self.init_noise_std},
            },
            "critic": {
                "class_name": critic_class,
                "hidden_dims": list(self.critic_hidden_dims),
                "activation": self.critic_activation,
                "obs_normalization": self.normalize_obs,
            },
        }


def _check(name: str, value: Any, ok: bool, expected: str) -> None:
    check(f"PPO {name}", value, ok, expected)


def field_docs() -> dict[str, str]:
    """``PPOConfig``'s field name -> its help text."""
    return PPOConfig.field_docs()


def parse_value(name: str, text: str) -> Any:
    """A command-line string as the type of ``PPOConfig`` field ``name``."""
    return PPOConfig.parse_value(name, text)


PPO_PRESETS: dict[str, PPOConfig] = {
    "thesis": PPOConfig(),
    "tuned": PPOConfig(),
}
"""PPO under the thesis's conditions: its 400/300 actor, its 200k-step budget, standard PPO values otherwise (the
thesis has no PPO). "tuned" is the same until a long-run sweep earns it other values. A primitive whose
``presets[name]`` has no "ppo" entry trains with these."""
