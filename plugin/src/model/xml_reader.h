#pragma once
// Strict attribute reading for the model file (internal to the loader):
// every failure is one line "FILE: line N: <element>: what".
#include <set>
#include <string>
#include <vector>

#include <tinyxml.h>

namespace flexcrank::model {

enum class Param;

class XmlReader {
 public:
  explicit XmlReader(std::string source) : source_(std::move(source)) {}
  const std::string& source() const { return source_; }

  [[noreturn]] void fail(const std::string& what) const;
  [[noreturn]] void fail(const TiXmlElement* e, const std::string& what) const;

  const char* attr(const TiXmlElement* e, const char* name) const { return e->Attribute(name); }
  /// A strict, finite number: no trailing text.
  double number(const TiXmlElement* e, const char* name, bool required, double fallback) const;
  /// number() within the valid range of p (mechanism_spec.h).
  double checked(const TiXmlElement* e, const char* name, Param p, bool required, double fallback) const;
  /// true/1 or false/0; the fallback when absent.
  bool boolean(const TiXmlElement* e, const char* name, bool fallback) const;
  /// A required attribute in [lo, hi] (range: the message's wording).
  double bounded(const TiXmlElement* e, const char* name, double lo, double hi, const char* range) const;
  /// A whitespace-separated list of finite numbers (at most 10000); empty when absent.
  std::vector<double> numbers(const TiXmlElement* e, const char* name) const;
  void only_attributes(const TiXmlElement* e, const std::set<std::string>& allowed) const;
  /// The element named tag below root, if there is one (at most one).
  const TiXmlElement* optional(const TiXmlElement* root, const char* tag) const;
  /// Exactly one element named tag below root.
  const TiXmlElement* unique(const TiXmlElement* root, const char* tag) const;

  static std::string truncate(const std::string& s);
  /// All elements named tag anywhere below root.
  static void collect(const TiXmlElement* root, const char* tag, std::vector<const TiXmlElement*>& out);

 private:
  std::string source_;
};

}  // namespace flexcrank::model
