// The ABI headers compile as C++17 with the same layout as C11 (abi_layout.c prints the C side;
// these assertions pin a few sizes on the C++ side so a C/C++ mismatch cannot go unnoticed).
#include <cstddef>

#include "hsdpm/abi/hsdpm_abi.h"
#include "hsdpm/abi/hsdpm_collision.h"
#include "hsdpm/abi/hsdpm_drag.h"
#include "hsdpm/abi/hsdpm_gas_solver.h"
#include "hsdpm/abi/hsdpm_size_distribution.h"

static_assert(sizeof(hsdpm_header) == 16, "header");
static_assert(sizeof(hsdpm_model) == 88, "model descriptor, as in docs/abi/hsdpm_abi_v1.txt");
static_assert(sizeof(hsdpm_drag_batch) == 80, "drag batch, as in docs/abi/hsdpm_abi_v1.txt");
static_assert(offsetof(hsdpm_model, ops) == 80, "model.ops, as in docs/abi/hsdpm_abi_v1.txt");
