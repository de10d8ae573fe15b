#pragma once
// The model file's standard URDF content that is not topology: every
// element and attribute urdfdom parses is honoured, refused with one line,
// or has no effect on the dynamics (README "Model file": the table). Internal
// to the loader.
#include <string>

#include <tinyxml.h>

#include "flexcrank/model/mechanism_spec.h"
#include "xml_reader.h"

namespace flexcrank::model {

/// The mechanism's links and joints as the readers resolved them.
struct UrdfNames {
  std::string root, crank, rod, slider;
  std::string crank_joint, pin, guide;
};

/// Applies the table to the file: refuses (InputError) what the slider-crank
/// model cannot honour, and adds what it honours to s (the crank's inertia
/// about its axis to a motor's flywheel). s must hold the <flexible>,
/// <drive> and crank values already.
void check_standard_elements(const XmlReader& in, const TiXmlElement* robot, const UrdfNames& names, MechanismSpec& s);

}  // namespace flexcrank::model
