# UniManip object library: every object the paper's tables name.
#
# Read and validated by unimanip.sim.objects.load_object_library (a malformed entry is
# reported as a SceneError naming the entry and the field).
#
# Units: metres, kilograms. Local frame: z up; elongated objects lie along x.
# extents_m: full size (x, y, z) in the resting pose; for plates and bowls x = y is the
#   rim's outer (circumscribed) diameter.
# Body frame origin in pybullet: graspables (role manipulatable/both) at the geometric
#   centre (bounding-box centre), containers at the base (bottom centre of the floor).
#
# Why toy sizes: the paper's robot (Galaxea A1) has a two-finger gripper that opens
# 0-60 mm and grasps top-down, and it picks up every fruit in the tables. So the
# objects in those experiments were toy / small-size fruit, and so are ours: every
# graspable object is at most 55 mm across its narrowest horizontal axis (5 mm of
# clearance for the fingers). Real oranges, apples, mangoes, eggplants and bananas are
# larger; their toy versions are what fits. Masses are those of the toy-size object at a
# plausible density (fruit ~0.6-0.9 g/cm^3, wood ~0.6), 10-150 g.
#
# Friction comes from the material table below (an entry may override any value).
# Lateral friction 0.9-1.1 lets a parallel-jaw friction grasp hold 150 g with modest
# force. Rolling/spinning friction are pybullet's lever arms (metres): ~1 mm stops a
# round fruit from rolling across the table forever (a real one stops within
# centimetres) without gluing it in place. Pybullet multiplies lateral frictions of
# the two bodies and combines rolling as r_a * f_b + r_b * f_a.
#
# Fields of an entry: category, colour, rgba, shape (sphere | ellipsoid | elongated |
# box | plate | bowl | basket), material (a key of `materials`), optional surface
# (matte | transparent | reflective: how a depth camera sees it; default matte), role (manipulatable |
# container | both), extents_m, mass_kg, aliases, optional geometry knobs (see
# unimanip.sim.shapes.ShapeParams), optional grasp_width_m (default: the narrowest
# horizontal size), optional lateral/rolling/spinning_friction, restitution,
# linear/angular_damping, notes. `template: <name>` merges a template's fields first.

version: 1

materials:
  organic: {lateral_friction: 1.0, rolling_friction: 0.001, spinning_friction: 0.001}
  plastic: {lateral_friction: 0.9, rolling_friction: 0.0005, spinning_friction: 0.001}
  ceramic: {lateral_friction: 0.8, rolling_friction: 0.0005, spinning_friction: 0.001}
  wood:    {lateral_friction: 1.0, rolling_friction: 0.0005, spinning_friction: 0.001}
  wicker:  {lateral_friction: 1.1, rolling_friction: 0.001, spinning_friction: 0.002}

templates:
  cube:
    category: cube
    shape: box
    material: wood
    role: both            # picked up, and a support: "put blue cube on green cube"
    extents_m: [0.04, 0.04, 0.04]
    mass_kg: 0.04         # 64 cm^3 of wood
    aliases: [block, brick]
  plate:
    category: plate
    shape: plate
    material: plastic
    role: container
    extents_m: [0.18, 0.18, 0.02]   # 18 cm rim, 2 cm tall
    mass_kg: 0.30
    aliases: [dish, saucer]
    geometry: {floor_thickness_m: 0.005, wall_thickness_m: 0.004, floor_radius_m: 0.065, segments: 32}
  bowl:
    category: bowl
    shape: bowl
    material: plastic
    role: container
    extents_m: [0.16, 0.16, 0.06]   # 16 cm rim, 6 cm deep
    mass_kg: 0.35
    aliases: [basin]
    geometry: {floor_thickness_m: 0.006, wall_thickness_m: 0.005, floor_radius_m: 0.05, segments: 28}

objects:
  # ---- fruit and vegetables (toy size; origin at the centre)
  orange:
    category: orange
    colour: orange
    rgba: [1.0, 0.50, 0.05, 1.0]
    shape: sphere
    material: organic
    role: manipulatable
    extents_m: [0.05, 0.05, 0.05]
    mass_kg: 0.055
    aliases: [tangerine, mandarin, citrus]
  apple:
    category: apple
    colour: red
    rgba: [0.78, 0.08, 0.10, 1.0]
    shape: ellipsoid
    material: organic
    role: manipulatable
    extents_m: [0.052, 0.052, 0.046]   # slightly squashed
    mass_kg: 0.055
    aliases: [red apple]
  mango:
    category: mango
    colour: yellow
    rgba: [0.98, 0.70, 0.12, 1.0]
    shape: ellipsoid
    material: organic
    role: manipulatable
    extents_m: [0.080, 0.052, 0.046]
    mass_kg: 0.090
    aliases: []
    geometry: {tip_ratio: 0.8, squareness: 2.2}
  tomato:
    category: tomato
    colour: red
    rgba: [0.90, 0.18, 0.08, 1.0]
    shape: ellipsoid
    material: organic
    role: manipulatable
    extents_m: [0.046, 0.046, 0.040]
    mass_kg: 0.042
    aliases: [cherry tomato]
  strawberry:
    category: strawberry
    colour: red
    rgba: [0.86, 0.06, 0.16, 1.0]
    shape: ellipsoid
    material: organic
    role: manipulatable
    extents_m: [0.042, 0.034, 0.032]   # lying on its side, tip towards -x
    mass_kg: 0.018
    aliases: [berry]
    geometry: {tip_ratio: 0.35}
  grape:
    category: grape
    colour: purple
    rgba: [0.45, 0.14, 0.42, 1.0]
    shape: ellipsoid
    material: organic
    role: manipulatable
    extents_m: [0.028, 0.024, 0.024]   # one big toy grape
    mass_kg: 0.010
    aliases: [grapes]
  carambola:
    category: carambola
    colour: yellow
    rgba: [0.93, 0.86, 0.28, 1.0]
    shape: ellipsoid
    material: organic
    role: manipulatable
    extents_m: [0.090, 0.052, 0.050]   # five ridges around x; rests on two of them
    mass_kg: 0.070
    aliases: [star fruit, starfruit]
    geometry: {star_points: 5, star_depth: 0.3, squareness: 2.3, tip_ratio: 0.85}
  carrot:
    category: carrot
    colour: orange
    rgba: [0.95, 0.42, 0.06, 1.0]
    shape: elongated
    material: organic
    role: manipulatable
    extents_m: [0.130, 0.030, 0.030]   # point towards -x
    mass_kg: 0.045
    aliases: []
    geometry: {tip_ratio: 0.2, squareness: 2.6}
  eggplant:
    category: eggplant
    colour: purple
    rgba: [0.28, 0.08, 0.32, 1.0]
    shape: elongated
    material: organic
    role: manipulatable
    extents_m: [0.120, 0.048, 0.048]   # stem end towards -x
    mass_kg: 0.085
    aliases: [aubergine, brinjal]
    geometry: {tip_ratio: 0.55, squareness: 2.3}
  pepper:
    category: pepper
    colour: red
    rgba: [0.82, 0.05, 0.04, 1.0]
    shape: elongated
    material: organic
    role: manipulatable
    extents_m: [0.090, 0.048, 0.048]   # an elongated sweet pepper, four lobes
    mass_kg: 0.050                     # hollow, so light for its size
    aliases: [bell pepper, sweet pepper, capsicum, red pepper]
    geometry: {star_points: 4, star_depth: 0.10, squareness: 3.0, tip_ratio: 0.6}
  banana:
    category: banana
    colour: yellow
    rgba: [0.98, 0.85, 0.22, 1.0]
    shape: elongated
    material: organic
    role: manipulatable
    extents_m: [0.170, 0.056, 0.034]   # y = thickness 34 mm + 22 mm bend
    mass_kg: 0.100
    grasp_width_m: 0.034
    aliases: []
    geometry: {bend_m: 0.022, squareness: 3.0}
  cucumber:
    category: cucumber
    colour: green
    rgba: [0.14, 0.42, 0.12, 1.0]
    shape: elongated
    material: organic
    role: manipulatable
    extents_m: [0.150, 0.040, 0.040]
    mass_kg: 0.120
    aliases: [cuke]
    geometry: {squareness: 4.0, tip_ratio: 0.85}

  # ---- cubes (graspable and a support; origin at the centre)
  blue_cube:   {template: cube, colour: blue,   rgba: [0.10, 0.25, 0.85, 1.0]}
  green_cube:  {template: cube, colour: green,  rgba: [0.10, 0.62, 0.20, 1.0]}
  red_cube:    {template: cube, colour: red,    rgba: [0.85, 0.10, 0.10, 1.0]}
  yellow_cube: {template: cube, colour: yellow, rgba: [0.97, 0.85, 0.10, 1.0]}

  # ---- containers (origin at the base)
  yellow_plate: {template: plate, colour: yellow, rgba: [0.98, 0.86, 0.20, 1.0]}
  green_plate:  {template: plate, colour: green,  rgba: [0.30, 0.70, 0.30, 1.0]}
  blue_plate:   {template: plate, colour: blue,   rgba: [0.15, 0.30, 0.85, 1.0]}
  azure_plate:  {template: plate, colour: azure,  rgba: [0.40, 0.72, 0.97, 1.0]}
  pink_plate:   {template: plate, colour: pink,   rgba: [0.96, 0.58, 0.72, 1.0]}
  beige_plate:
    template: plate
    colour: beige
    rgba: [0.90, 0.84, 0.68, 1.0]
    material: ceramic
    mass_kg: 0.45          # ceramic is heavier than the plastic plates
  blue_bowl: {template: bowl, colour: blue, rgba: [0.12, 0.28, 0.82, 1.0]}
  pink_bowl: {template: bowl, colour: pink, rgba: [0.95, 0.55, 0.70, 1.0]}
  basket:
    category: basket
    colour: brown
    rgba: [0.62, 0.43, 0.22, 1.0]
    shape: basket
    material: wicker
    role: container
    extents_m: [0.24, 0.18, 0.09]
    mass_kg: 0.45
    aliases: [bin, crate, hamper]
    geometry: {floor_thickness_m: 0.008, wall_thickness_m: 0.008}
