#include "render/gl_context.h"

#include <dlfcn.h>

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/osmesa.h>
#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <string>

#include "scenes/errors.h"

namespace sgcal {
namespace {

// The context current on this thread (GlContext::MakeCurrent), nullptr when none of ours.
thread_local const GlContext* t_current = nullptr;

// OSMesa's and EGL's GetProcAddress, reachable through a plain function pointer.
void* (*g_osmesa_get_proc)(const char*) = nullptr;
void* OsmesaGetProc(const char* name) { return g_osmesa_get_proc(name); }
void* (*g_egl_get_proc)(const char*) = nullptr;
void* EglGetProc(const char* name) { return g_egl_get_proc(name); }

// The library to open: the environment variable's value when set (for systems
// with other sonames, and for tests), else the default.
std::string LibraryName(const char* variable, const char* fallback) {
  const char* v = std::getenv(variable);
  return v && *v ? v : fallback;
}

template <typename F>
F Sym(void* lib, const char* name) {
  return reinterpret_cast<F>(dlsym(lib, name));
}

class OsmesaContext final : public GlContext {
 public:
  OsmesaContext() : GlContext(GlBackend::kOsmesa) {
    const std::string name = LibraryName("SGCAL_OSMESA_LIBRARY", "libOSMesa.so.8");
    lib_ = dlopen(name.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!lib_)
      throw RunError("render backend 'osmesa' is not available: cannot load " + name +
                     " (install libosmesa6; Mesa 25.1 and later no longer ship OSMesa: use --backend egl)");
    auto create = Sym<OSMesaContext (*)(const int*, OSMesaContext)>(lib_, "OSMesaCreateContextAttribs");
    make_current_ = Sym<GLboolean (*)(OSMesaContext, void*, GLenum, GLsizei, GLsizei)>(lib_, "OSMesaMakeCurrent");
    destroy_ = Sym<void (*)(OSMesaContext)>(lib_, "OSMesaDestroyContext");
    g_osmesa_get_proc = Sym<void* (*)(const char*)>(lib_, "OSMesaGetProcAddress");
    if (!create || !make_current_ || !destroy_ || !g_osmesa_get_proc)
      throw RunError("render backend 'osmesa': libOSMesa lacks OSMesaCreateContextAttribs (too old)");
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION, 4, OSMESA_CONTEXT_MINOR_VERSION, 5, 0};
    ctx_ = create(attribs, nullptr);
    if (!ctx_) throw RunError("render backend 'osmesa': cannot create an OpenGL 4.5 core context");
    if (!Bind()) throw RunError("render backend 'osmesa': cannot make the context current");
    Current();
    const std::string missing = gl_.Load(&OsmesaGetProc);
    if (!missing.empty()) throw RunError("render backend 'osmesa': OpenGL function " + missing + " not found");
  }
  ~OsmesaContext() override {
    Forget();
    if (ctx_) destroy_(ctx_);
    // The library stays loaded: Mesa does not support being unloaded and reloaded.
  }

 private:
  bool Bind() const override {
    return make_current_(ctx_, dummy_, GL_UNSIGNED_BYTE, 1, 1);
  }

  void* lib_ = nullptr;
  OSMesaContext ctx_ = nullptr;
  GLboolean (*make_current_)(OSMesaContext, void*, GLenum, GLsizei, GLsizei) = nullptr;
  void (*destroy_)(OSMesaContext) = nullptr;
  mutable unsigned char dummy_[4] = {0, 0, 0, 0};  // the 1x1 buffer OSMesa needs; never drawn to
};

class EglContext final : public GlContext {
 public:
  EglContext() : GlContext(GlBackend::kEgl) {
    const std::string name = LibraryName("SGCAL_EGL_LIBRARY", "libEGL.so.1");
    lib_ = dlopen(name.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!lib_)
      throw RunError("render backend 'egl' is not available: cannot load " + name + " (install libegl1 and libegl-mesa0)");
    g_egl_get_proc = Sym<void* (*)(const char*)>(lib_, "eglGetProcAddress");
    auto get_platform_display = g_egl_get_proc ? reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
                                                     g_egl_get_proc("eglGetPlatformDisplayEXT"))
                                               : nullptr;
    auto initialize = Sym<EGLBoolean (*)(EGLDisplay, EGLint*, EGLint*)>(lib_, "eglInitialize");
    auto bind_api = Sym<EGLBoolean (*)(EGLenum)>(lib_, "eglBindAPI");
    auto create_context = Sym<EGLContext (*)(EGLDisplay, EGLConfig, EGLContext, const EGLint*)>(lib_, "eglCreateContext");
    make_current_ = Sym<EGLBoolean (*)(EGLDisplay, EGLSurface, EGLSurface, EGLContext)>(lib_, "eglMakeCurrent");
    destroy_context_ = Sym<EGLBoolean (*)(EGLDisplay, EGLContext)>(lib_, "eglDestroyContext");
    terminate_ = Sym<EGLBoolean (*)(EGLDisplay)>(lib_, "eglTerminate");
    if (!get_platform_display || !initialize || !bind_api || !create_context || !make_current_ || !destroy_context_)
      throw RunError("render backend 'egl': libEGL lacks eglGetPlatformDisplayEXT or core entry points");
    display_ = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    EGLint major = 0, minor = 0;
    if (display_ == EGL_NO_DISPLAY || !initialize(display_, &major, &minor))
      throw RunError("render backend 'egl': no EGL_PLATFORM_SURFACELESS_MESA display (install libegl-mesa0)");
    if (!bind_api(EGL_OPENGL_API)) throw RunError("render backend 'egl': the EGL driver has no desktop OpenGL");
    const EGLint attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5,
                              EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    ctx_ = create_context(display_, nullptr, EGL_NO_CONTEXT, attribs);  // EGL_KHR_no_config_context
    if (ctx_ == EGL_NO_CONTEXT) throw RunError("render backend 'egl': cannot create an OpenGL 4.5 core context");
    if (!Bind()) throw RunError("render backend 'egl': cannot make the surfaceless context current");
    Current();
    const std::string missing = gl_.Load(&EglGetProc);
    if (!missing.empty()) throw RunError("render backend 'egl': OpenGL function " + missing + " not found");
  }
  ~EglContext() override {
    Forget();
    if (ctx_ != EGL_NO_CONTEXT) destroy_context_(display_, ctx_);
    if (display_ != EGL_NO_DISPLAY && terminate_) terminate_(display_);
  }

 private:
  bool Bind() const override { return make_current_(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx_); }
  void* lib_ = nullptr;
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext ctx_ = EGL_NO_CONTEXT;
  EGLBoolean (*make_current_)(EGLDisplay, EGLSurface, EGLSurface, EGLContext) = nullptr;
  EGLBoolean (*destroy_context_)(EGLDisplay, EGLContext) = nullptr;
  EGLBoolean (*terminate_)(EGLDisplay) = nullptr;
};

}  // namespace

const char* ToString(GlBackend backend) { return backend == GlBackend::kOsmesa ? "osmesa" : "egl"; }

GlBackend ParseGlBackend(const std::string& name) {
  if (name == "osmesa") return GlBackend::kOsmesa;
  if (name == "egl") return GlBackend::kEgl;
  throw InputError("--backend: expected osmesa or egl, got '" + name + "'");
}

std::unique_ptr<GlContext> GlContext::Create(GlBackend backend) {
  if (backend == GlBackend::kOsmesa) return std::make_unique<OsmesaContext>();
  return std::make_unique<EglContext>();
}

void GlContext::Current() const { t_current = this; }

void GlContext::Forget() const {
  if (t_current == this) t_current = nullptr;
}

void GlContext::MakeCurrent() const {
  if (t_current == this) return;
  if (!Bind()) throw RunError(fmt::format("render backend '{}': cannot make the context current", ToString(backend_)));
  t_current = this;
}

std::string GlContext::renderer() const {
  MakeCurrent();
  const auto* r = reinterpret_cast<const char*>(gl_.GetString(GL_RENDERER));
  const auto* v = reinterpret_cast<const char*>(gl_.GetString(GL_VERSION));
  return fmt::format("{} ({})", r ? r : "?", v ? v : "?");
}

int GlContext::max_framebuffer_size() const {
  MakeCurrent();
  GLint tex = 0, dims[2] = {0, 0};
  gl_.GetIntegerv(GL_MAX_TEXTURE_SIZE, &tex);
  gl_.GetIntegerv(GL_MAX_VIEWPORT_DIMS, dims);
  return std::min({tex, dims[0], dims[1]});
}

}  // namespace sgcal
