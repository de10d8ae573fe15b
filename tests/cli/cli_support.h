#pragma once
// Runs the flexcrank executable as a user does: its exit status, stdout and
// stderr.
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace flexcrank::testing {

struct Outcome {
  int status;
  std::string out, err;
};

inline std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::string temp_dir() {
  char tmpl[] = "/tmp/flexcrank_cli_XXXXXX";
  return mkdtemp(tmpl);
}

/// flexcrank ARGS, its output captured (one temporary directory per process).
inline Outcome run(const std::string& args) {
  static const std::string dir = temp_dir();
  const std::string out = dir + "/stdout", err = dir + "/stderr";
  const std::string cmd = std::string(FLEXCRANK_CLI) + " " + args + " >" + out + " 2>" + err;
  const int rc = std::system(cmd.c_str());
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, slurp(out), slurp(err)};
}

}  // namespace flexcrank::testing
