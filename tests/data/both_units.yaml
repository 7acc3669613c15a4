robot:
  urdf: ../../models/robots/nachi7601/urdf/nachi7601.urdf
process:
  step_over_mm: 5
  step_over_m: 0.005
