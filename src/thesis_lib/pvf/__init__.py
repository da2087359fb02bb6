"""Part I (thesis 000, Ferrante 2007): proto-value functions from graph Laplacians, policy-based PVFs,
LSPI / representation policy iteration, and transfer across goals and domains in the three-rooms
grid world."""
