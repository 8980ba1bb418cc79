// An off-screen OpenGL 4.5 core context behind a small interface, with two
// backends chosen at run time:
//  - osmesa: Mesa's OSMesa (llvmpipe on the CPU); removed from Mesa >= 25.1;
//  - egl:    EGL with EGL_PLATFORM_SURFACELESS_MESA (llvmpipe, or a GPU's EGL
//            driver where one is installed).
// Both libraries are opened with dlopen, so a machine without one of them
// still runs sgcal with the other, and asking for a missing one is a clear
// error rather than a failure to start. Rendering always goes to framebuffer
// objects, never to a window-system surface, so both give the same image.
#pragma once

#include <memory>
#include <string>

#include "render/gl_api.h"

namespace sgcal {

enum class GlBackend { kOsmesa, kEgl };

const char* ToString(GlBackend backend);
// "osmesa" or "egl"; throws InputError otherwise.
GlBackend ParseGlBackend(const std::string& name);

class GlContext {
 public:
  virtual ~GlContext() = default;
  // Creates and makes current a context; throws RunError saying why when the
  // backend is not available on this machine.
  static std::unique_ptr<GlContext> Create(GlBackend backend);

  const GlFunctions& gl() const { return gl_; }
  GlBackend backend() const { return backend_; }
  // Makes this context the calling thread's current one (GL calls go to the current context, whoever
  // owns the objects they name: with two contexts alive, the one created last is current). Nothing to do
  // when it already is; throws RunError when the backend refuses.
  void MakeCurrent() const;
  std::string renderer() const;      // GL_RENDERER and GL_VERSION
  int max_framebuffer_size() const;  // min(GL_MAX_TEXTURE_SIZE, GL_MAX_VIEWPORT_DIMS)

 protected:
  explicit GlContext(GlBackend backend) : backend_(backend) {}
  // Concrete contexts: call Current() once their context is current (at creation), and Forget() before
  // destroying it.
  void Current() const;
  void Forget() const;
  virtual bool Bind() const = 0;  // the backend's make-current; false when it fails
  GlFunctions gl_;
  GlBackend backend_;
};

}  // namespace sgcal
