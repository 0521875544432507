/* The transcendental functions of every FMU binary, from one library on every platform.
 *
 * IEEE 754 fixes +, -, *, /, sqrt, fma and the exact functions (fabs, floor, ldexp, ...),
 * but not sin, exp, expm1, hypot, ...: glibc's and mingw's differ by 1 ulp on some
 * arguments, and on a chaotic gear pair 1 ulp at the first period grows to 1e-4. mk/fmu.mk
 * force-includes this header into the FMU's C files (gcc -include), so that these calls go
 * to musl's implementations (MIT, from Debian's musl source package), compiled by
 * mk/portable_math.mk into build/portable_math/<platform>/libportm.a with every symbol
 * renamed to portm_<name>. SUNDIALS' one such call (pow) is redirected in its archives.
 * The shipped sources/ do not include it: a build from them uses the platform's libm. */
#ifndef PORTABLE_MATH_H
#define PORTABLE_MATH_H

#include <math.h>

double portm_sin(double);
double portm_cos(double);
/* musl's sincos: sin and cos of one argument with one range reduction, bit for bit its sin and cos */
void portm_sincos(double, double *, double *);
double portm_exp(double);
double portm_expm1(double);
double portm_hypot(double, double);
double portm_log(double);
double portm_log2(double);
double portm_sinh(double);
double portm_atan2(double, double);
double portm_pow(double, double);

#define sin portm_sin
#define cos portm_cos
#define exp portm_exp
#define expm1 portm_expm1
#define hypot portm_hypot
#define log portm_log
#define log2 portm_log2
#define sinh portm_sinh
#define atan2 portm_atan2
#define pow portm_pow

#endif
