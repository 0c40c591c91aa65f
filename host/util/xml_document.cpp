#include "util/xml_document.h"

#include <expat.h>

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <cstring>

#include "util/error.h"
#include "util/memory.h"
#include "util/text_reader.h"

namespace pray::xml {
namespace {

// What the expat callbacks build.
struct Builder {
  explicit Builder(const std::string& path) : meter(path, "its XML element tree") {}
  XML_Parser parser = nullptr;
  std::string_view bytes;
  std::string_view stop_at;
  Document doc;
  std::vector<size_t> open;  // the stack of open elements
  std::string refusal;       // why the callbacks stopped the parser
  // The tree and expat's own allocations against the memory left: a file
  // of a few bytes an element (<a/>) grows a tree of ~150 bytes each.
  MemoryMeter meter;
  uint64_t refused_bytes = 0;  // an allocation of expat's that did not fit
};

// Heap bytes of a string beyond the object (libstdc++ keeps 15 in place).
uint64_t heap_bytes(const std::string& s) {
  return s.size() < 16 ? 0 : s.size() + 1;
}

// Room in v for one more value, its growth counted: the new buffer is
// checked while the old one is still held (both are, while values move).
template <class T>
void grow_for_one_more(std::vector<T>& v, MemoryMeter& meter) {
  const size_t old = v.capacity();
  if (v.size() < old) return;
  const size_t next = std::max<size_t>(4, 2 * old);
  meter.add(next * sizeof(T));
  v.reserve(next);
  meter.remove(old * sizeof(T));
}

// expat's allocations through the meter of the parse running on this
// thread, each with its size in front.
thread_local Builder* t_builder = nullptr;
constexpr size_t kHeader = alignof(std::max_align_t);

void* metered_malloc(size_t n) {
  if (t_builder && !t_builder->meter.try_add(n + kHeader)) {
    t_builder->refused_bytes = n;
    return nullptr;
  }
  auto* p = static_cast<unsigned char*>(std::malloc(n + kHeader));
  if (!p) return nullptr;
  std::memcpy(p, &n, sizeof n);
  return p + kHeader;
}

void metered_free(void* ptr) {
  if (!ptr) return;
  auto* p = static_cast<unsigned char*>(ptr) - kHeader;
  size_t n = 0;
  std::memcpy(&n, p, sizeof n);
  if (t_builder) t_builder->meter.remove(n + kHeader);
  std::free(p);
}

void* metered_realloc(void* ptr, size_t n) {
  if (!ptr) return metered_malloc(n);
  void* fresh = metered_malloc(n);
  if (!fresh) return nullptr;
  size_t old = 0;
  std::memcpy(&old, static_cast<unsigned char*>(ptr) - kHeader, sizeof old);
  std::memcpy(fresh, ptr, std::min(old, n));
  metered_free(ptr);
  return fresh;
}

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
  size_t count = 0;
  for (const XML_Char** a = attributes; a[0] && a[1]; a += 2) ++count;
  uint64_t bytes = heap_bytes(e.name) + count * sizeof(e.attributes[0]);
  e.attributes.reserve(count);
  for (const XML_Char** a = attributes; a[0] && a[1]; a += 2) {
    e.attributes.emplace_back(a[0], a[1]);
    bytes += heap_bytes(e.attributes.back().first) + heap_bytes(e.attributes.back().second);
  }
  try {
    b.meter.add(bytes);
    grow_for_one_more(b.doc.elements, b.meter);
    grow_for_one_more(b.open, b.meter);
    if (!b.open.empty()) grow_for_one_more(b.doc.elements[b.open.back()].children, b.meter);
  } catch (const InputError& too_much) {
    b.refusal = too_much.what();
    XML_StopParser(b.parser, XML_FALSE);
    return;
  }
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
  Builder b(path);
  b.bytes = bytes;
  b.stop_at = stop_at;
  static const XML_Memory_Handling_Suite kMetered = {metered_malloc, metered_realloc, metered_free};
  struct Current {  // expat's allocations are this parse's while it runs
    Builder* previous;
    explicit Current(Builder* b) : previous(t_builder) { t_builder = b; }
    ~Current() { t_builder = previous; }
  } current(&b);
  b.parser = XML_ParserCreate_MM(nullptr, &kMetered, nullptr);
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
  if (b.refused_bytes > 0) b.meter.refuse(b.refused_bytes);
  if (!b.refusal.empty())
    throw InputError(text::printable(b.refusal.rfind(path + ": ", 0) == 0
                                         ? b.refusal  // the meter's line names the file
                                         : path + ": line " +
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
