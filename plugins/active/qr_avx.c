/* pz_eig's QR (qr.h) a second time, for AVX: the Makefile compiles this
 * file with -mavx -O3 where the machine is x86-64, and pz_eig calls it on a
 * CPU with AVX; the same bits as the portable copy, in about 6 % less of a
 * design's time (the paper cantilever's). */
#include "active.h"

#define PZ_QR_EIGENVALUES pz_qr_avx
#define PZ_QR_LINKAGE
#include "qr.h"
