// Cairo and FreeType, loaded on first use. The annloc tool and the other
// programs link these definitions instead of libcairo (which brings a dozen
// shared libraries, X11's among them, whose loading and relocation would be
// most of every process's start-up, figures drawn or not). Each function
// below has the signature its header declares (a mismatch does not
// compile) and forwards to the library's own, resolved once with
// dlopen/dlsym on the first call of any of them. A missing library throws
// InputError naming it.
#include <cairo-ft.h>
#include <cairo.h>
#include <dlfcn.h>
#include <ft2build.h>
#include FT_FREETYPE_H

#include <mutex>
#include <string>

#include "annloc/common/error.h"

namespace annloc::io {
namespace {

// The library 'file' (its soname), opened once and kept for the process.
void* OpenLibrary(const char* file) {
  void* handle = dlopen(file, RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    throw InputError(std::string("cannot load ") + file + " (drawing figures): " + dlerror());
  }
  return handle;
}

void* Symbol(const char* file, const char* name) {
  static std::mutex mutex;
  static void* cairo = nullptr;
  static void* freetype = nullptr;
  const std::lock_guard<std::mutex> lock(mutex);
  const bool is_cairo = file[3] == 'c';  // "libcairo..." or "libfreetype..."
  void*& handle = is_cairo ? cairo : freetype;
  if (handle == nullptr) handle = OpenLibrary(file);
  void* f = dlsym(handle, name);
  if (f == nullptr) throw InputError(std::string("cannot find ") + name + " in " + file);
  return f;
}

template <typename F>
F Resolve(const char* file, const char* name) {
  return reinterpret_cast<F>(Symbol(file, name));
}

constexpr const char* kCairo = "libcairo.so.2";
constexpr const char* kFreeType = "libfreetype.so.6";

}  // namespace
}  // namespace annloc::io

// LAZY(library, return type, name, (parameters), (arguments)).
#define ANNLOC_LAZY(lib, ret, name, params, args)                                        \
  extern "C" ret name params {                                                           \
    static const auto fn = annloc::io::Resolve<decltype(&name)>(annloc::io::lib, #name); \
    return fn args;                                                                      \
  }

ANNLOC_LAZY(kFreeType, FT_Error, FT_Init_FreeType, (FT_Library * library), (library))
ANNLOC_LAZY(kFreeType, FT_Error, FT_New_Face,
            (FT_Library library, const char* path, FT_Long index, FT_Face* face),
            (library, path, index, face))
ANNLOC_LAZY(kCairo, cairo_font_face_t*, cairo_ft_font_face_create_for_ft_face,
            (FT_Face face, int load_flags), (face, load_flags))
ANNLOC_LAZY(kCairo, cairo_surface_t*, cairo_image_surface_create,
            (cairo_format_t format, int width, int height), (format, width, height))
ANNLOC_LAZY(kCairo, unsigned char*, cairo_image_surface_get_data, (cairo_surface_t * s), (s))
ANNLOC_LAZY(kCairo, int, cairo_image_surface_get_stride, (cairo_surface_t * s), (s))
ANNLOC_LAZY(kCairo, cairo_status_t, cairo_surface_status, (cairo_surface_t * s), (s))
ANNLOC_LAZY(kCairo, void, cairo_surface_destroy, (cairo_surface_t * s), (s))
ANNLOC_LAZY(kCairo, void, cairo_surface_flush, (cairo_surface_t * s), (s))
ANNLOC_LAZY(kCairo, void, cairo_surface_mark_dirty, (cairo_surface_t * s), (s))
ANNLOC_LAZY(kCairo, cairo_t*, cairo_create, (cairo_surface_t * target), (target))
ANNLOC_LAZY(kCairo, void, cairo_destroy, (cairo_t * cr), (cr))
ANNLOC_LAZY(kCairo, cairo_status_t, cairo_status, (cairo_t * cr), (cr))
ANNLOC_LAZY(kCairo, const char*, cairo_status_to_string, (cairo_status_t status), (status))
ANNLOC_LAZY(kCairo, void, cairo_set_antialias, (cairo_t * cr, cairo_antialias_t a), (cr, a))
ANNLOC_LAZY(kCairo, void, cairo_set_line_cap, (cairo_t * cr, cairo_line_cap_t c), (cr, c))
ANNLOC_LAZY(kCairo, void, cairo_set_line_join, (cairo_t * cr, cairo_line_join_t j), (cr, j))
ANNLOC_LAZY(kCairo, void, cairo_set_line_width, (cairo_t * cr, double w), (cr, w))
ANNLOC_LAZY(kCairo, void, cairo_set_source_rgb, (cairo_t * cr, double r, double g, double b),
            (cr, r, g, b))
ANNLOC_LAZY(kCairo, void, cairo_new_path, (cairo_t * cr), (cr))
ANNLOC_LAZY(kCairo, void, cairo_move_to, (cairo_t * cr, double x, double y), (cr, x, y))
ANNLOC_LAZY(kCairo, void, cairo_line_to, (cairo_t * cr, double x, double y), (cr, x, y))
ANNLOC_LAZY(kCairo, void, cairo_close_path, (cairo_t * cr), (cr))
ANNLOC_LAZY(kCairo, void, cairo_rectangle, (cairo_t * cr, double x, double y, double w, double h),
            (cr, x, y, w, h))
ANNLOC_LAZY(kCairo, void, cairo_stroke, (cairo_t * cr), (cr))
ANNLOC_LAZY(kCairo, void, cairo_fill, (cairo_t * cr), (cr))
ANNLOC_LAZY(kCairo, cairo_status_t, cairo_font_face_status, (cairo_font_face_t * f), (f))
ANNLOC_LAZY(kCairo, void, cairo_set_font_face, (cairo_t * cr, cairo_font_face_t* f), (cr, f))
ANNLOC_LAZY(kCairo, void, cairo_set_font_size, (cairo_t * cr, double size), (cr, size))
ANNLOC_LAZY(kCairo, cairo_font_options_t*, cairo_font_options_create, (void), ())
ANNLOC_LAZY(kCairo, void, cairo_font_options_destroy, (cairo_font_options_t * o), (o))
ANNLOC_LAZY(kCairo, void, cairo_font_options_set_antialias,
            (cairo_font_options_t * o, cairo_antialias_t a), (o, a))
ANNLOC_LAZY(kCairo, void, cairo_font_options_set_hint_style,
            (cairo_font_options_t * o, cairo_hint_style_t s), (o, s))
ANNLOC_LAZY(kCairo, void, cairo_font_options_set_hint_metrics,
            (cairo_font_options_t * o, cairo_hint_metrics_t m), (o, m))
ANNLOC_LAZY(kCairo, void, cairo_set_font_options, (cairo_t * cr, const cairo_font_options_t* o),
            (cr, o))
ANNLOC_LAZY(kCairo, void, cairo_font_extents, (cairo_t * cr, cairo_font_extents_t* e), (cr, e))
ANNLOC_LAZY(kCairo, void, cairo_text_extents,
            (cairo_t * cr, const char* utf8, cairo_text_extents_t* e), (cr, utf8, e))
ANNLOC_LAZY(kCairo, void, cairo_show_text, (cairo_t * cr, const char* utf8), (cr, utf8))
