#pragma once
// Output files: written whole or not at all.

#include <string>

namespace flexcrank::cli {

/// Writes text to path atomically (temporary file in the same directory,
/// then rename): a failure leaves no partial file and keeps an old one.
/// @throws model::InputError if it cannot be written.
void write_file_atomic(const std::string& path, const std::string& text);
/// Creates dir (and parents) if missing. @throws model::InputError if it is
/// a file or cannot be created or written.
void ensure_output_dir(const std::string& option, const std::string& dir);
/// Three significant digits (chart footnotes, CSV parameters).
std::string sci(double v);

}  // namespace flexcrank::cli
