// hsdpm/sdk/plugin.hpp - the header-only C++ SDK for writing hsdpm closure plugins.
//
// Not part of the ABI: it is compiled into each plugin and turns an ordinary C++ class into the C
// descriptors of hsdpm/abi/. A plugin author derives from one of the kind bases (DragLaw,
// CollisionModel, SizeDistribution), gives the class its static metadata (name, summary, reference,
// schema), a constructor from the normalised JSON parameters and the kind's evaluation method, and
// writes one line per library:
//
//   HSDPM_PLUGIN("my_drag", "1.0.0", MyDragLaw, MyOtherDragLaw)
//
// The SDK generates the descriptors, parses the parameters and puts an exception wall around every
// C entry point: no exception ever leaves the plugin, each becomes a status plus a message.
#pragma once

#include <cmath>
#include <cstdint>
#include <exception>
#include <memory>
#include <new>
#include <sstream>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "hsdpm/abi/hsdpm_abi.h"
#include "hsdpm/version.h"

namespace hsdpm::sdk {

using json = nlohmann::json;

// Thrown by a model constructor for parameters it refuses; becomes HSDPM_E_BAD_PARAMS.
// The message should start with the JSON pointer of the parameter: "/restitution: ...".
class ParamError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Thrown for a bad call (wrong struct type, missing array); becomes HSDPM_E_BAD_ARGUMENT.
class ArgumentError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Copies a message into the host's buffer, truncated, NUL-terminated; records the full length.
inline void write_error(hsdpm_error* err, const char* message) noexcept { hsdpm_error_write(err, message); }

// The exception wall: runs body() and maps every exception to a status and a message.
template <class Body>
hsdpm_status guarded(hsdpm_error* err, Body&& body) noexcept {
  try {
    return body();
  } catch (const ParamError& e) {
    write_error(err, e.what());
    return HSDPM_E_BAD_PARAMS;
  } catch (const ArgumentError& e) {
    write_error(err, e.what());
    return HSDPM_E_BAD_ARGUMENT;
  } catch (const json::exception& e) {
    write_error(err, e.what());
    return HSDPM_E_BAD_PARAMS;
  } catch (const std::bad_alloc&) {
    write_error(err, "out of memory");
    return HSDPM_E_NO_MEMORY;
  } catch (const std::exception& e) {
    write_error(err, e.what());
    return HSDPM_E_GENERIC;
  } catch (...) {
    write_error(err, "unknown exception in plugin");
    return HSDPM_E_GENERIC;
  }
}

inline std::string format_number(double value) {
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

// Reads a required number parameter; the core has filled defaults, so absence is a bad call.
inline double number(const json& params, const char* key) {
  const auto it = params.find(key);
  if (it == params.end() || !it->is_number())
    throw ParamError(std::string("/") + key + ": expected a number");
  return it->get<double>();
}

// Reads an optional number parameter: nullptr when absent or null.
inline bool has(const json& params, const char* key) {
  const auto it = params.find(key);
  return it != params.end() && !it->is_null();
}

// A parameter check whose message reads as a sentence: "/friction: must be >= 0, got -1".
inline void require(bool condition, const char* key, const std::string& expectation, double value) {
  if (!condition)
    throw ParamError(std::string("/") + key + ": must be " + expectation + ", got " +
                     format_number(value));
}

// Checks the header of a struct received from the host before it is read.
template <class T>
const T& checked(const T* p, uint32_t type, const char* what) {
  if (p == nullptr) throw ArgumentError(std::string(what) + " is NULL");
  if (p->hdr.type != type) throw ArgumentError(std::string(what) + " has the wrong struct type");
  if (p->hdr.size < sizeof(hsdpm_header)) throw ArgumentError(std::string(what) + " is too small");
  return *p;
}

// Defaults every model inherits; a model overrides by declaring the same static member.
struct ModelDefaults {
  static constexpr uint32_t threads = HSDPM_THREADS_SHARED;
  static constexpr uint64_t must_understand = 0;
  static constexpr const char* reference = "";
};

template <class T>
hsdpm_status create_instance(const hsdpm_host* /*host*/, const char* params_json, size_t params_len,
                             hsdpm_instance** out, hsdpm_error* err) noexcept {
  if (out != nullptr) *out = nullptr;
  return guarded(err, [&]() -> hsdpm_status {
    if (out == nullptr) throw ArgumentError("create: out is NULL");
    const json params =
        params_json == nullptr ? json::object() : json::parse(params_json, params_json + params_len);
    if (!params.is_object()) throw ParamError("/: parameters must be a JSON object");
    auto model = std::make_unique<T>(params);
    *out = reinterpret_cast<hsdpm_instance*>(model.release());
    return HSDPM_OK;
  });
}

template <class T>
void destroy_instance(hsdpm_instance* self) noexcept {
  std::unique_ptr<T> owned(reinterpret_cast<T*>(self));
}

template <class T>
const T& self_of(const hsdpm_instance* self) {
  if (self == nullptr) throw ArgumentError("instance is NULL");
  return *reinterpret_cast<const T*>(self);
}

template <class T>
const hsdpm_model* model_descriptor() {
  using Adapter = typename T::template Adapter<T>;  // chosen by the model's kind base
  static const auto ops = Adapter::make_ops();
  static const hsdpm_model model = {HSDPM_HEADER_INIT(hsdpm_model, HSDPM_TYPE_MODEL),
                                    Adapter::kind,
                                    T::threads,
                                    T::name,
                                    T::summary,
                                    T::reference,
                                    T::schema,
                                    T::must_understand,
                                    &create_instance<T>,
                                    &destroy_instance<T>,
                                    &ops};
  return &model;
}

template <class... Models>
const hsdpm_plugin* library_descriptor(const char* library, const char* version) {
  static const hsdpm_model* const models[] = {model_descriptor<Models>()...};
  static const hsdpm_plugin plugin = {HSDPM_HEADER_INIT(hsdpm_plugin, HSDPM_TYPE_PLUGIN),
                                      library,
                                      version,
                                      HSDPM_VERSION_STRING,
                                      static_cast<uint32_t>(sizeof...(Models)),
                                      0u,
                                      models};
  return &plugin;
}

}  // namespace hsdpm::sdk

// Defines the library's one exported entry point, listing its model classes.
#define HSDPM_PLUGIN(library_name, library_version, ...)                                  \
  extern "C" HSDPM_EXPORT const hsdpm_plugin* hsdpm_plugin_entry(const hsdpm_host* host) { \
    (void)host;                                                                          \
    return ::hsdpm::sdk::library_descriptor<__VA_ARGS__>(library_name, library_version);  \
  }

#include "hsdpm/sdk/collision.hpp"
#include "hsdpm/sdk/drag.hpp"
#include "hsdpm/sdk/gas_solver.hpp"
#include "hsdpm/sdk/size_distribution.hpp"
