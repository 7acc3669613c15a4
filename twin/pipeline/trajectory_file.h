#pragma once
// trajectory.csv: the run's one trajectory, knot by knot, written by the trajectory stage and read
// back by `props video RUN_DIR`. One schema for both (trajectoryHeader):
//   t_s,path,point,global_point,pass,kind,eased,q1,...,qN,x_m,y_m,z_m,qw,qx,qy,qz
// t_s the knot's time from the start; path and point the tool path and its point the move heads
// for (global_point counted over every path); kind the move's kind as the database codes it
// (0 approach, 1 polish, 2 link, 3 retract); eased 1 for a joint-space move between paths that
// starts and ends at rest; q the joints (radians, metres); x..qz the commanded tool centre point
// in the world frame (metres, unit quaternion). Every number is written in full double precision
// ("%.17g"), so the file read back is the trajectory bit for bit, and its SHA-256 is the
// trajectory's identity (`trajectory_sha256` in every stage that used it).

#include <string>
#include <vector>

#include "twin/core/trajectory.h"

namespace props {

std::vector<std::string> trajectoryHeader(int dof);

// The file's content (header and one row a knot).
std::string trajectoryCsv(const Trajectory& trajectory, int dof);

// Reads a file written by trajectoryCsv for an arm of `dof` joints. Throws InputError naming the
// file and line for a wrong header, a bad row, a kind out of range or times that go back.
Trajectory readTrajectoryCsv(const std::string& path, int dof);

}  // namespace props
