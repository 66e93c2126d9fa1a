// hsdpm/coupling/packed.hpp - N doubles on an N x 8-byte boundary, the storage of the coupling's
// side-by-side sums and stencil packs: one vector load or read-modify-write reaches all of them
// (core/src/coupling/packed_lanes.hpp has the loads and stores).
#pragma once

#include <cstddef>

namespace hsdpm::coupling {

template <size_t N>
struct alignas(8 * N) PackedDoubles {
  double v[N];
};

}  // namespace hsdpm::coupling
