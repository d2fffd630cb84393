// The outer surface of a FlexMold (thesis §4.3, "the initial surface is first inflated"): the
// level set at distance `offset` around the object, meshed by CGAL Mesh_3 (offset_surface_cgal.cpp).
#pragma once

#include "core/mesh.h"
#include "flexmold/object_field.h"

namespace fabkit::flexmold {

//! The closed, outward, manifold offset surface of a checked object (see offset_surface in
//! mold_solid.h): Delaunay balls of radius ≤ facet_size, facets ≤ facet_distance from the level
//! set, angles ≥ 30°; enclosed voids of the thickened object are filled. The same input gives
//! the same mesh.
Mesh offset_mesh(const Mesh& object, const ObjectField& field, double offset, double facet_size,
                 double facet_distance);

}  // namespace fabkit::flexmold
