# Scenario III of the paper: snow on a car's windshield, a pane inclined 45 deg
# and rising away from the robot. Parts of it are reachable only from some base poses.
name: windshield
goal: (skimmed snow windshield)
robot: {model: tiago, base: [0.0, 0.0, 0.0]}
tools:
  - name: sponge
    mesh: ../meshes/sponge.stl
    area_of_effect: [0.10, 0.07]
    free_dof: {yaw: [-3.14159265, 3.14159265, 0.26179939]}
    can_absorb: [liquid, granular]
    can_push: [granular, liquid]
surfaces:
  - name: windshield
    # x along the lower edge towards -y, y up the slope; -y is the lower edge, +-x the sides
    pose: {xyz: [0.75, 0.65, 0.85], rpy: [0.78539816, 0.0, -1.57079633]}
    size: [1.30, 0.60]
    skim_edges: [-y, -x, +x]
    collect_goal: [0.65, 0.08]       # the middle of the lower edge
    body: pane
media:
  - name: snow
    kind: granular
    surface: windshield
    particles: {count: 400, distribution: clusters, clusters: 2, sigma: 0.06, uniform_fraction: 0.5, seed: 0}
scene:
  # the pane: a 1 cm slab just under the surface plane (centre = frame + R (0.65, 0.30, -0.005))
  - {name: pane, box: [1.30, 0.60, 0.01], pose: {xyz: [0.96566757, 0.0, 1.05859650], rpy: [0.78539816, 0.0, -1.57079633]}}
  # car body x 0.70-1.60, y -0.75-0.75, z 0-0.80: its front-top edge lies in the pane's plane
  - {name: car_body, box: [0.90, 1.50, 0.80], pose: {xyz: [1.15, 0.0, 0.40]}}
  # roof x 1.18-2.40, y -0.75-0.75, z 1.20-1.28
  - {name: roof, box: [1.22, 1.50, 0.08], pose: {xyz: [1.79, 0.0, 1.24]}}
planner: {strategy: kde, seed: 0}
