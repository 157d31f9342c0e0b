/* The half car of ridechaos (preloaded law, Table 2 exponents 1.25 / 1.5) at constant speed:
 * the same RK4 with the same per-period road table, stroboscopic samples out. A plain C
 * reference for the benchmark: struct-of-arrays lanes Y[8][W] of a block innermost, vectorised by
 * the compiler (check with gcc -fopt-info-vec or clang -Rpass=loop-vectorize), blocks over the
 * cores with OpenMP. Build: gcc -O3 -march=native -fno-math-errno -fno-trapping-math -fopenmp
 * -shared -fPIC. */
#include <math.h>
#include <stddef.h>

#define W 32
enum { MB, J_, MF, MR, LF, LR, KF1, KR1, NF1, NR1, KF2, KR2, NF2, NR2, CF1, CR1, CF2U, CF2D,
       CR2U, CR2D, G, SF, SR, TF, TR, IMB, IJ, IMF, IMR, UNI };

static inline void sincos_poly(double x, double *s, double *c) {
    double x2 = x * x;
    *s = x * (1.0 + x2 * (-1.0 / 6 + x2 * (1.0 / 120 + x2 * (-1.0 / 5040 + x2 * (1.0 / 362880
         + x2 * (-1.0 / 39916800 + x2 * (1.0 / 6227020800 + x2 * (-1.0 / 1307674368000))))))));
    *c = 1.0 + x2 * (-0.5 + x2 * (1.0 / 24 + x2 * (-1.0 / 720 + x2 * (1.0 / 40320 + x2 * (
         -1.0 / 3628800 + x2 * (1.0 / 479001600 + x2 * (-1.0 / 87178291200
         + x2 * (1.0 / 20922789888000))))))));
}

static inline void acc(const double *p, double y0, double y1, double y2, double y3, double y4,
                       double y5, double y6, double y7, double zf, double zfd, double zr,
                       double zrd, double *ab, double *ath, double *af, double *ar) {
    double s, c;
    sincos_poly(y2, &s, &c);
    double df = y0 - p[LF] * s - y4, dr = y0 + p[LR] * s - y6;
    double ddf = y1 - p[LF] * c * y3 - y5, ddr = y1 + p[LR] * c * y3 - y7;
    double ef = y4 - zf, er = y6 - zr, edf = y5 - zfd, edr = y7 - zrd;
    double uf = p[SF] - df, ur = p[SR] - dr;
    double fsf = -p[KF2] * uf * sqrt(fabs(uf)), fsr = -p[KR2] * ur * sqrt(fabs(ur));
    double tcf = p[TF] - ef, tcr = p[TR] - er;
    double ptf = p[KF1] * tcf * sqrt(sqrt(fabs(tcf))) - p[CF1] * edf;
    double ptr = p[KR1] * tcr * sqrt(sqrt(fabs(tcr))) - p[CR1] * edr;
    /* branch-free selects, so the lane loop has no control flow and vectorises; not fmax:
     * its NaN rules have no vector instruction, and gcc then keeps the whole loop scalar */
    ptf = (ptf > 0.0 ? ptf : 0.0) * (double)(tcf > 0.0);
    ptr = (ptr > 0.0 ? ptr : 0.0) * (double)(tcr > 0.0);
    double cf = p[CF2D] + (p[CF2U] - p[CF2D]) * (double)(ddf > 0.0);
    double cr = p[CR2D] + (p[CR2U] - p[CR2D]) * (double)(ddr > 0.0);
    double ff = fsf + cf * ddf;
    double fr = fsr + cr * ddr;
    *ab = -(ff + fr) * p[IMB] - p[G];
    *ath = c * (p[LF] * ff - p[LR] * fr) * p[IJ];
    *af = (ff + ptf) * p[IMF] - p[G];
    *ar = (fr + ptr) * p[IMR] - p[G];
}

static inline double on_field(long m, long nh) { return (m < 0 || (nh >= 0 && m >= nh)) ? 0.0 : 1.0; }

void strobe(long m_total, const double *y0, const double *v, const double *p, long n_sub,
            const double *frac, const double *zf, const double *sf, const double *zr,
            const double *sr, const long *foff, const long *roff, double ds, long nh,
            const long *n0, long n_rec, double *section) {
    long n_blocks = (m_total + W - 1) / W;
#pragma omp parallel for schedule(dynamic)
    for (long b = 0; b < n_blocks; b++) {
        double Y[8][W], vv[W], dtl[W];
        long first[W], n_last = 0;
        for (int j = 0; j < W; j++) {
            long idx = b * W + j < m_total ? b * W + j : m_total - 1;
            for (int q = 0; q < 8; q++) Y[q][j] = y0[idx * 8 + q];
            vv[j] = v[idx];
            dtl[j] = ds / v[idx];
            first[j] = n0[idx];
            if (n0[idx] + n_rec - 1 > n_last) n_last = n0[idx] + n_rec - 1;
        }
        for (long n = 0; n <= n_last; n++) {
            for (int j = 0; j < W; j++) {
                long idx = b * W + j, m = n - first[j];
                if (idx < m_total && m >= 0 && m < n_rec)
                    for (int q = 0; q < 8; q++) section[(idx * n_rec + m) * 8 + q] = Y[q][j];
            }
            if (n == n_last) break;
            for (long k = 0; k < n_sub; k++) {
                double fa = on_field(n + foff[k], nh), ra = on_field(n + roff[k], nh);
                double fk = frac[k], dsk = fk * ds, slf = fa * sf[k], slr = ra * sr[k];
                double zf1 = fa * zf[k], zr1 = ra * zr[k];
                double zf2 = zf1 + slf * (0.5 * dsk), zr2 = zr1 + slr * (0.5 * dsk);
                double zf4 = zf1 + slf * dsk, zr4 = zr1 + slr * dsk;
#pragma omp simd
                for (int j = 0; j < W; j++) {
                    double h = fk * dtl[j], hh = 0.5 * h, zfd = slf * vv[j], zrd = slr * vv[j];
                    double y0 = Y[0][j], y1 = Y[1][j], y2 = Y[2][j], y3 = Y[3][j];
                    double y4 = Y[4][j], y5 = Y[5][j], y6 = Y[6][j], y7 = Y[7][j];
                    double a1, b1, c1, d1, a2, b2, c2, d2, a3, b3, c3, d3, a4, b4, c4, d4;
                    acc(p, y0, y1, y2, y3, y4, y5, y6, y7, zf1, zfd, zr1, zrd, &a1, &b1, &c1, &d1);
                    double u1 = y1 + hh * a1, u3 = y3 + hh * b1, u5 = y5 + hh * c1, u7 = y7 + hh * d1;
                    acc(p, y0 + hh * y1, u1, y2 + hh * y3, u3, y4 + hh * y5, u5, y6 + hh * y7, u7,
                        zf2, zfd, zr2, zrd, &a2, &b2, &c2, &d2);
                    double w1 = y1 + hh * a2, w3 = y3 + hh * b2, w5 = y5 + hh * c2, w7 = y7 + hh * d2;
                    acc(p, y0 + hh * u1, w1, y2 + hh * u3, w3, y4 + hh * u5, w5, y6 + hh * u7, w7,
                        zf2, zfd, zr2, zrd, &a3, &b3, &c3, &d3);
                    double q1 = y1 + h * a3, q3 = y3 + h * b3, q5 = y5 + h * c3, q7 = y7 + h * d3;
                    acc(p, y0 + h * w1, q1, y2 + h * w3, q3, y4 + h * w5, q5, y6 + h * w7, q7,
                        zf4, zfd, zr4, zrd, &a4, &b4, &c4, &d4);
                    double h6 = h / 6.0;
                    Y[0][j] = y0 + h6 * (y1 + 2.0 * (u1 + w1) + q1);
                    Y[1][j] = y1 + h6 * (a1 + 2.0 * (a2 + a3) + a4);
                    Y[2][j] = y2 + h6 * (y3 + 2.0 * (u3 + w3) + q3);
                    Y[3][j] = y3 + h6 * (b1 + 2.0 * (b2 + b3) + b4);
                    Y[4][j] = y4 + h6 * (y5 + 2.0 * (u5 + w5) + q5);
                    Y[5][j] = y5 + h6 * (c1 + 2.0 * (c2 + c3) + c4);
                    Y[6][j] = y6 + h6 * (y7 + 2.0 * (u7 + w7) + q7);
                    Y[7][j] = y7 + h6 * (d1 + 2.0 * (d2 + d3) + d4);
                }
            }
        }
    }
}
