// hsdpm/plugin/registry.hpp - discovery of plugins and lookup of models by kind and name.
//
// Search order (first hit for a kind and name wins; a later one is recorded as shadowed):
//   1. the case's plugin_paths, 2. the folders in HSDPM_PLUGIN_PATH (':'-separated),
//   3. the installed plugin folder next to the hsdpm executable (<bin>/../lib/hsdpm/plugins);
//      the build tree has the same layout, so a built but not installed hsdpm finds the built-in
//      plugins the same way.
// Files scanned: hsdpm_*.so. A library that fails a check while scanning is not fatal: it is
// recorded as refused (hsdpm plugins shows why) and its models are unavailable. Two models of the
// same kind and name inside one folder are an error for both.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "hsdpm/plugin/library.hpp"

namespace hsdpm::plugin {

struct ModelEntry {
  std::shared_ptr<const Library> library;
  const hsdpm_model* model = nullptr;
};

struct Refusal {
  std::filesystem::path path;
  std::string reason;
};

struct Shadowed {
  ModelEntry entry;          // the model that is not used
  std::filesystem::path by;  // the library whose model of the same kind and name wins
};

class Registry {
 public:
  // Scans the default folders (HSDPM_PLUGIN_PATH, installed folder) for plugins.
  Registry();
  // Scans exactly these folders, in this order (tests).
  explicit Registry(std::vector<std::filesystem::path> search_dirs);

  // Puts the case's plugin_paths first in the search order and scans again.
  void set_case_plugin_paths(const std::vector<std::filesystem::path>& dirs);

  // The default folders after any case folders: HSDPM_PLUGIN_PATH, then the installed folder.
  static std::vector<std::filesystem::path> default_search_dirs();

  const std::vector<std::filesystem::path>& search_dirs() const { return search_dirs_; }
  const std::vector<ModelEntry>& models() const { return models_; }
  const std::vector<Refusal>& refusals() const { return refusals_; }
  const std::vector<Shadowed>& shadowed() const { return shadowed_; }

  // nullptr if there is no such model.
  const ModelEntry* find(hsdpm_kind kind, const std::string& name) const;
  // Sorted names of the models of one kind.
  std::vector<std::string> names(hsdpm_kind kind) const;

  // Resolves a closure slot's "plugin" value: a model name, or a path to a library file (contains
  // '/' or ends in ".so"; relative to base_dir), optionally followed by ":model" to pick one model
  // of that library. Throws InputError naming json_path, listing the models of that kind (for a
  // name) or the paths tried (for a file).
  ModelEntry resolve(hsdpm_kind kind, const std::string& plugin, const std::filesystem::path& base_dir,
                     const std::string& json_path);

 private:
  void scan();
  std::vector<std::filesystem::path> case_dirs_;
  std::vector<std::filesystem::path> search_dirs_;
  bool use_defaults_ = true;
  std::vector<ModelEntry> models_;
  std::vector<Refusal> refusals_;
  std::vector<Shadowed> shadowed_;
  std::vector<std::shared_ptr<const Library>> explicit_libraries_;
};

}  // namespace hsdpm::plugin
