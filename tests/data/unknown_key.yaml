robot:
  urdf: ../../models/robots/nachi7601/urdf/nachi7601.urdf
process:
  feed_rate_mm_s: 30
  spindle_speed_rpm: 3000
