/* gl.h - an off-screen OpenGL 3.3 core context behind one small interface.
 *
 * The plotting code draws through this header only: it never names OSMesa
 * or EGL, and it calls GL through the function table rnd_gl_api() returns.
 * Two backends implement the context (gl_backend.h, one table row each):
 *
 *   "osmesa"  gl_osmesa.c: Mesa's off-screen library (gone from Mesa 25.1);
 *   "egl"     gl_egl.c: EGL surfaceless (EGL_MESA_platform_surfaceless,
 *             falling back to the first device of EGL_EXT_platform_device),
 *             desktop GL through GLVND (-lEGL -lOpenGL, no GLX).
 *
 * Both give the same GL 3.3 core context and draw into framebuffer objects
 * of their own (gl.c), never into a window-system surface, so the drawing
 * code and its pixels do not depend on the backend.  Which backends exist
 * is fixed at build time (make GL=osmesa|egl, default every one whose
 * packages are present: rnd_gl_backends()); which one a context uses is
 * chosen by rnd_gl_new at run time from the environment:
 *
 *   SACCADE_GL unset or ""  the first of osmesa, egl (in that order) that
 *                           creates a context: OSMesa first keeps the
 *                           outputs of builds before the EGL backend;
 *   SACCADE_GL=osmesa|egl   that one, or an error (RND_EINVAL for a name
 *                           that is unknown or not built in; RND_EGL when
 *                           it cannot create a context).
 *   SACCADE_EGL_PLATFORM    "surfaceless" or "device" forces that EGL
 *                           platform (tests use it to run the fallback);
 *                           unset: surfaceless, then device.
 *
 * The pixels are llvmpipe's with either backend: the EGL backend sets
 * LIBGL_ALWAYS_SOFTWARE=1 unless the environment has a value, so a machine
 * with a GPU draws the figures as one without (=0 lets Mesa take the GPU),
 * and the device fallback tries software devices (EGL_MESA_device_software)
 * first.  With one Mesa release the two backends give identical pixels
 * (tests/unit_gl.c, tests/cli_gl.sh).
 *
 * Life: rnd_gl_new -> (rnd_gl_begin[_target], draw with the table,
 * rnd_gl_read)* -> rnd_gl_free.  Make ONE per process and reuse it for
 * every figure: creating it costs milliseconds and llvmpipe compiles
 * shaders on first use.  Contexts of both backends may live in one process;
 * every rnd_gl_begin / rnd_gl_read makes its own current first.
 *
 * Targets: rnd_gl_begin binds the plain target (RGBA8, no depth, one sample
 * a pixel), what the 2-D figures draw into.  rnd_gl_begin_target binds a
 * target with a depth buffer and/or multisampling (rnd_gl_target); each
 * kind of target is its own framebuffer object kept (and grown) inside the
 * context, so 2-D and 3-D figures can alternate in one context.
 *
 * Threads: llvmpipe's rasteriser thread count comes from LP_NUM_THREADS,
 * which rnd_gl_new leaves alone (llvmpipe's default: one thread per online
 * core; figures are drawn after a study's workers are done).  Use the
 * context from one thread.
 *
 * Row order: the target's GL window row y IS canvas row y (rnd_gl_read
 * copies GL row 0 into the canvas's top row).  So drawing code that maps a
 * canvas pixel (x, y), y down from the top, to window coordinates (x, y)
 * without a flip gets a canvas the right way up; glScissor takes the same
 * top-down rows.  (A 3-D projection therefore flips y: clip-space +y must
 * end up at canvas row 0, the top, to get the picture upright.) */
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
    X(PFNGLRENDERBUFFERSTORAGEMULTISAMPLEPROC, RenderbufferStorageMultisample)     \
    X(PFNGLGETRENDERBUFFERPARAMETERIVPROC, GetRenderbufferParameteriv)             \
    X(PFNGLBLITFRAMEBUFFERPROC, BlitFramebuffer)                                   \
    X(PFNGLDEPTHFUNCPROC, DepthFunc)                                               \
    X(PFNGLDEPTHMASKPROC, DepthMask)                                               \
    X(PFNGLCLEARDEPTHPROC, ClearDepth)                                             \
    X(PFNGLCULLFACEPROC, CullFace)                                                 \
    X(PFNGLFRONTFACEPROC, FrontFace)                                               \
    X(PFNGLPOLYGONOFFSETPROC, PolygonOffset)                                       \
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
    X(PFNGLUNIFORM1FPROC, Uniform1f)                                               \
    X(PFNGLUNIFORM2FPROC, Uniform2f)                                               \
    X(PFNGLUNIFORM3FPROC, Uniform3f)                                               \
    X(PFNGLUNIFORM4FPROC, Uniform4f)                                               \
    X(PFNGLUNIFORMMATRIX3FVPROC, UniformMatrix3fv)                                 \
    X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)                                 \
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

/* What a target holds besides its RGBA8 colour; zeroed = the plain target
 * of rnd_gl_begin (today's 2-D figures). */
typedef struct rnd_gl_target {
    int depth_bits; /* 0: no depth buffer; 16 or 24: a depth renderbuffer of
                     * that many bits (GL_DEPTH_COMPONENT16/24), no stencil */
    int samples;    /* 0: one sample a pixel; 2, 4, 8 or 16 (at most
                     * rnd_gl_max_samples): multisampled colour (and depth),
                     * resolved (averaged) into the canvas by rnd_gl_read */
} rnd_gl_target;

/* Create a GL >= 3.3 core context of the backend SACCADE_GL names (see the
 * top) with the plain target (RGBA8, no depth, no stencil, no
 * multisampling) of at least w x h pixels, make it current and store it in
 * *out.  Owner: the caller, who frees it with rnd_gl_free.
 * Errors: RND_EINVAL (w, h < 1, out NULL, SACCADE_GL not a backend of this
 * build), RND_ENOMEM, RND_EGL (no context, GL older than 3.3, a missing
 * entry point), RND_ESIZE (target larger than GL allows); *out stays NULL
 * and, when errmsg is not NULL, a message naming the failed call (and, for
 * SACCADE_GL, the accepted values) is copied into errmsg[0..errlen-1]. */
int rnd_gl_new(int w, int h, rnd_gl **out, char *errmsg, size_t errlen);

/* Check SACCADE_GL without creating a context, so a program can refuse a
 * bad value before it starts work: RND_OK, or RND_EINVAL with the message
 * rnd_gl_new would give in errmsg. */
int rnd_gl_env_check(char *errmsg, size_t errlen);

/* Destroy the context and its targets.  Accepts NULL. */
void rnd_gl_free(rnd_gl *g);

/* Make g current and bind the plain target, at least w x h pixels, as the
 * draw framebuffer, viewport (0, 0, w, h).  The target grows (is
 * reallocated) only when w or h exceeds every size asked for before, so a
 * study of same-sized figures allocates it once.  Contents undefined: clear
 * it.  Errors: RND_EINVAL, RND_ESIZE, RND_EGL (see rnd_gl_errmsg). */
int rnd_gl_begin(rnd_gl *g, int w, int h);

/* rnd_gl_begin with the target t describes (NULL or zeroed: the plain
 * one).  Depth testing itself stays the caller's to enable (glEnable
 * GL_DEPTH_TEST) and the depth buffer's to clear (GL_DEPTH_BUFFER_BIT),
 * like the colour.  Errors as rnd_gl_begin; RND_EINVAL also for depth_bits
 * not 0, 16, 24 and samples not 0, 2, 4, 8, 16; RND_ESIZE for samples above
 * rnd_gl_max_samples. */
int rnd_gl_begin_target(rnd_gl *g, int w, int h, const rnd_gl_target *t);

/* Wait for drawing to finish and copy the w x h area of the last
 * rnd_gl_begin[_target] into c, which must already be w x h
 * (rnd_canvas_alloc); GL row y goes to canvas row y.  A multisampled target
 * is resolved first (glBlitFramebuffer into the plain target, which grows
 * to w x h if needed: each pixel the mean of its samples).  The target of
 * the last begin stays bound (also after an error).  The pixels come
 * through a buffer of g's of at most 1 MiB (or one row), kept for the next
 * read.  Errors: RND_EINVAL (size mismatch), RND_EGL, RND_ESIZE,
 * RND_ENOMEM (that buffer). */
int rnd_gl_read(rnd_gl *g, rnd_canvas *c);

/* rnd_gl_read of the area x..x+w-1, rows y..y+h-1 only (canvas = GL
 * rows, as above) into the same place of c; the rest of c is not touched.
 * Resolving and reading cost in proportion to the area (llvmpipe's resolve
 * is a draw over it), so a figure that knows where it drew reads only
 * that.  w or h 0 reads nothing.  Errors: RND_EINVAL (c not the size of
 * the last begin, the area not inside it), RND_EGL, RND_ESIZE, RND_ENOMEM. */
int rnd_gl_read_area(rnd_gl *g, rnd_canvas *c, int x, int y, int w, int h);

/* rnd_gl_read_area of n rectangles {x0, y0, x1, y1} (x0..x1-1, rows
 * y0..y1-1; empty ones read nothing), resolved first all together, then
 * read; the rest of c is not touched.  For a figure that knows where it
 * drew row by row: a resolve costs about 50 us more a rectangle
 * (bench_eye3d), so a few bands that skip what stayed clear beat one
 * box.  Nothing to read (n 0, or only empty rectangles) returns at once.
 * Errors as rnd_gl_read_area, RND_EINVAL for a rectangle not inside the
 * last begin (nothing is read then) or n < 0. */
int rnd_gl_read_rects(rnd_gl *g, rnd_canvas *c, const int (*rects)[4], int n);

/* The function table of g's context; valid while g lives. */
const rnd_glapi *rnd_gl_api(const rnd_gl *g);

/* The last failure in words, naming the call ("" when none); valid until
 * the next call on g. */
const char *rnd_gl_errmsg(const rnd_gl *g);

/* "GL_VERSION / GL_RENDERER" of the context, for logs and PNG metadata. */
const char *rnd_gl_describe(const rnd_gl *g);

/* GL_MAX_SAMPLES of g's context (4 on llvmpipe of Mesa 22.3). */
int rnd_gl_max_samples(const rnd_gl *g);

/* The name of g's backend, "osmesa" or "egl" (static string). */
const char *rnd_gl_backend_of(const rnd_gl *g);

/* The name of the backend of the last context this process created with
 * rnd_gl_new, for PNG metadata and study.json ("osmesa" or "egl", a static
 * string); NULL while the process has created none.  (The choice is made
 * per context, from SACCADE_GL at that moment; a process that renders
 * makes one context, so this is its backend.) */
const char *rnd_gl_backend(void);

/* The backends this build has, in the order SACCADE_GL unset tries them,
 * space-separated: "osmesa egl", "osmesa" or "egl" (static string). */
const char *rnd_gl_backends(void);

#endif
