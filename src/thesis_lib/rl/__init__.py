"""Reinforcement-learning methods that two or more Parts use: tabular dynamic programming and TD
control, grid worlds as finite MDPs, DQN and its replay buffer, and batched fixed-seed rollouts."""
