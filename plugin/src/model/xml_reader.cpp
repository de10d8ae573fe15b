#include "xml_reader.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "flexcrank/model/mechanism_spec.h"

namespace flexcrank::model {

namespace {
// Control characters (a message quoting the file) become spaces: one line.
std::string one_line(std::string s) {
  for (char& c : s) {
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  }
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}
}  // namespace

void XmlReader::fail(const std::string& what) const {
  throw InputError(one_line(source_ + ": " + what));
}

void XmlReader::fail(const TiXmlElement* e, const std::string& what) const {
  std::ostringstream os;
  os << "line " << e->Row() << ": <" << e->Value() << ">: " << what;
  fail(os.str());
}

double XmlReader::number(const TiXmlElement* e, const char* name, bool required, double fallback) const {
  const char* text = attr(e, name);
  if (!text) {
    if (required) fail(e, std::string("missing required attribute ") + name);
    return fallback;
  }
  const std::string t(text);
  const char* b = t.c_str();
  while (std::isspace(static_cast<unsigned char>(*b))) ++b;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(b, &end);
  const char* rest = end;
  while (rest && std::isspace(static_cast<unsigned char>(*rest))) ++rest;
  if (end == b || *rest != '\0') fail(e, std::string(name) + ": expected a number, got '" + truncate(t) + "'");
  if (!std::isfinite(v)) fail(e, std::string(name) + ": expected a finite number, got '" + truncate(t) + "'");
  return v;
}

double XmlReader::checked(const TiXmlElement* e, const char* name, Param p, bool required, double fallback) const {
  const double v = number(e, name, required, fallback);
  const std::string err = range_error(p, v);
  if (!err.empty()) fail(e, std::string(name) + ": " + err);
  return v;
}

bool XmlReader::boolean(const TiXmlElement* e, const char* name, bool fallback) const {
  const char* text = attr(e, name);
  if (!text) return fallback;
  const std::string v(text);
  if (v == "true" || v == "1") return true;
  if (v == "false" || v == "0") return false;
  fail(e, std::string(name) + ": expected true or false, got '" + truncate(v) + "'");
}

double XmlReader::bounded(const TiXmlElement* e, const char* name, double lo, double hi, const char* range) const {
  const double v = number(e, name, true, 0);
  if (!(v >= lo && v <= hi)) fail(e, std::string(name) + ": expected " + range + ", got " + format_number(v));
  return v;
}

std::vector<double> XmlReader::numbers(const TiXmlElement* e, const char* name) const {
  std::vector<double> out;
  const char* text = attr(e, name);
  if (!text) return out;
  std::istringstream in(text);
  std::string item;
  while (in >> item) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (end == item.c_str() || *end != '\0' || !std::isfinite(v)) {
      fail(e, std::string(name) + ": expected finite numbers separated by spaces, got '" + truncate(item) + "'");
    }
    if (out.size() >= 10000) fail(e, std::string(name) + ": more than 10000 numbers");
    out.push_back(v);
  }
  return out;
}

void XmlReader::only_attributes(const TiXmlElement* e, const std::set<std::string>& allowed) const {
  for (const TiXmlAttribute* a = e->FirstAttribute(); a; a = a->Next()) {
    if (!allowed.count(a->Name())) {
      std::string list;
      for (const std::string& s : allowed) list += (list.empty() ? "" : ", ") + s;
      fail(e, std::string("unknown attribute '") + truncate(a->Name()) + "' (expected one of " + list + ")");
    }
  }
}

const TiXmlElement* XmlReader::optional(const TiXmlElement* root, const char* tag) const {
  std::vector<const TiXmlElement*> all;
  collect(root, tag, all);
  if (all.size() > 1) {
    fail(all[1], std::string("duplicated element <") + tag + "> (first at line " + std::to_string(all[0]->Row()) + ")");
  }
  return all.empty() ? nullptr : all[0];
}

const TiXmlElement* XmlReader::unique(const TiXmlElement* root, const char* tag) const {
  const TiXmlElement* e = optional(root, tag);
  if (!e) fail(std::string("missing required element <") + tag + ">");
  return e;
}

std::string XmlReader::truncate(const std::string& s) {
  return s.size() <= 40 ? s : s.substr(0, 40) + "...(" + std::to_string(s.size()) + " bytes)";
}

void XmlReader::collect(const TiXmlElement* root, const char* tag, std::vector<const TiXmlElement*>& out) {
  for (const TiXmlElement* c = root->FirstChildElement(); c; c = c->NextSiblingElement()) {
    if (std::strcmp(c->Value(), tag) == 0) out.push_back(c);
    collect(c, tag, out);
  }
}

}  // namespace flexcrank::model
