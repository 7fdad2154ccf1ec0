# Integration test of the motion planner: a cube stands between the orange and the
# blue plate, so a straight, low carry from one to the other would hit it. All three
# lie inside the wrist camera's view from the observation pose.
name: test_obstacle_between
suite: test
title: Carry past an obstacle
task_format: Put U in S
command: put the orange in the blue plate
task:
  family: put_in
  target: orange
  container: blue_plate
robot: a1
objects:
- {object: orange, xy: [0.36, 0.10], yaw: 0.0}
- {object: green_cube, xy: [0.36, -0.005], yaw: 0.0}
- {object: blue_plate, xy: [0.36, -0.15], yaw: 0.0}
