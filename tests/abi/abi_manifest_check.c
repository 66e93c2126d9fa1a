/* C11 static assertions on the size and offset of every field of every ABI struct, generated from
 * the committed manifest docs/abi/hsdpm_abi_v1.txt (see tests/abi/CMakeLists.txt): compiling this
 * file fails as soon as a change moves or resizes a field of ABI 1, or shrinks a struct. */
#include <stddef.h>

#include "hsdpm/abi/hsdpm_abi.h"
#include "hsdpm/abi/hsdpm_collision.h"
#include "hsdpm/abi/hsdpm_drag.h"
#include "hsdpm/abi/hsdpm_gas_solver.h"
#include "hsdpm/abi/hsdpm_size_distribution.h"

#include "abi_manifest_asserts.h"
