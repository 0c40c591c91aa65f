#include "app/outputs.h"

#include <sys/stat.h>

#include <filesystem>
#include <stdexcept>
#include <system_error>
#include <vector>

#include "io/image.h"
#include "optics/transfer_function.h"
#include "util/error.h"
#include "util/log.h"

namespace pray {
namespace {

namespace fs = std::filesystem;

// A file as the file system sees it: (device, inode) when it exists, else
// its absolute path with symlinks of the existing part resolved.
struct FileKey {
  bool exists = false;
  dev_t dev = 0;
  ino_t ino = 0;
  std::string path;
  bool operator==(const FileKey& o) const {
    return exists && o.exists ? dev == o.dev && ino == o.ino
                              : !exists && !o.exists && path == o.path;
  }
};

FileKey key_of(const std::string& path) {
  FileKey k;
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    k.exists = true, k.dev = st.st_dev, k.ino = st.st_ino;
    return k;
  }
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  k.path = ec ? path : p.lexically_normal().string();
  return k;
}

struct Named {
  std::string option;  // "--mesh", "--out (frame 3)", ...
  std::string path;
  FileKey key;
};

}  // namespace

void check_outputs(const RenderOptions& o) {
  std::vector<Named> inputs, outputs;
  const auto input = [&](const std::string& option, const std::string& path) {
    inputs.push_back({option, path, key_of(path)});
  };
  if (!o.mesh_path.empty()) {
    input("--mesh", o.mesh_path);
    const std::string ext = fs::path(o.mesh_path).extension().string();
    if (ext == ".node" || ext == ".ele")  // the other file of the pair is read too
      input("--mesh", fs::path(o.mesh_path).replace_extension(ext == ".node" ? ".ele" : ".node"));
  }
  if (!is_transfer_function_preset(o.tf)) input("--tf", o.tf);
  if (!o.camera_file.empty()) input("--camera", o.camera_file);

  if (!o.out.empty()) {
    const bool numbered = o.frames > 1;
    for (int f = 0; f < o.frames; ++f) {
      std::string path;
      try {
        path = frame_path(o.out, f, numbered);
        if (f == 0) check_image_path(path);
      } catch (const std::runtime_error& e) {
        throw InputError("--out " + o.out + ": " + e.what());
      }
      outputs.push_back(
          {numbered ? "--out (frame " + std::to_string(f) + ")" : "--out", path, key_of(path)});
    }
  }
  if (!o.stats.empty()) outputs.push_back({"--stats", o.stats, key_of(o.stats)});

  for (size_t i = 0; i < outputs.size(); ++i) {
    for (const auto& in : inputs)
      if (outputs[i].key == in.key)
        throw InputError(outputs[i].option + " " + outputs[i].path +
                         ": would overwrite the input " + in.option + " " + in.path);
    // Frame names differ from each other; only --stats can meet one.
    if (outputs[i].option == "--stats")
      for (size_t j = 0; j < i; ++j)
        if (outputs[j].key == outputs[i].key)
          throw InputError("--stats " + outputs[i].path + ": names the same file as " +
                           outputs[j].option + " " + outputs[j].path);
  }
}

std::string frame_output(const RenderOptions& o, int f) {
  const std::string path = frame_path(o.out, f, o.frames > 1);
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty() && !fs::exists(parent)) {
    fs::create_directories(parent);
    log_info("created the folder " + parent.string() + " for --out");
  }
  return path;
}

}  // namespace pray
