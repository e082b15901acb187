// The OpenGL 1.x functions that VTK 9.1's OpenGL libraries (and libgl2ps, which
// VTK's GL2PS export loads) call directly rather than through GLEW's pointers:
// the undefined gl* symbols of libvtkRenderingOpenGL2, RenderingContextOpenGL2,
// RenderingVolumeOpenGL2, RenderingGL2PSOpenGL2 and libgl2ps on Debian 12
// (`readelf --dyn-syms`). libShapeSimRendering defines a forwarder for each
// (vtkShapeSimGLCompatibility.cxx), so these calls reach libOSMesa, which is
// loaded only when an OSMesa window makes its context, while an OSMesa context
// is current, and glvnd's libOpenGL otherwise. Internal, not installed.
//
// SHAPESIM_GL_ENTRY_POINTS(X) calls X(return type, name, (parameters), (arguments)).
#ifndef vtkShapeSimGLEntryPoints_h
#define vtkShapeSimGLEntryPoints_h

// clang-format off
#define SHAPESIM_GL_ENTRY_POINTS(X) \
  X(void, glBegin, (GLenum mode), (mode)) \
  X(void, glBindTexture, (GLenum target, GLuint texture), (target, texture)) \
  X(void, glClear, (GLbitfield mask), (mask)) \
  X(void, glClearColor, (GLclampf red, GLclampf green, GLclampf blue, GLclampf alpha), (red, green, blue, alpha)) \
  X(void, glClearDepth, (GLclampd depth), (depth)) \
  X(void, glClearStencil, (GLint s), (s)) \
  X(void, glColorMask, (GLboolean red, GLboolean green, GLboolean blue, GLboolean alpha), (red, green, blue, alpha)) \
  X(void, glCopyTexImage2D, (GLenum target, GLint level, GLenum internalFormat, GLint x, GLint y, GLsizei width, GLsizei height, GLint border), (target, level, internalFormat, x, y, width, height, border)) \
  X(void, glCullFace, (GLenum mode), (mode)) \
  X(void, glDeleteTextures, (GLsizei n, const GLuint *textures), (n, textures)) \
  X(void, glDepthFunc, (GLenum func), (func)) \
  X(void, glDepthMask, (GLboolean flag), (flag)) \
  X(void, glDisable, (GLenum cap), (cap)) \
  X(void, glDrawArrays, (GLenum mode, GLint first, GLsizei count), (mode, first, count)) \
  X(void, glDrawElements, (GLenum mode, GLsizei count, GLenum type, const void *indices), (mode, count, type, indices)) \
  X(void, glEnable, (GLenum cap), (cap)) \
  X(void, glEnd, (void), ()) \
  X(void, glFeedbackBuffer, (GLsizei size, GLenum type, GLfloat *buffer), (size, type, buffer)) \
  X(void, glFinish, (void), ()) \
  X(void, glFlush, (void), ()) \
  X(void, glGenTextures, (GLsizei n, GLuint *textures), (n, textures)) \
  X(void, glGetBooleanv, (GLenum pname, GLboolean *params), (pname, params)) \
  X(void, glGetDoublev, (GLenum pname, GLdouble *params), (pname, params)) \
  X(GLenum, glGetError, (void), ()) \
  X(void, glGetFloatv, (GLenum pname, GLfloat *params), (pname, params)) \
  X(void, glGetIntegerv, (GLenum pname, GLint *params), (pname, params)) \
  X(const GLubyte *, glGetString, (GLenum name), (name)) \
  X(void, glGetTexImage, (GLenum target, GLint level, GLenum format, GLenum type, void *pixels), (target, level, format, type, pixels)) \
  X(void, glGetTexLevelParameteriv, (GLenum target, GLint level, GLenum pname, GLint *params), (target, level, pname, params)) \
  X(GLboolean, glIsEnabled, (GLenum cap), (cap)) \
  X(void, glLineWidth, (GLfloat width), (width)) \
  X(void, glPassThrough, (GLfloat token), (token)) \
  X(void, glPixelStorei, (GLenum pname, GLint param), (pname, param)) \
  X(void, glPointSize, (GLfloat size), (size)) \
  X(void, glReadBuffer, (GLenum mode), (mode)) \
  X(void, glReadPixels, (GLint x, GLint y, GLsizei width, GLsizei height, GLenum format, GLenum type, void *pixels), (x, y, width, height, format, type, pixels)) \
  X(GLint, glRenderMode, (GLenum mode), (mode)) \
  X(void, glScissor, (GLint x, GLint y, GLsizei width, GLsizei height), (x, y, width, height)) \
  X(void, glTexEnvi, (GLenum target, GLenum pname, GLint param), (target, pname, param)) \
  X(void, glTexImage1D, (GLenum target, GLint level, GLint internalformat, GLsizei width, GLint border, GLenum format, GLenum type, const void *pixels), (target, level, internalformat, width, border, format, type, pixels)) \
  X(void, glTexImage2D, (GLenum target, GLint level, GLint internalformat, GLsizei width, GLsizei height, GLint border, GLenum format, GLenum type, const void *pixels), (target, level, internalformat, width, height, border, format, type, pixels)) \
  X(void, glTexParameterf, (GLenum target, GLenum pname, GLfloat param), (target, pname, param)) \
  X(void, glTexParameterfv, (GLenum target, GLenum pname, const GLfloat *params), (target, pname, params)) \
  X(void, glTexParameteri, (GLenum target, GLenum pname, GLint param), (target, pname, param)) \
  X(void, glVertex3f, (GLfloat x, GLfloat y, GLfloat z), (x, y, z)) \
  X(void, glViewport, (GLint x, GLint y, GLsizei width, GLsizei height), (x, y, width, height))
// clang-format on

#endif
