#include "joinery/sheets.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>

#include "core/error.h"
#include "core/output.h"
#include "joinery/svg_text.h"

namespace fabkit::joinery {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kFitToleranceMm = 1e-9;  // a part exactly as wide as the usable sheet still fits
constexpr double kRasterArcToleranceMm = 0.01;
constexpr double kAutoGridDivisions = 1500;  // automatic raster: longest sheet side / this

std::string num(double v, int digits = 4) { return format_fixed(v, digits); }

Vec2 rotated(const Vec2& p, double c, double s) { return Vec2(c * p.x() - s * p.y(), s * p.x() + c * p.y()); }

double cross(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Counter-clockwise convex hull (Andrew's monotone chain), collinear points dropped.
std::vector<Vec2> convex_hull(std::vector<Vec2> pts) {
  std::sort(pts.begin(), pts.end(),
            [](const Vec2& a, const Vec2& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  std::vector<Vec2> hull(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i - 1]) <= 0) --k;
    hull[k++] = pts[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

// Rotation in [0, π/2) that makes the hull's minimum-area bounding rectangle axis-aligned: that
// rectangle has a side on a hull edge (Freeman & Shapira 1975), so trying each edge is exact.
double min_area_rect_angle(const std::vector<Vec2>& hull) {
  double best_area = INFINITY, best_angle = 0.0;
  for (size_t e = 0; e < hull.size(); ++e) {
    const Vec2 d = hull[(e + 1) % hull.size()] - hull[e];
    if (d.squaredNorm() == 0.0) continue;
    const double angle = -std::atan2(d.y(), d.x());
    const double c = std::cos(angle), s = std::sin(angle);
    Vec2 lo = Vec2::Constant(INFINITY), hi = Vec2::Constant(-INFINITY);
    for (const Vec2& p : hull) {
      const Vec2 q = rotated(p, c, s);
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
    const double area = (hi - lo).prod();
    if (area < best_area * (1 - 1e-12)) {
      best_area = area;
      best_angle = angle;
    }
  }
  double a = std::fmod(best_angle, kPi / 2);
  if (a < 0) a += kPi / 2;
  if (kPi / 2 - a < 1e-9) a = 0.0;
  return a;
}

// --- raster ---------------------------------------------------------------------------------
// A part is packed as the set of raster cells whose centres lie in its outline grown by
// spacing/2 + (half a cell diagonal) + (arc flattening): a superset of the cells its outline grown
// by spacing/2 touches. Two parts whose cell sets are disjoint therefore keep spacing between their
// real outlines, whatever their shape, and placements on whole cells keep the sets exactly aligned.

struct Interval {
  int a, b;  // cells [a, b) of one row
};

struct Raster {
  int row0 = 0;  // row index of rows[0]
  std::vector<std::vector<Interval>> rows;
};

// Cells (size `cell`, cell (a, k) = [a·cell, (a+1)·cell) × [k·cell, (k+1)·cell)) whose centre is
// inside `polys` under the non-zero rule, by scanlines through the cell centres.
Raster rasterize(const Polygons2& polys, double cell) {
  double ymin = INFINITY, ymax = -INFINITY;
  for (const Polygon2& ring : polys)
    for (const Vec2& p : ring) {
      ymin = std::min(ymin, p.y());
      ymax = std::max(ymax, p.y());
    }
  Raster r;
  if (!(ymin < ymax)) return r;
  // Row k's centre (k + 1/2)·cell is sampled when lo ≤ centre < hi; computing the bound from the
  // same vertex value for both edges at a vertex keeps every row's crossings paired.
  const auto first_row = [cell](double y) { return static_cast<int>(std::ceil(y / cell - 0.5)); };
  r.row0 = first_row(ymin);
  const int row_end = first_row(ymax);
  std::vector<std::vector<std::pair<double, int>>> crossings(std::max(0, row_end - r.row0));
  for (const Polygon2& ring : polys)
    for (size_t e = 0; e < ring.size(); ++e) {
      const Vec2& p = ring[e];
      const Vec2& q = ring[(e + 1) % ring.size()];
      if (p.y() == q.y()) continue;
      const int dir = q.y() > p.y() ? 1 : -1;
      const int k_end = first_row(std::max(p.y(), q.y()));
      for (int k = first_row(std::min(p.y(), q.y())); k < k_end; ++k) {
        const double yc = (k + 0.5) * cell;
        crossings[k - r.row0].emplace_back(p.x() + (yc - p.y()) * (q.x() - p.x()) / (q.y() - p.y()), dir);
      }
    }
  r.rows.resize(crossings.size());
  for (size_t k = 0; k < crossings.size(); ++k) {
    auto& xs = crossings[k];
    std::sort(xs.begin(), xs.end());
    int winding = 0;
    double x0 = 0.0;
    for (const auto& [x, dir] : xs) {
      const int before = winding;
      winding += dir;
      if (before == 0 && winding != 0) x0 = x;
      if (before != 0 && winding == 0) {
        const int a = first_row(x0), b = first_row(x);  // same centre rule along x
        if (a >= b) continue;
        if (!r.rows[k].empty() && a <= r.rows[k].back().b)
          r.rows[k].back().b = std::max(r.rows[k].back().b, b);
        else
          r.rows[k].push_back({a, b});
      }
    }
  }
  return r;
}

// One way to put a part down: rotate by `angle`, move its bounding box to the raster origin.
struct Orientation {
  double angle = 0.0;
  Vec2 shift = Vec2::Zero();   // −(rotated bounding box minimum)
  Vec2 size = Vec2::Zero();    // rotated bounding box (mm)
  int i_max = -1, j_max = -1;  // positions i ∈ [0, i_max], j ∈ [0, j_max]; -1: does not fit
  Raster raster;
};

// Occupied cells of one sheet, with per-row "next occupied" and "next free" columns so that a
// failed test jumps past the whole occupied run that blocked it.
class SheetGrid {
 public:
  SheetGrid(int cols, int rows, int pad)
      : cols_(cols),
        pad_(pad),
        occupied_(size_t(cols) * rows, 0),
        next_occupied_(size_t(cols + 1) * rows),
        next_free_(size_t(cols + 1) * rows) {
    for (int y = 0; y < rows; ++y)
      for (int x = 0; x <= cols; ++x) {
        next_occupied_[index(y, x)] = cols;
        next_free_[index(y, x)] = x;
      }
  }

  // True if the raster at position (i, j) hits an occupied cell; then *next_i is the first i that
  // can clear the blocking run. *hint is the raster row that blocked last: neighbouring positions
  // are usually blocked by the same row, so it is tested first.
  bool blocked(const Raster& r, int i, int j, int* next_i, size_t* hint) const {
    if (*hint < r.rows.size() && blocked_row(r, *hint, i, j, next_i)) return true;
    for (size_t q = 0; q < r.rows.size(); ++q)
      if (q != *hint && blocked_row(r, q, i, j, next_i)) {
        *hint = q;
        return true;
      }
    return false;
  }

  void occupy(const Raster& r, int i, int j) {
    for (size_t q = 0; q < r.rows.size(); ++q) {
      if (r.rows[q].empty()) continue;
      const int y = j + r.row0 + int(q) + pad_;
      for (const Interval& iv : r.rows[q])
        std::fill_n(&occupied_[size_t(y) * cols_ + i + iv.a + pad_], iv.b - iv.a, uint8_t{1});
      update_row(y, i + r.rows[q].front().a + pad_, i + r.rows[q].back().b + pad_);
    }
  }

 private:
  size_t index(int y, int x) const { return size_t(y) * (cols_ + 1) + x; }

  bool blocked_row(const Raster& r, size_t q, int i, int j, int* next_i) const {
    const int y = j + r.row0 + int(q) + pad_;
    for (const Interval& iv : r.rows[q]) {
      const int32_t o = next_occupied_[index(y, i + iv.a + pad_)];
      if (o < i + iv.b + pad_) {
        *next_i = next_free_[index(y, o)] - pad_ - iv.a;
        return true;
      }
    }
    return false;
  }

  // Recomputes the jump tables of row y after cells in [lo, hi) changed: right of hi nothing
  // changes, and left of lo the scan stops as soon as it reproduces the old values.
  void update_row(int y, int lo, int hi) {
    const uint8_t* occ = &occupied_[size_t(y) * cols_];
    int32_t* next_occ = &next_occupied_[index(y, 0)];
    int32_t* next_free = &next_free_[index(y, 0)];
    for (int x = hi - 1; x >= 0; --x) {
      const int32_t o = occ[x] ? x : next_occ[x + 1];
      const int32_t f = occ[x] ? next_free[x + 1] : x;
      if (x < lo && o == next_occ[x] && f == next_free[x]) break;
      next_occ[x] = o;
      next_free[x] = f;
    }
  }

  int cols_, pad_;
  std::vector<uint8_t> occupied_;
  std::vector<int32_t> next_occupied_, next_free_;
};

struct Spot {
  int orientation = -1, i = 0, j = 0;
  double top = INFINITY;
};

// Lowest row, then leftmost column, where `o` fits, if that row's top edge does not exceed the
// best top found so far.
std::optional<Spot> lowest_spot(const SheetGrid& grid, const Orientation& o, double cell, double best_top) {
  size_t hint = 0;
  for (int j = 0; j <= o.j_max; ++j) {
    const double top = j * cell + o.size.y();
    if (top > best_top) break;
    int i = 0;
    while (i <= o.i_max) {
      int next_i = i + 1;
      if (!grid.blocked(o.raster, i, j, &next_i, &hint)) return Spot{-1, i, j, top};
      i = next_i;
    }
  }
  return std::nullopt;
}

void check_options(const SheetOptions& o) {
  const auto positive = [](double v, const char* what) {
    if (!std::isfinite(v) || v <= 0.0)
      throw InputError(std::string("sheet options: ") + what + " " + num(v) + " mm must be positive");
  };
  const auto non_negative = [](double v, const char* what) {
    if (!std::isfinite(v) || v < 0.0)
      throw InputError(std::string("sheet options: ") + what + " " + num(v) + " mm must be >= 0");
  };
  positive(o.width_mm, "width");
  positive(o.height_mm, "height");
  non_negative(o.spacing_mm, "spacing");
  non_negative(o.margin_mm, "margin");
  non_negative(o.grid_mm, "grid");
  if (o.width_mm <= 2 * o.margin_mm || o.height_mm <= 2 * o.margin_mm)
    throw InputError("sheet options: the " + num(o.width_mm) + " x " + num(o.height_mm) +
                     " mm sheet has no room inside the " + num(o.margin_mm) + " mm margin");
}

struct PartShape {
  double area = 0.0;       // net area (holes subtracted)
  double hull_area = 0.0;  // packing order
  std::vector<Orientation> orientations;
};

PartShape part_shape(const Part& part, const SheetOptions& options, double cell, double radius) {
  const std::string label = "part " + (part.name.empty() ? "#" + std::to_string(part.id) : part.name);
  PartShape shape;
  std::vector<Vec2> points;
  for (const Polygon2& ring : part.cut) points.insert(points.end(), ring.begin(), ring.end());
  for (const Vec2& p : points)
    if (!p.allFinite()) throw InputError(label + ": cut outline has a non-finite coordinate");
  shape.area = signed_area(part.cut);
  if (!(shape.area > 0.0))
    throw InputError(label + ": cut outline has no positive area (outer rings must be counter-clockwise)");
  const std::vector<Vec2> hull = convex_hull(points);
  shape.hull_area = signed_area(hull);

  std::vector<double> angles = {0.0};
  if (options.rotate) {
    const double mar = min_area_rect_angle(hull);
    angles = {0.0, kPi / 2, kPi, 3 * kPi / 2};
    if (mar > 1e-9)
      for (int k = 0; k < 4; ++k) angles.push_back(mar + k * kPi / 2);
  }
  const double usable_w = options.width_mm - 2 * options.margin_mm;
  const double usable_h = options.height_mm - 2 * options.margin_mm;
  OffsetOptions grow;
  grow.arc_tolerance_mm = kRasterArcToleranceMm;
  Vec2 smallest = Vec2::Constant(INFINITY);
  for (double angle : angles) {
    Orientation o;
    o.angle = angle;
    const double c = std::cos(angle), s = std::sin(angle);
    Vec2 lo = Vec2::Constant(INFINITY), hi = Vec2::Constant(-INFINITY);
    for (const Vec2& p : points) {
      const Vec2 q = rotated(p, c, s);
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
    o.shift = -lo;
    o.size = hi - lo;
    if (o.size.prod() < smallest.prod()) smallest = o.size;
    if (o.size.x() > usable_w + kFitToleranceMm || o.size.y() > usable_h + kFitToleranceMm) continue;
    o.i_max = static_cast<int>(std::floor(std::max(0.0, usable_w - o.size.x()) / cell + 1e-9));
    o.j_max = static_cast<int>(std::floor(std::max(0.0, usable_h - o.size.y()) / cell + 1e-9));
    Polygons2 local = part.cut;
    for (Polygon2& ring : local)
      for (Vec2& p : ring) p = rotated(p, c, s) + o.shift;
    o.raster = rasterize(offset_polygons(local, radius, grow), cell);
    shape.orientations.push_back(std::move(o));
  }
  if (shape.orientations.empty())
    throw InputError(
        label + " (" + num(smallest.x(), 2) + " x " + num(smallest.y(), 2) + " mm) does not fit the " +
        num(options.width_mm, 2) + " x " + num(options.height_mm, 2) + " mm sheet (" + num(usable_w, 2) +
        " x " + num(usable_h, 2) + " mm inside the " + num(options.margin_mm, 2) + " mm margin" +
        (options.rotate ? ", at any of " + std::to_string(angles.size()) + " rotations" : ", not rotated") +
        ")");
  return shape;
}

}  // namespace

Polygons2 kerf_compensate(const Polygons2& cut, double kerf_mm) {
  if (!std::isfinite(kerf_mm) || kerf_mm < 0.0)
    throw InputError("kerf_compensate: kerf " + num(kerf_mm) + " mm must be >= 0");
  OffsetOptions mitre;
  mitre.join = JoinType::kMiter;
  return offset_polygons(cut, 0.5 * kerf_mm, mitre);
}

Packing pack_parts(const std::vector<Part>& parts, const SheetOptions& options) {
  check_options(options);
  const double usable_w = options.width_mm - 2 * options.margin_mm;
  const double usable_h = options.height_mm - 2 * options.margin_mm;
  const double cell = options.grid_mm > 0.0
                          ? options.grid_mm
                          : std::max(options.width_mm, options.height_mm) / kAutoGridDivisions;
  // Grow by spacing/2 plus the distance from any point of a cell to its centre, plus the chord error
  // of the flattened round offset and Clipper's nanometre rounding (see the raster note above).
  const double radius = 0.5 * options.spacing_mm + cell * std::sqrt(0.5) + kRasterArcToleranceMm + 1e-5;
  // Cells a raster can reach outside its bounding box, plus slack for the centre rounding.
  const double pad_cells = std::ceil(radius / cell) + 3;
  const double cols_cells = std::ceil(usable_w / cell) + 2 * pad_cells + 2;
  const double rows_cells = std::ceil(usable_h / cell) + 2 * pad_cells + 2;
  if (cols_cells * rows_cells > 1e8)  // ≈ 0.9 GB per sheet
    throw InputError("sheet options: grid " + num(cell) + " mm is too fine for the " + num(options.width_mm) +
                     " x " + num(options.height_mm) + " mm sheet (over 1e8 raster cells)");
  const int pad = int(pad_cells), cols = int(cols_cells), rows = int(rows_cells);

  std::vector<PartShape> shapes;
  shapes.reserve(parts.size());
  for (const Part& part : parts) shapes.push_back(part_shape(part, options, cell, radius));
  for (const PartShape& shape : shapes)
    for (const Orientation& o : shape.orientations) {
      // Every cell of every position must stay inside the grid (blocked() does not check).
      FABKIT_ASSERT(
          o.raster.row0 + pad >= 0 && o.raster.row0 + int(o.raster.rows.size()) + o.j_max + pad <= rows,
          "packing raster rows out of the sheet grid");
      for (const auto& row : o.raster.rows)
        if (!row.empty())
          FABKIT_ASSERT(row.front().a + pad >= 0 && row.back().b + o.i_max + pad <= cols,
                        "packing raster columns out of the sheet grid");
    }

  std::vector<int> order(parts.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = int(k);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return shapes[a].hull_area > shapes[b].hull_area; });

  Packing packing;
  packing.placements.resize(parts.size());
  std::vector<SheetGrid> grids;
  for (int k : order) {
    const PartShape& shape = shapes[k];
    std::optional<Spot> best;
    int sheet = 0;
    // First fit over the open sheets; a new sheet always takes the part (it fits an empty sheet).
    for (; sheet <= int(grids.size()); ++sheet) {
      if (sheet == int(grids.size())) grids.emplace_back(cols, rows, pad);
      for (size_t oi = 0; oi < shape.orientations.size(); ++oi) {
        const Orientation& o = shape.orientations[oi];
        const std::optional<Spot> spot = lowest_spot(grids[sheet], o, cell, best ? best->top : INFINITY);
        if (spot && (!best || spot->top < best->top || (spot->top == best->top && spot->i < best->i))) {
          best = spot;
          best->orientation = int(oi);
        }
      }
      if (best) break;
    }
    FABKIT_ASSERT(best.has_value(), "a part that fits an empty sheet was not placed");
    const Orientation& o = shape.orientations[best->orientation];
    grids[sheet].occupy(o.raster, best->i, best->j);
    Placement& pl = packing.placements[k];
    pl.part = k;
    pl.sheet = sheet;
    pl.angle_rad = o.angle;
    pl.offset = o.shift + Vec2(options.margin_mm + best->i * cell, options.margin_mm + best->j * cell);
  }
  packing.sheets = int(grids.size());
  double total_area = 0.0;
  for (const PartShape& shape : shapes) total_area += shape.area;
  packing.usage =
      packing.sheets > 0 ? total_area / (packing.sheets * options.width_mm * options.height_mm) : 0.0;
  return packing;
}

namespace {

// Non-zero winding number of `p` in `polys` (holes are clockwise, so they count −1).
bool inside(const Polygons2& polys, const Vec2& p) {
  int winding = 0;
  for (const Polygon2& ring : polys)
    for (size_t e = 0; e < ring.size(); ++e) {
      const Vec2& a = ring[e];
      const Vec2& b = ring[(e + 1) % ring.size()];
      if (a.y() <= p.y()) {
        if (b.y() > p.y() && cross(a, b, p) > 0) ++winding;
      } else if (b.y() <= p.y() && cross(a, b, p) < 0) {
        --winding;
      }
    }
  return winding != 0;
}

Vec2 area_centroid(const Polygons2& polys) {
  Vec2 sum = Vec2::Zero();
  double area2 = 0.0;
  for (const Polygon2& ring : polys)
    for (size_t e = 0; e < ring.size(); ++e) {
      const Vec2& a = ring[e];
      const Vec2& b = ring[(e + 1) % ring.size()];
      const double w = a.x() * b.y() - b.x() * a.y();
      area2 += w;
      sum += w * (a + b);
    }
  return sum / (3.0 * area2);
}

// Lower-left corner (in the frame turned by −angle, where the text runs along +x) of the w × h
// box nearest to the centroid that lies inside `material`, if any.
std::optional<Vec2> label_spot(const Polygons2& material, double angle, double w, double h, double step) {
  const double c = std::cos(-angle), s = std::sin(-angle);
  Polygons2 turned = material;
  Vec2 lo = Vec2::Constant(INFINITY), hi = Vec2::Constant(-INFINITY);
  for (Polygon2& ring : turned)
    for (Vec2& p : ring) {
      p = rotated(p, c, s);
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  if (hi.x() - lo.x() < w || hi.y() - lo.y() < h) return std::nullopt;
  const Vec2 centre = area_centroid(turned);
  std::vector<Vec2> corners;  // candidate lower-left corners, nearest centre first
  for (double y = lo.y(); y + h <= hi.y(); y += step)
    for (double x = lo.x(); x + w <= hi.x(); x += step) corners.emplace_back(x, y);
  const auto dist = [&](const Vec2& p) { return (p + Vec2(0.5 * w, 0.5 * h) - centre).squaredNorm(); };
  std::stable_sort(corners.begin(), corners.end(),
                   [&](const Vec2& a, const Vec2& b) { return dist(a) < dist(b); });
  for (const Vec2& p : corners) {
    const Polygon2 box = {p, p + Vec2(w, 0), p + Vec2(w, h), p + Vec2(0, h)};
    // Cheap rejection first; the exact test is that nothing of the box lies outside the material.
    bool corners_in = inside(turned, p + Vec2(0.5 * w, 0.5 * h));
    for (const Vec2& q : box) corners_in = corners_in && inside(turned, q);
    if (!corners_in) continue;
    if (std::abs(signed_area(polygon_difference({box}, turned))) <= 1e-9 * w * h) return p;
  }
  return std::nullopt;
}

}  // namespace

bool add_label(Part& part, std::string_view text, const LabelOptions& options) {
  if (!std::isfinite(options.height_mm) || !std::isfinite(options.min_height_mm) ||
      options.min_height_mm <= 0 || options.min_height_mm > options.height_mm)
    throw InputError("add_label: need 0 < min_height_mm <= height_mm");
  if (!std::isfinite(options.clearance_mm) || options.clearance_mm < 0)
    throw InputError("add_label: clearance_mm must be >= 0");
  text_extent(text, options.height_mm);  // validates the characters
  if (text.empty() || signed_area(part.cut) <= 0.0) return false;
  std::vector<Vec2> points;
  for (const Polygon2& ring : part.cut) points.insert(points.end(), ring.begin(), ring.end());
  const std::vector<Vec2> hull = convex_hull(points);
  // Text directions in the part frame: along the long side of the minimum-area rectangle, across
  // it, then plain x when that differs.
  const double mar = min_area_rect_angle(hull);
  Vec2 lo = Vec2::Constant(INFINITY), hi = Vec2::Constant(-INFINITY);
  for (const Vec2& p : hull) {
    const Vec2 q = rotated(p, std::cos(mar), std::sin(mar));
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  const double along = (hi.x() - lo.x() >= hi.y() - lo.y()) ? -mar : -mar + kPi / 2;
  std::vector<double> angles = {along, along + kPi / 2};
  if (mar > 1e-9) angles.push_back(0.0);
  for (double& a : angles) a = std::remainder(a, 2 * kPi);
  const double clear = options.clearance_mm;
  std::vector<double> heights;
  for (double h = options.height_mm; h > options.min_height_mm * (1 + 1e-9); h *= 0.8) heights.push_back(h);
  heights.push_back(options.min_height_mm);
  for (double h : heights) {
    const Vec2 e = text_extent(text, h);
    for (double angle : angles) {
      // Keep the text readable: a direction pointing left (or straight down) is turned round.
      if (std::cos(angle) < -1e-9 || (std::cos(angle) <= 1e-9 && std::sin(angle) < 0))
        angle = std::remainder(angle + kPi, 2 * kPi);
      const std::optional<Vec2> spot =
          label_spot(part.cut, angle, e.x() + 2 * clear, e.y() + 2 * clear, 0.5 * h);
      if (!spot) continue;
      const Vec2 origin = rotated(*spot + Vec2(clear, clear), std::cos(angle), std::sin(angle));
      for (Polyline2& line : stroke_text(text, h, origin, angle)) part.engrave.push_back(std::move(line));
      return true;
    }
  }
  return false;
}

Vec2 to_sheet(const Placement& placement, const Vec2& p) {
  return rotated(p, std::cos(placement.angle_rad), std::sin(placement.angle_rad)) + placement.offset;
}

Polygons2 placed_cut(const Part& part, const Placement& placement) {
  Polygons2 out = part.cut;
  for (Polygon2& ring : out)
    for (Vec2& p : ring) p = to_sheet(placement, p);
  return out;
}

namespace {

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

void write_text_file(const std::string& path, const std::string& text) {
  OutputFile file(path);  // throws InputError("PATH: cannot write output (...)") for a bad folder
  {
    std::ofstream out(file.temp_path(), std::ios::binary);
    out << text;
    out.close();
    if (!out) throw InputError(path + ": cannot write");
  }
  file.commit();
}

}  // namespace

void write_sheet_svg(const std::string& path, const std::vector<Part>& parts, const Packing& packing,
                     int sheet, const SheetOptions& options) {
  check_options(options);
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
  check_options(options);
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
