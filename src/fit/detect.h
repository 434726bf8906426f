/* detect.h - the saccades of a recording (issue 14, item 2).
 *
 * From the file's labels when a label value is given (a saccade is a
 * maximal run of consecutive samples whose label equals it), otherwise by a
 * velocity threshold on the horizontal velocity (the models are horizontal).
 *
 * Velocity.  A Savitzky-Golay differentiator: at each sample, the slope of
 * the least-squares line through the valid samples within +-half_width s
 * (for evenly spaced samples exactly the Savitzky-Golay first-derivative
 * filter of polynomial order 1 or 2, whose coefficients are the same,
 * k / sum k^2).  Chosen over GSL's gsl_filter_gaussian (order 1) because
 * the least-squares form takes the samples as they are: a missing or
 * invalid sample is left out and uneven steps enter with their own times,
 * where the Gaussian filter assumes evenly spaced samples without holes.
 * NAN where fewer than 3 valid samples are in reach.
 *
 * Thresholds (the defaults of fit_det_opts_defaults()):
 *   threshold 30 deg/s: the velocity threshold of the EyeLink parser's
 *     standard ("cognitive") configuration (SR Research, EyeLink 1000 User
 *     Manual, parser configuration; with 8000 deg/s^2 there, not used
 *     here), the tracker GazeBase was recorded with;
 *   min_duration 10 ms: the minimum saccade duration of Nystrom and Holmqvist
 *     (2010), An adaptive algorithm for fixation, saccade, and glissade
 *     detection in eyetracking data, Behav Res Methods 42(1) 188-204;
 *   merge_gap 10 ms: runs above threshold closer than this are one saccade
 *     (a velocity dip inside a saccade or its glissade, which Nystrom and
 *     Holmqvist time at 20-40 ms, is not a new saccade; our choice, with
 *     that paper's minimum duration as the scale);
 *   min_amplitude 0.5 deg: not a published default: below it a pulse-step
 *     fit at 1 kHz and 0.02 deg noise does not determine the pulse;
 *   half_width 4 ms (a 9-sample filter at 1 kHz): shorter than Nystrom and
 *     Holmqvist's 20 ms window, because peak_velocity_data is compared
 *     with the models' peak (measured in tests/unit_fit.c: it lowers a
 *     noise-free 15 deg model saccade's peak by 0.8 %, a 7 deg one's by
 *     about 5 %).
 *
 * Windows.  Each saccade is fitted over the samples from margin_before s
 * before its onset to margin_after s after its end, cut short where the
 * previous saccade ends or the next begins (a window holds one saccade).
 * A window that would reach past the first or last sample of the recording
 * is an error (FIT_EDATA naming the saccade's rows).
 *
 * Direction.  The models move rightward (theta > 0 toward the agonist).
 * A leftward saccade (end position below start) is fitted mirrored,
 * x -> -x (the plant is symmetric about primary position), and reported
 * with direction -1; start is the mirrored start position.
 *
 * Errors (FIT_EDATA, err names file and rows): no saccade found, a labelled
 * saccade of one sample, a window past either end of the recording.
 * Owner: *out is malloc'ed, the caller frees it. */
#ifndef FIT_DETECT_H
#define FIT_DETECT_H

#include "fit/recording.h"

typedef struct fit_det_opts {
    int use_labels;      /* saccades from the label column */
    double label_value;  /* the label of a saccade sample */
    double threshold;    /* deg/s */
    double min_duration; /* s */
    double min_amplitude; /* deg */
    double merge_gap;    /* s */
    double half_width;   /* s, the differentiator's reach each side */
    double margin_before, margin_after; /* s */
} fit_det_opts;

/* The defaults above; margins 20 ms before the onset (the model needs the
 * eye at rest before its pulse) and 80 ms after the end (the glissade and
 * the step's settling, where the pulse width and the step are told apart). */
void fit_det_opts_defaults(fit_det_opts *o);

typedef struct fit_saccade {
    size_t onset, end;   /* sample indices of the saccade, inclusive */
    size_t first, last;  /* sample indices of its window, inclusive */
    int direction;       /* +1 rightward, -1 leftward */
    double start;        /* deg, mirrored: mean valid position from first to onset */
    double amplitude;    /* deg, unsigned: |x(end) - x(onset)| */
    double peak_velocity; /* deg/s, unsigned, from the differentiator, onset..end */
    double duration;     /* s, t(end) - t(onset) */
    size_t nvalid;       /* valid samples in the window */
} fit_saccade;

/* Velocity of x at every sample (deg/s) into v (r->n values). */
void fit_velocity(const fit_recording *r, double half_width, double *v);

/* The saccades of r, in time order, into *out (*n of them). */
int fit_detect(const fit_recording *r, const fit_det_opts *o, fit_saccade **out, size_t *n,
               char *err, size_t errlen);

#endif
