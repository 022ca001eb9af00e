# A liquid spill on the kitchen table of scenario I, soaked up with the sponge.
# The drops are read from spill.csv (x,y in the surface frame) instead of being generated.
name: spill
goal: (absorbed water kitchen_table)
robot: {model: tiago, base: [0.0, 0.0, 0.0]}
tools:
  - name: sponge
    mesh: ../../meshes/sponge.stl
    area_of_effect: [0.10, 0.07]
    free_dof: {yaw: [-3.14159265, 3.14159265, 0.26179939]}
    can_absorb: [liquid, granular]
    can_push: [granular, liquid]
surfaces:
  - name: kitchen_table
    pose: {xyz: [0.55, 0.60, 0.75], rpy: [0.0, 0.0, -1.57079633]}  # the table top, front-left corner
    size: [1.20, 0.80]
    skim_edges: [-y]
    collect_goal: [0.60, 0.06]
    body: table
media:
  - name: water
    kind: liquid
    surface: kitchen_table
    particles: {file: spill.csv}
scene:
  - {name: table, box: [0.80, 1.20, 0.75], pose: {xyz: [0.95, 0.0, 0.375]}}
  - {name: wall, box: [0.10, 3.0, 2.0], pose: {xyz: [1.40, 0.0, 1.0]}}
  - {name: glass, cylinder: {radius: 0.04, height: 0.12}, pose: {xyz: [0.90, 0.30, 0.81]}}
planner: {strategy: kde, seed: 0}
