#include "annloc/io/image.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "annloc/common/error.h"
#include "annloc/io/atomic_file.h"
#include "annloc/io/carmen.h"
#include "annloc/io/limits.h"

#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STBI_NO_STDIO
#define STBI_ONLY_PNG
#define STBI_WRITE_NO_STDIO
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wall"
#pragma GCC diagnostic ignored "-Wextra"
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wcast-align"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wunused-but-set-variable"
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#pragma GCC diagnostic ignored "-Wformat-nonliteral"
#endif
#include <stb/stb_image.h>
#include <stb/stb_image_write.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace annloc::io {
namespace {

// ---------------------------------------------------------------- PGM ----

// Netpbm header tokenizer: whitespace-separated, '#' starts a comment that
// runs to the end of the line.
class PgmReader {
 public:
  PgmReader(const std::string& bytes, const std::string& name) : bytes_(bytes), name_(name) {}

  int ReadInt(const char* what) {
    SkipSpaceAndComments();
    if (pos_ >= bytes_.size() || !std::isdigit(static_cast<unsigned char>(bytes_[pos_]))) {
      const bool raster = std::strcmp(what, "pixel value") == 0;
      throw InputError(name_ +
                       (raster ? ": truncated or malformed PGM raster (expected "
                               : ": malformed PGM header (expected ") +
                       what + ")");
    }
    long v = 0;
    while (pos_ < bytes_.size() && std::isdigit(static_cast<unsigned char>(bytes_[pos_]))) {
      v = v * 10 + (bytes_[pos_++] - '0');
      if (v > 1000000) throw InputError(name_ + ": PGM " + what + " too large");
    }
    return static_cast<int>(v);
  }
  // After maxval exactly one whitespace byte precedes the binary raster.
  void SkipOneWhitespace() {
    if (pos_ >= bytes_.size() || !std::isspace(static_cast<unsigned char>(bytes_[pos_]))) {
      throw InputError(name_ + ": malformed PGM header");
    }
    ++pos_;
  }
  size_t pos() const { return pos_; }
  // True when only whitespace and comments are left.
  bool AtEnd() {
    SkipSpaceAndComments();
    return pos_ >= bytes_.size();
  }

 private:
  void SkipSpaceAndComments() {
    while (pos_ < bytes_.size()) {
      const char c = bytes_[pos_];
      if (c == '#') {
        while (pos_ < bytes_.size() && bytes_[pos_] != '\n') ++pos_;
      } else if (std::isspace(static_cast<unsigned char>(c))) {
        ++pos_;
      } else {
        break;
      }
    }
  }

  const std::string& bytes_;
  const std::string& name_;
  size_t pos_ = 2;
};

RawImage DecodePgm(const std::string& bytes, const std::string& name) {
  const bool ascii = bytes[1] == '2';
  PgmReader r(bytes, name);
  RawImage img;
  img.width = r.ReadInt("width");
  img.height = r.ReadInt("height");
  img.max_value = r.ReadInt("maxval");
  if (img.width <= 0 || img.height <= 0) {
    throw InputError(name + ": PGM width and height must be > 0");
  }
  if (img.max_value <= 0 || img.max_value > 65535) {
    throw InputError(name + ": PGM maxval must be in [1, 65535]");
  }
  img.channels = 1;
  const size_t n = static_cast<size_t>(img.width) * img.height;
  const size_t bpp = img.max_value > 255 ? 2 : 1;
  // The declared raster must fit the bytes that are there (P2: a digit and
  // a separator per pixel at least) before anything is allocated.
  const size_t left = bytes.size() - std::min(bytes.size(), r.pos());
  const std::string dims = std::to_string(img.width) + " x " + std::to_string(img.height);
  if (ascii ? left + 1 < 2 * n : left < n * bpp + 1) {
    throw InputError(name + ": truncated PGM raster (the header declares " + dims +
                     " pixels, the file has " + std::to_string(left) + " bytes after it)");
  }
  CheckMemoryCost(name + ": a " + dims + " image", static_cast<double>(n) * kImageBytesPerPixel);
  img.samples.resize(n);
  if (ascii) {
    for (size_t i = 0; i < n; ++i) {
      const int v = r.ReadInt("pixel value");
      if (v > img.max_value) {
        throw InputError(name + ": PGM pixel value " + std::to_string(v) + " exceeds maxval " +
                         std::to_string(img.max_value));
      }
      img.samples[i] = static_cast<uint16_t>(v);
    }
    if (!r.AtEnd()) throw InputError(name + ": unexpected data after the PGM raster");
    return img;
  }
  r.SkipOneWhitespace();
  if (bytes.size() - r.pos() < n * bpp) {
    throw InputError(name + ": truncated PGM raster (" + std::to_string(bytes.size() - r.pos()) +
                     " of " + std::to_string(n * bpp) + " bytes)");
  }
  if (bytes.size() - r.pos() > n * bpp) {
    throw InputError(name + ": " + std::to_string(bytes.size() - r.pos() - n * bpp) +
                     " unexpected bytes after the " + dims + " PGM raster");
  }
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data() + r.pos());
  for (size_t i = 0; i < n; ++i) {
    const unsigned v = bpp == 2 ? (p[2 * i] << 8 | p[2 * i + 1]) : p[i];
    if (v > static_cast<unsigned>(img.max_value)) {
      throw InputError(name + ": PGM pixel value exceeds maxval");
    }
    img.samples[i] = static_cast<uint16_t>(v);
  }
  return img;
}

void AppendToString(void* context, void* data, int size) {
  static_cast<std::string*>(context)->append(static_cast<const char*>(data),
                                             static_cast<size_t>(size));
}

// ------------------------------------------------------------ drawing ----

// Classic 5x7 font, ASCII 0x20..0x5F, five columns per glyph, bit 0 at top.
constexpr uint8_t kFont[64][5] = {
    {0x00, 0x00, 0x00, 0x00, 0x00}, {0x00, 0x00, 0x5F, 0x00, 0x00}, {0x00, 0x07, 0x00, 0x07, 0x00},
    {0x14, 0x7F, 0x14, 0x7F, 0x14}, {0x24, 0x2A, 0x7F, 0x2A, 0x12}, {0x23, 0x13, 0x08, 0x64, 0x62},
    {0x36, 0x49, 0x55, 0x22, 0x50}, {0x00, 0x05, 0x03, 0x00, 0x00}, {0x00, 0x1C, 0x22, 0x41, 0x00},
    {0x00, 0x41, 0x22, 0x1C, 0x00}, {0x08, 0x2A, 0x1C, 0x2A, 0x08}, {0x08, 0x08, 0x3E, 0x08, 0x08},
    {0x00, 0x50, 0x30, 0x00, 0x00}, {0x08, 0x08, 0x08, 0x08, 0x08}, {0x00, 0x60, 0x60, 0x00, 0x00},
    {0x20, 0x10, 0x08, 0x04, 0x02}, {0x3E, 0x51, 0x49, 0x45, 0x3E}, {0x00, 0x42, 0x7F, 0x40, 0x00},
    {0x42, 0x61, 0x51, 0x49, 0x46}, {0x21, 0x41, 0x45, 0x4B, 0x31}, {0x18, 0x14, 0x12, 0x7F, 0x10},
    {0x27, 0x45, 0x45, 0x45, 0x39}, {0x3C, 0x4A, 0x49, 0x49, 0x30}, {0x01, 0x71, 0x09, 0x05, 0x03},
    {0x36, 0x49, 0x49, 0x49, 0x36}, {0x06, 0x49, 0x49, 0x29, 0x1E}, {0x00, 0x36, 0x36, 0x00, 0x00},
    {0x00, 0x56, 0x36, 0x00, 0x00}, {0x00, 0x08, 0x14, 0x22, 0x41}, {0x14, 0x14, 0x14, 0x14, 0x14},
    {0x41, 0x22, 0x14, 0x08, 0x00}, {0x02, 0x01, 0x51, 0x09, 0x06}, {0x32, 0x49, 0x79, 0x41, 0x3E},
    {0x7E, 0x11, 0x11, 0x11, 0x7E}, {0x7F, 0x49, 0x49, 0x49, 0x36}, {0x3E, 0x41, 0x41, 0x41, 0x22},
    {0x7F, 0x41, 0x41, 0x22, 0x1C}, {0x7F, 0x49, 0x49, 0x49, 0x41}, {0x7F, 0x09, 0x09, 0x01, 0x01},
    {0x3E, 0x41, 0x41, 0x51, 0x32}, {0x7F, 0x08, 0x08, 0x08, 0x7F}, {0x00, 0x41, 0x7F, 0x41, 0x00},
    {0x20, 0x40, 0x41, 0x3F, 0x01}, {0x7F, 0x08, 0x14, 0x22, 0x41}, {0x7F, 0x40, 0x40, 0x40, 0x40},
    {0x7F, 0x02, 0x04, 0x02, 0x7F}, {0x7F, 0x04, 0x08, 0x10, 0x7F}, {0x3E, 0x41, 0x41, 0x41, 0x3E},
    {0x7F, 0x09, 0x09, 0x09, 0x06}, {0x3E, 0x41, 0x51, 0x21, 0x5E}, {0x7F, 0x09, 0x19, 0x29, 0x46},
    {0x46, 0x49, 0x49, 0x49, 0x31}, {0x01, 0x01, 0x7F, 0x01, 0x01}, {0x3F, 0x40, 0x40, 0x40, 0x3F},
    {0x1F, 0x20, 0x40, 0x20, 0x1F}, {0x7F, 0x20, 0x18, 0x20, 0x7F}, {0x63, 0x14, 0x08, 0x14, 0x63},
    {0x03, 0x04, 0x78, 0x04, 0x03}, {0x61, 0x51, 0x49, 0x45, 0x43}, {0x00, 0x00, 0x7F, 0x41, 0x41},
    {0x02, 0x04, 0x08, 0x10, 0x20}, {0x41, 0x41, 0x7F, 0x00, 0x00}, {0x04, 0x02, 0x01, 0x02, 0x04},
    {0x40, 0x40, 0x40, 0x40, 0x40},
};

void FillSquare(RgbImage* img, int cx, int cy, int half, Rgb c) {
  for (int y = cy - half; y <= cy + half; ++y) {
    for (int x = cx - half; x <= cx + half; ++x) img->Set(x, y, c);
  }
}

// Bresenham's line between pixel centres, 'width' pixels wide.
void DrawLine(RgbImage* img, int x0, int y0, int x1, int y1, Rgb c, int width) {
  const int half = (width - 1) / 2;
  const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0);
  const int sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
  int err = dx + dy;
  // Long lines far outside the image are clipped by Set(); bound the work.
  for (int guard = 0; guard < 1 << 20; ++guard) {
    FillSquare(img, x0, y0, half, c);
    if (x0 == x1 && y0 == y1) break;
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x0 += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y0 += sy;
    }
  }
}

// Map point -> pixel (top-left origin) for a grid rendered at 'scale'.
struct PixelMapper {
  const OccupancyGrid& grid;
  int scale;
  Eigen::Vector2d ToPixel(const Eigen::Vector2d& p) const {
    const Eigen::Vector2d g = grid.MapToGrid(p) / grid.resolution();
    return {g.x() * scale, (grid.height() - g.y()) * scale};
  }
  void ToPixelInt(const Eigen::Vector2d& p, int* x, int* y) const {
    const Eigen::Vector2d q = ToPixel(p);
    constexpr double kLim = 1 << 24;
    *x = static_cast<int>(std::floor(std::clamp(q.x(), -kLim, kLim)));
    *y = static_cast<int>(std::floor(std::clamp(q.y(), -kLim, kLim)));
  }
};

// A white box in the top-left corner with one swatch and name per distinct
// labelled line, in the order the lines are drawn.
void DrawLegend(RgbImage* img, const std::vector<Polyline>& lines) {
  std::vector<const Polyline*> entries;
  for (const Polyline& l : lines) {
    if (l.label.empty()) continue;
    const bool seen = std::any_of(entries.begin(), entries.end(), [&](const Polyline* e) {
      return e->label == l.label && e->color == l.color;
    });
    if (!seen) entries.push_back(&l);
  }
  if (entries.empty()) return;
  // Font dots of 2 px on large images, 1 px on small ones.
  const int size = img->width() >= 600 ? 2 : 1;
  const int line_h = 10 * size, pad = 3 * size, swatch = 12 * size;
  size_t longest = 0;
  for (const Polyline* e : entries) longest = std::max(longest, e->label.size());
  const int box_w = pad * 3 + swatch + static_cast<int>(longest) * 6 * size;
  const int box_h = pad * 2 + static_cast<int>(entries.size()) * line_h;
  for (int y = 0; y < box_h; ++y) {
    for (int x = 0; x < box_w; ++x) {
      const bool border = x == 0 || y == 0 || x == box_w - 1 || y == box_h - 1;
      img->Set(x, y, border ? kBlack : kWhite);
    }
  }
  for (size_t i = 0; i < entries.size(); ++i) {
    const int top = pad + static_cast<int>(i) * line_h;
    for (int y = top + 3 * size; y < top + 5 * size; ++y) {
      for (int x = pad; x < pad + swatch; ++x) img->Set(x, y, entries[i]->color);
    }
    DrawText(img, pad * 2 + swatch, top, entries[i]->label, kBlack, size);
  }
}

}  // namespace

// ----------------------------------------------------------- RgbImage ----

RgbImage::RgbImage(int width, int height, Rgb fill) : width_(width), height_(height) {
  Require(width > 0 && height > 0 && width <= 65535 && height <= 65535,
          "image: width and height must be in [1, 65535]");
  bytes_.resize(static_cast<size_t>(width) * height * 3);
  for (size_t i = 0; i < bytes_.size(); i += 3) {
    bytes_[i] = fill.r;
    bytes_[i + 1] = fill.g;
    bytes_[i + 2] = fill.b;
  }
}

Rgb RgbImage::At(int x, int y) const {
  const size_t i = (static_cast<size_t>(y) * width_ + x) * 3;
  return {bytes_[i], bytes_[i + 1], bytes_[i + 2]};
}

void RgbImage::Set(int x, int y, Rgb c) {
  if (!Contains(x, y)) return;
  const size_t i = (static_cast<size_t>(y) * width_ + x) * 3;
  bytes_[i] = c.r;
  bytes_[i + 1] = c.g;
  bytes_[i + 2] = c.b;
}

void RgbImage::Blend(int x, int y, Rgb c, double alpha) {
  if (!Contains(x, y)) return;
  const Rgb o = At(x, y);
  auto mix = [alpha](uint8_t a, uint8_t b) {
    return static_cast<uint8_t>(std::lround(a + alpha * (b - a)));
  };
  Set(x, y, {mix(o.r, c.r), mix(o.g, c.g), mix(o.b, c.b)});
}

// ------------------------------------------------------------ reading ----

RawImage DecodeImage(const std::string& bytes, const std::string& name) {
  if (bytes.size() >= 2 && bytes[0] == 'P' && (bytes[1] == '2' || bytes[1] == '5')) {
    return DecodePgm(bytes, name);
  }
  static constexpr char kPngSignature[] = "\x89PNG\r\n\x1a\n";
  if (bytes.compare(0, 8, kPngSignature, 8) != 0) {
    throw InputError(name + ": not a readable image (expected a PGM P2/P5 or a PNG)");
  }
  int w = 0, h = 0, n = 0;
  // The size IHDR (the first chunk) declares, checked before stb sees it.
  if (bytes.size() >= 24 && bytes.compare(12, 4, "IHDR") == 0) {
    auto be32 = [&bytes](size_t i) {
      const auto* p = reinterpret_cast<const unsigned char*>(bytes.data() + i);
      return static_cast<double>(uint32_t{p[0]} << 24 | uint32_t{p[1]} << 16 | uint32_t{p[2]} << 8 |
                                 uint32_t{p[3]});
    };
    char dims[64];
    std::snprintf(dims, sizeof(dims), "a %.0f x %.0f image", be32(16), be32(20));
    CheckMemoryCost(name + ": " + dims, be32(16) * be32(20) * kImageBytesPerPixel);
  }
  if (bytes.size() > static_cast<size_t>(1 << 30)) {
    throw InputError(name + ": image file too large");
  }
  // The header's size first: stb would allocate whatever it declares.
  if (!stbi_info_from_memory(reinterpret_cast<const unsigned char*>(bytes.data()),
                             static_cast<int>(bytes.size()), &w, &h, &n)) {
    throw InputError(name + ": not a readable image (corrupt PNG: " + stbi_failure_reason() + ")");
  }
  CheckMemoryCost(name + ": a " + std::to_string(w) + " x " + std::to_string(h) + " image",
                  static_cast<double>(w) * h * kImageBytesPerPixel);
  unsigned char* data = stbi_load_from_memory(reinterpret_cast<const unsigned char*>(bytes.data()),
                                              static_cast<int>(bytes.size()), &w, &h, &n, 0);
  if (data == nullptr) {
    throw InputError(name + ": not a readable image (corrupt PNG: " + stbi_failure_reason() + ")");
  }
  RawImage img;
  img.width = w;
  img.height = h;
  img.channels = n;
  img.max_value = 255;
  img.samples.assign(data, data + static_cast<size_t>(w) * h * n);
  stbi_image_free(data);
  return img;
}

RawImage ReadImage(const std::string& path) { return DecodeImage(ReadFile(path), path); }

// ------------------------------------------------------------ writing ----

void WritePgm(const std::string& path, int width, int height, const std::vector<uint8_t>& pixels) {
  Require(width > 0 && height > 0 && pixels.size() == static_cast<size_t>(width) * height,
          path + ": PGM size does not match its pixels");
  AtomicFile f(path);
  f.stream() << "P5\n" << width << ' ' << height << "\n255\n";
  f.stream().write(reinterpret_cast<const char*>(pixels.data()),
                   static_cast<std::streamsize>(pixels.size()));
  f.Commit();
}

void WritePng(const std::string& path, const RgbImage& image) {
  Require(image.width() > 0, path + ": cannot write an empty image");
  std::string png;
  const int ok = stbi_write_png_to_func(AppendToString, &png, image.width(), image.height(), 3,
                                        image.bytes().data(), image.width() * 3);
  if (!ok) throw InputError("cannot encode PNG '" + path + "'");
  WriteFileAtomic(path, png);
}

// ---------------------------------------------------------- rendering ----

void RenderOptions::Validate() const {
  Require(scale >= 1 && scale <= 16, "render: 'scale' must be in [1, 16]");
  Require(line_width >= 1 && line_width <= 9, "render: 'line_width' must be in [1, 9]");
}

Rgb RoomColor(int index) {
  static constexpr Rgb kPalette[] = {
      {31, 119, 180}, {255, 127, 14},  {44, 160, 44},   {214, 39, 40},  {148, 103, 189},
      {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};
  constexpr int n = sizeof(kPalette) / sizeof(kPalette[0]);
  return kPalette[((index % n) + n) % n];
}

void DrawText(RgbImage* image, int x, int y, const std::string& text, Rgb color, int size) {
  for (size_t k = 0; k < text.size(); ++k) {
    int ch = std::toupper(static_cast<unsigned char>(text[k]));
    if (ch < 0x20 || ch > 0x5F) ch = '?';
    const uint8_t* glyph = kFont[ch - 0x20];
    const int gx = x + static_cast<int>(k) * 6 * size;
    for (int col = 0; col < 5; ++col) {
      for (int row = 0; row < 7; ++row) {
        if (!(glyph[col] >> row & 1)) continue;
        for (int dy = 0; dy < size; ++dy) {
          for (int dx = 0; dx < size; ++dx) {
            image->Set(gx + col * size + dx, y + row * size + dy, color);
          }
        }
      }
    }
  }
}

RgbImage RenderWorld(const World& world, const RenderOptions& options) {
  options.Validate();
  const OccupancyGrid& g = world.grid;
  Require(!g.empty(), "render: the world '" + world.name + "' has no map");
  const int k = options.scale;
  const int w = g.width(), h = g.height();
  RgbImage img(w * k, h * k, kWhite);
  const PixelMapper mapper{g, k};

  // Per cell: its base colour, then room tint and item tint.
  std::vector<int> room_of(static_cast<size_t>(w) * h, -1);
  std::vector<uint8_t> item_cell(static_cast<size_t>(w) * h, 0);
  if (options.draw_rooms) {
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const auto r = world.RoomAt(g.CellCenter({x, y}));
        if (r) room_of[static_cast<size_t>(y) * w + x] = *r;
      }
    }
  }
  if (options.draw_items) {
    for (const Item& item : world.items) {
      const Eigen::Vector2d c = item.pose.translation();
      const double reach =
          item.shape == Item::Shape::kCircle ? item.radius : 0.5 * item.size.norm();
      const CellIndex a = g.WorldToCell(c - Eigen::Vector2d(reach, reach));
      const CellIndex b = g.WorldToCell(c + Eigen::Vector2d(reach, reach));
      const int margin = static_cast<int>(std::ceil(2 * reach / g.resolution())) + 1;
      for (int y = std::max(0, std::min(a.y, b.y) - margin);
           y <= std::min(h - 1, std::max(a.y, b.y) + margin); ++y) {
        for (int x = std::max(0, std::min(a.x, b.x) - margin);
             x <= std::min(w - 1, std::max(a.x, b.x) + margin); ++x) {
          if (item.Contains(g.CellCenter({x, y}))) item_cell[static_cast<size_t>(y) * w + x] = 1;
        }
      }
    }
  }
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      Rgb c = kWhite;
      switch (g.state(x, y)) {
        case CellState::kOccupied:
          c = item_cell[i] ? options.item_color : kBlack;
          break;
        case CellState::kUnknown:
          c = kUnknownGrey;
          break;
        case CellState::kFree:
          if (room_of[i] >= 0) {
            const Rgb t = RoomColor(room_of[i]);
            auto light = [](uint8_t v) { return static_cast<uint8_t>(255 - (255 - v) / 5); };
            c = {light(t.r), light(t.g), light(t.b)};
          }
          break;
      }
      const int py = (h - 1 - y) * k;
      for (int dy = 0; dy < k; ++dy) {
        for (int dx = 0; dx < k; ++dx) img.Set(x * k + dx, py + dy, c);
      }
    }
  }

  auto draw_polyline = [&](const std::vector<Eigen::Vector2d>& pts, bool closed, Rgb c, int width) {
    const size_t n = pts.size();
    if (n == 0) return;
    int x0 = 0, y0 = 0;
    mapper.ToPixelInt(pts[0], &x0, &y0);
    if (n == 1) FillSquare(&img, x0, y0, (width - 1) / 2, c);
    for (size_t j = 1; j < n + (closed ? 1 : 0); ++j) {
      int x1 = 0, y1 = 0;
      mapper.ToPixelInt(pts[j % n], &x1, &y1);
      DrawLine(&img, x0, y0, x1, y1, c, width);
      x0 = x1;
      y0 = y1;
    }
  };
  if (options.draw_rooms) {
    for (size_t r = 0; r < world.rooms.size(); ++r) {
      const Room& room = world.rooms[r];
      draw_polyline(room.area.vertices, true,
                    room.is_door ? options.door_color : RoomColor(static_cast<int>(r)),
                    std::max(1, k / 2));
    }
    if (options.label_rooms) {
      const int size = std::max(1, k / 2);
      for (size_t r = 0; r < world.rooms.size(); ++r) {
        const Room& room = world.rooms[r];
        if (room.is_door || room.area.vertices.size() < 3) continue;
        int x = 0, y = 0;
        mapper.ToPixelInt(room.area.Centroid(), &x, &y);
        const int text_w = static_cast<int>(room.name.size()) * 6 * size;
        DrawText(&img, x - text_w / 2, y - 7 * size / 2, room.name, RoomColor(static_cast<int>(r)),
                 size);
      }
    }
  }
  for (const Polyline& line : options.trajectories) {
    draw_polyline(line.points, false, line.color, options.line_width);
  }
  for (const Eigen::Vector2d& p : options.points) {
    int x = 0, y = 0;
    mapper.ToPixelInt(p, &x, &y);
    FillSquare(&img, x, y, std::max(1, k / 2), options.point_color);
  }
  if (options.draw_legend) DrawLegend(&img, options.trajectories);
  return img;
}

std::vector<Polyline> CarmenTrajectories(const CarmenLog& log) {
  Polyline odom{{}, kOdometryColor, "odometry"};
  Polyline laser{{}, kEstimateColor, "laser pose"};
  Polyline truth{{}, kTruthColor, "truth"};
  for (const CarmenOdom& o : log.odometry) odom.points.push_back(o.pose.translation());
  bool laser_differs = false;
  for (const CarmenLaser& l : log.lasers) {
    if (!l.has_pose) continue;
    laser.points.push_back(l.pose.translation());
    if (log.odometry.empty()) odom.points.push_back(l.odom.translation());
    laser_differs = laser_differs || Distance(l.pose, l.odom) > 1e-3;
  }
  for (const CarmenTruePos& t : log.true_poses) truth.points.push_back(t.true_pose.translation());
  std::vector<Polyline> out;
  for (Polyline* p : {&odom, &laser, &truth}) {
    if (p->points.empty() || (p == &laser && !laser_differs)) continue;
    out.push_back(std::move(*p));
  }
  return out;
}

}  // namespace annloc::io
