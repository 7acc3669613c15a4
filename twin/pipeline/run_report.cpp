#include "twin/pipeline/run_report.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>

#include "twin/files/atomic_file.h"
#include "twin/pipeline/metrics.h"
#include "twin/pipeline/report.h"
#include "twin/pipeline/summary.h"
#include "twin/png/bitmap_font.h"
#include "twin/png/chart.h"

namespace props {
namespace fs = std::filesystem;
namespace {

constexpr std::array<std::uint8_t, 3> kBlue = {31, 119, 180}, kGreen = {44, 160, 44},
                                      kRed = {214, 39, 40}, kGrey = {150, 150, 150},
                                      kOrange = {255, 127, 14};

// About this many points a series at most: a chart is a few hundred pixels wide.
constexpr std::size_t kMaxPoints = 4000;

void thin(ChartSeries& s) {
  if (s.x.size() <= kMaxPoints) return;
  const std::size_t step = (2 * s.x.size() + kMaxPoints - 1) / kMaxPoints;
  ChartSeries t = s;
  t.x.clear();
  t.y.clear();
  for (std::size_t i = 0; i < s.x.size(); i += step) {
    // The lowest and the highest of each stretch, in time order: a one-sample spike or dip
    // stays visible.
    std::size_t lo = i, hi = i;
    for (std::size_t k = i; k < std::min(s.x.size(), i + step); ++k) {
      if (s.y[k] < s.y[lo]) lo = k;
      if (s.y[k] > s.y[hi]) hi = k;
    }
    for (const std::size_t k : {std::min(lo, hi), std::max(lo, hi)}) {
      t.x.push_back(s.x[k]);
      t.y.push_back(s.y[k]);
    }
  }
  s = std::move(t);
}

}  // namespace

std::string html(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string reportNumber(double v, int precision) {
  std::ostringstream s;
  s << std::setprecision(precision) << v;
  return s.str();
}

std::string ReportPage::png(const std::string& name, const RgbImage& image) {
  writePng((dir / "report" / name).string(), image);
  files.push_back("report/" + name);
  return files.back();
}

RgbImage forcePlot(const std::vector<RunSample>& samples, const ForceBand& band,
                   const std::vector<FailedSegment>& failed, int path, int width, int height) {
  ChartSeries force{"force", {}, {}, kBlue};
  double t0 = INFINITY, t1 = -INFINITY;
  for (const RunSample& s : samples) {
    if (s.kind != MoveKind::kPolish || (path >= 0 && s.path != path)) continue;
    force.x.push_back(s.t_s);
    force.y.push_back(s.force_n);
    t0 = std::min(t0, s.t_s);
    t1 = std::max(t1, s.t_s);
  }
  if (force.x.empty()) {
    t0 = 0.0;
    t1 = 1.0;
  }
  ChartSeries band_edges{"band", {}, {}, kGreen};
  band_edges.marker_radius = 0;
  band_edges.line_width = 1;
  band_edges.x = {t0, t1, t1, t0, t1};
  band_edges.y = {band.low(), band.low(), NAN, band.high(), band.high()};
  thin(force);
  force.marker_radius = 0;
  force.line_width = 1;
  // Every failed segment of the path in one series, its samples marked, broken between segments.
  ChartSeries bad{"failed", {}, {}, kRed};
  bad.marker_radius = 2;
  bad.line_width = 1;
  for (const FailedSegment& f : failed) {
    if ((path >= 0 && f.path != path) || f.samples == 0) continue;
    for (const RunSample& s : samples) {
      if (s.kind == MoveKind::kPolish && s.path == f.path && s.t_s >= f.t_begin_s - 1e-9 &&
          s.t_s <= f.t_end_s + 1e-9) {
        bad.x.push_back(s.t_s);
        bad.y.push_back(s.force_n);
      }
    }
    bad.x.push_back(f.t_end_s);
    bad.y.push_back(NAN);
  }
  std::vector<ChartSeries> series = {band_edges, force};
  if (!bad.x.empty()) series.push_back(bad);
  ChartSpec spec;
  spec.title = path >= 0 ? "contact force, path " + std::to_string(path) : "contact force";
  spec.x_label = "t (s)";
  spec.y_label = "force (N)";
  spec.width = width;
  spec.height = height;
  return lineChart(spec, series);
}

RgbImage trackingPlot(const std::vector<RunSample>& samples, int width, int height) {
  ChartSeries joint{"joint error (mrad)", {}, {}, kBlue}, tcp{"tcp error (mm)", {}, {}, kOrange};
  joint.marker_radius = tcp.marker_radius = 0;
  joint.line_width = tcp.line_width = 1;
  for (const RunSample& s : samples) {
    joint.x.push_back(s.t_s);
    joint.y.push_back(s.joint_error_rad * 1e3);
    tcp.x.push_back(s.t_s);
    tcp.y.push_back((s.p_WC - s.p_WC_cmd).norm() * 1e3);
  }
  thin(joint);
  thin(tcp);
  ChartSpec spec;
  spec.title = "tracking";
  spec.x_label = "t (s)";
  spec.y_label = "mrad / mm";
  spec.width = width;
  spec.height = height;
  return lineChart(spec, {joint, tcp});
}

RgbImage marksPlot(const std::vector<PointRecord>& marks, int width, int height) {
  RgbImage img(width, height);
  const int margin = 40, legend = 24;
  drawText(img, margin, 10, "POLISH POINTS FROM ABOVE (X RIGHT, Y UP)", 2, {0, 0, 0});
  Eigen::AlignedBox2d box;
  for (const PointRecord& m : marks) box.extend(m.p_W.head<2>());
  if (box.isEmpty()) {
    drawText(img, margin, height / 2, "NO POLISH POINTS", 2, {0, 0, 0});
    return img;
  }
  const Eigen::Vector2d size = box.sizes().cwiseMax(1e-6);
  const double scale = std::min((width - 2.0 * margin) / size.x(),
                                (height - 2.0 * margin - legend - 20.0) / size.y());
  const Eigen::Vector2d mid = box.center();
  const Rgb8 colors[3] = {kGreen, kRed, kGrey};
  int counts[3] = {0, 0, 0};
  // Free first, so that the marked points lie on top.
  for (int pass = 0; pass < 3; ++pass) {
    const int want = pass == 0 ? 0 : pass == 1 ? 2 : 1;
    for (const PointRecord& m : marks) {
      if (static_cast<int>(m.mark) != want) continue;
      ++counts[want];
      const int x = static_cast<int>(std::lround(width / 2.0 + (m.p_W.x() - mid.x()) * scale));
      const int y = static_cast<int>(
          std::lround((height - legend) / 2.0 + 10 - (m.p_W.y() - mid.y()) * scale));
      for (int dx = -1; dx <= 1; ++dx) {
        for (int dy = -1; dy <= 1; ++dy)
          img.set(x + dx, y + dy, colors[want][0], colors[want][1], colors[want][2]);
      }
    }
  }
  const char* names[3] = {"FREE", "COLLIDING", "UNREACHABLE"};
  int x = margin;
  for (int k = 0; k < 3; ++k) {
    for (int dx = 0; dx < 10; ++dx) {
      for (int dy = 0; dy < 10; ++dy)
        img.set(x + dx, height - legend + dy, colors[k][0], colors[k][1], colors[k][2]);
    }
    const std::string label = std::string(names[k]) + " " + std::to_string(counts[k]);
    drawText(img, x + 16, height - legend, label, 2, {0, 0, 0});
    x += 16 + textWidth(label, 2) + 24;
  }
  return img;
}

std::vector<std::string> writeRunReport(const RunContext& ctx, const std::vector<Metric>& metrics) {
  ReportPage page;
  page.dir = ctx.staging;
  fs::create_directories(page.dir / "report");
  std::ostringstream& body = page.body;
  const RunJob& job = ctx.job;
  body << "<h1>" << html(job.scenario.name) << "</h1>\n<p>" << html(job.robot.name) << " ("
       << job.robot.chain.dof() << " joints), die "
       << html(fs::path(job.die.file).filename().string()) << " (" << job.die.faces.size()
       << " faces), tool " << html(job.scenario.cell.tool.name) << "; props " << PROPS_VERSION
       << ", task " << ctx.task << ".</p>\n";

  // The stages.
  body << "<h2>Stages</h2>\n<table><tr><th>stage</th><th>status</th><th>s</th><th>note</th></tr>\n";
  for (const StageRecord& r : ctx.records) {
    const std::string status = toString(r.outcome.status);
    body << "<tr class=\"" << status << "\"><td>" << html(r.name) << "</td><td>" << status
         << "</td><td>" << reportNumber(r.wall_s, 3) << "</td><td>" << html(r.outcome.note)
         << "</td></tr>\n";
  }
  body << "</table>\n";

  // The program.
  body << "<h2>Program</h2>\n<table>\n";
  for (const Metric& m : metrics) {
    const std::string v = m.value.is_number_float() ? reportNumber(m.value.get<double>(), 6)
                          : m.value.is_string()     ? m.value.get<std::string>()
                                                    : m.value.dump();
    body << "<tr><td>" << html(m.name) << "</td><td>" << html(v) << "</td></tr>\n";
  }
  body << "</table>\n";

  // Each stage's section, in the order they ran (the polish points, the force and the tracking,
  // the cell's images last: the figures a person looks at first come before them).
  for (const StageRecord& r : ctx.records) {
    if (r.report) r.report->addToPage(page);
  }

  // Self-contained: the style is in the page, the images beside it; no script, no network.
  std::ostringstream out;
  out << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>"
      << html(job.scenario.name) << ": PROPS twin run</title>\n<style>\n"
      << "body{font-family:sans-serif;margin:2em;max-width:1500px;color:#222}\n"
      << "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;"
         "padding:2px 8px;text-align:left;font-size:90%}\n"
      << "tr.failed td,tr.not_validated td{background:#fde0dc}tr.ok td{background:#e6f4ea}\n"
      << "img{max-width:100%;border:1px solid #ddd}figure{display:inline-block;margin:4px;"
         "width:19%}figure img{width:100%}\n"
      << ".plots img{width:48%;margin:2px}\n"
      << "@media print{.plots img{width:48%;page-break-inside:avoid}figure{width:45%}}\n"
      << "</style>\n</head>\n<body>\n"
      << body.str() << "</body>\n</html>\n";
  writeFileAtomically((page.dir / "report.html").string(), out.str());
  page.files.push_back("report.html");
  return page.files;
}

}  // namespace props
