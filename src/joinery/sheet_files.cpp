#include "joinery/sheet_files.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.h"
#include "core/io/text_output.h"
#include "joinery/svg_text.h"

namespace fabkit::joinery {

namespace {

std::string num(double v, int digits = 4) { return format_fixed(v, digits); }


// What one sheet shows, in sheet coordinates (y up).
struct SheetDrawing {
  std::vector<Polygon2> cuts;  // closed rings, smallest first
  std::vector<Polyline2> engraves;
};

SheetDrawing sheet_drawing(const std::vector<Part>& parts, const Packing& packing, int sheet) {
  if (sheet < 0 || sheet >= packing.sheets)
    throw InputError("sheet " + std::to_string(sheet) + " does not exist (packing has " +
                     std::to_string(packing.sheets) + " sheets, numbered from 0)");
  SheetDrawing d;
  for (const Placement& pl : packing.placements) {
    if (pl.part < 0 || pl.part >= int(parts.size()))
      throw InputError("placement of part " + std::to_string(pl.part) + ": no such part (" +
                       std::to_string(parts.size()) + " parts)");
    if (pl.sheet != sheet) continue;
    const Part& part = parts[pl.part];
    for (const Polygon2& ring : placed_cut(part, pl))
      if (ring.size() >= 3) d.cuts.push_back(ring);
    for (const Polyline2& line : part.engrave) {
      if (line.size() < 2) continue;
      Polyline2 placed;
      placed.reserve(line.size());
      for (const Vec2& p : line) placed.push_back(to_sheet(pl, p));
      d.engraves.push_back(std::move(placed));
    }
  }
  // A ring inside another has the smaller area, so cutting by increasing area cuts holes before
  // their outline and parts nested in a hole before the hole: nothing drops out before it is cut.
  std::stable_sort(d.cuts.begin(), d.cuts.end(), [](const Polygon2& a, const Polygon2& b) {
    return std::abs(signed_area(a)) < std::abs(signed_area(b));
  });
  return d;
}

}  // namespace

void write_sheet_svg(const std::string& path, const std::vector<Part>& parts, const Packing& packing,
                     int sheet, const SheetOptions& options) {
  check_sheet_options(options);
  const SheetDrawing d = sheet_drawing(parts, packing, sheet);
  const double h = options.height_mm;
  // SVG's y runs down: y' = H − y keeps the drawing unmirrored, without a transform attribute
  // (some laser software ignores or misreads transforms).
  const auto point = [h](const Vec2& p) { return num(p.x()) + "," + num(h - p.y()); };
  const auto path_data = [&](const std::vector<Vec2>& pts, bool closed) {
    std::string s = "M" + point(pts[0]);
    for (size_t k = 1; k < pts.size(); ++k) s += (k == 1 ? " L" : " ") + point(pts[k]);
    if (closed) s += " Z";
    return s;
  };
  std::ostringstream out;
  const std::string w_mm = num(options.width_mm), h_mm = num(options.height_mm);
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" << w_mm << "mm\" height=\""
      << h_mm << "mm\" viewBox=\"0 0 " << w_mm << " " << h_mm << "\">\n"
      << "<title>fabkit sheet " << sheet + 1 << " of " << packing.sheets << "</title>\n"
      << "<!-- units: mm. red #ff0000 = cut, blue #0000ff = engrave; grey group 'sheet' = sheet outline, "
         "for viewing only: do not cut -->\n";
  out << "<g id=\"engrave\" fill=\"none\" stroke=\"#0000ff\" stroke-width=\"0.1\">\n";
  for (const Polyline2& line : d.engraves) out << "<path d=\"" << path_data(line, false) << "\"/>\n";
  out << "</g>\n<g id=\"cut\" fill=\"none\" stroke=\"#ff0000\" stroke-width=\"0.1\">\n";
  for (const Polygon2& ring : d.cuts) out << "<path d=\"" << path_data(ring, true) << "\"/>\n";
  out << "</g>\n";
  if (options.sheet_border)
    out << "<g id=\"sheet\" fill=\"none\" stroke=\"#808080\" stroke-width=\"0.1\">\n<rect x=\"0\" y=\"0\" "
           "width=\""
        << w_mm << "\" height=\"" << h_mm << "\"/>\n</g>\n";
  out << "</svg>\n";
  write_text_file(path, out.str());
}

void write_sheet_dxf(const std::string& path, const std::vector<Part>& parts, const Packing& packing,
                     int sheet, const SheetOptions& options) {
  check_sheet_options(options);
  const SheetDrawing d = sheet_drawing(parts, packing, sheet);
  std::ostringstream out;
  // DXF is a list of (group code, value) lines.
  const auto g = [&out](int code, const std::string& value) { out << code << "\n" << value << "\n"; };
  const auto polyline = [&](const std::vector<Vec2>& pts, const char* layer, bool closed) {
    g(0, "POLYLINE");
    g(8, layer);
    g(66, "1");  // vertices follow
    g(10, "0");
    g(20, "0");
    g(30, "0");
    g(70, closed ? "1" : "0");
    for (const Vec2& p : pts) {
      g(0, "VERTEX");
      g(8, layer);
      g(10, num(p.x()));
      g(20, num(p.y()));
      g(30, "0");
    }
    g(0, "SEQEND");
    g(8, layer);
  };
  const auto layer = [&](const char* name, int colour) {
    g(0, "LAYER");
    g(2, name);
    g(70, "0");
    g(62, std::to_string(colour));
    g(6, "CONTINUOUS");
  };
  g(0, "SECTION");
  g(2, "HEADER");
  g(9, "$ACADVER");
  g(1, "AC1009");
  g(9, "$INSUNITS");
  g(70, "4");  // millimetres
  g(9, "$EXTMIN");
  g(10, "0");
  g(20, "0");
  g(30, "0");
  g(9, "$EXTMAX");
  g(10, num(options.width_mm));
  g(20, num(options.height_mm));
  g(30, "0");
  g(0, "ENDSEC");
  g(0, "SECTION");
  g(2, "TABLES");
  g(0, "TABLE");
  g(2, "LTYPE");
  g(70, "1");
  g(0, "LTYPE");
  g(2, "CONTINUOUS");
  g(70, "0");
  g(3, "Solid line");
  g(72, "65");
  g(73, "0");
  g(40, "0");
  g(0, "ENDTAB");
  g(0, "TABLE");
  g(2, "LAYER");
  g(70, "2");
  layer("CUT", 1);
  layer("ENGRAVE", 5);
  g(0, "ENDTAB");
  g(0, "ENDSEC");
  g(0, "SECTION");
  g(2, "ENTITIES");
  // Engraving first, as in the SVG: it must happen while the part is still held by the sheet.
  for (const Polyline2& line : d.engraves) polyline(line, "ENGRAVE", false);
  for (const Polygon2& ring : d.cuts) polyline(ring, "CUT", true);
  g(0, "ENDSEC");
  g(0, "EOF");
  write_text_file(path, out.str());
}

}  // namespace fabkit::joinery
