"""Off-policy learners of the thesis (TD3, DDPG) and their networks."""

from primitives.learners.networks import Actor, Critic

__all__ = ["Actor", "Critic"]
