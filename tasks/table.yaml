# Scenario II of the paper: crumbs all over a free-standing dining table.
# The table is deeper and wider than TIAGo's reach from one pose: the base must move.
name: table
goal: (skimmed crumbs table)
robot: {model: tiago, base: [0.0, 0.0, 0.0]}
tools:
  - name: sponge
    mesh: ../meshes/sponge.stl
    area_of_effect: [0.10, 0.07]
    free_dof: {yaw: [-3.14159265, 3.14159265, 0.26179939]}
    can_absorb: [liquid, granular]
    can_push: [granular, liquid]
surfaces:
  - name: table
    pose: {xyz: [0.75, 0.80, 0.75], rpy: [0.0, 0.0, -1.57079633]}  # x along world -y, y along +x
    size: [1.60, 0.90]
    skim_edges: [-y]                 # the front long edge (world x = 0.75)
    collect_goal: [0.80, 0.08]       # the middle of the front long edge
    body: table
media:
  - name: crumbs
    kind: granular
    surface: table
    particles: {count: 400, distribution: clusters, clusters: 5, sigma: 0.05, uniform_fraction: 0.3, seed: 0}
scene:
  - {name: table, box: [0.90, 1.60, 0.75], pose: {xyz: [1.20, 0.0, 0.375]}}
  # room walls, 0.10 m thick and 2.0 m high, inner faces at x = -0.6 and 2.9, y = -2.0 and 2.0
  - {name: wall_front, box: [0.10, 4.20, 2.0], pose: {xyz: [-0.65, 0.0, 1.0]}}
  - {name: wall_back, box: [0.10, 4.20, 2.0], pose: {xyz: [2.95, 0.0, 1.0]}}
  - {name: wall_left, box: [3.50, 0.10, 2.0], pose: {xyz: [1.15, 2.05, 1.0]}}
  - {name: wall_right, box: [3.50, 0.10, 2.0], pose: {xyz: [1.15, -2.05, 1.0]}}
  # tableware standing on the table top; surface (u, v) -> world (0.75 + v, 0.80 - u)
  - {name: plate_left, cylinder: {radius: 0.12, height: 0.02}, pose: {xyz: [1.00, 0.40, 0.76]}}
  - {name: plate_right, cylinder: {radius: 0.12, height: 0.02}, pose: {xyz: [1.00, -0.40, 0.76]}}
  - {name: glass_left, cylinder: {radius: 0.04, height: 0.12}, pose: {xyz: [1.20, 0.20, 0.81]}}
  - {name: glass_right, cylinder: {radius: 0.04, height: 0.12}, pose: {xyz: [1.30, -0.25, 0.81]}}
  - {name: fruit_bowl, cylinder: {radius: 0.13, height: 0.09}, pose: {xyz: [1.40, 0.0, 0.795]}}
  - {name: vase, cylinder: {radius: 0.06, height: 0.30}, pose: {xyz: [1.45, -0.60, 0.90]}}
planner: {strategy: grid, seed: 0}
