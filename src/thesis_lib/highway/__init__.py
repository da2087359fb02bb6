"""Part III (thesis 002, Mecchia 2020): fitted Q iteration with tree ensembles against DQN in
DeepTraffic (re-implemented), with highway-env as a second simulator."""
