/* The machine's limits for the kernel's two kinds of work, measured rather than looked up:
 * fused multiply-adds (independent chains in the widest vector registers) and square roots
 * (a vectorised loop over an array that stays in L1). Build as halfcar.c. */
#include <math.h>

/* the widest vectors the build targets, and as many independent chains as keep the FMA units
 * busy without spilling: 16 of the 32 zmm registers, 12 of the 16 ymm ones */
#if defined(__AVX512F__)
#define LANES 8
#define CHAINS 16
#else
#define LANES 4
#define CHAINS 12
#endif
typedef double vd __attribute__((vector_size(8 * LANES)));

int fma_lanes(void) { return LANES; }
int fma_chains(void) { return CHAINS; }

/* n rounds of CHAINS independent FMA chains of LANES doubles: 2 * CHAINS * LANES * n flops
 * per thread */
double fma_peak(long n) {
    double total = 0.0;
#pragma omp parallel reduction(+ : total)
    {
        vd acc[CHAINS], a, b;
        for (int i = 0; i < LANES; i++) { a[i] = 0.999999; b[i] = 1e-9; }
        for (int k = 0; k < CHAINS; k++)
            for (int i = 0; i < LANES; i++) acc[k][i] = k + i;
        for (long r = 0; r < n; r++)
            for (int k = 0; k < CHAINS; k++) acc[k] = acc[k] * a + b;
        for (int k = 0; k < CHAINS; k++)
            for (int i = 0; i < LANES; i++) total += acc[k][i];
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
