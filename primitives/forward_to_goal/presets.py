"""The forward-to-goal primitive's training presets: ``thesis`` (tables 3 and 4) and ``tuned`` (ours).

A preset is hyperparameters per algorithm (``PRESETS``) and a training setup (``TRAINING``): the
thesis's world and reward, or ours.

``PRESETS[preset][algo]`` is a ``LearnerConfig``; every field can be overridden from the command
line (``primitives train forward-to-goal --preset tuned --actor-lr 3e-4``).
"""

from __future__ import annotations

from primitives.learners.config import LearnerConfig
from primitives.learners.ppo.config import PPO_PRESETS
from primitives.spec import TrainingSetup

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
    learning_starts=10_000,
    warmup="scripted",
    prior_fraction=0.5,
    prior_bc_weight=0.4,
    batch_size=128,
    actor_lr=3e-4,
    critic_lr=3e-4,
    exploration_noise=0.3,
    noise_theta=0.15,
    normalize_obs=True,
    encoder="goal-clearance-line",
    symmetric_actor=True,
    shield="front-clearance",
    select_by="arrive-latest",
    demonstrator="slow_radius=0.7",
    critic_layer_norm=True,
    hidden_dims=(64, 64),
)
"""Our TD3, trained on ``TUNED_SETUP`` for 100k env steps:

- the ``front-clearance`` action shield after the actor's layers (``primitives.forward_to_goal.shield``): the
  throttle capped by the clearance the lidar sees in the car's path, to zero 0.45 m before a wall, part of the
  actor, its training and its export. Trained without it, every recipe hit a wall before its goal in some
  drawn variations (6-75% of the blocked episodes of ``benchmarks/variation_sweep.py``), and the actors that
  learnt to stop before walls also stopped for walls beside their path (``benchmarks/candidate_tasks.py``);
- the run's actor is the latest of the evaluated ones that arrived most often less their collisions
  (``select_by`` arrive-latest): by mean reward alone, runs kept actors that had lost a short goal or a stop
  their earlier actors had (``benchmarks/checkpoint_spread.py``); by arrivals then mean reward, two seeds in
  five kept an actor of 20-30k steps, among the first to arrive in every evaluation episode they could,
  that drove through its goal in the compound tasks where every actor from 35k on of the same run arrived;
- a 10k-step warm-up driven by the scripted controller plus the exploration noise, whose
  transitions stay in the replay buffer as prior data: half of every batch is drawn from them
  (RLPD's symmetric sampling, ``prior_fraction``), and the actor is pulled toward the controller's own
  noise-free action on them (TD3+BC's term with its alpha of 2.5, ``prior_bc_weight`` 0.4): without it,
  2 of 5 seeds drove into a wall before the goal and 2 arrived in only 50-70% of the training worlds. Seeds
  that clone the controller inherit its approach (slowing over the last metre: 237.6 in boundary-free's
  first 20 episodes, under table 5), so the demonstrator slows over 0.7 m instead (``demonstrator``
  ``slow_radius=0.7``, 241.6 there; the bar in every table keeps the controller's defaults). With the reward's
  d / T approach alone, that put 4 of 5 seeds over table 5 but one drove through its goal in a 1.1 m corridor
  and one crept in for 76 steps (``forward_to_goal_skill_v47.md``); with ``TUNED_SETUP``'s constant-deceleration
  approach, every seed arrives in every case (``forward_to_goal_skill_v49.md``);
- the ``goal-clearance-line`` observation encoder (``primitives.forward_to_goal.clearance_features``): the goal,
  its bearing and the car's velocity in the car's frame (``goal-bearing-fade``'s, the bearing fading out over the
  last 0.25 m, where it flips as the chassis rocks over it), and of the lidar four clearances in place of its 100
  rays: along the nose (the shield's), toward the goal, and of a side wall within 0.8 m on either side, all
  computed inside the actor from the 414 values. Reading the rays, seeds stopped 0.6-0.95 m short of compound
  tasks' goals where walls stood beside or oblique to their path, crept in where the rays saw nothing, and weaved
  between a corridor's walls (``candidate_tasks_v49_*``, ``steering_bias_v50.md``); with the clearances every seed
  finished every compound-task episode and met table 5 in every unseen world (``forward_to_goal_skill_v54.md``,
  ``candidate_tasks_v54_50.md``);
- a mirror-symmetric actor (``symmetric_actor``): its action for an observation averaged with the mirror
  of its action for the mirrored observation, so a symmetric scene gets exactly zero steering. Steering at
  rest earns no reward and the hinge angle is not observed, so without it each seed picked its own steering
  at step 0 and drove with it (seed 0: 0.15 right of the controller), and equation 4 charged the swerve;
- LayerNorm in the critics, TD3's own target smoothing (0.2, clipped at 0.5), learning rates 300x
  the thesis's, observation normalisation;
- exploration noise of std 0.3 at every step, correlated over about 7 steps (0.3 s);
- 64x64 networks (an update costs 4 ms on one core; 128x128 with batches of 256 cost 13 ms),
  batches of 128.

Evidence, run by run: ``benchmarks/results/forward_to_goal_skill_v54.md``, ``variation_sweep_v54.md`` and
``candidate_tasks_v54_50.md`` (this preset), ``forward_to_goal_skill_v52.md`` and ``_v53.md`` (the clearances
read to 2 m at the sides, then without the one toward the goal), ``forward_to_goal_skill_v49.md``,
``variation_sweep_v49.md`` and ``candidate_tasks_v49.md`` (the preset with the rays), ``forward_to_goal_skill_v50.md``
and ``_v51.md`` (the same with open ground, and with junctions as well), ``forward_to_goal_skill_v38.md`` and
``candidate_tasks_v38.md`` (the preset before the approach and the demonstrator), ``checkpoint_tasks_v37.md`` (the
compound tasks per evaluated actor, behind ``arrive-latest``), ``benchmarks/results/forward_to_goal_skill_v37.md``
(the preset with the shield, before rolling starts),
``benchmarks/results/forward_to_goal_skill.md`` (the preset before the shield) and
``benchmarks/results/forward_to_goal_skill_at7.md`` (the ablations that led to it).
"""

TUNED_DDPG = TUNED_TD3.replace(policy_delay=1, n_critics=1, policy_noise=0.0)
"""Our DDPG: the tuned TD3 values with DDPG's three settings."""

TUNED_PPO = PPO_PRESETS["tuned"].replace(
    total_steps=400_000, encoder="goal-bearing", hidden_dims=(64, 64), critic_hidden_dims=(256, 256)
)
"""Our PPO, on ``TUNED_SETUP`` like the tuned TD3: its ``goal-bearing`` encoder and 64x64 actor, a 256x256
critic on the 414 values, and 400k env steps (an on-policy learner sees each step once)."""

TUNED_SETUP = TrainingSetup(
    "varied-blocked-rolling",
    {"reward": "arrive", "effort_weight": 0.5, "yaw_rate_scale": 0.1, "approach_time": 0.15,
     "approach_deceleration": 1.0, "stop_clearance": 0.45, "wall_approach_time": 0.5, "collision_penalty": 5.0},
)
"""The tuned presets train on the ``varied-blocked-rolling`` world distribution (goals 1-12 m, corridors 1.1-6 m
wide or no walls, walls near, far or absent, the start up to 0.8 rad off, lidar noise to 6 cm and dropout to
15%, wheel grip 0.4-1.6x; in 35% of the episodes a wall stands between the start and the goal; half of them
start rolling at 0.1-0.6 m/s, as a composed task hands over after a turn: ``varied-blocked-wide`` started at
rest, and a turn hands over at about 0.4 m/s, turning at 0.2 rad/s). It leaves every wall out in 2% of its
episodes: one seed in five then crept for 40-120 steps where the lidar saw nothing; ``varied-blocked-open``, with
open ground in another fifth, ended that but stopped two seeds short in the compound tasks
(``forward_to_goal_skill_v50.md``, ``candidate_tasks_v50.md``). The reward is
``ArriveObjective``, with its control cost, a yaw-rate term that is -1 from 0.2 rad/s (``yaw_rate_scale`` 0.1: the
thesis's equation 4 charges any turning over 0.09 rad/s), a goal approach at a constant deceleration of 1 m/s^2
(``approach_deceleration``, with ``approach_time`` 0.15 s for the last centimetres: the d / T approach alone
slows exponentially, and its seeds crept in, charged by equation 4 on every step the car still rocks), a speed
target that stops 0.45 m before a wall ahead
with a time constant of 0.5 s (``stop_clearance``, ``wall_approach_time``: the shield's own cap, so the reward
asks of the actor no stop the shield does not make) and a crash charge of 5 (``collision_penalty``: -1 on the
thesis scale on the step of a collision, which equation 1 alone charges 0.4); the thesis presets keep the
training world and equations 1-5. The tuned PPO rows of the reports were trained on the setup before
(``varied-blocked-35``, ``stop_clearance`` 0.7 with the 0.6 s approach time; PPO has no shield)."""

PRESETS = {
    "thesis": {"td3": THESIS_TD3, "ddpg": THESIS_DDPG, "ppo": PPO_PRESETS["thesis"]},
    "tuned": {"td3": TUNED_TD3, "ddpg": TUNED_DDPG, "ppo": TUNED_PPO},
}
"""Preset name -> algorithm -> hyperparameters."""

TRAINING = {"thesis": TrainingSetup("training"), "tuned": TUNED_SETUP}
"""Preset name -> where it trains and on what reward."""
