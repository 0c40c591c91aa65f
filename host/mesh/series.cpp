#include "mesh/series.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>

#include "util/error.h"
#include "util/text_reader.h"
#include "util/xml_document.h"

namespace pray {
namespace {

namespace fs = std::filesystem;

// A printf pattern with one integer conversion: prefix, zero-padded width
// (0 when unpadded), suffix.  False when the path holds no such pattern.
bool split_pattern(const std::string& path, std::string& prefix, size_t& width,
                   std::string& suffix) {
  const size_t at = path.find('%');
  if (at == std::string::npos) return false;
  size_t i = at + 1;
  std::string digits;
  while (i < path.size() && path[i] >= '0' && path[i] <= '9') digits += path[i++];
  if (i >= path.size() || path[i] != 'd') return false;
  if (path.find('%', i) != std::string::npos) return false;
  prefix = path.substr(0, at);
  suffix = path.substr(i + 1);
  // Digit by digit: a width of 20 digits does not fit an integer.
  width = 0;
  for (const char c : digits) {
    width = 10 * width + size_t(c - '0');
    if (width > 32)
      throw InputError(
          text::printable(path + ": the pattern's width %" + digits + "d is more than 32 digits"));
  }
  return true;
}

std::vector<SeriesFile> list_pattern(const std::string& path) {
  std::string prefix, suffix;
  size_t width = 0;
  split_pattern(path, prefix, width, suffix);
  const fs::path folder = fs::path(prefix).parent_path();
  const std::string head = fs::path(prefix).filename().string();
  if (suffix.find('/') != std::string::npos)
    throw InputError(path + ": the number must be in the file name, not in a folder");
  std::vector<SeriesFile> out;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder.empty() ? "." : folder, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() <= head.size() + suffix.size() || name.compare(0, head.size(), head) != 0 ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
      continue;
    const std::string number = name.substr(head.size(), name.size() - head.size() - suffix.size());
    if (number.size() > 18 ||
        !std::all_of(number.begin(), number.end(), [](char c) { return c >= '0' && c <= '9'; }))
      continue;
    // %04d writes at least 4 digits; %d no leading zero.
    if (width > 0 ? number.size() < width : (number.size() > 1 && number[0] == '0')) continue;
    if (width > 0 && number.size() > width && number[0] == '0') continue;
    out.push_back({(folder.empty() ? fs::path(name) : folder / name).string(), std::stod(number)});
  }
  if (ec) throw InputError(path + ": cannot list " + folder.string() + ": " + ec.message());
  if (out.empty()) throw InputError(path + ": no file matches the pattern");
  std::sort(out.begin(), out.end(),
            [](const SeriesFile& a, const SeriesFile& b) { return a.time < b.time; });
  return out;
}

std::vector<SeriesFile> list_pvd(const std::string& path) {
  const std::string bytes = text::read_whole_file(path);
  const xml::Document doc = xml::parse(path, bytes);
  const xml::Element& root = doc.root();
  const auto fail = [&](const xml::Element& e, const std::string& problem) {
    throw InputError(text::printable(path + ": line " + std::to_string(e.line) + ": " + problem));
  };
  const std::string* type = root.attribute("type");
  if (root.name != "VTKFile" || !type || *type != "Collection")
    fail(root, "not a VTK collection (VTKFile type Collection)");
  const xml::Element* collection = doc.child(root, "Collection");
  if (!collection) fail(root, "no Collection element");
  const fs::path folder = fs::path(path).parent_path();
  std::vector<SeriesFile> out;
  for (const xml::Element* d : doc.children(*collection, "DataSet")) {
    const std::string* file = d->attribute("file");
    if (!file || file->empty()) fail(*d, "DataSet has no file");
    const std::string* part = d->attribute("part");
    if (part && *part != "0" && !part->empty())
      fail(*d, "DataSet part " + *part +
                   ": pray renders one dataset per timestep (save the parts as one .pvtu)");
    double time = double(out.size());
    if (const std::string* t = d->attribute("timestep"))
      if (!text::parse_real(*t, time) || !std::isfinite(time))
        fail(*d, "timestep '" + *t + "' is not a number");
    out.push_back({(folder / *file).string(), time});
  }
  if (out.empty()) fail(*collection, "the collection names no DataSet");
  std::stable_sort(out.begin(), out.end(),
                   [](const SeriesFile& a, const SeriesFile& b) { return a.time < b.time; });
  for (size_t i = 1; i < out.size(); ++i)
    if (out[i].time == out[i - 1].time)
      throw InputError(text::printable(path + ": two DataSets at timestep " +
                                       text::format_real(out[i].time) +
                                       ": pray renders one dataset per timestep"));
  return out;
}

}  // namespace

bool is_mesh_series(const std::string& path) {
  if (text::lower_extension(path) == ".pvd") return true;
  std::string prefix, suffix;
  size_t width = 0;
  return split_pattern(path, prefix, width, suffix);
}

std::vector<SeriesFile> list_mesh_series(const std::string& path) {
  return text::lower_extension(path) == ".pvd" ? list_pvd(path) : list_pattern(path);
}

}  // namespace pray
