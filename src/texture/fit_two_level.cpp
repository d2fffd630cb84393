#include "texture/fit_two_level.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "texture/cell_mesh.h"
#include "texture/pattern_gradient.h"

namespace fabkit::texture {

TwoLevelFitResult fit_two_level(const Pattern& start, const FitTarget& target, const TwoLevelFitOptions& o,
                                const ProgressCallback& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  TwoLevelFitResult out;
  const double scale = compliance_frobenius(target.S);
  auto fine_resolution = [&](const Pattern& p) {
    if (o.fine_resolution > 0) return o.fine_resolution;
    CellMeshOptions m;
    m.cell_size_mm = o.fit.cell_size_mm;
    return automatic_resolution(expand_pattern(p), m);
  };
  Pattern current = start;
  FitTarget coarse_target = target;
  double best = 1e300;
  for (int round = 0; round <= o.corrections; ++round) {
    FitOptions f = o.fit;
    f.resolution = std::min(o.coarse_resolution, fine_resolution(current));
    out.coarse = fit_pattern(current, coarse_target, f, progress);
    out.gradient_evaluations += out.coarse.stats.gradient_evaluations;
    current = out.coarse.pattern;
    const int fine = fine_resolution(current);
    Matrix6d s = out.coarse.solution.S;
    if (fine != out.coarse.stats.resolution) {
      PatternGradientOptions g;
      g.youngs_modulus_mpa = f.youngs_modulus_mpa;
      g.poisson_ratio = f.poisson_ratio;
      g.cell_size_mm = f.cell_size_mm;
      g.resolution = fine;
      g.derivatives = false;
      s = pattern_gradient(current, g).S;
      ++out.fine_evaluations;
    }
    FitIterate it = describe_compliance(s);
    it.relative_error = compliance_frobenius(0.5 * (s + s.transpose()) - target.S) / scale;
    it.J = 0.5 * std::pow(it.relative_error * scale, 2);
    const bool ok = it.relative_error <= o.fit.tolerance &&
                    (!o.isotropic || std::abs(it.anisotropy - 1) <= o.anisotropy_tolerance);
    if (it.relative_error < best || ok) {
      best = it.relative_error;
      out.pattern = current;
      out.S = s;
      out.fine = it;
      out.fine_resolution = fine;
      out.reached = ok;
    }
    if (ok || fine == out.coarse.stats.resolution || round == o.corrections) break;
    // τ correction: aim the coarse fit at S* − (S_fine − S_coarse) at the current point.
    coarse_target.S = target.S - (s - out.coarse.solution.S);
    coarse_target.S = 0.5 * (coarse_target.S + coarse_target.S.transpose()).eval();
    ++out.corrections;
  }
  out.seconds = seconds_since(t0);
  return out;
}

}  // namespace fabkit::texture
