#include "app/outputs.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <system_error>
#include <vector>

#include "io/image.h"
#include "mesh/loaders.h"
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

// Why the output `path` cannot be written, or "": what is there must be a
// file pray may replace (a regular file, or a symbolic link, which is
// replaced, never its target), or a character device or FIFO, written in
// place (util/atomic_file.h); a folder that does not exist yet must be
// creatable, and the folder it goes in writable.  `folders_checked` keeps
// each folder's verdict (a pattern's frames share folders).
std::string output_problem(const std::string& path, std::set<std::string>& folders_checked) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) return "is a folder, not a file";
    if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)) {
      if (::access(path.c_str(), W_OK) != 0)
        return std::string("cannot be written: ") + std::strerror(errno);
      return "";  // written in place: its folder is not touched
    }
    if (!S_ISREG(st.st_mode))
      return S_ISBLK(st.st_mode) ? "is a block device (pray writes files, character devices and "
                                   "FIFOs)"
                                 : "is not a regular file";
  }
  // The nearest folder that exists: every name below it is made a folder.
  fs::path folder = fs::path(path).parent_path();
  if (folder.empty()) folder = ".";
  if (!folders_checked.insert(folder.string()).second) return "";
  for (fs::path at = folder;;) {
    struct stat fst {};
    if (::stat(at.c_str(), &fst) == 0) {
      if (!S_ISDIR(fst.st_mode)) return at.string() + " is not a folder";
      if (::access(at.c_str(), W_OK | X_OK) != 0)
        return "cannot create files in " + at.string() + ": " + std::strerror(errno);
      return "";
    }
    // ENOTDIR: a file on the way, found as such further up
    if (errno != ENOENT && errno != ENOTDIR)
      return "cannot reach " + at.string() + ": " + std::strerror(errno);
    fs::path up = at.parent_path();
    if (up.empty()) up = ".";
    if (up == at) return "";
    at = up;
  }
}

}  // namespace

void check_outputs(const RenderOptions& o) {
  std::vector<Named> inputs, outputs;
  const auto input = [&](const std::string& option, const std::string& path) {
    inputs.push_back({option, path, key_of(path)});
  };
  if (!o.mesh_path.empty())
    for (const std::string& file : mesh_input_files(o.mesh_path))
      input(file == o.mesh_path ? "--mesh" : "--mesh " + o.mesh_path + ", which reads", file);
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

  std::set<std::string> folders_checked;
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
    const std::string problem = output_problem(outputs[i].path, folders_checked);
    if (!problem.empty())
      throw InputError(outputs[i].option + " " + outputs[i].path + ": " + problem);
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
