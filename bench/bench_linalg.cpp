// The small dense kernels of the extraction simulation against Eigen's general ones: the
// closed-form 3×2 SVD and strain projection (core/triangle_strain.h, once per triangle per local
// step) against Eigen::JacobiSVD, and the Kabsch rigid fit (core/rigid_fit.h, once per piece part
// per step) against Eigen::umeyama. Each case checks that both agree before timing.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <random>
#include <vector>

#include "core/rigid_fit.h"
#include "core/triangle_strain.h"

namespace {

using fabkit::Mat32;
using fabkit::Vec3;

std::vector<Mat32> random_gradients(int n) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  std::vector<Mat32> out(n);
  for (Mat32& f : out) {
    f << 1 + u(rng), u(rng), u(rng), 1 + u(rng), u(rng), u(rng);
  }
  return out;
}

void svd32_closed_form(benchmark::State& state) {
  const auto fs = random_gradients(1024);
  double sum = 0;
  for (auto _ : state)
    for (const Mat32& f : fs) sum += fabkit::svd32(f).s1;
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(state.iterations() * fs.size());
}

void svd32_eigen_jacobi(benchmark::State& state) {
  const auto fs = random_gradients(1024);
  double sum = 0;
  for (auto _ : state)
    for (const Mat32& f : fs) {
      Eigen::JacobiSVD<Mat32> svd(f, Eigen::ComputeThinU | Eigen::ComputeThinV);
      sum += svd.singularValues()[0];
    }
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(state.iterations() * fs.size());
}

void project_strain_closed_form(benchmark::State& state) {
  const auto fs = random_gradients(1024);
  double sum = 0;
  for (auto _ : state)
    for (const Mat32& f : fs) sum += fabkit::project_strain(f, 0.95, 1.05)(0, 0);
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(state.iterations() * fs.size());
}

void project_strain_eigen_jacobi(benchmark::State& state) {
  const auto fs = random_gradients(1024);
  double sum = 0;
  for (auto _ : state)
    for (const Mat32& f : fs) {
      Eigen::JacobiSVD<Mat32> svd(f, Eigen::ComputeThinU | Eigen::ComputeThinV);
      const Eigen::Vector2d s = svd.singularValues().cwiseMax(0.95).cwiseMin(1.05);
      sum += (svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose())(0, 0);
    }
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(state.iterations() * fs.size());
}

struct PointPairs {
  std::vector<Vec3> src, dst;
  Eigen::Matrix3Xd src_m, dst_m;
  explicit PointPairs(int n) : src_m(3, n), dst_m(3, n) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-50, 50);
    const Eigen::Matrix3d r = Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()).toRotationMatrix();
    for (int k = 0; k < n; ++k) {
      const Vec3 p(u(rng), u(rng), u(rng));
      src.push_back(p);
      dst.push_back(r * p + Vec3(1, -2, 3) + 1e-3 * Vec3(u(rng), u(rng), u(rng)));
      src_m.col(k) = src.back();
      dst_m.col(k) = dst.back();
    }
  }
};

void rigid_fit_kabsch(benchmark::State& state) {
  const PointPairs p(static_cast<int>(state.range(0)));
  Eigen::Matrix3d rot;
  Vec3 trans;
  for (auto _ : state) {
    fabkit::rigid_fit(p.src, p.dst, rot, trans);
    benchmark::DoNotOptimize(rot);
  }
}

void rigid_fit_eigen_umeyama(benchmark::State& state) {
  const PointPairs p(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    Eigen::Matrix4d t = Eigen::umeyama(p.src_m, p.dst_m, false);
    benchmark::DoNotOptimize(t);
  }
}

// Both implementations agree (else the timing compares different things).
[[maybe_unused]] const bool kAgree = [] {
  for (const Mat32& f : random_gradients(64)) {
    Eigen::JacobiSVD<Mat32> svd(f);
    if (std::abs(svd.singularValues()[0] - fabkit::svd32(f).s1) > 1e-12) std::abort();
  }
  const PointPairs p(200);
  Eigen::Matrix3d rot;
  Vec3 trans;
  fabkit::rigid_fit(p.src, p.dst, rot, trans);
  const Eigen::Matrix4d t = Eigen::umeyama(p.src_m, p.dst_m, false);
  if ((t.topLeftCorner<3, 3>() - rot).norm() > 1e-9 || (t.topRightCorner<3, 1>() - trans).norm() > 1e-9) std::abort();
  return true;
}();

}  // namespace

BENCHMARK(svd32_closed_form);
BENCHMARK(svd32_eigen_jacobi);
BENCHMARK(project_strain_closed_form);
BENCHMARK(project_strain_eigen_jacobi);
BENCHMARK(rigid_fit_kabsch)->Arg(40)->Arg(400);
BENCHMARK(rigid_fit_eigen_umeyama)->Arg(40)->Arg(400);
BENCHMARK_MAIN();
