#include "sumo/ssm.hpp"

#include <expat.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>

#include "core/error.hpp"

namespace rampmerge::sumo {
namespace {

// The state of one parse: the conflicts so far and the first error, if any.
struct Reader {
  XML_Parser parser = nullptr;
  std::string source;
  std::vector<SsmConflict> out;
  bool in_conflict = false;
  std::string error;

  void fail(const std::string& why) {
    if (error.empty()) {
      error = source + ":" + std::to_string(XML_GetCurrentLineNumber(parser)) + ": " + why;
    }
    XML_StopParser(parser, XML_FALSE);
  }
};

const char* attribute(const char** attrs, const char* name) {
  for (int i = 0; attrs[i] != nullptr; i += 2) {
    if (std::strcmp(attrs[i], name) == 0) return attrs[i + 1];
  }
  return nullptr;
}

// A measure's value: a number, or "NA" (not crossing its threshold) as `na`.
bool number(const char* text, double na, double& out) {
  if (text == nullptr) return false;
  if (std::strcmp(text, "NA") == 0) {
    out = na;
    return true;
  }
  char* end = nullptr;
  out = std::strtod(text, &end);
  return end != text && *end == '\0';
}

void XMLCALL on_start(void* data, const char* name, const char** attrs) {
  auto& r = *static_cast<Reader*>(data);
  if (std::strcmp(name, "conflict") == 0) {
    const char* ego = attribute(attrs, "ego");
    const char* foe = attribute(attrs, "foe");
    SsmConflict c;
    if (ego == nullptr || foe == nullptr || !number(attribute(attrs, "begin"), 0.0, c.begin_s) ||
        !number(attribute(attrs, "end"), 0.0, c.end_s)) {
      return r.fail("<conflict> without ego, foe, begin and end");
    }
    c.ego = ego;
    c.foe = foe;
    r.out.push_back(std::move(c));
    r.in_conflict = true;
    return;
  }
  if (!r.in_conflict) return;  // the configuration comment, the log element
  SsmConflict& c = r.out.back();
  const char* value = attribute(attrs, "value");
  const char* what = nullptr;
  if (std::strcmp(name, "minTTC") == 0) {
    if (!number(value, c.min_ttc_s, c.min_ttc_s)) what = "minTTC";
  } else if (std::strcmp(name, "maxDRAC") == 0) {
    if (!number(value, c.max_drac_mps2, c.max_drac_mps2)) what = "maxDRAC";
  } else if (std::strcmp(name, "PET") == 0) {
    if (!number(value, c.pet_s, c.pet_s)) what = "PET";
  }
  if (what != nullptr) {
    r.fail(std::string("<") + what + "> value '" + (value ? value : "(missing)") +
           "' is not a number or NA");
  }
}

void XMLCALL on_end(void* data, const char* name) {
  auto& r = *static_cast<Reader*>(data);
  if (std::strcmp(name, "conflict") == 0) r.in_conflict = false;
}

}  // namespace

std::vector<SsmConflict> parse_ssm_output(const std::string& text, const std::string& source) {
  std::unique_ptr<XML_ParserStruct, decltype(&XML_ParserFree)> parser(XML_ParserCreate("UTF-8"),
                                                                      &XML_ParserFree);
  if (!parser) throw IoError(source + ": out of memory for the XML parser");
  Reader r;
  r.parser = parser.get();
  r.source = source;
  XML_SetUserData(parser.get(), &r);
  XML_SetElementHandler(parser.get(), on_start, on_end);
  const XML_Status status = XML_Parse(parser.get(), text.data(), int(text.size()), XML_TRUE);
  if (!r.error.empty()) throw IoError("SSM output " + r.error);
  if (status != XML_STATUS_OK) {
    throw IoError("SSM output " + source + ":" +
                  std::to_string(XML_GetCurrentLineNumber(parser.get())) + ": " +
                  XML_ErrorString(XML_GetErrorCode(parser.get())));
  }
  return std::move(r.out);
}

std::vector<SsmConflict> read_ssm_output(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw IoError("SSM output " + file.string() + ": cannot be opened");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw IoError("SSM output " + file.string() + ": read failed");
  return parse_ssm_output(text.str(), file.string());
}

}  // namespace rampmerge::sumo
