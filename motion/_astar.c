/*
 * A* over a 3-D voxel grid, 26-connected, for unimanip.motion.search.
 *
 * Plain C99 with no Python headers: setuptools builds it as a shared library at install
 * time and search.py loads it with ctypes. Everything is in voxel units here; the Python
 * side converts the cost to metres.
 *
 * Grid layout: `free` is nx*ny*nz bytes, C order (x slowest), 1 where the voxel may be
 * visited (clearance Phi >= r_safe, decided by the caller), 0 otherwise. Voxel (x, y, z)
 * has flat index (x*ny + y)*nz + z, held in int32 (the caller refuses bigger grids).
 *
 * Edge cost is the Euclidean step length 1, sqrt2 or sqrt3. The heuristic is the 3-D
 * octile distance, the exact 26-connected distance on an empty grid, hence admissible
 * and consistent: no node ever needs reopening, and the f values the search pops never
 * decrease, which lets the open list be a radix heap (see below).
 *
 * Memory: a double g and one byte per voxel of the padded grid (9 bytes a voxel; the byte
 * holds the search state and the direction to the parent), plus the open list; all of
 * it is freed before returning. Fresh pages cost page faults, so less memory is faster.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#if defined(_WIN32)
#define UM_EXPORT __declspec(dllexport)
#else
#define UM_EXPORT __attribute__((visibility("default")))
#endif

/* Return codes, mirrored in search.py (_C_ERRORS). */
#define UM_OK 0
#define UM_NO_PATH 1
#define UM_BAD_ARGS (-1)
#define UM_START_OUTSIDE (-2)
#define UM_GOAL_OUTSIDE (-3)
#define UM_START_BLOCKED (-4)
#define UM_GOAL_BLOCKED (-5)
#define UM_NO_MEMORY (-6)
#define UM_PATH_BUFFER (-7)

static const double SQRT2 = 1.41421356237309504880;
static const double SQRT3 = 1.73205080756887729353;

/*
 * Open list: a radix heap (Ahuja, Mehlhorn, Orlin, Tarjan 1990) over integer keys
 * key = f * 2^32, i.e. f quantised to 2.3e-10 voxels. A* with a consistent heuristic pops
 * non-decreasing f, which is what a radix heap needs; it makes no comparisons between
 * entries, and those (mispredicted branches) were half the time of a binary heap here,
 * so this runs about 1.5x faster. The quantum is far below the gap between distinct
 * path lengths on a grid (sums of 1, sqrt2, sqrt3) and above double rounding noise, so
 * the order is that of exact f, with rounding-level near-ties treated as ties.
 * Bucket 0 holds the entries whose key equals the last popped key and is used as a
 * stack: among equal f, the newest (usually deepest, largest g) entry comes first, the
 * usual tie-break that keeps open-space searches on a straight line. Decrease-key is
 * lazy: an improved node is pushed again and its stale entry is skipped when popped.
 */
typedef struct {
    uint64_t key;
    int32_t node; /* padded flat index */
} Entry;

typedef struct {
    Entry *a;
    int64_t n, cap;
} Bucket;

#define NBUCKETS 65
typedef struct {
    Bucket b[NBUCKETS];
    uint64_t last; /* the last popped key; every stored key is >= last */
} Radix;

static const double KEY_SCALE = 4294967296.0; /* 2^32 */

static inline int highest_bit(uint64_t x) { /* x != 0 */
#if defined(_MSC_VER)
    int i = 63;
    while (!(x >> i)) i--;
    return i;
#else
    return 63 - __builtin_clzll(x);
#endif
}

static inline int bucket_of(const Radix *r, uint64_t key) {
    return key == r->last ? 0 : highest_bit(key ^ r->last) + 1;
}

static int bucket_append(Bucket *bk, Entry e) {
    if (bk->n == bk->cap) {
        int64_t ncap = bk->cap ? 2 * bk->cap : 256;
        Entry *grown = (Entry *)realloc(bk->a, (size_t)ncap * sizeof(Entry));
        if (!grown) return -1; /* bk->a is still valid and freed by radix_free */
        bk->a = grown;
        bk->cap = ncap;
    }
    bk->a[bk->n++] = e;
    return 0;
}

static int radix_push(Radix *r, double f, int32_t node) {
    /* f < 4e9 voxels always (int32 grids: f <= sqrt3 * 2^31 + h); the guard keeps the
       conversion defined regardless. */
    uint64_t key = f < 4.0e9 ? (uint64_t)(f * KEY_SCALE) : UINT64_MAX;
    /* f never decreases along an edge in exact arithmetic; a rounding-level dip below
       the last popped key is clamped so the heap's invariant holds. */
    if (key < r->last) key = r->last;
    Entry e = {key, node};
    return bucket_append(&r->b[bucket_of(r, key)], e);
}

/* Pops into *node; returns 1 if there was an entry, 0 if empty, -1 out of memory. */
static int radix_pop(Radix *r, int32_t *node) {
    if (r->b[0].n == 0) {
        int i = 1;
        while (i < NBUCKETS && r->b[i].n == 0) i++;
        if (i == NBUCKETS) return 0;
        Bucket *bk = &r->b[i];
        uint64_t m = bk->a[0].key;
        for (int64_t k = 1; k < bk->n; k++)
            if (bk->a[k].key < m) m = bk->a[k].key;
        r->last = m;
        /* every entry of bucket i moves to a lower bucket under the new `last` */
        for (int64_t k = 0; k < bk->n; k++)
            if (bucket_append(&r->b[bucket_of(r, bk->a[k].key)], bk->a[k]) != 0) return -1;
        bk->n = 0;
    }
    *node = r->b[0].a[--r->b[0].n].node;
    return 1;
}

static void radix_free(Radix *r) {
    for (int i = 0; i < NBUCKETS; i++) free(r->b[i].a);
}

/* Per-voxel byte over the padded grid: the state in the low two bits, and for OPEN and
   CLOSED voxels the index (0..25) of the neighbour offset that leads back to the parent
   in the bits above. One byte keeps the neighbour scan in cache. */
enum { BLOCKED = 0, UNSEEN = 1, OPEN = 2, CLOSED = 3 };
#define STATE(b) ((b) & 3)
#define DIR(b) ((b) >> 2)

/* 3-D octile distance in voxels: the 26-connected distance with no obstacles. The
   operations and their order match search.py's _octile, so both round alike. */
static inline double octile(int32_t dx, int32_t dy, int32_t dz) {
    int32_t a = abs(dx), b = abs(dy), c = abs(dz), t;
    /* sort so a >= b >= c */
    if (a < b) { t = a; a = b; b = t; }
    if (b < c) { t = b; b = c; c = t; }
    if (a < b) { t = a; a = b; b = t; }
    return (double)a + (SQRT2 - 1.0) * (double)b + (SQRT3 - SQRT2) * (double)c;
}

/*
 * Shortest 26-connected path from `start` to `goal` (flat indices) over free voxels.
 * All inputs are checked here too (the Python side checks first, with better messages).
 *
 * path_out (capacity path_cap int32) receives the flat indices start..goal, path_len
 * their count; cost_vox the path length in voxel units; expanded the number of nodes
 * closed (when there is no path: every voxel reachable from start). use_heuristic = 0
 * gives Dijkstra, for reference. Returns one of the UM_* codes; no allocation survives
 * the call on any return path.
 *
 * Internally the grid is copied into a byte state array with a one-voxel BLOCKED border,
 * so the 26 neighbours of any voxel are fixed flat offsets with no bounds checks.
 */
UM_EXPORT int um_astar26(const uint8_t *free_mask, int32_t nx, int32_t ny, int32_t nz,
                         int32_t start, int32_t goal, int32_t use_heuristic,
                         int32_t *path_out, int32_t path_cap, int32_t *path_len,
                         double *cost_vox, int64_t *expanded) {
    if (!free_mask || !path_out || !path_len || !cost_vox || !expanded) return UM_BAD_ARGS;
    if (nx < 1 || ny < 1 || nz < 1) return UM_BAD_ARGS;
    const int64_t n64 = (int64_t)nx * ny * nz;
    const int64_t np64 = (int64_t)(nx + 2) * (ny + 2) * (nz + 2);
    if (np64 > INT32_MAX) return UM_BAD_ARGS;
    const int32_t n = (int32_t)n64;
    *path_len = 0;
    *cost_vox = 0.0;
    *expanded = 0;
    if (start < 0 || start >= n) return UM_START_OUTSIDE;
    if (goal < 0 || goal >= n) return UM_GOAL_OUTSIDE;
    if (!free_mask[start]) return UM_START_BLOCKED;
    if (!free_mask[goal]) return UM_GOAL_BLOCKED;
    if (path_cap < 1) return UM_PATH_BUFFER;
    if (start == goal) {
        path_out[0] = start;
        *path_len = 1;
        return UM_OK;
    }

    /* Padded geometry: voxel (x, y, z) sits at padded (x+1, y+1, z+1). */
    const int32_t PY = ny + 2, PZ = nz + 2, PYZ = PY * PZ;
    const int32_t npad = (int32_t)np64;
#define PAD(x, y, z) ((((x) + 1) * PY + ((y) + 1)) * PZ + ((z) + 1))
    const int32_t sx = start / (ny * nz), sy = (start / nz) % ny, sz = start % nz;
    const int32_t gx = goal / (ny * nz), gy = (goal / nz) % ny, gz = goal % nz;
    const int32_t ps = PAD(sx, sy, sz), pg = PAD(gx, gy, gz);

    /* Neighbour table: padded offset, step length and the coordinate steps. */
    int32_t off[26], ddx[26], ddy[26], ddz[26];
    double w[26];
    {
        int i = 0;
        for (int dx = -1; dx <= 1; dx++)
            for (int dy = -1; dy <= 1; dy++)
                for (int dz = -1; dz <= 1; dz++) {
                    const int k = (dx != 0) + (dy != 0) + (dz != 0);
                    if (k == 0) continue;
                    off[i] = (dx * PY + dy) * PZ + dz;
                    ddx[i] = dx; ddy[i] = dy; ddz[i] = dz;
                    w[i] = k == 1 ? 1.0 : (k == 2 ? SQRT2 : SQRT3);
                    i++;
                }
    }

    int rc = UM_NO_PATH;
    Radix heap;
    memset(&heap, 0, sizeof heap);
    uint8_t *state = (uint8_t *)calloc((size_t)npad, 1); /* zero == BLOCKED border */
    double *g = (double *)malloc((size_t)npad * sizeof(double));
    if (!state || !g) {
        rc = UM_NO_MEMORY;
        goto done;
    }
    /* g is read only for nodes already seen: no initialisation. */
    for (int32_t x = 0; x < nx; x++)
        for (int32_t y = 0; y < ny; y++) {
            const uint8_t *src = free_mask + ((int64_t)x * ny + y) * nz;
            uint8_t *dst = state + PAD(x, y, 0);
            for (int32_t z = 0; z < nz; z++) dst[z] = src[z] ? UNSEEN : BLOCKED;
        }

    g[ps] = 0.0;
    state[ps] = OPEN; /* its direction bits are never read: the walk back stops at ps */
    if (radix_push(&heap, use_heuristic ? octile(sx - gx, sy - gy, sz - gz) : 0.0, ps) != 0) {
        rc = UM_NO_MEMORY;
        goto done;
    }

    int64_t closed = 0;
    for (;;) {
        int32_t u;
        const int got = radix_pop(&heap, &u);
        if (got < 0) {
            rc = UM_NO_MEMORY;
            goto done;
        }
        if (got == 0) break;
        if (STATE(state[u]) == CLOSED) continue; /* stale entry of an improved node */
        state[u] |= CLOSED; /* OPEN (2) | 3 == CLOSED, the direction bits kept */
        closed++;
        if (u == pg) {
            rc = UM_OK;
            break;
        }
        /* padded coordinates of u, relative to the goal's (the padding cancels) */
        const int32_t rx = u / PYZ - (gx + 1), ry = (u / PZ) % PY - (gy + 1),
                      rz = u % PZ - (gz + 1);
        const double gu = g[u];
        for (int i = 0; i < 26; i++) {
            const int32_t v = u + off[i];
            const int st = STATE(state[v]);
            if (st == BLOCKED || st == CLOSED) continue; /* consistent h: closed is final */
            const double gv = gu + w[i];
            if (st == OPEN && gv >= g[v]) continue;
            g[v] = gv;
            state[v] = (uint8_t)((i << 2) | OPEN); /* v was reached from u = v - off[i] */
            const double hv = use_heuristic ? octile(rx + ddx[i], ry + ddy[i], rz + ddz[i]) : 0.0;
            if (radix_push(&heap, gv + hv, v) != 0) {
                rc = UM_NO_MEMORY;
                goto done;
            }
        }
    }
    *expanded = closed;

    if (rc == UM_OK) {
        /* Count, then write start..goal in order, as unpadded flat indices. */
        int32_t m = 1;
        for (int32_t v = pg; v != ps; v -= off[DIR(state[v])]) m++;
        if (m > path_cap) {
            *path_len = m; /* tells the caller the size it needs */
            rc = UM_PATH_BUFFER;
            goto done;
        }
        int32_t i = m, v = pg;
        for (;;) {
            const int32_t x = v / PYZ - 1, y = (v / PZ) % PY - 1, z = v % PZ - 1;
            path_out[--i] = (x * ny + y) * nz + z;
            if (v == ps) break;
            v -= off[DIR(state[v])];
        }
        *path_len = m;
        *cost_vox = g[pg];
    }
#undef PAD

done:
    radix_free(&heap);
    free(state);
    free(g);
    return rc;
}

/* ABI version, checked by the loader so a stale build is never called with new arguments. */
UM_EXPORT int um_astar_abi_version(void) { return 1; }
