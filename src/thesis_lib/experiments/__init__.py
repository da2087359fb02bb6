"""Experiments: one function per thesis figure or table, taking a profile and returning plain data."""
