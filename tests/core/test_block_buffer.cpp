// The pooled buffers of the streamed passes (core/batch.hpp): zeroed, aligned, and reused by the
// thread that gave them back, so that a pass allocates nothing once warm.
#include <doctest/doctest.h>

#include <cstdint>

#include "core/batch.hpp"

using namespace wsmoe;

TEST_CASE("a BlockBuffer is zeroed and aligned for the kernels") {
  const BlockBuffer buffer(1000);
  CHECK(buffer.size() == 1000);
  CHECK(reinterpret_cast<std::uintptr_t>(buffer.data()) % EIGEN_MAX_ALIGN_BYTES == 0);
  for (std::size_t i = 0; i < buffer.size(); ++i) REQUIRE(buffer[i] == 0.0);
}

TEST_CASE("a BlockBuffer given back is reused by the next one, zeroed again") {
  const double* first = nullptr;
  {
    BlockBuffer buffer(4096);
    for (double& v : buffer) v = 7.0;
    first = buffer.data();
  }
  const BlockBuffer smaller(1024);  // fits in the storage given back: no allocation
  CHECK(smaller.data() == first);
  for (std::size_t i = 0; i < smaller.size(); ++i) REQUIRE(smaller[i] == 0.0);
}

TEST_CASE("BlockBuffers alive at the same time never share storage") {
  { const BlockBuffer warm_a(64), warm_b(64); }  // two in the pool
  BlockBuffer a(64), b(64);
  CHECK(a.data() != b.data());
  a[0] = 1.0;
  CHECK(b[0] == 0.0);
}
