#include "urdf_document.h"

#include <sys/stat.h>

#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <mutex>
#include <sstream>

#include <console_bridge/console.h>

#include "flexcrank/model/mechanism_spec.h"

namespace flexcrank::model {
namespace {

// Limits on the text itself, checked before any XML parser sees it
// (TinyXML 1 recurses once per nesting level).
constexpr size_t kMaxFileBytes = 4u << 20;
constexpr int kMaxNesting = 64;

// Captures urdfdom's console-bridge messages instead of printing them, so
// that the one-line error is all a user sees.
class CaptureHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_error.empty()) first_error = text;
  }
  std::string first_error;
};

// First byte offset that is not valid UTF-8, or npos.
size_t invalid_utf8(const std::string& s) {
  size_t i = 0;
  const size_t n = s.size();
  while (i < n) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    int len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    if (len == 0 || (len > 1 && c < 0xC2 && len == 2) || i + static_cast<size_t>(len) > n) return i;
    for (int k = 1; k < len; ++k) {
      if ((static_cast<unsigned char>(s[i + static_cast<size_t>(k)]) >> 6) != 0x2) return i;
    }
    i += static_cast<size_t>(len);
  }
  return std::string::npos;
}

bool contains_nocase(const std::string& s, const char* what) {
  const size_t m = std::strlen(what);
  for (size_t i = 0; i + m <= s.size(); ++i) {
    size_t k = 0;
    while (k < m && std::toupper(static_cast<unsigned char>(s[i + k])) == what[k]) ++k;
    if (k == m) return true;
  }
  return false;
}

// Deepest element nesting, from a scan of the tags (comments, CDATA and
// processing instructions are skipped). Over-approximates on odd input,
// which is the safe side.
int max_nesting(const std::string& s) {
  int depth = 0, deepest = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '<') continue;
    if (s.compare(i, 4, "<!--") == 0) {
      const size_t e = s.find("-->", i + 4);
      if (e == std::string::npos) break;
      i = e + 2;
      continue;
    }
    const char next = i + 1 < s.size() ? s[i + 1] : '\0';
    if (next == '?' || next == '!') continue;
    const size_t close = s.find('>', i);
    if (close == std::string::npos) break;
    if (next == '/') {
      --depth;
    } else if (s[close - 1] != '/') {
      deepest = std::max(deepest, ++depth);
    }
    i = close;
  }
  return deepest;
}

// The readers of the document, failing through the loader's XmlReader.
class DocumentReader {
 public:
  DocumentReader(const XmlReader& in, UrdfDocument& d) : in_(in), d_(d) {}

  void read(const std::string& xml) {
    check_text(xml);
    d_.xml.Parse(xml.c_str(), nullptr, TIXML_ENCODING_UTF8);
    if (d_.xml.Error()) {
      std::ostringstream os;
      os << "not XML: " << d_.xml.ErrorDesc() << " at line " << d_.xml.ErrorRow();
      fail(os.str());
    }
    refuse_percent(&d_.xml);
    d_.robot = d_.xml.RootElement();
    if (!d_.robot || std::strcmp(d_.robot->Value(), "robot") != 0) {
      fail(std::string("expected a <robot> root element, got <") + (d_.robot ? truncate(d_.robot->Value()) : "") + ">");
    }
    check_structure();
    parse_urdf(xml);
  }

 private:
  template <class... A>
  [[noreturn]] void fail(A&&... a) const {
    in_.fail(std::forward<A>(a)...);
  }
  static std::string truncate(const std::string& s) { return XmlReader::truncate(s); }

  void check_text(const std::string& xml) const {
    if (xml.size() > kMaxFileBytes) {
      fail("file too large: " + std::to_string(xml.size()) + " bytes (limit " + std::to_string(kMaxFileBytes) + ")");
    }
    if (xml.find('\0') != std::string::npos) fail("not a text file (contains NUL bytes)");
    const size_t bad = invalid_utf8(xml);
    if (bad != std::string::npos) fail("not valid UTF-8 at byte offset " + std::to_string(bad));
    if (contains_nocase(xml, "<!DOCTYPE")) {
      fail("DOCTYPE declarations are refused (no DTDs or entities in model files)");
    }
    if (contains_nocase(xml, "<!ENTITY")) fail("ENTITY declarations are refused");
    const int nesting = max_nesting(xml);
    if (nesting > kMaxNesting) {
      fail("elements nested " + std::to_string(nesting) + " deep (limit " + std::to_string(kMaxNesting) + ")");
    }
  }

  // urdfdom 3.0 hands some messages that quote the file (a malformed number,
  // a name) to console_bridge as the printf format itself, so a '%' in an
  // attribute value or text (after entity decoding) reaches vsnprintf as a
  // conversion: '%n' writes through a garbage pointer (found by the fuzzer).
  // No URDF number or name needs one; refuse it before urdfdom sees the file.
  // Comments are safe (the parser drops them).
  void refuse_percent(const TiXmlNode* node) const {
    for (const TiXmlNode* c = node->FirstChild(); c; c = c->NextSibling()) {
      if (const TiXmlElement* e = c->ToElement()) {
        if (std::strchr(e->Value(), '%')) fail(e, "'%' in an element name is refused");
        for (const TiXmlAttribute* a = e->FirstAttribute(); a; a = a->Next()) {
          if (std::strchr(a->Name(), '%') || std::strchr(a->Value(), '%')) {
            fail(e, std::string(a->Name()) + "='" + truncate(a->Value()) +
                        "': '%' is refused in model files (urdfdom would read it as a printf format)");
          }
        }
        refuse_percent(e);
      } else if (const TiXmlText* t = c->ToText()) {
        if (std::strchr(t->Value(), '%')) {
          const TiXmlElement* parent = node->ToElement();
          const std::string what = "text '" + truncate(t->Value()) +
                                   "': '%' is refused in model files (urdfdom would read it as a printf format)";
          if (parent) fail(parent, what);
          fail(what);
        }
      }
    }
  }

  // Structure of the standard tags, checked here first: messages with line
  // numbers, and urdfdom 3.0 leaks its partial tree on some of these error
  // paths (found by the fuzzer; tests/fuzz/lsan.supp).
  void check_structure() const {
    for (const TiXmlElement* e = d_.robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
      const std::string tag = e->Value();
      if ((tag == "link" || tag == "joint") && !e->Attribute("name")) fail(e, "missing required attribute name");
      if (tag != "joint") continue;
      if (!e->Attribute("type")) fail(e, "missing required attribute type");
      for (const char* end : {"parent", "child"}) {
        const TiXmlElement* c = e->FirstChildElement(end);
        if (!c || !c->Attribute("link")) fail(e, std::string("missing <") + end + " link=...>");
        if (c->NextSiblingElement(end)) {
          fail(c->NextSiblingElement(end), std::string("duplicated element <") + end + ">");
        }
      }
    }
  }

  // Standard URDF through urdfdom (its messages captured, not printed).
  void parse_urdf(const std::string& xml) {
    std::string error;
    {
      static std::mutex m;  // console_bridge's handler is global
      std::lock_guard<std::mutex> lock(m);
      CaptureHandler capture;
      console_bridge::useOutputHandler(&capture);
      console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_ERROR);
      try {
        d_.urdf = urdf::parseURDF(xml);
      } catch (const std::exception& e) {
        capture.first_error = e.what();
        d_.urdf.reset();
      }
      console_bridge::restorePreviousOutputHandler();
      error = capture.first_error;
    }
    if (!d_.urdf) fail("not a valid URDF: " + (error.empty() ? std::string("urdfdom rejected it") : error));
  }

  const XmlReader& in_;
  UrdfDocument& d_;
};

}  // namespace

void read_urdf_document(const XmlReader& in, const std::string& text, UrdfDocument& out) {
  DocumentReader(in, out).read(text);
}

std::string read_model_text(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    throw InputError(path + ": cannot open model file: " + std::strerror(errno));
  }
  if (S_ISDIR(st.st_mode)) throw InputError(path + ": is a directory, expected a model file");
  if (!S_ISREG(st.st_mode)) throw InputError(path + ": not a regular file");
  if (static_cast<size_t>(st.st_size) > kMaxFileBytes) {
    throw InputError(path + ": file too large: " + std::to_string(st.st_size) + " bytes (limit " +
                     std::to_string(kMaxFileBytes) + ")");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open model file");
  std::ostringstream buf;
  buf << in.rdbuf();
  return buf.str();
}

}  // namespace flexcrank::model
