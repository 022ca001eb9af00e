# A tray on the kitchen table: brush the crumbs into its front-right corner, 6 cm from
# two of its edges, where they can be picked up. Pushing diagonally into that corner
# would push part of the pile off the tray, so every way in runs along an edge; the
# goal-directed tree must not bring the crumbs past the goal and back (a turn back in
# place leaves the pile behind the brush).
name: tray
goal: (collected crumbs tray)
robot: {model: tiago, base: [0.0, 0.0, 0.0]}
tools:
  - name: brush
    mesh: ../../meshes/brush.stl
    area_of_effect: [0.12, 0.05]
    free_dof: {yaw: [-3.14159265, 3.14159265, 0.26179939]}
    can_push: [granular]
surfaces:
  - name: tray
    # the tray's top: world x 0.63..0.97, y -0.21..0.21, z 0.77
    pose: {xyz: [0.63, 0.21, 0.77], rpy: [0.0, 0.0, -1.57079633]}
    size: [0.42, 0.34]
    collect_goal: [0.36, 0.06]
    body: tray_base
media:
  - name: crumbs
    kind: granular
    surface: tray
    particles: {count: 250, distribution: uniform, seed: 1}
scene:
  - {name: table, box: [0.80, 1.20, 0.75], pose: {xyz: [0.95, 0.0, 0.375]}}
  - {name: tray_base, box: [0.36, 0.44, 0.02], pose: {xyz: [0.80, 0.0, 0.76]}}
planner: {strategy: grid, seed: 0}
