// Plugin discovery: which folders are searched, in which order, and how a closure slot's "plugin"
// value becomes a model.
#include "hsdpm/plugin/registry.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <map>
#include <set>
#include <system_error>

namespace hsdpm::plugin {

namespace fs = std::filesystem;

namespace {

fs::path executable_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

bool is_plugin_file(const fs::path& p) {
  const std::string name = p.filename().string();
  return name.rfind("hsdpm_", 0) == 0 && p.extension() == ".so";
}

bool looks_like_path(const std::string& plugin) {
  return plugin.find('/') != std::string::npos ||
         (plugin.size() > 3 && plugin.find(".so") != std::string::npos);
}

std::string join(const std::vector<std::string>& items, const char* sep) {
  std::string out;
  for (const auto& item : items) {
    if (!out.empty()) out += sep;
    out += item;
  }
  return out;
}

}  // namespace

Registry::Registry() { scan(); }

Registry::Registry(std::vector<fs::path> search_dirs) : use_defaults_(false) {
  case_dirs_ = std::move(search_dirs);
  scan();
}

void Registry::set_case_plugin_paths(const std::vector<fs::path>& dirs) {
  if (!use_defaults_) {
    // A registry built on explicit folders keeps them after the case's own.
    std::vector<fs::path> merged = dirs;
    for (const auto& d : search_dirs_)
      if (std::find(merged.begin(), merged.end(), d) == merged.end()) merged.push_back(d);
    case_dirs_ = std::move(merged);
  } else {
    case_dirs_ = dirs;
  }
  scan();
}

std::vector<fs::path> Registry::default_search_dirs() {
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("HSDPM_PLUGIN_PATH")) {
    std::string value(env);
    size_t start = 0;
    while (start <= value.size()) {
      const size_t end = std::min(value.find(':', start), value.size());
      if (end > start) dirs.emplace_back(value.substr(start, end - start));
      start = end + 1;
    }
  }
  const fs::path exe_dir = executable_dir();
  if (!exe_dir.empty()) dirs.push_back((exe_dir / HSDPM_PLUGIN_DIR_FROM_BIN).lexically_normal());
  return dirs;
}

void Registry::scan() {
  search_dirs_ = case_dirs_;
  if (use_defaults_)
    for (auto& d : default_search_dirs())
      if (std::find(search_dirs_.begin(), search_dirs_.end(), d) == search_dirs_.end())
        search_dirs_.push_back(d);
  models_.clear();
  refusals_.clear();
  shadowed_.clear();
  std::set<fs::path> seen_files;
  for (const auto& dir : search_dirs_) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    std::vector<fs::path> files;
    for (const auto& item : fs::directory_iterator(dir, ec))
      if (item.is_regular_file() && is_plugin_file(item.path())) files.push_back(item.path());
    std::sort(files.begin(), files.end());
    // Models found in this folder, to detect a kind and name defined by two of its libraries.
    std::map<std::pair<int, std::string>, size_t> in_folder;
    std::set<std::pair<int, std::string>> duplicated;
    std::vector<ModelEntry> found;
    for (const auto& file : files) {
      const fs::path canonical = fs::weakly_canonical(file, ec);
      if (!seen_files.insert(canonical).second) continue;
      try {
        auto library = Library::open(file);
        for (const hsdpm_model* m : library->models()) {
          const auto key = std::make_pair(static_cast<int>(m->kind), std::string(m->name));
          if (in_folder.count(key)) {
            duplicated.insert(key);
            const auto& first = found[in_folder[key]];
            refusals_.push_back({file, std::string("duplicate ") + kind_name(m->kind) + " model '" +
                                           m->name + "': also defined by [" +
                                           first.library->path().string() + "]"});
            continue;
          }
          in_folder[key] = found.size();
          found.push_back({library, m});
        }
      } catch (const PluginError& e) {
        refusals_.push_back({file, e.what()});
      }
    }
    for (auto& entry : found) {
      const auto key = std::make_pair(static_cast<int>(entry.model->kind), std::string(entry.model->name));
      if (duplicated.count(key)) continue;  // ambiguous within one folder: neither is used
      if (const ModelEntry* winner = find(entry.model->kind, entry.model->name)) {
        shadowed_.push_back({entry, winner->library->path()});
        continue;
      }
      models_.push_back(std::move(entry));
    }
  }
}

const ModelEntry* Registry::find(hsdpm_kind kind, const std::string& name) const {
  for (const auto& entry : models_)
    if (entry.model->kind == kind && name == entry.model->name) return &entry;
  return nullptr;
}

std::vector<std::string> Registry::names(hsdpm_kind kind) const {
  std::vector<std::string> out;
  for (const auto& entry : models_)
    if (entry.model->kind == kind) out.emplace_back(entry.model->name);
  std::sort(out.begin(), out.end());
  return out;
}

ModelEntry Registry::resolve(hsdpm_kind kind, const std::string& plugin, const fs::path& base_dir,
                             const std::string& json_path) {
  const std::string kind_str = kind_name(kind);
  if (!looks_like_path(plugin)) {
    if (const ModelEntry* entry = find(kind, plugin)) return *entry;
    std::string message = json_path + ": no " + kind_str + " plugin named '" + plugin + "'";
    const auto available = names(kind);
    message += available.empty() ? std::string(" (no ") + kind_str + " plugins were found)"
                                 : "; available: " + join(available, ", ");
    for (const auto& refusal : refusals_)
      message += "\n  refused: " + refusal.reason;
    throw InputError(message);
  }
  // "path/to/lib.so" or "path/to/lib.so:model"
  std::string file = plugin;
  std::string model_name;
  const size_t so = plugin.rfind(".so:");
  if (so != std::string::npos) {
    file = plugin.substr(0, so + 3);
    model_name = plugin.substr(so + 4);
  }
  std::vector<fs::path> tried;
  fs::path candidate = fs::path(file).is_absolute() ? fs::path(file) : base_dir / file;
  tried.push_back(candidate);
  std::error_code ec;
  if (!fs::exists(candidate, ec) && fs::path(file).is_relative() && !fs::path(file).has_parent_path()) {
    for (const auto& dir : search_dirs_) {
      tried.push_back(dir / file);
      if (fs::exists(tried.back(), ec)) {
        candidate = tried.back();
        break;
      }
    }
  }
  if (!fs::exists(candidate, ec)) {
    std::vector<std::string> listed;
    for (const auto& t : tried) listed.push_back(t.string());
    throw InputError(json_path + ": plugin file '" + file + "' not found; tried: " + join(listed, ", "));
  }
  std::shared_ptr<const Library> library;
  try {
    library = Library::open(candidate);
  } catch (const PluginError& e) {
    throw PluginError(json_path + ": " + e.what());
  }
  explicit_libraries_.push_back(library);
  std::vector<const hsdpm_model*> of_kind;
  for (const hsdpm_model* m : library->models())
    if (m->kind == kind) of_kind.push_back(m);
  std::vector<std::string> listed;
  for (const hsdpm_model* m : of_kind) listed.emplace_back(m->name);
  if (model_name.empty()) {
    if (of_kind.size() == 1) return {library, of_kind.front()};
    throw InputError(json_path + ": [" + candidate.string() + "] has " + std::to_string(of_kind.size()) +
                     " " + kind_str + " models" + (listed.empty() ? "" : " (" + join(listed, ", ") + ")") +
                     "; pick one with \"" + file + ":NAME\"");
  }
  for (const hsdpm_model* m : of_kind)
    if (model_name == m->name) return {library, m};
  throw InputError(json_path + ": [" + candidate.string() + "] has no " + kind_str + " model '" +
                   model_name + "'" + (listed.empty() ? "" : "; it has: " + join(listed, ", ")));
}

}  // namespace hsdpm::plugin
