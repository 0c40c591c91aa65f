// host/util/xml_document.h — the element tree of an XML file, parsed by
// Debian's expat (VTK XML files: .vtu, .pvtu, .pvd).
//
// Owns: elements with their attributes and the byte range of their content
// in the original bytes (so that large text content, VTK's arrays, is read
// in place and never copied), the line of every element, stopping before a
// named element (VTK's raw appended data is not XML), and the refusal of
// what a data file has no use for (a DTD, and with it entity expansion).
// Parse errors are InputErrors naming the file and line.  Knows nothing of
// VTK.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace pray::xml {

struct Element {
  std::string name;
  std::vector<std::pair<std::string, std::string>> attributes;
  std::vector<size_t> children;  // indices into Document::elements, in file order
  size_t parent = 0;             // the root is its own parent
  int64_t line = 0;              // of the start tag
  size_t start_offset = 0;       // where the start tag begins
  // The content between the start and the end tag, as bytes of the input
  // (child elements included); content_line is the line it starts on.
  size_t content_begin = 0, content_end = 0;
  int64_t content_line = 0;
  // One past the end tag (for an empty-element tag, past the tag).
  size_t end_offset = 0;

  // The attribute's value, or nullptr.
  const std::string* attribute(std::string_view key) const;
};

struct Document {
  std::vector<Element> elements;  // [0] is the root element
  // Where parsing stopped: one past the start tag of the `stop_at` element
  // (which is the last element, with no content), or the input's size.
  size_t stop_offset = 0;
  bool stopped = false;

  const Element& root() const { return elements.front(); }
  // The children of e named `name`, in file order.
  std::vector<const Element*> children(const Element& e, std::string_view name) const;
  // The first child of e named `name`, or nullptr.
  const Element* child(const Element& e, std::string_view name) const;
};

// Parses `bytes` (the file `path`, for messages).  When an element named
// `stop_at` starts, parsing ends after its start tag (what follows is not
// read).  Throws InputError "<path>: line <n>: XML: <problem>".
Document parse(const std::string& path, std::string_view bytes, std::string_view stop_at = {});

}  // namespace pray::xml
