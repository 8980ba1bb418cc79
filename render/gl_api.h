// The OpenGL 4.5 core functions sgcal uses, loaded through the active
// backend's GetProcAddress (OSMesa or EGL), so that one binary can drive
// either backend without linking libGL or libOSMesa.
#pragma once

#include <string>

#define GL_GLEXT_PROTOTYPES 0
#include <GL/glcorearb.h>

namespace sgcal {

#define SGCAL_GL_FUNCTIONS(X)                                                     \
  X(PFNGLGETSTRINGPROC, GetString)                                                \
  X(PFNGLGETINTEGERVPROC, GetIntegerv)                                            \
  X(PFNGLGETERRORPROC, GetError)                                                  \
  X(PFNGLVIEWPORTPROC, Viewport)                                                  \
  X(PFNGLSCISSORPROC, Scissor)                                                    \
  X(PFNGLCOLORMASKPROC, ColorMask)                                                \
  X(PFNGLCLEARPROC, Clear)                                                        \
  X(PFNGLCLEARCOLORPROC, ClearColor)                                              \
  X(PFNGLCLEARDEPTHPROC, ClearDepth)                                              \
  X(PFNGLENABLEPROC, Enable)                                                      \
  X(PFNGLDISABLEPROC, Disable)                                                    \
  X(PFNGLDEPTHFUNCPROC, DepthFunc)                                                \
  X(PFNGLDEPTHMASKPROC, DepthMask)                                                \
  X(PFNGLBLENDFUNCPROC, BlendFunc)                                                \
  X(PFNGLCULLFACEPROC, CullFace)                                                  \
  X(PFNGLPOLYGONOFFSETPROC, PolygonOffset)                                        \
  X(PFNGLFINISHPROC, Finish)                                                      \
  X(PFNGLREADPIXELSPROC, ReadPixels)                                              \
  X(PFNGLREADBUFFERPROC, ReadBuffer)                                              \
  X(PFNGLPIXELSTOREIPROC, PixelStorei)                                            \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                                    \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                                    \
  X(PFNGLFRAMEBUFFERTEXTURE2DPROC, FramebufferTexture2D)                          \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)                      \
  X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)                              \
  X(PFNGLDRAWBUFFERSPROC, DrawBuffers)                                            \
  X(PFNGLGENTEXTURESPROC, GenTextures)                                            \
  X(PFNGLBINDTEXTUREPROC, BindTexture)                                            \
  X(PFNGLTEXIMAGE2DPROC, TexImage2D)                                              \
  X(PFNGLTEXPARAMETERIPROC, TexParameteri)                                        \
  X(PFNGLTEXPARAMETERFVPROC, TexParameterfv)                                      \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures)                                      \
  X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                                        \
  X(PFNGLGENBUFFERSPROC, GenBuffers)                                              \
  X(PFNGLBINDBUFFERPROC, BindBuffer)                                              \
  X(PFNGLBUFFERDATAPROC, BufferData)                                              \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                                        \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                                    \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                                    \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                              \
  X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                            \
  X(PFNGLVERTEXATTRIBIPOINTERPROC, VertexAttribIPointer)                          \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)                    \
  X(PFNGLCREATESHADERPROC, CreateShader)                                          \
  X(PFNGLSHADERSOURCEPROC, ShaderSource)                                          \
  X(PFNGLCOMPILESHADERPROC, CompileShader)                                        \
  X(PFNGLGETSHADERIVPROC, GetShaderiv)                                            \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                                  \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram)                                        \
  X(PFNGLATTACHSHADERPROC, AttachShader)                                          \
  X(PFNGLLINKPROGRAMPROC, LinkProgram)                                            \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                                          \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                                \
  X(PFNGLUSEPROGRAMPROC, UseProgram)                                              \
  X(PFNGLDELETESHADERPROC, DeleteShader)                                          \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                                        \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                              \
  X(PFNGLUNIFORM1IPROC, Uniform1i)                                                \
  X(PFNGLUNIFORM1FPROC, Uniform1f)                                                \
  X(PFNGLUNIFORM2FPROC, Uniform2f)                                                \
  X(PFNGLUNIFORM3FPROC, Uniform3f)                                                \
  X(PFNGLUNIFORM3FVPROC, Uniform3fv)                                              \
  X(PFNGLUNIFORM4FPROC, Uniform4f)                                                \
  X(PFNGLUNIFORM1FVPROC, Uniform1fv)                                              \
  X(PFNGLUNIFORM1IVPROC, Uniform1iv)                                              \
  X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)                                  \
  X(PFNGLUNIFORMMATRIX3FVPROC, UniformMatrix3fv)                                  \
  X(PFNGLDRAWARRAYSPROC, DrawArrays)                                              \
  X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers)                                  \
  X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer)                                  \
  X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)                            \
  X(PFNGLRENDERBUFFERSTORAGEMULTISAMPLEPROC, RenderbufferStorageMultisample)      \
  X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)                    \
  X(PFNGLBLITFRAMEBUFFERPROC, BlitFramebuffer)                                    \
  X(PFNGLGETMULTISAMPLEFVPROC, GetMultisamplefv)                                  \
  X(PFNGLMINSAMPLESHADINGPROC, MinSampleShading)

struct GlFunctions {
#define SGCAL_GL_MEMBER(type, name) type name = nullptr;
  SGCAL_GL_FUNCTIONS(SGCAL_GL_MEMBER)
#undef SGCAL_GL_MEMBER

  // Loads every function with `get_proc("gl" + name)`; returns the name of the
  // first one missing, or "" when all were found.
  std::string Load(void* (*get_proc)(const char*));
};

}  // namespace sgcal
