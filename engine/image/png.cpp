#include "engine/image/png.h"

#include <bit>

#include <fcntl.h>
#include <png.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csetjmp>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

namespace lost3dsg::image {

namespace {

// libpng reports errors by longjmp to the setjmp of the function that called it. The functions
// that call libpng hold no C++ object whose destructor a longjmp would skip: they fill plain
// buffers that their callers own, and return the message of the first error.
struct PngMessage {
  char text[256] = "";
};

void on_png_error(png_structp png, png_const_charp message) {
  auto* out = static_cast<PngMessage*>(png_get_error_ptr(png));
  std::snprintf(out->text, sizeof out->text, "%s", message);
  png_longjmp(png, 1);
}

void on_png_warning(png_structp, png_const_charp) {}

struct FileCloser {
  void operator()(std::FILE* file) const { std::fclose(file); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

[[noreturn]] void fail(const std::filesystem::path& file, const std::string& problem) {
  throw std::runtime_error(file.string() + ": " + problem);
}

// The header of an open PNG, with libpng's expansions set so that rows come as 8 or 16-bit
// samples: palette to RGB, low-bit grey to 8 bits, tRNS to alpha, 16-bit samples in host order.
struct Header {
  png_uint_32 cols = 0, rows = 0;
  int channels = 0, bits = 0;
};

bool read_header(png_structp png, png_infop info, std::FILE* file, Header& header) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_init_io(png, file);
  png_read_info(png, info);
  const int colour_type = png_get_color_type(png, info);
  const int bit_depth = png_get_bit_depth(png, info);
  if (colour_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (colour_type == PNG_COLOR_TYPE_GRAY && bit_depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
  if (bit_depth == 16) png_set_swap(png);  // PNG stores big-endian
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  header.cols = png_get_image_width(png, info);
  header.rows = png_get_image_height(png, info);
  header.channels = png_get_channels(png, info);
  header.bits = png_get_bit_depth(png, info);
  return true;
}

bool read_rows(png_structp png, png_infop info, png_bytepp row_pointers) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_image(png, row_pointers);
  png_read_end(png, info);
  return true;
}

// The PNG's pixels are `bits` deep, of colour type `colour_type`; 16-bit samples are in host
// byte order (libpng swaps them to the file's big-endian on little-endian hosts).
bool write_rows(png_structp png, png_infop info, std::FILE* file, int rows, int cols, int bits,
                int colour_type, png_bytepp row_pointers, PngCompression compression) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_init_io(png, file);
  png_set_IHDR(png, info, static_cast<png_uint_32>(cols), static_cast<png_uint_32>(rows), bits,
               colour_type, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  if (compression == PngCompression::kFast) {
    png_set_compression_level(png, 1);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  }
  png_write_info(png, info);
  if (bits == 16 && std::endian::native == std::endian::little) png_set_swap(png);
  png_write_image(png, row_pointers);
  png_write_end(png, info);
  return true;
}

}  // namespace

PngImage read_png(const std::filesystem::path& file, std::int64_t max_pixels) {
  // O_NONBLOCK: opening a FIFO must not wait for a writer; fstat then refuses it.
  const int fd = ::open(file.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) fail(file, "cannot open");
  struct stat status {};
  if (::fstat(fd, &status) != 0 || !S_ISREG(status.st_mode)) {
    ::close(fd);
    fail(file, "not a regular file");
  }
  const File in(::fdopen(fd, "rb"));
  if (!in) {
    ::close(fd);
    fail(file, "cannot open");
  }
  png_byte signature[8];
  if (std::fread(signature, 1, sizeof signature, in.get()) != sizeof signature ||
      png_sig_cmp(signature, 0, sizeof signature) != 0) {
    fail(file, "not a PNG file");
  }
  PngMessage message;
  png_structp png =
      png_create_read_struct(PNG_LIBPNG_VER_STRING, &message, on_png_error, on_png_warning);
  png_infop info = png != nullptr ? png_create_info_struct(png) : nullptr;
  if (info == nullptr) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    fail(file, "out of memory");
  }
  png_set_sig_bytes(png, sizeof signature);
  // Refuse a huge image from its header, before any pixel is allocated.
  png_set_user_limits(png, 1u << 16, 1u << 16);
  Header header;
  bool ok = read_header(png, info, in.get(), header);
  PngImage image;
  if (ok && static_cast<std::int64_t>(header.rows) * header.cols > max_pixels) {
    png_destroy_read_struct(&png, &info, nullptr);
    fail(file, std::to_string(header.cols) + " x " + std::to_string(header.rows) +
                   " pixels, more than the " + std::to_string(max_pixels) + " allowed");
  }
  if (ok) {
    image.rows = static_cast<int>(header.rows);
    image.cols = static_cast<int>(header.cols);
    image.channels = header.channels;
    image.bits = header.bits;
    const std::size_t row_samples = static_cast<std::size_t>(header.cols) * header.channels;
    const std::size_t samples = row_samples * header.rows;
    std::vector<png_bytep> row_pointers(header.rows);
    if (header.bits == 16) {
      image.samples16.resize(samples);
      for (png_uint_32 r = 0; r < header.rows; ++r)
        row_pointers[r] = reinterpret_cast<png_bytep>(image.samples16.data() + r * row_samples);
    } else {
      image.samples8.resize(samples);
      for (png_uint_32 r = 0; r < header.rows; ++r)
        row_pointers[r] = image.samples8.data() + r * row_samples;
    }
    ok = read_rows(png, info, row_pointers.data());
  }
  png_destroy_read_struct(&png, &info, nullptr);
  if (!ok) fail(file, std::string("not a readable PNG (") + message.text + ")");
  return image;
}

namespace {

// Writes rows x cols pixels of `bytes_per_pixel` bytes from `samples` (see write_rows).
void write_png(const std::filesystem::path& file, int rows, int cols, int bits, int colour_type,
               std::size_t bytes_per_pixel, const std::uint8_t* samples,
               PngCompression compression) {
  if (rows <= 0 || cols <= 0) fail(file, "an image needs at least one pixel");
  const File out(std::fopen(file.c_str(), "wb"));
  if (!out) fail(file, "cannot write");
  PngMessage message;
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, &message, on_png_error, on_png_warning);
  png_infop info = png != nullptr ? png_create_info_struct(png) : nullptr;
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    fail(file, "out of memory");
  }
  std::vector<png_bytep> row_pointers(static_cast<std::size_t>(rows));
  for (int r = 0; r < rows; ++r) {
    // libpng's write API takes non-const rows; it does not modify them.
    row_pointers[r] =
        const_cast<png_bytep>(samples + static_cast<std::size_t>(r) * cols * bytes_per_pixel);
  }
  const bool ok = write_rows(png, info, out.get(), rows, cols, bits, colour_type,
                             row_pointers.data(), compression);
  png_destroy_write_struct(&png, &info);
  if (!ok) fail(file, std::string("cannot write the PNG (") + message.text + ")");
  if (std::fflush(out.get()) != 0) fail(file, "cannot write");
}

}  // namespace

void write_png_rgb8(const std::filesystem::path& file, int rows, int cols, const std::uint8_t* rgb,
                    PngCompression compression) {
  write_png(file, rows, cols, 8, PNG_COLOR_TYPE_RGB, 3, rgb, compression);
}

void write_png_grey16(const std::filesystem::path& file, int rows, int cols,
                      const std::uint16_t* samples, PngCompression compression) {
  write_png(file, rows, cols, 16, PNG_COLOR_TYPE_GRAY, 2,
            reinterpret_cast<const std::uint8_t*>(samples), compression);
}

}  // namespace lost3dsg::image
