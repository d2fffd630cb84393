// Assembly guide of the mesh-joinery pipeline (thesis §3.6), pictures a person can follow step by
// step: one self-contained HTML page (no scripts, no external files) with a picture
// and a line of text per assembly step and a last picture of the finished structure.
//
// Pictures are inline SVG: an orthographic projection of the flat pieces (planar polygons with
// holes, drawn at zero thickness) seen from one viewpoint fixed for the whole page, so that the
// structure does not jump between steps. The viewpoint is chosen by choose_assembly_view unless
// AssemblyHtmlOptions::toward_viewer is given. Hidden surfaces are handled by the painter's
// algorithm on each piece's area centroid (farthest first): exact for pieces that do not overlap in
// depth, approximate for interlocking ones (a slotted piece is drawn wholly in front of or behind
// its mate), which is enough for a guide; placed pieces are drawn half transparent so that the
// current piece stays visible through them.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/polygon2.h"
#include "joinery/slices.h"

namespace fabkit::joinery {

//! One physical piece as it sits in the finished structure.
struct AssemblyPieceView {
  SlicePlane plane;
  Polygons2 region;                                 //!< outline in plane coordinates, mm (with slits)
  std::string name;                                 //!< the label engraved on the part, e.g. "12"
  int sheet = 0;                                    //!< 1-based sheet number where it is cut; 0: not said
  std::array<float, 3> color = {0.5f, 0.5f, 0.5f};  //!< its colour in structure.glb, RGB in [0, 1]
};

//! One assembly step: one piece is added.
struct AssemblyStepView {
  int piece = 0;                  //!< index into pieces
  Vec3 direction = Vec3::Zero();  //!< insertion direction (3D, any length); zero: just place it
  std::vector<std::string> onto;  //!< names of the pieces it plugs onto
  std::string note;               //!< free text replacing the default wording (e.g. "place: the
                                  //!< others plug onto it"); "(onto A, B)" is appended if onto is set
};

//! An orthographic view: a 3D point p is seen at screen point (p·right, p·up) in mm, y up.
//! toward_viewer is the unit direction from the structure to the eye (the eye looks along
//! −toward_viewer); (right, up, toward_viewer) is a right-handed orthonormal frame and p·toward_viewer
//! is the depth (larger = nearer the eye).
struct AssemblyView {
  Vec3 toward_viewer = Vec3::UnitZ();
  Vec3 right = Vec3::UnitX();
  Vec3 up = Vec3::UnitY();
};

//! The view from `toward_viewer` (any non-zero length) with z up on screen: right = z × d normalized
//! (x if d is parallel to z), up = d × right. Throws InputError for a zero or non-finite direction.
AssemblyView assembly_view(const Vec3& toward_viewer);

//! The automatic viewpoint: among the four upper isometric octant directions (±1, ±1, 1)/√3 (z is
//! up, and a person assembling looks from above; tried in the order (1,−1,1), (1,1,1), (−1,1,1),
//! (−1,−1,1)), the one where the pieces show the most: the largest Σ area_i·|n_i·d| (each piece's
//! projected area, overlaps counted), the earlier candidate on a tie. Octant views never show an
//! axis-aligned plane edge-on nor parallel slices face-on (where the front one would hide the rest).
AssemblyView choose_assembly_view(const std::vector<AssemblyPieceView>& pieces);

//! Screen point (mm, y up) of the 3D point p: (p·right, p·up).
Vec2 project_view(const AssemblyView& view, const Vec3& p);

struct AssemblyHtmlOptions {
  Vec3 toward_viewer = Vec3::Zero();  //!< fixed viewpoint (see AssemblyView); zero: choose_assembly_view
  double size_px = 480;               //!< longer side of every picture, margins included (≥ 64)
  double simplify_px = 0.5;           //!< ring vertices closer than this to the previous kept one are dropped
};

//! Writes the guide to `path` (not atomically: the caller writes into a staging folder). The page:
//! a header (title, counts of pieces, sheets and steps, the view and a legend), then per step k
//! (1-based) a <section class="step"> with an <svg> showing the pieces of steps 1..k and the line
//! "Step k: piece NAME (sheet S) — plug onto A, B, C moving along the arrow" (or the note), then the
//! finished structure (every piece in its colour). In the step pictures, pieces placed before are
//! light grey with a thin outline, the pieces it plugs onto (by name) are a pale version of their
//! colour with a darker outline, the current piece is in its colour with a dark outline and its name,
//! and a red arrow (about half the piece's size, projected) ends at its centroid coming from
//! −direction (a small red circle when the direction points almost along the line of sight). Each
//! piece is one <path class="piece ..."> with fill-rule="evenodd"; every picture uses the same
//! frame and scale, fitted to all pieces and arrows, coordinates rounded to 0.1 px. Each <svg>
//! carries its xmlns and only XML entities, so it can be cut out and used as an SVG file, and the
//! page is well-formed XML. Size: about (Σ over steps of the pieces placed so far) × (vertices per
//! piece after simplification) × 12 bytes. Throws InputError for a step's piece out of range, a
//! non-finite coordinate or direction, bad options, or a file that cannot be written
//! ("PATH: cannot write").
void write_assembly_html(const std::string& path, const std::vector<AssemblyPieceView>& pieces,
                         const std::vector<AssemblyStepView>& steps, const std::string& title,
                         const AssemblyHtmlOptions& options = {});

}  // namespace fabkit::joinery
