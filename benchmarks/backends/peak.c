/* The machine's limits for the kernel's two kinds of work, measured rather than looked up:
 * fused multiply-adds (independent chains in the widest vector registers) and square roots
 * (a vectorised loop over an array that stays in L1). Build as halfcar.c. */
#include <math.h>

typedef double v8 __attribute__((vector_size(64)));

/* n rounds of 16 independent FMA chains of 8 doubles: 2 * 16 * 8 * n flops per thread */
double fma_peak(long n) {
    double total = 0.0;
#pragma omp parallel reduction(+ : total)
    {
        v8 acc[16], a, b;
        for (int i = 0; i < 8; i++) { a[i] = 0.999999; b[i] = 1e-9; }
        for (int k = 0; k < 16; k++)
            for (int i = 0; i < 8; i++) acc[k][i] = k + i;
        for (long r = 0; r < n; r++)
            for (int k = 0; k < 16; k++) acc[k] = acc[k] * a + b;
        for (int k = 0; k < 16; k++)
            for (int i = 0; i < 8; i++) total += acc[k][i];
    }
    return total;
}

/* n passes of sqrt over 512 doubles per thread: 512 * n square roots per thread */
double sqrt_peak(long n) {
    double total = 0.0;
#pragma omp parallel reduction(+ : total)
    {
        double x[512], y[512];
        for (int i = 0; i < 512; i++) x[i] = 1.0 + i;
        for (long r = 0; r < n; r++) {
#pragma omp simd
            for (int i = 0; i < 512; i++) y[i] = sqrt(x[i]);
            x[r % 512] += y[(r * 7) % 512] * 1e-300; /* keep the passes from being merged */
        }
        for (int i = 0; i < 512; i++) total += y[i];
    }
    return total;
}
