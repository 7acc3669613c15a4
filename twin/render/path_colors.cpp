#include "twin/render/path_colors.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace props {
namespace {

const Rgb8 kGrey = {150, 150, 150};
const Rgb8 kInk = {30, 30, 30};

void fillRect(RgbImage& img, int x0, int y0, int w, int h, Rgb8 c) {
  for (int y = y0; y < y0 + h; ++y) {
    for (int x = x0; x < x0 + w; ++x) img.set(x, y, c[0], c[1], c[2]);
  }
}

// A translucent white panel behind the legend, so it reads on any background.
void panel(RgbImage& img, int x0, int y0, int w, int h) {
  for (int y = std::max(y0, 0); y < std::min(y0 + h, img.height); ++y) {
    for (int x = std::max(x0, 0); x < std::min(x0 + w, img.width); ++x) {
      std::uint8_t* p = &img.rgb[3u * (static_cast<std::size_t>(y) * img.width + x)];
      for (int k = 0; k < 3; ++k) p[k] = static_cast<std::uint8_t>((p[k] + 3 * 255) / 4);
    }
  }
}

void swatches(RgbImage& img, const std::vector<std::pair<std::string, Rgb8>>& items) {
  const int scale = std::max(1, img.height / 480), row = 12 * scale, pad = 6 * scale;
  int width = 0;
  for (const auto& it : items) width = std::max(width, textWidth(it.first, scale));
  panel(img, 0, 0, width + 5 * pad, static_cast<int>(items.size()) * row + 2 * pad);
  for (std::size_t i = 0; i < items.size(); ++i) {
    const int y = pad + static_cast<int>(i) * row;
    fillRect(img, pad, y, 2 * pad, textHeight(scale), items[i].second);
    drawText(img, 4 * pad, y, items[i].first, scale, kInk);
  }
}

}  // namespace

const char* toString(ColorBy by) {
  switch (by) {
    case ColorBy::kKind:
      return "kind";
    case ColorBy::kCollision:
      return "collision";
    case ColorBy::kForce:
      return "force";
  }
  return "?";
}

ColorBy colorByFromString(const std::string& name) {
  for (ColorBy by : {ColorBy::kKind, ColorBy::kCollision, ColorBy::kForce}) {
    if (name == toString(by)) return by;
  }
  throw std::invalid_argument("unknown colouring '" + name +
                              "' (expected kind, collision or force)");
}

Rgb8 kindColor(MoveKind kind) {
  switch (kind) {
    case MoveKind::kApproach:
      return {40, 120, 230};  // blue
    case MoveKind::kPolish:
      return {20, 170, 60};  // green
    case MoveKind::kLink:
      return {240, 160, 20};  // amber
    case MoveKind::kRetract:
      return {150, 60, 200};  // violet
  }
  return kGrey;
}

Rgb8 forceColor(double force_n, double min_n, double max_n) {
  if (!std::isfinite(force_n)) return kGrey;
  const double t = max_n > min_n ? std::clamp((force_n - min_n) / (max_n - min_n), 0.0, 1.0) : 0.5;
  // Blue, cyan, green, yellow, red at t = 0, 1/4, 1/2, 3/4, 1.
  static const double stops[5][3] = {
      {40, 60, 220}, {20, 190, 220}, {40, 180, 60}, {240, 210, 30}, {220, 40, 30}};
  const double s = 4.0 * t;
  const int i = std::min(static_cast<int>(s), 3);
  const double f = s - i;
  Rgb8 c;
  for (int k = 0; k < 3; ++k) {
    c[k] =
        static_cast<std::uint8_t>(std::lround(stops[i][k] + f * (stops[i + 1][k] - stops[i][k])));
  }
  return c;
}

std::vector<Rgb8> pathPointColors(const std::vector<ToolPath>& paths,
                                  const PathColoring& coloring) {
  std::size_t n = 0;
  for (const ToolPath& p : paths) n += p.points.size();
  auto check = [n](std::size_t got, const char* what) {
    if (got != 0 && got != n) {
      throw std::invalid_argument("expected " + std::to_string(n) + " " + what + ", got " +
                                  std::to_string(got));
    }
  };
  check(coloring.collision.size(), "collision marks");
  check(coloring.force_n.size(), "force values");
  std::vector<Rgb8> colors;
  colors.reserve(n);
  std::size_t k = 0;
  for (const ToolPath& p : paths) {
    for (const ToolPathPoint& pt : p.points) {
      switch (coloring.by) {
        case ColorBy::kKind:
          colors.push_back(kindColor(pt.kind));
          break;
        case ColorBy::kCollision:
          if (coloring.collision.empty()) {
            colors.push_back(kGrey);
          } else {
            colors.push_back(coloring.collision[k] ? Rgb8{220, 30, 30} : Rgb8{20, 170, 60});
          }
          break;
        case ColorBy::kForce:
          colors.push_back(
              coloring.force_n.empty()
                  ? kGrey
                  : forceColor(coloring.force_n[k], coloring.force_min_n, coloring.force_max_n));
          break;
      }
      ++k;
    }
  }
  return colors;
}

void drawPathLegend(RgbImage& img, const PathColoring& coloring) {
  switch (coloring.by) {
    case ColorBy::kKind:
      swatches(img, {{"approach", kindColor(MoveKind::kApproach)},
                     {"polish", kindColor(MoveKind::kPolish)},
                     {"link", kindColor(MoveKind::kLink)},
                     {"retract", kindColor(MoveKind::kRetract)}});
      return;
    case ColorBy::kCollision:
      if (coloring.collision.empty()) {
        swatches(img, {{"collision not checked", kGrey}});
      } else {
        swatches(img, {{"free", {20, 170, 60}}, {"collision", {220, 30, 30}}});
      }
      return;
    case ColorBy::kForce:
      break;
  }
  if (coloring.force_n.empty()) {
    swatches(img, {{"no force recorded", kGrey}});
    return;
  }
  // A vertical colour bar, max at the top, with its range in newtons.
  const int scale = std::max(1, img.height / 480), pad = 6 * scale;
  const int bar_w = 3 * pad, bar_h = img.height / 3;
  char top[32], mid[32], bottom[32];
  std::snprintf(top, sizeof top, "%.1f N", coloring.force_max_n);
  std::snprintf(mid, sizeof mid, "%.1f N", 0.5 * (coloring.force_min_n + coloring.force_max_n));
  std::snprintf(bottom, sizeof bottom, "%.1f N", coloring.force_min_n);
  const int label_w = std::max(textWidth(top, scale), textWidth(bottom, scale));
  const int title_h = textHeight(scale) + pad;
  panel(img, 0, 0, bar_w + label_w + 4 * pad,
        std::max(bar_h + 3 * pad + title_h, textWidth("force", scale) + 2 * pad));
  drawText(img, pad, pad, "force", scale, kInk);
  const int y0 = 2 * pad + title_h;
  for (int y = 0; y < bar_h; ++y) {
    const double f = coloring.force_max_n -
                     (coloring.force_max_n - coloring.force_min_n) * y / std::max(bar_h - 1, 1);
    fillRect(img, pad, y0 + y, bar_w, 1, forceColor(f, coloring.force_min_n, coloring.force_max_n));
  }
  const int lx = 2 * pad + bar_w;
  drawText(img, lx, y0, top, scale, kInk);
  drawText(img, lx, y0 + (bar_h - textHeight(scale)) / 2, mid, scale, kInk);
  drawText(img, lx, y0 + bar_h - textHeight(scale), bottom, scale, kInk);
}

}  // namespace props
