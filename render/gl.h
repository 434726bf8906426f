/* gl.h - an off-screen OpenGL 3.3 core context behind one small interface.
 *
 * The plotting code draws through this header only: it never names OSMesa
 * (or EGL), and it calls GL through the function table rnd_gl_api() returns,
 * so a second backend (EGL surfaceless, once Mesa drops OSMesa in 25.1) is
 * one more .c file that implements the rnd_gl_ functions below and fills
 * the table from its own get-proc-address (eglGetProcAddress), linked
 * instead of gl_osmesa.c.  Today's backend: gl_osmesa.c.
 *
 * Life: rnd_gl_new -> (rnd_gl_begin, draw with the table, rnd_gl_read)* ->
 * rnd_gl_free.  Make ONE per process and reuse it for every figure: creating
 * it costs milliseconds and llvmpipe compiles shaders on first use.
 *
 * Threads: llvmpipe's rasteriser thread count comes from LP_NUM_THREADS.
 * rnd_gl_new sets it to 1 unless the environment already has a value (the
 * user's value wins), because the study's worker processes already occupy
 * every core.  Use the context from one thread.
 *
 * Row order: the target's GL window row y IS canvas row y (rnd_gl_read
 * copies GL row 0 into the canvas's top row).  So drawing code that maps a
 * canvas pixel (x, y), y down from the top, to window coordinates (x, y)
 * without a flip gets a canvas the right way up; glScissor takes the same
 * top-down rows. */
#ifndef RND_GL_H
#define RND_GL_H

#include <GL/glcorearb.h>

#include "canvas.h"

/* The GL entry points the renderer uses: X(type, name) for glName. */
#define RND_GL_FUNCS(X)                                                            \
    X(PFNGLGETERRORPROC, GetError)                                                 \
    X(PFNGLGETSTRINGPROC, GetString)                                               \
    X(PFNGLGETINTEGERVPROC, GetIntegerv)                                           \
    X(PFNGLFINISHPROC, Finish)                                                     \
    X(PFNGLCLEARPROC, Clear)                                                       \
    X(PFNGLCLEARCOLORPROC, ClearColor)                                             \
    X(PFNGLVIEWPORTPROC, Viewport)                                                 \
    X(PFNGLSCISSORPROC, Scissor)                                                   \
    X(PFNGLENABLEPROC, Enable)                                                     \
    X(PFNGLDISABLEPROC, Disable)                                                   \
    X(PFNGLBLENDFUNCPROC, BlendFunc)                                               \
    X(PFNGLPIXELSTOREIPROC, PixelStorei)                                           \
    X(PFNGLREADPIXELSPROC, ReadPixels)                                             \
    X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                                   \
    X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)                             \
    X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                                   \
    X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)                     \
    X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)                   \
    X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers)                                 \
    X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)                           \
    X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer)                                 \
    X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage)                           \
    X(PFNGLCREATESHADERPROC, CreateShader)                                         \
    X(PFNGLDELETESHADERPROC, DeleteShader)                                         \
    X(PFNGLSHADERSOURCEPROC, ShaderSource)                                         \
    X(PFNGLCOMPILESHADERPROC, CompileShader)                                       \
    X(PFNGLGETSHADERIVPROC, GetShaderiv)                                           \
    X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                                 \
    X(PFNGLCREATEPROGRAMPROC, CreateProgram)                                       \
    X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                                       \
    X(PFNGLATTACHSHADERPROC, AttachShader)                                         \
    X(PFNGLBINDATTRIBLOCATIONPROC, BindAttribLocation)                             \
    X(PFNGLLINKPROGRAMPROC, LinkProgram)                                           \
    X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                                         \
    X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                               \
    X(PFNGLUSEPROGRAMPROC, UseProgram)                                             \
    X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                             \
    X(PFNGLUNIFORM1IPROC, Uniform1i)                                               \
    X(PFNGLUNIFORM2FPROC, Uniform2f)                                               \
    X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                                   \
    X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                             \
    X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                                   \
    X(PFNGLGENBUFFERSPROC, GenBuffers)                                             \
    X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                                       \
    X(PFNGLBINDBUFFERPROC, BindBuffer)                                             \
    X(PFNGLBUFFERDATAPROC, BufferData)                                             \
    X(PFNGLBUFFERSUBDATAPROC, BufferSubData)                                       \
    X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                           \
    X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)                   \
    X(PFNGLDRAWARRAYSPROC, DrawArrays)                                             \
    X(PFNGLDRAWELEMENTSPROC, DrawElements)                                         \
    X(PFNGLGENTEXTURESPROC, GenTextures)                                           \
    X(PFNGLDELETETEXTURESPROC, DeleteTextures)                                     \
    X(PFNGLBINDTEXTUREPROC, BindTexture)                                           \
    X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                                       \
    X(PFNGLTEXIMAGE2DPROC, TexImage2D)                                             \
    X(PFNGLTEXSUBIMAGE2DPROC, TexSubImage2D)                                       \
    X(PFNGLTEXPARAMETERIPROC, TexParameteri)

/* api->Clear(...) calls glClear of the current context. */
typedef struct rnd_glapi {
#define RND_GL_MEMBER_(type, name) type name;
    RND_GL_FUNCS(RND_GL_MEMBER_)
#undef RND_GL_MEMBER_
} rnd_glapi;

typedef struct rnd_gl rnd_gl;

/* Create a GL >= 3.3 core context with a colour target (RGBA8, no depth,
 * no stencil, no multisampling) of at least w x h pixels, make it current
 * and store it in *out.  Owner: the caller, who frees it with rnd_gl_free.
 * Errors: RND_EINVAL (w, h < 1, out NULL), RND_ENOMEM, RND_EGL (no context,
 * GL older than 3.3, a missing entry point; *out stays NULL and, when
 * errmsg is not NULL, a message naming the failed call is copied into
 * errmsg[0..errlen-1]), RND_ESIZE (target larger than GL allows). */
int rnd_gl_new(int w, int h, rnd_gl **out, char *errmsg, size_t errlen);

/* Destroy the context and its target.  Accepts NULL. */
void rnd_gl_free(rnd_gl *g);

/* Make g current and bind a colour target of at least w x h pixels as the
 * draw framebuffer, viewport (0, 0, w, h).  The target grows (is
 * reallocated) only when w or h exceeds every size asked for before, so a
 * study of same-sized figures allocates it once.  Contents undefined: clear
 * it.  Errors: RND_EINVAL, RND_ESIZE, RND_EGL (see rnd_gl_errmsg). */
int rnd_gl_begin(rnd_gl *g, int w, int h);

/* Wait for drawing to finish and copy the w x h area of the last
 * rnd_gl_begin into c, which must already be w x h (rnd_canvas_alloc); GL
 * row y goes to canvas row y.  Errors: RND_EINVAL (size mismatch), RND_EGL. */
int rnd_gl_read(rnd_gl *g, rnd_canvas *c);

/* The function table of g's context; valid while g lives. */
const rnd_glapi *rnd_gl_api(const rnd_gl *g);

/* The last failure in words, naming the call ("" when none); valid until
 * the next call on g. */
const char *rnd_gl_errmsg(const rnd_gl *g);

/* "GL_VERSION / GL_RENDERER" of the context, for logs and PNG metadata. */
const char *rnd_gl_describe(const rnd_gl *g);

#endif
