// host/util/inflate.h — zlib-compressed blocks (RFC 1950) back into bytes,
// through Debian's zlib.
//
// Owns: inflating one block into a buffer of the size its header promises,
// with the promise checked (a block cannot expand beyond deflate's largest
// ratio, and must fill exactly what it promised).  The sizes are input:
// callers check them against the file before they allocate.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace pray {

// Deflate expands at most 1032:1 (a 258-byte match in 2 bits), plus the
// zlib header and trailer: the most bytes `compressed` bytes can inflate to.
uint64_t inflate_bound(uint64_t compressed);

// Inflates the zlib stream in[0, in_size) into out[0, out_size).  Returns ""
// when it fills out exactly and the stream ends there, else the problem
// ("corrupt data (...)", "inflates to fewer bytes than ...", ...).
std::string inflate_block(const unsigned char* in, size_t in_size, unsigned char* out,
                          size_t out_size);

}  // namespace pray
