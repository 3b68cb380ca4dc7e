// Writing line drawings: the raster as PNG, the fitted lines and arcs as SVG.
#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <string>

#include "io/image.hpp"
#include "raycast/edges.hpp"

namespace raycast {

namespace {

constexpr double kPi = std::numbers::pi;

// SVG numbers: three decimals are a thousandth of a pixel, far below what
// the edges are accurate to; "-0" is written as "0".
std::string num(double v) {
  std::string s = fmt::format("{:.3f}", v);
  while (s.back() == '0') s.pop_back();
  if (s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

std::string point(const ImagePoint& p) { return num(p.x) + "," + num(p.y); }

void write_element(std::FILE* f, const EdgeElement& e) {
  if (e.kind == EdgeElement::Kind::kLine) {
    fmt::print(f, "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\"/>\n", num(e.a.x), num(e.a.y), num(e.b.x),
               num(e.b.y));
    return;
  }
  const double degrees = e.rotation * 180 / kPi;
  if (e.closed()) {
    fmt::print(f, "<ellipse cx=\"{}\" cy=\"{}\" rx=\"{}\" ry=\"{}\" transform=\"rotate({} {} {})\"/>\n",
               num(e.center.x), num(e.center.y), num(e.rx), num(e.ry), num(degrees), num(e.center.x),
               num(e.center.y));
    return;
  }
  // SVG's endpoint parameterisation (SVG 1.1, F.6.5): the sweep flag is 1
  // for growing θ, as in EdgeElement. An arc of more than 3π/2 is drawn in
  // two halves, so that its ends never nearly coincide (which would leave the
  // arc's centre to rounding).
  const int pieces = std::fabs(e.sweep) > 1.5 * kPi ? 2 : 1;
  std::string d = fmt::format("M{}", point(e.a));
  for (int i = 1; i <= pieces; ++i) {
    const double part = e.sweep / pieces;
    const ImagePoint to = i == pieces ? e.b : e.at(e.theta0 + part * i);
    d += fmt::format(" A{} {} {} {} {} {}", num(e.rx), num(e.ry), num(degrees), std::fabs(part) > kPi ? 1 : 0,
                     part > 0 ? 1 : 0, point(to));
  }
  fmt::print(f, "<path d=\"{}\"/>\n", d);
}

}  // namespace

void write_edges_png(const std::string& path, const EdgeDrawing& drawing) {
  std::vector<uint8_t> gray(drawing.raster.size());
  for (size_t i = 0; i < gray.size(); ++i) gray[i] = drawing.raster[i] ? 0 : 255;
  write_png8(path, drawing.width, drawing.height, 1, gray.data());
}

void write_edges_svg(const std::string& path, const EdgeDrawing& drawing) {
  AtomicFile file(path);
  std::FILE* f = file.stream();
  const int w = drawing.width, h = drawing.height;
  fmt::print(f, "<?xml version=\"1.0\" encoding=\"UTF-8\" standalone=\"no\"?>\n");
  fmt::print(f,
             "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"{}\" height=\"{}\" "
             "viewBox=\"0 0 {} {}\">\n",
             w, h, w, h);
  fmt::print(f, "<title>raycast edges: {} lines and arcs</title>\n", drawing.elements.size());
  fmt::print(f, "<rect x=\"0\" y=\"0\" width=\"{}\" height=\"{}\" fill=\"white\"/>\n", w, h);
  for (const bool hidden : {true, false}) {
    bool any = false;
    for (const EdgeElement& e : drawing.elements) any = any || e.hidden == hidden;
    if (!any) continue;
    // Hidden edges first, so that the visible ones are drawn over them.
    fmt::print(f,
               "<g id=\"{}\" fill=\"none\" stroke=\"black\" stroke-width=\"{}\" stroke-linecap=\"round\" "
               "stroke-linejoin=\"round\"{}>\n",
               hidden ? "hidden" : "visible", hidden ? "0.7" : "1",
               hidden ? " stroke-dasharray=\"4 3\"" : "");
    for (const EdgeElement& e : drawing.elements)
      if (e.hidden == hidden) write_element(f, e);
    fmt::print(f, "</g>\n");
  }
  fmt::print(f, "</svg>\n");
  file.commit();
}

}  // namespace raycast
