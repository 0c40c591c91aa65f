#include "util/inflate.h"

#include <zlib.h>

#include <algorithm>
#include <climits>

namespace pray {

uint64_t inflate_bound(uint64_t compressed) {
  return compressed > UINT64_MAX / 1032 ? UINT64_MAX : compressed * 1032 + 64;
}

std::string inflate_block(const unsigned char* in, size_t in_size, unsigned char* out,
                          size_t out_size) {
  z_stream z{};
  if (inflateInit(&z) != Z_OK) return "zlib cannot start";
  // zlib counts in 32-bit units: feed and drain in slices below 1 GiB.
  constexpr size_t kSlice = size_t(1) << 30;
  size_t in_done = 0, out_done = 0;
  int rc = Z_OK;
  while (rc == Z_OK) {
    if (z.avail_in == 0 && in_done < in_size) {
      const size_t n = std::min(kSlice, in_size - in_done);
      z.next_in = const_cast<unsigned char*>(in + in_done);
      z.avail_in = uInt(n);
      in_done += n;
    }
    if (z.avail_out == 0 && out_done < out_size) {
      const size_t n = std::min(kSlice, out_size - out_done);
      z.next_out = out + out_done;
      z.avail_out = uInt(n);
      out_done += n;
    }
    if (z.avail_out == 0) {
      // Every promised byte is there: the stream must end now.  One byte
      // of room tells "ends here" from "has more".
      unsigned char extra = 0;
      z.next_out = &extra;
      z.avail_out = 1;
      rc = inflate(&z, Z_FINISH);
      const bool more = z.avail_out == 0;
      inflateEnd(&z);
      if (rc == Z_STREAM_END && !more) return "";
      if (rc == Z_DATA_ERROR) return std::string("corrupt data (") + (z.msg ? z.msg : "zlib") + ")";
      return "inflates to more than the " + std::to_string(out_size) + " bytes its header says";
    }
    rc = inflate(&z, Z_NO_FLUSH);
    if (rc == Z_BUF_ERROR && z.avail_in == 0 && in_done == in_size) break;  // input exhausted
  }
  const size_t produced = out_done - z.avail_out;
  std::string problem;
  if (rc == Z_STREAM_END) {
    problem = produced == out_size ? ""
                                   : "inflates to " + std::to_string(produced) +
                                         " bytes, its header says " + std::to_string(out_size);
  } else if (rc == Z_DATA_ERROR || rc == Z_NEED_DICT) {
    problem = std::string("corrupt data (") + (z.msg ? z.msg : "zlib") + ")";
  } else if (rc == Z_MEM_ERROR) {
    problem = "zlib ran out of memory";
  } else {
    problem = "truncated: the compressed block ends after " + std::to_string(produced) + " of " +
              std::to_string(out_size) + " bytes";
  }
  inflateEnd(&z);
  return problem;
}

}  // namespace pray
