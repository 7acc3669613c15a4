#pragma once
// The run as a person reads it: report.html in the run folder (the cell's images, the contact
// force along each path with its band and the failed segments, the tracking errors, the polish
// points marked on a top view of the die, the stage table, the program's figures), and the
// single plots of `props plot`, drawn by the same functions from the same data.

#include <string>
#include <vector>

#include "planners/good_path.h"
#include "twin/core/force_run.h"
#include "twin/pipeline/metrics.h"
#include "twin/pipeline/run_context.h"
#include "twin/png/png_writer.h"

namespace props {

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

// Writes report.html and report/*.png into the run's staging folder: what the run's stages left
// there (images, marks.csv), its typed results and its metrics (runMetrics, computed once by the
// caller). Returns the files written, relative.
std::vector<std::string> writeRunReport(const RunContext& ctx, const std::vector<Metric>& metrics);

}  // namespace props
