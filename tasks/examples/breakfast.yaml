# Two goals, two tools: soak up spilled milk with the sponge, then brush the crumbs on the
# chopping board into its front-right corner. The sponge cannot push crumbs and the brush
# cannot absorb, so the plan changes tools in between.
name: breakfast
goal: (and (absorbed milk table) (collected breadcrumbs chopping_board))
robot: {model: tiago, base: [0.0, 0.0, 0.0]}
tools:
  - name: sponge
    mesh: ../../meshes/sponge.stl
    area_of_effect: [0.10, 0.07]
    free_dof: {yaw: [-3.14159265, 3.14159265, 0.26179939]}
    can_absorb: [liquid]
  - name: brush
    mesh: ../../meshes/brush.stl
    area_of_effect: [0.12, 0.05]
    free_dof: {yaw: [-3.14159265, 3.14159265, 0.26179939]}
    can_push: [granular]
surfaces:
  - name: table
    pose: {xyz: [0.55, 0.60, 0.75], rpy: [0.0, 0.0, -1.57079633]}
    size: [1.20, 0.80]
    body: table
  - name: chopping_board
    pose: {xyz: [0.63, 0.20, 0.77], rpy: [0.0, 0.0, -1.57079633]}
    size: [0.40, 0.28]
    skim_edges: [-y]
    collect_goal: [0.34, 0.06]
    body: board
media:
  - name: milk
    kind: liquid
    surface: table
    particles: {count: 200, distribution: clusters, clusters: 1, sigma: 0.04, seed: 0}
  - name: breadcrumbs
    kind: granular
    surface: chopping_board
    particles: {count: 400, distribution: clusters, clusters: 3, sigma: 0.03, uniform_fraction: 0.2, seed: 0}
scene:
  - {name: table, box: [0.80, 1.20, 0.75], pose: {xyz: [0.95, 0.0, 0.375]}}
  - {name: wall, box: [0.10, 3.0, 2.0], pose: {xyz: [1.40, 0.0, 1.0]}}
  - {name: board, box: [0.28, 0.40, 0.02], pose: {xyz: [0.77, 0.0, 0.76]}}
  - {name: bread, mesh: ../../meshes/bread.stl, pose: {xyz: [0.75, 0.35, 0.75]}}
planner: {strategy: kde, seed: 0}
