#ifndef ANNLOC_IO_IMAGE_H_
#define ANNLOC_IO_IMAGE_H_

// Images: reading map bitmaps (PGM P2/P5 at 8 or 16 bits, PNG), writing PNG,
// and rendering a world with its items, rooms, trajectories and points.
// Lines, points and text are drawn with Cairo (an image surface); PNGs are
// encoded by stb_image_write, so the same image gives the same bytes.
//
//   io::RenderOptions o;
//   o.scale = 2;
//   o.trajectories.push_back({truth_points, io::kTruthColor, "truth"});
//   io::WritePng("map.png", io::RenderWorld(world, o));

#include <cstdint>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "annloc/world/world.h"

namespace annloc::io {

struct Rgb {
  uint8_t r = 0;
  uint8_t g = 0;
  uint8_t b = 0;
  friend bool operator==(const Rgb&, const Rgb&) = default;
};

inline constexpr Rgb kWhite{255, 255, 255};
inline constexpr Rgb kBlack{0, 0, 0};
inline constexpr Rgb kUnknownGrey{160, 160, 160};
// Conventional colours of the three trajectories of a run.
inline constexpr Rgb kTruthColor{0, 160, 0};
inline constexpr Rgb kOdometryColor{220, 30, 30};
inline constexpr Rgb kEstimateColor{30, 60, 230};

// An 8-bit RGB raster, row 0 at the top.
class RgbImage {
 public:
  RgbImage() = default;
  // REQUIRES: width, height in [1, 65535].
  RgbImage(int width, int height, Rgb fill = kWhite);

  int width() const { return width_; }
  int height() const { return height_; }
  bool Contains(int x, int y) const { return x >= 0 && y >= 0 && x < width_ && y < height_; }
  // REQUIRES: Contains(x, y).
  Rgb At(int x, int y) const;
  // Pixels outside the image are ignored (drawing clips).
  void Set(int x, int y, Rgb c);
  // Mixes 'c' into the pixel with weight 'alpha' in [0, 1].
  void Blend(int x, int y, Rgb c, double alpha);
  // Interleaved RGB bytes, row-major from the top row.
  const std::vector<uint8_t>& bytes() const { return bytes_; }

 private:
  int width_ = 0;
  int height_ = 0;
  std::vector<uint8_t> bytes_;
};

// An image as stored in a file: 'channels' samples per pixel (1 gray, 2 gray
// + alpha, 3 RGB, 4 RGBA), each in [0, max_value]; row 0 is the top row.
struct RawImage {
  int width = 0;
  int height = 0;
  int channels = 1;
  int max_value = 255;
  std::vector<uint16_t> samples;

  uint16_t Sample(int x, int y, int channel) const {
    return samples[(static_cast<size_t>(y) * width + x) * channels + channel];
  }
  bool has_alpha() const { return channels == 2 || channels == 4; }
};

// Memory a decoded map image costs per pixel at most (bytes): 4 samples of
// 16 bits, stb's 4 bytes, and the grid's 2. A file's declared size is
// checked against io::MemoryLimit() with it before anything is allocated.
inline constexpr size_t kImageBytesPerPixel = 14;

// Reads a PGM (P2 or P5, maxval up to 65535; 16-bit P5 is big-endian as
// Netpbm specifies) or a PNG (stb_image, 8 bits per sample; 16-bit PNGs are
// reduced to 8). Throws InputError naming the file if it is missing or
// not an image, if the raster is shorter or (PGM) longer than its header
// declares, or if the declared size exceeds the memory limit.
RawImage ReadImage(const std::string& path);
// Same from bytes in memory; 'name' is used in error messages.
RawImage DecodeImage(const std::string& bytes, const std::string& name);

// Writes an 8-bit binary PGM (P5) of row-major gray 'pixels' (row 0 = top),
// atomically.
void WritePgm(const std::string& path, int width, int height, const std::vector<uint8_t>& pixels);
// Writes an RGB PNG atomically (stb_image_write).
void WritePng(const std::string& path, const RgbImage& image);

// One polyline to draw over the map, e.g. a trajectory (map frame, m).
struct Polyline {
  std::vector<Eigen::Vector2d> points;
  Rgb color = kTruthColor;
  std::string label;
};

struct RenderOptions {
  // Pixels per grid cell, [1, 16]. Use 2..8 for small maps.
  int scale = 1;
  // Items drawn in their tint over the map (true) or as plain walls (false).
  bool draw_items = true;
  Rgb item_color{90, 60, 20};
  // Rooms: free cells tinted by a per-room colour and the polygon outlined;
  // door zones outlined in 'door_color'.
  bool draw_rooms = true;
  Rgb door_color{255, 140, 0};
  // Room names written (DejaVu Sans, 10 px per 2 of 'scale', at least 10 px)
  // centred on the room centroid.
  bool label_rooms = true;
  // Lines drawn over everything, in order, 'line_width' pixels wide ([1, 9]);
  // vertices are snapped to the pixel grid (see DrawPolyline), so a pose's
  // pixel is covered by its trajectory.
  std::vector<Polyline> trajectories;
  int line_width = 1;
  // Points (map frame, m) drawn as squares of 2 * max(1, scale / 2) + 1 px.
  std::vector<Eigen::Vector2d> points;
  Rgb point_color{200, 0, 200};
  // A legend box in the top-left corner: one colour swatch and name per
  // distinct non-empty trajectory label (off by default; nothing is drawn
  // when no trajectory has a label).
  bool draw_legend = false;

  // Throws InputError naming the bad field.
  void Validate() const;
};

// Renders the grid (free white, occupied black, unknown grey), then rooms,
// items, trajectories and points. Image row 0 is the top of the map (highest
// grid y), as in the map_server image. Throws InputError when the image
// would be wider or taller than kMaxDrawingSide pixels.
RgbImage RenderWorld(const World& world, const RenderOptions& options = {});

struct CarmenLog;

// The trajectories of a CARMEN log, ready for RenderOptions::trajectories,
// drawn in this order (later ones on top):
//  - "odometry" (kOdometryColor): the ODOM poses; when the log has no ODOM
//    lines, the odometry fields of its laser lines;
//  - "laser pose" (kEstimateColor): the pose fields of the laser lines, only
//    when they differ from the odometry by more than 1 mm somewhere (e.g. a
//    GMapping-corrected log); simulated logs write the odometry there;
//  - "truth" (kTruthColor): the TRUEPOS true poses (simulated logs).
// Empty trajectories are left out.
std::vector<Polyline> CarmenTrajectories(const CarmenLog& log);

// The colour given to room 'index' (a fixed, distinguishable palette).
Rgb RoomColor(int index);

// The largest width and height of an image that lines and text are drawn
// on (pixels; Cairo's limit for image surfaces).
inline constexpr int kMaxDrawingSide = 32767;

// Draws the line through 'pixels' (image coordinates: x right, y down;
// pixel (i, j) is the square [i, i + 1) x [j, j + 1)), back to the first
// point when 'closed', 'width' pixels wide ([1, 9]) with round joins and
// caps, without antialiasing: a pixel takes 'color' exactly when its centre
// lies within width / 2 of the line (up to Cairo's 0.1 px tolerance for
// curves). Non-finite points break the line. One point draws a dot.
// REQUIRES: image width and height <= kMaxDrawingSide.
void DrawPolyline(RgbImage* image, const std::vector<Eigen::Vector2d>& pixels, bool closed,
                  Rgb color, int width);

// The box a text line takes (pixels): 'width' is its advance, 'height' the
// font's ascent plus descent.
struct TextBox {
  double width = 0.0;
  double height = 0.0;
};
// The box of 'text' drawn at 'font_px' (the em size in pixels, > 0); an
// empty box when DejaVu Sans (fonts-dejavu-core) cannot be loaded.
TextBox MeasureText(const std::string& text, double font_px);

// Draws 'text' in DejaVu Sans (greyscale antialiased, no hinting; nothing
// when the font file is missing, see MeasureText) with the
// top-left corner of its box (MeasureText) at (x, y) pixels. Bytes outside
// printable ASCII are drawn as '?'.
// REQUIRES: image width and height <= kMaxDrawingSide, font_px > 0.
void DrawText(RgbImage* image, double x, double y, const std::string& text, Rgb color,
              double font_px = 11.0);

}  // namespace annloc::io

#endif  // ANNLOC_IO_IMAGE_H_
