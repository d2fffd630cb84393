// Casting orientation and air vents of a FlexMold (thesis §4.3.1 "Placing Air Vents"): the
// orientation among directions sampled on the sphere with the fewest local maxima along gravity
// (air is trapped at every maximum of the cavity), then the shaking-cone reduction of those
// maxima by a greedy minimum set cover. Pure geometry on the object's vertices; the vent channels
// themselves are cut by build_mold_solid (mold_solid.h).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "core/mesh.h"

namespace fabkit::flexmold {

struct VentOptions {
  int directions = 256;           //!< casting directions sampled on the sphere (Fibonacci), ≥ 1
  double shaking_angle_deg = 10;  //!< α: the mold may be tilted this much while casting, [0, 90)
  std::optional<Vec3> up;         //!< a fixed casting direction (non-zero) instead of the search
};

//! A local maximum of the height up·x over the cavity's ceiling: a plateau of vertices of equal
//! height (within 1e-9 of the bbox diagonal) none of which has a strictly higher one-ring
//! neighbour, where the object lies below (area-weighted outward normal with up·n > 0). A maximum
//! of an overhang's underside (object above it) traps no resin-side air and is not one.
struct HeightMaximum {
  int vertex = -1;          //!< representative: the region's vertex nearest its centroid
  double height = 0;        //!< up·x of the region (mm)
  std::vector<int> region;  //!< all its vertices (one for a generic direction)
};

//! One-ring adjacency and vertex areas of a mesh, built once and reused for every direction.
class HeightAnalysis {
 public:
  //! Keeps a reference to `mesh`, which must outlive this object. Any triangle mesh; meaningful
  //! for a closed one (the cavity).
  explicit HeightAnalysis(const Mesh& mesh);

  //! Local maxima of up·x (`up` need not be unit), highest first (ties: lower vertex index).
  std::vector<HeightMaximum> maxima(const Vec3& up) const;

  //! The shaking-cone reduction of §4.3.1: each vertex v gets the part S_v of the surface that is
  //! connected to v and lies above the downward cone of aperture π − 2α at v (every x with
  //! up·(x − v) ≥ −sin α·|x − v|, i.e. reachable from v by tilting at most α), and is covered by
  //! every maximum in S_v. Returns the indices into `maxima` chosen by the greedy set cover
  //! (largest uncovered vertex area first) until every vertex with a maximum in its S_v is
  //! covered, in the order chosen. The regions searched are subsets of S_v (see vents.cpp), which
  //! on some shapes keeps a maximum more than needed or leaves out a vertex whose only maxima lie
  //! beyond them. `alpha_rad` in [0, π/2); throws InputError otherwise.
  std::vector<int> shaking_cover(const Vec3& up, const std::vector<HeightMaximum>& maxima,
                                 double alpha_rad) const;

 private:
  const Mesh& mesh_;
  std::vector<int> offsets_;     // #V+1, CSR into neighbors_
  std::vector<int> neighbors_;   // one-ring neighbours of each vertex
  std::vector<double> area_;     // #V, a third of the incident face areas
  std::vector<Vec3> normal_;     // #V, area-weighted outward normals (not normalized)
  double tie_;                   // heights closer than this are equal (mm)
};

//! `n` unit directions spread evenly over the sphere (Fibonacci lattice, z from 1 − 1/n down).
std::vector<Vec3> sphere_directions(int n);

//! The smallest rotation R with R·up = +z (up unit); the identity for up = +z, a half turn about
//! x for up = −z. Applying it to the mold gives the casting orientation (Z up, ARCHITECTURE.md).
Eigen::Matrix3d rotation_to_z(const Vec3& up);

struct VentPlan {
  std::vector<Vec3> directions;       //!< the sampled candidates for `up`
  std::vector<int> maxima_count;      //!< local maxima along each candidate
  int direction = -1;                 //!< the chosen one: fewest maxima, then nearest to +z
  Vec3 up = Vec3::UnitZ();            //!< = directions[direction]; gravity is −up
  std::vector<HeightMaximum> maxima;  //!< local maxima along up, highest first
  std::vector<int> vents;             //!< indices into maxima kept by the shaking cover
  int pour = -1;                      //!< index into maxima of the pour hole: the highest kept
};

//! Casting orientation and vents of §4.3.1 for a closed object (the cavity). The orientation is
//! chosen on the raw maxima count, as the thesis does; ties go to the direction nearest +z (the
//! model's own up). With options.up the search is skipped (`directions` holds just it). Throws
//! InputError for an empty mesh, directions < 1, a zero `up` or α outside [0°, 90°).
VentPlan plan_vents(const Mesh& object, const VentOptions& options = {});

}  // namespace fabkit::flexmold
