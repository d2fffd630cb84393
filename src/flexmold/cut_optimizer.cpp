// Greedy bottom-up cut removal of thesis §4.2.1 with its two lazy heap updates (mailboxing, early
// abort). See cut_optimizer.h for the algorithm; this file keeps the bookkeeping:
//   - pieces are unions of initial patches (a removal only merges), kept in a union-find over the
//     patch ids, each root holding its sorted face list and the result of its last simulation;
//   - one heap entry per kept polyline, keyed by (score, polyline id) in a std::set, in one of the
//     states below; an entry's score is exact only when it is kExact;
//   - rounds: the entries at the top that need a simulation (up to options.batch, stopping at the
//     first exact one) are simulated together on the worker threads and put back.
#include "flexmold/cut_optimizer.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <iterator>
#include <limits>
#include <numeric>
#include <set>
#include <thread>
#include <tuple>
#include <utility>

#include "core/error.h"
#include "core/union_find.h"
#include "core/sparse.h"

namespace fabkit::flexmold {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Below this many exact scores in the heap its quantile says little (30 % of 6 scores is the 2nd
// best), and a low threshold would abort nearly every simulation only to run it again in full:
// until then (the first round of all candidates, and the end, when few are left) simulations are
// only aborted above max_stretch, where the exact value is not needed.
constexpr int kMinScoresForAbort = 10;
constexpr int kSubdivisionRounds = 3;  // a failing patch is split into 2, then 3, then 4 parts

// Runs task(i), i in [0, n), on up to `threads` threads (this one included). Each task writes only
// its own slot, so the outcome does not depend on the schedule; the exception of the lowest failing
// i is rethrown.
template <typename Task>
void run_parallel(int n, int threads, const Task& task) {
  std::atomic<int> next{0};
  std::vector<std::exception_ptr> errors(n);
  const auto work = [&] {
    for (int i; (i = next.fetch_add(1)) < n;) {
      try {
        task(i);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < std::min(threads, n); ++k) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

// One piece to simulate: its faces (ascending) and its slits (vertex pairs of the kept polylines
// with the piece on both sides).
struct PieceSpec {
  std::vector<int> faces;
  std::vector<std::array<int, 2>> slits;
  bool has_border = true;  // false: a closed piece, which no force can take off
  double abort = kInf;
};

struct Evaluation {
  bool simulated = false;
  bool failed = false;  // closed (no border, or slits that open nothing) or stuck
  ExtractionStatus status = ExtractionStatus::kStuck;
  double max_stretch = kInf;
  std::vector<double> face_max;  // per spec face
  int steps = 0;
  double vertex_steps = 0.0;  // steps × piece vertices (the cost measure)
  double seconds = 0.0;
};

// `closed_is_failure`: an InputError of the simulator means a piece without a border (the options
// were validated by earlier simulations); only the greedy loop may rely on that.
Evaluation evaluate(const CastObject& object, const PieceSpec& spec, const ShellSimOptions& sim_options,
                    bool closed_is_failure) {
  Evaluation ev;
  if (!spec.has_border) {
    ev.failed = true;
    return ev;
  }
  ShellSimOptions opt = sim_options;
  opt.abort_stretch = spec.abort;
  opt.record_every = 0;
  ExtractionResult r;
  try {
    r = simulate_extraction(object, spec.faces, opt, spec.slits);
  } catch (const InputError&) {
    if (!closed_is_failure) throw;
    ev.failed = true;
    return ev;
  }
  ev.simulated = true;
  ev.status = r.status;
  ev.steps = r.steps;
  ev.vertex_steps = static_cast<double>(r.steps) * static_cast<double>(r.final_positions.size());
  ev.seconds = r.seconds;
  ev.failed = r.status == ExtractionStatus::kStuck;
  ev.max_stretch = ev.failed ? kInf : r.max_stretch;
  ev.face_max = std::move(r.face_max_stretch);
  return ev;
}

void check_options(const CutOptimizerOptions& o) {
  if (!(o.max_stretch > 1.0) || !std::isfinite(o.max_stretch))
    throw InputError("optimize_cuts: max_stretch must be a finite number > 1");
  if (o.threads < 1) throw InputError("optimize_cuts: threads must be >= 1");
  if (o.batch < 1) throw InputError("optimize_cuts: batch must be >= 1");
  if (!(o.abort_percentile >= 0.0 && o.abort_percentile <= 1.0))
    throw InputError("optimize_cuts: abort_percentile must be in [0, 1]");
  if (o.max_removals < -1) throw InputError("optimize_cuts: max_removals must be >= -1");
  if (!(o.segment_length_mm >= 0.0 && std::isfinite(o.segment_length_mm)))
    throw InputError("optimize_cuts: segment_length_mm must be a finite number >= 0");
  if (o.refine_rounds < 0) throw InputError("optimize_cuts: refine_rounds must be >= 0");
}

class Optimizer {
 public:
  Optimizer(const CastObject& object, const Mesh& mesh, const Topology& topology, const CutOptimizerOptions& o)
      : object_(object), mesh_(mesh), topology_(topology), opt_(o) {}

  CutOptimizerResult run(const PatchLayout& initial);

 private:
  void account(const Evaluation& ev) {
    if (!ev.simulated) return;
    result_.simulations_stuck += ev.status == ExtractionStatus::kStuck;
    result_.simulation_steps += ev.steps;
    result_.simulation_vertex_steps += ev.vertex_steps;
    result_.simulation_seconds += ev.seconds;
  }

 public:

 private:
  enum class State {
    kUnevaluated,  // never simulated: key −∞, so all are simulated before the first removal
    kExact,        // simulated in full for the current pieces
    kLowerBound,   // aborted early: key = the stretch reached
    kStale,        // a piece it touches changed since (mailboxing): key = the old score
    kInfeasible,   // stuck, closed, or above max_stretch: key > max_stretch, never removed
  };
  struct Entry {
    State state = State::kUnevaluated;
    double key = -kInf;
    std::vector<double> face_max;  // kExact: per face of the merged piece
    int why = 0;                   // kInfeasible: 1 closed piece, 2 stuck, 3 above max_stretch
  };

  void check_initial_patches(const PatchLayout& initial);
  void greedy();
  bool refine(double max_length);
  int piece_count();
  void finish();
  std::vector<std::vector<int>> faces_of_patches() const;
  bool patch_has_border(const std::vector<int>& faces, int patch) const;
  PieceSpec merged_piece(int polyline);
  double abort_threshold();
  bool simulate_round();  // false: nothing left to simulate
  void accept(int polyline);
  double layout_max_stretch();
  void progress(double fraction, const std::string& what) const {
    if (opt_.on_progress) opt_.on_progress(fraction, what);
  }

  const CastObject& object_;
  const Mesh& mesh_;
  const Topology& topology_;
  const CutOptimizerOptions& opt_;
  CutOptimizerResult result_;

  // Pieces: union-find over the patch ids; per root its faces, stretch and per-face stretch.
  UnionFind pieces_{0};
  std::vector<std::vector<int>> piece_faces_;
  std::vector<double> piece_stretch_;
  std::vector<std::vector<double>> piece_face_max_;

  std::vector<Entry> entries_;                // per polyline
  std::set<std::pair<double, int>> heap_;     // (key, polyline) of the kept polylines
  double threshold_ = 1.0;                    // the dynamic abort threshold, never lowered
  int last_removed_ = -1;                     // the polyline of the last removal
  Vec3 midpoint(int polyline) const {
    const std::vector<int>& v = result_.cuts.polylines[polyline].vertices;
    return mesh_.positions[v[v.size() / 2]];
  }
};

std::vector<std::vector<int>> Optimizer::faces_of_patches() const {
  std::vector<std::vector<int>> faces(result_.patches.patches);
  for (int f = 0; f < mesh_.num_faces(); ++f) faces[result_.patches.face_patch[f]].push_back(f);
  return faces;
}

bool Optimizer::patch_has_border(const std::vector<int>& faces, int patch) const {
  for (int f : faces)
    for (int k = 0; k < 3; ++k) {
      const int g = topology_.neighbor(f, k);
      if (g < 0 || result_.patches.face_patch[g] != patch) return true;
    }
  return false;
}

// Thesis §4.2.1 "Initial Patch Decomposition": every patch must be extractable on its own; one
// that is not is split (subdivide_patch) and its parts are checked again. Simulated in full (no
// abort), so initial_worst_stretch is exact.
void Optimizer::check_initial_patches(const PatchLayout& initial) {
  PatchLayout& layout = result_.patches;
  layout = initial;
  std::vector<double> stretch(layout.patches, kInf);
  std::vector<std::vector<double>> face_max(layout.patches);
  std::vector<char> ok(layout.patches, 0);
  std::vector<int> pending(layout.patches);
  std::iota(pending.begin(), pending.end(), 0);
  for (int round = 0;; ++round) {
    progress(0.0, "checking " + std::to_string(pending.size()) + " initial patches");
    const std::vector<std::vector<int>> faces = faces_of_patches();
    std::vector<PieceSpec> specs(pending.size());
    for (std::size_t i = 0; i < pending.size(); ++i) {
      specs[i].faces = faces[pending[i]];
      specs[i].has_border = patch_has_border(specs[i].faces, pending[i]);
    }
    std::vector<Evaluation> evs(pending.size());
    run_parallel(static_cast<int>(pending.size()), opt_.threads,
                 [&](int i) { evs[i] = evaluate(object_, specs[i], opt_.sim, false); });
    std::vector<int> failing;
    for (std::size_t i = 0; i < pending.size(); ++i) {
      const int p = pending[i];
      result_.simulations += evs[i].simulated;
      account(evs[i]);
      stretch[p] = evs[i].max_stretch;
      face_max[p] = std::move(evs[i].face_max);
      ok[p] = !evs[i].failed && evs[i].max_stretch <= opt_.max_stretch;
      if (!ok[p]) failing.push_back(p);
    }
    if (failing.empty() || round == kSubdivisionRounds) break;
    pending.clear();
    for (int p : failing) {
      const int size = static_cast<int>(faces[p].size());
      if (size < 2) continue;  // a single face cannot be split; it stays infeasible
      VoronoiOptions vo;
      vo.patches = std::min(round + 2, size);
      const int before = layout.patches;
      layout = subdivide_patch(mesh_, layout, p, vo);
      result_.subdivided.push_back(p);
      pending.push_back(p);
      for (int q = before; q < layout.patches; ++q) pending.push_back(q);
    }
    if (pending.empty()) break;
    std::sort(pending.begin(), pending.end());
    stretch.resize(layout.patches, kInf);
    face_max.resize(layout.patches);
    ok.resize(layout.patches, 0);
  }
  result_.initial_worst_stretch = *std::max_element(stretch.begin(), stretch.end());
  result_.initial_feasible = std::all_of(ok.begin(), ok.end(), [](char c) { return c != 0; });
  // The initial pieces are the patches.
  pieces_ = UnionFind(layout.patches);
  piece_faces_ = faces_of_patches();
  piece_stretch_ = std::move(stretch);
  piece_face_max_ = std::move(face_max);
}

// The piece that removing `polyline` leaves: the union of the pieces on its two sides, cut open
// along the other kept polylines with both sides in it (its slits).
PieceSpec Optimizer::merged_piece(int polyline) {
  UnionFind& uf = pieces_;
  const CutLayout& cuts = result_.cuts;
  const int a = uf.find(cuts.polylines[polyline].patches[0]), b = uf.find(cuts.polylines[polyline].patches[1]);
  PieceSpec spec;
  if (a == b) {
    spec.faces = piece_faces_[a];
  } else {
    std::merge(piece_faces_[a].begin(), piece_faces_[a].end(), piece_faces_[b].begin(), piece_faces_[b].end(),
               std::back_inserter(spec.faces));
  }
  spec.has_border = false;
  for (int q = 0; q < static_cast<int>(cuts.polylines.size()); ++q) {
    if (q == polyline || !result_.kept[q]) continue;
    const int qa = uf.find(cuts.polylines[q].patches[0]), qb = uf.find(cuts.polylines[q].patches[1]);
    const bool in_a = qa == a || qa == b, in_b = qb == a || qb == b;
    if (in_a || in_b) spec.has_border = true;  // a seam of the piece, or a slit in it
    if (!(in_a && in_b)) continue;
    for (int e : cuts.polylines[q].edges) spec.slits.push_back(topology_.edges[e]);
  }
  return spec;
}

// Thesis "Early abort of evaluation": the abort_percentile quantile of the exact scores in the
// heap, raised during the run but never lowered ("dynamically increased"), and never above
// max_stretch (beyond it the exact value is not needed: the candidate is infeasible either way).
// Until the heap holds kMinScoresForAbort exact scores, max_stretch. Only exact scores count: the
// keys of stale entries are the smaller scores of smaller pieces, and with them in (measured on
// the hand, 40 patches) the threshold sat so low that 61 % of the simulations were aborted and
// most were run again in full — twice the simulation time of no early abort at all.
double Optimizer::abort_threshold() {
  std::vector<double> scores;
  for (const auto& [key, id] : heap_)
    if (entries_[id].state == State::kExact) scores.push_back(key);
  if (static_cast<int>(scores.size()) < kMinScoresForAbort) return opt_.max_stretch;
  const std::size_t k = static_cast<std::size_t>(std::floor(opt_.abort_percentile * (scores.size() - 1)));
  std::nth_element(scores.begin(), scores.begin() + k, scores.end());
  threshold_ = std::max(threshold_, scores[k]);
  return std::min(threshold_, opt_.max_stretch);
}

// One round: the entries nearest the top of the heap that need a simulation (unevaluated, stale
// or aborted), up to `batch`, stopping at the first exact one (which may then be the best).
// Entries known infeasible for the current pieces are passed over; a stale one is simulated
// again whatever its old score ("when we extract one of these outdated entries from the heap, we
// re-evaluate it"): a removal can make it feasible, e.g. when it turns a seam of its piece into a
// slit. An entry aborted before is simulated without early abort (up to max_stretch: beyond it the
// value does not matter); the others with the dynamic threshold. Returns false when no entry needs
// a simulation.
bool Optimizer::simulate_round() {
  const double threshold = abort_threshold();
  std::vector<int> batch;
  auto it = heap_.begin();
  for (; it != heap_.end() && static_cast<int>(batch.size()) < opt_.batch; ++it) {
    const Entry& e = entries_[it->second];
    if (e.state == State::kExact || e.key > opt_.max_stretch) break;
    if (e.state != State::kInfeasible) batch.push_back(it->second);
  }
  if (batch.empty()) {
    // Only candidates that were infeasible before their piece changed are left. A removal
    // mostly changes the stretch near it (a segment next to a removed one now ends in a slit),
    // so the nearest to the last removal are simulated first, not the smallest old scores: on
    // ChineseDragon-10kv after the refinements these re-evaluations were 1710 of 2086 simulations.
    std::vector<std::tuple<double, double, int>> stale;  // (distance to the last removal, key, id)
    for (; it != heap_.end(); ++it)
      if (entries_[it->second].state == State::kStale)
        stale.emplace_back(last_removed_ < 0 ? 0.0 : (midpoint(it->second) - midpoint(last_removed_)).norm(),
                           it->first, it->second);
    const std::size_t take = std::min<std::size_t>(stale.size(), opt_.batch);
    std::partial_sort(stale.begin(), stale.begin() + take, stale.end());
    for (std::size_t i = 0; i < take; ++i) batch.push_back(std::get<2>(stale[i]));
  }
  if (batch.empty()) return false;
  std::vector<PieceSpec> specs(batch.size());
  for (std::size_t i = 0; i < batch.size(); ++i) {
    specs[i] = merged_piece(batch[i]);
    specs[i].abort = entries_[batch[i]].state == State::kLowerBound ? opt_.max_stretch : threshold;
  }
  std::vector<Evaluation> evs(batch.size());
  run_parallel(static_cast<int>(batch.size()), opt_.threads,
               [&](int i) { evs[i] = evaluate(object_, specs[i], opt_.sim, true); });
  for (std::size_t i = 0; i < batch.size(); ++i) {
    Entry& e = entries_[batch[i]];
    Evaluation& ev = evs[i];
    heap_.erase({e.key, batch[i]});
    result_.simulations += ev.simulated;
    account(ev);
    e.face_max.clear();
    if (ev.failed) {
      e.state = State::kInfeasible;
      e.key = kInf;
      e.why = ev.simulated ? 2 : 1;
    } else if (ev.status == ExtractionStatus::kAborted) {
      ++result_.simulations_aborted;
      e.key = ev.max_stretch;  // a lower bound of the full simulation's score
      e.state = e.key > opt_.max_stretch ? State::kInfeasible : State::kLowerBound;
      e.why = 3;
    } else {
      e.state = State::kExact;
      e.key = ev.max_stretch;
      e.face_max = std::move(ev.face_max);
    }
    heap_.insert({e.key, batch[i]});
  }
  return true;
}

// Removes the polyline: merges the pieces on its sides (or closes the slit), and marks the entries
// touching the new piece stale (thesis "Mailboxing").
void Optimizer::accept(int polyline) {
  const CutLayout& cuts = result_.cuts;
  Entry& e = entries_[polyline];
  const int a = pieces_.find(cuts.polylines[polyline].patches[0]);
  const int b = pieces_.find(cuts.polylines[polyline].patches[1]);
  std::vector<int> faces;
  if (a == b) {
    faces = std::move(piece_faces_[a]);
  } else {
    std::merge(piece_faces_[a].begin(), piece_faces_[a].end(), piece_faces_[b].begin(), piece_faces_[b].end(),
               std::back_inserter(faces));
    piece_faces_[a].clear();
    piece_faces_[b].clear();
    piece_face_max_[a].clear();
    piece_face_max_[b].clear();
  }
  const int c = pieces_.unite(a, b);
  FABKIT_ASSERT(e.face_max.size() == faces.size(), "a fresh entry simulated another piece");
  piece_faces_[c] = std::move(faces);
  piece_stretch_[c] = e.key;
  piece_face_max_[c] = std::move(e.face_max);
  heap_.erase({e.key, polyline});
  result_.kept[polyline] = 0;
  last_removed_ = polyline;
  ++result_.removals;
  for (int q = 0; q < static_cast<int>(cuts.polylines.size()); ++q) {
    if (!result_.kept[q]) continue;
    Entry& eq = entries_[q];
    if (eq.state == State::kUnevaluated) continue;
    if (pieces_.find(cuts.polylines[q].patches[0]) == c || pieces_.find(cuts.polylines[q].patches[1]) == c) {
      eq.state = State::kStale;
      eq.face_max.clear();
    }
  }
  result_.history.push_back(
      {static_cast<double>(result_.removals), cut_length(cuts, result_.kept), layout_max_stretch()});
}

double Optimizer::layout_max_stretch() {
  double worst = 1.0;
  for (int p = 0; p < result_.patches.patches; ++p)
    if (pieces_.find(p) == p) worst = std::max(worst, piece_stretch_[p]);
  return worst;
}

// Thesis "Greedy Optimization": remove the best polyline while its score is ≤ max_stretch.
// Runs on the entries and heap as they are: all unevaluated at the start, partly after refine().
void Optimizer::greedy() {
  const int polylines = static_cast<int>(result_.cuts.polylines.size());
  while (!heap_.empty() && (opt_.max_removals < 0 || result_.removals < opt_.max_removals)) {
    const int id = heap_.begin()->second;
    if (entries_[id].state == State::kExact) {
      accept(id);
      progress(0.05 + 0.95 * result_.removals / std::max(1, polylines),
               "removed " + std::to_string(result_.removals) + " of " + std::to_string(polylines) +
                   " cuts, max stretch " + std::to_string(result_.history.back()[2]));
    } else if (!simulate_round()) {
      break;  // every removal left is known infeasible for the current pieces
    }
  }
}

int Optimizer::piece_count() {
  int count = 0;
  for (int p = 0; p < result_.patches.patches; ++p) count += pieces_.find(p) == p;
  return count;
}

// Splits the kept polylines longer than max_length (split_polylines). A polyline left whole keeps
// its entry (its piece and slits are unchanged); the segments start unevaluated. False if nothing
// was split. All kept polylines, not only those between two different pieces: splitting only
// those (tried, 2026-12-17) left ChineseDragon-10kv in 2 pieces instead of 1, since removing part
// of a cut inside a piece can relax it enough for a later join.
bool Optimizer::refine(double max_length) {
  std::vector<int> origin;
  CutLayout split = split_polylines(mesh_, result_.cuts, result_.kept, max_length, origin);
  if (split.polylines.size() == result_.cuts.polylines.size()) return false;
  std::vector<int> parts(result_.cuts.polylines.size(), 0);
  for (int o : origin) ++parts[o];
  std::vector<char> kept(origin.size());
  std::vector<Entry> entries(origin.size());
  heap_.clear();
  for (std::size_t j = 0; j < origin.size(); ++j) {
    kept[j] = result_.kept[origin[j]];
    if (parts[origin[j]] == 1) entries[j] = std::move(entries_[origin[j]]);
    if (kept[j]) heap_.insert({entries[j].key, static_cast<int>(j)});
  }
  result_.cuts = std::move(split);
  result_.kept = std::move(kept);
  last_removed_ = -1;
  entries_ = std::move(entries);
  ++result_.refinements;
  return true;
}

void Optimizer::finish() {
  result_.pieces = pieces_from_cuts(topology_, result_.cuts, result_.kept);
  for (std::size_t q = 0; q < entries_.size(); ++q) {
    if (!result_.kept[q] || entries_[q].state != State::kInfeasible) continue;
    const int why = entries_[q].why;
    (why == 1 ? result_.kept_closed : why == 2 ? result_.kept_stuck : result_.kept_over_stretch)++;
  }
  result_.face_max_stretch.assign(mesh_.num_faces(), 1.0);
  result_.max_stretch = layout_max_stretch();
  for (int p = 0; p < result_.patches.patches; ++p) {
    if (pieces_.find(p) != p) continue;
    const std::vector<int>& faces = piece_faces_[p];
    const std::vector<double>& fm = piece_face_max_[p];
    for (std::size_t i = 0; i < faces.size() && i < fm.size(); ++i) result_.face_max_stretch[faces[i]] = fm[i];
  }
}

CutOptimizerResult Optimizer::run(const PatchLayout& initial) {
  check_initial_patches(initial);
  result_.cuts = border_polylines(mesh_, topology_, result_.patches);
  result_.kept.assign(result_.cuts.polylines.size(), 1);
  result_.history.push_back({0.0, cut_length(result_.cuts, result_.kept), result_.initial_worst_stretch});
  if (result_.initial_feasible) {
    entries_.assign(result_.cuts.polylines.size(), Entry{});
    for (int i = 0; i < static_cast<int>(entries_.size()); ++i) heap_.insert({-kInf, i});
    greedy();
    double length = opt_.segment_length_mm;
    // Every round runs while pieces remain, even after one that joined none: on the 12-patch test
    // cube the 20 mm segments join nothing and the 10 mm ones give one piece.
    for (int round = 0; round < opt_.refine_rounds && length > 0.0 && piece_count() > 1; ++round, length /= 2) {
      if (!refine(length)) continue;
      progress(0.05, "more than one piece: cuts split into segments of " +
                         std::to_string(static_cast<int>(std::lround(length))) + " mm");
      greedy();
    }
  }
  finish();
  progress(1.0, "done");
  return std::move(result_);
}

}  // namespace

CutOptimizerResult optimize_cuts(const CastObject& object, const Mesh& mesh, const Topology& topology,
                                 const PatchLayout& initial, const CutOptimizerOptions& options) {
  check_options(options);
  if (object.mesh().num_faces() != mesh.num_faces() || object.mesh().num_vertices() != mesh.num_vertices())
    throw InputError("optimize_cuts: the cast object was built on another mesh");
  if (static_cast<int>(topology.face_edges.size()) != mesh.num_faces())
    throw InputError("optimize_cuts: the topology was built on another mesh");
  if (static_cast<int>(initial.face_patch.size()) != mesh.num_faces() || initial.patches < 1)
    throw InputError("optimize_cuts: the initial layout does not match the mesh");
  const std::vector<int> components = patch_components(topology, initial);
  for (int p = 0; p < initial.patches; ++p)
    if (components[p] != 1)
      throw InputError("optimize_cuts: initial patch " + std::to_string(p) + " has " +
                       std::to_string(components[p]) + " edge-connected parts, expected 1 (see make_patches_connected)");
  const ScopedBlasThreads single_blas(1);  // the parallelism is over simulations
  return Optimizer(object, mesh, topology, options).run(initial);
}

}  // namespace fabkit::flexmold
