#include "output_files.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "flexcrank/model/mechanism_spec.h"

namespace flexcrank::cli {

using model::InputError;

void write_file_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw InputError("cannot write " + path + ": " + std::strerror(errno));
  const bool ok =
      std::fwrite(text.data(), 1, text.size(), f) == text.size() && std::fflush(f) == 0 && ::fsync(fileno(f)) == 0;
  const bool closed = std::fclose(f) == 0;
  if (!ok || !closed || std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw InputError("cannot write " + path + ": " + why);
  }
}

std::string read_input_file(const std::string& option, const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("option " + option + ": cannot read " + path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

InputError naming_file(const std::string& path, const InputError& e) {
  const std::string what = e.what();
  return InputError(what.rfind(path, 0) == 0 ? what : path + ": " + what);
}

void ensure_output_dir(const std::string& option, const std::string& dir) {
  if (dir.empty()) throw InputError("option " + option + ": expected a directory, got ''");
  struct stat st {};
  if (::stat(dir.c_str(), &st) == 0) {
    if (!S_ISDIR(st.st_mode)) {
      throw InputError("option " + option + ": '" + dir + "' exists and is not a directory");
    }
  } else {
    // mkdir -p
    std::string partial;
    for (size_t i = 0; i <= dir.size(); ++i) {
      if (i == dir.size() || (dir[i] == '/' && i > 0)) {
        partial = dir.substr(0, i);
        if (::stat(partial.c_str(), &st) != 0 && ::mkdir(partial.c_str(), 0777) != 0) {
          throw InputError("option " + option + ": cannot create '" + partial + "': " + std::strerror(errno));
        }
      }
    }
  }
  // Probe by creating a file: permission bits do not stop root, but a
  // read-only or virtual file system (/sys, /proc) still does.
  std::string probe = dir + "/.flexcrank-probe-XXXXXX";
  const int fd = ::mkstemp(probe.data());
  if (fd < 0) throw InputError("option " + option + ": directory '" + dir + "' is not writable");
  ::close(fd);
  ::unlink(probe.c_str());
}

std::string sci(double v) {
  return model::format_significant(v, 3);
}

}  // namespace flexcrank::cli
