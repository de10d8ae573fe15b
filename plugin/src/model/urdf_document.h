#pragma once
// The model file as text, XML and URDF (internal to the loaders): the checks
// on the text before any parser sees it, the TinyXML tree for the extension
// elements and urdfdom's model for the standard ones, both of the same text.
#include <string>

#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include "xml_reader.h"

namespace flexcrank::model {

struct UrdfDocument {
  TiXmlDocument xml;
  const TiXmlElement* robot = nullptr;  // the <robot> root, in xml
  urdf::ModelInterfaceSharedPtr urdf;
};

/// Checks the text (size, UTF-8, no DTD, nesting, no '%'), parses it with
/// TinyXML and urdfdom (urdfdom's messages captured), and checks the
/// structure of <link> and <joint>. Failures go through in.fail().
void read_urdf_document(const XmlReader& in, const std::string& text, UrdfDocument& out);

/// The model file's text: a regular file within the size limit.
/// @throws InputError naming path.
std::string read_model_text(const std::string& path);

}  // namespace flexcrank::model
