/* csv.h - the rows of sensitivity.csv (issue 13), tidy: one row per model x
 * metric x parameter (x parameter pair for S2), readable by pandas and R
 * without cleaning.
 *
 * Columns, exactly:
 *   Sobol:  model,metric,param,param2,S1,S1_lo,S1_hi,ST,ST_lo,ST_hi,S2,S2_lo,S2_hi
 *   Morris: model,metric,param,mu,mu_star,mu_star_lo,mu_star_hi,sigma
 *
 * Sobol rows for one model and metric: first the D parameters in their
 * order (param2, S2, S2_lo, S2_hi empty), then with second order the pairs
 * j < k in the order (0,1), (0,2), .., (1,2), .. (param, param2 the two
 * names; S1 .. ST_hi empty).  Morris: the D parameters in their order.
 *
 * Byte-stable formatting: a number is printf "%.6g" of the double (the C
 * library's correctly rounded conversion, so the same double gives the same
 * bytes everywhere glibc runs), -0 written as 0, NaN (no value: no
 * interval asked for, or a field that does not apply) as the empty field,
 * infinities as inf and -inf.  A text field is written as it is unless it
 * holds a comma, a double quote, CR, LF or a leading or trailing space;
 * then it is quoted with quotes doubled (RFC 4180).  Lines end with "\n".
 *
 * Each function returns 0, or -1 when a write failed (ferror(f)); it writes
 * to f only and leaves where f goes to the caller (ut_write_file puts the
 * whole table into place at once). */
#ifndef SENS_CSV_H
#define SENS_CSV_H

#include <stdio.h>

#include "sens/morris.h"
#include "sens/sobol.h"

int sens_csv_sobol_header(FILE *f);
/* names[0..r->D-1]: the parameters, as the study names them. */
int sens_csv_sobol_rows(FILE *f, const char *model, const char *metric,
                        const char *const *names, const sens_sobol_result *r);

int sens_csv_morris_header(FILE *f);
int sens_csv_morris_rows(FILE *f, const char *model, const char *metric,
                         const char *const *names, const sens_morris_result *r);

#endif
