/* bands.h - where a figure drew, row band by row band: xr[2 k] and
 * xr[2 k + 1] the least and greatest x of band k (rows k band ..
 * (k + 1) band - 1), empty while xr[2 k] > xr[2 k + 1] (start every band
 * at +HUGE_VAL, -HUGE_VAL).  A figure folds the box of each thing it
 * draws into the bands, then resolves and reads back only those spans
 * (gl.h rnd_gl_read_rects): with multisampling the resolve costs in
 * proportion to the pixels, and a 3-D figure leaves half of its bounding
 * box white. */
#ifndef RND_BANDS_H
#define RND_BANDS_H

#include <math.h>

/* Fold the box x0..x1, y0..y1 (pixels, continuous), grown by margin on
 * every side, into the nb bands of band rows each.  NaN folds nothing. */
static inline void rnd_bands_fold(double *xr, int nb, int band, double margin, double x0, double y0, double x1,
                                  double y1)
{
    if (!(x0 <= x1) || !(y0 <= y1))
        return;
    double k0 = floor((y0 - margin) / band), k1 = floor((y1 + margin) / band);
    if (k1 < 0 || k0 >= nb)
        return;
    int a = k0 < 0 ? 0 : (int)k0, b = k1 >= nb ? nb - 1 : (int)k1;
    for (int k = a; k <= b; k++) {
        if (x0 - margin < xr[2 * k])
            xr[2 * k] = x0 - margin;
        if (x1 + margin > xr[2 * k + 1])
            xr[2 * k + 1] = x1 + margin;
    }
}

#endif
