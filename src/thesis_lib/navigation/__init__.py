"""Part II (thesis 001, Cordella 2018): DDPG map-less navigation from 16 laser ranges in a 2-D
physics world, its evaluation suites, ablations and the exported, ROS-like deployment."""
