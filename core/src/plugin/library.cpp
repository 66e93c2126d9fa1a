// Opening a plugin library and every check the loader makes before a model may be used.
// The order of the checks and their messages are documented in docs/abi.md and asserted by
// tests/abi/test_loader.cpp with deliberately broken fixture plugins.
#include "hsdpm/plugin/library.hpp"

#include <dlfcn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>

#include "hsdpm/abi/hsdpm_collision.h"
#include "hsdpm/abi/hsdpm_drag.h"
#include "hsdpm/abi/hsdpm_gas_solver.h"
#include "hsdpm/abi/hsdpm_size_distribution.h"
#include "hsdpm/plugin/child_process.hpp"
#include "hsdpm/schema/schema.hpp"
#include "hsdpm/version.h"
#include "host_services.hpp"

namespace hsdpm::plugin {

namespace {

// The size of each descriptor struct as ABI 1.0 defined it: a plugin's struct may be larger
// (newer minor), never smaller.
constexpr size_t kPluginV10Size = sizeof(hsdpm_plugin);
constexpr size_t kModelV10Size = sizeof(hsdpm_model);

void log_to_stderr(void*, int32_t level, const char* who, const char* message) {
  if (level < HSDPM_LOG_WARNING) return;
  std::fprintf(stderr, "hsdpm: %s: %s: %s\n", level >= HSDPM_LOG_ERROR ? "error" : "warning",
               who != nullptr ? who : "plugin", message != nullptr ? message : "");
}

const hsdpm_host kHost = {HSDPM_HEADER_INIT(hsdpm_host, HSDPM_TYPE_HOST),
                          HSDPM_VERSION_STRING,
                          nullptr,
                          &log_to_stderr,
                          HSDPM_FEATURES_1_0,
                          &host_param_number,
                          &host_param_bool,
                          &host_param_string,
                          &host_param_count};

std::string hex(uint64_t value) {
  std::ostringstream out;
  out << "0x" << std::hex << value;
  return out.str();
}

struct KindInfo {
  hsdpm_kind kind;
  const char* name;
  uint32_t ops_type;
  size_t ops_size;  // of the ABI 1.0 table: a plugin's may be larger (newer minor), never smaller
};

const KindInfo kKinds[] = {
    {HSDPM_KIND_DRAG, "drag", HSDPM_TYPE_DRAG_OPS, sizeof(hsdpm_drag_ops)},
    {HSDPM_KIND_COLLISION, "collision", HSDPM_TYPE_COLLISION_OPS, sizeof(hsdpm_collision_ops)},
    {HSDPM_KIND_SIZE_DISTRIBUTION, "size_distribution", HSDPM_TYPE_SIZE_DISTRIBUTION_OPS,
     sizeof(hsdpm_size_distribution_ops)},
    // ABI 1.2 appended the state entry (state_size ...) to the gas solver's table.
    {HSDPM_KIND_GAS_SOLVER, "gas_solver", HSDPM_TYPE_GAS_SOLVER_OPS, offsetof(hsdpm_gas_solver_ops, state_size)},
};

const KindInfo* kind_info(hsdpm_kind kind) {
  for (const auto& info : kKinds)
    if (info.kind == kind) return &info;
  return nullptr;
}

// The functions each kind's table must provide (the optional ones may be NULL).
const char* missing_function(hsdpm_kind kind, const void* ops) {
  switch (kind) {
    case HSDPM_KIND_DRAG:
      return static_cast<const hsdpm_drag_ops*>(ops)->evaluate == nullptr ? "evaluate" : nullptr;
    case HSDPM_KIND_COLLISION:
      return static_cast<const hsdpm_collision_ops*>(ops)->resolve == nullptr ? "resolve" : nullptr;
    case HSDPM_KIND_SIZE_DISTRIBUTION: {
      const auto* t = static_cast<const hsdpm_size_distribution_ops*>(ops);
      if (t->sample == nullptr) return "sample";
      if (t->moments == nullptr) return "moments";
      if (t->support == nullptr) return "support";
      return nullptr;
    }
    case HSDPM_KIND_GAS_SOLVER: {
      const auto* t = static_cast<const hsdpm_gas_solver_ops*>(ops);
      if (t->setup == nullptr) return "setup";
      if (t->advance == nullptr) return "advance";
      // The state entry (ABI 1.2) is optional, but all of it or none: a state saved and never
      // restored (or the reverse) would make a resumed run silently differ.
      if (HSDPM_HAS_FIELD(t, hsdpm_gas_solver_ops, restore_state)) {
        const int provided = (t->state_size != nullptr) + (t->save_state != nullptr) + (t->restore_state != nullptr);
        if (provided != 0 && provided != 3)
          return t->state_size == nullptr ? "state_size (the state entry is all three or none)"
                 : t->save_state == nullptr ? "save_state (the state entry is all three or none)"
                                            : "restore_state (the state entry is all three or none)";
      }
      return nullptr;
    }
    default:
      return nullptr;
  }
}

void check_model(const std::string& where, const hsdpm_model* m, size_t index) {
  const std::string at = where + ", model #" + std::to_string(index);
  if (m == nullptr) throw PluginError(at + ": descriptor is NULL");
  if (m->hdr.type != HSDPM_TYPE_MODEL)
    throw PluginError(at + ": descriptor is not an hsdpm_model (type " + hex(m->hdr.type) + ")");
  if (m->hdr.abi_major != HSDPM_ABI_MAJOR)
    throw PluginError(at + ": built for plugin ABI " + std::to_string(m->hdr.abi_major) + "." +
                      std::to_string(m->hdr.abi_minor) + ", this hsdpm implements ABI " +
                      std::to_string(HSDPM_ABI_MAJOR) + "." + std::to_string(HSDPM_ABI_MINOR));
  if (m->hdr.size < kModelV10Size)
    throw PluginError(at + ": model descriptor is " + std::to_string(m->hdr.size) +
                      " bytes, smaller than the ABI 1.0 hsdpm_model (" +
                      std::to_string(kModelV10Size) + " bytes)");
  if (m->name == nullptr || m->name[0] == '\0') throw PluginError(at + ": model has no name");
  const std::string named = where + ", model '" + m->name + "'";
  const KindInfo* info = kind_info(m->kind);
  if (info == nullptr)
    throw PluginError(named + ": unknown kind " + std::to_string(static_cast<int64_t>(m->kind)));
  const uint64_t unknown = m->must_understand & ~kHost.known_features;
  if (unknown != 0)
    throw PluginError(named + ": requires features this hsdpm does not implement (must-understand bits " +
                      hex(unknown) + "); upgrade hsdpm");
  if (m->create == nullptr) throw PluginError(named + ": missing required function create");
  if (m->destroy == nullptr) throw PluginError(named + ": missing required function destroy");
  if (m->ops == nullptr) throw PluginError(named + ": missing the " + info->name + " function table");
  const auto* ops_hdr = static_cast<const hsdpm_header*>(m->ops);
  if (ops_hdr->type != info->ops_type)
    throw PluginError(named + ": function table is not a " + info->name + " table (type " +
                      hex(ops_hdr->type) + ")");
  if (ops_hdr->size < info->ops_size)
    throw PluginError(named + ": " + info->name + " function table is " +
                      std::to_string(ops_hdr->size) + " bytes, smaller than ABI 1.0's (" +
                      std::to_string(info->ops_size) + " bytes)");
  if (const char* fn = missing_function(m->kind, m->ops))
    throw PluginError(named + ": missing required function " + info->name + "." + fn);
  if (m->params_schema == nullptr) throw PluginError(named + ": has no parameter schema");
  nlohmann::json schema;
  try {
    schema = nlohmann::json::parse(m->params_schema);
  } catch (const nlohmann::json::exception& e) {
    throw PluginError(named + ": parameter schema does not parse: " + e.what());
  }
  try {
    schema::check_schema(schema);
  } catch (const std::exception& e) {
    throw PluginError(named + ": parameter schema is not valid: " + e.what());
  }
}

// ---- the trial load in a child process ---------------------------------------------------------
//
// A library's static constructors and its entry point are the plugin author's code, run before
// any check: one that crashes there would take down every command, `hsdpm plugins` included. So
// each library is first loaded and its entry point called in a forked child (stderr silenced: the
// real load repeats the plugin's messages), which reports over a pipe how far it got. The child
// only loads and calls; the checks of the descriptor run in this process, after a clean trial.

constexpr int kProbeSeconds = 20;  // an entry point returns a static descriptor: microseconds

// "" when the trial went through; otherwise why the library is refused.
std::string trial_load(const std::filesystem::path& path) {
  ChildOptions options;
  options.deadline = std::chrono::seconds(kProbeSeconds);
  options.ignore_interrupts = true;  // Ctrl-C and kill are the parent's to act on
  options.silence_stderr = true;     // the real load repeats the plugin's messages
  ChildResult trial;
  try {
    trial = run_in_child(
        [&path](int fd) {
          write_all(fd, "S");  // started
          void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
          if (handle == nullptr) {
            write_all(fd, "F");  // not loadable: the real load reports dlerror()
            return;
          }
          write_all(fd, "L");  // loaded: its constructors ran
          if (void* symbol = dlsym(handle, HSDPM_ENTRY_SYMBOL)) {
            hsdpm_entry_fn entry;
            std::memcpy(&entry, &symbol, sizeof(entry));
            entry(&kHost);
          }
          write_all(fd, "E");  // the entry point returned
        },
        options);
  } catch (const std::runtime_error&) {
    return "";  // cannot probe: load as before rather than refuse a good plugin
  }
  const char last = trial.output.empty() ? 0 : trial.output.back();
  const std::string during = last == 'L' ? "in its entry point " HSDPM_ENTRY_SYMBOL
                                         : "while being loaded (in its static constructors)";
  if (trial.hung) {
    return std::string("did not return within ") + std::to_string(kProbeSeconds) + " s " + during +
           " (trial load in a child process)";
  }
  if (last == 'E' || last == 'F') return "";
  if (WIFSIGNALED(trial.status)) {
    return "crashed " + during + " with " + signal_description(WTERMSIG(trial.status)) +
           " (trial load in a child process)";
  }
  return "exited with status " + std::to_string(WIFEXITED(trial.status) ? WEXITSTATUS(trial.status) : 0) + " " +
         during + " (trial load in a child process)";
}

// The trial's verdict per file and modification time, for the process lifetime: a registry scans
// again when a case adds folders, and every registry of a process sees the same files.
std::string cached_trial_load(const std::filesystem::path& path) {
  static std::mutex mutex;
  static std::map<std::tuple<std::string, int64_t, int64_t, int64_t>, std::string> verdicts;
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) return "";
  const auto key = std::make_tuple(path.string(), static_cast<int64_t>(st.st_mtim.tv_sec),
                                   static_cast<int64_t>(st.st_mtim.tv_nsec), static_cast<int64_t>(st.st_size));
  std::lock_guard<std::mutex> lock(mutex);
  auto it = verdicts.find(key);
  if (it == verdicts.end()) it = verdicts.emplace(key, trial_load(path)).first;
  return it->second;
}

}  // namespace

const char* kind_name(hsdpm_kind kind) {
  const KindInfo* info = kind_info(kind);
  return info != nullptr ? info->name : "unknown";
}

bool kind_from_name(const std::string& name, hsdpm_kind* kind) {
  for (const auto& info : kKinds)
    if (name == info.name) {
      *kind = info.kind;
      return true;
    }
  return false;
}

const hsdpm_host* host_services() { return &kHost; }

Library::Library(std::filesystem::path path, void* handle, const hsdpm_plugin* descriptor)
    : path_(std::move(path)), handle_(handle), descriptor_(descriptor) {}

Library::~Library() {
  if (handle_ != nullptr) dlclose(handle_);
}

std::shared_ptr<const Library> Library::open(const std::filesystem::path& path) {
  const std::string where = "plugin [" + path.string() + "]";
  if (!std::filesystem::exists(path)) throw PluginError(where + ": file not found");
  if (const std::string refused = cached_trial_load(path); !refused.empty()) throw PluginError(where + ": " + refused);
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* reason = dlerror();
    throw PluginError("cannot open " + where + ": " + (reason != nullptr ? reason : "unknown reason"));
  }
  // From here on the handle is owned: a refusal closes it through the Library destructor.
  std::shared_ptr<Library> library(new Library(path, handle, nullptr));
  dlerror();
  void* symbol = dlsym(handle, HSDPM_ENTRY_SYMBOL);
  if (symbol == nullptr)
    throw PluginError(where + ": not an hsdpm plugin (no entry point " HSDPM_ENTRY_SYMBOL ")");
  hsdpm_entry_fn entry;
  static_assert(sizeof(entry) == sizeof(symbol), "function and object pointers differ in size");
  std::memcpy(&entry, &symbol, sizeof(entry));
  const hsdpm_plugin* p = entry(&kHost);
  if (p == nullptr)
    throw PluginError(where + ": " HSDPM_ENTRY_SYMBOL " returned no descriptor (the plugin refused "
                      "this host; see its messages above)");
  if (p->hdr.type != HSDPM_TYPE_PLUGIN)
    throw PluginError(where + ": entry point did not return an hsdpm_plugin (type " +
                      hex(p->hdr.type) + ")");
  if (p->hdr.abi_major != HSDPM_ABI_MAJOR)
    throw PluginError(where + ": built for plugin ABI " + std::to_string(p->hdr.abi_major) + "." +
                      std::to_string(p->hdr.abi_minor) + ", this hsdpm implements ABI " +
                      std::to_string(HSDPM_ABI_MAJOR) + "." + std::to_string(HSDPM_ABI_MINOR) +
                      " (the major versions must be equal)");
  if (p->hdr.size < kPluginV10Size)
    throw PluginError(where + ": plugin descriptor is " + std::to_string(p->hdr.size) +
                      " bytes, smaller than the ABI 1.0 hsdpm_plugin (" +
                      std::to_string(kPluginV10Size) + " bytes)");
  const std::string lib_where =
      where + (p->library != nullptr ? std::string(" (library '") + p->library + "')" : "");
  if (p->n_models == 0 || p->models == nullptr) throw PluginError(lib_where + ": contains no models");
  for (uint32_t i = 0; i < p->n_models; ++i) check_model(lib_where, p->models[i], i);
  for (uint32_t i = 0; i < p->n_models; ++i)
    for (uint32_t j = 0; j < i; ++j)
      if (p->models[i]->kind == p->models[j]->kind &&
          std::strcmp(p->models[i]->name, p->models[j]->name) == 0)
        throw PluginError(lib_where + ": defines " + kind_name(p->models[i]->kind) + " model '" +
                          p->models[i]->name + "' twice");
  library->descriptor_ = p;
  return library;
}

std::vector<const hsdpm_model*> Library::models() const {
  return std::vector<const hsdpm_model*>(descriptor_->models,
                                         descriptor_->models + descriptor_->n_models);
}

}  // namespace hsdpm::plugin
