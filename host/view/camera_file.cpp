#include "view/camera_file.h"

#include <array>
#include <cmath>

#include "util/error.h"
#include "util/text_reader.h"
#include "util/xml_document.h"

namespace pray {
namespace {

// A .pvcc is a few kilobytes; anything far larger is not one.
constexpr uint64_t kMaxBytes = 1 << 20;

struct PvccReader {
  const std::string& path;
  const xml::Document& doc;
  const xml::Element& proxy;

  [[noreturn]] void fail(const xml::Element& e, const std::string& problem) const {
    throw InputError(text::printable(path + ": line " + std::to_string(e.line) + ": " + problem));
  }

  // The values of property `name`: exactly n Elements with index 0..n-1.
  template <size_t N>
  std::array<double, N> values(const char* name) const {
    const xml::Element* prop = nullptr;
    for (const xml::Element* p : doc.children(proxy, "Property")) {
      const std::string* n = p->attribute("name");
      if (n && *n == name) {
        prop = p;
        break;
      }
    }
    if (!prop) fail(proxy, std::string("no ") + name + " property (not a whole camera)");
    const auto elements = doc.children(*prop, "Element");
    if (elements.size() != N)
      fail(*prop, std::string(name) + ": " + std::to_string(elements.size()) + " elements, not " +
                      std::to_string(N));
    std::array<double, N> out{};
    std::array<bool, N> seen{};
    for (const xml::Element* e : elements) {
      const std::string* index = e->attribute("index");
      const std::string* value = e->attribute("value");
      int64_t i = -1;
      if (!index || !text::parse_integer(*index, i) || i < 0 || i >= int64_t(N) || seen[size_t(i)])
        fail(*e,
             std::string(name) + ": an Element without a new index in 0.." + std::to_string(N - 1));
      double v = 0;
      if (!value || !text::parse_real(*value, v) || !std::isfinite(v))
        fail(*e, std::string(name) + ": value '" + (value ? *value : std::string()) +
                     "' is not a finite number");
      out[size_t(i)] = v;
      seen[size_t(i)] = true;
    }
    return out;
  }
};

glm::dvec3 vec(const std::array<double, 3>& a) {
  return {a[0], a[1], a[2]};
}

}  // namespace

CameraRequest read_camera_file(const std::string& path) {
  const std::string bytes = text::read_whole_file(path, kMaxBytes);
  const xml::Document doc = xml::parse(path, bytes);
  const xml::Element& root = doc.root();
  if (root.name != "PVCameraConfiguration")
    throw InputError(text::printable(path + ": line " + std::to_string(root.line) +
                                     ": not a ParaView camera (root element " + root.name +
                                     ", not PVCameraConfiguration)"));
  const xml::Element* proxy = doc.child(root, "Proxy");
  if (!proxy) throw InputError(path + ": line " + std::to_string(root.line) + ": no Proxy element");
  const PvccReader r{path, doc, *proxy};
  CameraRequest c;
  c.values.position = vec(r.values<3>("CameraPosition"));
  c.values.focal_point = vec(r.values<3>("CameraFocalPoint"));
  c.values.view_up = vec(r.values<3>("CameraViewUp"));
  c.values.view_angle = r.values<1>("CameraViewAngle")[0];
  c.values.parallel_scale = r.values<1>("CameraParallelScale")[0];
  const double parallel = r.values<1>("CameraParallelProjection")[0];
  if (parallel != 0 && parallel != 1)
    r.fail(*proxy, "CameraParallelProjection: " + std::to_string(parallel) + " is not 0 or 1");
  c.values.parallel = parallel == 1;
  c.has_position = c.has_focal_point = c.has_view_up = true;
  c.has_view_angle = c.has_parallel_scale = c.has_parallel = true;
  return c;
}

}  // namespace pray
