// The hsdpm command: validate and run case files, run studies (study_command.cpp), analyse runs
// (analyze_command.cpp), list and describe plugins, check and evaluate one (plugins_command.cpp).
// Exit codes (docs/running.md, "Exit codes"): 0 success, 2 bad input, 1 a failure while running.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "hsdpm/abi/hsdpm_abi.h"
#include "hsdpm/analysis/run_analysis.hpp"
#include "hsdpm/config/case.hpp"
#include "hsdpm/schema/suggest.hpp"
#include "hsdpm/error.hpp"
#include "hsdpm/io/atomic_file.hpp"
#include "hsdpm/io/checkpoint.hpp"
#include "hsdpm/plugin/registry.hpp"
#include "hsdpm/simulation/coupled_run.hpp"
#include "hsdpm/simulation/gas_run.hpp"
#include "hsdpm/simulation/granular_run.hpp"
#include "hsdpm/text.hpp"
#include "hsdpm/control/interrupt.hpp"
#include "hsdpm/simulation/resume.hpp"
#include "hsdpm/version.h"
#include "commands.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;
using hsdpm::number_text;

using hsdpm::app::kExitBadInput;
using hsdpm::app::kExitOk;
using hsdpm::app::kExitRunFailure;
using hsdpm::app::RunArgs;

namespace {

const char* threads_name(uint32_t threads) {
  switch (threads) {
    case HSDPM_THREADS_SERIAL: return "serial";
    case HSDPM_THREADS_INSTANCES: return "instances";
    case HSDPM_THREADS_SHARED: return "shared";
    default: return "unknown";
  }
}

std::string value_text(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

// The schema's bounds ("[0, 1]", "> 0") or its choices ("a | b").
std::string range_text(const json& p) {
  const std::string bounds = hsdpm::config::schema_bounds_text(p);
  if (!bounds.empty() || !p.contains("enum")) return bounds;
  std::string out;
  for (const auto& e : p["enum"]) out += (out.empty() ? "" : " | ") + value_text(e);
  return out;
}

void print_parameter_table(const json& schema, std::ostream& out) {
  const json properties = schema.value("properties", json::object());
  if (properties.empty()) {
    out << "  (no parameters)\n";
    return;
  }
  const json required = schema.value("required", json::array());
  for (const auto& [key, p] : properties.items()) {
    const bool is_required = std::find(required.begin(), required.end(), key) != required.end();
    out << "  " << key << "\n";
    out << "      type: " << value_text(p.value("type", json("any")));
    if (p.contains("x-units")) out << "   units: " << value_text(p["x-units"]);
    if (p.contains("default")) out << "   default: " << value_text(p["default"]);
    else if (is_required) out << "   required";
    const std::string range = range_text(p);
    if (!range.empty()) out << "   range: " << range;
    out << "\n";
    if (p.contains("description")) out << "      " << value_text(p["description"]) << "\n";
    if (p.contains("x-reference")) out << "      reference: " << value_text(p["x-reference"]) << "\n";
  }
}

json model_json(const hsdpm::plugin::ModelEntry& e) {
  const auto& lib = e.library->descriptor();
  json schema = json::parse(e.model->params_schema);
  return {{"kind", hsdpm::plugin::kind_name(e.model->kind)},
          {"name", e.model->name},
          {"summary", e.model->summary != nullptr ? e.model->summary : ""},
          {"reference", e.model->reference != nullptr ? e.model->reference : ""},
          {"threads", threads_name(e.model->threads)},
          {"library", lib.library != nullptr ? lib.library : ""},
          {"version", lib.version != nullptr ? lib.version : ""},
          {"built_against", lib.built_against != nullptr ? lib.built_against : ""},
          {"file", e.library->path().string()},
          {"params_schema", schema}};
}

int cmd_plugins(bool as_json) {
  hsdpm::plugin::Registry registry;
  if (as_json) {
    json out = {{"search_path", json::array()}, {"models", json::array()},
                {"refused", json::array()}, {"shadowed", json::array()}};
    for (const auto& d : registry.search_dirs()) out["search_path"].push_back(d.string());
    for (const auto& e : registry.models()) out["models"].push_back(model_json(e));
    for (const auto& r : registry.refusals())
      out["refused"].push_back({{"file", r.path.string()}, {"reason", r.reason}});
    for (const auto& s : registry.shadowed())
      out["shadowed"].push_back({{"kind", hsdpm::plugin::kind_name(s.entry.model->kind)},
                                 {"name", s.entry.model->name},
                                 {"file", s.entry.library->path().string()},
                                 {"used_instead", s.by.string()}});
    std::cout << out.dump(2) << "\n";
    return kExitOk;
  }
  std::cout << "Plugin search path (first hit wins):\n";
  for (const auto& d : registry.search_dirs()) std::cout << "  " << d.string() << "\n";
  for (hsdpm_kind kind : {HSDPM_KIND_DRAG, HSDPM_KIND_COLLISION, HSDPM_KIND_SIZE_DISTRIBUTION,
                          HSDPM_KIND_GAS_SOLVER}) {
    std::cout << "\n" << hsdpm::plugin::kind_name(kind) << ":\n";
    bool any = false;
    for (const auto& e : registry.models()) {
      if (e.model->kind != kind) continue;
      any = true;
      const auto& lib = e.library->descriptor();
      std::cout << "  " << std::left << std::setw(18) << e.model->name << " "
                << (e.model->summary != nullptr ? e.model->summary : "") << "\n"
                << "  " << std::setw(18) << "" << " [" << (lib.library ? lib.library : "") << " "
                << (lib.version ? lib.version : "") << ", " << e.library->path().filename().string()
                << "]\n";
    }
    if (!any) std::cout << "  (none)\n";
  }
  if (!registry.shadowed().empty()) {
    std::cout << "\nShadowed (a model of the same kind and name earlier in the search path wins):\n";
    for (const auto& s : registry.shadowed())
      std::cout << "  " << hsdpm::plugin::kind_name(s.entry.model->kind) << " '" << s.entry.model->name
                << "' in [" << s.entry.library->path().string() << "], used instead: [" << s.by.string()
                << "]\n";
  }
  if (!registry.refusals().empty()) {
    std::cout << "\nRefused:\n";
    for (const auto& r : registry.refusals()) std::cout << "  " << r.reason << "\n";
  }
  return kExitOk;
}

int cmd_describe(const std::string& what) {
  hsdpm::plugin::Registry registry;
  // NAME or KIND.NAME
  std::vector<const hsdpm::plugin::ModelEntry*> matches;
  std::vector<std::string> all;
  for (const auto& e : registry.models()) {
    const std::string qualified = std::string(hsdpm::plugin::kind_name(e.model->kind)) + "." + e.model->name;
    all.push_back(qualified);
    if (what == e.model->name || what == qualified) matches.push_back(&e);
  }
  if (matches.empty()) {
    std::string message = "hsdpm plugins describe: no plugin named '" + what + "'";
    std::vector<std::string> names;
    for (const auto& e : registry.models()) names.emplace_back(e.model->name);
    const std::string near = hsdpm::schema::closest(what, names);
    if (!near.empty()) message += " (did you mean '" + near + "'?)";
    std::cerr << message << "\navailable:";
    for (const auto& q : all) std::cerr << " " << q;
    std::cerr << "\n";
    return kExitBadInput;
  }
  if (matches.size() > 1) {
    std::cerr << "hsdpm plugins describe: '" << what << "' is ambiguous; use one of:";
    for (const auto* m : matches)
      std::cerr << " " << hsdpm::plugin::kind_name(m->model->kind) << "." << m->model->name;
    std::cerr << "\n";
    return kExitBadInput;
  }
  const json info = model_json(*matches.front());
  std::cout << info["kind"].get<std::string>() << " plugin '" << info["name"].get<std::string>() << "'\n"
            << "  " << info["summary"].get<std::string>() << "\n"
            << "  reference: " << info["reference"].get<std::string>() << "\n"
            << "  library:   " << info["library"].get<std::string>() << " "
            << info["version"].get<std::string>() << " (built against hsdpm "
            << info["built_against"].get<std::string>() << ")\n"
            << "  file:      " << info["file"].get<std::string>() << "\n"
            << "  threads:   " << info["threads"].get<std::string>() << "\n\n"
            << "Parameters (\"params\" of the slot):\n";
  print_parameter_table(info["params_schema"], std::cout);
  return kExitOk;
}

int cmd_validate(const std::string& file, const std::vector<std::string>& overrides) {
  hsdpm::plugin::Registry registry;
  const auto loaded = hsdpm::config::load_case(file, overrides, registry);
  hsdpm::analysis::analysis_options(loaded.resolved);  // its windows, before a run is spent on them
  std::cout << file << ": valid";
  if (loaded.resolved.contains("name")) std::cout << " (case '" << value_text(loaded.resolved["name"]) << "')";
  std::cout << "\n";
  return kExitOk;
}

// How an interrupted run goes on, for its message: "; `hsdpm run --resume --out DIR` continues it
// from checkpoint.h5 (t = 0.42 s)".
std::string continue_text(const json& summary, const std::string& where) {
  const json& c = summary.value("checkpoint", json());
  if (!c.is_object() || c["simulated_time"].is_null()) return "";
  return "; `hsdpm run --resume --out " + where + "` continues it from checkpoint.h5 (t = " +
         number_text(c["simulated_time"].get<double>()) + " s" +
         (c["stage"] == "settle" ? std::string(" of the settling stage") : std::string()) + ")";
}

}  // namespace

int hsdpm::app::cmd_run(const RunArgs& opt) {
  // A signal while the case loads (plugins hashed, the case resolved and written) only sets the
  // flag, as it does in the run: the run then stops before its first step with its summary.
  const hsdpm::control::InterruptGuard interrupts;
  hsdpm::plugin::Registry registry;
  std::vector<std::string> overrides = opt.overrides;
  if (opt.end_time) {
    std::ostringstream set;
    set.precision(17);
    set << "time.end=" << *opt.end_time;
    overrides.push_back(set.str());
  }
  if (opt.resume && opt.overwrite)
    throw hsdpm::InputError("--resume continues the run in --out, --overwrite replaces it: pass one of them");
  if (opt.resume && opt.out.empty())
    throw hsdpm::InputError("--resume: name the run directory to continue with --out DIR");
  if (!opt.resume && opt.file.empty()) throw hsdpm::InputError("CASE: a case file is required (or --resume --out DIR)");
  std::optional<hsdpm::io::CheckpointData> checkpoint;
  if (opt.resume) checkpoint = hsdpm::simulation::resume_checkpoint(opt.out, std::cerr);
  const auto loaded = checkpoint ? hsdpm::simulation::resumed_case(*checkpoint, opt.file, overrides, registry)
                                 : hsdpm::config::load_case(opt.file, overrides, registry);
  const bool analyse = hsdpm::analysis::analysis_options(loaded.resolved).enabled;  // checked before the run
  const bool settles = !loaded.resolved.value("gas", json()).is_null() &&
                       loaded.resolved["particles"]["count"].get<uint64_t>() > 0 &&
                       loaded.resolved["initialization"].contains("settle");
  if ((!opt.settled_bed.empty() || !opt.save_settled.empty()) && !settles)
    throw hsdpm::InputError(std::string(opt.settled_bed.empty() ? "--save-settled" : "--settled-bed") +
                            ": the case has no settling stage (initialization.settle of a run with gas and particles)");
  if (!opt.settled_bed.empty() && (opt.resume || !opt.save_settled.empty()))
    throw hsdpm::InputError("--settled-bed starts a new run from a settled bed: it goes with neither --resume nor "
                            "--save-settled");
  std::optional<hsdpm::io::CheckpointData> settled;
  if (!opt.settled_bed.empty()) settled = hsdpm::simulation::settled_bed(opt.settled_bed, loaded);
  const std::string name = loaded.resolved.contains("name") ? value_text(loaded.resolved["name"])
                                                            : fs::path(opt.file).stem().string();
  const fs::path out_dir = opt.out.empty() ? fs::path("runs") / name : fs::path(opt.out);
  if (!opt.resume && fs::exists(out_dir / "case.resolved.json") && !opt.overwrite)
    throw hsdpm::InputError("--out: " + out_dir.string() +
                            " already holds a run; pass --overwrite to replace it, --resume to continue it (or "
                            "choose another --out)");
  const bool new_dir = !fs::exists(out_dir);
  fs::create_directories(out_dir);
  // The run removes what an earlier run left there (hsdpm::simulation's driver has the list).
  hsdpm::io::write_file_atomically(out_dir / "case.resolved.json", loaded.resolved.dump(2) + "\n");

  const bool has_gas = !loaded.resolved.value("gas", json()).is_null();
  const bool has_particles = loaded.resolved["particles"]["count"].get<uint64_t>() > 0;
  const bool coupled = has_gas && has_particles;

  hsdpm::simulation::RunOptions options;
  options.out_dir = out_dir;
  if (checkpoint) options.resume = &*checkpoint;
  if (settled) {
    options.settled = &*settled;
    options.settled_file = fs::absolute(opt.settled_bed).lexically_normal();
  }
  // Relative to the working directory, as every path on the command line; absolute in the summary.
  if (!opt.save_settled.empty()) options.save_settled = fs::absolute(opt.save_settled).lexically_normal();
  const auto outcome = [&] {
    try {
      return coupled   ? hsdpm::simulation::run_coupled(loaded, registry, options)
             : has_gas ? hsdpm::simulation::run_gas(loaded, registry, options)
                       : hsdpm::simulation::run_granular(loaded, registry, options);
    } catch (const hsdpm::InputError&) {
      // Refused at start (an infeasible case: nothing ran): what this attempt wrote must not make
      // the next one need --overwrite. A resumed run's directory is left as it was.
      if (!opt.resume) {
        std::error_code ignored;
        fs::remove(out_dir / "case.resolved.json", ignored);
        if (new_dir && fs::is_empty(out_dir, ignored)) fs::remove(out_dir, ignored);
      }
      throw;
    }
  }();
  const json& s = outcome.summary;
  const std::string where = out_dir.string();
  if (outcome.status == "interrupted" && s.contains("settle") && !s["settle"]["completed"].get<bool>()) {
    std::cerr << "hsdpm run: interrupted by " << hsdpm::control::InterruptGuard::signal_name(outcome.signal)
              << " while settling (initialization.settle), at t = "
              << number_text(s["settle"]["simulated_time"].get<double>()) << " of "
              << number_text(s["settle"]["duration"].get<double>())
              << " s; saved case.resolved.json and summary.json (status \"interrupted\") in " << where
              << continue_text(s, where) << "\n";
    return kExitRunFailure;
  }
  if (outcome.status == "interrupted") {
    std::cerr << "hsdpm run: interrupted by " << hsdpm::control::InterruptGuard::signal_name(outcome.signal)
              << " at t = " << number_text(s["simulated_time"].get<double>()) << " of "
              << number_text(s["end_time"].get<double>()) << " s (" << s["steps"].get<uint64_t>()
              << " steps); saved case.resolved.json, "
              << (coupled ? "probes.csv and energy.csv" : has_gas ? "probes.csv" : "energy.csv")
              << " up to that time and summary.json (status \"interrupted\") in " << where
              << continue_text(s, where) << "\n";
    return kExitRunFailure;
  }
  if (analyse) hsdpm::app::cmd_analyze(out_dir, {}, std::cout);
  if (coupled) {
    const json& split = s["time_split"];
    std::cout << "hsdpm run: case '" << name << "' completed: t = " << number_text(s["simulated_time"].get<double>())
              << " s, " << s["steps"].get<uint64_t>() << " steps, " << s["particles"].get<uint64_t>()
              << " particles, " << s["collisions"].get<uint64_t>() << " collisions in "
              << number_text(s["wall_seconds"].get<double>()) << " s (collisions "
              << number_text(split["collisions"].get<double>()) << " s, gas " << number_text(split["gas"].get<double>())
              << " s, drag " << number_text(split["drag"].get<double>()) << " s, void fraction "
              << number_text(split["void_fraction"].get<double>()) << " s); results in " << where << "\n";
    return kExitOk;
  }
  if (has_gas) {
    std::cout << "hsdpm run: case '" << name << "' completed: t = " << number_text(s["simulated_time"].get<double>())
              << " s, " << s["steps"].get<uint64_t>() << " steps (gas only), " << s["gas_outer_iterations"].get<uint64_t>()
              << " solver iterations in " << number_text(s["wall_seconds"].get<double>()) << " s (gas solver: "
              << number_text(s["gas_seconds"].get<double>()) << " s); results in " << where << "\n";
    return kExitOk;
  }
  std::cout << "hsdpm run: case '" << name << "' completed: t = " << number_text(s["simulated_time"].get<double>())
            << " s, " << s["steps"].get<uint64_t>() << " steps, " << s["collisions"].get<uint64_t>()
            << " collisions in " << number_text(s["wall_seconds"].get<double>()) << " s (engine: "
            << number_text(s["collisions_per_second"].get<double>()) << " collisions/s); results in " << where
            << "\n";
  return kExitOk;
}

int main(int argc, char** argv) {
  CLI::App app{"hsdpm: hard-sphere discrete particle model of dense gas-fluidized beds"};
  app.set_version_flag("--version", std::string("hsdpm ") + HSDPM_VERSION_STRING + " (plugin ABI " +
                                        std::to_string(HSDPM_ABI_MAJOR) + "." +
                                        std::to_string(HSDPM_ABI_MINOR) + ")");
  app.require_subcommand(1);

  RunArgs run_opt;
  auto* run = app.add_subcommand("run", "Run a case file");
  run->add_option("CASE", run_opt.file, "case file (JSON); with --resume optional (then the checkpoint's case)");
  run->add_option("--out", run_opt.out, "run directory (default runs/<case name>)");
  run->add_option("--set", run_opt.overrides, "override a case key: key.path=VALUE (JSON syntax)");
  run->add_option("--end-time", run_opt.end_time, "override time.end [s]");
  run->add_flag("--resume", run_opt.resume, "continue the run in --out from its checkpoint.h5");
  run->add_flag("--overwrite", run_opt.overwrite, "replace an existing run in --out");
  run->add_option("--settled-bed", run_opt.settled_bed,
                  "start the run proper from this settled bed instead of settling (written by --save-settled)");
  run->add_option("--save-settled", run_opt.save_settled, "save the settled bed to this file when settling ends");

  std::string validate_file;
  std::vector<std::string> validate_overrides;
  auto* validate = app.add_subcommand("validate", "Check a case file without running it");
  validate->add_option("CASE", validate_file, "case file (JSON)")->required();
  validate->add_option("--set", validate_overrides, "override a case key: key.path=VALUE");

  bool plugins_json = false;
  auto* plugins = app.add_subcommand("plugins", "List the plugins found, or describe one");
  plugins->add_flag("--json", plugins_json, "machine-readable listing");
  std::string describe_name;
  auto* describe = plugins->add_subcommand("describe", "Parameters, units, defaults and reference of a plugin");
  describe->add_option("NAME", describe_name, "model name, or kind.name")->required();
  hsdpm::app::PluginsCheckArgs check_opt;
  auto* check = plugins->add_subcommand("check", "Run the conformance checks on a plugin (in a child process)");
  hsdpm::app::add_plugins_check_options(*check, check_opt);
  hsdpm::app::PluginsEvalArgs eval_opt;
  auto* eval = plugins->add_subcommand("eval", "Print a closure's value at a point: --at key=value ...");
  hsdpm::app::add_plugins_eval_options(*eval, eval_opt);

  std::string analyze_dir;
  auto* analyze = app.add_subcommand("analyze", "Analyse a finished run: bubbles, pressure statistics and spectra, bed height");
  analyze->add_option("RUN_DIR", analyze_dir, "run directory of hsdpm run")->required();
  std::vector<std::string> analyze_overrides;
  analyze->add_option("--set", analyze_overrides, "change an analysis setting for this analysis: analysis.KEY=VALUE");

  hsdpm::app::StudyArgs study_opt;
  auto* study = app.add_subcommand("study", "Run a study: one base case expanded into cases, a grid and replicates");
  hsdpm::app::add_study_options(*study, study_opt);

  auto* docs = app.add_subcommand("docs", "Print generated documentation (maintainers)");
  auto* docs_config = docs->add_subcommand("config", "docs/config.md, generated from the case schema");
  docs->require_subcommand(1);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }

  try {
    if (*run) return hsdpm::app::cmd_run(run_opt);
    if (*study) return hsdpm::app::cmd_study(study_opt);
    if (*validate) return cmd_validate(validate_file, validate_overrides);
    if (*analyze) return hsdpm::app::cmd_analyze(analyze_dir, analyze_overrides, std::cout);
    if (*describe) return cmd_describe(describe_name);
    if (*check) return hsdpm::app::cmd_plugins_check(check_opt);
    if (*eval) return hsdpm::app::cmd_plugins_eval(eval_opt);
    if (*plugins) return cmd_plugins(plugins_json);
    if (*docs_config) {
      std::cout << hsdpm::config::config_reference_markdown();
      return kExitOk;
    }
  } catch (const hsdpm::InputError& e) {
    std::cerr << "hsdpm: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const hsdpm::RunError& e) {
    std::cerr << "hsdpm: run failed: " << e.what() << "\n";
    return kExitRunFailure;
  } catch (const std::exception& e) {
    std::cerr << "hsdpm: run failed: " << e.what() << "\n";
    return kExitRunFailure;
  }
  return kExitOk;
}
