/* eye3d.h - figure 2.1 in 3-D: the globe with the medial and lateral rectus.
 *
 * A GL 3.3 rendering (depth test, multisampling: gl.h rnd_gl_begin_target)
 * of a right eye: a lit (Blinn-Phong) sphere whose sclera, iris and pupil
 * show its rotation; the lateral and medial rectus as bands from their
 * origin on the annulus of Zinn, behind the globe at the orbit's apex, to
 * their insertions on the sclera, running straight to the point where they
 * meet the globe and then along the horizontal great circle over it to the
 * insertion (the point where a muscle leaves the globe is fixed in the
 * orbit, so it moves over the sclera as the eye turns, and the wrapped arc
 * lengthens or shortens); the axes of rotation x (the line of sight at
 * primary position), y (horizontal) and z (vertical) fixed in the head,
 * drawn through the globe's centre and labelled; the muscles labelled
 * "lateral rectus" and "medial rectus"; optionally a colour bar.  Rotation
 * theta is about z, horizontal, as in the model: theta > 0 turns the eye
 * toward the agonist (muscle 1), which in.agonist names.
 *
 * Frame: x forward, y to the subject's left (nasal for this right eye:
 * the medial rectus's side), z up; centimetres; the globe's centre at the
 * origin.
 *
 * What is to scale (from the plant's numbers, in cm): the globe radius r;
 * each muscle's path, origin to insertion, whose length at primary position
 * is ltmp (model-spec section 6: lmp + lt(Ft0)) and at theta is
 * ltmp -+ r theta (agonist shorter), exactly the model's ltm1, ltm2
 * (ltmp -+ theta / G); along it the contractile part (the belly, in the
 * muscle's colour) runs from the origin over lm1 (lm2) and the tendon (pale)
 * the rest, lt = ltm - lm: so the belly visibly shortens and lengthens with
 * the run's lm.  Where the origins are is solved from ltmp: on a ring of
 * radius 0.35 cm (the annulus) centred on the -x axis at the distance that
 * makes the path ltmp long.
 * What is schematic: the insertions, 55 deg from the front pole in the
 * horizontal plane (anatomically 5.5-7 mm behind the limbus); a band width
 * of 0.9 cm at the globe narrowing to 0.3 cm at the origin, 0.3 cm thick
 * (belly) and 0.07 cm (tendon); the origin ring on the axis (the real
 * annulus sits medially, the orbit axis 23 deg off the line of sight); the
 * iris (radius 0.6 cm) and pupil (0.2 cm) painted on the sphere, on the
 * default globe (r 1.24 cm; in proportion on another: 28.9 and 9.3 deg
 * from the front pole, so a globe of 0.5 cm shows them too), no cornea; the muscles always lie in the horizontal plane (no pulleys); the
 * axes' lengths.  The perspective camera is framed to fit the scene, the
 * same for every theta (animation frames do not jump).
 *
 * Life: rnd_eye3d_new (on a GL context: one per process) ->
 * (rnd_eye3d_defaults, set fields, rnd_eye3d_render)* -> rnd_eye3d_free. */
#ifndef RND_EYE3D_H
#define RND_EYE3D_H

#include <stddef.h>

#include "canvas.h"
#include "gl.h"
#include "plot.h" /* rnd_color, rnd_colormap */

#define RND_EYE3D_THETA_MAX 50.0 /* deg: |theta| above it is refused */

enum { RND_EYE3D_LATERAL = 0, RND_EYE3D_MEDIAL = 1 };

/* How the muscle bellies are coloured. */
typedef enum rnd_eye3d_coloring {
    RND_EYE3D_COLOR_FIXED = 0, /* color1, color2 */
    RND_EYE3D_COLOR_SCALAR = 1 /* value1, value2 through cmap over vmin..vmax, with a colour bar */
} rnd_eye3d_coloring;

typedef struct rnd_eye3d_in {
    int w, h;                /* pixels, 64 .. the GL limit (defaults 1280 x 960) */
    double theta;            /* deg, eye position, |theta| <= 50 (default 0) */
    double cam_az, cam_el;   /* deg: camera direction from the globe's centre,
                              * azimuth from +x toward +y, elevation above the
                              * x-y plane (defaults -50, 28: front, lateral side,
                              * above); |cam_el| <= 90 */
    int agonist;             /* muscle 1: RND_EYE3D_LATERAL (default) or MEDIAL */
    double r;                /* globe radius, cm (default 1.24, Table 4.1) */
    double ltmp;             /* muscle-tendon path at primary position, cm
                              * (default 4.4387 = lmp 4.0 + lt(Ft0 = 20 gt)) */
    double lm1, lm2;         /* contractile lengths at this moment, cm; NaN
                              * (the default): the tendon keeps its primary
                              * length ltmp - lmp and the belly takes the rest */
    double lmp;              /* primary muscle length, cm, for the NaN lm (4.0) */
    rnd_eye3d_coloring coloring; /* default FIXED */
    rnd_color color1, color2;    /* FIXED: bellies of muscle 1, 2 (default a muscle red, both) */
    double value1, value2;       /* SCALAR: e.g. activation a1, a2, or tendon force (gt) */
    double vmin, vmax;           /* SCALAR: the colour bar's range (defaults 0, 1) */
    const char *cbar_label;      /* SCALAR: the colour bar's label ("activation"), UTF-8 */
    rnd_color (*cmap)(double t); /* SCALAR: t in 0..1 to a colour; NULL: rnd_colormap (viridis) */
    const char *title;           /* bold, top centre; NULL or "": none (default) */
    const char *note;            /* top left, e.g. "t = 24 ms   θ = 7.3°"; NULL: none */
    int labels;                  /* 1: axis and muscle labels (default); 0: none */
    int samples;                 /* multisampling: 4 (default), 2, 8, or 0 for none */
    int depth_test;              /* 1 (default); 0 only to show what it does (tests) */
    int draw_all;                /* 0 (default): leave out work that cannot change a
                                  * pixel: the dynamic triangles the globe hides whole,
                                  * and the iris's shading on the globe's triangles far
                                  * from the iris; 1: draw and shade everything, more
                                  * slowly, the same pixels (tests compare the two)
                                  * but where llvmpipe leaks a sample of a hidden
                                  * sliver through the globe (seen once in 300 random
                                  * views, eye3d_gl.c e3_cull_hidden), which 0 does
                                  * not draw.  Without the depth test everything is
                                  * drawn. */
} rnd_eye3d_in;

/* Fill in every default above. */
void rnd_eye3d_defaults(rnd_eye3d_in *in);

typedef struct rnd_eye3d rnd_eye3d;

/* A renderer on gl (borrowed: it must outlive the renderer): shaders, the
 * sphere mesh, buffers and a pen for the labels (schematic.h).  Owner: the
 * caller; rnd_eye3d_free.  Errors: RND_EINVAL, RND_ENOMEM, RND_EFONT,
 * RND_EGL, with the failed call in errmsg when errmsg is not NULL. */
int rnd_eye3d_new(rnd_gl *gl, rnd_eye3d **out, char *errmsg, size_t errlen);

/* Accepts NULL. */
void rnd_eye3d_free(rnd_eye3d *e);

/* Render figure 2.1 as in describes into out (allocated or resized with
 * rnd_canvas_alloc: zeroed, or from rnd_canvas_alloc).  Errors, with
 * rnd_eye3d_errmsg naming the field and the accepted range:
 *   RND_EINVAL  |theta| > 50 deg, w or h < 64, |cam_el| > 90, r outside
 *               0.5..3 cm, ltmp that no origin between 1.05 r and 20 r
 *               behind the globe gives (the message says the range for
 *               this r: 2.41..25.6 cm for 1.24), lm1/lm2 not in
 *               (0, ltm] for this theta, samples not 0/2/4/8, vmax <= vmin,
 *               a non-finite number, agonist not LATERAL/MEDIAL;
 *   RND_ESIZE   w or h over the GL limit (GL_MAX_RENDERBUFFER_SIZE), or
 *               samples over GL_MAX_SAMPLES: refused before out is touched;
 *   RND_ENOMEM, RND_EFONT, RND_EGL. */
int rnd_eye3d_render(rnd_eye3d *e, const rnd_eye3d_in *in, rnd_canvas *out);

const char *rnd_eye3d_errmsg(const rnd_eye3d *e);

/* Geometry of the last successful render, for tests and for placing
 * annotations (pixels: x right, y down, continuous). */
typedef struct rnd_eye3d_info {
    double globe_px[2]; /* the globe's centre on the canvas */
    double globe_rpx;   /* its silhouette radius (approximately: perspective) */
    double pupil_px[2]; /* the pupil's centre (front pole of the eye) */
    double path_len[2]; /* muscle 1, 2: origin to insertion, cm (= ltm1, ltm2) */
    double arc_len[2];  /* the part wrapped over the globe, cm */
    double belly_len[2]; /* lm1, lm2 as drawn, cm */
    double origin_dist; /* distance of the origin ring behind the centre, cm */
    double label_box[2][4]; /* "lateral rectus", "medial rectus" (x0, y0, x1, y1) */
    int tris_hidden;        /* dynamic triangles left out as hidden (draw_all 0) */
    int tris_iris;          /* globe triangles shaded with the iris (all of them
                             * with draw_all 1) of tris_globe */
    int tris_globe;
    int read_rects;         /* rectangles resolved and read back */
    long read_px;           /* their pixels (the rest of the canvas is white) */
} rnd_eye3d_info;

int rnd_eye3d_info_get(const rnd_eye3d *e, rnd_eye3d_info *out);

/* Project a point of the head frame (cm) with the last render's camera:
 * pixel coordinates, RND_EINVAL when nothing was rendered or the point is
 * behind the camera. */
int rnd_eye3d_project(const rnd_eye3d *e, const double xyz[3], double *px, double *py);

#endif
