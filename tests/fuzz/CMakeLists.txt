# The libFuzzer harness (fuzz_input.cpp) over the readers of user input. It compiles the sources it
# needs itself (schema/, config/, plugin/ and the study parser) with the fuzzer's coverage instrumentation
# and ASan + UBSan, so that a fuzz build does not build the rest of the core.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "HSDPM_FUZZ needs clang (libFuzzer): configure with -DCMAKE_C_COMPILER=clang-14 "
                      "-DCMAKE_CXX_COMPILER=clang++-14 (scripts/fuzz.sh does)")
endif()
file(GLOB hsdpm_fuzz_core_sources CONFIGURE_DEPENDS
     "${PROJECT_SOURCE_DIR}/core/src/schema/*.cpp" "${PROJECT_SOURCE_DIR}/core/src/config/*.cpp"
     "${PROJECT_SOURCE_DIR}/core/src/plugin/*.cpp")
add_executable(hsdpm_fuzz_input fuzz_input.cpp ${hsdpm_fuzz_core_sources}
               "${PROJECT_SOURCE_DIR}/core/src/study/study.cpp")
target_include_directories(hsdpm_fuzz_input PRIVATE "${PROJECT_SOURCE_DIR}/core/include"
                           "${PROJECT_SOURCE_DIR}/core/abi/include" "${PROJECT_SOURCE_DIR}/core/sdk/include"
                           "${PROJECT_BINARY_DIR}/core/sdk/include")
set(hsdpm_fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
target_compile_options(hsdpm_fuzz_input PRIVATE ${hsdpm_fuzz_flags} -O1 -g)
target_link_options(hsdpm_fuzz_input PRIVATE ${hsdpm_fuzz_flags})
target_compile_definitions(hsdpm_fuzz_input PRIVATE HSDPM_BUILD_NATIVE=0
                           HSDPM_PLUGIN_DIR_FROM_BIN="${HSDPM_PLUGIN_DIR_FROM_BIN}"
                           HSDPM_FUZZ_STUDY_DIR="${PROJECT_SOURCE_DIR}/configs/studies")
target_link_libraries(hsdpm_fuzz_input PRIVATE nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
