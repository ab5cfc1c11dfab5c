#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <memory>

#include "app/commands.hpp"

namespace runout::app {

double measure_triad_gbs(int threads) {
  const std::size_t n = std::size_t(1) << 25;  // 3 x 256 MiB
  auto* a = static_cast<double*>(std::aligned_alloc(64, n * sizeof(double)));
  auto* b = static_cast<double*>(std::aligned_alloc(64, n * sizeof(double)));
  auto* c = static_cast<double*>(std::aligned_alloc(64, n * sizeof(double)));
  const std::int64_t len = static_cast<std::int64_t>(n);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::int64_t i = 0; i < len; ++i) {
    a[i] = 0.0;
    b[i] = 1.0;
    c[i] = 2.0;
  }
  double best = 1e30;
  for (int rep = 0; rep < 6; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    const double s = 3.0 + rep;
#pragma omp parallel for schedule(static) num_threads(threads)
    for (std::int64_t i = 0; i < len; ++i) a[i] = b[i] + s * c[i];
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  volatile double sink = a[n / 2];
  (void)sink;
  std::free(a);
  std::free(b);
  std::free(c);
  return 24.0 * double(n) / best / 1e9;
}

double measure_update_gbs(int threads) {
  const std::size_t n = std::size_t(1) << 26;  // 512 MiB
  auto* a = static_cast<double*>(std::aligned_alloc(64, n * sizeof(double)));
  const std::int64_t len = static_cast<std::int64_t>(n);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::int64_t i = 0; i < len; ++i) a[i] = 1.0;
  double best = 1e30;
  for (int rep = 0; rep < 6; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    const double s = 1.0 + 1e-9 * rep;
#pragma omp parallel for schedule(static) num_threads(threads)
    for (std::int64_t i = 0; i < len; ++i) a[i] *= s;
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  volatile double sink = a[n / 2];
  (void)sink;
  std::free(a);
  return 16.0 * double(n) / best / 1e9;
}

}  // namespace runout::app
