#include "texture/admissible.h"

#include "core/error.h"

namespace fabkit::texture {

std::string inadmissible_reason(const Pattern& pattern, double cell_size_mm, double d_min_mm) {
  try {
    validate_pattern(pattern);
  } catch (const InputError& e) {
    return e.what();
  }
  const double scale = cell_size_mm > 0 ? cell_size_mm / pattern.cell_size_mm : 1.0;
  for (double t : pattern.thickness_mm)
    if (t * scale < d_min_mm * (1 - 1e-12))
      return "a bar " + std::to_string(t * scale) + " mm thick is below d_min " + std::to_string(d_min_mm) + " mm";
  if (!support_test(expand_pattern(pattern)).printable) return "a node has no supporting node (support test, §5.3)";
  return "";
}

}  // namespace fabkit::texture
