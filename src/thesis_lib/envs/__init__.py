"""Environments: finite grid worlds (this module's MDP builders) and, per Part, gymnasium envs."""
