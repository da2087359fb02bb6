"""Reinforcement-learning algorithms, one concept per module (see each module's docstring)."""
