// Vent channels of a FlexMold (thesis §4.3.1): at each kept maximum of the casting orientation a
// cylinder from inside the cavity out through the shell, along up if that leads straight out,
// else along the least tilted direction (≤ 45°) that does without passing near another part of
// the object (an overhang above the maximum); the highest kept maximum gets the pour hole.
#pragma once

#include <vector>

#include "flexmold/mold_solid.h"
#include "flexmold/object_field.h"

namespace fabkit::flexmold {

//! One channel per vent of `plan` (pour_diameter_mm for plan.pour, vent_diameter_mm for the
//! others), reaching `margin` beyond the outer surface; channels with no clear way out within
//! 45° of up are cut along up and counted in blocked_count.
std::vector<VentChannel> vent_channels(const Mesh& object, const ObjectField& field, const VentPlan& plan,
                                       const MoldOptions& options, double margin, int& blocked_count);

//! The channel as a closed triangle mesh (a capped cylinder).
Mesh channel_mesh(const VentChannel& channel);

}  // namespace fabkit::flexmold
