"""Companion library of the executable book reproducing three reinforcement-learning theses.

Part I (thesis 000, Ferrante 2007): proto-value functions and representation transfer.
Part II (thesis 001, Cordella 2018): DDPG for map-less navigation.
Part III (thesis 002, Mecchia 2020): fitted Q iteration with tree ensembles vs DQN for highway driving.

Experiments read their budgets from :mod:`thesis_lib.core.profiles`, run through :mod:`thesis_lib.core.runner`
and register their figures and claims in :mod:`thesis_lib.core.registry`.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("thesis_lib")
except PackageNotFoundError:  # running from a source tree that was not installed
    __version__ = "0+unknown"

__all__ = ["__version__"]
