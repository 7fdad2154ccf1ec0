"""The pybullet workcell: robots, wrist camera, object library, scenes, judges and oracles.

Only this package reads the simulator's ground truth.
"""
