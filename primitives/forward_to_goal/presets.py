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
    total_steps=100_000,
    learning_starts=2_000,
    actor_lr=3e-4,
    critic_lr=3e-4,
    gamma=0.995,
    exploration_noise=0.5,
    noise_theta=0.02,
    normalize_obs=True,
    hidden_dims=(64, 64),
    policy_noise=0.1,
    noise_clip=0.3,
)
"""Our TD3: learning rates 300x the thesis's, observation normalisation, a 2k-step warm-up, gamma
0.995, strongly time-correlated exploration noise, gentler target smoothing (0.1, clipped at 0.3),
64x64 networks (3x faster per update than 400x300 on two CPU cores), 100k steps.

Evidence (``benchmarks/results/forward_to_goal.md``): with independent per-step noise every
setting settled on standing still (160 per 400-step episode: equations 1-5 pay 0.4 per step for
it, and any motion trips equation 4's 0.09 rad/s threshold). With correlated noise and gamma 0.995
DDPG learns to drive to the goal and stop there; TD3 with its default smoothing (0.2, clip 0.5)
learnt to reach the goal, then to hit the front wall, then fell back to standing still in 3 of 3
seeds. With smoothing 0.1/0.3, 2 of 5 TD3 seeds learnt to drive to the goal (DDPG: 4 of 4); TD3
remains the less reliable learner of the two in this world.
"""

TUNED_DDPG = TUNED_TD3.replace(total_steps=150_000, policy_delay=1, n_critics=1, policy_noise=0.0)
"""Our DDPG: the tuned TD3 values with DDPG's three settings, 150k steps."""

PRESETS = {
    "thesis": {"td3": THESIS_TD3, "ddpg": THESIS_DDPG, "ppo": PPO_PRESETS["thesis"]},
    "tuned": {"td3": TUNED_TD3, "ddpg": TUNED_DDPG, "ppo": PPO_PRESETS["tuned"]},
}
"""Preset name -> algorithm -> hyperparameters."""
