name: lh10_insert_bricks
suite: long-horizon
title: Insert bricks
task_format: Rigid objects, narrow aperture, multi-step
command: put the green ring on the pole and the blue cube on the base
task:
  family: multi_place
  goals:
  - {target: green_ring, relation: "on", container: peg_board}
  - {target: blue_cube, relation: "on", container: peg_board}
robot: a1
description: 'Paper Table VI, insert bricks: thread a green ring (52 mm across, 37 mm hole)
  onto the 20 mm pole of a heavy base, and put a cube on the base. Success: the ring sits
  around the pole (its centre within the 8 mm of play of the pole axis, below the top)
  and the cube rests on the base plate.'
placement:
  min_gap_m: 0.03
objects:
- object: peg_board
  yaw: 1.5707963
  region: {x: [0.34, 0.40], y: [-0.03, 0.03]}
- object: green_ring
  region: {x: [0.22, 0.44], y: [-0.27, 0.27]}
- object: blue_cube
  region: {x: [0.22, 0.44], y: [-0.27, 0.27]}
