// host/util/private_dir.h — folders that only this user can write, for what
// pray loads back as code (PoCL's kernel cache: a binary found there is run).
// Owns: creating such a folder, or checking that an existing one is one, and
// the fallback when none of the usual places is.
#pragma once

#include <string>
#include <vector>

namespace pray {

// Creates `path` (and its missing parents) with mode 0700, or accepts the
// existing folder when it is a real directory (not a symlink), owned by this
// user and writable by no one else.  Returns "" when `path` may be used, or
// why not ("owned by uid 1001", "a symbolic link", "writable by others").
std::string make_private_dir(const std::string& path);

// The first of `candidates` that make_private_dir accepts.  When none is,
// a fresh folder `<temp>/pray-XXXXXX` made by mkdtemp (mode 0700, removed at
// exit): private, but empty at every start (nothing cached).  "" if even that
// fails.  `refused` collects "<path>: <why>" for each candidate passed over.
std::string choose_private_dir(const std::vector<std::string>& candidates, const std::string& temp,
                               std::vector<std::string>* refused = nullptr);

}  // namespace pray
