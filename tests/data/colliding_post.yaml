# The default job with a post standing in the robot's base: every configuration of the program
# collides (base_link against the post), which `props run` must report (tests/cli/cli_test.cpp).
# The planned path as it is, joined by lift-and-move links (no good path, which would refuse to
# start from a home that collides: `props plan` on this file checks that).
name: colliding_post

planning:
  good_path: false

robot:
  urdf: ../../models/robots/nachi7601/urdf/nachi7601.urdf
  base: base_link
  tip: tool0
  pose: {xyz_m: [0, 0, 0], rpy_deg: [0, 0, 0]}

die:
  name: phone_cover
  file: ../../models/dies/phone_cover/phone_cover.step
  unit: mm
  pose: {xyz_m: [1.25, 0.0, 0.75], rpy_deg: [0, 0, 0]}

parts:
  - name: working_table
    kind: table
    pose: {xyz_m: [1.25, 0.0, 0.0]}
    shapes:
      - box: {size_m: [0.90, 0.80, 0.05], pose: {xyz_m: [0, 0, 0.725]}}
      - box: {size_m: [0.06, 0.06, 0.70], pose: {xyz_m: [0.40, 0.35, 0.35]}}
      - box: {size_m: [0.06, 0.06, 0.70], pose: {xyz_m: [0.40, -0.35, 0.35]}}
      - box: {size_m: [0.06, 0.06, 0.70], pose: {xyz_m: [-0.40, 0.35, 0.35]}}
      - box: {size_m: [0.06, 0.06, 0.70], pose: {xyz_m: [-0.40, -0.35, 0.35]}}
  - name: post
    kind: fixture
    pose: {xyz_m: [0.0, 0.0, 0.0]}
    shapes:
      - box: {size_m: [0.08, 0.08, 0.30], pose: {xyz_m: [0, 0, 0.15]}}
  - name: tool_stand
    kind: tool_stand
    pose: {xyz_m: [0.2, -1.0, 0.0], rpy_deg: [0, 0, 0]}
    shapes:
      - pyramid: {base_m: [0.40, 0.40], top_m: [0.20, 0.20], height_m: 0.90}
      - box: {size_m: [0.30, 0.30, 0.04], pose: {xyz_m: [0, 0, 0.92]}}

tool:
  name: compliant_spindle
  mount: {xyz_mm: [0, 0, 0], rpy_deg: [0, 0, 0]}
  tcp: {xyz_mm: [0, 0, 180]}
  tip: {shape: sphere, radius_mm: 5}  # no larger than the die's 6 mm fillets
  compliance:
    axis: [0, 0, 1]
    stroke_mm: 12
    stiffness_n_per_m: 2000
    preload_n: 10
    damping_n_s_per_m: 40
  shapes:
    - cylinder: {radius_mm: 45, length_mm: 100, pose: {xyz_mm: [0, 0, 50]}}
    - cylinder: {radius_mm: 20, length_mm: 60, pose: {xyz_mm: [0, 0, 130]}}

process:
  feed_rate_mm_s: 30
  approach_height_mm: 20
  pattern: zigzag
  # The pocket's floor (22) and fillets (14-21). The drafted walls (6-13) need a tilted tool: a
  # 180 mm tool cannot lie along their normals in an 86 mm pocket.
  faces: [22]
  step_over_mm: 5
  spacing_mm: 2
  force_target_n: 20
  force_tolerance_n: 5

outputs:
  images: false
  video: false
