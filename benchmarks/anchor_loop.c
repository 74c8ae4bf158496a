/* The C yardstick of `crackscope bench --table --anchor benchmarks/anchor_loop.c`.
 *
 * One explicit overdamped step of the square bead lattice with every bond breakable,
 * as a careful C programmer would write it: OpenMP over bead columns, one-byte masks
 * of intact bonds, and the threshold test of each stretch and shear bond fused into
 * the update.  That is the work per bead of crackscope's compiled sweep with all bonds
 * breakable (kernels.sweep): the update plus a count of the bonds that cross their
 * threshold.  Nothing breaks here (the count is printed so the compiler keeps it); the
 * loop measures the stepping alone.
 *
 *   cc -O3 -march=native -fopenmp anchor_loop.c -o anchor_loop                 (double)
 *   cc -O3 -march=native -fopenmp -DREAL=float anchor_loop.c -o anchor_loop32  (float)
 *   OMP_NUM_THREADS=1 ./anchor_loop [steps] [L/d] [W/d]
 *
 * prints one line ending in `bead-updates/s=<rate> crossed=<count>` (crackscope.anchor
 * reads the rate).  Lattice: rows 0..n (grips at 0 and n), W/d + 1 bead columns, plus one
 * ghost column on each side; the crack layer between rows m and m + 1 is cut over the
 * first quarter of the strip; beads start on the homogeneous strain eps0.
 */
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>

#ifndef REAL
#define REAL double
#endif

typedef struct {
  int n, columns, m;
  size_t stride;
  REAL *u, *next;
  unsigned char *stretch, *shear; /* 1: the bond above (stretch) / to the left (shear) holds */
} Lattice;

static Lattice lattice(int n, int columns, REAL eps0) {
  Lattice g = {n, columns, n / 2 - 1, (size_t)n + 1, 0, 0, 0, 0};
  size_t beads = (size_t)(columns + 2) * g.stride;
  g.u = malloc(beads * sizeof(REAL));
  g.next = malloc(beads * sizeof(REAL));
  g.stretch = calloc(beads, 1);
  g.shear = calloc(beads, 1);
  if (!g.u || !g.next || !g.stretch || !g.shear) {
    fprintf(stderr, "out of memory for %zu beads\n", beads);
    exit(1);
  }
  int crack_end = (columns - 1) / 4;
  for (int I = 0; I < columns + 2; I++)
    for (int j = 0; j <= n; j++) {
      size_t k = (size_t)I * g.stride + j;
      g.u[k] = g.next[k] = eps0 * j;
      g.stretch[k] = I >= 1 && I <= columns && j < n && !(j == g.m && I <= crack_end);
      g.shear[k] = I >= 2 && I <= columns;
    }
  return g;
}

/* One step, u -> next; returns the bonds at or past their threshold. */
static long step(Lattice *g, REAL rate, REAL threshold) {
  long crossed = 0;
  const size_t s = g->stride;
#pragma omp parallel for schedule(static) reduction(+ : crossed)
  for (int I = 1; I <= g->columns; I++) {
    const REAL *mid = g->u + I * s, *left = mid - s, *right = mid + s;
    const unsigned char *up = g->stretch + I * s, *from_left = g->shear + I * s,
                        *to_right = from_left + s;
    REAL *out = g->next + I * s;
    long here = (up[0] * (mid[1] - mid[0])) >= threshold;
    for (int j = 1; j < g->n; j++) {
      REAL c = mid[j];
      REAL above = up[j] * (mid[j + 1] - c), below = up[j - 1] * (mid[j - 1] - c);
      REAL west = from_left[j] * (left[j] - c), east = to_right[j] * (right[j] - c);
      out[j] = c + rate * (above + below + west + east);
      here += (above >= threshold) | (west >= threshold) | (west <= -threshold);
    }
    crossed += here;
  }
  REAL *t = g->u;
  g->u = g->next;
  g->next = t;
  return crossed;
}

int main(int argc, char **argv) {
  int steps = argc > 1 ? atoi(argv[1]) : 2000;
  int n = argc > 2 ? atoi(argv[2]) : 200;
  int columns = argc > 3 ? atoi(argv[3]) + 1 : 1601;
  if (steps < 1 || n < 4 || columns < 8) {
    fprintf(stderr, "usage: %s [steps >= 1] [L/d >= 4] [W/d >= 7]\n", argv[0]);
    return 2;
  }
  Lattice g = lattice(n, columns, (REAL)0.2);
  long crossed = 0;
  double t0 = omp_get_wtime();
  for (int k = 0; k < steps; k++) crossed += step(&g, (REAL)0.125, (REAL)0.35);
  double wall = omp_get_wtime() - t0;
  printf("%s rows=%d cols=%d steps=%d threads=%d bead-updates/s=%.4g crossed=%ld\n",
         sizeof(REAL) == 8 ? "float64" : "float32", n + 1, columns, steps,
         omp_get_max_threads(), (double)steps * columns * (n + 1) / wall, crossed);
  return 0;
}
