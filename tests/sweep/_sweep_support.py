"""Shared by the sweep tests: a tiny sweep file (needs no Ray)."""

TINY = """\
name = "{name}"
primitive = "forward-to-goal"
algos = ["td3"]
presets = ["thesis"]
seeds = [0, 1]

[overrides]
total_steps = 1200
learning_starts = 400
eval_every = 600
eval_episodes = 1
hidden_dims = [64, 64]
batch_size = 32

[run]
max_episode_steps = 100
"""
"""Two TD3 runs of 1,200 steps, evaluated twice; 100-step episodes, small networks."""
