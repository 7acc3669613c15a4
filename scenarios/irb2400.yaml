# The default job on a real robot: the ABB IRB 2400 from ROS-Industrial (its unmodified URDF,
# spherical wrist), polishing the phone-cover die's floor and fillets on a working table, with the
# default scenario's tool and process. Units are in the keys (_m, _mm, _deg, _mm_s, _n...); paths
# are relative to this file. `props run scenarios/irb2400.yaml` runs it.
name: irb2400

robot:
  urdf: ../models/robots/ros-industrial_abb/abb_irb2400_support/urdf/irb2400.urdf
  base: base_link
  tip: tool0
  pose: {xyz_m: [0, 0, 0], rpy_deg: [0, 0, 0]}

die:
  name: phone_cover
  file: ../models/dies/phone_cover/phone_cover.step
  unit: mm
  pose: {xyz_m: [1.05, 0.0, 0.75], rpy_deg: [0, 0, 0]}

parts:
  - name: working_table
    kind: table
    pose: {xyz_m: [1.05, 0.0, 0.0]}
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
  tip: {shape: sphere, radius_mm: 5}  # no larger than the die's 6 mm fillets
  compliance:
    axis: [0, 0, 1]
    stroke_mm: 12
    stiffness_n_per_m: 2000
    preload_n: 10
    damping_n_s_per_m: 40
  # Holder, spindle and a stem towards the ball, the parts that do not slide: the stem ends 15 mm
  # behind the ball's centre (more than the press, 5 mm), the spindle stays above the 32 mm deep
  # pocket while the ball works the fillets beside the walls.
  shapes:
    - cylinder: {radius_mm: 45, length_mm: 80, pose: {xyz_mm: [0, 0, 40]}}
    - cylinder: {radius_mm: 20, length_mm: 40, pose: {xyz_mm: [0, 0, 100]}}
    - cylinder: {radius_mm: 3, length_mm: 40, pose: {xyz_mm: [0, 0, 140]}}

process:
  feed_rate_mm_s: 30
  approach_height_mm: 20
  pattern: zigzag
  # The whole cavity, as the default job: walls (6-13), fillets (14-21) and floor (22), the walls
  # with a tilted tool.
  faces: [6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22]
  step_over_mm: 5
  spacing_mm: 2
  # The ball works the fillets with its side: the tool leans at most 30 degrees from an axis that
  # is itself 15 degrees off plumb away from the robot (the IRB's compact wrist meets the spindle
  # when the tool leans back at it), which keeps the spindle out of the pocket.
  max_tool_tilt_deg: 30
  tool_lean_deg: -15
  force_target_n: 20
  force_tolerance_n: 5

outputs:
  # The robot program, in these controller languages, when the run validates (export/).
  export: [rapid]
  images: true
  video: false
  # Cameras of this job besides the presets (iso, top, front, side, grid): a close look at the die.
  cameras:
    - {name: die_closeup, eye_m: [0.75, -0.42, 1.12], target_m: [1.05, 0.0, 0.78], fov_deg: 35}
