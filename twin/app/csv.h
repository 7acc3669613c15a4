#pragma once
// Numeric CSV files with a fixed header, as the subcommands read them: every row is read and
// checked before anything is computed, and a bad row names the file and the line.

#include <string>
#include <vector>

#include <Eigen/Core>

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

}  // namespace props
