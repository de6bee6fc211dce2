// flushed_exp (core/log_space.hpp): exp vectorised, exactly 0 below the smallest normal double, NaN
// kept, in place or not, the same values wherever the input lies in memory.
#include <doctest/doctest.h>

#include <cfloat>
#include <cmath>
#include <limits>
#include <vector>

#include "core/log_space.hpp"
#include "core/rng.hpp"

using namespace wsmoe;

TEST_CASE("flushed_exp: special values, the underflow boundary, and values either side of it") {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> v{0.0,  1.0,  -1.0, 700.0, -inf, inf, nan, kLogSmallestNormal,
                              std::nextafter(kLogSmallestNormal, -inf), -745.0, -1e6, 709.0};
  std::vector<double> out(v.size());
  flushed_exp(v.data(), out.data(), static_cast<Eigen::Index>(v.size()));
  CHECK(out[0] == 1.0);
  CHECK(out[1] == doctest::Approx(std::exp(1.0)).epsilon(1e-15));
  CHECK(out[2] == doctest::Approx(std::exp(-1.0)).epsilon(1e-15));
  CHECK(out[3] == doctest::Approx(std::exp(700.0)).epsilon(1e-14));
  CHECK(out[4] == 0.0);
  CHECK(out[5] == inf);
  CHECK(std::isnan(out[6]));
  CHECK(out[7] >= DBL_MIN * (1 - 1e-14));  // log DBL_MIN itself: DBL_MIN, a normal double
  CHECK(out[8] == 0.0);                    // just below: 0, not a denormal
  CHECK(out[9] == 0.0);
  CHECK(out[10] == 0.0);
  CHECK(out[11] == doctest::Approx(std::exp(709.0)).epsilon(1e-14));
}

TEST_CASE("flushed_exp: every length (vector body and scalar tail), in place, relative 1e-15 of std::exp") {
  Rng rng(3);
  for (const Eigen::Index n : {1, 7, 8, 9, 63, 64, 65, 200}) {
    CAPTURE(n);
    std::vector<double> v(static_cast<std::size_t>(n));
    for (double& x : v) x = rng.uniform(-800.0, 20.0);
    std::vector<double> out(v.size());
    flushed_exp(v.data(), out.data(), n);
    std::vector<double> in_place = v;
    flushed_exp(in_place.data(), in_place.data(), n);
    for (std::size_t i = 0; i < v.size(); ++i) {
      CHECK(in_place[i] == out[i]);
      if (v[i] < kLogSmallestNormal)
        CHECK(out[i] == 0.0);
      else
        CHECK(out[i] == doctest::Approx(std::exp(v[i])).epsilon(1e-15).scale(0.0));
    }
  }
}

TEST_CASE("flushed_exp: the same bits whatever the input's alignment") {
  Rng rng(4);
  std::vector<double> storage(1 + 100);
  for (double& x : storage) x = rng.uniform(-50.0, 5.0);
  std::vector<double> aligned_copy(storage.begin() + 1, storage.end());  // the same 100 values elsewhere
  std::vector<double> a(100), b(100);
  flushed_exp(storage.data() + 1, a.data(), 100);  // off by one double from the allocator's alignment
  flushed_exp(aligned_copy.data(), b.data(), 100);
  CHECK(a == b);
}
