// gen_config_docs.cpp - writes docs/config.md (the case file reference) from the case schema.
// Usage: hsdpm_gen_config_docs [OUTPUT]   (no argument: standard output). The same text as
// `hsdpm docs config`; built by tests/unit/CMakeLists.txt, run by the hsdpm_update_config_docs target.
#include <fstream>
#include <iostream>

#include "hsdpm/config/case.hpp"

int main(int argc, char** argv) {
  const std::string text = hsdpm::config::config_reference_markdown();
  if (argc < 2) {
    std::cout << text;
    return 0;
  }
  std::ofstream out(argv[1], std::ios::binary);
  out << text;
  if (!out) {
    std::cerr << argv[1] << ": cannot write\n";
    return 1;
  }
  return 0;
}
