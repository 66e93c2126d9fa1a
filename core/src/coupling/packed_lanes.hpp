// packed_lanes.hpp - GCC vector types over PackedDoubles (hsdpm/coupling/packed.hpp): a pack read
// or written as one register (two on SSE2 for four lanes). Private to the coupling sources.
#pragma once

#include <cstring>

#include "hsdpm/coupling/packed.hpp"

namespace hsdpm::coupling {

typedef double Lanes2 __attribute__((vector_size(16)));
typedef double Lanes4 __attribute__((vector_size(32)));

[[gnu::always_inline]] inline Lanes2 load(const PackedDoubles<2>& p) {
  Lanes2 v;
  std::memcpy(&v, p.v, sizeof v);
  return v;
}
[[gnu::always_inline]] inline Lanes4 load(const PackedDoubles<4>& p) {
  Lanes4 v;
  std::memcpy(&v, p.v, sizeof v);
  return v;
}
[[gnu::always_inline]] inline void store(PackedDoubles<2>& p, Lanes2 v) { std::memcpy(p.v, &v, sizeof v); }
[[gnu::always_inline]] inline void store(PackedDoubles<4>& p, Lanes4 v) { std::memcpy(p.v, &v, sizeof v); }

}  // namespace hsdpm::coupling
