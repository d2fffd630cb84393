#include "texture/fit.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>

#include "core/error.h"
#include "texture/admissible.h"
#include "texture/shape_velocity.h"

namespace fabkit::texture {

namespace {

// Weights of Voigt rows/columns in the tensor Frobenius norm (see compliance_frobenius).
constexpr double kShear = std::numbers::sqrt2 / 2;
constexpr double kVoigtWeight[6] = {1, 1, 1, kShear, kShear, kShear};

Matrix6d symmetric_part(const Matrix6d& m) { return 0.5 * (m + m.transpose()); }

// A rejection's reason with its numbers replaced by '#', so that the report counts kinds
// ("a bar # mm thick is below d_min # mm"), not individual steps.
std::string reason_kind(const std::string& why) {
  std::string out;
  for (size_t i = 0; i < why.size();) {
    if (std::isdigit(static_cast<unsigned char>(why[i]))) {
      while (i < why.size() && (std::isdigit(static_cast<unsigned char>(why[i])) || why[i] == '.')) ++i;
      if (!out.empty() && out.back() == '.') out.pop_back();  // the '.' of a leading ".5"
      out += '#';
    } else {
      out += why[i++];
    }
  }
  return out.empty() ? "unknown" : out;
}

// The evaluations of one fit, cached by parameter vector (Ceres evaluates the cost alone, then
// the Jacobian at the same point), with the admissibility checks of the header.
class Evaluator {
 public:
  Evaluator(const Pattern& start, const FitOptions& options) : start_(start), options_(options) {
    gradient_options_.youngs_modulus_mpa = options.youngs_modulus_mpa;
    gradient_options_.poisson_ratio = options.poisson_ratio;
    gradient_options_.cell_size_mm = options.cell_size_mm;
    gradient_options_.resolution = options.resolution;
    gradient_options_.stop_at_voids = true;  // such steps are rejected below
  }

  //! The evaluation at p, or nullopt (with `reason`) if p is not admissible.
  const PatternGradient* evaluate(const std::vector<double>& p, std::string* reason = nullptr) {
    auto it = cache_.find(p);
    if (it == cache_.end()) {
      Pattern pattern = start_;
      std::optional<PatternGradient> g;
      std::string why;
      try {
        pattern.set_parameters(p);
        why = inadmissible_reason(pattern, options_.cell_size_mm, options_.d_min_mm);
        if (why.empty()) {
          g = pattern_gradient(pattern, gradient_options_);
          if (g->enclosed_voids > 0) {  // meshed only (stop_at_voids)
            why = "the tiling encloses empty space (" + std::to_string(g->enclosed_voids) + " voids)";
            g.reset();
          } else {
            ++evaluations_;
          }
          if (gradient_options_.resolution == 0 && g) gradient_options_.resolution = g->resolution;
        }
      } catch (const InputError& e) {
        why = e.what();
        g.reset();
      }
      if (!g) reject(why);
      it = cache_.emplace(p, Entry{std::move(g), why}).first;
    }
    if (reason) *reason = it->second.reason;
    return it->second.gradient ? &*it->second.gradient : nullptr;
  }

  double cell_size() const { return options_.cell_size_mm > 0 ? options_.cell_size_mm : start_.cell_size_mm; }
  int evaluations() const { return evaluations_; }
  int rejected() const { return rejected_; }
  const std::map<std::string, int>& rejected_by_reason() const { return reasons_; }
  //! Counts a step that was not evaluated, by the kind of its reason.
  void reject(const std::string& why) {
    ++rejected_;
    ++reasons_[reason_kind(why)];
  }
  int resolution() const { return gradient_options_.resolution; }

 private:
  struct Entry {
    std::optional<PatternGradient> gradient;
    std::string reason;
  };
  const Pattern& start_;
  const FitOptions& options_;
  PatternGradientOptions gradient_options_;
  std::map<std::vector<double>, Entry> cache_;
  int evaluations_ = 0, rejected_ = 0;
  std::map<std::string, int> reasons_;
};

// The support test of §5.3 holds on an open set around the start except across its ties: a
// node supported only through a neighbour at its own level loses that support when the tie
// breaks the wrong way. The fit therefore keeps every tie along an edge: z_i(p) = z_j(p) for the
// edges of the start's network whose ends are level, linear in the offsets (node positions are
// affine in them). Returns a basis N of the offsets' moves that keep them (columns), so offsets
// = start + N q; the strict above/below relations hold for small steps, and larger steps that
// break one are rejected.
Eigen::MatrixXd tie_preserving_moves(const Pattern& start) {
  const WireNetwork wire = expand_pattern(start);
  const auto jac = node_position_jacobians(start, wire);
  const int offsets = static_cast<int>(start.parameters().size() - start.thickness_mm.size());
  std::vector<Eigen::RowVectorXd> rows;
  for (const auto& e : wire.edges)
    if (std::abs(wire.positions[e[0]].z() - wire.positions[e[1]].z()) <= 1e-9) {
      const Eigen::RowVectorXd r = (jac[e[0]].row(2) - jac[e[1]].row(2)).head(offsets);
      if (r.norm() > 1e-12) rows.push_back(r);
    }
  if (offsets == 0) return Eigen::MatrixXd::Zero(0, 0);
  if (rows.empty()) return Eigen::MatrixXd::Identity(offsets, offsets);
  Eigen::MatrixXd a(rows.size(), offsets);
  for (size_t i = 0; i < rows.size(); ++i) a.row(i) = rows[i];
  // Offsets in no tie move alone (a unit column each), so their bounds are bounds on one
  // variable, which Levenberg-Marquardt projects its steps onto (see the fit); the tied ones move
  // along an orthonormal basis of the ties' kernel within their own coordinates.
  std::vector<int> tied, free;
  for (int i = 0; i < offsets; ++i) (a.col(i).norm() > 0.0 ? tied : free).push_back(i);
  Eigen::MatrixXd at(a.rows(), static_cast<Eigen::Index>(tied.size()));
  for (size_t c = 0; c < tied.size(); ++c) at.col(c) = a.col(tied[c]);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(at, Eigen::ComputeFullV);
  int rank = 0;
  for (int i = 0; i < svd.singularValues().size(); ++i)
    if (svd.singularValues()[i] > 1e-9 * svd.singularValues()[0]) ++rank;
  const Eigen::MatrixXd kernel = svd.matrixV().rightCols(static_cast<Eigen::Index>(tied.size()) - rank);
  Eigen::MatrixXd basis = Eigen::MatrixXd::Zero(offsets, static_cast<Eigen::Index>(free.size()) + kernel.cols());
  for (size_t c = 0; c < free.size(); ++c) basis(free[c], c) = 1.0;
  for (Eigen::Index c = 0; c < kernel.cols(); ++c)
    for (size_t r = 0; r < tied.size(); ++r) basis(tied[r], static_cast<Eigen::Index>(free.size()) + c) = kernel(r, c);
  // Clean round-off so that moves along a single offset stay exactly that.
  for (Eigen::Index i = 0; i < basis.size(); ++i)
    if (std::abs(basis.data()[i]) < 1e-13) basis.data()[i] = 0.0;
  return basis;
}

// The fit's variables: q = (offset moves along N, thicknesses); p = (p0_offsets + N q_o, q_t).
struct Parametrization {
  std::vector<double> start;  // p0
  Eigen::MatrixXd moves;      // N, offsets × k
  int offsets = 0, thicknesses = 0;
  int variables() const { return static_cast<int>(moves.cols()) + thicknesses; }
  std::vector<double> parameters(const double* q) const {
    std::vector<double> p = start;
    const int k = static_cast<int>(moves.cols());
    for (int i = 0; i < offsets; ++i)
      for (int j = 0; j < k; ++j) p[i] += moves(i, j) * q[j];
    for (int t = 0; t < thicknesses; ++t) p[offsets + t] = q[k + t];
    return p;
  }
  //! ∂p/∂q, parameters × variables.
  Eigen::MatrixXd jacobian() const {
    Eigen::MatrixXd d = Eigen::MatrixXd::Zero(offsets + thicknesses, variables());
    d.topLeftCorner(offsets, moves.cols()) = moves;
    d.bottomRightCorner(thicknesses, thicknesses).setIdentity();
    return d;
  }
};

// Residuals: the 36 weighted entries of (S^H − S*) / ‖S*‖_F, then √w (p − p0) / range.
class FitCost final : public ceres::CostFunction {
 public:
  FitCost(Evaluator& evaluator, const Matrix6d& target, const Parametrization& param,
          const std::vector<ParameterInfo>& info, double proximity_weight)
      : evaluator_(evaluator), target_(target), param_(param), dp_dq_(param.jacobian()), info_(info),
        proximity_(std::sqrt(proximity_weight)) {
    scale_ = 1.0 / compliance_frobenius(target);
    set_num_residuals(36 + static_cast<int>(param.start.size()));
    mutable_parameter_block_sizes()->push_back(param.variables());
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const int n = static_cast<int>(param_.start.size()), k = param_.variables();
    std::vector<double> p = param_.parameters(parameters[0]);
    for (int a = 0; a < n; ++a) {
      // Variables Ceres bounds land on a bound up to round-off; snap those onto it.
      constexpr double kSlack = 1e-12;
      if (p[a] < info_[a].lower - kSlack || p[a] > info_[a].upper + kSlack) {
        evaluator_.reject("a parameter beyond its bounds");
        return false;  // Ceres rejects the step
      }
      p[a] = std::clamp(p[a], info_[a].lower, info_[a].upper);
    }
    const PatternGradient* g = evaluator_.evaluate(p);
    if (!g) return false;
    const Matrix6d s = symmetric_part(g->S);
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j)
        residuals[6 * i + j] = scale_ * kVoigtWeight[i] * kVoigtWeight[j] * (s(i, j) - target_(i, j));
    for (int a = 0; a < n; ++a) residuals[36 + a] = proximity_ * (p[a] - param_.start[a]) / range(a);
    if (jacobians && jacobians[0]) {
      // ∂r/∂p, then through ∂p/∂q.
      Eigen::MatrixXd dr_dp = Eigen::MatrixXd::Zero(36 + n, n);
      for (int a = 0; a < n; ++a) {
        const Matrix6d ds = symmetric_part(g->dS[a]);
        for (int i = 0; i < 6; ++i)
          for (int j = 0; j < 6; ++j) dr_dp(6 * i + j, a) = scale_ * kVoigtWeight[i] * kVoigtWeight[j] * ds(i, j);
        dr_dp(36 + a, a) = proximity_ / range(a);
      }
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(jacobians[0], 36 + n, k) =
          dr_dp * dp_dq_;
    }
    return true;
  }

 private:
  double range(int a) const { return std::max(info_[a].upper - info_[a].lower, 1e-9); }

  Evaluator& evaluator_;
  Matrix6d target_;
  const Parametrization& param_;
  Eigen::MatrixXd dp_dq_;
  std::vector<ParameterInfo> info_;
  double proximity_, scale_ = 1.0;
};

FitIterate iterate_at(const PatternGradient& g, const Matrix6d& target, int iteration) {
  FitIterate it = describe_compliance(g.S);
  it.iteration = iteration;
  const double diff = compliance_frobenius(symmetric_part(g.S) - target);
  it.J = 0.5 * diff * diff;
  it.relative_error = diff / compliance_frobenius(target);
  return it;
}

// Records the accepted iterates (Ceres calls it after every iteration).
class Recorder final : public ceres::IterationCallback {
 public:
  Recorder(Evaluator& evaluator, const Parametrization& param, const std::vector<double>& variables,
           const Matrix6d& target, std::vector<FitIterate>& history, const StageLog& log, int max_iterations,
           double stop_error)
      : evaluator_(evaluator), param_(param), variables_(variables), target_(target), history_(history), log_(log),
        max_iterations_(max_iterations), stop_error_(stop_error) {}

  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    if (summary.iteration > 0 && summary.step_is_successful)
      if (const PatternGradient* g = evaluator_.evaluate(param_.parameters(variables_.data()))) {
        history_.push_back(iterate_at(*g, target_, summary.iteration));
        const FitIterate& it = history_.back();
        if (it.relative_error <= stop_error_) return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
        log_.update(std::min(1.0, summary.iteration / static_cast<double>(max_iterations_)),
                    "iteration " + std::to_string(summary.iteration) + ": E " + std::to_string(it.E) + " MPa, nu " +
                        std::to_string(it.nu) + ", error " + std::to_string(100 * it.relative_error) + " %");
      }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  Evaluator& evaluator_;
  const Parametrization& param_;
  const std::vector<double>& variables_;
  Matrix6d target_;
  std::vector<FitIterate>& history_;
  const StageLog& log_;
  int max_iterations_;
  double stop_error_;
};

}  // namespace

double compliance_frobenius(const Matrix6d& S) {
  double sum = 0;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) sum += std::pow(kVoigtWeight[i] * kVoigtWeight[j] * S(i, j), 2);
  return std::sqrt(sum);
}

FitIterate describe_compliance(const Matrix6d& S) {
  FitIterate it;
  const EngineeringConstants ec = engineering_constants(S);
  it.E = ec.youngs_modulus.mean();
  it.G = ec.shear_modulus.mean();
  double nu = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (i != j) nu += ec.poisson_ratio(i, j) / 6.0;
  it.nu = nu;
  it.anisotropy = cubic_anisotropy(it.E, it.nu, it.G);
  return it;
}

FitTarget FitTarget::isotropic(double youngs_modulus_mpa, double poisson_ratio) {
  FitTarget t;
  t.S = compliance(isotropic_stiffness(youngs_modulus_mpa, poisson_ratio));
  std::ostringstream d;
  d << "E " << youngs_modulus_mpa << " MPa, nu " << poisson_ratio;
  t.description = d.str();
  return t;
}

FitTarget FitTarget::stiffness(const Matrix6d& c, std::string description) {
  if (!((c - c.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * c.cwiseAbs().maxCoeff()))
    throw InputError(description + ": the target stiffness C is not symmetric");
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(symmetric_part(c));
  if (!(eig.eigenvalues().minCoeff() > 0)) throw InputError(description + ": the target stiffness C is not positive definite");
  FitTarget t;
  t.S = symmetric_part(c.inverse());
  t.description = std::move(description);
  return t;
}

FitTarget read_fit_target(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot be read");
  Json j;
  try {
    j = Json::parse(in);
  } catch (const Json::parse_error& e) {
    throw InputError(path + ": not JSON (" + std::string(e.what()) + ")");
  }
  const Json* c = nullptr;
  if (j.is_object() && j.contains("C")) c = &j["C"];
  else if (j.is_object() && j.contains("results") && j["results"].is_object() && j["results"].contains("stats") &&
           j["results"]["stats"].is_object() && j["results"]["stats"].contains("C"))
    c = &j["results"]["stats"]["C"];
  if (!c) throw InputError(path + ": no \"C\" (6 rows of 6 numbers, MPa) at the top or under results.stats");
  Matrix6d m;
  if (!c->is_array() || c->size() != 6) throw InputError(path + ": \"C\" must be 6 rows of 6 numbers");
  for (int i = 0; i < 6; ++i) {
    const Json& row = (*c)[i];
    if (!row.is_array() || row.size() != 6) throw InputError(path + ": \"C\" row " + std::to_string(i) + " must have 6 numbers");
    for (int k = 0; k < 6; ++k) {
      if (!row[k].is_number() || !std::isfinite(row[k].get<double>()))
        throw InputError(path + ": \"C\" row " + std::to_string(i) + " has a non-number");
      m(i, k) = row[k].get<double>();
    }
  }
  return FitTarget::stiffness(m, path);
}

void FitOptions::validate() const {
  if (!(youngs_modulus_mpa > 0) || !std::isfinite(youngs_modulus_mpa))
    throw InputError("--base-E: the base material's Young's modulus must be positive");
  if (!(poisson_ratio > -1 && poisson_ratio < 0.5)) throw InputError("--base-nu: must lie in (-1, 0.5)");
  if (cell_size_mm < 0 || !std::isfinite(cell_size_mm)) throw InputError("--cell-size: must be positive");
  if (!(d_min_mm > 0) || !std::isfinite(d_min_mm)) throw InputError("--d-min: must be positive");
  if (resolution < 0 || resolution % 2 != 0 || resolution > 400)
    throw InputError("--resolution: must be 0 (automatic) or an even number from 2 to 400");
  if (max_iterations < 1 || max_iterations > 1000) throw InputError("--max-iterations: must be in 1..1000");
  if (!(proximity_weight >= 0) || !std::isfinite(proximity_weight)) throw InputError("--proximity: must be >= 0");
  if (!(tolerance > 0)) throw InputError("--tolerance: must be positive");
  if (!(stop_error >= 0) || !std::isfinite(stop_error)) throw InputError("--stop-error: must be >= 0");
}

FitResult fit_pattern(const Pattern& start, const FitTarget& target, const FitOptions& options,
                      const ProgressCallback& progress) {
  options.validate();
  if (!(compliance_frobenius(target.S) > 0) || !target.S.allFinite()) throw InputError("fit: the target is empty");
  const auto t0 = std::chrono::steady_clock::now();
  StageLog log(progress);
  FitResult result;
  {
    auto stage = log.stage("fit");
    Evaluator evaluator(start, options);
    std::vector<double> p = start.parameters();
    std::string why;
    const PatternGradient* first = evaluator.evaluate(p, &why);
    if (!first) throw InputError("the start pattern is not admissible: " + why);
    result.stats.history.push_back(iterate_at(*first, target.S, 0));

    const std::vector<ParameterInfo> info = start.parameter_info();
    Parametrization param;
    param.start = p;
    param.thicknesses = static_cast<int>(start.thickness_mm.size());
    param.offsets = static_cast<int>(p.size()) - param.thicknesses;
    param.moves = param.offsets > 0 ? tie_preserving_moves(start) : Eigen::MatrixXd::Zero(0, 0);
    std::vector<double> q(param.variables(), 0.0);
    for (int t = 0; t < param.thicknesses; ++t) q[param.moves.cols() + t] = p[param.offsets + t];
    ceres::Problem problem;
    problem.AddResidualBlock(new FitCost(evaluator, target.S, param, info, options.proximity_weight), nullptr, q.data());
    // Thickness bounds are Ceres' (steps are projected onto them), at least d_min. So are the
    // bounds of every offset that one variable moves alone (q_j ∈ [(lo − p0)/n, (hi − p0)/n]);
    // an offset that several variables move is checked on p (a step beyond it is rejected).
    const int k = static_cast<int>(param.moves.cols());
    for (int j = 0; j < k; ++j) {
      double lo = -std::numeric_limits<double>::infinity(), hi = -lo;
      for (int i = 0; i < param.offsets; ++i) {
        const double n = param.moves(i, j);
        if (n == 0.0 || (param.moves.row(i).array() != 0.0).count() != 1) continue;
        const double a = (info[i].lower - p[i]) / n, b = (info[i].upper - p[i]) / n;
        lo = std::max(lo, std::min(a, b));
        hi = std::min(hi, std::max(a, b));
      }
      if (std::isfinite(lo)) problem.SetParameterLowerBound(q.data(), j, std::min(lo, 0.0));
      if (std::isfinite(hi)) problem.SetParameterUpperBound(q.data(), j, std::max(hi, 0.0));
    }
    const double scale = evaluator.cell_size() / start.cell_size_mm;
    for (int t = 0; t < param.thicknesses; ++t) {
      const int a = param.offsets + t, v = k + t;
      problem.SetParameterLowerBound(q.data(), v, std::max(info[a].lower, options.d_min_mm / scale));
      problem.SetParameterUpperBound(q.data(), v, info[a].upper);
    }
    ceres::Solver::Options so;
    so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = options.max_iterations;
    so.function_tolerance = 1e-8;
    so.parameter_tolerance = 1e-7;
    so.gradient_tolerance = 1e-14;
    so.num_threads = 1;
    so.logging_type = ceres::SILENT;
    so.update_state_every_iteration = true;
    Recorder recorder(evaluator, param, q, target.S, result.stats.history, log, options.max_iterations,
                      options.stop_error);
    so.callbacks.push_back(&recorder);
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    p = param.parameters(q.data());
    result.stats.free_offsets = static_cast<int>(param.moves.cols());

    const PatternGradient* best = evaluator.evaluate(p, &why);
    if (!best) throw InternalError("fit: Ceres ended at an inadmissible point: " + why);
    result.pattern = start;
    result.pattern.set_parameters(p);
    result.solution = *best;
    result.stats.iterations = static_cast<int>(summary.iterations.size()) - 1;
    result.stats.gradient_evaluations = evaluator.evaluations();
    result.stats.rejected_steps = evaluator.rejected();
    result.stats.rejected_by_reason = evaluator.rejected_by_reason();
    result.stats.termination = summary.message;
    result.stats.resolution = evaluator.resolution();
  }
  result.stats.final = iterate_at(result.solution, target.S, result.stats.iterations);
  result.stats.reached = result.stats.final.relative_error <= options.tolerance;
  result.stats.seconds = seconds_since(t0);
  result.stages = log.times();
  return result;
}

Json FitStats::to_json() const {
  Json j;
  j["iterations"] = iterations;
  Json js = Json::array(), path = Json::array();
  for (const FitIterate& it : history) {
    js.push_back(it.J);
    path.push_back({{"iteration", it.iteration}, {"E", it.E}, {"nu", it.nu}, {"relative_error", it.relative_error}});
  }
  j["J"] = js;
  j["path"] = path;
  j["E"] = final.E;
  j["nu"] = final.nu;
  j["G"] = final.G;
  j["anisotropy"] = final.anisotropy;
  j["relative_error"] = final.relative_error;
  j["reached"] = reached;
  j["termination"] = termination;
  j["seconds"] = seconds;
  j["gradient_evaluations"] = gradient_evaluations;
  j["rejected_steps"] = rejected_steps;
  j["rejected_by_reason"] = Json::object();
  for (const auto& [why, count] : rejected_by_reason) j["rejected_by_reason"][why] = count;
  j["resolution"] = resolution;
  j["free_offset_directions"] = free_offsets;
  return j;
}

std::string FitResult::summary() const {
  const FitIterate& f = stats.final;
  return std::string(stats.reached ? "reached" : "did not reach") + " the target: E " + std::to_string(f.E) +
         " MPa, nu " + std::to_string(f.nu) + ", A " + std::to_string(f.anisotropy) + ", error " +
         std::to_string(100 * f.relative_error) + " % after " + std::to_string(stats.iterations) + " iterations (" +
         std::to_string(stats.gradient_evaluations) + " cells)";
}

}  // namespace fabkit::texture
