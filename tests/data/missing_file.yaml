robot:
  urdf: ../../models/robots/nachi7601/urdf/no_such_robot.urdf
