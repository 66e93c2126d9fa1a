// The ParaView snapshots (io/vtk.hpp): the files are read back here as ParaView reads them (the
// DataArray elements, their offsets into the raw appended block, 64-bit byte counts), and every
// array must hold the values it names, in VTK's order (for the gas: x fastest, interior cells
// only). The collection must list every snapshot with its time.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "hsdpm/gas/fields.hpp"
#include "hsdpm/gas/grid.hpp"
#include "hsdpm/io/vtk.hpp"
#include "hsdpm/particles/particles.hpp"
#include "io_test_particles.hpp"

namespace fs = std::filesystem;

namespace {

struct Array {
  std::string type;
  int components = 0;
  std::vector<uint8_t> bytes;
  template <class T>
  std::vector<T> as() const {
    std::vector<T> out(bytes.size() / sizeof(T));
    std::memcpy(out.data(), bytes.data(), out.size() * sizeof(T));
    return out;
  }
};

// The arrays of a VTK XML file with raw appended data, by name.
std::map<std::string, Array> read_arrays(const std::string& file) {
  std::map<std::string, Array> arrays;
  const size_t block = file.find("<AppendedData encoding=\"raw\">");
  EXPECT_NE(block, std::string::npos);
  if (block == std::string::npos) return arrays;
  const size_t data = file.find('_', block) + 1;  // the block starts after the underscore
  const std::string xml = file.substr(0, block);
  const std::regex element(
      "<DataArray type=\"(\\w+)\" Name=\"(\\w+)\" NumberOfComponents=\"(\\d+)\" format=\"appended\" offset=\"(\\d+)\"/>");
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), element); it != std::sregex_iterator(); ++it) {
    Array a;
    a.type = (*it)[1];
    a.components = std::stoi((*it)[3]);
    const size_t at = data + std::stoull((*it)[4]);
    uint64_t count = 0;
    std::memcpy(&count, file.data() + at, sizeof(count));
    EXPECT_LE(at + sizeof(count) + count, file.size()) << (*it)[2];
    a.bytes.assign(file.begin() + static_cast<std::ptrdiff_t>(at + sizeof(count)),
                   file.begin() + static_cast<std::ptrdiff_t>(at + sizeof(count) + count));
    arrays[(*it)[2]] = a;
  }
  EXPECT_NE(file.find("\n</AppendedData>\n</VTKFile>\n"), std::string::npos) << "the file ends complete";
  return arrays;
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

TEST(Vtk, ParticlesHoldTheirCentresSizesAndVelocities) {
  const hsdpm::Particles p = three_particles();
  const std::string file = hsdpm::io::particles_vtp(p);
  EXPECT_EQ(file.rfind("<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
                       "header_type=\"UInt64\">",
                       0),
            0u);
  EXPECT_NE(file.find("<Piece NumberOfPoints=\"3\" NumberOfVerts=\"3\""), std::string::npos);
  const auto arrays = read_arrays(file);
  ASSERT_EQ(arrays.size(), 7u);
  const auto points = arrays.at("Points").as<double>();
  const auto velocity = arrays.at("velocity").as<double>();
  ASSERT_EQ(points.size(), 9u);
  ASSERT_EQ(velocity.size(), 9u);
  EXPECT_EQ(arrays.at("Points").components, 3);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(points[3 * i], p.r[0][i]);
    EXPECT_EQ(points[3 * i + 1], p.r[1][i]);
    EXPECT_EQ(points[3 * i + 2], 0.0);
    EXPECT_EQ(velocity[3 * i], p.v[0][i]);
    EXPECT_EQ(velocity[3 * i + 1], p.v[1][i]);
    EXPECT_EQ(velocity[3 * i + 2], 0.0);
  }
  EXPECT_EQ(arrays.at("diameter").as<double>(), p.d);
  EXPECT_EQ(arrays.at("angular_velocity").as<double>(), p.w[0]);
  EXPECT_EQ(arrays.at("id").as<int64_t>(), (std::vector<int64_t>{0, 1, 2}));
  EXPECT_EQ(arrays.at("connectivity").as<int64_t>(), (std::vector<int64_t>{0, 1, 2}));
  EXPECT_EQ(arrays.at("offsets").as<int64_t>(), (std::vector<int64_t>{1, 2, 3})) << "one vertex per point";
}

TEST(Vtk, GasCellsInVtkOrderWithGaugePressureAndCentredVelocity) {
  const hsdpm::gas::GasGrid grid(3, 2, 0.3, 0.4, 0.01);
  hsdpm::gas::GasFields f(grid);
  const double p_out = 1e5;
  for (int j = -1; j <= 2; ++j)
    for (int i = -1; i <= 3; ++i) {
      f.p[grid.c(i, j)] = p_out + 10.0 * i + 100.0 * j;
      f.eps[grid.c(i, j)] = 0.4 + 0.01 * i + 0.1 * j;
      f.rho_g[grid.c(i, j)] = 1.2;
    }
  for (int j = -1; j <= 2; ++j)
    for (int i = 0; i <= 3; ++i) f.u[grid.fx(i, j)] = static_cast<double>(i);  // u = i on the west face of cell i
  for (int j = 0; j <= 2; ++j)
    for (int i = -1; i <= 3; ++i) f.v[grid.fy(i, j)] = 2.0 * j;  // v = 2 j on the south face of row j
  const std::string file = hsdpm::io::gas_vtr(grid, hsdpm::gas::interior_cell_values(grid, f, p_out));
  EXPECT_NE(file.find("<RectilinearGrid WholeExtent=\"0 3 0 2 0 0\">"), std::string::npos);
  const auto arrays = read_arrays(file);
  const auto eps = arrays.at("void_fraction").as<double>();
  const auto pressure = arrays.at("pressure").as<double>();
  const auto velocity = arrays.at("gas_velocity").as<double>();
  ASSERT_EQ(eps.size(), 6u) << "interior cells only";
  ASSERT_EQ(velocity.size(), 18u);
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 3; ++i) {
      const size_t k = static_cast<size_t>(i + 3 * j);  // x fastest
      EXPECT_DOUBLE_EQ(eps[k], 0.4 + 0.01 * i + 0.1 * j);
      EXPECT_DOUBLE_EQ(pressure[k], 10.0 * i + 100.0 * j) << "gauge, relative to the outlet";
      EXPECT_DOUBLE_EQ(velocity[3 * k], i + 0.5) << "mean of the west and east faces";
      EXPECT_DOUBLE_EQ(velocity[3 * k + 1], 2.0 * j + 1.0) << "mean of the south and north faces";
      EXPECT_EQ(velocity[3 * k + 2], 0.0);
    }
  EXPECT_EQ(arrays.at("gas_density").as<double>(), std::vector<double>(6, 1.2));
  const auto xs = arrays.at("XCoordinates").as<double>();
  const auto ys = arrays.at("YCoordinates").as<double>();
  ASSERT_EQ(xs.size(), 4u);
  ASSERT_EQ(ys.size(), 3u);
  for (int i = 0; i <= 3; ++i) EXPECT_DOUBLE_EQ(xs[i], 0.1 * i);
  for (int j = 0; j <= 2; ++j) EXPECT_DOUBLE_EQ(ys[j], 0.2 * j);
  EXPECT_EQ(arrays.at("ZCoordinates").as<double>(), std::vector<double>{0.0});
}

TEST(Vtk, SeriesNumbersItsFilesAndListsThemWithTheirTimes) {
  const fs::path dir = fs::temp_directory_path() / ("hsdpm_vtk_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  hsdpm::io::VtkSeries series(dir, "particles", "vtp");
  series.write(0.0, "first");
  series.write(0.05, "second");
  EXPECT_EQ(series.size(), 2u);
  EXPECT_EQ(series.last_time(), 0.05);
  EXPECT_EQ(slurp(dir / "particles_000000.vtp"), "first");
  EXPECT_EQ(slurp(dir / "particles_000001.vtp"), "second");
  const std::string collection = slurp(dir / "particles.pvd");
  EXPECT_NE(collection.find("<DataSet timestep=\"0\" part=\"0\" file=\"particles_000000.vtp\"/>"), std::string::npos)
      << collection;
  EXPECT_NE(collection.find("<DataSet timestep=\"0.050000000000000003\" part=\"0\" file=\"particles_000001.vtp\"/>"),
            std::string::npos)
      << collection;
  EXPECT_FALSE(fs::exists(dir / "particles.pvd.tmp"));
  fs::remove_all(dir);
}
