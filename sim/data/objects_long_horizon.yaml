# UniManip object library, long-horizon extension: the objects of the paper's Table VI
# (drawer cabinet, button, trash bins, bottle, batteries, breakfast, breads, a slot box).
#
# Same schema, units and frames as objects.yaml, whose materials and templates apply
# here too. Read by unimanip.sim.objects.load_object_library(extensions=True), which
# the scene loader and SimWorld use; load_object_library() alone is the paper's
# Tables I-IV (objects.yaml). Colours are basic colour names (the perception palette).
#
# Fixtures (role: fixture, shape: cabinet | button) are articulated bodies with a fixed
# base: their origin is the bottom centre of the cabinet's front face (the drawer pulls
# out along local -x, towards the robot) and of the button's housing. accent_rgba
# colours their other parts (the handle, the housing).

version: 1

objects:
  # ---- bins, trash, breakfast, breads, a slot box (origin as in objects.yaml)
  blue_bin:
    category: bin
    colour: blue
    rgba: [0.10, 0.32, 0.80, 1.0]
    shape: basket
    material: plastic
    role: container
    extents_m: [0.20, 0.16, 0.07]
    mass_kg: 0.40
    aliases: [blue bin, trash bin, recycling bin, container]
    geometry: {floor_thickness_m: 0.006, wall_thickness_m: 0.006}
  red_bin:
    category: bin
    colour: red
    rgba: [0.80, 0.12, 0.10, 1.0]
    shape: basket
    material: plastic
    role: container
    extents_m: [0.20, 0.16, 0.07]
    mass_kg: 0.40
    aliases: [red bin, trash bin, battery bin, container]
    geometry: {floor_thickness_m: 0.006, wall_thickness_m: 0.006}
  plastic_bottle:
    category: bottle
    colour: azure
    rgba: [0.40, 0.72, 0.97, 1.0]
    shape: elongated
    material: plastic
    surface: transparent   # clear PET: the depth camera sees the table through it
    role: manipulatable
    extents_m: [0.150, 0.044, 0.044]   # an empty toy water bottle lying down, neck towards -x
    mass_kg: 0.030
    aliases: [bottle, plastic bottle, water bottle]
    geometry: {squareness: 4.0, tip_ratio: 0.6}
  battery:
    category: battery
    colour: yellow
    rgba: [0.95, 0.80, 0.10, 1.0]
    shape: box
    material: plastic
    surface: reflective    # a metal-jacketed cell: holes and outliers in depth
    role: manipulatable
    extents_m: [0.050, 0.028, 0.024]   # a chunky block battery lying flat
    mass_kg: 0.045
    aliases: [batteries, cell, 9v battery]
  bread:
    category: bread
    colour: brown
    rgba: [0.72, 0.45, 0.20, 1.0]
    shape: ellipsoid
    material: organic
    role: manipulatable
    extents_m: [0.090, 0.052, 0.045]   # a small toy bun
    mass_kg: 0.035
    aliases: [bun, toast]
    geometry: {squareness: 2.6}
  bread_roll:
    category: bread roll
    colour: beige
    rgba: [0.90, 0.80, 0.60, 1.0]
    shape: ellipsoid
    material: organic
    role: manipulatable
    extents_m: [0.070, 0.050, 0.042]
    mass_kg: 0.025
    aliases: [roll, bread, bun]
    geometry: {squareness: 2.2, tip_ratio: 0.9}
  loaf:
    category: loaf
    colour: brown
    rgba: [0.55, 0.33, 0.14, 1.0]
    shape: elongated
    material: organic
    role: manipulatable
    # A toy loaf of bread, boxy. 48 mm wide: the a1's 60 mm gripper leaves 6 mm either
    # side; at 54 mm a 3 degree turn in the hand wedged it between the open fingers.
    extents_m: [0.125, 0.048, 0.050]
    mass_kg: 0.060
    aliases: [loaf of bread, bread]
    geometry: {squareness: 5.0}
  large_green_bowl:
    template: bowl
    colour: green
    rgba: [0.25, 0.66, 0.30, 1.0]
    material: ceramic
    extents_m: [0.22, 0.22, 0.065]     # a wide breakfast bowl: a banana lies in it
    mass_kg: 0.50
    geometry: {floor_thickness_m: 0.006, wall_thickness_m: 0.005, floor_radius_m: 0.08, segments: 32}
  slot_box:
    category: box with a slot
    colour: pink
    rgba: [0.96, 0.58, 0.72, 1.0]
    shape: basket
    material: wood
    role: container
    extents_m: [0.20, 0.078, 0.07]     # a narrow aperture: 186 x 64 mm inside
    mass_kg: 0.60
    aliases: [slot box, holder, box, aperture]
    geometry: {floor_thickness_m: 0.008, wall_thickness_m: 0.007}

  # ---- articulated fixtures (fixed base; origin at the bottom centre of the front face
  # for the cabinet, of the housing for the button)
  cabinet:
    category: cabinet
    colour: beige
    rgba: [0.90, 0.84, 0.68, 1.0]
    accent_rgba: [0.30, 0.30, 0.34, 1.0]   # the drawer handle: dark metal
    shape: cabinet
    material: wood
    role: fixture
    extents_m: [0.20, 0.26, 0.13]      # depth x width x height; one drawer across the front
    mass_kg: 2.0
    aliases: [drawer, drawer handle, handle, chest of drawers, cupboard]
    geometry: {wall_thickness_m: 0.01, travel_m: 0.14}
    notes: >
      The drawer front is flush with the carcass at local x = 0 and slides out along
      local -x (joint 'drawer_joint', 0 = closed, up to 0.14 m open). The handle is a
      20 x 100 x 15 mm bar standing 50 mm off the drawer front at mid height (z = 65 mm).
  button:
    category: button
    colour: green
    rgba: [0.10, 0.72, 0.22, 1.0]
    accent_rgba: [0.35, 0.35, 0.38, 1.0]   # the housing: grey
    shape: button
    material: plastic
    role: fixture
    extents_m: [0.08, 0.08, 0.042]     # housing 80 x 80 x 30 mm, cap 40 mm across, 12 mm proud
    mass_kg: 0.5
    aliases: [green button, push button, switch, green cylinder]
    geometry: {travel_m: 0.010}
    notes: >
      The cap (joint 'cap_joint', depression 0 to 10 mm) is held up by a weak spring;
      it is pressed when pushed down to its full travel.

  # ---- pouring (lh09) and a ring on a pole (lh10); origins as in objects.yaml: the
  # bottle and the ring at their centre, the peg board at its base
  open_bottle:
    category: bottle
    colour: azure
    rgba: [0.55, 0.80, 0.96, 1.0]
    shape: bottle
    material: plastic
    surface: transparent
    role: manipulatable
    extents_m: [0.048, 0.048, 0.13]    # a straight-sided toy bottle: 42 mm inside, open top
    mass_kg: 0.040
    aliases: [bottle, water bottle, open bottle, flask]
    geometry: {floor_thickness_m: 0.006, wall_thickness_m: 0.003, segments: 16}
    notes: >
      No neck and no cap, so drops leave over the whole rim when it is tipped past
      horizontal; held across its 48 mm by the 60 mm gripper. Scenes fill it with
      water drops (objects[].fill).
  green_ring:
    category: ring
    colour: green
    rgba: [0.20, 0.68, 0.28, 1.0]
    shape: ring
    material: wood
    role: manipulatable
    extents_m: [0.052, 0.052, 0.022]   # a toy stacking ring lying flat: 37 mm hole
    mass_kg: 0.020
    aliases: [ring, stacking ring, donut, hoop, brick]
    geometry: {wall_thickness_m: 0.007, segments: 16}
  peg_board:
    category: peg board
    colour: white
    rgba: [0.93, 0.92, 0.88, 1.0]
    shape: peg_board
    material: wood
    role: container
    extents_m: [0.26, 0.12, 0.08]      # plate 260 x 120 x 15 mm, pole top 80 mm up
    mass_kg: 1.5                       # heavy: a ring or cube landing on it does not shove it
    aliases: [base, pole, peg, base with a pole, stand, board]
    geometry: {floor_thickness_m: 0.015, pole_radius_m: 0.010, pole_offset_m: 0.08}
    notes: >
      One 20 mm pole (a 12-sided prism, 65 mm above the plate) stands 80 mm along the
      plate's local +x from its centre; the rest of the plate is a free support surface.
