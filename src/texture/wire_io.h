// The `.wire` format of existing microstructure tools: a whole period cell as an OBJ-style line
// set (thesis §5.3).
//
//   # comment                 ignored, as are blank lines and OBJ "o" / "g" lines
//   v x y z                   a node
//   l i j [k ...]             an edge (a polyline i–j–k… gives one edge per consecutive pair),
//                             1-based node indices like OBJ; negative (relative) indices rejected
//
// Coordinates. fabkit WRITES the cell centred at the origin with unit width: [−0.5, 0.5]³, that
// is the cell units [−1, 1]³ of symmetry.h scaled by 1/2 (so x_mm = x_wire · cell_size_mm).
// On READING, the cell is detected from the bounding box of the nodes:
//   - some coordinate < 0 and all within [−0.5, 0.5]  → [−0.5, 0.5]³ (fabkit, centred);
//   - all coordinates within [0, 1]                   → [0, 1]³ (corner at the origin);
//   - some coordinate < −0.5 and all within [−1, 1]   → [−1, 1]³ (the authors' enumerator output);
// (each within 1e-6), and converted to cell units [−1, 1]³. Anything else is an InputError.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "texture/pattern.h"

namespace fabkit::texture {

//! The text of a .wire file for `wire` (positions cell units → written as [−0.5, 0.5]³). The
//! header comment records the cell size in mm.
std::string wire_to_string(const WireNetwork& wire);
//! Writes a .wire file; InputError if it cannot be written.
void write_wire(const std::string& path, const WireNetwork& wire);

//! Parses .wire text (format above) into cell units; duplicate edges are merged, orbits are
//! left empty (see compute_orbits). Throws InputError("NAME: line L: what") on malformed lines
//! (unknown directive, wrong number of values, non-finite numbers, indices out of range, an
//! edge from a node to itself) and InputError("NAME: …") when there are no nodes or edges or the
//! coordinates fit none of the accepted cells.
WireNetwork parse_wire(std::string_view text, const std::string& name);
//! Reads a .wire file (InputError if missing or unreadable, or as parse_wire).
WireNetwork read_wire(const std::string& path);

//! The base edges of an O_h-symmetric wire network whose nodes are at the default base node
//! positions (e.g. a file written by `fabkit texture enumerate --wires`, or by the authors'
//! enumerator): each edge is mapped into the base tetrahedron and matched to base nodes within
//! `tol` (cell units). Throws InputError("NAME: …") if an edge leaves every tetrahedron of the
//! cell or misses the base nodes, or if the network is not the expansion of the edges found.
std::vector<BaseEdge> topology_from_wire(const WireNetwork& wire, const std::string& name, double tol = 1e-5);

}  // namespace fabkit::texture
