// The plugin loader refuses every malformed library with its own clear message (one fixture per
// check, see plugins/testing/fixture_plugin.c), discovers plugins in the documented search order,
// and resolves closure slots by name or by file. The messages are part of the user interface, so
// the tests assert their text.
#include <gtest/gtest.h>

#include <cstdlib>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "hsdpm/gas/boundary.hpp"
#include "hsdpm/gas/fields.hpp"
#include "hsdpm/gas/grid.hpp"
#include "hsdpm/plugin/models.hpp"
#include "hsdpm/plugin/registry.hpp"
#include "hsdpm/simulation/gas_run.hpp"

namespace fs = std::filesystem;
using hsdpm::plugin::Library;
using hsdpm::plugin::PluginError;
using hsdpm::plugin::Registry;

namespace {

fs::path fixture(const std::string& name) {
  return fs::path(HSDPM_TEST_FIXTURE_DIR) / ("hsdpm_fixture_" + name + ".so");
}

std::string refusal_of(const fs::path& path) {
  try {
    Library::open(path);
  } catch (const PluginError& e) {
    return e.what();
  }
  return "(accepted)";
}

// A fresh folder under the test's temporary directory, removed when the test ends.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name)
      : path(fs::temp_directory_path() / ("hsdpm_loader_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

}  // namespace

TEST(Loader, AcceptsAValidPlugin) {
  auto lib = Library::open(fixture("valid"));
  ASSERT_EQ(lib->models().size(), 1u);
  EXPECT_STREQ(lib->models()[0]->name, "fixture_drag");
  EXPECT_STREQ(lib->descriptor().library, "fixture");
}

TEST(Loader, APluginOfAbi10LoadsAndRunsOnThisHost) {
  // ABI 1.1 appended the parameter services to hsdpm_host; a 1.0 plugin is loaded and used as before.
  auto lib = Library::open(fs::path(HSDPM_TEST_FIXTURE_DIR) / "abi_1_0" / "hsdpm_fixture_abi_1_0.so");
  EXPECT_EQ(lib->descriptor().hdr.abi_minor, 0u);
  EXPECT_EQ(lib->models()[0]->hdr.abi_minor, 0u);
  EXPECT_GT(HSDPM_ABI_MINOR, 0u);
  hsdpm::plugin::DragLaw law({lib, lib->models()[0]}, nlohmann::json::object());
  double d = 1e-3, rho = 1.2, mu = 1.8e-5, eps = 0.5, slip = 0.1, f = 0, k = 0, b = 0;
  hsdpm_drag_batch in{HSDPM_HEADER_INIT(hsdpm_drag_batch, HSDPM_TYPE_DRAG_BATCH), 1, &d, &rho, &mu, &eps, &slip, nullptr, nullptr};
  hsdpm_drag_result out{HSDPM_HEADER_INIT(hsdpm_drag_result, HSDPM_TYPE_DRAG_RESULT), &f, &k, &b, 0};
  EXPECT_GE(law.evaluate(in, out), 0);
  EXPECT_TRUE(f > 0.0) << f;
}

TEST(Loader, AGasSolverOfAbi11LoadsWithoutTheStateEntry) {
  // ABI 1.2 appended the state entry to hsdpm_gas_solver_ops; the fake gas solver is built as
  // against the 1.1 headers (its table ends at advance): it loads and has no state to save.
  auto lib = Library::open(fixture("fake_gas_solver"));
  const hsdpm_model* model = lib->models()[0];
  EXPECT_EQ(model->hdr.abi_minor, 1u);
  EXPECT_EQ(static_cast<const hsdpm_header*>(model->ops)->size, offsetof(hsdpm_gas_solver_ops, state_size));
  const hsdpm::plugin::GasSolver solver({lib, model}, nlohmann::json::object());
  EXPECT_FALSE(solver.has_state());
}

TEST(Loader, PartOfTheGasSolverStateEntryIsRefused) {
  const fs::path partial = fs::path(HSDPM_TEST_FIXTURE_DIR) / "partial_state" / "hsdpm_fixture_partial_state.so";
  EXPECT_EQ(refusal_of(partial),
            "plugin [" + partial.string() +
                "] (library 'fake_gas_solver'), model 'fake_gas_solver': missing required function "
                "gas_solver.state_size (the state entry is all three or none)");
}

TEST(Loader, TheKinsolGasSolverHasTheStateEntry) {
  const fs::path kinsol = fs::path(HSDPM_TEST_PLUGIN_DIR) / "hsdpm_gas_solver_kinsol.so";
  if (!fs::exists(kinsol)) GTEST_SKIP() << "built without SUNDIALS";
  auto lib = Library::open(kinsol);
  const hsdpm::plugin::GasSolver solver({lib, lib->models()[0]}, nlohmann::json::object());
  EXPECT_TRUE(solver.has_state());
  std::vector<unsigned char> blob;
  EXPECT_THROW(solver.save_state(blob), hsdpm::RunError) << "before setup()";
}

// The core's side of the state entry: a step put back (a signal inside a long step, a failure after
// the gas step) puts the solver's state back with the fields, so that the checkpoint written then
// holds the state that step started from.
TEST(GasStepperState, AStepPutBackPutsTheSolverStateBack) {
  const fs::path kinsol = fs::path(HSDPM_TEST_PLUGIN_DIR) / "hsdpm_gas_solver_kinsol.so";
  if (!fs::exists(kinsol)) GTEST_SKIP() << "built without SUNDIALS";
  auto lib = Library::open(kinsol);
  hsdpm::plugin::GasSolver solver({lib, lib->models()[0]}, nlohmann::json::object());
  const hsdpm::gas::GasGrid grid(8, 12, 0.08, 0.12, 0.004);
  const hsdpm::gas::GasProperties props;
  hsdpm::gas::GasFields fields(grid);
  hsdpm::gas::set_hydrostatic_at_rest(grid, props, fields);
  hsdpm::gas::Inlet inlet;
  inlet.background = hsdpm::gas::TimeTable(0.5);
  hsdpm::gas::GasBoundary boundary(grid, props, inlet);
  solver.setup(grid.abi());
  hsdpm::simulation::GasStepper stepper(solver, grid, fields, boundary);
  const double dt = 1e-4;
  for (int k = 0; k < 3; ++k) stepper.advance(k * dt, dt);
  std::vector<unsigned char> at_start, after, put_back;
  solver.save_state(at_start);
  const std::vector<double> p_at_start = fields.p;
  stepper.advance(3 * dt, dt);
  solver.save_state(after);
  ASSERT_NE(after, at_start) << "the step changed the solver's state (its Newton iterations since the set-up)";
  stepper.restore_step_start(true);
  solver.save_state(put_back);
  EXPECT_EQ(put_back, at_start);
  EXPECT_EQ(fields.p, p_at_start);
}

TEST(Loader, FileNotFound) {
  EXPECT_EQ(refusal_of("/nonexistent/hsdpm_x.so"), "plugin [/nonexistent/hsdpm_x.so]: file not found");
}

TEST(Loader, NotASharedLibrary) {
  TempDir dir("notelf");
  const fs::path fake = dir.path / "hsdpm_fake.so";
  { std::ofstream(fake) << "this is not an ELF file\n"; }
  const std::string message = refusal_of(fake);
  EXPECT_EQ(message.rfind("cannot open plugin [" + fake.string() + "]: ", 0), 0u) << message;
}

TEST(Loader, MissingEntrySymbol) {
  EXPECT_EQ(refusal_of(fixture("not_a_plugin")),
            "plugin [" + fixture("not_a_plugin").string() +
                "]: not an hsdpm plugin (no entry point hsdpm_plugin_entry)");
}

TEST(Loader, EntryReturnsNull) {
  EXPECT_NE(refusal_of(fixture("null_entry")).find("hsdpm_plugin_entry returned no descriptor"),
            std::string::npos);
}

TEST(Loader, AbiMajorMismatchNamesBothVersions) {
  EXPECT_EQ(refusal_of(fixture("wrong_major")),
            "plugin [" + fixture("wrong_major").string() +
                "]: built for plugin ABI 2.0, this hsdpm implements ABI 1.2 (the major versions "
                "must be equal)");
}

TEST(Loader, HeaderTooSmall) {
  EXPECT_EQ(refusal_of(fixture("small_header")),
            "plugin [" + fixture("small_header").string() +
                "]: plugin descriptor is 24 bytes, smaller than the ABI 1.0 hsdpm_plugin (56 bytes)");
}

TEST(Loader, UnknownMustUnderstandBit) {
  EXPECT_EQ(refusal_of(fixture("must_understand")),
            "plugin [" + fixture("must_understand").string() +
                "] (library 'fixture'), model 'fixture_drag': requires features this hsdpm does not "
                "implement (must-understand bits 0x10000000000); upgrade hsdpm");
}

TEST(Loader, MissingRequiredFunction) {
  EXPECT_EQ(refusal_of(fixture("missing_function")),
            "plugin [" + fixture("missing_function").string() +
                "] (library 'fixture'), model 'fixture_drag': missing required function drag.evaluate");
}

TEST(Loader, DuplicateModelNameInOneLibrary) {
  EXPECT_EQ(refusal_of(fixture("duplicate")),
            "plugin [" + fixture("duplicate").string() +
                "] (library 'fixture'): defines drag model 'fixture_drag' twice");
}

TEST(Loader, SchemaThatDoesNotParse) {
  const std::string message = refusal_of(fixture("bad_schema"));
  EXPECT_EQ(message.rfind("plugin [" + fixture("bad_schema").string() +
                              "] (library 'fixture'), model 'fixture_drag': parameter schema does not parse: ",
                          0),
            0u)
      << message;
}

TEST(Loader, LibraryWithNoModels) {
  EXPECT_EQ(refusal_of(fixture("no_models")),
            "plugin [" + fixture("no_models").string() + "] (library 'fixture'): contains no models");
}

TEST(Registry, ScanningRecordsRefusalsWithoutFailing) {
  Registry registry({HSDPM_TEST_FIXTURE_DIR});
  EXPECT_NE(registry.find(HSDPM_KIND_DRAG, "fixture_drag"), nullptr) << "the valid fixture is usable";
  // not_a_plugin, null_entry, wrong_major, small_header, must_understand, missing_function,
  // duplicate, bad_schema, no_models; the throwing fixture is valid (it throws only in create).
  EXPECT_EQ(registry.refusals().size(), 9u);
  for (const auto& r : registry.refusals()) EXPECT_FALSE(r.reason.empty()) << r.path;
}

TEST(Registry, DuplicateNameAcrossLibrariesOfOneFolderIsRefused) {
  Registry registry({fs::path(HSDPM_TEST_FIXTURE_DIR) / "twins"});
  EXPECT_EQ(registry.find(HSDPM_KIND_DRAG, "twin_drag"), nullptr) << "ambiguous: neither is used";
  ASSERT_EQ(registry.refusals().size(), 1u);
  EXPECT_NE(registry.refusals()[0].reason.find("duplicate drag model 'twin_drag': also defined by ["),
            std::string::npos)
      << registry.refusals()[0].reason;
}

TEST(Registry, EarlierFolderWinsAndLaterOneIsReportedShadowed) {
  TempDir first("first"), second("second");
  fs::copy_file(fixture("valid"), first.path / "hsdpm_one.so");
  fs::copy_file(fixture("valid"), second.path / "hsdpm_two.so");
  Registry registry({first.path, second.path});
  const auto* entry = registry.find(HSDPM_KIND_DRAG, "fixture_drag");
  ASSERT_NE(entry, nullptr);
  EXPECT_EQ(entry->library->path(), first.path / "hsdpm_one.so");
  ASSERT_EQ(registry.shadowed().size(), 1u);
  EXPECT_EQ(registry.shadowed()[0].by, first.path / "hsdpm_one.so");
}

TEST(Registry, CasePluginPathsComeFirst) {
  TempDir case_dir("case");
  fs::copy_file(fixture("valid"), case_dir.path / "hsdpm_case.so");
  Registry registry({HSDPM_TEST_FIXTURE_DIR});
  registry.set_case_plugin_paths({case_dir.path});
  ASSERT_EQ(registry.search_dirs().front(), case_dir.path);
  EXPECT_EQ(registry.find(HSDPM_KIND_DRAG, "fixture_drag")->library->path(), case_dir.path / "hsdpm_case.so");
}

TEST(Registry, EnvironmentPathPrecedesInstalledFolder) {
  TempDir env_dir("env");
  fs::copy_file(fixture("valid"), env_dir.path / "hsdpm_env.so");
  ::setenv("HSDPM_PLUGIN_PATH", (env_dir.path.string() + ":/nonexistent").c_str(), 1);
  const auto dirs = Registry::default_search_dirs();
  ::unsetenv("HSDPM_PLUGIN_PATH");
  ASSERT_GE(dirs.size(), 3u);
  EXPECT_EQ(dirs[0], env_dir.path);
  EXPECT_EQ(dirs[1], fs::path("/nonexistent"));
  EXPECT_EQ(dirs.back().filename(), "plugins") << "the installed folder comes last";
}

TEST(Registry, UnknownNameListsTheAvailableOnes) {
  Registry registry({HSDPM_TEST_PLUGIN_DIR, HSDPM_TEST_FIXTURE_DIR});
  try {
    registry.resolve(HSDPM_KIND_DRAG, "gidaspwo", ".", "drag.plugin");
    FAIL() << "resolved an unknown name";
  } catch (const hsdpm::InputError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind("drag.plugin: no drag plugin named 'gidaspwo'; available: ", 0), 0u) << message;
    EXPECT_NE(message.find("fixture_drag"), std::string::npos) << message;
    EXPECT_NE(message.find("gidaspow"), std::string::npos) << message;
  }
}

TEST(Registry, ResolveByFileListsThePathsTried) {
  Registry registry({HSDPM_TEST_FIXTURE_DIR});
  try {
    registry.resolve(HSDPM_KIND_DRAG, "hsdpm_missing.so", "/case/dir", "drag.plugin");
    FAIL() << "resolved a missing file";
  } catch (const hsdpm::InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "drag.plugin: plugin file 'hsdpm_missing.so' not found; tried: /case/dir/hsdpm_missing.so, " +
                  (fs::path(HSDPM_TEST_FIXTURE_DIR) / "hsdpm_missing.so").string());
  }
  const auto entry = registry.resolve(HSDPM_KIND_DRAG, fixture("valid").string(), "/", "drag.plugin");
  EXPECT_STREQ(entry.model->name, "fixture_drag");
  const auto picked = registry.resolve(HSDPM_KIND_DRAG, fixture("valid").string() + ":fixture_drag", "/", "drag.plugin");
  EXPECT_STREQ(picked.model->name, "fixture_drag");
  EXPECT_THROW(registry.resolve(HSDPM_KIND_COLLISION, fixture("valid").string(), "/", "collisions.particle_particle.plugin"),
               hsdpm::InputError);
}

TEST(Registry, ExplicitFileThatIsRefusedSaysWhy) {
  Registry registry({HSDPM_TEST_FIXTURE_DIR});
  try {
    registry.resolve(HSDPM_KIND_DRAG, fixture("wrong_major").string(), "/", "drag.plugin");
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_NE(std::string(e.what()).find("drag.plugin: plugin ["), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("built for plugin ABI 2.0"), std::string::npos);
  }
}

TEST(Instances, ExceptionsInCreateBecomeMessages) {
  Registry registry({HSDPM_TEST_FIXTURE_DIR});
  const auto* entry = registry.find(HSDPM_KIND_DRAG, "throwing_drag");
  ASSERT_NE(entry, nullptr);
  EXPECT_NO_THROW(hsdpm::plugin::DragLaw(*entry, {{"fail", "none"}}));
  const auto message_for = [&](const char* how) -> std::string {
    try {
      hsdpm::plugin::DragLaw law(*entry, {{"fail", how}});
    } catch (const hsdpm::InputError& e) {
      return e.what();
    }
    return "(created)";
  };
  EXPECT_NE(message_for("param").find("refused its parameters: /fail: asked to refuse"), std::string::npos);
  EXPECT_NE(message_for("runtime").find("constructor failed on purpose"), std::string::npos);
  EXPECT_NE(message_for("int").find("unknown exception in plugin"), std::string::npos);
}

// A library that crashes in its entry point is refused after a trial load in a child process;
// this process lives on, and the rest of the folder is usable (docs/abi.md, "Discovery").
TEST(Loader, CrashInTheEntryPointIsRefusedNotFatal) {
  const fs::path crashing = fs::path(HSDPM_TEST_FIXTURE_DIR) / "crash_in_entry" / "hsdpm_fixture_crash_in_entry.so";
  const std::string reason = refusal_of(crashing);
#if defined(__SANITIZE_ADDRESS__)
  // Under AddressSanitizer the crash ends the child either by the signal (the child's default
  // action) or through the sanitizer's own SIGSEGV handler, which reports it and exits with status 1,
  // depending on the sanitizer's options (ASAN_OPTIONS, e.g. allow_user_segv_handler).
  const std::string how = reason.find("exited with status 1") != std::string::npos ? "exited with status 1" : "crashed";
#else
  const std::string how = "crashed";
#endif
  EXPECT_EQ(reason, "plugin [" + crashing.string() + "]: " + how + " in its entry point hsdpm_plugin_entry" +
                        (how == "crashed" ? " with signal 11 (Segmentation fault)" : "") +
                        " (trial load in a child process)");
  EXPECT_EQ(refusal_of(crashing), reason) << "the verdict is kept for the process";

  TempDir dir("crash");
  fs::copy_file(crashing, dir.path / "hsdpm_crash.so");
  fs::copy_file(fixture("valid"), dir.path / "hsdpm_valid.so");
  Registry registry({dir.path});
  EXPECT_NE(registry.find(HSDPM_KIND_DRAG, "fixture_drag"), nullptr);
  ASSERT_EQ(registry.refusals().size(), 1u);
  EXPECT_NE(registry.refusals()[0].reason.find(how + " in its entry point"), std::string::npos);
}

// FIPS 180-4 test vectors: the digest recorded per library in case.resolved.json.
TEST(Sha256, KnownVectors) {
  EXPECT_EQ(hsdpm::plugin::sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(hsdpm::plugin::sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(hsdpm::plugin::sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(hsdpm::plugin::sha256_hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  TempDir dir("sha");
  std::ofstream(dir.path / "f", std::ios::binary) << std::string(200000, 'a');
  EXPECT_EQ(hsdpm::plugin::sha256_of_file(dir.path / "f"), hsdpm::plugin::sha256_hex(std::string(200000, 'a')));
  EXPECT_EQ(hsdpm::plugin::sha256_of_file(dir.path / "missing"), "");
}
