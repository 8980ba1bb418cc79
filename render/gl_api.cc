#include "render/gl_api.h"

namespace sgcal {

std::string GlFunctions::Load(void* (*get_proc)(const char*)) {
#define SGCAL_GL_LOAD(type, name)                                     \
  name = reinterpret_cast<type>(get_proc("gl" #name));               \
  if (name == nullptr) return "gl" #name;
  SGCAL_GL_FUNCTIONS(SGCAL_GL_LOAD)
#undef SGCAL_GL_LOAD
  return "";
}

}  // namespace sgcal
