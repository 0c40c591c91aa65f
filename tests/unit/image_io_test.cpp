// tests/unit/image_io_test.cpp — EXR/PNG/PPM round trips, files written by other encoders
// (16-bit, palette, grey, data windows), error handling, compare_images and frame_path.
#include <ImfChannelList.h>
#include <ImfCompression.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <gtest/gtest.h>
#include <half.h>
#include <png.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "io/image.h"
#include "test_support.h"

namespace fs = std::filesystem;
using pray::Image;
using pray::WriteOptions;

namespace {

// Premultiplied colours (C <= A) with varied coverage: transparent, partial and opaque pixels.
Image test_image(int w, int h) {
  Image image(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      float* p = image.pixel(x, y);
      const float a = float((x * 7 + y * 3) % 11) / 10.0f;
      p[0] = a * (float(x) + 0.5f) / float(w);
      p[1] = a * (float(y) + 0.5f) / float(h);
      p[2] = a * 0.3f;
      p[3] = a;
    }
  }
  return image;
}

// The one-line message of the runtime_error f throws ("" and a test failure if none).
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a std::runtime_error";
  return "";
}

void expect_error_naming(const std::string& message, const std::string& path,
                         const std::string& reason) {
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_NE(message.find(reason), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

std::vector<std::string> listing(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

// The expected 8-bit value of C composited over bg with coverage A.
float expected8(float c, float a, float bg) {
  const float v = std::clamp(c + (1.0f - std::clamp(a, 0.0f, 1.0f)) * bg, 0.0f, 1.0f);
  return float(std::lround(v * 255.0f)) / 255.0f;
}

// Writes a PNG straight through libpng: raw rows (16-bit big-endian) of the given colour type.
// The setjmp frame holds no C++ objects; the caller owns the file and the structs.
bool write_png_guarded(png_structp png, png_infop info, FILE* file, png_uint_32 w, png_uint_32 h,
                       int depth, int color_type, png_bytepp rows, const png_color* palette,
                       int colors, const png_byte* trans, int ntrans) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_init_io(png, file);
  png_set_IHDR(png, info, w, h, depth, color_type, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  if (palette) png_set_PLTE(png, info, palette, colors);
  if (trans) png_set_tRNS(png, info, trans, ntrans, nullptr);
  png_write_info(png, info);
  png_write_image(png, rows);
  png_write_end(png, nullptr);
  return true;
}

void write_raw_png(const std::string& path, int w, int h, int depth, int color_type,
                   std::vector<unsigned char> data, const std::vector<png_color>& palette = {},
                   const std::vector<png_byte>& trans = {}) {
  const size_t rowbytes = data.size() / size_t(h);
  std::vector<png_bytep> rows(static_cast<size_t>(h));
  for (size_t y = 0; y < rows.size(); ++y) rows[y] = data.data() + y * rowbytes;
  FILE* file = std::fopen(path.c_str(), "wb");
  ASSERT_NE(file, nullptr);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  const bool ok = write_png_guarded(png, info, file, png_uint_32(w), png_uint_32(h), depth,
                                    color_type, rows.data(),
                                    palette.empty() ? nullptr : palette.data(), int(palette.size()),
                                    trans.empty() ? nullptr : trans.data(), int(trans.size()));
  png_destroy_write_struct(&png, &info);
  std::fclose(file);
  ASSERT_TRUE(ok);
}

// Round trip of a file through truncation or byte corruption must throw or give a sane image.
void expect_reads_or_throws(const std::string& path) {
  try {
    const Image image = pray::read_image(path);
    EXPECT_GT(image.width, 0);
    EXPECT_EQ(image.rgba.size(), size_t(image.width) * size_t(image.height) * 4);
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

class ImageIo : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = pray::test::temp_dir("image-io"); }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  std::string dir_;
};

// ---------------------------------------------------------------------------------------------
// Round trips

TEST_F(ImageIo, ExrFloatIsExactAndRunLengthCompressed) {
  Image image = test_image(7, 5);
  image.pixel(1, 1)[0] = 1e-30f;  // float range beyond half, and signed values, survive
  image.pixel(2, 1)[1] = 3.0e30f;
  image.pixel(3, 1)[2] = -0.125f;
  pray::write_image(path("a.exr"), image);
  const Image back = pray::read_image(path("a.exr"));
  ASSERT_EQ(back.width, 7);
  ASSERT_EQ(back.height, 5);
  EXPECT_EQ(back.rgba, image.rgba);

  Imf::InputFile file(path("a.exr").c_str());
  EXPECT_EQ(file.header().compression(), Imf::RLE_COMPRESSION);
  for (const char* name : {"R", "G", "B", "A"}) {
    ASSERT_NE(file.header().channels().findChannel(name), nullptr) << name;
    EXPECT_EQ(file.header().channels().findChannel(name)->type, Imf::FLOAT) << name;
  }
}

TEST_F(ImageIo, ExrHalfIsWithinHalfPrecision) {
  const Image image = test_image(9, 4);
  WriteOptions options;
  options.half = true;
  pray::write_image(path("h.exr"), image, options);
  EXPECT_EQ(Imf::InputFile(path("h.exr").c_str()).header().channels().findChannel("R")->type,
            Imf::HALF);
  const Image back = pray::read_image(path("h.exr"));
  ASSERT_EQ(back.rgba.size(), image.rgba.size());
  for (size_t i = 0; i < image.rgba.size(); ++i) {
    // 11 significant bits; below 2^-14 the spacing is 2^-24.
    EXPECT_NEAR(back.rgba[i], image.rgba[i], std::fabs(image.rgba[i]) / 2048.0f + 6e-8f) << i;
  }
}

TEST_F(ImageIo, ExrDataWindowAndMissingAlpha) {
  // Display window 6x5, half RGB data in x 2..4, y 1..3 (no A channel), written by OpenEXR.
  Imf::Header header(Imath::Box2i({0, 0}, {5, 4}), Imath::Box2i({2, 1}, {4, 3}));
  std::vector<::half> rgb(3 * 3 * 3);
  for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = ::half(float(i) / 32.0f);
  Imf::FrameBuffer frame;
  for (size_t c = 0; c < 3; ++c) {
    const char* name = c == 0 ? "R" : c == 1 ? "G" : "B";
    header.channels().insert(name, Imf::Channel(Imf::HALF));
    frame.insert(name, Imf::Slice::Make(Imf::HALF, &rgb[c], header.dataWindow(), 6, 18));
  }
  {
    Imf::OutputFile out(path("dw.exr").c_str(), header);
    out.setFrameBuffer(frame);
    out.writePixels(3);
  }
  const Image image = pray::read_image(path("dw.exr"));
  ASSERT_EQ(image.width, 6);
  ASSERT_EQ(image.height, 5);
  for (int y = 0; y < 5; ++y) {
    for (int x = 0; x < 6; ++x) {
      const float* p = image.pixel(x, y);
      const bool inside = x >= 2 && x <= 4 && y >= 1 && y <= 3;
      for (int c = 0; c < 3; ++c) {
        const float want =
            inside ? float((size_t(y - 1) * 3 + size_t(x - 2)) * 3 + size_t(c)) / 32 : 0.0f;
        EXPECT_EQ(p[c], want) << x << "," << y << " c" << c;
      }
      EXPECT_EQ(p[3], inside ? 1.0f : 0.0f) << x << "," << y;
    }
  }
}

TEST_F(ImageIo, PngCompositesOverBackground) {
  Image image = test_image(6, 4);
  float* p = image.pixel(1, 0);  // the worked example: A = 0.5
  p[0] = 0.25f, p[1] = 0.0f, p[2] = 0.5f, p[3] = 0.5f;
  image.pixel(2, 0)[0] = 1.5f;  // clamped
  WriteOptions options;
  options.background = {0.2f, 0.4f, 0.6f};
  pray::write_image(path("a.png"), image, options);
  const Image back = pray::read_image(path("a.png"));
  ASSERT_EQ(back.width, 6);
  ASSERT_EQ(back.height, 4);
  const float* q = back.pixel(1, 0);  // 0.25 + 0.5*0.2, 0 + 0.5*0.4, 0.5 + 0.5*0.6, opaque
  EXPECT_EQ(q[0], 89.0f / 255);
  EXPECT_EQ(q[1], 51.0f / 255);
  EXPECT_EQ(q[2], 204.0f / 255);
  EXPECT_EQ(q[3], 1.0f);
  EXPECT_EQ(back.pixel(2, 0)[0], 1.0f);
  for (int y = 0; y < 4; ++y) {
    for (int x = 0; x < 6; ++x) {
      const float* in = image.pixel(x, y);
      const float* out = back.pixel(x, y);
      for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(out[c], expected8(in[c], in[3], options.background[size_t(c)])) << x << "," << y;
      }
      EXPECT_EQ(out[3], 1.0f) << x << "," << y;  // composited: opaque
    }
  }
}

// A frame larger than one strip of the PNG encoder (deflated in strips on
// threads into one zlib stream): libpng reads it back (inflate checks the
// stream and its Adler-32) to the same 8-bit pixels.
TEST_F(ImageIo, PngDeflatedInStripsReadsBackExactly) {
  const Image image = test_image(700, 801);  // 3 strips, the last one short
  WriteOptions options;
  options.background = {0.1f, 0.0f, 0.3f};
  pray::write_image(path("big.png"), image, options);
  const Image back = pray::read_image(path("big.png"));
  ASSERT_EQ(back.width, 700);
  ASSERT_EQ(back.height, 801);
  size_t differing = 0;
  for (int y = 0; y < 801; ++y)
    for (int x = 0; x < 700; ++x)
      for (int c = 0; c < 3; ++c)
        differing += back.pixel(x, y)[c] != expected8(image.pixel(x, y)[c], image.pixel(x, y)[3],
                                                      options.background[size_t(c)]);
  EXPECT_EQ(differing, 0u);
}

TEST_F(ImageIo, PpmCompositesAndDropsAlpha) {
  const Image image = test_image(5, 3);
  WriteOptions options;
  options.background = {1.0f, 0.5f, 0.0f};
  pray::write_image(path("a.ppm"), image, options);
  EXPECT_EQ(pray::test::read_file(path("a.ppm")).substr(0, 11), "P6\n5 3\n255\n");
  const Image back = pray::read_image(path("a.ppm"));
  ASSERT_EQ(back.width, 5);
  ASSERT_EQ(back.height, 3);
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 5; ++x) {
      const float* in = image.pixel(x, y);
      for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(back.pixel(x, y)[c], expected8(in[c], in[3], options.background[size_t(c)]));
      }
      EXPECT_EQ(back.pixel(x, y)[3], 1.0f);
    }
  }
}

TEST_F(ImageIo, WriteReplacesAnExistingFile) {
  pray::test::write_file(path("a.png"), "old contents");
  pray::write_image(path("a.png"), test_image(3, 2));
  EXPECT_EQ(pray::read_image(path("a.png")).width, 3);
  EXPECT_EQ(listing(dir_), std::vector<std::string>{"a.png"});
}

// ---------------------------------------------------------------------------------------------
// Files from other encoders

TEST_F(ImageIo, Reads16BitPngRgbaAndGrey) {
  // 2x1 RGBA16, big-endian samples.
  write_raw_png(path("rgba16.png"), 2, 1, 16, PNG_COLOR_TYPE_RGB_ALPHA,
                {0xff, 0xff, 0x00, 0x00, 0x80, 0x00, 0x04, 0xd2,  //
                 0x00, 0x01, 0x12, 0x34, 0xab, 0xcd, 0xff, 0xff});
  Image image = pray::read_image(path("rgba16.png"));
  ASSERT_EQ(image.width, 2);
  ASSERT_EQ(image.height, 1);
  EXPECT_EQ(image.rgba,
            (std::vector<float>{1, 0, 32768.0f / 65535, 1234.0f / 65535,  //
                                1.0f / 65535, 0x1234 / 65535.0f, 0xabcd / 65535.0f, 1}));

  // 1x2 grey16: no alpha -> 1, grey into R, G and B.
  write_raw_png(path("grey16.png"), 1, 2, 16, PNG_COLOR_TYPE_GRAY, {0x00, 0x00, 0x40, 0x00});
  image = pray::read_image(path("grey16.png"));
  ASSERT_EQ(image.height, 2);
  EXPECT_EQ(image.rgba, (std::vector<float>{0, 0, 0, 1, 16384.0f / 65535, 16384.0f / 65535,
                                            16384.0f / 65535, 1}));
}

TEST_F(ImageIo, ReadsPalettePngWithTransparencyAndGreyAlpha) {
  const std::vector<png_color> palette = {{255, 0, 0}, {0, 51, 255}};
  write_raw_png(path("pal.png"), 3, 1, 8, PNG_COLOR_TYPE_PALETTE, {0, 1, 0}, palette, {128});
  Image image = pray::read_image(path("pal.png"));
  ASSERT_EQ(image.width, 3);
  EXPECT_EQ(image.rgba, (std::vector<float>{1, 0, 0, 128.0f / 255, 0, 51.0f / 255, 1, 1,  //
                                            1, 0, 0, 128.0f / 255}));

  write_raw_png(path("ga.png"), 1, 1, 8, PNG_COLOR_TYPE_GRAY_ALPHA, {102, 204});
  image = pray::read_image(path("ga.png"));
  EXPECT_EQ(image.rgba, (std::vector<float>{0.4f, 0.4f, 0.4f, 0.8f}));
}

TEST_F(ImageIo, Reads16BitPpmP3AndPgm) {
  std::string bytes = "P6\n# written by hand\n2 1 # trailing comment\n65535\n";
  bytes += std::string("\xff\xff\x00\x00\x80\x00\x00\x01\x12\x34\xab\xcd", 12);
  pray::test::write_file(path("a16.ppm"), bytes);
  Image image = pray::read_image(path("a16.ppm"));
  ASSERT_EQ(image.width, 2);
  EXPECT_EQ(image.rgba, (std::vector<float>{1, 0, 32768.0f / 65535, 1, 1.0f / 65535,
                                            0x1234 / 65535.0f, 0xabcd / 65535.0f, 1}));

  // maxval 1000: two bytes per sample although below 65535.
  pray::test::write_file(path("a1000.ppm"),
                         std::string("P6 1 1 1000\n\x03\xe8\x01\xf4\x00\x00", 18));
  EXPECT_EQ(pray::read_image(path("a1000.ppm")).rgba, (std::vector<float>{1, 0.5f, 0, 1}));

  pray::test::write_file(path("ascii.ppm"), "P3\n# comment\n2 1\n15\n15 0 5\n# mid\n 3 6 9\n");
  EXPECT_EQ(pray::read_image(path("ascii.ppm")).rgba,
            (std::vector<float>{1, 0, 5.0f / 15, 1, 3.0f / 15, 6.0f / 15, 9.0f / 15, 1}));

  pray::test::write_file(path("grey.pgm"), std::string("P5 2 1 255\n\x00\xff", 13));
  EXPECT_EQ(pray::read_image(path("grey.pgm")).rgba, (std::vector<float>{0, 0, 0, 1, 1, 1, 1, 1}));
}

// ---------------------------------------------------------------------------------------------
// Errors

TEST_F(ImageIo, WriteIntoMissingDirectoryFails) {
  const std::string target = path("no/such/dir/a.png");
  expect_error_naming(error_of([&] { pray::write_image(target, test_image(2, 2)); }), target,
                      "No such file or directory");
  EXPECT_TRUE(listing(dir_).empty());  // parents are not created
}

TEST_F(ImageIo, UnknownExtensionListsSupportedOnes) {
  const std::string message = error_of([&] { pray::write_image(path("a.jpg"), test_image(2, 2)); });
  expect_error_naming(message, path("a.jpg"), ".jpg");
  for (const char* ext : {".exr", ".png", ".ppm"}) EXPECT_NE(message.find(ext), std::string::npos);
  expect_error_naming(error_of([&] { pray::write_image(path("noext"), test_image(2, 2)); }),
                      path("noext"), ".png");
  EXPECT_TRUE(listing(dir_).empty());
}

TEST_F(ImageIo, InvalidImageIsRefused) {
  Image broken(2, 2);
  broken.rgba.pop_back();
  expect_error_naming(error_of([&] { pray::write_image(path("a.png"), broken); }), path("a.png"),
                      "invalid image");
  expect_error_naming(error_of([&] { pray::write_image(path("a.exr"), Image()); }), path("a.exr"),
                      "invalid image");
  EXPECT_TRUE(listing(dir_).empty());
}

TEST_F(ImageIo, FailedRenameLeavesNoTemporaryFile) {
  // The final name is a non-empty directory: encoding succeeds, the rename fails.
  for (const char* name : {"a.exr", "a.png", "a.ppm"}) {
    fs::create_directories(path(name) + "/keep");
    expect_error_naming(error_of([&] { pray::write_image(path(name), test_image(4, 4)); }),
                        path(name), "directory");
    EXPECT_TRUE(fs::is_directory(path(name) + "/keep"));
  }
  EXPECT_EQ(listing(dir_), (std::vector<std::string>{"a.exr", "a.png", "a.ppm"}));
}

TEST_F(ImageIo, MissingAndEmptyFiles) {
  expect_error_naming(error_of([&] { pray::read_image(path("missing.png")); }), path("missing.png"),
                      "No such file or directory");
  pray::test::write_file(path("empty.exr"), "");
  expect_error_naming(error_of([&] { pray::read_image(path("empty.exr")); }), path("empty.exr"),
                      "empty");
  pray::test::write_file(path("text.png"), "hello, world\n");
  expect_error_naming(error_of([&] { pray::read_image(path("text.png")); }), path("text.png"),
                      "not an EXR, PNG or PPM");
  expect_error_naming(error_of([&] { pray::read_image(dir_); }), dir_, "directory");
}

TEST_F(ImageIo, TruncatedFilesThrow) {
  for (const char* name : {"t.png", "t.ppm", "t.exr"}) {
    pray::write_image(path(name), test_image(16, 8));
    const std::string bytes = pray::test::read_file(path(name));
    for (size_t cut :
         {size_t(1), size_t(8), size_t(20), size_t(40), bytes.size() / 2, bytes.size() - 1}) {
      pray::test::write_file(path("cut"), bytes.substr(0, cut));
      expect_error_naming(error_of([&] { pray::read_image(path("cut")); }), path("cut"), "");
    }
  }
}

TEST_F(ImageIo, BadPpmHeadersThrow) {
  using namespace std::string_literals;  // the raster bytes contain NULs
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"P6\nfoo bar\n"s, "expected width"},
      {"P6 2"s, "truncated"},
      {"P6 2 2 255"s, "truncated"},
      {"P6 2 2 255\n\x01\x02"s, "truncated"},
      {"P6 0 2 255\n"s, "invalid image size"},
      {"P6 2 2 0\n"s, "maxval"},
      {"P6 2 2 70000\n"s, "maxval out of range"},
      {"P6 99999999999999999999 2 255\n"s, "width out of range"},
      {"P6 2x 2 255\n"s, "junk"},
      {"P6 1 1 255x\x01\x02\x03"s, "junk"},
      {"P3 1 1 255\n256 0 0\n"s, "exceeds maxval"},
      {"P3 1 1 255\n1 2\n"s, "truncated"},
      {"P3 1 1 255\n1 2 x\n"s, "expected sample"},
      {"P6 1 1 200\n\xff\x00\x00"s, "exceeds maxval"},
      {"P6 65536 65536 255\n"s, "exceeds the limit"},
  };
  for (const auto& [text, reason] : cases) {
    pray::test::write_file(path("bad.ppm"), text);
    expect_error_naming(error_of([&] { pray::read_image(path("bad.ppm")); }), path("bad.ppm"),
                        reason);
  }
}

TEST_F(ImageIo, PngClaimingHugeSizeIsRefusedBeforeAllocating) {
  pray::write_image(path("a.png"), test_image(4, 4));
  std::string bytes = pray::test::read_file(path("a.png"));
  // IHDR: length (8..11), type (12..15), width (16..19), height (20..23), ..., CRC (29..32).
  const std::string size4096("\x00\x00\x10\x00", 4);
  bytes.replace(16, 4, size4096).replace(20, 4, size4096);
  const uLong crc = crc32(0, reinterpret_cast<const Bytef*>(&bytes[12]), 17);
  for (int i = 0; i < 4; ++i) bytes[size_t(29 + i)] = char((crc >> (24 - 8 * i)) & 0xff);
  pray::test::write_file(path("a.png"), bytes);
  expect_error_naming(error_of([&] { pray::read_image(path("a.png")); }), path("a.png"),
                      "truncated or corrupt file (4096x4096 in");
}

// An EXR whose 1x1 data window sits in a display window of 2^27 pixels (8192 x 16384, the
// pixel limit): the made-up transparent pixels would be 2 GiB from a file of a few hundred
// bytes.  Refused from the file's size, as a PNG promising more than its bytes can hold.
TEST_F(ImageIo, ExrWindowsAreBoundedByTheFileSize) {
  Imf::Header header(Imath::Box2i({0, 0}, {8191, 16383}), Imath::Box2i({0, 0}, {0, 0}));
  float rgba[4] = {0.25f, 0.5f, 0.75f, 1.0f};
  Imf::FrameBuffer frame;
  for (size_t c = 0; c < 4; ++c) {
    const char* name = c == 0 ? "R" : c == 1 ? "G" : c == 2 ? "B" : "A";
    header.channels().insert(name, Imf::Channel(Imf::FLOAT));
    frame.insert(name, Imf::Slice::Make(Imf::FLOAT, &rgba[c], header.dataWindow(), 16, 16));
  }
  {
    Imf::OutputFile out(path("tiny.exr").c_str(), header);
    out.setFrameBuffer(frame);
    out.writePixels(1);
  }
  ASSERT_LT(fs::file_size(path("tiny.exr")), 1000u);
  expect_error_naming(error_of([&] { pray::read_image(path("tiny.exr")); }), path("tiny.exr"),
                      "truncated or corrupt file (display window of 8192x16384 in");
  // A real image whose header then claims a data window of 4096 x 4096 in its few bytes.
  pray::write_image(path("a.exr"), test_image(4, 4));
  std::string bytes = pray::test::read_file(path("a.exr"));
  for (const char* key : {"dataWindow", "displayWindow"}) {
    const size_t at = bytes.find(std::string(key) + std::string("\0box2i\0", 7));
    ASSERT_NE(at, std::string::npos);
    const int32_t box[4] = {0, 0, 4095, 4095};
    std::memcpy(&bytes[at + std::strlen(key) + 7 + 4], box, sizeof box);
  }
  pray::test::write_file(path("a.exr"), bytes);
  const std::string message = error_of([&] { pray::read_image(path("a.exr")); });
  expect_error_naming(message, path("a.exr"), "truncated or corrupt file (");
  EXPECT_NE(message.find("chunks in"), std::string::npos) << message;
  // An attribute of a type OpenEXR does not know, claiming 1.8 GB (found by fuzz_image under
  // -malloc_limit_mb=512: OpenEXR allocates what such an attribute claims, then reads it).
  std::string attr = pray::test::read_file(path("tiny.exr"));
  const int32_t huge = 0x6f400000;
  attr.insert(8,
              std::string("x\0mine\0", 7) + std::string(reinterpret_cast<const char*>(&huge), 4));
  pray::test::write_file(path("attr.exr"), attr);
  expect_error_naming(error_of([&] { pray::read_image(path("attr.exr")); }), path("attr.exr"),
                      "truncated or corrupt file (attribute \"x\" of 1866465280 bytes");
}

TEST_F(ImageIo, CorruptBytesThrowOrReadNeverCrash) {
  std::mt19937 rng(1234);
  for (const char* name : {"c.png", "c.ppm", "c.exr"}) {
    pray::write_image(path(name), test_image(8, 8));
    const std::string bytes = pray::test::read_file(path(name));
    std::uniform_int_distribution<size_t> where(0, bytes.size() - 1);
    for (int trial = 0; trial < 60; ++trial) {
      std::string mutated = bytes;
      for (int k = 0; k < 1 + trial % 3; ++k) mutated[where(rng)] = char(rng());
      pray::test::write_file(path("mutated"), mutated);
      expect_reads_or_throws(path("mutated"));
    }
  }
}

// ---------------------------------------------------------------------------------------------
// compare_images

TEST(ImageCompare, IdenticalImages) {
  const Image a = test_image(4, 3);
  const pray::ImageDiff d = pray::compare_images(a, a);
  EXPECT_EQ(d.rmse, 0.0);
  EXPECT_EQ(d.max_abs, 0.0);
  EXPECT_EQ(d.psnr, std::numeric_limits<double>::infinity());
  EXPECT_EQ(d.pixels_differing, 0);
}

TEST(ImageCompare, OneChannelOffByHalf) {
  Image a(2, 2), b(2, 2);
  b.pixel(1, 0)[2] = 0.5f;
  const pray::ImageDiff d = pray::compare_images(a, b);
  EXPECT_DOUBLE_EQ(d.rmse, std::sqrt(0.25 / 16));
  EXPECT_DOUBLE_EQ(d.max_abs, 0.5);
  EXPECT_DOUBLE_EQ(d.psnr, 20 * std::log10(8.0));
  EXPECT_EQ(d.pixels_differing, 1);
}

TEST(ImageCompare, CountsPixelsNotChannels) {
  Image a = test_image(3, 3), b = a;
  b.pixel(0, 0)[0] += 0.25f, b.pixel(0, 0)[3] += 0.25f;  // one pixel, two channels
  b.pixel(2, 2)[1] -= 0.125f;
  const pray::ImageDiff d = pray::compare_images(a, b);
  EXPECT_EQ(d.pixels_differing, 2);
  EXPECT_NEAR(d.max_abs, 0.25, 1e-7);
  EXPECT_NEAR(d.rmse, std::sqrt((0.0625 + 0.0625 + 0.015625) / 36), 1e-7);
}

TEST(ImageCompare, NanAgainstNumberIsInfinitelyDifferent) {
  Image a(1, 2), b(1, 2);
  a.pixel(0, 0)[0] = b.pixel(0, 0)[0] = std::nanf("");  // NaN on both sides: equal
  EXPECT_EQ(pray::compare_images(a, b).pixels_differing, 0);
  b.pixel(0, 1)[1] = std::nanf("");
  const pray::ImageDiff d = pray::compare_images(a, b);
  EXPECT_EQ(d.pixels_differing, 1);
  EXPECT_EQ(d.max_abs, std::numeric_limits<double>::infinity());
  EXPECT_EQ(d.rmse, std::numeric_limits<double>::infinity());
}

TEST(ImageCompare, SizeMismatchThrows) {
  EXPECT_EQ(error_of([] { pray::compare_images(Image(512, 512), Image(256, 256)); }),
            "size mismatch: 512x512 vs 256x256");
}

// ---------------------------------------------------------------------------------------------
// frame_path

TEST(ImageFramePath, SubstitutesTheConversion) {
  EXPECT_EQ(pray::frame_path("out/f%04d.png", 7, true), "out/f0007.png");
  EXPECT_EQ(pray::frame_path("out/f%04d.png", 7, false), "out/f0007.png");
  EXPECT_EQ(pray::frame_path("f%d.exr", 12, true), "f12.exr");
  EXPECT_EQ(pray::frame_path("f%5d.ppm", 42, true), "f   42.ppm");
  EXPECT_EQ(pray::frame_path("%04d", 12345, true), "12345");
  EXPECT_EQ(pray::frame_path("f%03d.png", -7, true), "f-07.png");
  EXPECT_EQ(pray::frame_path("100%%/f_%03d.png", 5, true), "100%/f_005.png");
}

TEST(ImageFramePath, InsertsNumberBeforeTheExtension) {
  EXPECT_EQ(pray::frame_path("out/a.png", 7, true), "out/a_0007.png");
  EXPECT_EQ(pray::frame_path("out/a.png", 7, false), "out/a.png");
  EXPECT_EQ(pray::frame_path("out/a.b.exr", 12345, true), "out/a.b_12345.exr");
  EXPECT_EQ(pray::frame_path("out.d/a", 3, true), "out.d/a_0003");
  EXPECT_EQ(pray::frame_path("100%%.png", 3, true), "100%_0003.png");
  EXPECT_EQ(pray::frame_path("100%%.png", 3, false), "100%.png");
}

TEST(ImageFramePath, RejectsOtherConversions) {
  for (const char* pattern : {"f%s.png", "f%d_%d.png", "f%x.png", "50%.png", "f%-4d.png", "f%",
                              "f%4.2d.png", "f%ld.png", "f%n.png", "f%999d.png"}) {
    const std::string message = error_of([&] { pray::frame_path(pattern, 1, true); });
    EXPECT_NE(message.find(pattern), std::string::npos) << message;
  }
}

}  // namespace
