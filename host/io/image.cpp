// host/io/image.cpp — EXR (OpenEXR), PNG (libpng) and PPM files for pray::Image, the comparison
// behind `pray compare`, and `%04d` frame names.
//
// Error style: the format code below throws bare reasons ("truncated file"); write_image and
// read_image catch them and throw one line "cannot write|read <path>: <reason>".
#include "io/image.h"

#include <ImfChannelList.h>
#include <ImfCompression.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfThreading.h>
#include <ImfTileDescription.h>
#include <fcntl.h>
#include <half.h>
#include <png.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <system_error>

#include "util/atomic_file.h"
#include "util/memory.h"
#include "util/parallel.h"

namespace pray {
namespace {

using Bytes = std::vector<unsigned char>;

// Refuse images no renderer output reaches before allocating for them: a corrupt header must
// give an error, not a multi-gigabyte allocation.  2^27 pixels are 2 GiB of float RGBA.
constexpr long long kMaxSide = 1 << 16;
constexpr long long kMaxPixels = 1LL << 27;
constexpr size_t kMaxFileBytes = size_t(1) << 32;

constexpr const char* kChannelNames[4] = {"R", "G", "B", "A"};

[[noreturn]] void fail(const std::string& reason) {
  throw std::runtime_error(reason);
}

std::string errno_text(int err) {
  return std::error_code(err, std::generic_category()).message();
}

std::string dims(long long w, long long h) {
  return std::to_string(w) + "x" + std::to_string(h);
}

void check_size(long long w, long long h) {
  if (w <= 0 || h <= 0) fail("invalid image size " + dims(w, h));
  if (w > kMaxSide || h > kMaxSide || w * h > kMaxPixels) {
    fail("image size " + dims(w, h) + " exceeds the limit (" + std::to_string(kMaxSide) +
         " per side, " + std::to_string(kMaxPixels) + " pixels)");
  }
}

// Library messages may span lines (OpenEXR nests them) and quote the file
// (attribute names): ours are one line of printable text, other control
// bytes written as \xNN so that a hostile file cannot drive the terminal.
std::string one_line(const std::string& s) {
  std::string out;
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\n' || c == '\r') {
      out.push_back(' ');
    } else if (u < 0x20 || u == 0x7f) {
      char hex[5];
      std::snprintf(hex, sizeof hex, "\\x%02x", u);
      out += hex;
    } else {
      out.push_back(c);
    }
  }
  while (!out.empty() && (out.back() == ' ' || out.back() == '.')) out.pop_back();
  return out;
}

// Refuses to allocate what this process may not (util/memory.h), before it does: "the image
// (8192x8192) needs 1.0 GiB, 512.0 MiB available (PRAY_MEMORY_LIMIT)".
void check_room(const std::string& what, double bytes) {
  const AvailableMemory available = available_memory();
  const uint64_t needed = saturating_bytes(bytes);
  if (needed > available.bytes)
    fail(what + " needs " + format_bytes(needed) + ", " + format_bytes(available.bytes) +
         " available (" + available.source + ")");
}

float clamp01(float v) {
  return v > 0.0f ? std::min(v, 1.0f) : 0.0f;
}  // NaN -> 0

// round(clamp01(v) * 255), halves away from zero (std::lround's rounding):
// for x >= 0, floor(x + 0.5) with the sum exact in double, which compilers
// turn into vector code.
uint8_t to_byte(float v) {
  return static_cast<uint8_t>(int(double(clamp01(v) * 255.0f) + 0.5));
}

}  // namespace

void composite_rgb8(const float* rgba, const std::array<float, 3>& bg, uint8_t* out) {
  const float uncovered = 1.0f - clamp01(rgba[3]);
  for (size_t c = 0; c < 3; ++c) out[c] = to_byte(rgba[c] + uncovered * bg[c]);
}

namespace {

// ---------------------------------------------------------------------------------------------
// 8-bit output shared by PNG and PPM: the premultiplied colour composited over the background,
// out = C + (1 - A) bg, clamped and rounded; alpha (= A) appended when with_alpha.  No transfer
// curve: the transfer function's colours are display colours already.
std::vector<uint8_t> to_8bit(const Image& image, const std::array<float, 3>& bg, bool with_alpha) {
  const size_t pixels = size_t(image.width) * size_t(image.height);
  const size_t channels = with_alpha ? 4 : 3;
  std::vector<uint8_t> out(pixels * channels);
  const size_t parts = pixels >= (size_t(1) << 20) ? size_t(usable_cpus()) : 1;
  run_on_threads(parts, [&](size_t part) {
    for (size_t i = pixels * part / parts; i < pixels * (part + 1) / parts; ++i) {
      uint8_t* o = &out[i * channels];
      composite_rgb8(&image.rgba[i * 4], bg, o);
      // Already composited: the pixel is opaque (PNG alpha is straight, so
      // writing A here would apply coverage twice in every viewer).
      if (with_alpha) o[3] = 255;
    }
  });
  return out;
}

void write_all(FILE* file, const void* data, size_t n) {
  if (std::fwrite(data, 1, n, file) != n) fail(errno_text(errno));
}

// ---------------------------------------------------------------------------------------------
// EXR

// OpenEXR output onto AtomicFile's FILE* (so that opening errors are its errno text); it
// carries the final name, so OpenEXR's messages name the file the user asked for.
class ExrFileStream : public Imf::OStream {
 public:
  ExrFileStream(FILE* file, const char* name) : Imf::OStream(name), file_(file) {}
  void write(const char c[], int n) override {
    if (std::fwrite(c, 1, size_t(n), file_) != size_t(n)) throw Iex::IoExc(errno_text(errno));
  }
  uint64_t tellp() override { return uint64_t(ftello(file_)); }
  void seekp(uint64_t pos) override {
    if (fseeko(file_, off_t(pos), SEEK_SET) != 0) throw Iex::IoExc(errno_text(errno));
  }

 private:
  FILE* file_;
};

// OpenEXR input from the file's bytes in memory; every read is bounds-checked.
class ExrMemoryStream : public Imf::IStream {
 public:
  ExrMemoryStream(Bytes& bytes, const char* name)
      : Imf::IStream(name), data_(reinterpret_cast<char*>(bytes.data())), size_(bytes.size()) {}
  bool isMemoryMapped() const override { return true; }
  char* readMemoryMapped(int n) override { return take(n); }
  bool read(char c[], int n) override {
    std::memcpy(c, take(n), size_t(n));
    return pos_ < size_;
  }
  uint64_t tellg() override { return pos_; }
  void seekg(uint64_t pos) override { pos_ = pos; }  // a bad offset fails at the next read

 private:
  char* take(int n) {
    if (n < 0 || pos_ > size_ || uint64_t(n) > size_ - pos_) {
      throw Iex::InputExc("truncated file (unexpected end of data)");
    }
    char* p = data_ + pos_;
    pos_ += uint64_t(n);
    return p;
  }
  char* data_;
  uint64_t size_, pos_ = 0;
};

// OpenEXR allocates its chunk tables from the header's data window: make it refuse a corrupt
// header's huge window itself (process-wide; pray is the only OpenEXR user in the process).
void limit_exr_size() {
  static std::once_flag once;
  std::call_once(once, [] {
    Imf::Header::setMaxImageSize(int(kMaxSide), int(kMaxSide));
    Imf::Header::setMaxTileSize(int(kMaxSide), int(kMaxSide));
  });
}

// OpenEXR compresses a file's blocks of lines on its global thread pool: as
// many threads as this process may use.
void use_exr_threads() {
  static std::once_flag once;
  std::call_once(once, [] { Imf::setGlobalThreadCount(usable_cpus()); });
}

void write_exr(FILE* file, const std::string& name, const Image& image, bool half) {
  use_exr_threads();
  Imf::Header header(image.width, image.height);
  // Lossless and fast: run lengths of the bytes' differences (ZIP's byte
  // planes and predictor without its deflate, which takes most of ZIP's
  // time at any zlib level); a rendered frame's background and the high
  // bytes of its floats are runs (docs/benchmarks/cluster/NOTES.md).
  header.compression() = Imf::RLE_COMPRESSION;
  const Imf::PixelType type = half ? Imf::HALF : Imf::FLOAT;
  // OutputFile does not convert between frame-buffer and file types, so half data is
  // converted here.
  std::vector<::half> halves;
  const char* base = reinterpret_cast<const char*>(image.rgba.data());
  size_t sample = sizeof(float);
  if (half) {
    halves.assign(image.rgba.begin(), image.rgba.end());
    base = reinterpret_cast<const char*>(halves.data());
    sample = sizeof(::half);
  }
  Imf::FrameBuffer frame;
  for (size_t c = 0; c < 4; ++c) {
    header.channels().insert(kChannelNames[c], Imf::Channel(type));
    frame.insert(kChannelNames[c], Imf::Slice::Make(type, base + c * sample, header.dataWindow(),
                                                    4 * sample, 4 * sample * size_t(image.width)));
  }
  ExrFileStream stream(file, name.c_str());
  // The line-offset table is written by the destructor, so this scope ends before commit().
  Imf::OutputFile out(stream, header);
  out.setFrameBuffer(frame);
  out.writePixels(image.height);
}

// How many times its size a chunk of this compression can decode to, at most (a little more
// than the scheme allows): deflate (ZIP, ZIPS, PXR24 after its 24-bit step) 1032:1, RLE 64:1
// (128 bytes from 2), B44A 11:1 (a flat 4x4 block in 3 bytes), PIZ's Huffman runs a few hundred
// to one; DWA's zlib over run-length coded blocks has no small bound.
double exr_expansion(Imf::Compression c) {
  switch (c) {
    case Imf::NO_COMPRESSION:
      return 1;
    case Imf::RLE_COMPRESSION:
      return 64;
    case Imf::ZIPS_COMPRESSION:
    case Imf::ZIP_COMPRESSION:
      return 1100;
    case Imf::PXR24_COMPRESSION:
      return 1500;
    case Imf::B44_COMPRESSION:
    case Imf::B44A_COMPRESSION:
      return 16;
    case Imf::PIZ_COMPRESSION:
      return 4096;
    default:
      return 65536;
  }
}

// Lines per chunk of a scan-line file (OpenEXR's table).
int exr_lines_per_chunk(Imf::Compression c) {
  switch (c) {
    case Imf::ZIP_COMPRESSION:
    case Imf::PXR24_COMPRESSION:
      return 16;
    case Imf::PIZ_COMPRESSION:
    case Imf::B44_COMPRESSION:
    case Imf::B44A_COMPRESSION:
    case Imf::DWAA_COMPRESSION:
      return 32;
    case Imf::DWAB_COMPRESSION:
      return 256;
    default:
      return 1;
  }
}

// The header's windows bounded by what the file can hold, before OpenEXR or we allocate for
// them (as for PNG): the chunk offset table, 8 bytes per scan-line block or tile, is in the
// file; the data window's samples fit its bytes at the compression's best ratio; the display
// window (whose pixels without data are made up, transparent black) is no larger.  A 392-byte
// file with a 1x1 data window and a 2^27-pixel display window took 2 GiB.
void check_exr_header(const Imf::Header& header, size_t file_bytes) {
  const Imath::Box2i data = header.dataWindow(), display = header.displayWindow();
  const double dw = double(data.max.x) - data.min.x + 1, dh = double(data.max.y) - data.min.y + 1;
  const double w = double(display.max.x) - display.min.x + 1;
  const double h = double(display.max.y) - display.min.y + 1;
  check_size((long long)std::clamp(dw, -1.0, 1e12), (long long)std::clamp(dh, -1.0, 1e12));
  check_size((long long)std::clamp(w, -1.0, 1e12), (long long)std::clamp(h, -1.0, 1e12));
  const std::string in = " in " + std::to_string(file_bytes) + " bytes)";
  double chunks = std::ceil(dh / exr_lines_per_chunk(header.compression()));
  if (header.hasTileDescription()) {
    const Imf::TileDescription& t = header.tileDescription();
    chunks = std::ceil(dw / std::max(1u, t.xSize)) * std::ceil(dh / std::max(1u, t.ySize));
  }
  if (8 * chunks > double(file_bytes))
    fail("truncated or corrupt file (" + std::to_string((long long)chunks) + " chunks" + in);
  double pixel_bytes = 0;  // file bytes per pixel, all channels at their sampling
  for (auto it = header.channels().begin(); it != header.channels().end(); ++it) {
    const Imf::Channel& ch = it.channel();
    const double sample = ch.type == Imf::HALF ? 2 : 4;
    pixel_bytes += sample / std::max(1.0, double(ch.xSampling) * double(ch.ySampling));
  }
  pixel_bytes = std::max(pixel_bytes, 1.0);
  const double most = exr_expansion(header.compression()) * double(file_bytes) / pixel_bytes;
  if (dw * dh > most)
    fail("truncated or corrupt file (data window of " + dims((long long)dw, (long long)dh) + in);
  if (w * h > most)
    fail("truncated or corrupt file (display window of " + dims((long long)w, (long long)h) + in);
}

// Bytes OpenEXR 3.1 reads for an attribute of a fixed-size type, whatever its size field says
// (Header::readFrom does not seek to the next attribute by the size); 0 for the others.
size_t exr_fixed_size(const std::string& type) {
  static const std::pair<const char*, size_t> kFixed[] = {
      {"box2i", 16},      {"box2f", 16},   {"chromaticities", 32},
      {"compression", 1}, {"double", 8},   {"envmap", 1},
      {"float", 4},       {"int", 4},      {"keycode", 28},
      {"lineOrder", 1},   {"m33f", 36},    {"m33d", 72},
      {"m44f", 64},       {"m44d", 128},   {"rational", 8},
      {"tiledesc", 9},    {"timecode", 8}, {"v2i", 8},
      {"v2f", 8},         {"v2d", 16},     {"v3i", 12},
      {"v3f", 12},        {"v3d", 24},     {"deepImageState", 1}};
  for (const auto& [name, bytes] : kFixed)
    if (type == name) return bytes;
  return 0;
}

// Walks the headers as OpenEXR 3.1 reads them, before it does: OpenEXR allocates what an
// attribute claims before reading it (an unknown type's size, a preview's width x height x 4),
// and fuzz_image found 1.8 GB asked for by a file of a few hundred bytes.  Every claim must fit
// in the bytes left.
void check_exr_attributes(const Bytes& bytes, int version) {
  size_t at = 8;
  const auto need = [&](uint64_t n, const std::string& what) {
    if (n > bytes.size() - at)
      fail("truncated or corrupt file (" + what + " of " + std::to_string(n) + " bytes in " +
           std::to_string(bytes.size()) + ")");
  };
  const auto le32 = [&] {
    need(4, "header");
    const uint32_t v = uint32_t(bytes[at]) | uint32_t(bytes[at + 1]) << 8 |
                       uint32_t(bytes[at + 2]) << 16 | uint32_t(bytes[at + 3]) << 24;
    at += 4;
    return v;
  };
  const auto cstring = [&] {  // OpenEXR's names: at most 255 bytes and a terminator
    const size_t start = at;
    while (at < bytes.size() && bytes[at] != 0 && at - start < 256) ++at;
    if (at >= bytes.size() || bytes[at] != 0) fail("truncated or corrupt file (header)");
    return std::string(reinterpret_cast<const char*>(&bytes[start]), at++ - start);
  };
  const bool multipart = (version & 0x1000) != 0;
  for (;;) {
    for (std::string name; !(name = cstring()).empty();) {
      const std::string type = cstring();
      const uint32_t size = le32();
      const std::string what = "attribute \"" + name + "\"";
      if (type == "chlist") {  // channel records up to an empty name; the size is not used
        while (!cstring().empty()) need(16, what), at += 16;
      } else if (type == "preview") {
        const uint64_t w = le32(), h = le32();
        need(4 * w * h, what);
        at += size_t(4 * w * h);
      } else if (const size_t fixed = exr_fixed_size(type)) {
        need(fixed, what);
        at += fixed;
      } else {  // string, vectors, unknown types: the size is allocated, then read
        need(size, what);
        at += size;
      }
    }
    if (!multipart || at >= bytes.size() || bytes[at] == 0) return;
  }
}

// The first header of the file (magic, version, attributes), read on its own.
Imf::Header read_exr_header(Bytes& bytes, const std::string& path) {
  if (bytes.size() < 8) fail("truncated file (no header)");
  const auto le32 = [&](size_t at) {
    return int(uint32_t(bytes[at]) | uint32_t(bytes[at + 1]) << 8 | uint32_t(bytes[at + 2]) << 16 |
               uint32_t(bytes[at + 3]) << 24);
  };
  int version = le32(4);
  check_exr_attributes(bytes, version);
  ExrMemoryStream stream(bytes, path.c_str());
  stream.seekg(8);
  Imf::Header header;
  header.readFrom(stream, version);
  return header;
}

// The image is the display window; data-window pixels outside it are cropped, display pixels
// without data are transparent black.  A missing A channel reads as 1 where there is data.
Image read_exr(Bytes& bytes, const std::string& path) {
  limit_exr_size();
  check_exr_header(read_exr_header(bytes, path), bytes.size());
  ExrMemoryStream stream(bytes, path.c_str());
  Imf::InputFile file(stream);
  const Imf::Header& header = file.header();
  const Imf::ChannelList& channels = header.channels();
  for (size_t c = 0; c < 3; ++c) {
    if (!channels.findChannel(kChannelNames[c])) {
      std::string found;
      for (auto it = channels.begin(); it != channels.end(); ++it) {
        found += std::string(found.empty() ? "" : ", ") + it.name();
      }
      fail(std::string("no ") + kChannelNames[c] +
           " channel (channels: " + (found.empty() ? "none" : found) + ")");
    }
  }
  const Imath::Box2i data = header.dataWindow(), display = header.displayWindow();
  const long long dw = (long long)data.max.x - data.min.x + 1;
  const long long dh = (long long)data.max.y - data.min.y + 1;
  const long long w = (long long)display.max.x - display.min.x + 1;
  const long long h = (long long)display.max.y - display.min.y + 1;
  check_size(dw, dh);
  check_size(w, h);
  if (!file.isComplete()) fail("truncated file (pixel data missing)");
  check_room("the image (" + dims(w, h) + ")",
             16.0 * double(dw * dh) + (data == display ? 0.0 : 16.0 * double(w * h)));

  Image pixels{int(dw), int(dh)};
  Imf::FrameBuffer frame;
  for (size_t c = 0; c < 4; ++c) {
    frame.insert(kChannelNames[c],
                 Imf::Slice::Make(Imf::FLOAT, &pixels.rgba[c], data, 4 * sizeof(float),
                                  4 * sizeof(float) * size_t(dw), 1, 1, c == 3 ? 1.0 : 0.0));
  }
  file.setFrameBuffer(frame);
  file.readPixels(data.min.y, data.max.y);
  if (data == display) return pixels;

  Image image{int(w), int(h)};
  const int x0 = std::max(data.min.x, display.min.x), x1 = std::min(data.max.x, display.max.x);
  const int y0 = std::max(data.min.y, display.min.y), y1 = std::min(data.max.y, display.max.y);
  for (int y = y0; y <= y1 && x0 <= x1; ++y) {
    std::copy_n(pixels.pixel(x0 - data.min.x, y - data.min.y), size_t(x1 - x0 + 1) * 4,
                image.pixel(x0 - display.min.x, y - display.min.y));
  }
  return image;
}

// ---------------------------------------------------------------------------------------------
// PNG
//
// libpng reports errors by longjmp.  The functions that call setjmp (png_*_guarded) hold no
// C++ objects and keep all state in a PngContext behind a pointer, so no destructor is skipped
// and no local is clobbered; the callbacks jumped over are plain C-style code.  Buffers and the
// libpng structs are owned by the caller, outside the jump.

struct PngContext {
  bool writing = false;
  png_structp png = nullptr;
  png_infop info = nullptr;
  char message[256] = {};  // libpng's error text
  // Reading: the file's bytes.
  const unsigned char* data = nullptr;
  size_t size = 0, pos = 0;
  // Writing: the temporary file and the errno of a failed write.
  FILE* file = nullptr;
  int write_errno = 0;
  // Image layout (after the read transforms).
  png_uint_32 width = 0, height = 0;
  int bit_depth = 0, channels = 0;
  size_t rowbytes = 0;

  ~PngContext() {
    if (writing) {
      png_destroy_write_struct(&png, &info);
    } else {
      png_destroy_read_struct(&png, &info, nullptr);
    }
  }
  // Creates the libpng structs; throws on allocation failure (before any setjmp).
  void create(bool for_writing);
};

void png_on_error(png_structp png, png_const_charp message) {
  auto* ctx = static_cast<PngContext*>(png_get_error_ptr(png));
  std::snprintf(ctx->message, sizeof ctx->message, "%s", message ? message : "libpng error");
  png_longjmp(png, 1);
}

void png_on_warning(png_structp, png_const_charp) {}  // e.g. a bad ancillary chunk: ignored

void png_read_bytes(png_structp png, png_bytep out, size_t n) {
  auto* ctx = static_cast<PngContext*>(png_get_io_ptr(png));
  if (n > ctx->size - ctx->pos) png_error(png, "truncated file");
  std::memcpy(out, ctx->data + ctx->pos, n);
  ctx->pos += n;
}

void png_write_bytes(png_structp png, png_bytep in, size_t n) {
  auto* ctx = static_cast<PngContext*>(png_get_io_ptr(png));
  if (std::fwrite(in, 1, n, ctx->file) != n) {
    ctx->write_errno = errno;
    png_error(png, "write failed");
  }
}

void png_flush_nothing(png_structp) {}  // AtomicFile::commit flushes

void PngContext::create(bool for_writing) {
  writing = for_writing;
  png = writing ? png_create_write_struct(PNG_LIBPNG_VER_STRING, this, png_on_error, png_on_warning)
                : png_create_read_struct(PNG_LIBPNG_VER_STRING, this, png_on_error, png_on_warning);
  if (png) info = png_create_info_struct(png);
  if (!png || !info) throw std::bad_alloc();
}

// Reads the header and asks for 8/16-bit RGB or RGBA rows; false on a libpng error.
bool png_read_header_guarded(PngContext* ctx) {
  if (setjmp(png_jmpbuf(ctx->png))) return false;
  png_set_read_fn(ctx->png, ctx, png_read_bytes);
  png_set_user_limits(ctx->png, png_uint_32(kMaxSide), png_uint_32(kMaxSide));
  png_read_info(ctx->png, ctx->info);
  png_set_expand(ctx->png);  // palette -> RGB, grey < 8 bits -> 8 bits, tRNS -> alpha
  png_set_gray_to_rgb(ctx->png);
  png_set_interlace_handling(ctx->png);
  png_read_update_info(ctx->png, ctx->info);
  ctx->width = png_get_image_width(ctx->png, ctx->info);
  ctx->height = png_get_image_height(ctx->png, ctx->info);
  ctx->bit_depth = png_get_bit_depth(ctx->png, ctx->info);
  ctx->channels = png_get_channels(ctx->png, ctx->info);
  ctx->rowbytes = png_get_rowbytes(ctx->png, ctx->info);
  return true;
}

// Reads the rows, then the rest up to IEND, so that a cut-off file is an error.
bool png_read_rows_guarded(PngContext* ctx, png_bytepp rows) {
  if (setjmp(png_jmpbuf(ctx->png))) return false;
  png_read_image(ctx->png, rows);
  png_read_end(ctx->png, nullptr);
  return true;
}

// The image data of a PNG as one zlib stream (RFC 1950) cut into pieces,
// deflated in strips of rows on threads of their own (as pigz does): each
// strip's rows 8-bit RGBA, each row with the Sub filter (PNG filter 1: a
// byte less the byte a pixel before), deflated alone at zlib level 1 (the
// default level 6 and libpng's adaptive filters cost several times the
// time for files a fifth smaller on rendered frames) and ended on a byte
// boundary (Z_SYNC_FLUSH; the last strip ends the stream), so that the
// strips concatenate into one deflate stream; their Adler-32 sums combine.
// The strips are cut by the image size alone, so the file does not depend
// on how many threads wrote it.
constexpr size_t kPngStripPixels = size_t(1) << 18;

std::vector<Bytes> png_image_data(const Image& image, const std::array<float, 3>& bg) {
  const size_t width = size_t(image.width), height = size_t(image.height);
  const size_t row_bytes = 4 * width + 1;  // the filter byte, then RGBA
  const size_t strip_rows = std::max<size_t>(1, kPngStripPixels / std::max<size_t>(1, width));
  const size_t strips = (height + strip_rows - 1) / strip_rows;
  std::vector<Bytes> out(strips + 2);  // the zlib header, the strips, the Adler-32
  std::vector<uLong> adler(strips, 1);
  std::vector<size_t> raw(strips, 0);
  std::vector<int> status(strips, Z_OK);
  const size_t workers = std::min(strips, size_t(usable_cpus()));
  run_on_threads(workers, [&](size_t worker) {
    Bytes rows, line(4 * width);
    for (size_t k = worker; k < strips; k += workers) {
      const size_t y0 = k * strip_rows, y1 = std::min(height, y0 + strip_rows);
      rows.resize((y1 - y0) * row_bytes);
      for (size_t y = y0; y < y1; ++y) {
        const float* in = &image.rgba[y * width * 4];
        for (size_t x = 0; x < width; ++x) {
          // Already composited: the pixel is opaque (PNG alpha is straight,
          // so writing A here would apply coverage twice in every viewer).
          composite_rgb8(in + 4 * x, bg, &line[4 * x]);
          line[4 * x + 3] = 255;
        }
        uint8_t* row = &rows[(y - y0) * row_bytes];
        row[0] = 1;  // Sub
        std::copy_n(line.begin(), std::min<size_t>(4, line.size()), row + 1);
        for (size_t i = 4; i < line.size(); ++i) row[1 + i] = uint8_t(line[i] - line[i - 4]);
      }
      raw[k] = rows.size();
      adler[k] = adler32(1, rows.data(), uInt(rows.size()));
      z_stream z{};
      if (deflateInit2(&z, 1, Z_DEFLATED, -15, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
        status[k] = Z_MEM_ERROR;
        continue;
      }
      Bytes& piece = out[k + 1];
      piece.resize(deflateBound(&z, uLong(rows.size())) + 16);
      z.next_in = rows.data();
      z.avail_in = uInt(rows.size());
      z.next_out = piece.data();
      z.avail_out = uInt(piece.size());
      const int rc = deflate(&z, k + 1 == strips ? Z_FINISH : Z_SYNC_FLUSH);
      const bool done = k + 1 == strips ? rc == Z_STREAM_END : rc == Z_OK && z.avail_in == 0;
      if (!done) status[k] = rc == Z_OK ? Z_BUF_ERROR : rc;
      piece.resize(z.total_out);
      deflateEnd(&z);
    }
  });
  for (const int rc : status)
    if (rc != Z_OK) fail(std::string("deflate failed (") + zError(rc) + ")");
  out.front() = {0x78, 0x01};  // deflate, 32 K window, the fastest level
  uLong sum = strips ? adler[0] : 1;
  for (size_t k = 1; k < strips; ++k) sum = adler32_combine(sum, adler[k], z_off_t(raw[k]));
  out.back() = {uint8_t(sum >> 24), uint8_t(sum >> 16), uint8_t(sum >> 8), uint8_t(sum)};
  return out;
}

// The signature and the header by libpng, then the image data as IDAT
// chunks of at most 2^30 bytes (libpng's own writer takes rows, not
// deflated data), then the end.
bool png_write_guarded(PngContext* ctx, const std::vector<Bytes>* data) {
  if (setjmp(png_jmpbuf(ctx->png))) return false;
  png_set_write_fn(ctx->png, ctx, png_write_bytes, png_flush_nothing);
  png_set_IHDR(ctx->png, ctx->info, ctx->width, ctx->height, 8, PNG_COLOR_TYPE_RGBA,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(ctx->png, ctx->info);
  static const png_byte kIdat[5] = "IDAT", kIend[5] = "IEND";
  constexpr size_t kMostChunk = size_t(1) << 30;
  // consecutive pieces gathered into chunks of kMostChunk at most
  size_t chunk = 0;
  for (const Bytes& piece : *data) chunk += piece.size();
  png_write_chunk_start(ctx->png, kIdat, png_uint_32(std::min(chunk, kMostChunk)));
  size_t left = std::min(chunk, kMostChunk);
  for (const Bytes& piece : *data)
    for (size_t at = 0; at < piece.size();) {
      if (left == 0) {
        png_write_chunk_end(ctx->png);
        chunk -= kMostChunk;
        left = std::min(chunk, kMostChunk);
        png_write_chunk_start(ctx->png, kIdat, png_uint_32(left));
      }
      const size_t n = std::min(left, piece.size() - at);
      png_write_chunk_data(ctx->png, piece.data() + at, n);
      at += n, left -= n;
    }
  png_write_chunk_end(ctx->png);
  png_write_chunk(ctx->png, kIend, nullptr, 0);
  return true;
}

void write_png(FILE* file, const Image& image, const WriteOptions& options) {
  const std::vector<Bytes> data = png_image_data(image, options.background);
  PngContext ctx;
  ctx.create(true);
  ctx.file = file;
  ctx.width = png_uint_32(image.width);
  ctx.height = png_uint_32(image.height);
  if (!png_write_guarded(&ctx, &data)) {
    fail(ctx.write_errno ? errno_text(ctx.write_errno) : std::string(ctx.message));
  }
}

std::vector<png_bytep> row_pointers(unsigned char* data, size_t rowbytes, size_t height) {
  std::vector<png_bytep> rows(height);
  for (size_t y = 0; y < height; ++y) rows[y] = data + y * rowbytes;
  return rows;
}

Image read_png(const Bytes& bytes) {
  PngContext ctx;
  ctx.create(false);
  ctx.data = bytes.data();
  ctx.size = bytes.size();
  if (!png_read_header_guarded(&ctx)) fail(ctx.message);
  check_size(ctx.width, ctx.height);
  // Deflate expands at most ~1032:1: a header promising far more pixels than the file can
  // hold is a corrupt or truncated file, refused before allocating for it.
  if (double(ctx.rowbytes + 1) * ctx.height > 1100.0 * double(bytes.size())) {
    fail("truncated or corrupt file (" + dims(ctx.width, ctx.height) + " in " +
         std::to_string(bytes.size()) + " bytes)");
  }
  if ((ctx.channels != 3 && ctx.channels != 4) || (ctx.bit_depth != 8 && ctx.bit_depth != 16)) {
    fail("unsupported PNG layout");  // cannot happen after the transforms above
  }
  check_room("the image (" + dims(ctx.width, ctx.height) + ")",
             double(ctx.rowbytes) * ctx.height + 16.0 * ctx.width * ctx.height);
  Bytes raster(ctx.rowbytes * ctx.height);
  std::vector<png_bytep> rows = row_pointers(raster.data(), ctx.rowbytes, ctx.height);
  if (!png_read_rows_guarded(&ctx, rows.data())) fail(ctx.message);

  Image image{int(ctx.width), int(ctx.height)};
  const size_t channels = size_t(ctx.channels), bytes_per = ctx.bit_depth == 16 ? 2 : 1;
  const float scale = ctx.bit_depth == 16 ? 65535.0f : 255.0f;
  for (size_t y = 0; y < ctx.height; ++y) {
    for (size_t x = 0; x < ctx.width; ++x) {
      const unsigned char* in = rows[y] + x * channels * bytes_per;
      float* out = image.pixel(int(x), int(y));
      out[3] = 1.0f;
      for (size_t c = 0; c < channels; ++c) {
        const unsigned char* s = in + c * bytes_per;
        const unsigned v = bytes_per == 2 ? (unsigned(s[0]) << 8 | s[1]) : s[0];  // big-endian
        out[c] = float(v) / scale;
      }
    }
  }
  return image;
}

// ---------------------------------------------------------------------------------------------
// PPM (and PGM: P2/P5 are read too, grey into R, G and B)

void write_ppm(FILE* file, const Image& image, const WriteOptions& options) {
  const std::vector<uint8_t> rgb = to_8bit(image, options.background, false);
  const std::string header =
      "P6\n" + std::to_string(image.width) + " " + std::to_string(image.height) + "\n255\n";
  write_all(file, header.data(), header.size());
  write_all(file, rgb.data(), rgb.size());
}

// Netpbm tokens: unsigned decimals separated by whitespace; '#' comments run to the line end.
class PnmScanner {
 public:
  PnmScanner(const Bytes& bytes, size_t pos) : d_(bytes), pos_(pos) {}

  unsigned long number(const char* what, unsigned long max) {
    skip_space();
    if (pos_ >= d_.size()) fail(std::string("truncated file (no ") + what + ")");
    if (!is_digit(d_[pos_])) fail(std::string("expected ") + what + at());
    unsigned long v = 0;
    while (pos_ < d_.size() && is_digit(d_[pos_])) {
      v = v * 10 + (d_[pos_++] - '0');
      if (v > max) fail(std::string(what) + " out of range (max " + std::to_string(max) + ")");
    }
    if (pos_ < d_.size() && !is_space(d_[pos_]) && d_[pos_] != '#') {
      fail(std::string("junk after ") + what + at());
    }
    return v;
  }
  // The single whitespace byte that ends a binary header.
  void end_of_header() {
    if (pos_ >= d_.size()) fail("truncated file (no pixel data)");
    if (!is_space(d_[pos_])) fail("no whitespace before the pixel data" + at());
    ++pos_;
  }
  size_t pos() const { return pos_; }
  size_t left() const { return d_.size() - pos_; }

 private:
  std::string at() const { return " at byte " + std::to_string(pos_); }
  static bool is_digit(unsigned char c) { return c >= '0' && c <= '9'; }
  static bool is_space(unsigned char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
  }
  void skip_space() {
    while (pos_ < d_.size()) {
      if (is_space(d_[pos_])) {
        ++pos_;
      } else if (d_[pos_] == '#') {
        while (pos_ < d_.size() && d_[pos_] != '\n' && d_[pos_] != '\r') ++pos_;
      } else {
        break;
      }
    }
  }
  const Bytes& d_;
  size_t pos_;
};

Image read_pnm(const Bytes& bytes) {
  const char kind = bytes.size() >= 2 ? char(bytes[1]) : '\0';
  const bool ascii = kind == '2' || kind == '3';
  const size_t channels = kind == '2' || kind == '5' ? 1 : 3;
  PnmScanner scan(bytes, 2);
  const unsigned long w = scan.number("width", kMaxSide), h = scan.number("height", kMaxSide);
  const unsigned long maxval = scan.number("maxval", 65535);
  if (maxval == 0) fail("maxval 0");
  check_size((long long)w, (long long)h);
  const size_t samples = size_t(w) * size_t(h) * channels;
  const size_t bytes_per = maxval > 255 ? 2 : 1;  // binary: 16-bit samples are big-endian
  if (ascii) {
    if (samples > (scan.left() + 1) / 2) fail("truncated file (too few samples)");
  } else {
    scan.end_of_header();
    if (scan.left() < samples * bytes_per) {
      fail("truncated file (" + std::to_string(scan.left()) + " of " +
           std::to_string(samples * bytes_per) + " bytes of pixel data)");
    }
  }
  check_room("the image (" + dims((long long)w, (long long)h) + ")", 16.0 * double(w) * double(h));
  Image image{int(w), int(h)};
  const size_t raster = scan.pos();
  for (size_t i = 0; i < samples; ++i) {
    unsigned long v = 0;
    if (ascii) {
      v = scan.number("sample", 65535);
    } else {
      const unsigned char* s = &bytes[raster + i * bytes_per];
      v = bytes_per == 2 ? ((unsigned long)(s[0]) << 8 | s[1]) : s[0];
    }
    if (v > maxval) fail("sample " + std::to_string(v) + " exceeds maxval");
    const float value = float(v) / float(maxval);
    float* out = &image.rgba[(i / channels) * 4];
    if (channels == 1) {
      out[0] = out[1] = out[2] = value;
    } else {
      out[i % 3] = value;
    }
    out[3] = 1.0f;
  }
  return image;
}

// ---------------------------------------------------------------------------------------------
// Files

enum class Format { kExr, kPng, kPpm, kUnknown };

Format format_from_extension(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  const size_t dot = path.find_last_of('.');
  std::string ext;
  if (dot != std::string::npos && (slash == std::string::npos || dot > slash)) {
    ext = path.substr(dot);
  }
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  if (ext == ".exr") return Format::kExr;
  if (ext == ".png") return Format::kPng;
  if (ext == ".ppm") return Format::kPpm;
  fail((ext.empty() ? std::string("no file extension") : "unknown extension \"" + ext + "\"") +
       " (supported: .exr, .png, .ppm)");
}

Format format_from_magic(const Bytes& b) {
  static const unsigned char kExrMagic[4] = {0x76, 0x2f, 0x31, 0x01};
  if (b.size() >= 4 && std::equal(kExrMagic, kExrMagic + 4, b.begin())) return Format::kExr;
  if (b.size() >= 8 && png_sig_cmp(b.data(), 0, 8) == 0) return Format::kPng;
  if (b.size() >= 2 && b[0] == 'P' && (b[1] == '2' || b[1] == '3' || b[1] == '5' || b[1] == '6')) {
    return Format::kPpm;
  }
  return Format::kUnknown;
}

Bytes read_all(const std::string& path) {
  // O_NONBLOCK: opening a FIFO must not wait for a writer (it is refused below).
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) fail(errno_text(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  // A FIFO or a device (/dev/zero) would be read until the size limit or forever.
  struct stat st {};
  if (::fstat(fd, &st) != 0) fail(errno_text(errno));
  if (S_ISDIR(st.st_mode)) fail(errno_text(EISDIR));
  if (!S_ISREG(st.st_mode)) fail("not a regular file");
  if (uint64_t(st.st_size) > kMaxFileBytes) fail("file too large");
  check_room("the file (" + std::to_string(st.st_size) + " bytes)", double(st.st_size));
  Bytes bytes(size_t(st.st_size));
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t got = ::read(fd, bytes.data() + done, bytes.size() - done);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) fail(errno_text(errno));
    if (got == 0) break;  // the file shrank while we read it
    done += size_t(got);
  }
  bytes.resize(done);
  return bytes;
}

std::string format_int(int value, int width, bool zero_pad) {
  const std::string digits = std::to_string(std::llabs((long long)value));
  const std::string sign = value < 0 ? "-" : "";
  const size_t len = sign.size() + digits.size();
  const std::string pad(width > int(len) ? size_t(width) - len : 0, zero_pad ? '0' : ' ');
  return zero_pad ? sign + pad + digits : pad + sign + digits;
}

}  // namespace

void check_image_path(const std::string& path) {
  format_from_extension(path);
}

void write_image(const std::string& path, const Image& image, const WriteOptions& options) {
  try {
    const Format format = format_from_extension(path);
    if (image.width <= 0 || image.height <= 0 ||
        image.rgba.size() != size_t(image.width) * size_t(image.height) * 4) {
      fail("invalid image (" + dims(image.width, image.height) + " with " +
           std::to_string(image.rgba.size()) + " floats)");
    }
    AtomicFile temp(path);
    switch (format) {
      case Format::kExr:
        write_exr(temp.get(), path, image, options.half);
        break;
      case Format::kPng:
        write_png(temp.get(), image, options);
        break;
      case Format::kPpm:
        write_ppm(temp.get(), image, options);
        break;
      case Format::kUnknown:
        break;
    }
    temp.commit();
  } catch (const std::bad_alloc&) {
    throw std::runtime_error("cannot write " + path + ": out of memory");
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot write " + path + ": " + one_line(e.what()));
  }
}

Image read_image(const std::string& path) {
  try {
    Bytes bytes = read_all(path);
    if (bytes.empty()) fail("empty file");
    switch (format_from_magic(bytes)) {
      case Format::kExr:
        return read_exr(bytes, path);
      case Format::kPng:
        return read_png(bytes);
      case Format::kPpm:
        return read_pnm(bytes);
      case Format::kUnknown:
        break;
    }
    fail("not an EXR, PNG or PPM image");
  } catch (const std::bad_alloc&) {
    throw std::runtime_error("cannot read " + path + ": out of memory");
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot read " + path + ": " + one_line(e.what()));
  }
}

ImageDiff compare_images(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height) {
    throw std::runtime_error("size mismatch: " + dims(a.width, a.height) + " vs " +
                             dims(b.width, b.height));
  }
  const size_t pixels = size_t(std::max(a.width, 0)) * size_t(std::max(a.height, 0));
  if (a.rgba.size() != pixels * 4 || b.rgba.size() != pixels * 4) {
    throw std::runtime_error("compare: malformed image (pixel count does not match its size)");
  }
  constexpr double kInf = std::numeric_limits<double>::infinity();
  ImageDiff diff;
  double sum = 0;
  for (size_t p = 0; p < pixels; ++p) {
    bool differs = false;
    for (size_t c = p * 4; c < p * 4 + 4; ++c) {
      const float x = a.rgba[c], y = b.rgba[c];
      if (x == y || (std::isnan(x) && std::isnan(y))) continue;
      differs = true;
      // A NaN against a number is as different as it gets (and must not vanish from max_abs).
      const double e = std::isnan(x) || std::isnan(y) ? kInf : std::fabs(double(x) - double(y));
      sum += e * e;
      diff.max_abs = std::max(diff.max_abs, e);
    }
    if (differs) ++diff.pixels_differing;
  }
  diff.rmse = pixels ? std::sqrt(sum / double(pixels * 4)) : 0.0;
  diff.psnr = diff.rmse == 0 ? kInf : 20.0 * std::log10(1.0 / diff.rmse);
  return diff;
}

// The pattern is parsed by hand (never handed to printf): `%%` is a literal `%`, and the one
// allowed conversion is `%d` with an optional zero flag and width.
std::string frame_path(const std::string& pattern, int frame, bool numbered) {
  auto bad = [&](const std::string& why) {
    return std::runtime_error("bad frame name pattern \"" + pattern + "\": " + why);
  };
  std::string out;
  bool converted = false;
  for (size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] != '%') {
      out += pattern[i];
      continue;
    }
    size_t j = i + 1;
    if (j < pattern.size() && pattern[j] == '%') {
      out += '%';
      i = j;
      continue;
    }
    const bool zero_pad = j < pattern.size() && pattern[j] == '0';
    while (j < pattern.size() && pattern[j] == '0') ++j;
    int width = 0;
    for (; j < pattern.size() && pattern[j] >= '0' && pattern[j] <= '9'; ++j) {
      width = width * 10 + (pattern[j] - '0');
      if (width > 64) throw bad("field width over 64");
    }
    if (j >= pattern.size() || pattern[j] != 'd') {
      throw bad("only %d, %Nd or %0Nd may number frames (write %% for a literal %)");
    }
    if (converted) throw bad("more than one frame-number conversion");
    converted = true;
    out += format_int(frame, width, zero_pad);
    i = j;
  }
  if (converted || !numbered) return out;
  const size_t slash = out.find_last_of('/');
  const size_t name = slash == std::string::npos ? 0 : slash + 1;
  const size_t dot = out.find_last_of('.');
  const std::string number = "_" + format_int(frame, 4, true);
  if (dot == std::string::npos || dot <= name) return out + number;  // no extension
  return out.substr(0, dot) + number + out.substr(dot);
}

}  // namespace pray
