# default_corner with the placement props layout found (the best placement reaches 100 % of the polish points and works every planned face); written from scenarios/layout/default_corner.yaml
name: default_corner
robot:
  urdf: ../../../models/robots/nachi7601/urdf/nachi7601.urdf
  base: base_link
  tip: tool0
  pose: {xyz_m: [0, 0, 0], rpy_deg: [0, 0, 0]}
die:
  name: phone_cover
  file: ../../../models/dies/phone_cover/phone_cover.step
  unit: mm
  pose: {xyz_m: [1.220933, 0.000749, 0.75], rpy_deg: [0, 0, 89.875096]}
parts:
  - name: working_table
    kind: table
    pose: {xyz_m: [1.60, 0.0, 0.0]}
    shapes:
      - box: {size_m: [0.90, 0.80, 0.05], pose: {xyz_m: [0, 0, 0.725]}}
      - box: {size_m: [0.06, 0.06, 0.70], pose: {xyz_m: [0.40, 0.35, 0.35]}}
      - box: {size_m: [0.06, 0.06, 0.70], pose: {xyz_m: [0.40, -0.35, 0.35]}}
      - box: {size_m: [0.06, 0.06, 0.70], pose: {xyz_m: [-0.40, 0.35, 0.35]}}
      - box: {size_m: [0.06, 0.06, 0.70], pose: {xyz_m: [-0.40, -0.35, 0.35]}}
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
  tip: {shape: sphere, radius_mm: 5}
  compliance:
    axis: [0, 0, 1]
    stroke_mm: 12
    stiffness_n_per_m: 2000
    preload_n: 10
    damping_n_s_per_m: 40
  shapes:
    - cylinder: {radius_mm: 45, length_mm: 80, pose: {xyz_mm: [0, 0, 40]}}
    - cylinder: {radius_mm: 20, length_mm: 40, pose: {xyz_mm: [0, 0, 100]}}
    - cylinder: {radius_mm: 3, length_mm: 40, pose: {xyz_mm: [0, 0, 140]}}
process:
  feed_rate_mm_s: 30
  approach_height_mm: 20
  pattern: zigzag
  faces: [6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22]
  step_over_mm: 5
  spacing_mm: 2
  max_tool_tilt_deg: 30
  tool_lean_deg: 15
  force_target_n: 20
  force_tolerance_n: 5
outputs:
  export: all
  images: true
  video: false
  cameras:
    - {name: die_closeup, eye_m: [1.60, -0.16, 1.12], target_m: [1.90, 0.26, 0.78], fov_deg: 35}
