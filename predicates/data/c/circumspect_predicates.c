/* circumspect_predicates.c: a small C implementation of the four predicates,
 * exact for every finite double, written for the conformance gate.
 *
 * Each predicate first evaluates its determinant in doubles with Shewchuk's
 * stage-A error bound, trusted only while no operation can underflow or
 * overflow (every nonzero |coordinate| within [2**-100, 2**100]: then every
 * nonzero intermediate of a degree-5 determinant lies between 2**-760 and
 * 2**520).  Anything the filter cannot decide is evaluated exactly: each double
 * becomes an integer mantissa shifted to a common exponent, and the
 * difference-form determinant is computed on those integers (a positive power
 * of two times the true one, so of the same sign).
 *
 * Calling convention (predicates.c's):
 *   double orient2d(const double *pa, const double *pb, const double *pc);
 *   double incircle(const double *pa, const double *pb, const double *pc, const double *pd);
 *   double orient3d(const double *pa, const double *pb, const double *pc, const double *pd);
 *   double insphere(const double *pa, const double *pb, const double *pc, const double *pd,
 *                   const double *pe);
 * The result's sign is the answer (Shewchuk's conventions); its magnitude is
 * the float determinant when the filter decided, 1 otherwise.
 *
 * Built with -DCIRCUMSPECT_MAIN it is also a program speaking the gate's exec:
 * line protocol: each input line is "NAME X1 X2 ..." (C99 hex floats), each
 * output line the answer in C99 hex.
 *
 * Deliberately broken variants for the gate's own tests (never use them):
 *   -DNO_UNDERFLOW_GUARD  trust the filter at every magnitude
 *   -DFLOAT32             float determinant in single precision, no exact stage
 *   -DCRASH_ON_SUBNORMAL  abort() on a subnormal coordinate
 *   -DHANG_ON_SUBNORMAL   never return on a subnormal coordinate
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#if defined(_WIN32)
#define EXPORT __declspec(dllexport)
#else
#define EXPORT __attribute__((visibility("default")))
#endif

/* ---------------------------------------------------------------- big integers
 * Sign-magnitude, 32-bit limbs, least significant first.  The largest value is
 * an insphere determinant: five factors of at most 2100 bits plus a few bits of
 * carries, below 10560 bits = 330 limbs. */
#define LIMBS 336

typedef struct {
    int n;          /* limbs in use; 0 means zero */
    int neg;        /* 1 if negative */
    uint32_t d[LIMBS];
} big;

static int mag_cmp(const big *a, const big *b) {
    if (a->n != b->n) return a->n < b->n ? -1 : 1;
    for (int i = a->n - 1; i >= 0; i--)
        if (a->d[i] != b->d[i]) return a->d[i] < b->d[i] ? -1 : 1;
    return 0;
}

static void trim(big *r) {
    while (r->n > 0 && r->d[r->n - 1] == 0) r->n--;
    if (r->n == 0) r->neg = 0;
}

/* r = |a| + |b| (r may alias neither) */
static void mag_add(big *r, const big *a, const big *b) {
    const big *lo = a->n < b->n ? a : b, *hi = a->n < b->n ? b : a;
    uint64_t carry = 0;
    int i = 0;
    for (; i < lo->n; i++) { carry += (uint64_t)a->d[i] + b->d[i]; r->d[i] = (uint32_t)carry; carry >>= 32; }
    for (; i < hi->n; i++) { carry += hi->d[i]; r->d[i] = (uint32_t)carry; carry >>= 32; }
    r->n = hi->n;
    if (carry) r->d[r->n++] = (uint32_t)carry;
}

/* r = |a| - |b|, requires |a| >= |b| */
static void mag_sub(big *r, const big *a, const big *b) {
    int64_t borrow = 0;
    for (int i = 0; i < a->n; i++) {
        int64_t t = (int64_t)a->d[i] - (i < b->n ? b->d[i] : 0) - borrow;
        borrow = t < 0;
        r->d[i] = (uint32_t)(t + (borrow ? ((int64_t)1 << 32) : 0));
    }
    r->n = a->n;
    trim(r);
}

/* r = a + s * b with s = +1 or -1 (r may alias neither) */
static void big_addsub(big *r, const big *a, const big *b, int s) {
    int bneg = b->n ? (b->neg ^ (s < 0)) : 0;
    if (a->neg == bneg) { mag_add(r, a, b); r->neg = a->neg; trim(r); return; }
    if (mag_cmp(a, b) >= 0) { mag_sub(r, a, b); r->neg = r->n ? a->neg : 0; }
    else { mag_sub(r, b, a); r->neg = r->n ? bneg : 0; }
}

/* r = a * b (r may alias neither) */
static void big_mul(big *r, const big *a, const big *b) {
    if (!a->n || !b->n) { r->n = 0; r->neg = 0; return; }
    memset(r->d, 0, sizeof(uint32_t) * (size_t)(a->n + b->n));
    for (int i = 0; i < a->n; i++) {
        uint64_t carry = 0;
        for (int j = 0; j < b->n; j++) {
            carry += (uint64_t)a->d[i] * b->d[j] + r->d[i + j];
            r->d[i + j] = (uint32_t)carry;
            carry >>= 32;
        }
        r->d[i + b->n] = (uint32_t)carry;
    }
    r->n = a->n + b->n;
    r->neg = a->neg ^ b->neg;
    trim(r);
}

/* The coordinates of one call as integers: x = X * 2**emin exactly. */
static void to_integers(const double *x, int count, big *out) {
    int emin = INT32_MAX;
    for (int i = 0; i < count; i++) {
        if (x[i] != 0.0) {
            int e;
            frexp(x[i], &e);
            /* mantissa * 2**(e - 53) for normals; subnormals have fewer bits but the same grid */
            int low = e - 53 < -1074 ? -1074 : e - 53;
            if (low < emin) emin = low;
        }
    }
    for (int i = 0; i < count; i++) {
        big *r = &out[i];
        r->n = 0; r->neg = 0;
        if (x[i] == 0.0) continue;
        int e;
        double f = frexp(fabs(x[i]), &e);
        int low = e - 53 < -1074 ? -1074 : e - 53;
        uint64_t m = (uint64_t)ldexp(f, e - low);       /* exact: at most 53 bits */
        int shift = low - emin;
        int limb = shift / 32, bit = shift % 32;
        memset(r->d, 0, sizeof(uint32_t) * (size_t)(limb + 4));
        r->d[limb] = (uint32_t)(m << bit);
        r->d[limb + 1] = (uint32_t)((m << bit) >> 32);
        r->d[limb + 2] = bit ? (uint32_t)(m >> (64 - bit)) : 0;    /* bits shifted past 64 */
        r->n = limb + 3;
        r->neg = x[i] < 0;
        trim(r);
    }
}

static int big_sign(const big *a) { return a->n == 0 ? 0 : (a->neg ? -1 : 1); }

/* d = x - y for coordinates i and j of v */
#define DIFF(dst, i, j) big_addsub(&(dst), &v[i], &v[j], -1)

static int orient2d_exact(const double *x) {
    big v[6], acx, acy, bcx, bcy, l, r, det;
    to_integers(x, 6, v);
    DIFF(acx, 0, 4); DIFF(acy, 1, 5); DIFF(bcx, 2, 4); DIFF(bcy, 3, 5);
    big_mul(&l, &acx, &bcy); big_mul(&r, &acy, &bcx);
    big_addsub(&det, &l, &r, -1);
    return big_sign(&det);
}

/* m = p*q - r*s */
static void minor2(big *m, const big *p, const big *q, const big *r, const big *s) {
    big t1, t2;
    big_mul(&t1, p, q); big_mul(&t2, r, s);
    big_addsub(m, &t1, &t2, -1);
}

static int orient3d_exact(const double *x) {
    big v[12], d[9], m[3], t, acc, acc2;
    to_integers(x, 12, v);
    for (int k = 0; k < 3; k++)
        for (int c = 0; c < 3; c++) big_addsub(&d[3 * k + c], &v[3 * k + c], &v[9 + c], -1);
    /* adx*(bdy*cdz - bdz*cdy) + bdx*(cdy*adz - cdz*ady) + cdx*(ady*bdz - adz*bdy) */
    minor2(&m[0], &d[4], &d[8], &d[5], &d[7]);
    minor2(&m[1], &d[7], &d[2], &d[8], &d[1]);
    minor2(&m[2], &d[1], &d[5], &d[2], &d[4]);
    acc.n = 0; acc.neg = 0;
    for (int k = 0; k < 3; k++) {
        big_mul(&t, &d[3 * k], &m[k]);
        big_addsub(&acc2, &acc, &t, 1);
        acc = acc2;
    }
    return big_sign(&acc);
}

static void lift(big *out, const big *dx, const big *dy, const big *dz) {
    big t, u, w;
    big_mul(&t, dx, dx); big_mul(&u, dy, dy);
    big_addsub(&w, &t, &u, 1);
    if (dz) { big_mul(&t, dz, dz); big_addsub(out, &w, &t, 1); }
    else *out = w;
}

static int incircle_exact(const double *x) {
    big v[8], d[6], lifts[3], m[3], t, acc, acc2;
    to_integers(x, 8, v);
    for (int k = 0; k < 3; k++)
        for (int c = 0; c < 2; c++) big_addsub(&d[2 * k + c], &v[2 * k + c], &v[6 + c], -1);
    for (int k = 0; k < 3; k++) lift(&lifts[k], &d[2 * k], &d[2 * k + 1], NULL);
    /* alift*(bdx*cdy - cdx*bdy) + blift*(cdx*ady - adx*cdy) + clift*(adx*bdy - bdx*ady) */
    minor2(&m[0], &d[2], &d[5], &d[4], &d[3]);
    minor2(&m[1], &d[4], &d[1], &d[0], &d[5]);
    minor2(&m[2], &d[0], &d[3], &d[2], &d[1]);
    acc.n = 0; acc.neg = 0;
    for (int k = 0; k < 3; k++) {
        big_mul(&t, &lifts[k], &m[k]);
        big_addsub(&acc2, &acc, &t, 1);
        acc = acc2;
    }
    return big_sign(&acc);
}

/* z0*m0 - z1*m1 + z2*m2 with signs s (a 3x3 determinant by its last column) */
static void combine3(big *out, const big *z[3], const big *m[3], const int s[3]) {
    big t, acc, acc2;
    acc.n = 0; acc.neg = 0;
    for (int k = 0; k < 3; k++) {
        big_mul(&t, z[k], m[k]);
        big_addsub(&acc2, &acc, &t, s[k]);
        acc = acc2;
    }
    *out = acc;
}

static int insphere_exact(const double *x) {
    big v[15], d[12], ab, bc, cd, da, ac, bd, abc, bcd, cda, dab, lifts[4], t, acc, acc2;
    to_integers(x, 15, v);
    for (int k = 0; k < 4; k++)
        for (int c = 0; c < 3; c++) big_addsub(&d[3 * k + c], &v[3 * k + c], &v[12 + c], -1);
    const big *ax = &d[0], *ay = &d[1], *az = &d[2], *bx = &d[3], *by = &d[4], *bz = &d[5];
    const big *cx = &d[6], *cy = &d[7], *cz = &d[8], *dx = &d[9], *dy = &d[10], *dz = &d[11];
    minor2(&ab, ax, by, bx, ay); minor2(&bc, bx, cy, cx, by); minor2(&cd, cx, dy, dx, cy);
    minor2(&da, dx, ay, ax, dy); minor2(&ac, ax, cy, cx, ay); minor2(&bd, bx, dy, dx, by);
    {   const big *z[3] = {az, bz, cz}, *m[3] = {&bc, &ac, &ab}; const int s[3] = {1, -1, 1};
        combine3(&abc, z, m, s); }
    {   const big *z[3] = {bz, cz, dz}, *m[3] = {&cd, &bd, &bc}; const int s[3] = {1, -1, 1};
        combine3(&bcd, z, m, s); }
    {   const big *z[3] = {cz, dz, az}, *m[3] = {&da, &ac, &cd}; const int s[3] = {1, 1, 1};
        combine3(&cda, z, m, s); }
    {   const big *z[3] = {dz, az, bz}, *m[3] = {&ab, &bd, &da}; const int s[3] = {1, 1, 1};
        combine3(&dab, z, m, s); }
    for (int k = 0; k < 4; k++) lift(&lifts[k], &d[3 * k], &d[3 * k + 1], &d[3 * k + 2]);
    /* (dlift*abc - clift*dab) + (blift*cda - alift*bcd) */
    const big *l[4] = {&lifts[3], &lifts[2], &lifts[1], &lifts[0]}, *m[4] = {&abc, &dab, &cda, &bcd};
    const int s[4] = {1, -1, 1, -1};
    acc.n = 0; acc.neg = 0;
    for (int k = 0; k < 4; k++) {
        big_mul(&t, l[k], m[k]);
        big_addsub(&acc2, &acc, &t, s[k]);
        acc = acc2;
    }
    return big_sign(&acc);
}

/* ---------------------------------------------------------------- the float filter */
#define EPS (DBL_EPSILON / 2.0)          /* 2**-53, the unit roundoff */
#define O2A ((3.0 + 16.0 * EPS) * EPS)
#define O3A ((7.0 + 56.0 * EPS) * EPS)
#define ICA ((10.0 + 96.0 * EPS) * EPS)
#define ISA ((16.0 + 224.0 * EPS) * EPS)

/* 1 when the filter's error bound holds: no operation can underflow or overflow. */
static int in_range(const double *x, int count) {
#ifdef NO_UNDERFLOW_GUARD
    (void)x; (void)count;
    return 1;
#else
    for (int i = 0; i < count; i++) {
        double a = fabs(x[i]);
        if (a != 0.0 && (a < 0x1p-100 || a > 0x1p+100)) return 0;
    }
    return 1;
#endif
}

static void trap(const double *x, int count) {
#if defined(CRASH_ON_SUBNORMAL) || defined(HANG_ON_SUBNORMAL)
    for (int i = 0; i < count; i++) {
        if (x[i] != 0.0 && fabs(x[i]) < DBL_MIN) {
#ifdef CRASH_ON_SUBNORMAL
            abort();
#else
            for (volatile int spin = 1; spin;) {}
#endif
        }
    }
#else
    (void)x; (void)count;
#endif
}

#ifdef FLOAT32
typedef float real;
#else
typedef double real;
#endif

static double decided(double det, double errbound, const double *x, int count) {
#ifdef FLOAT32
    (void)errbound; (void)x; (void)count;
    return det;
#else
    if ((det > errbound || -det > errbound) && in_range(x, count)) return det;
    return NAN;     /* undecided */
#endif
}

EXPORT double orient2d(const double *pa, const double *pb, const double *pc) {
    double x[6] = {pa[0], pa[1], pb[0], pb[1], pc[0], pc[1]};
    trap(x, 6);
    real l = ((real)x[0] - (real)x[4]) * ((real)x[3] - (real)x[5]);
    real r = ((real)x[1] - (real)x[5]) * ((real)x[2] - (real)x[4]);
    double det = decided((double)(l - r), O2A * (fabs((double)l) + fabs((double)r)), x, 6);
    return det == det ? det : (double)orient2d_exact(x);
}

EXPORT double orient3d(const double *pa, const double *pb, const double *pc, const double *pd) {
    double x[12];
    for (int c = 0; c < 3; c++) { x[c] = pa[c]; x[3 + c] = pb[c]; x[6 + c] = pc[c]; x[9 + c] = pd[c]; }
    trap(x, 12);
    real adx = (real)x[0] - (real)x[9], ady = (real)x[1] - (real)x[10], adz = (real)x[2] - (real)x[11];
    real bdx = (real)x[3] - (real)x[9], bdy = (real)x[4] - (real)x[10], bdz = (real)x[5] - (real)x[11];
    real cdx = (real)x[6] - (real)x[9], cdy = (real)x[7] - (real)x[10], cdz = (real)x[8] - (real)x[11];
    real bdxcdy = bdx * cdy, cdxbdy = cdx * bdy, cdxady = cdx * ady;
    real adxcdy = adx * cdy, adxbdy = adx * bdy, bdxady = bdx * ady;
    real det = adz * (bdxcdy - cdxbdy) + bdz * (cdxady - adxcdy) + cdz * (adxbdy - bdxady);
    double permanent = (fabs((double)bdxcdy) + fabs((double)cdxbdy)) * fabs((double)adz)
                     + (fabs((double)cdxady) + fabs((double)adxcdy)) * fabs((double)bdz)
                     + (fabs((double)adxbdy) + fabs((double)bdxady)) * fabs((double)cdz);
    double out = decided((double)det, O3A * permanent, x, 12);
    return out == out ? out : (double)orient3d_exact(x);
}

EXPORT double incircle(const double *pa, const double *pb, const double *pc, const double *pd) {
    double x[8] = {pa[0], pa[1], pb[0], pb[1], pc[0], pc[1], pd[0], pd[1]};
    trap(x, 8);
    real adx = (real)x[0] - (real)x[6], ady = (real)x[1] - (real)x[7];
    real bdx = (real)x[2] - (real)x[6], bdy = (real)x[3] - (real)x[7];
    real cdx = (real)x[4] - (real)x[6], cdy = (real)x[5] - (real)x[7];
    real bdxcdy = bdx * cdy, cdxbdy = cdx * bdy, cdxady = cdx * ady;
    real adxcdy = adx * cdy, adxbdy = adx * bdy, bdxady = bdx * ady;
    real alift = adx * adx + ady * ady, blift = bdx * bdx + bdy * bdy, clift = cdx * cdx + cdy * cdy;
    real det = alift * (bdxcdy - cdxbdy) + blift * (cdxady - adxcdy) + clift * (adxbdy - bdxady);
    double permanent = (fabs((double)bdxcdy) + fabs((double)cdxbdy)) * (double)alift
                     + (fabs((double)cdxady) + fabs((double)adxcdy)) * (double)blift
                     + (fabs((double)adxbdy) + fabs((double)bdxady)) * (double)clift;
    double out = decided((double)det, ICA * permanent, x, 8);
    return out == out ? out : (double)incircle_exact(x);
}

EXPORT double insphere(const double *pa, const double *pb, const double *pc, const double *pd,
                       const double *pe) {
    double x[15];
    for (int c = 0; c < 3; c++) {
        x[c] = pa[c]; x[3 + c] = pb[c]; x[6 + c] = pc[c]; x[9 + c] = pd[c]; x[12 + c] = pe[c];
    }
    trap(x, 15);
    real ex = (real)x[12], ey = (real)x[13], ez = (real)x[14];
    real aex = (real)x[0] - ex, aey = (real)x[1] - ey, aez = (real)x[2] - ez;
    real bex = (real)x[3] - ex, bey = (real)x[4] - ey, bez = (real)x[5] - ez;
    real cex = (real)x[6] - ex, cey = (real)x[7] - ey, cez = (real)x[8] - ez;
    real dex = (real)x[9] - ex, dey = (real)x[10] - ey, dez = (real)x[11] - ez;
    real aexbey = aex * bey, bexaey = bex * aey, bexcey = bex * cey, cexbey = cex * bey;
    real cexdey = cex * dey, dexcey = dex * cey, dexaey = dex * aey, aexdey = aex * dey;
    real aexcey = aex * cey, cexaey = cex * aey, bexdey = bex * dey, dexbey = dex * bey;
    real ab = aexbey - bexaey, bc = bexcey - cexbey, cd = cexdey - dexcey, da = dexaey - aexdey;
    real ac = aexcey - cexaey, bd = bexdey - dexbey;
    real abc = aez * bc - bez * ac + cez * ab, bcd = bez * cd - cez * bd + dez * bc;
    real cda = cez * da + dez * ac + aez * cd, dab = dez * ab + aez * bd + bez * da;
    real alift = aex * aex + aey * aey + aez * aez, blift = bex * bex + bey * bey + bez * bez;
    real clift = cex * cex + cey * cey + cez * cez, dlift = dex * dex + dey * dey + dez * dez;
    real det = (dlift * abc - clift * dab) + (blift * cda - alift * bcd);
#define A(v) fabs((double)(v))
    double pab = A(aexbey) + A(bexaey), pbc = A(bexcey) + A(cexbey), pcd = A(cexdey) + A(dexcey);
    double pda = A(dexaey) + A(aexdey), pac = A(aexcey) + A(cexaey), pbd = A(bexdey) + A(dexbey);
    double permanent = (pcd * A(bez) + pbd * A(cez) + pbc * A(dez)) * (double)alift
                     + (pda * A(cez) + pac * A(dez) + pcd * A(aez)) * (double)blift
                     + (pab * A(dez) + pbd * A(aez) + pda * A(bez)) * (double)clift
                     + (pbc * A(aez) + pac * A(bez) + pab * A(cez)) * (double)dlift;
#undef A
    double out = decided((double)det, ISA * permanent, x, 15);
    return out == out ? out : (double)insphere_exact(x);
}

/* ---------------------------------------------------------------- the exec: program */
#ifdef CIRCUMSPECT_MAIN
#include <stdio.h>
#include <unistd.h>

static char inbuf[1 << 16];
static size_t have = 0;

/* Answer one request line; write an "error: ..." line (malformed for the gate) on bad input. */
static void answer(char *line) {
    static const struct { const char *name; int arity; } table[] = {
        {"orient2d", 6}, {"incircle", 8}, {"orient3d", 12}, {"insphere", 15}};
    char *p = line, *end;
    while (*p == ' ') p++;
    size_t len = strcspn(p, " ");
    int which = -1;
    for (int k = 0; k < 4; k++)
        if (strlen(table[k].name) == len && strncmp(p, table[k].name, len) == 0) which = k;
    if (which < 0) { printf("error: unknown predicate\n"); return; }
    p += len;
    double x[15];
    for (int i = 0; i < table[which].arity; i++) {
        x[i] = strtod(p, &end);
        if (end == p) { printf("error: expected %d coordinates\n", table[which].arity); return; }
        p = end;
    }
    double r;
    switch (which) {
    case 0: r = orient2d(x, x + 2, x + 4); break;
    case 1: r = incircle(x, x + 2, x + 4, x + 6); break;
    case 2: r = orient3d(x, x + 3, x + 6, x + 9); break;
    default: r = insphere(x, x + 3, x + 6, x + 9, x + 12); break;
    }
    printf("%a\n", r);
}

int main(void) {
    static char out[1 << 16];
    setvbuf(stdout, out, _IOFBF, sizeof out);
    for (;;) {
        /* Answer every complete line we hold, then flush before blocking on more
         * input: the gate streams requests in batches and waits for their answers. */
        char *start = inbuf, *nl;
        while ((nl = memchr(start, '\n', have - (size_t)(start - inbuf))) != NULL) {
            *nl = '\0';
            if (nl > start) answer(start);
            start = nl + 1;
        }
        have -= (size_t)(start - inbuf);
        memmove(inbuf, start, have);
        fflush(stdout);
        if (have == sizeof inbuf) { printf("error: line too long\n"); return 2; }
        ssize_t got = read(0, inbuf + have, sizeof inbuf - have);
        if (got <= 0) {
            if (have) { inbuf[have] = '\0'; answer(inbuf); }
            fflush(stdout);
            return 0;
        }
        have += (size_t)got;
    }
}
#endif
