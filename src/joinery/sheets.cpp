#include "joinery/sheets.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <optional>

#include "core/error.h"
#include "joinery/svg_text.h"

namespace fabkit::joinery {

namespace {

constexpr double kFitToleranceMm = 1e-9;  // a part exactly as wide as the usable sheet still fits
constexpr double kRasterArcToleranceMm = 0.01;
constexpr double kAutoGridDivisions = 1500;  // automatic raster: longest sheet side / this

std::string num(double v, int digits = 4) { return format_fixed(v, digits); }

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
    angles = {0.0, std::numbers::pi / 2, std::numbers::pi, 3 * std::numbers::pi / 2};
    if (mar > 1e-9)
      for (int k = 0; k < 4; ++k) angles.push_back(mar + k * std::numbers::pi / 2);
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

void check_sheet_options(const SheetOptions& o) {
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

Polygons2 kerf_compensate(const Polygons2& cut, double kerf_mm) {
  if (!std::isfinite(kerf_mm) || kerf_mm < 0.0)
    throw InputError("kerf_compensate: kerf " + num(kerf_mm) + " mm must be >= 0");
  OffsetOptions mitre;
  mitre.join = JoinType::kMiter;
  return offset_polygons(cut, 0.5 * kerf_mm, mitre);
}

Packing pack_parts(const std::vector<Part>& parts, const SheetOptions& options) {
  check_sheet_options(options);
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

Vec2 to_sheet(const Placement& placement, const Vec2& p) {
  return rotated(p, std::cos(placement.angle_rad), std::sin(placement.angle_rad)) + placement.offset;
}

Polygons2 placed_cut(const Part& part, const Placement& placement) {
  Polygons2 out = part.cut;
  for (Polygon2& ring : out)
    for (Vec2& p : ring) p = to_sheet(placement, p);
  return out;
}

}  // namespace fabkit::joinery
