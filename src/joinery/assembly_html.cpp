#include "joinery/assembly_html.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.h"
#include "joinery/svg_text.h"

namespace fabkit::joinery {

namespace {

constexpr double kMarginPx = 16;       // free border of every picture (arrow heads, labels)
constexpr double kArrowHeadPx = 10;    // arrow head length
constexpr double kMinArrowPx = 8;      // shorter projected arrows become a circle
constexpr double kLabelOffsetPx = 14;  // current piece's name: this far beyond the arrow tip
constexpr const char* kArrowColor = "#c00000";


std::string num(double v, int digits = 1) { return format_fixed(v, digits); }
std::string escape(const std::string& text) { return xml_escape(text); }

// "#rrggbb" of a colour (clamped to [0, 1]) mixed with `white` parts of white, then times `shade`.
std::string hex(const std::array<float, 3>& color, double white = 0.0, double shade = 1.0) {
  static const char* digits = "0123456789abcdef";
  std::string s = "#";
  for (float c : color) {
    const double v = std::clamp(std::isfinite(c) ? double(c) : 0.5, 0.0, 1.0);
    const int b =
        static_cast<int>(std::lround(255.0 * std::clamp((v * (1 - white) + white) * shade, 0.0, 1.0)));
    s += digits[b / 16];
    s += digits[b % 16];
  }
  return s;
}

bool finite(const Vec3& p) { return p.allFinite(); }

// One piece, projected (mm, screen y up).
struct ProjectedPiece {
  std::vector<std::vector<Vec2>> rings;
  Vec3 centroid = Vec3::Zero();
  double depth = 0.0;
  double diameter = 0.0;  // 3D bounding-box diagonal
};

}  // namespace

AssemblyView assembly_view(const Vec3& toward_viewer) {
  if (!finite(toward_viewer) || toward_viewer.norm() < 1e-12)
    throw InputError("assembly view: direction must be finite and non-zero");
  AssemblyView view;
  view.toward_viewer = toward_viewer.normalized();
  const Vec3 right = Vec3::UnitZ().cross(view.toward_viewer);
  // Looking (almost) straight down or up: x to the right, made orthogonal to the view.
  view.right =
      right.norm() > 1e-9
          ? Vec3(right.normalized())
          : Vec3((Vec3::UnitX() - Vec3::UnitX().dot(view.toward_viewer) * view.toward_viewer).normalized());
  view.up = view.toward_viewer.cross(view.right);
  return view;
}

AssemblyView choose_assembly_view(const std::vector<AssemblyPieceView>& pieces) {
  const Vec3 candidates[] = {Vec3(1, -1, 1), Vec3(1, 1, 1), Vec3(-1, 1, 1), Vec3(-1, -1, 1)};
  Vec3 best = candidates[0];
  double best_score = -1.0;
  for (const Vec3& c : candidates) {
    const Vec3 d = c.normalized();
    double score = 0.0;
    for (const AssemblyPieceView& piece : pieces) {
      const double cos = piece.plane.normal().normalized().dot(d);
      if (std::isfinite(cos)) score += std::abs(signed_area(piece.region) * cos);
    }
    if (score > best_score * (1 + 1e-9) + 1e-12) {
      best_score = score;
      best = c;
    }
  }
  return assembly_view(best);
}

Vec2 project_view(const AssemblyView& view, const Vec3& p) { return Vec2(p.dot(view.right), p.dot(view.up)); }

void write_assembly_html(const std::string& path, const std::vector<AssemblyPieceView>& pieces,
                         const std::vector<AssemblyStepView>& steps, const std::string& title,
                         const AssemblyHtmlOptions& options) {
  if (!(options.size_px >= 4 * kMarginPx) || !std::isfinite(options.size_px))
    throw InputError("assembly.html: size_px must be >= " + num(4 * kMarginPx));
  if (!(options.simplify_px >= 0) || !std::isfinite(options.simplify_px))
    throw InputError("assembly.html: simplify_px must be >= 0");
  for (size_t k = 0; k < steps.size(); ++k) {
    if (steps[k].piece < 0 || steps[k].piece >= int(pieces.size()))
      throw InputError("assembly.html: step " + std::to_string(k + 1) + " names piece " +
                       std::to_string(steps[k].piece) + " (" + std::to_string(pieces.size()) + " pieces)");
    if (!finite(steps[k].direction))
      throw InputError("assembly.html: step " + std::to_string(k + 1) + " has a non-finite direction");
  }
  const AssemblyView view =
      options.toward_viewer.isZero() ? choose_assembly_view(pieces) : assembly_view(options.toward_viewer);

  // --- 3D → screen mm ------------------------------------------------------------------------
  std::vector<ProjectedPiece> proj(pieces.size());
  Vec3 lo3 = Vec3::Constant(INFINITY), hi3 = Vec3::Constant(-INFINITY);
  for (size_t i = 0; i < pieces.size(); ++i) {
    const AssemblyPieceView& piece = pieces[i];
    const SlicePlane& plane = piece.plane;
    if (!finite(plane.origin) || !finite(plane.u) || !finite(plane.v))
      throw InputError("assembly.html: piece " + piece.name + " has a non-finite plane");
    Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
    for (const Polygon2& ring : piece.region) {
      std::vector<Vec2> r;
      r.reserve(ring.size());
      for (const Vec2& p : ring) {
        if (!p.allFinite())
          throw InputError("assembly.html: piece " + piece.name + " has a non-finite vertex");
        const Vec3 q = plane.to_3d(p);
        lo = lo.cwiseMin(q);
        hi = hi.cwiseMax(q);
        r.push_back(project_view(view, q));
      }
      if (!r.empty()) proj[i].rings.push_back(std::move(r));
    }
    proj[i].centroid = plane.to_3d(area_centroid(piece.region));
    proj[i].depth = proj[i].centroid.dot(view.toward_viewer);
    if (lo.x() <= hi.x()) {
      proj[i].diameter = (hi - lo).norm();
      lo3 = lo3.cwiseMin(lo);
      hi3 = hi3.cwiseMax(hi);
    }
  }
  const double structure_diameter = lo3.x() <= hi3.x() ? (hi3 - lo3).norm() : 0.0;

  // Arrows (mm): from centroid − L·direction to the centroid, L about half the piece's size.
  struct Arrow {
    bool has = false;
    Vec2 start, end;
  };
  std::vector<Arrow> arrows(steps.size());
  for (size_t k = 0; k < steps.size(); ++k) {
    const Vec3& d = steps[k].direction;
    if (d.norm() < 1e-12) continue;
    const ProjectedPiece& p = proj[steps[k].piece];
    double length = 0.6 * p.diameter;
    if (structure_diameter > 0)
      length = std::clamp(length, 0.08 * structure_diameter, 0.3 * structure_diameter);
    if (!(length > 0)) length = 1.0;
    arrows[k] = {true, project_view(view, p.centroid - length * d.normalized()),
                 project_view(view, p.centroid)};
  }

  // --- one frame for every picture ------------------------------------------------------------
  Vec2 lo = Vec2::Constant(INFINITY), hi = Vec2::Constant(-INFINITY);
  const auto extend = [&](const Vec2& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  for (const ProjectedPiece& p : proj)
    for (const auto& ring : p.rings)
      for (const Vec2& q : ring) extend(q);
  for (const Arrow& a : arrows)
    if (a.has) {
      extend(a.start);
      extend(a.end);
    }
  if (!(lo.x() <= hi.x())) lo = hi = Vec2::Zero();
  const double extent = std::max({hi.x() - lo.x(), hi.y() - lo.y(), 1e-9});
  const double scale = (options.size_px - 2 * kMarginPx) / extent;  // px per mm
  const double width = std::ceil(10 * ((hi.x() - lo.x()) * scale + 2 * kMarginPx)) / 10;
  const double height = std::ceil(10 * ((hi.y() - lo.y()) * scale + 2 * kMarginPx)) / 10;
  const auto px = [&](const Vec2& p) {
    return Vec2(kMarginPx + (p.x() - lo.x()) * scale, kMarginPx + (hi.y() - p.y()) * scale);
  };
  const auto pt = [](const Vec2& p) { return num(p.x()) + "," + num(p.y()); };

  // Path data of every piece, once: rings simplified in px, dropping vertices closer than
  // simplify_px to the previous kept one (and a last one that close to the first).
  std::vector<std::string> path_data(pieces.size());
  for (size_t i = 0; i < pieces.size(); ++i) {
    std::string& s = path_data[i];
    for (const auto& ring : proj[i].rings) {
      std::vector<Vec2> kept;
      for (const Vec2& q : ring) {
        const Vec2 p = px(q);
        if (kept.empty() || (p - kept.back()).norm() >= options.simplify_px) kept.push_back(p);
      }
      while (kept.size() > 2 && (kept.back() - kept.front()).norm() < options.simplify_px) kept.pop_back();
      if (kept.size() < 2) continue;
      if (!s.empty()) s += ' ';
      s += "M" + pt(kept[0]);
      for (size_t k = 1; k < kept.size(); ++k) s += (k == 1 ? " L" : " ") + pt(kept[k]);
      s += " Z";
    }
    if (s.empty()) s = "M" + pt(px(project_view(view, proj[i].centroid))) + " Z";  // too small to draw
  }

  // Painter's order: farthest centroid first (ties by index, so the output is deterministic).
  std::vector<int> by_depth(pieces.size());
  for (size_t i = 0; i < by_depth.size(); ++i) by_depth[i] = int(i);
  std::stable_sort(by_depth.begin(), by_depth.end(),
                   [&](int a, int b) { return proj[a].depth < proj[b].depth; });
  std::multimap<std::string, int> by_name;
  for (size_t i = 0; i < pieces.size(); ++i) by_name.emplace(pieces[i].name, int(i));

  std::ostringstream out;
  const std::string size_attr = "width=\"" + num(width) + "\" height=\"" + num(height) + "\" viewBox=\"0 0 " +
                                num(width) + " " + num(height) + "\"";
  const auto svg_open = [&](const std::string& svg_title) {
    out << "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" " << size_attr << ">\n<title>"
        << escape(svg_title) << "</title>\n";
  };
  const auto piece_path = [&](int i, const char* cls, const std::string& style) {
    out << "<path class=\"piece " << cls << "\" fill-rule=\"evenodd\" stroke-linejoin=\"round\" " << style
        << " d=\"" << path_data[i] << "\"/>\n";
  };
  const std::string placed_style =
      "fill=\"#d4d4d4\" fill-opacity=\"0.6\" stroke=\"#8c8c8c\" stroke-width=\"0.6\"";

  int sheets = 0;
  for (const AssemblyPieceView& p : pieces) sheets = std::max(sheets, p.sheet);
  std::vector<char> in_steps(pieces.size(), 0);
  for (const AssemblyStepView& s : steps) in_steps[s.piece] = 1;
  const size_t missing = std::count(in_steps.begin(), in_steps.end(), 0);

  // --- page -------------------------------------------------------------------------------------
  const Vec3& d = view.toward_viewer;
  const auto side = [](double c, const char* axis) {
    return std::abs(c) < 1e-6 ? std::string() : std::string(c > 0 ? "+" : "−") + axis;
  };
  std::string from;
  for (const std::string& part : {side(d.x(), "x"), side(d.y(), "y")})
    if (!part.empty()) from += (from.empty() ? "" : " ") + part;
  const std::string where = d.z() > 1e-6 ? "above" : d.z() < -1e-6 ? "below" : "level";
  out << "<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\">\n<head>\n"
      << "<meta charset=\"utf-8\"/>\n<title>" << escape(title) << "</title>\n<style>\n"
      << "body{font-family:sans-serif;max-width:52em;margin:1em auto;padding:0 "
         "1em;color:#222;line-height:1.4}\n"
      << ".step{margin:1.5em 0;break-inside:avoid;page-break-inside:avoid}\n"
      << ".step svg{display:block;max-width:100%;height:auto;border:1px solid #ccc;background:#fff}\n"
      << ".step p{font-size:1.15em;margin:.4em 0}\n"
      << ".swatch{display:inline-block;width:1.2em;height:.8em;border:1px solid #555;vertical-align:middle}\n"
      << "</style>\n</head>\n<body>\n<h1>" << escape(title) << "</h1>\n"
      << "<p>" << pieces.size() << (pieces.size() == 1 ? " piece" : " pieces") << ", cut from " << sheets
      << (sheets == 1 ? " sheet" : " sheets") << ", assembled in " << steps.size()
      << (steps.size() == 1 ? " step" : " steps") << ".";
  if (missing > 0)
    out << " " << missing << " of the pieces are in no step (shown only in the finished structure).";
  out << "</p>\n<p>Every picture shows the structure from the same viewpoint (orthographic, from "
      << (from.empty() ? "" : from + ", ") << where << "; direction " << num(d.x(), 3) << ", "
      << num(d.y(), 3) << ", " << num(d.z(), 3) << " towards the viewer). "
      << "<span class=\"swatch\" style=\"background:#d4d4d4\"></span> pieces already placed, "
      << "<span class=\"swatch\" style=\"background:#e0a0a0\"></span> (pale) the pieces it plugs onto, "
      << "coloured with its name: the piece of this step (its colour in structure.glb), "
      << "<span style=\"color:" << kArrowColor
      << "\">red arrow</span>: the way it moves in, ending at its centre "
      << "(a red circle: it moves along the line of sight).</p>\n";

  for (size_t k = 0; k < steps.size(); ++k) {
    const AssemblyStepView& step = steps[k];
    const AssemblyPieceView& cur = pieces[step.piece];
    std::vector<char> placed(pieces.size(), 0), onto(pieces.size(), 0);
    for (size_t j = 0; j <= k; ++j) placed[steps[j].piece] = 1;
    for (const std::string& name : step.onto)
      for (auto [it, end] = by_name.equal_range(name); it != end; ++it)
        if (placed[it->second] && it->second != step.piece) onto[it->second] = 1;

    std::string text = "Step " + std::to_string(k + 1) + ": piece " + cur.name;
    if (cur.sheet > 0) text += " (sheet " + std::to_string(cur.sheet) + ")";
    text += " — ";
    std::string onto_list;
    for (size_t j = 0; j < step.onto.size(); ++j) onto_list += (j ? ", " : "") + step.onto[j];
    const bool moving = arrows[k].has;
    if (!step.note.empty())
      text += step.note + (onto_list.empty() ? "" : " (onto " + onto_list + ")");
    else if (!onto_list.empty())
      text += "plug onto " + onto_list + (moving ? " moving along the arrow" : "");
    else
      text += moving ? "place it, moving along the arrow" : "place it";

    out << "<section class=\"step\" id=\"step-" << k + 1 << "\">\n<h2>Step " << k + 1 << " of "
        << steps.size() << "</h2>\n";
    svg_open("Step " + std::to_string(k + 1) + ": piece " + cur.name);
    for (int i : by_depth) {
      if (!placed[i]) continue;
      const AssemblyPieceView& p = pieces[i];
      if (i == step.piece)
        piece_path(
            i, "current",
            "fill=\"" + hex(p.color) + "\" stroke=\"" + hex(p.color, 0.0, 0.45) + "\" stroke-width=\"1.6\"");
      else if (onto[i])
        piece_path(i, "onto",
                   "fill=\"" + hex(p.color, 0.55) + "\" fill-opacity=\"0.7\" stroke=\"" +
                       hex(p.color, 0.0, 0.55) + "\" stroke-width=\"1.2\"");
      else
        piece_path(i, "placed", placed_style);
    }
    const Vec2 tip = px(project_view(view, proj[step.piece].centroid));
    Vec2 label = tip + Vec2(0, kLabelOffsetPx);
    if (moving) {
      const Vec2 s = px(arrows[k].start), e = px(arrows[k].end);
      const double len = (e - s).norm();
      out << "<g class=\"arrow\">\n";
      if (len < kMinArrowPx) {
        out << "<circle cx=\"" << num(e.x()) << "\" cy=\"" << num(e.y())
            << "\" r=\"6\" fill=\"none\" stroke=\"#fff\" "
            << "stroke-width=\"4\"/>\n<circle cx=\"" << num(e.x()) << "\" cy=\"" << num(e.y())
            << "\" r=\"6\" fill=\"none\" stroke=\"" << kArrowColor << "\" stroke-width=\"2\"/>\n";
      } else {
        const Vec2 a = (e - s) / len, n(-a.y(), a.x());
        const double head = std::min(kArrowHeadPx, 0.5 * len);
        const Vec2 base = e - head * a;
        const std::string shaft = "M" + pt(s) + " L" + pt(base);
        out << "<path d=\"" << shaft
            << "\" fill=\"none\" stroke=\"#fff\" stroke-width=\"5\" stroke-linecap=\"round\"/>\n"
            << "<path d=\"" << shaft << "\" fill=\"none\" stroke=\"" << kArrowColor
            << "\" stroke-width=\"2.5\" stroke-linecap=\"round\"/>\n"
            << "<path d=\"M" << pt(e) << " L" << pt(base + 0.45 * head * n) << " "
            << pt(base - 0.45 * head * n) << " Z\" fill=\"" << kArrowColor
            << "\" stroke=\"#fff\" stroke-width=\"1\" stroke-linejoin=\"round\"/>\n";
        label = e + kLabelOffsetPx * a;
      }
      out << "</g>\n";
    }
    label.x() = std::clamp(label.x(), kMarginPx, width - kMarginPx);
    label.y() = std::clamp(label.y() + 4.5, kMarginPx, height - kMarginPx);  // +4.5: centre 13 px glyphs
    out << "<text class=\"label\" x=\"" << num(label.x()) << "\" y=\"" << num(label.y())
        << "\" font-family=\"sans-serif\" font-size=\"13\" font-weight=\"bold\" text-anchor=\"middle\" "
        << "fill=\"#000\" stroke=\"#fff\" stroke-width=\"3\" paint-order=\"stroke\">" << escape(cur.name)
        << "</text>\n</svg>\n<p>" << escape(text) << "</p>\n</section>\n";
  }

  out << "<section class=\"step\" id=\"finished\">\n<h2>Finished structure</h2>\n";
  svg_open("Finished structure");
  for (int i : by_depth)
    piece_path(i, "finished",
               "fill=\"" + hex(pieces[i].color) + "\" stroke=\"" + hex(pieces[i].color, 0.0, 0.5) +
                   "\" stroke-width=\"0.8\"");
  out << "</svg>\n<p>All " << pieces.size() << (pieces.size() == 1 ? " piece" : " pieces")
      << " in place.</p>\n</section>\n</body>\n</html>\n";

  std::ofstream file(path, std::ios::binary);
  if (!file) throw InputError(path + ": cannot write");
  const std::string text = out.str();
  file.write(text.data(), std::streamsize(text.size()));
  file.close();
  if (!file) throw InputError(path + ": cannot write");
}

}  // namespace fabkit::joinery
