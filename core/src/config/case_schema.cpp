// case_schema.cpp - the schema of a case file: every key of the case file contract (docs/config.md),
// declared once with type, unit, default, range and description.
//
// The validator (schema.cpp), the cross-key checks (case.cpp) and the reference docs/config.md
// (docs.cpp) all read this one declaration. Closure slots are written here as {"x-closure": KIND,
// "description": ...} only; expand_shared_shapes() gives each the common slot shape
// {"plugin": string, "params": object (default {})}, and each {"x-time-table": true} value the
// shape "a number or a table [[t, u], ...]", so those shapes are declared once too.
#include <string>

#include "hsdpm/config/case.hpp"
#include "hsdpm/schema/schema.hpp"

namespace hsdpm::config {

namespace {

// Units are written as in the SI brochure with ^ for powers; "1" marks a dimensionless number.
const char* const kCaseSchema = R"json(
{
  "type": "object",
  "additionalProperties": false,
  "description": "One simulation of a 2D gas-fluidized bed (or a granular-only run). SI units everywhere; relative paths are relative to the case file's folder.",
  "required": ["domain", "time", "particles", "collisions"],
  "properties": {
    "name": {
      "type": "string",
      "description": "Name of the case (run directory, study summary). Default: the case file's name without its extension (\"case\" for a case built in memory)."
    },
    "description": {
      "type": "string",
      "default": "",
      "description": "Free text saying what the case is (source, purpose); copied to case.resolved.json, not used by the simulation."
    },
    "domain": {
      "type": "object",
      "additionalProperties": false,
      "description": "The rectangular bed: x across, y up, the origin at the bottom-left corner.",
      "required": ["width", "height"],
      "properties": {
        "width": {"type": "number", "exclusiveMinimum": 0, "x-units": "m", "description": "Width of the bed (x)."},
        "height": {"type": "number", "exclusiveMinimum": 0, "x-units": "m", "description": "Height of the bed (y)."},
        "depth": {
          "type": ["number", "null"], "exclusiveMinimum": 0, "default": null, "x-units": "m",
          "description": "Depth D of the 2D bed, used for the cell volumes dx dy D (docs/model.md, \"Bed depth\"): a property of the bed, so cases that are compared should state the same depth. Required for a polydisperse bed with a gas phase; null: the particle diameter of a monodisperse bed (1 m in a run without particles, where nothing depends on it)."
        },
        "periodic": {
          "type": "array", "items": {"type": "boolean"}, "minItems": 2, "maxItems": 2, "default": [false, false],
          "description": "[x, y]: whether the bed is periodic in that direction (no walls there)."
        }
      }
    },
    "gravity": {
      "type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2, "default": [0, -9.81],
      "x-units": "m/s^2", "description": "Gravitational acceleration [gx, gy]."
    },
    "time": {
      "type": "object",
      "additionalProperties": false,
      "description": "The time step and the simulated time.",
      "required": ["end"],
      "properties": {
        "step": {"type": "number", "exclusiveMinimum": 0, "default": 0.0001, "x-units": "s", "description": "Time step dt of the gas phase and of the particle forces (constant)."},
        "end": {"type": "number", "minimum": 0, "x-units": "s", "description": "Simulated time at which the run ends (after any settling stage, which restarts time at 0); `hsdpm run --end-time` overrides it."}
      }
    },
    "particles": {
      "type": "object",
      "additionalProperties": false,
      "description": "The particles: spheres whose centres move in the plane.",
      "required": ["count", "density", "size_distribution"],
      "properties": {
        "count": {"type": "integer", "minimum": 0, "description": "Number of particles (with placement method \"file\": must equal the rows of the file)."},
        "density": {"type": "number", "exclusiveMinimum": 0, "x-units": "kg/m^3", "description": "Particle material density rho_p."},
        "seed": {"type": "integer", "minimum": 0, "default": 1, "description": "Seed of every random choice of the case (diameters, placement, initial velocities): the same seed gives the same run."},
        "size_distribution": {"x-closure": "size_distribution", "description": "The particle size distribution the diameters are sampled from, e.g. {\"plugin\": \"uniform\", \"params\": {\"diameter\": 0.004}}."},
        "placement": {
          "type": "object",
          "additionalProperties": false,
          "default": {"method": "random"},
          "description": "Initial positions of the particles.",
          "properties": {
            "method": {
              "type": "string", "enum": ["random", "lattice", "deposit", "file"], "default": "random",
              "description": "\"random\": non-overlapping random loose packing in the region; \"lattice\": regular rows filling the region from its bottom-left corner; \"deposit\": a dense bed at rest on the region's floor, built geometrically (random sequential deposition: each particle, in turn, falls straight down from a random x and rolls down the particles below to a stable rest on two of them, a wall or the floor; no collisions; gravity along -y, no periodic direction; docs/model.md \"Preparing the bed\"); \"file\": positions read from a CSV file."
            },
            "region": {
              "type": "array", "minItems": 2, "maxItems": 2, "x-units": "m",
              "items": {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2},
              "description": "Rectangle [[x0, y0], [x1, y1]] (bottom-left, top-right) inside the domain that holds the particle centres (methods random, lattice and deposit: a deposit fills it from its bottom edge, between its sides, and must not rise above its top). Default: the whole domain (filled in by hsdpm)."
            },
            "spacing": {
              "type": ["number", "null"], "exclusiveMinimum": 0, "x-units": "m",
              "description": "Distance between neighbouring lattice sites (method lattice); null or absent: 1.01 times the largest particle diameter."
            },
            "arrangement": {
              "type": "string", "enum": ["square", "hexagonal"],
              "description": "Lattice arrangement (method lattice; default \"square\"): square rows, or rows shifted by half a spacing and 0.866 spacing apart."
            },
            "gap": {
              "type": "number", "minimum": 0, "maximum": 0.5, "x-units": "1",
              "description": "Method deposit: the gap left between touching neighbours, and between a particle and a wall or the floor, relative to the sum of their radii (to the radius at a wall): the same packing expanded, so that the bed starts without contacts; 0 (the default, filled in by hsdpm): the disks touch (to 1e-9 relative)."
            },
            "path": {
              "type": "string",
              "description": "CSV file (method file; relative to the case file; hsdpm stores it as an absolute path): a header row naming the columns, then one particle per row. Columns x, y, d [m] are required; vx, vy [m/s] (together) and omega [rad/s] are optional; any order; blank lines and lines starting with # are skipped. Diameters come from the file (the size distribution is not sampled); velocities too when it has vx, vy (initial_velocity.std must then be 0), else as set by initial_velocity. The rows must number particles.count, lie inside the domain and not overlap."
            }
          }
        },
        "initial_velocity": {
          "type": "object",
          "additionalProperties": false,
          "default": {},
          "description": "Initial particle velocities: Gaussian per component with zero net momentum.",
          "properties": {
            "std": {"type": "number", "minimum": 0, "default": 0, "x-units": "m/s", "description": "Standard deviation of each velocity component (0: at rest)."}
          }
        }
      }
    },
    "collisions": {
      "type": "object",
      "additionalProperties": false,
      "description": "Collision models (hard-sphere binary collisions; a wall is a body of infinite mass).",
      "required": ["particle_particle", "particle_wall"],
      "properties": {
        "particle_particle": {"x-closure": "collision", "description": "Collision model between two particles, e.g. {\"plugin\": \"wang_mason\", \"params\": {\"restitution\": 0.9, \"friction\": 0.3}}."},
        "particle_wall": {"x-closure": "collision", "description": "Collision model between a particle and a wall."},
        "contact_duration": {
          "type": "number", "minimum": 0, "default": 1e-05, "x-units": "s",
          "x-reference": "S. Luding, S. McNamara, How to handle the inelastic collapse of a dissipative hard-sphere gas with the TC model, Granular Matter 1 (1998) 113-128",
          "description": "Contact duration t_c of the TC model (Luding & McNamara 1998): a collision is elastic and frictionless if either partner collided less than t_c ago (prevents inelastic collapse); 0: off."
        },
        "neighbor_skin": {
          "type": ["number", "null"], "exclusiveMinimum": 0, "default": null, "x-units": "m",
          "description": "Skin of the collision engine's neighbour lists (larger: fewer rebuilds, more candidate pairs); null: half the largest particle diameter."
        },
        "max_collisions_per_particle_step": {
          "type": "integer", "minimum": 1, "default": 10000,
          "description": "Guard against inelastic collapse and runaway event loops: the run fails (exit 1) when one particle collides more often than this within one time step."
        },
        "check_invariants": {
          "type": "boolean", "default": false,
          "description": "Check after every time step that no particles overlap, all are inside the box and the state is finite, and at every collision that the two bodies touch and do not recede (slow; always on in debug builds)."
        }
      }
    },
    "gas": {
      "type": ["object", "null"],
      "additionalProperties": false,
      "default": null,
      "description": "The gas phase on a staggered grid over the domain; null: a granular-only run (no gas, no drag).",
      "required": ["solver", "cells"],
      "properties": {
        "solver": {"x-closure": "gas_solver", "description": "The gas-phase solver."},
        "cells": {
          "type": "array", "items": {"type": "integer", "minimum": 1}, "minItems": 2, "maxItems": 2,
          "description": "Number of gas cells [nx, ny]."
        },
        "viscosity": {"type": "number", "exclusiveMinimum": 0, "default": 1.8e-05, "x-units": "Pa s", "description": "Dynamic viscosity mu_g of the gas."},
        "temperature": {"type": "number", "exclusiveMinimum": 0, "default": 293.15, "x-units": "K", "description": "Gas temperature (isothermal; with molar_mass gives the density by the ideal gas law)."},
        "molar_mass": {"type": "number", "exclusiveMinimum": 0, "default": 0.028965, "x-units": "kg/mol", "description": "Molar mass of the gas (air: 0.028965)."},
        "outlet_pressure": {"type": "number", "exclusiveMinimum": 0, "default": 101325, "x-units": "Pa", "description": "Absolute pressure at the top outlet; pressure probes report the gauge pressure relative to it."},
        "walls": {"type": "string", "enum": ["no_slip", "free_slip"], "default": "no_slip", "description": "Gas boundary condition at the side walls."},
        "inlet": {
          "type": "object",
          "additionalProperties": false,
          "default": {},
          "description": "Gas inflow through the bottom plate.",
          "properties": {
            "velocity": {
              "default": 0, "x-units": "m/s", "x-time-table": true,
              "description": "Background superficial gas velocity through the bottom: a number, or a table [[t, u], ...] interpolated linearly in time (times in s, strictly increasing; the first and last values hold before and after)."
            },
            "jets": {
              "type": "array",
              "default": [],
              "description": "Nozzles in the bottom plate; over its x range a jet's velocity replaces the background velocity.",
              "items": {
                "type": "object",
                "additionalProperties": false,
                "description": "One nozzle.",
                "required": ["x", "velocity"],
                "properties": {
                  "x": {
                    "type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2, "x-units": "m",
                    "description": "The nozzle's extent [x0, x1] along the bottom, inside [0, domain.width]."
                  },
                  "velocity": {
                    "x-units": "m/s", "x-time-table": true,
                    "description": "Superficial gas velocity through the nozzle: a number or a table [[t, u], ...] as for gas.inlet.velocity."
                  }
                }
              }
            }
          }
        }
      }
    },
    "drag": {
      "type": ["object", "null"],
      "x-closure": "drag",
      "default": null,
      "description": "The drag law (gas-particle momentum exchange); required when gas is given, ignored when gas is null."
    },
    "coupling": {
      "type": "object",
      "additionalProperties": false,
      "default": {},
      "description": "How particles and gas exchange void fraction and momentum (docs/model.md, section Coupling options).",
      "properties": {
        "void_fraction": {
          "type": "string", "enum": ["hoomans", "volume"], "default": "hoomans",
          "description": "\"hoomans\": 2D area fraction converted to 3D, eps = 1 - 0.857383 (1 - eps_2D)^(3/2), as in the paper; \"volume\": eps = 1 - sum V_p / (dx dy D)."
        },
        "source": {
          "type": "string", "enum": ["particle", "two_fluid"], "default": "particle",
          "description": "Momentum source of the gas: \"particle\": the sum of the particle drag forces (momentum conserved exactly); \"two_fluid\": beta (u - v_mean) per cell."
        },
        "integration": {
          "type": "string", "enum": ["explicit", "semi_implicit"], "default": "explicit",
          "description": "Particle velocity update from the forces: \"explicit\" first order (the paper); \"semi_implicit\" treats the drag implicitly (stiff drag of small particles)."
        },
        "min_void_fraction": {
          "type": "number", "exclusiveMinimum": 0, "exclusiveMaximum": 1, "default": 0.2,
          "description": "Lower clamp of the cell void fraction passed to the drag law and the gas solver."
        }
      }
    },
    "initialization": {
      "type": "object",
      "additionalProperties": false,
      "default": {},
      "description": "Stages before the run proper.",
      "properties": {
        "settle": {
          "type": "object",
          "additionalProperties": false,
          "required": ["duration"],
          "description": "Pour and settle the particles first (absent: no settling); the run's time then restarts at 0. docs/model.md \"Preparing the bed\" says what each key does and what it costs.",
          "properties": {
            "gas_velocity": {"type": "number", "default": 0, "x-units": "m/s", "description": "Uniform superficial gas velocity through the bottom while settling (e.g. u_mf)."},
            "duration": {"type": "number", "exclusiveMinimum": 0, "x-units": "s", "description": "Longest simulated time of the settling stage; with rest it ends earlier, once the bed is at rest."},
            "time_step": {"type": ["number", "null"], "exclusiveMinimum": 0, "default": null, "x-units": "s", "description": "Time step while settling; null: time.step. A bed at rest without gas flow collides again at every step's gravity kick, so a larger step saves collisions (3.3x at 1e-3 s against 1e-4 s); a bed at gas_velocity near u_mf is never at rest, collides as often per second at any step, and a larger step only widens the neighbour lists (docs/model.md)."},
            "damping": {
              "type": ["object", "null"],
              "additionalProperties": false,
              "default": {"time": 0.05, "release": 0.1},
              "description": "Damp the particles while settling but for the stage's last `release` seconds: between steps every velocity and spin relaxes towards 0 with `time`, as in a viscous liquid, so the pour reaches the bed at about |g| x time and the bed forms with fewer collisions; undamped at the end, the gas brings the bed to its state at gas_velocity. null: no damping (the settle before this key existed).",
              "properties": {
                "time": {"type": "number", "exclusiveMinimum": 0, "default": 0.05, "x-units": "s", "description": "Relaxation time of the velocities and spins."},
                "release": {"type": "number", "minimum": 0, "default": 0.1, "x-units": "s", "description": "The last part of the stage, without damping (all of a stage no longer than it; a stage that ends at rest earlier may end damped)."},
                "contact_duration": {"type": "number", "minimum": 0, "x-units": "s", "description": "Contact duration of the TC model (as collisions.contact_duration) in the damped steps; absent: collisions.contact_duration. A longer one makes the pour's collisions in quick succession elastic, so the bed collapses with fewer of them (1e-4 s: the bubble beds' settles with 2.4 to 2.9 times fewer collisions); the undamped end and the run proper keep collisions.contact_duration (docs/model.md, \"Preparing the bed\")."}
              }
            },
            "rest": {
              "type": ["object", "null"],
              "additionalProperties": false,
              "default": null,
              "description": "End the stage when the bed is at rest: its kinetic energy per particle (translation and spin) below kinetic_energy x <m |g| d> at the end of every step for window seconds. A bed without gas flow comes to rest; one at u_mf keeps moving (about 0.1 to 1 m g d) and settles for the whole duration. null: settle for the whole duration.",
              "properties": {
                "kinetic_energy": {"type": "number", "exclusiveMinimum": 0, "default": 0.01, "x-units": "1", "description": "Threshold of the kinetic energy per particle, as a fraction of the mean m |g| d (the energy to lift a particle by its diameter); keep it above the energy each step's gravity kick leaves in a bed at rest, at most |g| dt^2 / (2 d) (measured 1.7e-3 for 0.85 mm particles at dt = 1e-3 s)."},
                "window": {"type": "number", "minimum": 0, "default": 0.02, "x-units": "s", "description": "How long the energy must stay below the threshold."}
              }
            }
          }
        }
      }
    },
    "output": {
      "type": "object",
      "additionalProperties": false,
      "default": {},
      "description": "What a run writes into its run directory.",
      "properties": {
        "probes": {
          "type": "array",
          "default": [],
          "description": "Point probes of gas quantities, written to probes.csv (needs a gas phase; docs/gas-runs.md says how they interpolate).",
          "items": {
            "type": "object",
            "additionalProperties": false,
            "description": "One probe.",
            "required": ["name", "quantity", "position"],
            "properties": {
              "name": {"type": "string", "description": "Column name in probes.csv (unique, not \"time\")."},
              "quantity": {
                "type": "string", "enum": ["pressure", "void_fraction", "gas_velocity_x", "gas_velocity_y"],
                "description": "\"pressure\": gauge pressure relative to gas.outlet_pressure [Pa]; \"void_fraction\" [1]; \"gas_velocity_x\", \"gas_velocity_y\": interstitial gas velocity [m/s]; interpolated to the position."
              },
              "position": {
                "type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2, "x-units": "m",
                "description": "[x, y] inside the domain."
              }
            }
          }
        },
        "probe_interval": {"type": "number", "exclusiveMinimum": 0, "default": 0.001, "x-units": "s", "description": "Interval between rows of probes.csv."},
        "energy_interval": {"type": "number", "exclusiveMinimum": 0, "default": 0.01, "x-units": "s", "description": "Interval between rows of energy.csv."},
        "snapshot_interval": {"type": ["number", "null"], "exclusiveMinimum": 0, "default": 0.05, "x-units": "s", "description": "Interval between snapshots (VTK files, snapshots.h5); null: none."},
        "checkpoint_interval": {"type": ["number", "null"], "exclusiveMinimum": 0, "default": 0.1, "x-units": "s", "description": "Simulated time between checkpoints (checkpoint.h5, from which hsdpm run --resume continues the run bit for bit), on the clock of the settling stage and then of the run; a run also writes one at its end and when interrupted. null: only those. A SIGKILL loses at most the work since the last checkpoint. The default costs under 1% of a run of the 40,000-particle bubble bed (docs/performance.md)."},
        "formats": {
          "type": "array", "items": {"type": "string", "enum": ["csv", "vtk", "hdf5"]}, "default": ["csv", "vtk"],
          "description": "Output formats: \"csv\" (probes.csv, energy.csv), \"vtk\" (ParaView snapshots), \"hdf5\" (snapshots.h5)."
        }
      }
    },
    "analysis": {
      "type": "object",
      "additionalProperties": false,
      "default": {},
      "description": "The analysis of the run's outputs written into the run directory at the end of a completed run (docs/analysis.md): probe statistics and spectra, bubbles and their tracks, bed height, time-averaged fields. `hsdpm analyze RUN_DIR` repeats it on a finished run.",
      "properties": {
        "enabled": {"type": "boolean", "default": true, "description": "Whether `hsdpm run` analyses the run when it completes (false: only `hsdpm analyze` does)."},
        "windows": {
          "type": ["array", "null"], "default": null, "x-units": "s",
          "items": {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2},
          "description": "Time windows [[t0, t1], ...] (t0 < t1, inside the run) of the probe statistics and spectra; null: one window over the whole run."
        },
        "spectrum_segment": {
          "type": ["number", "null"], "exclusiveMinimum": 0, "default": null, "x-units": "s",
          "description": "Segment length of the Welch spectra (spectra.csv), which sets their frequency resolution 1 / segment; at most the window. null: the largest power of two of samples not above a quarter of the window (at least 7 segments; 0.49 Hz bins over 10 s at 1 ms)."
        },
        "bubble_threshold": {
          "type": "number", "exclusiveMinimum": 0, "maximum": 1, "default": 0.8, "x-units": "1",
          "description": "A cell whose void fraction (3D-equivalent, as coupling.void_fraction converts it) is at least this is part of a bubble."
        },
        "grid": {
          "type": "string", "enum": ["fine", "gas"], "default": "fine",
          "description": "The grid of bubbles.csv and bubble_tracks.csv: \"fine\", the analysis grid of cell_size; \"gas\", the gas grid (a run without gas always uses the analysis grid). analysis.json counts the bubbles on both."
        },
        "cell_size": {
          "type": "number", "exclusiveMinimum": 0, "default": 2, "x-units": "mean particle diameters",
          "description": "Cell size of the analysis grid (square cells, as many whole cells as fit the domain), in number-mean particle diameters."
        },
        "min_bubble_diameter": {
          "type": "number", "minimum": 0, "default": 4, "x-units": "mean particle diameters",
          "description": "Void regions of smaller equivalent diameter sqrt(4 A / pi) are not bubbles: ignored and counted (a loose packing's gaps)."
        },
        "match_distance": {
          "type": "number", "exclusiveMinimum": 0, "default": 1.5, "x-units": "equivalent diameters",
          "description": "Tracking: a bubble that shares no cell with any bubble of the previous snapshot continues the nearest one within this many (larger) equivalent diameters."
        },
        "bed_void_fraction": {
          "type": "number", "exclusiveMinimum": 0, "exclusiveMaximum": 1, "default": 0.8, "x-units": "1",
          "description": "Bed height from the void fraction: the height below which the horizontally averaged void fraction of the analysis grid is below this (searched from the top)."
        }
      }
    },
    "plugin_paths": {
      "type": "array", "items": {"type": "string"}, "default": [],
      "description": "Folders searched for plugins before HSDPM_PLUGIN_PATH and the installed folder (relative to the case file; stored as absolute paths)."
    },
    "provenance": {
      "type": "object",
      "description": "Written by hsdpm into case.resolved.json: hsdpm version, the build (compiler; whether compiled for the build machine's CPU, whose results differ from a portable build's at round-off), case file, overrides, and per closure slot the model, library, version, file, the SHA-256 of the file and reference (a rerun of a case.resolved.json warns when a library is another file or its contents changed). Ignored (replaced) on input."
    }
  }
}
)json";

// A value that may vary in time: a constant, or a table [[t, value], ...] interpolated linearly.
template <class Json>
Json time_table_shape() {
  return Json::parse(R"json([
    {"type": "number", "description": "a constant velocity"},
    {"type": "array", "minItems": 1, "description": "a table [[t, u], ...]",
     "items": {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2}}
  ])json");
}

// Gives every {"x-closure": KIND} schema the common slot shape and every {"x-time-table": true}
// one the time-table shape; works on json and ordered_json.
template <class Json>
void expand_shared_shapes(Json& schema) {
  if (!schema.is_object()) return;
  if (schema.contains("x-time-table")) {
    schema.erase("x-time-table");
    schema["anyOf"] = time_table_shape<Json>();
    return;
  }
  if (schema.contains("x-closure")) {
    const std::string kind = schema["x-closure"].template get<std::string>();
    if (!schema.contains("type")) schema["type"] = "object";
    schema["additionalProperties"] = false;
    schema["required"] = Json::array({"plugin"});
    Json plugin = Json::object();
    plugin["type"] = "string";
    plugin["description"] = "Name of a " + kind +
                            " model (hsdpm plugins lists them), or a path to a plugin library "
                            "(relative to the case file), optionally followed by :model.";
    Json params = Json::object();
    params["type"] = "object";
    params["default"] = Json::object();
    params["description"] = "Parameters of the model, validated against the model's own schema "
                            "(hsdpm plugins describe NAME).";
    Json properties = Json::object();
    properties["plugin"] = plugin;
    properties["params"] = params;
    schema["properties"] = properties;
    return;
  }
  for (const char* key : {"properties"}) {
    if (schema.contains(key)) {
      for (auto& child : schema[key]) expand_shared_shapes(child);
    }
  }
  if (schema.contains("items")) expand_shared_shapes(schema["items"]);
  if (schema.contains("anyOf")) {
    for (auto& child : schema["anyOf"]) expand_shared_shapes(child);
  }
}

}  // namespace

const json& case_schema() {
  static const json schema = [] {
    json s = json::parse(kCaseSchema);
    expand_shared_shapes(s);
    return s;
  }();
  return schema;
}

const nlohmann::ordered_json& case_schema_in_order() {
  static const nlohmann::ordered_json schema = [] {
    nlohmann::ordered_json s = nlohmann::ordered_json::parse(kCaseSchema);
    expand_shared_shapes(s);
    return s;
  }();
  return schema;
}

}  // namespace hsdpm::config
