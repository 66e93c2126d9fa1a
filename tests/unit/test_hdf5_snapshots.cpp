// snapshots.h5 (io/hdf5_snapshots.hpp), read back with the HDF5 C library as h5py reads it: every
// dataset has the documented shape, the snapshots along the first axis, and holds the values it
// names (the gas in rows from the bottom, x fastest, interior cells only).
#include <gtest/gtest.h>

#include <hdf5.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "hsdpm/gas/fields.hpp"
#include "hsdpm/gas/grid.hpp"
#include "hsdpm/io/hdf5_snapshots.hpp"
#include "hsdpm/particles/particles.hpp"
#include "io_test_particles.hpp"

namespace fs = std::filesystem;

namespace {

struct Dataset {
  std::vector<hsize_t> shape;
  std::vector<double> values;
};

Dataset read(const fs::path& file, const char* name) {
  Dataset out;
  const hid_t f = H5Fopen(file.string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(f, 0) << file;
  const hid_t set = H5Dopen2(f, name, H5P_DEFAULT);
  EXPECT_GE(set, 0) << name;
  if (set >= 0) {
    const hid_t space = H5Dget_space(set);
    out.shape.resize(static_cast<size_t>(H5Sget_simple_extent_ndims(space)));
    H5Sget_simple_extent_dims(space, out.shape.data(), nullptr);
    hsize_t n = 1;
    for (hsize_t d : out.shape) n *= d;
    out.values.resize(n);
    if (n > 0) {
      EXPECT_GE(H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.values.data()), 0);
    }
    H5Sclose(space);
    H5Dclose(set);
  }
  H5Fclose(f);
  return out;
}

class Hdf5Snapshots : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hsdpm_h5_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

}  // namespace

TEST_F(Hdf5Snapshots, ParticlesAndGasAlongTheSnapshotAxis) {
  hsdpm::Particles p = three_particles();
  const hsdpm::gas::GasGrid grid(3, 2, 0.3, 0.4, 0.01);
  hsdpm::gas::GasFields f(grid);
  for (int j = -1; j <= 2; ++j)
    for (int i = -1; i <= 3; ++i) {
      f.p[grid.c(i, j)] = 1e5 + 10.0 * i + 100.0 * j;
      f.eps[grid.c(i, j)] = 0.5;
      f.rho_g[grid.c(i, j)] = 1.2;
    }
  const fs::path file = dir_ / "snapshots.h5";
  {
    hsdpm::io::Hdf5Snapshots h5(file, &p, &grid);
    const hsdpm::gas::CellValues first = hsdpm::gas::interior_cell_values(grid, f, 1e5);
    h5.write(0.0, &p, &first);
    for (size_t i = 0; i < 3; ++i) p.r[0][i] += 0.5;
    f.eps[grid.c(2, 1)] = 0.25;
    const hsdpm::gas::CellValues second = hsdpm::gas::interior_cell_values(grid, f, 1e5);
    h5.write(0.05, &p, &second);
    EXPECT_EQ(h5.size(), 2u);
  }
  const Dataset time = read(file, "time");
  EXPECT_EQ(time.shape, (std::vector<hsize_t>{2}));
  EXPECT_EQ(time.values, (std::vector<double>{0.0, 0.05}));
  EXPECT_EQ(read(file, "particles/diameter").values, p.d);
  const Dataset x = read(file, "particles/x");
  EXPECT_EQ(x.shape, (std::vector<hsize_t>{2, 3}));
  EXPECT_EQ(x.values, (std::vector<double>{0.0, 0.1, 0.2, 0.5, 0.6, 0.7}));
  EXPECT_EQ(read(file, "particles/vy").values, (std::vector<double>{0, -1, -2, 0, -1, -2}));
  EXPECT_EQ(read(file, "particles/omega").values, std::vector<double>(6, 3.0));
  const Dataset eps = read(file, "gas/void_fraction");
  EXPECT_EQ(eps.shape, (std::vector<hsize_t>{2, 2, 3})) << "(snapshot, row from the bottom, column)";
  EXPECT_EQ(eps.values[6 + 3 * 1 + 2], 0.25) << "snapshot 1, row 1, column 2";
  EXPECT_EQ(eps.values[3 * 1 + 2], 0.5) << "snapshot 0 is unchanged";
  const Dataset pressure = read(file, "gas/pressure");
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(pressure.values[3 * j + i], 10.0 * i + 100.0 * j) << "gauge";
  EXPECT_EQ(read(file, "gas/x_faces").values.size(), 4u);
  EXPECT_EQ(read(file, "gas/y_faces").values.size(), 3u);
  EXPECT_EQ(read(file, "gas/gas_velocity_y").shape, (std::vector<hsize_t>{2, 2, 3}));
}

TEST_F(Hdf5Snapshots, AGranularRunHasNoGasGroup) {
  hsdpm::Particles p;
  p.resize(2);
  for (size_t i = 0; i < 2; ++i) p.set_size(i, 0.002, 2500.0);
  const fs::path file = dir_ / "snapshots.h5";
  {
    hsdpm::io::Hdf5Snapshots h5(file, &p, nullptr);
    h5.write(0.0, &p, nullptr);
  }
  EXPECT_EQ(read(file, "particles/y").shape, (std::vector<hsize_t>{1, 2}));
  const hid_t f = H5Fopen(file.string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_LE(H5Lexists(f, "gas", H5P_DEFAULT), 0);
  H5Fclose(f);
}

TEST_F(Hdf5Snapshots, AFileThatCannotBeCreatedIsARunError) {
  hsdpm::Particles p;
  EXPECT_THROW(hsdpm::io::Hdf5Snapshots(dir_ / "missing_folder" / "snapshots.h5", &p, nullptr), std::exception);
}
