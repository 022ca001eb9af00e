# Scenario I of the paper: breadcrumbs on a chopping board on a kitchen table.
# World frame: the robot starts at the origin facing +x, z up.
name: chopping_board
goal: (collected breadcrumbs chopping_board)
robot: {model: tiago, base: [0.0, 0.0, 0.0]}
tools:
  - name: sponge
    mesh: ../meshes/sponge.stl            # 0.10 x 0.07 x 0.04 m, origin at the contact face centre
    area_of_effect: [0.10, 0.07]
    free_dof: {yaw: [-3.14159265, 3.14159265, 0.26179939]}   # the full circle in 15 deg steps
    can_absorb: [liquid, granular]
    can_push: [granular, liquid]
surfaces:
  - name: chopping_board
    pose: {xyz: [0.63, 0.20, 0.77], rpy: [0.0, 0.0, -1.57079633]}  # -y is the board's front edge
    size: [0.40, 0.28]
    skim_edges: [-y]
    collect_goal: [0.34, 0.06]                                       # near the front-right corner
    body: board
media:
  - name: breadcrumbs
    kind: granular
    surface: chopping_board
    particles: {count: 400, distribution: clusters, clusters: 3, sigma: 0.03, uniform_fraction: 0.2, seed: 0}
scene:
  - {name: table, box: [0.80, 1.20, 0.75], pose: {xyz: [0.95, 0.0, 0.375]}}
  - {name: wall, box: [0.10, 3.0, 2.0], pose: {xyz: [1.40, 0.0, 1.0]}}
  - {name: board, box: [0.28, 0.40, 0.02], pose: {xyz: [0.77, 0.0, 0.76]}}
  - {name: bread, box: [0.20, 0.10, 0.10], pose: {xyz: [0.75, 0.35, 0.80]}}
  - {name: bread_heel, box: [0.07, 0.07, 0.05], pose: {xyz: [0.865, 0.155, 0.795]}}
planner: {strategy: kde, seed: 0}
