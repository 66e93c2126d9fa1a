# Checks that the core's parts include each other only downwards, so that their dependencies form
# the layers docs/architecture.md draws and no two parts call into each other (a cycle makes
# neither understandable, testable or replaceable alone). A part is a folder of core/src and
# core/include/hsdpm; it may include the parts of lower layers below and the SDK and ABI, never a
# part of its own layer or a higher one. A new part must be given its layer here (and in the doc).
#
# Run as: cmake -DSOURCE_DIR=<repository root> -P core_modules.cmake

cmake_minimum_required(VERSION 3.20)

# Bottom to top, comma-separated within a layer; the parts of one layer are independent of each other.
set(layers
  "schema,control"                  # JSON-schema validation and suggestions; signals and the step watch
  "plugin"                          # loading plugins, the core's wrappers of their kinds
  "particles,gas"                   # particle storage and placement; the gas grid and fields
  "config,collisions,coupling,io"   # the case; the collision engine; gas-particle coupling; files
  "analysis"                        # bubbles, tracking, spectra
  "simulation"                      # the run driver, the run kinds, checkpoints, outputs
  "study")                          # studies of many runs
set(outside_the_core abi sdk)

set(rank 0)
foreach(layer IN LISTS layers)
  string(REPLACE "," ";" parts "${layer}")
  foreach(part IN LISTS parts)
    set(rank_of_${part} ${rank})
  endforeach()
  math(EXPR rank "${rank} + 1")
endforeach()

set(problems "")
file(GLOB part_dirs LIST_DIRECTORIES true "${SOURCE_DIR}/core/src/*" "${SOURCE_DIR}/core/include/hsdpm/*")
foreach(dir IN LISTS part_dirs)
  if(NOT IS_DIRECTORY "${dir}")
    continue()
  endif()
  get_filename_component(part "${dir}" NAME)
  if(NOT DEFINED rank_of_${part})
    string(APPEND problems "  ${dir}: a part of the core without a layer (add it to ${CMAKE_CURRENT_LIST_FILE})\n")
    continue()
  endif()
  file(GLOB_RECURSE files "${dir}/*.cpp" "${dir}/*.hpp" "${dir}/*.h")
  foreach(file IN LISTS files)
    file(STRINGS "${file}" includes REGEX "^[ \t]*#[ \t]*include[ \t]*\"hsdpm/[a-z_]+/")
    foreach(line IN LISTS includes)
      string(REGEX REPLACE "^[^\"]*\"hsdpm/([a-z_]+)/.*$" "\\1" used "${line}")
      if(used STREQUAL part OR used IN_LIST outside_the_core)
        continue()
      endif()
      file(RELATIVE_PATH shown "${SOURCE_DIR}" "${file}")
      if(NOT DEFINED rank_of_${used})
        string(APPEND problems "  ${shown}: includes hsdpm/${used}/, which is not a part of the core\n")
      elseif(NOT rank_of_${used} LESS rank_of_${part})
        string(APPEND problems
               "  ${shown}: ${part} (layer ${rank_of_${part}}) includes hsdpm/${used}/ (layer ${rank_of_${used}})\n")
      endif()
    endforeach()
  endforeach()
endforeach()

if(problems)
  message(FATAL_ERROR "the core's parts must include only the parts of lower layers:\n${problems}")
endif()
message(STATUS "the core's parts include only lower layers")
