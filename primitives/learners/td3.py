"""TD3 (Fujimoto et al. 2018), the thesis's learner (section 4.6): its update rule and nothing else.

One update, on a batch ``(s, a, r, s', terminated)``:

1. Target: ``a' = clip(pi_target(s') + clip(N(0, policy_noise), ±noise_clip), -1, 1)`` (target policy
   smoothing, noise drawn per sample and per action dimension), then
   ``y = r + gamma (1 - terminated) min_i Q_target_i(s', a')`` (clipped double-Q).
2. Critics: minimise ``sum_i mean((Q_i(s, a) - y)^2)`` (the thesis's Loss(Q)).
3. Every ``policy_delay`` updates: the actor maximises ``Q_1(s, pi(s))`` (loss ``-mean Q_1``), then
   every target moves ``target <- (1 - tau) target + tau online``. With CAPS's regularisers (Mysore
   et al. 2021) the actor's loss adds ``smoothness_temporal * mean ||pi(s) - pi(s')||`` (an action
   should not jump between consecutive states) and ``smoothness_spatial * mean ||pi(s) - pi(s~)||``
   with ``s~ = s + N(0, smoothness_sigma)`` in feature units (nor between nearby states). With
   ``prior_bc_weight`` w > 0 it adds TD3+BC's behaviour cloning (Fujimoto and Gu 2021, alpha = 1 / w) on
   the batch's prior rows: ``w * mean|Q_1(s, pi(s))| * mean((pi(s) - a_demo)^2)``, a_demo the scripted
   baseline's noise-free action, so the actor stays near the demonstrator where the critic is unsure.

DDPG is this rule with one critic, ``policy_delay`` 1 and no smoothing (``primitives.learners.ddpg``).
The critics read what the actor's layers read: the observation after the actor's encoder and
normaliser.
"""

from __future__ import annotations

import copy
from typing import Any

import torch

from primitives.learners.algorithm import Losses, OffPolicyAlgorithm
from primitives.learners.buffer import Batch
from primitives.learners.config import LearnerConfig
from primitives.learners.networks import Actor, Critic
from primitives.learners.precision import DTYPES, Trained


class TD3(OffPolicyAlgorithm):
    """Twin critics, target policy smoothing, delayed actor and target updates (``LearnerConfig``).

    ``actor``, ``actor_target``, ``critic`` and ``critic_target`` are float32 networks; the update
    computes with their ``Trained`` working copies in ``config.matmul_dtype``.
    """

    def __init__(self, obs_dim: int, action_dim: int, config: LearnerConfig) -> None:
        self.config = config
        self.dtype = dtype = DTYPES[config.matmul_dtype]
        self.actor = Actor(obs_dim, action_dim, config.hidden_dims, config.normalize_obs, config.encoder,
                           config.symmetric_actor, config.shield)
        self.actor_target = copy.deepcopy(self.actor).requires_grad_(False)
        self.actor_target.normalizer = self.actor.normalizer  # one set of observation statistics
        features = self.actor.feature_dim
        self.critic = Critic(features, action_dim, config.hidden_dims, config.n_critics, config.critic_layer_norm)
        self.critic_target = copy.deepcopy(self.critic).requires_grad_(False)
        self._actor = Trained(self.actor.policy(), dtype, lr=config.actor_lr)
        self._critic = Trained(self.critic, dtype, lr=config.critic_lr)
        self._actor_target = Trained(self.actor_target.policy(), dtype)
        self._critic_target = Trained(self.critic_target, dtype)
        self.updates = 0

    def update(self, batch: Batch) -> Losses:
        """One TD3 update; returns the critic loss and, every ``policy_delay`` updates, the actor loss."""
        c, dtype = self.config, self.dtype
        obs = self.actor.features(batch.obs).to(dtype)
        next_obs = self.actor.features(batch.next_obs).to(dtype)

        with torch.no_grad():
            next_action = self._actor_target.module(next_obs).float()
            if c.policy_noise > 0.0:
                noise = (torch.randn_like(next_action) * c.policy_noise).clamp(-c.noise_clip, c.noise_clip)
                next_action = (next_action + noise).clamp(-1.0, 1.0)
            next_q = self._critic_target.module(next_obs, next_action.to(dtype)).float().min(dim=0).values
            target = batch.reward + c.gamma * (1.0 - batch.terminated) * next_q

        q = self._critic.module(obs, batch.action.to(dtype)).float()
        critic_loss = (q - target).square().mean(dim=(1, 2)).sum()
        self._critic.step(critic_loss)
        self.updates += 1

        actor_loss = None
        if self.updates % c.policy_delay == 0:
            action = self._actor.module(obs)
            q_pi = self._critic.module.q1(obs, action).float()
            actor_loss = -q_pi.mean()
            if c.prior_bc_weight > 0.0 and batch.demo_action is not None:
                gap = (action[: len(batch.demo_action)].float() - batch.demo_action).square().mean()
                actor_loss = actor_loss + c.prior_bc_weight * q_pi.abs().mean().detach() * gap
            if c.smoothness_temporal > 0.0:
                jump = (action - self._actor.module(next_obs)).float().norm(dim=-1).mean()
                actor_loss = actor_loss + c.smoothness_temporal * jump
            if c.smoothness_spatial > 0.0:
                nearby = obs + (torch.randn_like(obs.float()) * c.smoothness_sigma).to(dtype)
                actor_loss = actor_loss + c.smoothness_spatial * (action - self._actor.module(nearby)).float().norm(
                    dim=-1).mean()
            self._actor.step(actor_loss)  # the critics get no gradient from the actor's loss
            self._actor_target.follow(self._actor, c.tau)
            self._critic_target.follow(self._critic, c.tau)
        return Losses(critic_loss.detach(), None if actor_loss is None else actor_loss.detach())

    def state_dict(self) -> dict[str, Any]:
        """Networks, targets, optimisers and the update count."""
        return {
            "actor": self.actor.state_dict(),
            "actor_target": self.actor_target.state_dict(),
            "critic": self.critic.state_dict(),
            "critic_target": self.critic_target.state_dict(),
            "actor_optimizer": self._actor.optimizer.state_dict(),
            "critic_optimizer": self._critic.optimizer.state_dict(),
            "updates": self.updates,
        }

    def load_networks(self, state: dict[str, Any]) -> list[str]:
        """Start from another run's networks (``state_dict``'s): a warm start; returns what it could not take.

        Every parameter of the actor, the critics and their targets whose name and shape match takes
        ``state``'s value; the others keep this run's initialisation (a primitive whose encoder has another
        width keeps its own input layers and takes the hidden and output layers). The observation
        normaliser, the optimisers and the update count stay this run's own. Nothing in common raises
        ValueError.
        """
        kept, taken = [], 0
        for name in ("actor", "actor_target", "critic", "critic_target"):
            network = getattr(self, name)
            own = network.state_dict()
            for key, value in state[name].items():
                if key.startswith("normalizer."):
                    continue
                if key in own and own[key].shape == value.shape:
                    own[key] = value
                    taken += 1
                else:
                    kept.append(f"{name}.{key}")
            network.load_state_dict(own)
        if taken == 0:
            raise ValueError("cannot warm-start: no parameter of the source networks matches these in name and shape")
        for trained in (self._actor, self._critic, self._actor_target, self._critic_target):
            trained.sync()
        return kept

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore what ``state_dict`` returned."""
        self.actor.load_state_dict(state["actor"])
        self.actor_target.load_state_dict(state["actor_target"])
        self.critic.load_state_dict(state["critic"])
        self.critic_target.load_state_dict(state["critic_target"])
        self._actor.optimizer.load_state_dict(state["actor_optimizer"])
        self._critic.optimizer.load_state_dict(state["critic_optimizer"])
        self.updates = int(state["updates"])
        for trained in (self._actor, self._critic, self._actor_target, self._critic_target):
            trained.sync()
