#pragma once
// Output files: written whole or not at all; and the input files options
// name (state files).

#include <string>

#include "flexcrank/model/mechanism_spec.h"

namespace flexcrank::cli {

/// Writes text to path atomically (temporary file in the same directory,
/// then rename): a failure leaves no partial file and keeps an old one.
/// @throws model::InputError if it cannot be written.
void write_file_atomic(const std::string& path, const std::string& text);
/// Creates dir (and parents) if missing. @throws model::InputError if it is
/// a file or cannot be created or written.
void ensure_output_dir(const std::string& option, const std::string& dir);
/// The text of the file `path` that `option` names.
/// @throws model::InputError "option OPTION: cannot read PATH".
std::string read_input_file(const std::string& option, const std::string& path);
/// e, its message led by "PATH: " unless it names the file first already.
model::InputError naming_file(const std::string& path, const model::InputError& e);
/// make(the text of `path`), an InputError from it naming the file.
template <class Make>
auto from_input_file(const std::string& option, const std::string& path, Make make) {
  const std::string text = read_input_file(option, path);
  try {
    return make(text);
  } catch (const model::InputError& e) {
    throw naming_file(path, e);
  }
}
/// Three significant digits (chart footnotes, CSV parameters).
std::string sci(double v);

}  // namespace flexcrank::cli
