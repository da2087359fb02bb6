"""The Background chapter (thesis 002 ch. 2; thesis 000 sec. 2.1; thesis 001 ch. 3): MDPs, value and
policy iteration, SARSA and Q-learning, checked against exact answers."""
