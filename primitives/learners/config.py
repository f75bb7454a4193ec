"""Every hyperparameter of a TD3 or DDPG run, as one frozen dataclass (the thesis's table 3 names in capitals)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, ClassVar

from primitives.learners.demonstrator import demonstrator_settings
from primitives.learners.hyperparameters import Hyperparameters, hyperparameter
from primitives.learners.hyperparameters import check as _check

MATMUL_DTYPES = ("float32", "bfloat16")
"""Precisions the updates' matrix products may run in."""
WARMUPS = ("random", "scripted")
"""Warm-up policies: uniform random actions, or the primitive's scripted baseline with exploration noise."""
SELECTIONS = ("reward", "arrive", "arrive-latest")
"""Rules that pick a run's actor among its evaluated ones (``primitives.learners.evaluation.is_better``)."""


@dataclass(frozen=True)
class LearnerConfig(Hyperparameters):
    """The hyperparameters of one off-policy run; a preset is one of these (``PrimitiveSpec.presets``).

    The defaults are the thesis's TD3 (table 3 and table 4); its EXPLORATION = 5,000,000 is the
    upper bound on steps of the TD3 reference code, while table 4 trains TD3 for 200k steps.
    """

    added_fields: ClassVar[dict[str, Any]] = {
        "warmup": "random", "prior_fraction": 0.0, "critic_layer_norm": False, "encoder": "identity",
        "smoothness_temporal": 0.0, "smoothness_spatial": 0.0, "smoothness_sigma": 0.05,
        "symmetric_actor": False, "prior_bc_weight": 0.0, "num_envs": 1, "updates_per_step": 1.0, "init_from": "",
        "keep_evaluated_actors": False, "average_actors_over": 0.0, "shield": "none", "select_by": "reward",
        "demonstrator": "",
    }

    seed: int = hyperparameter(0, "seed of every random stream: networks, exploration, replay sampling, the env (SEED)")
    total_steps: int = hyperparameter(200_000, "environment steps of the whole run (table 4: TD3 200k, DDPG 250k)")
    learning_starts: int = hyperparameter(
        10_000, "warm-up: steps of the warm-up policy's actions before the first update (OBSERVATION)"
    )
    warmup: str = hyperparameter(
        "random",
        "warm-up policy: random (uniform actions) or scripted (the primitive's baseline plus exploration noise)",
    )
    demonstrator: str = hyperparameter(
        "", "settings of the scripted baseline that drives a scripted warm-up and that prior_bc_weight imitates, "
        "as field=value pairs separated by commas (e.g. slow_radius=0.6; primitives.learners.demonstrator); "
        "empty: its defaults, the primitive's scripted bar"
    )
    prior_fraction: float = hyperparameter(
        0.0, "share of every batch drawn from the warm-up's transitions (RLPD's symmetric sampling); 0: uniform"
    )
    prior_bc_weight: float = hyperparameter(
        0.0, "TD3+BC on the prior data: the actor's loss adds this x mean|Q| x the mean squared gap between its "
        "action and the scripted baseline's own (noise-free) action on the batch's warm-up rows; 0: off"
    )
    buffer_size: int = hyperparameter(1_000_000, "replay capacity in transitions; the oldest are overwritten first")
    batch_size: int = hyperparameter(100, "transitions per update (BATCH_SIZE)")
    gamma: float = hyperparameter(0.99, "discount factor (GAMMA)")
    tau: float = hyperparameter(0.005, "soft target update rate: target <- (1 - tau) target + tau online (TAU)")
    actor_lr: float = hyperparameter(1e-6, "Adam learning rate of the actor (table 4)")
    critic_lr: float = hyperparameter(1e-6, "Adam learning rate of the critics (table 4)")
    exploration_noise: float = hyperparameter(
        0.1, "std of the Gaussian noise added to the actor's action while collecting, at every step (EXPLORE_NOISE)"
    )
    noise_theta: float = hyperparameter(
        1.0, "noise correlation: lag-1 autocorrelation 1 - theta; 1 is independent per step (TD3), less wanders slower"
    )
    policy_noise: float = hyperparameter(0.2, "std of the target policy smoothing noise; 0 turns smoothing off (NOISE)")
    noise_clip: float = hyperparameter(0.5, "the smoothing noise is clipped to [-noise_clip, noise_clip] (NOISE_CLIP)")
    policy_delay: int = hyperparameter(2, "critic updates per actor and target update (POLICY_FREQUENCY)")
    n_critics: int = hyperparameter(2, "Q-networks: 2 for TD3's clipped double-Q, 1 for DDPG")
    hidden_dims: tuple[int, int] = hyperparameter(
        (400, 300), "hidden layer widths of actor and critics (sections 4.6.3, 4.6.4)"
    )
    encoder: str = hyperparameter(
        "identity",
        "fixed observation encoder in front of both networks (primitives.learners.encoders), part of the export",
    )
    symmetric_actor: bool = hyperparameter(
        False, "left-right symmetric actor: steering mirrored with the world, exactly 0 on the axis (needs an "
        "encoder that defines its mirror)"
    )
    shield: str = hyperparameter(
        "none", "fixed action shield after the actor's layers (primitives.learners.shields), part of the export: "
        "the env steps with its action, the replay keeps the layers' own"
    )
    critic_layer_norm: bool = hyperparameter(
        False, "LayerNorm (no learned scale) on the critics' hidden layers (RLPD's stabiliser)"
    )
    smoothness_temporal: float = hyperparameter(
        0.0, "CAPS's temporal smoothness: weight of mean ||pi(s) - pi(s')|| in the actor's loss; 0: off"
    )
    smoothness_spatial: float = hyperparameter(
        0.0, "CAPS's spatial smoothness: weight of mean ||pi(s) - pi(s + noise)|| in the actor's loss; 0: off"
    )
    smoothness_sigma: float = hyperparameter(
        0.05, "std of the spatial smoothness noise, in the actor's normalised feature units"
    )
    normalize_obs: bool = hyperparameter(
        False, "running mean/std observation normalisation, kept inside the actor (so exports take raw obs)"
    )
    num_envs: int = hyperparameter(
        1, "cars collecting at once, in one simulator (envs.DiffDriveVectorEnv); 1: the single-car env and loop"
    )
    updates_per_step: float = hyperparameter(
        1.0, "gradient updates per env step (per car): each step of num_envs cars runs num_envs x this, the "
        "fraction carried over"
    )
    init_from: str = hyperparameter(
        "", "warm start: a training run directory whose last checkpoint's actor and critics (every parameter of "
        "the same shape; not the optimisers, normaliser or replay) this run starts from, e.g. another "
        "primitive's; empty: from scratch"
    )
    eval_every: int = hyperparameter(5_000, "environment steps between deterministic evaluations (EVAL_FREQUENCY)")
    eval_episodes: int = hyperparameter(10, "episodes per evaluation (section 5.1)")
    matmul_dtype: str = hyperparameter(
        "float32", "precision of the updates' matrix products: float32, or bfloat16 (autocast, float32 weights)"
    )
    torch_threads: int = hyperparameter(1, "torch intra-op threads (results depend on it, so it is part of the config)")
    keep_checkpoints: int = hyperparameter(2, "how many of the newest checkpoints to keep on disk")
    keep_evaluated_actors: bool = hyperparameter(
        False, "also keep every evaluated actor (RUN/evaluations/step-N.pt), not only the best: for studies of "
        "which checkpoint to take (benchmarks/checkpoint_spread.py)"
    )

    select_by: str = hyperparameter(
        "reward", "which evaluated actor is the run's (RUN/best): reward (the highest mean evaluation reward), "
        "arrive (the highest arrive rate less collision rate, then the highest mean reward) or arrive-latest (the "
        "highest arrive rate less collision rate, then the latest)"
    )
    average_actors_over: float = hyperparameter(
        0.0, "the run's actor (RUN/best/actor.pt) is the mean of the weights of every actor evaluated over this last "
        "share of the run (0.5: the second half; stochastic weight averaging, primitives.learners.averaging), "
        "evaluated once at the end; 0: off, the best-scoring evaluated actor"
    )

    def __post_init__(self) -> None:
        for name in ("total_steps", "buffer_size", "batch_size", "policy_delay", "n_critics", "num_envs", "eval_every",
                     "eval_episodes", "torch_threads", "keep_checkpoints"):
            _check(name, getattr(self, name), getattr(self, name) >= 1, ">= 1")
        _check("learning_starts", self.learning_starts, self.learning_starts >= 0, ">= 0")
        _check("buffer_size", self.buffer_size, self.buffer_size >= self.batch_size,
               f">= batch_size ({self.batch_size}), so that a batch is drawn from at least as many transitions")
        _check("seed", self.seed, self.seed >= 0, ">= 0")
        _check("average_actors_over", self.average_actors_over, 0.0 <= self.average_actors_over <= 1.0,
               "a share of the run in [0, 1] (0: off)")
        _check("gamma", self.gamma, 0.0 <= self.gamma <= 1.0, "in [0, 1]")
        _check("tau", self.tau, 0.0 < self.tau <= 1.0, "in (0, 1]")
        _check("noise_theta", self.noise_theta, 0.0 < self.noise_theta <= 1.0, "in (0, 1]")
        for name in ("actor_lr", "critic_lr"):
            _check(name, getattr(self, name), getattr(self, name) > 0.0, "> 0")
        for name in ("exploration_noise", "policy_noise", "noise_clip", "smoothness_temporal", "smoothness_spatial",
                     "smoothness_sigma"):
            _check(name, getattr(self, name), getattr(self, name) >= 0.0, ">= 0")
        ok = len(self.hidden_dims) == 2 and all(int(h) >= 1 for h in self.hidden_dims)
        _check("hidden_dims", self.hidden_dims, ok, "two positive widths, e.g. 400,300")
        object.__setattr__(self, "hidden_dims", tuple(int(h) for h in self.hidden_dims))
        _check("matmul_dtype", self.matmul_dtype, self.matmul_dtype in MATMUL_DTYPES, f"one of {MATMUL_DTYPES}")
        _check("warmup", self.warmup, self.warmup in WARMUPS, f"one of {WARMUPS}")
        _check("select_by", self.select_by, self.select_by in SELECTIONS, f"one of {SELECTIONS}")
        _check("prior_fraction", self.prior_fraction, 0.0 <= self.prior_fraction < 1.0, "in [0, 1)")
        _check("prior_bc_weight", self.prior_bc_weight, self.prior_bc_weight >= 0.0, ">= 0")
        _check("updates_per_step", self.updates_per_step,
               math.isfinite(self.updates_per_step) and self.updates_per_step > 0.0, "a finite number > 0")
        if self.demonstrator:
            _check("demonstrator", self.demonstrator, self.warmup == "scripted",
                   "empty unless warmup is scripted (it sets the scripted warm-up's controller)")
            demonstrator_settings(self.demonstrator)
        if self.prior_bc_weight > 0.0:
            _check("prior_bc_weight", self.prior_bc_weight, self.warmup == "scripted" and self.prior_fraction > 0.0,
                   "0 unless warmup is scripted and prior_fraction > 0 (it clones the scripted warm-up's actions)")
        for name in ("gamma", "tau", "actor_lr", "critic_lr", "exploration_noise", "policy_noise", "noise_clip",
                     "prior_bc_weight", "smoothness_temporal", "smoothness_spatial", "smoothness_sigma"):
            _check(name, getattr(self, name), math.isfinite(getattr(self, name)), "a finite number")


def field_docs() -> dict[str, str]:
    """``LearnerConfig``'s field name -> its help text."""
    return LearnerConfig.field_docs()


def parse_value(name: str, text: str) -> Any:
    """A command-line string as the type of ``LearnerConfig`` field ``name``."""
    return LearnerConfig.parse_value(name, text)


CONFIG_FORMAT = 1
"""Version of ``config.json``'s layout."""


@dataclass(frozen=True)
class RunConfig:
    """What one run trains and how: saved as ``RUN/config.json`` and checked again on resume.

    Attributes:
        primitive: registry name, e.g. ``"forward-to-goal"``.
        algo: ``"td3"`` or ``"ddpg"``.
        preset: the preset the hyperparameters started from (``"thesis"``, ``"tuned"``).
        world: the world trained (and evaluated) in.
        max_episode_steps: time limit of an episode (the spec's unless overridden).
        hyperparameters: every learner hyperparameter, overrides applied.
        env_kwargs: extra keyword arguments of the primitive's ``make_env`` (e.g. ``goal_distance``).
    """

    primitive: str
    algo: str
    preset: str
    world: str
    max_episode_steps: int
    hyperparameters: LearnerConfig
    env_kwargs: dict[str, Any] = dataclasses.field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """The ``config.json`` content; ``seed`` and ``total_steps`` are repeated at the top for readers."""
        hp = self.hyperparameters
        return {
            "format": CONFIG_FORMAT,
            "primitive": self.primitive,
            "algo": self.algo,
            "preset": self.preset,
            "seed": hp.seed,
            "total_steps": hp.total_steps,
            "world": self.world,
            "max_episode_steps": self.max_episode_steps,
            "env_kwargs": dict(self.env_kwargs),
            "hyperparameters": hp.to_dict(),
        }

    @classmethod
    def hyperparameter_type(cls) -> type:
        """The dataclass of ``hyperparameters`` (``LearnerConfig``; PPO's run config says ``PPOConfig``)."""
        return LearnerConfig

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> RunConfig:
        """Rebuild from ``to_dict`` output, refusing a missing key, another format or inconsistent copies."""
        if data.get("format") != CONFIG_FORMAT:
            raise ValueError(f"config has format {data.get('format')!r}, expected {CONFIG_FORMAT}")
        keys = ("primitive", "algo", "preset", "seed", "total_steps", "world", "max_episode_steps", "hyperparameters")
        missing = [key for key in keys if key not in data]
        if missing:
            raise ValueError(f"config lacks {missing}; a run's config.json holds {list(keys)}")
        hp = cls.hyperparameter_type().from_dict(data["hyperparameters"])
        for key in ("seed", "total_steps"):
            if data[key] != getattr(hp, key):
                raise ValueError(f"config says {key} {data[key]} but hyperparameters.{key} {getattr(hp, key)}")
        return cls(
            primitive=data["primitive"], algo=data["algo"], preset=data["preset"], world=data["world"],
            max_episode_steps=int(data["max_episode_steps"]), hyperparameters=hp,
            env_kwargs=dict(data.get("env_kwargs", {})),
        )
