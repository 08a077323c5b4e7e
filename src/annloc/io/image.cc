#include "annloc/io/image.h"

#include <cairo-ft.h>
#include <cairo.h>
#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "annloc/common/error.h"
#include "annloc/common/log.h"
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

// A Cairo image surface holding a copy of an RgbImage: draw through cr(),
// then Finish() writes the pixels back. Lines and fills are not
// antialiased (figures keep exact palette colours); text is.
class Canvas {
 public:
  explicit Canvas(RgbImage* image) : image_(image) {
    Require(image->width() <= kMaxDrawingSide && image->height() <= kMaxDrawingSide,
            "render: images drawn on must be at most " + std::to_string(kMaxDrawingSide) +
                " pixels wide and tall (got " + std::to_string(image->width()) + " x " +
                std::to_string(image->height()) + "); lower 'scale'");
    surface_ = cairo_image_surface_create(CAIRO_FORMAT_RGB24, image->width(), image->height());
    if (cairo_surface_status(surface_) != CAIRO_STATUS_SUCCESS) {
      cairo_surface_destroy(surface_);
      throw InputError("render: cannot allocate a " + std::to_string(image->width()) + " x " +
                       std::to_string(image->height()) + " drawing surface");
    }
    unsigned char* data = cairo_image_surface_get_data(surface_);
    const int stride = cairo_image_surface_get_stride(surface_);
    const std::vector<uint8_t>& rgb = image->bytes();
    for (int y = 0; y < image->height(); ++y) {
      const uint8_t* in = rgb.data() + static_cast<size_t>(y) * image->width() * 3;
      unsigned char* out = data + static_cast<size_t>(y) * stride;
      for (int x = 0; x < image->width(); ++x, in += 3) {
        const uint32_t px = uint32_t{in[0]} << 16 | uint32_t{in[1]} << 8 | uint32_t{in[2]};
        std::memcpy(out + 4 * static_cast<size_t>(x), &px, 4);
      }
    }
    cairo_surface_mark_dirty(surface_);
    cr_ = cairo_create(surface_);
    cairo_set_antialias(cr_, CAIRO_ANTIALIAS_NONE);
    cairo_set_line_cap(cr_, CAIRO_LINE_CAP_ROUND);
    cairo_set_line_join(cr_, CAIRO_LINE_JOIN_ROUND);
  }
  ~Canvas() {
    cairo_destroy(cr_);
    cairo_surface_destroy(surface_);
  }
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;

  cairo_t* cr() { return cr_; }

  void SetColor(Rgb c) { cairo_set_source_rgb(cr_, c.r / 255.0, c.g / 255.0, c.b / 255.0); }

  // Copies the drawing back into the image.
  void Finish() {
    Require(cairo_status(cr_) == CAIRO_STATUS_SUCCESS,
            std::string("render: drawing failed: ") + cairo_status_to_string(cairo_status(cr_)));
    cairo_surface_flush(surface_);
    const unsigned char* data = cairo_image_surface_get_data(surface_);
    const int stride = cairo_image_surface_get_stride(surface_);
    for (int y = 0; y < image_->height(); ++y) {
      const unsigned char* in = data + static_cast<size_t>(y) * stride;
      for (int x = 0; x < image_->width(); ++x) {
        uint32_t px = 0;
        std::memcpy(&px, in + 4 * static_cast<size_t>(x), 4);
        image_->Set(x, y,
                    {static_cast<uint8_t>(px >> 16 & 0xff), static_cast<uint8_t>(px >> 8 & 0xff),
                     static_cast<uint8_t>(px & 0xff)});
      }
    }
  }

 private:
  RgbImage* image_;
  cairo_surface_t* surface_ = nullptr;
  cairo_t* cr_ = nullptr;
};

// Beyond this many pixels off the image a coordinate is clamped: Cairo's
// fixed-point coordinates hold about +-8e6.
constexpr double kCoordLimit = 1 << 22;

double ClampCoord(double v) { return std::clamp(v, -kCoordLimit, kCoordLimit); }

// Builds and strokes the polyline (see DrawPolyline) with the canvas' colour.
void StrokePolyline(Canvas* canvas, const std::vector<Eigen::Vector2d>& pixels, bool closed,
                    int width) {
  cairo_t* cr = canvas->cr();
  cairo_new_path(cr);
  cairo_set_line_width(cr, width);
  bool open = false;  // a subpath is in progress
  for (const Eigen::Vector2d& p : pixels) {
    if (!std::isfinite(p.x()) || !std::isfinite(p.y())) {
      open = false;
      continue;
    }
    const double x = ClampCoord(p.x()), y = ClampCoord(p.y());
    if (open) {
      cairo_line_to(cr, x, y);
    } else {
      cairo_move_to(cr, x, y);
      // A lone point is a zero-length segment: its round caps make a dot.
      cairo_line_to(cr, x, y);
      open = true;
    }
  }
  if (closed && open && pixels.size() > 2) cairo_close_path(cr);
  cairo_stroke(cr);
}

// Printable ASCII, anything else as '?' (Cairo needs valid UTF-8).
std::string PrintableAscii(const std::string& text) {
  std::string out = text;
  for (char& c : out) {
    if (c < 0x20 || c > 0x7e) c = '?';
  }
  return out;
}

// The label font, loaded once with FreeType from ANNLOC_LABEL_FONT (DejaVu
// Sans from Debian's fonts-dejavu-core, found by CMake). Not Cairo's toy
// font API: that goes through fontconfig, whose result depends on the
// user's font configuration and whose caches are never freed. nullptr when
// the file cannot be loaded; text is then skipped, with one warning.
cairo_font_face_t* LabelFont() {
  struct Font {
    FT_Library library = nullptr;
    FT_Face face = nullptr;
    cairo_font_face_t* cairo = nullptr;
  };
  static const Font font = [] {
    Font f;
    if (FT_Init_FreeType(&f.library) != 0 ||
        FT_New_Face(f.library, ANNLOC_LABEL_FONT, 0, &f.face) != 0) {
      log::Warning(std::string("cannot load the label font ") + ANNLOC_LABEL_FONT +
                   " (Debian: fonts-dejavu-core); figures are drawn without text");
      return f;
    }
    f.cairo = cairo_ft_font_face_create_for_ft_face(f.face, 0);
    if (cairo_font_face_status(f.cairo) != CAIRO_STATUS_SUCCESS) f.cairo = nullptr;
    return f;
  }();
  return font.cairo;
}

// Selects the label font at 'font_px' with fixed rendering options, so the
// pixels do not depend on the surface's defaults. False without a font.
bool SetFont(cairo_t* cr, double font_px) {
  cairo_font_face_t* face = LabelFont();
  if (face == nullptr) return false;
  cairo_set_font_face(cr, face);
  cairo_set_font_size(cr, font_px);
  cairo_font_options_t* fo = cairo_font_options_create();
  cairo_font_options_set_antialias(fo, CAIRO_ANTIALIAS_GRAY);
  cairo_font_options_set_hint_style(fo, CAIRO_HINT_STYLE_NONE);
  cairo_font_options_set_hint_metrics(fo, CAIRO_HINT_METRICS_OFF);
  cairo_set_font_options(cr, fo);
  cairo_font_options_destroy(fo);
  return true;
}

TextBox Measure(cairo_t* cr, const std::string& ascii) {
  cairo_font_extents_t fe;
  cairo_font_extents(cr, &fe);
  cairo_text_extents_t te;
  cairo_text_extents(cr, ascii.c_str(), &te);
  return {te.x_advance, fe.ascent + fe.descent};
}

void ShowText(Canvas* canvas, double x, double y, const std::string& text, Rgb color,
              double font_px) {
  Require(font_px > 0 && std::isfinite(font_px), "render: font size must be > 0");
  cairo_t* cr = canvas->cr();
  if (!SetFont(cr, font_px)) return;
  cairo_font_extents_t fe;
  cairo_font_extents(cr, &fe);
  canvas->SetColor(color);
  cairo_move_to(cr, ClampCoord(x), ClampCoord(y + fe.ascent));
  cairo_show_text(cr, PrintableAscii(text).c_str());
}

void FillRect(Canvas* canvas, int x, int y, int w, int h, Rgb c) {
  canvas->SetColor(c);
  cairo_rectangle(canvas->cr(), x, y, w, h);
  cairo_fill(canvas->cr());
}

// Map point -> pixel (top-left origin) for a grid rendered at 'scale'.
struct PixelMapper {
  const OccupancyGrid& grid;
  int scale;
  Eigen::Vector2d ToPixel(const Eigen::Vector2d& p) const {
    const Eigen::Vector2d g = grid.MapToGrid(p) / grid.resolution();
    return {g.x() * scale, (grid.height() - g.y()) * scale};
  }
  // The pixel a point falls in (clamped far outside the image).
  void ToPixelInt(const Eigen::Vector2d& p, int* x, int* y) const {
    const Eigen::Vector2d q = ToPixel(p);
    *x = static_cast<int>(std::floor(std::isfinite(q.x()) ? ClampCoord(q.x()) : kCoordLimit));
    *y = static_cast<int>(std::floor(std::isfinite(q.y()) ? ClampCoord(q.y()) : kCoordLimit));
  }
  // Points snapped to the pixel grid for a line 'width' wide: to the centre
  // of their pixel for odd widths, to its top-left corner for even ones, so
  // that straight runs cover whole pixels.
  std::vector<Eigen::Vector2d> Snap(const std::vector<Eigen::Vector2d>& points, int width) const {
    const double offset = width % 2 == 1 ? 0.5 : 0.0;
    std::vector<Eigen::Vector2d> out;
    out.reserve(points.size());
    for (const Eigen::Vector2d& p : points) {
      const Eigen::Vector2d q = ToPixel(p);
      out.emplace_back(std::floor(q.x()) + offset, std::floor(q.y()) + offset);
    }
    return out;
  }
};

// A white box in the top-left corner with one swatch and name per distinct
// labelled line, in the order the lines are drawn.
void DrawLegend(Canvas* canvas, int image_width, const std::vector<Polyline>& lines) {
  std::vector<const Polyline*> entries;
  for (const Polyline& l : lines) {
    if (l.label.empty()) continue;
    const bool seen = std::any_of(entries.begin(), entries.end(), [&](const Polyline* e) {
      return e->label == l.label && e->color == l.color;
    });
    if (!seen) entries.push_back(&l);
  }
  if (entries.empty()) return;
  // Twice the size on large images.
  const int size = image_width >= 600 ? 2 : 1;
  const double font_px = 11.0 * size;
  double longest = 0, text_h = font_px;
  for (const Polyline* e : entries) {
    const TextBox box = MeasureText(e->label, font_px);
    longest = std::max(longest, box.width);
    text_h = std::max(text_h, box.height);
  }
  const int line_h = static_cast<int>(std::ceil(text_h)) + size;
  const int pad = 3 * size, swatch = 12 * size;
  const int box_w = pad * 3 + swatch + static_cast<int>(std::ceil(longest));
  const int box_h = pad * 2 + static_cast<int>(entries.size()) * line_h;
  FillRect(canvas, 0, 0, box_w, box_h, kBlack);
  FillRect(canvas, 1, 1, box_w - 2, box_h - 2, kWhite);
  for (size_t i = 0; i < entries.size(); ++i) {
    const int top = pad + static_cast<int>(i) * line_h;
    FillRect(canvas, pad, top + line_h / 2 - size, swatch, 2 * size, entries[i]->color);
    ShowText(canvas, pad * 2 + swatch, top, entries[i]->label, kBlack, font_px);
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
  // Every chunk must fit in the file: stb allocates a chunk's declared
  // length before it reads the chunk.
  for (size_t pos = 8; pos < bytes.size();) {
    if (bytes.size() - pos < 12) {
      throw InputError(name + ": not a readable image (corrupt PNG: truncated chunk at byte " +
                       std::to_string(pos) + ")");
    }
    const auto* p = reinterpret_cast<const unsigned char*>(bytes.data() + pos);
    const uint64_t length =
        uint64_t{p[0]} << 24 | uint64_t{p[1]} << 16 | uint64_t{p[2]} << 8 | uint64_t{p[3]};
    if (length > bytes.size() - pos - 12) {
      throw InputError(name + ": not a readable image (corrupt PNG: the chunk at byte " +
                       std::to_string(pos) + " declares " + std::to_string(length) +
                       " bytes, more than the file holds)");
    }
    if (bytes.compare(pos + 4, 4, "IEND") == 0) break;
    pos += 12 + length;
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

void DrawPolyline(RgbImage* image, const std::vector<Eigen::Vector2d>& pixels, bool closed,
                  Rgb color, int width) {
  Require(width >= 1 && width <= 9, "render: line width must be in [1, 9]");
  Canvas canvas(image);
  canvas.SetColor(color);
  StrokePolyline(&canvas, pixels, closed, width);
  canvas.Finish();
}

TextBox MeasureText(const std::string& text, double font_px) {
  Require(font_px > 0 && std::isfinite(font_px), "render: font size must be > 0");
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, 1, 1);
  cairo_t* cr = cairo_create(surface);
  const TextBox box = SetFont(cr, font_px) ? Measure(cr, PrintableAscii(text)) : TextBox{};
  cairo_destroy(cr);
  cairo_surface_destroy(surface);
  return box;
}

void DrawText(RgbImage* image, double x, double y, const std::string& text, Rgb color,
              double font_px) {
  Canvas canvas(image);
  ShowText(&canvas, x, y, text, color, font_px);
  canvas.Finish();
}

RgbImage RenderWorld(const World& world, const RenderOptions& options) {
  options.Validate();
  const OccupancyGrid& g = world.grid;
  Require(!g.empty(), "render: the world '" + world.name + "' has no map");
  const int k = options.scale;
  const int w = g.width(), h = g.height();
  Require(
      static_cast<long>(w) * k <= kMaxDrawingSide && static_cast<long>(h) * k <= kMaxDrawingSide,
      "render: a " + std::to_string(w) + " x " + std::to_string(h) + " map at scale " +
          std::to_string(k) + " exceeds " + std::to_string(kMaxDrawingSide) +
          " pixels; lower 'scale'");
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

  Canvas canvas(&img);
  auto draw_polyline = [&](const std::vector<Eigen::Vector2d>& pts, bool closed, Rgb c, int width) {
    if (pts.empty()) return;
    canvas.SetColor(c);
    StrokePolyline(&canvas, mapper.Snap(pts, width), closed, width);
  };
  if (options.draw_rooms) {
    for (size_t r = 0; r < world.rooms.size(); ++r) {
      const Room& room = world.rooms[r];
      draw_polyline(room.area.vertices, true,
                    room.is_door ? options.door_color : RoomColor(static_cast<int>(r)),
                    std::max(1, k / 2));
    }
    if (options.label_rooms) {
      const double font_px = 10.0 * std::max(1, k / 2);
      for (size_t r = 0; r < world.rooms.size(); ++r) {
        const Room& room = world.rooms[r];
        if (room.is_door || room.area.vertices.size() < 3) continue;
        const Eigen::Vector2d c = mapper.ToPixel(room.area.Centroid());
        if (!std::isfinite(c.x()) || !std::isfinite(c.y())) continue;
        const TextBox box = MeasureText(room.name, font_px);
        ShowText(&canvas, c.x() - box.width / 2, c.y() - box.height / 2, room.name,
                 RoomColor(static_cast<int>(r)), font_px);
      }
    }
  }
  for (const Polyline& line : options.trajectories) {
    draw_polyline(line.points, false, line.color, options.line_width);
  }
  const int half = std::max(1, k / 2);
  for (const Eigen::Vector2d& p : options.points) {
    int x = 0, y = 0;
    mapper.ToPixelInt(p, &x, &y);
    FillRect(&canvas, x - half, y - half, 2 * half + 1, 2 * half + 1, options.point_color);
  }
  if (options.draw_legend) DrawLegend(&canvas, img.width(), options.trajectories);
  canvas.Finish();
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
