// checkpoint_state.hpp - what the systems of a run put into a checkpoint and take back from it
// (io/checkpoint.hpp; docs/running.md, "Checkpoints"): particles, the collision engine, the gas
// fields and the counters of summary.json. Every value goes in as its bits, so a resumed run
// continues bit for bit. Private to core/src/simulation.
#pragma once

#include <nlohmann/json.hpp>

#include "hsdpm/collisions/engine.hpp"
#include "hsdpm/gas/fields.hpp"
#include "hsdpm/io/checkpoint.hpp"
#include "hsdpm/particles/particles.hpp"
#include "hsdpm/plugin/models.hpp"
#include "hsdpm/simulation/gas_run.hpp"

namespace hsdpm::simulation::detail {

void save_particles(io::CheckpointData& data, const Particles& particles);
// Every array of Particles as saved (the count included). Throws RunError when one is missing.
void restore_particles(const io::CheckpointData& data, Particles& particles);

// The engine's state (EngineState), counters and clock.
void save_engine(io::CheckpointData& data, const CollisionEngine& engine);
void restore_engine(const io::CheckpointData& data, CollisionEngine& engine);

// The fields' arrays; restore throws RunError when the grid has another size.
void save_fields(io::CheckpointData& data, const gas::GasFields& fields);
void restore_fields(const io::CheckpointData& data, gas::GasFields& fields);

// The gas solver: its identity (`gas_solver`: model, library, version, whether it has state) and,
// for a solver with the state entry (ABI 1.2), its state as arrays/gas/solver_state (saved
// between steps, so the state the next step starts from).
void save_gas_solver(io::CheckpointData& data, const plugin::GasSolver& solver);
// After the solver's setup(). Throws InputError (exit 2) when the checkpoint's state cannot be put
// back: the checkpoint holds a state this solver has no entry for, or holds none while this solver
// keeps state across steps (it would start afresh and the run differ from an uninterrupted one),
// the state is of another plugin, or the plugin refuses it (its message).
void restore_gas_solver(const io::CheckpointData& data, plugin::GasSolver& solver);

nlohmann::json gas_stats_state(const GasStepStats& stats);
GasStepStats gas_stats_from(const nlohmann::json& state);

}  // namespace hsdpm::simulation::detail
