#pragma once
/// @file
/// Reads a mechanism model file: URDF for the topology (urdfdom), extension
/// elements <flexible>, <drive> and <loop_joint> for what URDF lacks
/// (TinyXML, from the same text). urdfdom types never leave the .cpp.

#include <string>

#include "flexcrank/model/mechanism_spec.h"

namespace flexcrank::model {

/// Loads and validates a model file. @throws InputError with one line
/// naming the file, the element (with its line) and the offending value.
MechanismSpec load_model(const std::string& path);

/// The same for model text already in memory; `source` names it in messages.
MechanismSpec parse_model(const std::string& xml, const std::string& source);

}  // namespace flexcrank::model
