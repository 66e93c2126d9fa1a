// hsdpm/sdk/gas_solver.hpp - SDK support for gas-solver plugins (included by hsdpm/sdk/plugin.hpp).
//
// A gas solver derives from hsdpm::sdk::GasSolver and implements
//     void setup(const hsdpm_gas_grid& grid);
//     hsdpm_status advance(double t, double dt, const hsdpm_gas_grid& grid, hsdpm_gas_fields& fields,
//                          const hsdpm_gas_coupling& coupling, const hsdpm_gas_boundary& boundary,
//                          hsdpm_gas_step_report& report);
// Both are non-const: a solver keeps per-grid workspaces in its instance, which is why the default
// thread safety of the kind is HSDPM_THREADS_INSTANCES. The SDK checks every struct's header (type,
// ABI major, size of the ABI 1.0 struct) and the presence of the field arrays before the solver
// runs, fills the report's header, and turns exceptions into a status plus a message.
//
// A solver that keeps state across steps (ABI 1.2 state entry, hsdpm_gas_solver.h) sets
// `static constexpr bool has_state = true;` and implements
//     size_t state_size() const;                                  the bytes save_state writes now
//     void save_state(StateWriter& out) const;                    exactly that many
//     void restore_state(StateReader& in);                        throws ArgumentError for a blob
//                                                                 it cannot read
// StateWriter and StateReader (below) lay out plain values and arrays; the solver begins its blob
// with a magic number and layout version of its own (docs/writing-a-plugin.md, section 6).
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "hsdpm/abi/hsdpm_gas_solver.h"

namespace hsdpm::sdk {

// Writes plain values into a state blob of a known size, in the machine's byte order (a checkpoint
// is resumed on the machine kind that wrote it; the blob's header says what it is).
class StateWriter {
 public:
  StateWriter(unsigned char* buf, size_t size) : buf_(buf), size_(size) {}
  template <class T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>, "plain values only");
    write(&value, sizeof(T));
  }
  void put_bytes(const void* data, size_t n) { write(data, n); }
  // A length (uint64) and the values.
  template <class T>
  void put_array(const T* values, size_t n) {
    put<uint64_t>(n);
    write(values, n * sizeof(T));
  }
  template <class T>
  void put_vector(const std::vector<T>& v) { put_array(v.data(), v.size()); }
  size_t written() const { return at_; }
  // Bytes a put_array of n values takes.
  template <class T>
  static size_t array_bytes(size_t n) { return sizeof(uint64_t) + n * sizeof(T); }

 private:
  void write(const void* data, size_t n) {
    if (n > size_ - at_) throw ArgumentError("save_state: the buffer is smaller than state_size()");
    if (n > 0) std::memcpy(buf_ + at_, data, n);
    at_ += n;
  }
  unsigned char* buf_;
  size_t size_, at_ = 0;
};

// Reads what a StateWriter wrote; every read past the end is an ArgumentError ("truncated").
class StateReader {
 public:
  StateReader(const unsigned char* buf, size_t size) : buf_(buf), size_(size) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>, "plain values only");
    T value;
    read(&value, sizeof(T));
    return value;
  }
  void get_bytes(void* data, size_t n) { read(data, n); }
  // An array of exactly `expected` values (a length that differs: the blob is of another grid or
  // damaged), named in the message.
  template <class T>
  void get_array(T* values, size_t expected, const char* what) {
    const uint64_t n = get<uint64_t>();
    if (n != expected)
      throw ArgumentError(std::string("restore_state: ") + what + " has " + std::to_string(n) +
                          " values in the saved state, " + std::to_string(expected) + " on this grid");
    read(values, n * sizeof(T));
  }
  template <class T>
  void get_vector(std::vector<T>& v, const char* what) { get_array(v.data(), v.size(), what); }
  size_t remaining() const { return size_ - at_; }

 private:
  void read(void* data, size_t n) {
    if (n > size_ - at_) throw ArgumentError("restore_state: the saved state is truncated");
    if (n > 0) std::memcpy(data, buf_ + at_, n);
    at_ += n;
  }
  const unsigned char* buf_;
  size_t size_, at_ = 0;
};

// The instance as a mutable object (gas solvers own workspaces; cf. the const self_of of the
// stateless kinds).
template <class T>
T& mutable_self_of(hsdpm_instance* self) {
  if (self == nullptr) throw ArgumentError("instance is NULL");
  return *reinterpret_cast<T*>(self);
}

// Header check for a struct every field of which exists since ABI 1.0: right type, same major and
// at least as large as this SDK's definition (a newer, larger writer is fine).
template <class T>
const T& checked_v10(const T* p, uint32_t type, const char* what) {
  const T& s = checked(p, type, what);
  if (s.hdr.abi_major != HSDPM_ABI_MAJOR)
    throw ArgumentError(std::string(what) + " was written for ABI major " +
                        std::to_string(s.hdr.abi_major));
  if (s.hdr.size < sizeof(T))
    throw ArgumentError(std::string(what) + " is " + std::to_string(s.hdr.size) +
                        " bytes, smaller than the ABI 1.0 struct (" + std::to_string(sizeof(T)) +
                        ")");
  return s;
}

template <class T>
struct GasSolverAdapter {
  static constexpr hsdpm_kind kind = HSDPM_KIND_GAS_SOLVER;

  static void check_grid(const hsdpm_gas_grid& g) {
    if (g.nx == 0 || g.ny == 0) throw ArgumentError("gas grid: nx and ny must be >= 1");
    if (!(g.dx > 0.0 && g.dy > 0.0 && std::isfinite(g.dx) && std::isfinite(g.dy)))
      throw ArgumentError("gas grid: dx and dy must be finite and > 0 m, got dx = " +
                          format_number(g.dx) + ", dy = " + format_number(g.dy));
    if (!(g.depth > 0.0)) throw ArgumentError("gas grid: depth must be > 0 m");
  }

  static hsdpm_status setup(hsdpm_instance* self, const hsdpm_gas_grid* grid,
                            hsdpm_error* err) noexcept {
    return guarded(err, [&]() -> hsdpm_status {
      T& solver = mutable_self_of<T>(self);
      const hsdpm_gas_grid& g = checked_v10(grid, HSDPM_TYPE_GAS_GRID, "gas grid");
      check_grid(g);
      solver.setup(g);
      return HSDPM_OK;
    });
  }

  static hsdpm_status advance(hsdpm_instance* self, double t, double dt, const hsdpm_gas_grid* grid,
                              hsdpm_gas_fields* fields, const hsdpm_gas_coupling* coupling,
                              const hsdpm_gas_boundary* boundary, hsdpm_gas_step_report* report,
                              hsdpm_error* err) noexcept {
    return guarded(err, [&]() -> hsdpm_status {
      T& solver = mutable_self_of<T>(self);
      const hsdpm_gas_grid& g = checked_v10(grid, HSDPM_TYPE_GAS_GRID, "gas grid");
      check_grid(g);
      hsdpm_gas_fields& f = const_cast<hsdpm_gas_fields&>(
          checked_v10<hsdpm_gas_fields>(fields, HSDPM_TYPE_GAS_FIELDS, "gas fields"));
      const hsdpm_gas_coupling& c =
          checked_v10(coupling, HSDPM_TYPE_GAS_COUPLING, "gas coupling");
      const hsdpm_gas_boundary& b =
          checked_v10(boundary, HSDPM_TYPE_GAS_BOUNDARY, "gas boundary");
      if (f.p == nullptr || f.rho_g == nullptr || f.eps == nullptr || f.eps_old == nullptr ||
          f.u == nullptr || f.v == nullptr)
        throw ArgumentError("gas fields: p, rho_g, eps, eps_old, u and v are required");
      if (b.inlet_v == nullptr) throw ArgumentError("gas boundary: inlet_v is required");
      if (!(dt > 0.0) || !std::isfinite(dt))
        throw ArgumentError("advance: dt must be finite and > 0 s, got " + format_number(dt));
      hsdpm_gas_step_report local{};
      hsdpm_gas_step_report& r =
          report != nullptr
              ? const_cast<hsdpm_gas_step_report&>(checked_v10<hsdpm_gas_step_report>(
                    report, HSDPM_TYPE_GAS_STEP_REPORT, "gas step report"))
              : local;
      r.outer_iterations = 0;
      r.linear_iterations = 0;
      r.mass_residual = 0.0;
      return solver.advance(t, dt, g, f, c, b, r);
    });
  }

  static hsdpm_status state_size(const hsdpm_instance* self, size_t* size, hsdpm_error* err) noexcept {
    return guarded(err, [&]() -> hsdpm_status {
      if (size == nullptr) throw ArgumentError("state_size: size is NULL");
      *size = self_of<T>(self).state_size();
      return HSDPM_OK;
    });
  }

  static hsdpm_status save_state(const hsdpm_instance* self, void* buf, size_t size,
                                 hsdpm_error* err) noexcept {
    return guarded(err, [&]() -> hsdpm_status {
      const T& solver = self_of<T>(self);
      if (buf == nullptr && size > 0) throw ArgumentError("save_state: buf is NULL");
      StateWriter out(static_cast<unsigned char*>(buf), size);
      solver.save_state(out);
      if (out.written() != solver.state_size())
        throw ArgumentError("save_state wrote " + std::to_string(out.written()) +
                            " bytes, state_size() said " + std::to_string(solver.state_size()));
      return HSDPM_OK;
    });
  }

  static hsdpm_status restore_state(hsdpm_instance* self, const void* buf, size_t size,
                                    hsdpm_error* err) noexcept {
    return guarded(err, [&]() -> hsdpm_status {
      T& solver = mutable_self_of<T>(self);
      if (buf == nullptr && size > 0) throw ArgumentError("restore_state: buf is NULL");
      StateReader in(static_cast<const unsigned char*>(buf), size);
      solver.restore_state(in);
      if (in.remaining() != 0)
        throw ArgumentError("restore_state: " + std::to_string(in.remaining()) +
                            " bytes after the end of the saved state (damaged, or another layout)");
      return HSDPM_OK;
    });
  }

  static hsdpm_gas_solver_ops make_ops() {
    hsdpm_gas_solver_ops ops = {HSDPM_HEADER_INIT(hsdpm_gas_solver_ops, HSDPM_TYPE_GAS_SOLVER_OPS),
                                &setup,
                                &advance,
                                T::has_state ? &state_size : nullptr,
                                T::has_state ? &save_state : nullptr,
                                T::has_state ? &restore_state : nullptr};
    return ops;
  }
};

struct GasSolver : ModelDefaults {
  static constexpr uint32_t threads = HSDPM_THREADS_INSTANCES;
  // A solver whose advance() depends on its arguments and parameters alone keeps the default; one
  // with state across steps sets it true and implements the three functions (see the top).
  static constexpr bool has_state = false;
  // Defaults so that a solver without state still compiles; never called then.
  size_t state_size() const { return 0; }
  void save_state(StateWriter&) const {}
  void restore_state(StateReader&) {}
  template <class T>
  using Adapter = GasSolverAdapter<T>;
};

}  // namespace hsdpm::sdk
