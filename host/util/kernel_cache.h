// host/util/kernel_cache.h — the damaged entries of PoCL's kernel cache.
// PoCL keeps a built program as <cache>/<2 letters>/<hash>/program.bc (LLVM
// bitcode) with each kernel's machine code under it as <kernel>/<work-group
// shape>/<kernel>.so (ELF), and loads them without checking: a truncated
// file aborts every run that builds the same program (an assertion in
// PoCL, SIGABRT) until the entry is deleted.  pray checks the entries
// before PoCL starts and removes the damaged ones, which PoCL then builds
// again.
// Owns: the structural checks (bitcode: its top-level blocks end where the
// file does; ELF: its headers, segments and sections lie inside the file)
// and the removal.  Knows nothing of OpenCL.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace pray {

// "" when `bytes` is a whole LLVM bitcode file (raw, or in its wrapper):
// top-level blocks that end where the file does, a module and the string
// table after it (LLVM 5 on); else what is wrong ("truncated: a block of
// 1200 bytes at byte 40 ends past the file's 100").
std::string bitcode_problem(std::string_view bytes);
// "" when `bytes` is an ELF file whose program and section headers,
// segments and sections all lie inside it, else what is wrong.
std::string elf_problem(std::string_view bytes);

// Removes every entry of the cache folder `cache` (<cache>/<xx>/<hash>/)
// holding a damaged program.bc, *.bc or *.so; returns "<entry>: <file>:
// <problem>" for each one removed.  Files are read only if they are
// regular files of at most 256 MiB; an entry that cannot be removed is
// reported the same way.
std::vector<std::string> remove_damaged_kernel_cache_entries(const std::string& cache);

}  // namespace pray
