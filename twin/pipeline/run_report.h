#pragma once
// The run as a person reads it: report.html in the run folder (the cell's images, the contact
// force along each path with its band and the failed segments, the tracking errors, the polish
// points marked on a top view of the die, the stage table, the program's figures), and the
// single plots of `props plot`, drawn by the same functions from the same data.

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "planners/good_path.h"
#include "twin/core/force_run.h"
#include "twin/pipeline/metrics.h"
#include "twin/pipeline/run_context.h"
#include "twin/png/png_writer.h"

namespace props {

// report.html as the stages fill it: each report adds its section (StageReport::addToPage) to
// the body, and its pictures into report/ beside the page.
struct ReportPage {
  std::filesystem::path dir;  // the run's staging folder
  std::ostringstream body;
  std::vector<std::string> files;  // written, relative to dir
  // Writes report/NAME and returns its path relative to the page.
  std::string png(const std::string& name, const RgbImage& image);
};

// `text` with HTML's special characters escaped.
std::string html(const std::string& text);
// `v` to `precision` significant digits.
std::string reportNumber(double v, int precision = 4);

// The contact force of the polish samples of `path` (-1: every path) against time, with the
// band's edges and each failed segment of that path in red.
RgbImage forcePlot(const std::vector<RunSample>& samples, const ForceBand& band,
                   const std::vector<FailedSegment>& failed, int path, int width = 960,
                   int height = 360);

// The arm's tracking along the run: the largest joint error (mrad) and the TCP's distance from
// its command (mm) against time.
RgbImage trackingPlot(const std::vector<RunSample>& samples, int width = 960, int height = 360);

// The polish points seen from above (world x right, y up), green free, red colliding, grey
// unreachable, with a legend.
RgbImage marksPlot(const std::vector<PointRecord>& marks, int width = 720, int height = 560);

// Writes report.html and report/*.png into the run's staging folder: the stage table, the
// metrics (runMetrics, computed once by the caller) and each stage report's section, in the order
// the stages ran. Returns the files written, relative.
std::vector<std::string> writeRunReport(const RunContext& ctx, const std::vector<Metric>& metrics);

}  // namespace props
