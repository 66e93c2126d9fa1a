// hsdpm/particles/placement.hpp - initial particle positions, sizes and velocities from a case.
#pragma once

#include <cmath>
#include <filesystem>
#include <vector>

#include <nlohmann/json.hpp>

#include "hsdpm/particles/particles.hpp"
#include "hsdpm/plugin/models.hpp"
#include "hsdpm/sdk/constants.hpp"

namespace hsdpm {

// The densest packing of disks (hexagonal), 0.9069: no placement can fill more of a region.
inline const double kDensestDiskPacking = kPi / (2.0 * std::sqrt(3.0));

// Fills `particles` from the resolved case (particles.count, density, seed, placement,
// initial_velocity; domain.width/height, periodic) with diameters sampled from `sizes`
// (seed particles.seed, stream 0, index = particle index).
//   random:  non-overlapping random loose packing in placement.region (default: the domain),
//            largest particles first, each at a uniformly random free position; an impossible
//            request (more than fit) is an InputError naming particles.count, never an endless loop;
//   lattice: square or hexagonal rows from the region's bottom-left corner;
//   deposit: a dense bed at rest on the region's floor by random sequential deposition (each
//            particle, in index order, falls from a random x (stream 1) and rolls down the particles
//            below to rest on two of them, a wall or the floor; contact distances grown by
//            placement.gap); needs gravity along -y and no periodic direction; a bed rising above
//            the region's top is an InputError naming particles.count (docs/model.md, "Preparing
//            the bed");
//   file:    CSV whose header row names the columns x, y, d [m] (required) and vx, vy [m/s]
//            (together) and omega [rad/s] (optional), in any order; one particle per row, blank
//            lines and lines starting with '#' skipped. Diameters come from the file (`sizes` is
//            not sampled); velocities too when it has vx, vy (initial_velocity.std must then be 0).
//            The rows must number particles.count, lie inside the domain and not overlap.
// Initial velocities: at rest, or Gaussian per component with std initial_velocity.std and the
// net momentum removed. All randomness comes from hsdpm::sdk::CounterRng: the same seed gives the
// same bed on every machine.
void place_particles(const nlohmann::json& resolved_case, const plugin::SizeDistribution& sizes,
                     Particles& particles);

// The diameters place_particles gives a bed of method "random", "lattice" or "deposit"
// (particles.count of them, seed particles.seed, stream 0); empty for method "file" (diameters
// from the file). Throws InputError for a sample that is not a finite positive number.
std::vector<double> sample_diameters(const nlohmann::json& resolved_case, const plugin::SizeDistribution& sizes);

// Writes the particles in the format placement method "file" reads (header x,y,d,vx,vy,omega;
// 17 significant digits, so reading it back gives the same doubles). Throws RunError if the file
// cannot be written.
void write_placement_csv(const Particles& particles, const std::filesystem::path& file);

}  // namespace hsdpm
