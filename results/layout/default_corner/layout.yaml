# props layout scenarios/layout/default_corner.yaml --vary die: the best placement reaches 100 % of the polish points and works every planned face
die:
  pose: {xyz_m: [1.2209, 0.0007, 0.7500], rpy_deg: [0.000, -0.000, 89.875]}
