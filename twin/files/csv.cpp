#include "twin/files/csv.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "twin/core/error.h"
#include "twin/core/input_file.h"

namespace props {
namespace {

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) {
    const auto first = cell.find_first_not_of(" \t\r");
    const auto last = cell.find_last_not_of(" \t\r");
    cells.push_back(first == std::string::npos ? "" : cell.substr(first, last - first + 1));
  }
  if (!line.empty() && line.back() == ',') cells.push_back("");
  return cells;
}

std::string joined(const std::vector<std::string>& cells) {
  std::string s;
  for (const auto& c : cells) s += (s.empty() ? "" : ",") + c;
  return s;
}

}  // namespace

std::vector<std::string> jointHeader(int dof) {
  std::vector<std::string> h;
  for (int k = 1; k <= dof; ++k) h.push_back("q" + std::to_string(k));
  return h;
}

std::vector<Eigen::VectorXd> readNumericCsv(const std::string& path,
                                            const std::vector<std::string>& header) {
  checkInputFile(path, "CSV file");
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the file");
  const int width = static_cast<int>(header.size());
  std::string line;
  int line_no = 0;
  bool have_header = false;
  std::vector<Eigen::VectorXd> rows;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto cells = splitCsv(line);
    if (!have_header) {
      if (cells != header) {
        throw InputError(placeIn(path, line_no) + ": expected the header '" + joined(header) + "'");
      }
      have_header = true;
      continue;
    }
    if (static_cast<int>(cells.size()) != width) {
      throw InputError(placeIn(path, line_no) + ": expected " + std::to_string(width) +
                       " values, got " + std::to_string(cells.size()));
    }
    Eigen::VectorXd row(width);
    for (int k = 0; k < width; ++k) {
      std::size_t used = 0;
      double v = 0.0;
      try {
        v = std::stod(cells[k], &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (cells[k].empty() || used != cells[k].size() || !std::isfinite(v)) {
        throw InputError(placeIn(path, line_no) + ": column " + header[k] +
                         ": expected a number, got '" + cells[k] + "'");
      }
      row[k] = v;
    }
    rows.push_back(row);
  }
  if (!have_header)
    throw InputError(path + ": empty file: expected the header '" + joined(header) + "'");
  return rows;
}

std::string csvRow(const double* values, int count) {
  std::string s;
  char buf[40];
  for (int k = 0; k < count; ++k) {
    std::snprintf(buf, sizeof buf, "%.17g", values[k]);
    if (k) s += ',';
    s += buf;
  }
  return s;
}

std::string toolPathCsv(const std::vector<ToolPath>& paths) {
  std::string out = "seq,face,pass,idx,kind,x,y,z,nx,ny,nz,feed\n";
  std::size_t seq = 0;
  char line[512];
  for (const ToolPath& path : paths) {
    int pass = -1, idx = 0;
    for (const ToolPathPoint& p : path.points) {
      idx = p.pass == pass ? idx + 1 : 0;
      pass = p.pass;
      std::snprintf(line, sizeof line, "%zu,%d,%d,%d,%s,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.9g\n",
                    seq++, path.face_index, p.pass, idx, toString(p.kind), p.p_P.x(), p.p_P.y(),
                    p.p_P.z(), p.n_P.x(), p.n_P.y(), p.n_P.z(), p.feed_m_per_s);
      out += line;
    }
  }
  return out;
}

std::string surfaceGridCsv(const std::vector<SurfaceGridPoint>& grid) {
  std::string out = "face,u,v,x,y,z,nx,ny,nz\n";
  char line[512];
  for (const SurfaceGridPoint& g : grid) {
    std::snprintf(line, sizeof line, "%d,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g\n", g.face,
                  g.u, g.v, g.p.x(), g.p.y(), g.p.z(), g.n.x(), g.n.y(), g.n.z());
    out += line;
  }
  return out;
}

}  // namespace props
