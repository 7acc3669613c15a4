#pragma once
// Numeric CSV files with a fixed header, as the subcommands read them: every row is read and
// checked before anything is computed, and a bad row names the file and the line.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "twin/core/die.h"
#include "twin/core/tool_path.h"

namespace props {

// The header must be exactly `header` (spaces around cells ignored); blank lines are skipped.
// Throws InputError for a missing file, a wrong header, a row of the wrong length or a cell
// that is not a finite number.
std::vector<Eigen::VectorXd> readNumericCsv(const std::string& path,
                                            const std::vector<std::string>& header);

// q1,...,qN
std::vector<std::string> jointHeader(int dof);

// "%.17g" of each value, comma separated: full double precision.
std::string csvRow(const double* values, int count);

// The tool-path CSV: seq,face,pass,idx,kind,x,y,z,nx,ny,nz,feed (metres, m/s; n the face's unit
// outward normal; idx the point's index in its pass).
std::string toolPathCsv(const std::vector<ToolPath>& paths);

// The surface-grid CSV: face,u,v,x,y,z,nx,ny,nz.
std::string surfaceGridCsv(const std::vector<SurfaceGridPoint>& grid);

}  // namespace props
