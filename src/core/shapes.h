// Procedural meshes for tests and demos (PMP algorithms/shapes.h style). All closed, manifold,
// consistently oriented outward unless stated otherwise.
#pragma once

#include "core/mesh.h"

namespace fabkit::shapes {

//! Icosahedron subdivided `subdivisions` times (4^s * 20 faces), projected on the sphere.
Mesh icosphere(int subdivisions, double radius = 1.0);

//! Torus around the z axis: major radius R, minor radius r, nu x nv quads split in two.
Mesh torus(double major_radius, double minor_radius, int nu, int nv);

//! Cylinder along z from 0 to height. capped=false gives an open tube (two boundary loops).
//! The caps are triangle fans around a centre vertex.
Mesh cylinder(double radius, double height, int n_around, int n_along, bool capped = true);

//! Axis-aligned cube [0,size]^3 with each face split in n x n quads.
Mesh cube(double size, int n);

//! A closed genus-`genus` surface: a slab of voxels with `genus` square holes in a row, each
//! voxel face split into `n` x `n` quads (n >= 1). Voxel size 1.
Mesh genus_slab(int genus, int n = 2);

}  // namespace fabkit::shapes
