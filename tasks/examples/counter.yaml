# A kitchen counter (0.9 m high) off to the robot's left, turned 60 degrees: skim the
# crumbs off the edge that faces the robot (the surface's -x edge). TIAGo must first
# drive to a base pose from which it reaches that edge as well as the crumbs.
name: counter
goal: (skimmed crumbs counter)
robot: {model: tiago, base: [0.0, 0.0, 0.0]}
tools:
  - name: sponge
    mesh: ../../meshes/sponge.stl
    area_of_effect: [0.10, 0.07]
    free_dof: {yaw: [-3.14159265, 3.14159265, 0.26179939]}
    can_absorb: [liquid, granular]
    can_push: [granular, liquid]
surfaces:
  - name: counter
    pose: {xyz: [0.7214, 0.4495, 0.9], rpy: [0.0, 0.0, 1.0472]}
    size: [0.5, 0.8]
    skim_edges: [-x]
    body: cabinet
media:
  - name: crumbs
    kind: granular
    surface: counter
    particles: {count: 100, distribution: clusters, clusters: 2, sigma: 0.04, uniform_fraction: 0.2, seed: 2}
scene:
  - {name: cabinet, box: [0.5, 0.8, 0.9], pose: {xyz: [0.5, 0.866, 0.45], rpy: [0.0, 0.0, 1.0472]}}
planner: {strategy: grid, seed: 1}
