#include "util/xml_document.h"

#include <expat.h>

#include <algorithm>
#include <cstring>

#include "util/error.h"
#include "util/text_reader.h"

namespace pray::xml {
namespace {

// What the expat callbacks build.
struct Builder {
  XML_Parser parser = nullptr;
  std::string_view bytes;
  std::string_view stop_at;
  Document doc;
  std::vector<size_t> open;  // the stack of open elements
  std::string refusal;       // why the callbacks stopped the parser
};

int64_t count_newlines(std::string_view s) {
  return std::count(s.begin(), s.end(), '\n');
}

void on_start(void* data, const XML_Char* name, const XML_Char** attributes) {
  auto& b = *static_cast<Builder*>(data);
  const auto at = size_t(XML_GetCurrentByteIndex(b.parser));
  const auto tag = size_t(XML_GetCurrentByteCount(b.parser));
  if (b.doc.stopped) return;
  Element e;
  e.name = name;
  for (const XML_Char** a = attributes; a[0] && a[1]; a += 2) e.attributes.emplace_back(a[0], a[1]);
  e.line = int64_t(XML_GetCurrentLineNumber(b.parser));
  e.start_offset = std::min(at, b.bytes.size());
  e.content_begin = e.content_end = std::min(b.bytes.size(), at + tag);
  e.content_line = e.line + count_newlines(b.bytes.substr(std::min(at, b.bytes.size()), tag));
  const size_t index = b.doc.elements.size();
  e.parent = b.open.empty() ? index : b.open.back();
  if (!b.open.empty()) b.doc.elements[b.open.back()].children.push_back(index);
  b.doc.elements.push_back(std::move(e));
  b.open.push_back(index);
  if (!b.stop_at.empty() && b.stop_at == name) {
    b.doc.stopped = true;
    b.doc.stop_offset = b.doc.elements.back().content_begin;
    XML_StopParser(b.parser, XML_FALSE);
  }
}

void on_end(void* data, const XML_Char* /*name*/) {
  auto& b = *static_cast<Builder*>(data);
  if (b.doc.stopped || b.open.empty()) return;
  Element& e = b.doc.elements[b.open.back()];
  const auto at = size_t(XML_GetCurrentByteIndex(b.parser));
  const auto tag = size_t(XML_GetCurrentByteCount(b.parser));
  // An empty-element tag (<a/>) ends where it starts: no content.
  e.content_end = std::max(e.content_begin, std::min(at, b.bytes.size()));
  e.end_offset = std::max(e.content_end, std::min(at + tag, b.bytes.size()));
  b.open.pop_back();
}

void on_doctype(void* data, const XML_Char*, const XML_Char*, const XML_Char*, int) {
  auto& b = *static_cast<Builder*>(data);
  b.refusal = "a document type declaration (DTD) is not allowed in a data file";
  XML_StopParser(b.parser, XML_FALSE);
}

// Closes the parser on every way out of parse().
struct ParserCloser {
  XML_Parser p;
  ~ParserCloser() { XML_ParserFree(p); }
};

}  // namespace

const std::string* Element::attribute(std::string_view key) const {
  for (const auto& [k, v] : attributes)
    if (k == key) return &v;
  return nullptr;
}

std::vector<const Element*> Document::children(const Element& e, std::string_view name) const {
  std::vector<const Element*> out;
  for (const size_t c : e.children)
    if (elements[c].name == name) out.push_back(&elements[c]);
  return out;
}

const Element* Document::child(const Element& e, std::string_view name) const {
  for (const size_t c : e.children)
    if (elements[c].name == name) return &elements[c];
  return nullptr;
}

Document parse(const std::string& path, std::string_view bytes, std::string_view stop_at) {
  Builder b;
  b.bytes = bytes;
  b.stop_at = stop_at;
  b.parser = XML_ParserCreate(nullptr);
  if (!b.parser) throw std::bad_alloc();
  ParserCloser closer{b.parser};
  XML_SetUserData(b.parser, &b);
  XML_SetElementHandler(b.parser, on_start, on_end);
  XML_SetStartDoctypeDeclHandler(b.parser, on_doctype);
  // Fed in slices: expat copies what it is given into its own buffer, so a
  // slice bounds that copy (and expat takes an int length).
  constexpr size_t kSlice = size_t(8) << 20;
  size_t done = 0;
  bool ok = true;
  do {
    const size_t n = std::min(kSlice, bytes.size() - done);
    const bool last = done + n == bytes.size();
    ok = XML_Parse(b.parser, bytes.data() + done, int(n), last) == XML_STATUS_OK;
    done += n;
    if (!ok || last) break;
  } while (true);
  if (!b.refusal.empty())
    throw InputError(text::printable(path + ": line " +
                                     std::to_string(XML_GetCurrentLineNumber(b.parser)) +
                                     ": XML: " + b.refusal));
  if (!ok && !(b.doc.stopped && XML_GetErrorCode(b.parser) == XML_ERROR_ABORTED))
    throw InputError(text::printable(path + ": line " +
                                     std::to_string(XML_GetCurrentLineNumber(b.parser)) +
                                     ": XML: " + XML_ErrorString(XML_GetErrorCode(b.parser))));
  if (b.doc.elements.empty()) throw InputError(path + ": XML: no element");
  if (!b.doc.stopped) b.doc.stop_offset = bytes.size();
  return std::move(b.doc);
}

}  // namespace pray::xml
