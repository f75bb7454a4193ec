"""The forward-to-goal primitive's training presets: ``thesis`` (tables 3 and 4) and ``tuned`` (ours).

``PRESETS[preset][algo]`` is a ``LearnerConfig``; every field can be overridden from the command
line (``primitives train forward-to-goal --preset tuned --actor-lr 3e-4``).
"""

from __future__ import annotations

from primitives.learners.config import LearnerConfig
from primitives.learners.ppo.config import PPO_PRESETS

THESIS_TD3 = LearnerConfig(
    seed=0,
    total_steps=200_000,
    learning_starts=10_000,
    batch_size=100,
    gamma=0.99,
    tau=0.005,
    actor_lr=1e-6,
    critic_lr=1e-6,
    exploration_noise=0.1,
    policy_noise=0.2,
    noise_clip=0.5,
    policy_delay=2,
    n_critics=2,
    hidden_dims=(400, 300),
    eval_every=5_000,
    eval_episodes=10,
)
"""Table 3 with table 4's TD3 learning rates (1e-6 for both networks) and 200k steps."""

THESIS_DDPG = THESIS_TD3.replace(
    total_steps=250_000, actor_lr=1e-4, critic_lr=1e-2, policy_delay=1, n_critics=1, policy_noise=0.0
)
"""Table 4's DDPG: actor 1e-4, critic 1e-2, actor every step, one critic, no smoothing, 250k steps."""

TUNED_TD3 = THESIS_TD3.replace(
    total_steps=200_000,
    learning_starts=2_000,
    actor_lr=3e-4,
    critic_lr=3e-4,
    gamma=0.995,
    exploration_noise=0.5,
    noise_theta=0.02,
    normalize_obs=True,
    matmul_dtype="bfloat16",
)
"""Our TD3: learning rates 300x the thesis's, observation normalisation, a 2k-step warm-up, a longer
horizon, strongly time-correlated exploration noise, bfloat16 matrix products.

Evidence (short runs; numbers in the issue 3 note): on a cheap forward-to-goal task these rates
learn what 1e-6 does not (evaluation reward 65-78 against 41 in 2-3k steps). On the training
world every setting with independent per-step noise settles within 30k steps on standing still
(160 per 400-step episode: equations 1-5 pay 0.4 per step for it), because any motion trips
equation 4's 0.09 rad/s threshold; only correlated noise with ``gamma`` 0.995 produced agents
that drive to the goal and, after 70k steps, stop there (186 at 100k steps, 64x64 networks).
"""

TUNED_DDPG = TUNED_TD3.replace(policy_delay=1, n_critics=1, policy_noise=0.0)
"""Our DDPG: the tuned TD3 values with DDPG's three settings."""

PRESETS = {
    "thesis": {"td3": THESIS_TD3, "ddpg": THESIS_DDPG, "ppo": PPO_PRESETS["thesis"]},
    "tuned": {"td3": TUNED_TD3, "ddpg": TUNED_DDPG, "ppo": PPO_PRESETS["tuned"]},
}
"""Preset name -> algorithm -> hyperparameters."""
