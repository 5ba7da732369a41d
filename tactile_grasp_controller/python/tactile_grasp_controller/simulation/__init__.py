"""Simulated grasps: the real controller core on the simulated TIAGo gripper, and the paper's
experiments on top of them."""
