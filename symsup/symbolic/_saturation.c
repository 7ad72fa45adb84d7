/* Node-local constrained saturation over CUDD: the native kernel of symsup/symbolic/saturation.py.
 *
 * The same recursion as the pure-Python reference (Saturation._saturate / _fire / _product there, which the
 * tests compare against), on the CUDD manager that dd.cudd already owns: the CUDD functions are looked up in
 * dd.cudd's shared object (dlsym; the dd wheel exports the CUDD API), so nothing but a C compiler and the
 * Python headers is needed to build this.  Every function returns a referenced node (or NULL on failure:
 * CUDD out of memory, or the Python progress/budget callback raised); the memo tables reference their keys
 * and values and are released at the end of a fixpoint.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <dlfcn.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef struct DdManager DdManager;
typedef struct DdNode DdNode;

static DdNode *(*c_ite)(DdManager *, DdNode *, DdNode *, DdNode *);
static DdNode *(*c_or)(DdManager *, DdNode *, DdNode *);
static DdNode *(*c_and)(DdManager *, DdNode *, DdNode *);
static void (*c_ref)(DdNode *);
static void (*c_deref)(DdManager *, DdNode *);
static DdNode *(*c_then)(DdNode *);
static DdNode *(*c_else)(DdNode *);
static unsigned int (*c_index)(DdNode *);
static int (*c_is_constant)(DdNode *);
static DdNode *(*c_one)(DdManager *);
static DdNode *(*c_zero)(DdManager *);
static DdNode *(*c_ithvar)(DdManager *, int);
static int (*c_size)(DdManager *);
static int bound = 0;

#define REGULAR(p) ((DdNode *)((uintptr_t)(p) & ~(uintptr_t)1))
#define COMPLEMENTED(p) ((uintptr_t)(p) & (uintptr_t)1)
#define NOT(p) ((DdNode *)((uintptr_t)(p) ^ (uintptr_t)1))

/* -- memo: open addressing over 5-word keys ------------------------------------------------------------- */
typedef struct { uintptr_t k[5]; DdNode *v; } Entry;
typedef struct { Entry *e; size_t cap, n; } Memo;

static size_t hash5(const uintptr_t *k) {
    uint64_t h = 1469598103934665603ULL;
    for (int i = 0; i < 5; i++) { h ^= (uint64_t)k[i]; h *= 1099511628211ULL; h ^= h >> 29; }
    return (size_t)h;
}

static int memo_init(Memo *m) {
    m->cap = 1 << 12; m->n = 0;
    m->e = calloc(m->cap, sizeof(Entry));
    return m->e != NULL;
}

static DdNode *memo_get(Memo *m, const uintptr_t *k) {
    size_t mask = m->cap - 1, i = hash5(k) & mask;
    while (m->e[i].v) {
        if (!memcmp(m->e[i].k, k, sizeof(m->e[i].k))) return m->e[i].v;
        i = (i + 1) & mask;
    }
    return NULL;
}

static int memo_grow(Memo *m) {
    size_t cap = m->cap * 2, mask = cap - 1;
    Entry *e = calloc(cap, sizeof(Entry));
    if (!e) return 0;
    for (size_t j = 0; j < m->cap; j++) {
        if (!m->e[j].v) continue;
        size_t i = hash5(m->e[j].k) & mask;
        while (e[i].v) i = (i + 1) & mask;
        e[i] = m->e[j];
    }
    free(m->e); m->e = e; m->cap = cap;
    return 1;
}

/* keys 0..2 are nodes (referenced), 3..4 integers */
static int memo_put(Memo *m, const uintptr_t *k, DdNode *v) {
    if (2 * (m->n + 1) > m->cap && !memo_grow(m)) return 0;
    size_t mask = m->cap - 1, i = hash5(k) & mask;
    while (m->e[i].v) i = (i + 1) & mask;
    memcpy(m->e[i].k, k, sizeof(m->e[i].k));
    m->e[i].v = v;
    for (int j = 0; j < 3; j++) if (k[j]) c_ref((DdNode *)k[j]);
    c_ref(v);
    m->n++;
    return 1;
}

static void memo_free(Memo *m, DdManager *mgr) {
    if (!m->e) return;
    for (size_t i = 0; i < m->cap; i++) {
        if (!m->e[i].v) continue;
        for (int j = 0; j < 3; j++) if (m->e[i].k[j]) c_deref(mgr, (DdNode *)m->e[i].k[j]);
        c_deref(mgr, m->e[i].v);
    }
    free(m->e); m->e = NULL;
}

/* -- the problem ---------------------------------------------------------------------------------------- */
typedef struct {
    DdManager *m;
    DdNode *one, *zero;
    int P, forward;
    int nindex;
    int *pos_of_index;          /* CUDD index -> position, P if none */
    int *cur_index, *next_index, *cur_first;
    DdNode **var;               /* current-bit projection per position */
    int nrels;
    DdNode **rel;
    int **written; int *nwritten; int *last_written;
    int **at; int *nat;
    int *next_top;
    Memo sat, prod;
    long long fires;
    PyObject *tick;
    double last_tick;           /* CLOCK_MONOTONIC seconds of the last report to the budget */
    int failed;                 /* 1: a Python exception is set; 2: CUDD returned NULL */
} Sat;

static inline int pos(Sat *S, DdNode *u) {
    if (c_is_constant(REGULAR(u))) return S->P;
    unsigned int i = c_index(u);
    return (int)i < S->nindex ? S->pos_of_index[i] : S->P;
}

static inline void cof(Sat *S, DdNode *u, int index, DdNode **lo, DdNode **hi) {
    DdNode *r = REGULAR(u);
    if (c_is_constant(r) || (int)c_index(r) != index) { *lo = *hi = u; return; }
    DdNode *t = c_then(r), *e = c_else(r);
    if (COMPLEMENTED(u)) { *lo = NOT(e); *hi = NOT(t); } else { *lo = e; *hi = t; }
}

static inline DdNode *refd(DdNode *u) { c_ref(u); return u; }

static DdNode *checked(Sat *S, DdNode *u) {
    if (!u) { S->failed = 2; return NULL; }
    c_ref(u);
    return u;
}

/* r0, r1 referenced and consumed */
static DdNode *mk(Sat *S, int p, DdNode *r0, DdNode *r1) {
    if (r0 == r1) { c_deref(S->m, r1); return r0; }
    DdNode *r = checked(S, c_ite(S->m, S->var[p], r1, r0));
    c_deref(S->m, r0); c_deref(S->m, r1);
    return r;
}

static DdNode *or2(Sat *S, DdNode *a, DdNode *b) {
    DdNode *r = checked(S, c_or(S->m, a, b));
    c_deref(S->m, a); c_deref(S->m, b);
    return r;
}

static DdNode *saturate(Sat *S, DdNode *z, DdNode *c, int p);
static DdNode *product(Sat *S, DdNode *z, DdNode *zc, DdNode *t, DdNode *c, int p, int k, int top);

static int writes(Sat *S, int k, int s) {
    for (int i = 0; i < S->nwritten[k]; i++) if (S->written[k][i] == s) return 1;
    return 0;
}

/* r referenced and consumed */
static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Report to the budget (progress, time and node limits) every 1,024 firings, and at least every 50 ms: a
 * firing can be slow on large BDDs, and the time limit is only as fine as these reports (the clock is read
 * every 16 firings). */
static int due(Sat *S) {
    if ((S->fires & 1023) == 0) { S->last_tick = now(); return 1; }
    if ((S->fires & 15) != 0) return 0;
    double t = now();
    if (t - S->last_tick < 0.05) return 0;
    S->last_tick = t;
    return 1;
}

static DdNode *fire(Sat *S, DdNode *r, DdNode *c, int p) {
    int n = S->nat[p];
    DdNode **seen = calloc(n ? n : 1, sizeof(DdNode *));
    if (!seen) { c_deref(S->m, r); S->failed = 2; return NULL; }
    int grew = 1;
    while (grew && r) {
        grew = 0;
        for (int i = 0; i < n; i++) {
            if (seen[i] == r) continue;
            int k = S->at[p][i];
            S->fires++;
            if (S->tick && due(S)) {
                PyObject *res = PyObject_CallFunction(S->tick, "L", S->fires);
                if (!res) { S->failed = 1; c_deref(S->m, r); r = NULL; break; }
                Py_DECREF(res);
            }
            if (seen[i]) c_deref(S->m, seen[i]);
            seen[i] = refd(r);
            DdNode *img = product(S, r, r, S->rel[k], c, p, k, 1);
            if (!img) { c_deref(S->m, r); r = NULL; break; }
            DdNode *u = checked(S, c_or(S->m, r, img));
            c_deref(S->m, img);
            if (!u) { c_deref(S->m, r); r = NULL; break; }
            if (u != r) { c_deref(S->m, r); r = u; grew = 1; } else c_deref(S->m, u);
        }
    }
    for (int i = 0; i < n; i++) if (seen[i]) c_deref(S->m, seen[i]);
    free(seen);
    return r;
}

static DdNode *saturate(Sat *S, DdNode *z, DdNode *c, int p) {
    if (z == S->zero) return refd(z);
    p = S->next_top[p];
    if (p == S->P || z == c) return refd(z);
    uintptr_t key[5] = {(uintptr_t)z, (uintptr_t)c, 0, (uintptr_t)p, 0};
    DdNode *r = memo_get(&S->sat, key);
    if (r) return refd(r);
    int s = pos(S, z), sc = pos(S, c);
    if (sc < s) s = sc;
    if (p < s) s = p;
    int ci = S->cur_index[s];
    DdNode *z0, *z1, *c0, *c1;
    cof(S, z, ci, &z0, &z1);
    cof(S, c, ci, &c0, &c1);
    DdNode *r0 = saturate(S, z0, c0, s + 1);
    if (!r0) return NULL;
    DdNode *r1 = saturate(S, z1, c1, s + 1);
    if (!r1) { c_deref(S->m, r0); return NULL; }
    r = mk(S, s, r0, r1);
    if (!r) return NULL;
    if (s == p && !(r = fire(S, r, c, p))) return NULL;
    if (!memo_put(&S->sat, key, r)) { c_deref(S->m, r); S->failed = 2; return NULL; }
    return r;
}

/* referenced product of two owned results; NULL-safe */
#define PROD(dst, a, b, t_, cc) do { dst = product(S, a, b, t_, cc, q, k, 0); if (!dst) goto fail; } while (0)

static DdNode *product(Sat *S, DdNode *z, DdNode *zc, DdNode *t, DdNode *c, int p, int k, int top) {
    DdNode *zero = S->zero;
    if (z == zero || t == zero || c == zero) return refd(zero);
    if (t == S->one && S->last_written[k] < p) {
        if (zc == c) return refd(z);
        DdNode *u = checked(S, c_and(S->m, z, c));
        if (!u) return NULL;
        DdNode *r = saturate(S, u, c, p);
        c_deref(S->m, u);
        return r;
    }
    int np = S->next_top[p];
    uintptr_t key[5] = {(uintptr_t)z, (uintptr_t)t, (uintptr_t)c, (uintptr_t)np, (uintptr_t)k};
    if (!top) {
        DdNode *r = memo_get(&S->prod, key);
        if (r) return refd(r);
    }
    int s;
    if (top) s = p;
    else {
        s = pos(S, z);
        int x;
        if ((x = pos(S, zc)) < s) s = x;
        if ((x = pos(S, t)) < s) s = x;
        if ((x = pos(S, c)) < s) s = x;
        if (np < s) s = np;
        if (s == S->P) return checked(S, c_and(S->m, z, c));
    }
    int ci = S->cur_index[s], ni = S->next_index[s], q = s + 1;
    DdNode *z0, *z1, *y0, *y1, *c0, *c1;
    cof(S, z, ci, &z0, &z1);
    if (zc == z) { y0 = z0; y1 = z1; } else cof(S, zc, ci, &y0, &y1);
    cof(S, c, ci, &c0, &c1);
    DdNode *a = NULL, *b = NULL, *r0 = NULL, *r1 = NULL;
    if (writes(S, k, s)) {
        DdNode *ta, *tb, *t00, *t01, *t10, *t11;
        if (S->cur_first[s]) {
            cof(S, t, ci, &ta, &tb); cof(S, ta, ni, &t00, &t01); cof(S, tb, ni, &t10, &t11);
        } else {
            cof(S, t, ni, &ta, &tb); cof(S, ta, ci, &t00, &t10); cof(S, tb, ci, &t01, &t11);
        }
        if (S->forward) {  /* target w collects the sources a */
            PROD(a, z0, y0, t00, c0); PROD(b, z1, y1, t10, c0);
            r0 = or2(S, a, b); a = b = NULL; if (!r0) goto fail;
            PROD(a, z0, y0, t01, c1); PROD(b, z1, y1, t11, c1);
            r1 = or2(S, a, b); a = b = NULL; if (!r1) goto fail;
        } else {           /* source a collects the targets w */
            PROD(a, z0, y0, t00, c0); PROD(b, z1, y1, t01, c0);
            r0 = or2(S, a, b); a = b = NULL; if (!r0) goto fail;
            PROD(a, z0, y0, t10, c1); PROD(b, z1, y1, t11, c1);
            r1 = or2(S, a, b); a = b = NULL; if (!r1) goto fail;
        }
    } else {
        DdNode *t0, *t1;
        cof(S, t, ci, &t0, &t1);
        PROD(r0, z0, y0, t0, c0);
        PROD(r1, z1, y1, t1, c1);
    }
    DdNode *r = mk(S, s, r0, r1);
    r0 = r1 = NULL;
    if (!r) return NULL;
    if (top) return r;
    if (s == np && !(r = fire(S, r, c, s))) return NULL;
    if (!memo_put(&S->prod, key, r)) { c_deref(S->m, r); S->failed = 2; return NULL; }
    return r;
fail:
    if (a) c_deref(S->m, a);
    if (b) c_deref(S->m, b);
    if (r0) c_deref(S->m, r0);
    if (r1) c_deref(S->m, r1);
    return NULL;
}

/* -- Python interface ----------------------------------------------------------------------------------- */
static PyObject *py_bind(PyObject *self, PyObject *args) {
    const char *path;
    if (!PyArg_ParseTuple(args, "s", &path)) return NULL;
    void *h = dlopen(path, RTLD_NOW | RTLD_NOLOAD);
    if (!h) h = dlopen(path, RTLD_NOW);
    if (!h) { PyErr_Format(PyExc_ImportError, "cannot open %s: %s", path, dlerror()); return NULL; }
#define SYM(var, name) do { *(void **)(&var) = dlsym(h, name); \
        if (!var) { PyErr_Format(PyExc_ImportError, "%s lacks %s", path, name); return NULL; } } while (0)
    SYM(c_ite, "Cudd_bddIte"); SYM(c_or, "Cudd_bddOr"); SYM(c_and, "Cudd_bddAnd");
    SYM(c_ref, "Cudd_Ref"); SYM(c_deref, "Cudd_RecursiveDeref"); SYM(c_then, "Cudd_T");
    SYM(c_else, "Cudd_E"); SYM(c_index, "Cudd_NodeReadIndex"); SYM(c_is_constant, "Cudd_IsConstant");
    SYM(c_one, "Cudd_ReadOne"); SYM(c_zero, "Cudd_ReadLogicZero"); SYM(c_ithvar, "Cudd_bddIthVar");
    SYM(c_size, "Cudd_ReadSize");
    bound = 1;
    Py_RETURN_NONE;
}

/* The DdManager of a dd.cudd Function: its C fields are (..., BDD bdd, DdManager *manager, DdNode *node, ...);
 * found by locating the node pointer next to the BDD object's address, then checked against CUDD. */
static DdManager *manager_of(PyObject *func, PyObject *bdd, uintptr_t node, int nvars) {
    uintptr_t *w = (uintptr_t *)func;
    size_t words = (size_t)Py_TYPE(func)->tp_basicsize / sizeof(uintptr_t);
    for (size_t i = 2; i < words; i++) {
        if (w[i] == node && w[i - 2] == (uintptr_t)bdd) {
            DdManager *m = (DdManager *)w[i - 1];
            if (c_size(m) == nvars && c_one(m) == (DdNode *)node) return m;
        }
    }
    return NULL;
}

static int *int_list(PyObject *seq, int *n) {
    PyObject *f = PySequence_Fast(seq, "expected a sequence of ints");
    if (!f) return NULL;
    Py_ssize_t len = PySequence_Fast_GET_SIZE(f);
    int *out = malloc((len ? len : 1) * sizeof(int));
    if (!out) { Py_DECREF(f); PyErr_NoMemory(); return NULL; }
    for (Py_ssize_t i = 0; i < len; i++) {
        long v = PyLong_AsLong(PySequence_Fast_GET_ITEM(f, i));
        if (v == -1 && PyErr_Occurred()) { free(out); Py_DECREF(f); return NULL; }
        out[i] = (int)v;
    }
    Py_DECREF(f);
    if (n) *n = (int)len;
    return out;
}

/* fixpoint(true_fn, bdd, nvars, one, z, c, forward, cur_index, next_index, cur_first, rels, written, tops, tick,
 *          step)
 * step = 0: the saturation fixpoint; step = 1: one constrained product W ∧ Img/Pre_{T}(Z) of rels[0], no firing.
 * z, c, rels: node pointers (int(f) - 2 of dd Functions kept alive by the caller); returns a referenced
 * node pointer, which the caller wraps (bdd._add_int) and then releases (release()). */
static PyObject *py_fixpoint(PyObject *self, PyObject *args) {
    PyObject *true_fn, *bdd, *cur_o, *next_o, *first_o, *rels_o, *written_o, *tops_o, *tick;
    unsigned long long one_ptr, z_ptr, c_ptr;
    int nvars, forward, step = 0;
    if (!PyArg_ParseTuple(args, "OOiKKKpOOOOOOO|p", &true_fn, &bdd, &nvars, &one_ptr, &z_ptr, &c_ptr, &forward,
                          &cur_o, &next_o, &first_o, &rels_o, &written_o, &tops_o, &tick, &step))
        return NULL;
    if (!bound) { PyErr_SetString(PyExc_RuntimeError, "bind() first"); return NULL; }
    Sat S;
    memset(&S, 0, sizeof(S));
    S.m = manager_of(true_fn, bdd, (uintptr_t)one_ptr, nvars);
    if (!S.m) { PyErr_SetString(PyExc_RuntimeError, "cannot locate the CUDD manager of this dd.cudd.BDD"); return NULL; }
    S.one = c_one(S.m); S.zero = c_zero(S.m);
    S.forward = forward;
    S.tick = tick == Py_None ? NULL : tick;
    S.last_tick = now();
    PyObject *result = NULL;
    int P = 0, n2 = 0, n3 = 0;
    S.cur_index = int_list(cur_o, &P);
    S.next_index = int_list(next_o, &n2);
    S.cur_first = int_list(first_o, &n3);
    PyObject *rels = PySequence_Fast(rels_o, "rels"), *wr = PySequence_Fast(written_o, "written");
    int *tops = NULL;
    if (!S.cur_index || !S.next_index || !S.cur_first || !rels || !wr || n2 != P || n3 != P) goto done;
    S.P = P;
    S.nrels = (int)PySequence_Fast_GET_SIZE(rels);
    int ntops = 0;
    tops = int_list(tops_o, &ntops);
    if (!tops || ntops != S.nrels || PySequence_Fast_GET_SIZE(wr) != S.nrels) {
        if (!PyErr_Occurred()) PyErr_SetString(PyExc_ValueError, "rels, written and tops differ in length");
        goto done;
    }
    S.nindex = nvars;
    S.pos_of_index = malloc(nvars * sizeof(int));
    S.var = malloc((P ? P : 1) * sizeof(DdNode *));
    S.rel = malloc((S.nrels ? S.nrels : 1) * sizeof(DdNode *));
    S.written = calloc(S.nrels ? S.nrels : 1, sizeof(int *));
    S.nwritten = calloc(S.nrels ? S.nrels : 1, sizeof(int));
    S.last_written = malloc((S.nrels ? S.nrels : 1) * sizeof(int));
    S.at = calloc(P + 1, sizeof(int *));
    S.nat = calloc(P + 1, sizeof(int));
    S.next_top = malloc((P + 1) * sizeof(int));
    if (!S.pos_of_index || !S.var || !S.rel || !S.written || !S.nwritten || !S.last_written || !S.at || !S.nat ||
        !S.next_top || !memo_init(&S.sat) || !memo_init(&S.prod)) { PyErr_NoMemory(); goto done; }
    for (int i = 0; i < nvars; i++) S.pos_of_index[i] = P;
    for (int p = 0; p < P; p++) {
        if (S.cur_index[p] < 0 || S.cur_index[p] >= nvars || S.next_index[p] < 0 || S.next_index[p] >= nvars) {
            PyErr_SetString(PyExc_ValueError, "variable index out of range"); goto done;
        }
        S.pos_of_index[S.cur_index[p]] = p;
        S.pos_of_index[S.next_index[p]] = p;
        S.var[p] = c_ithvar(S.m, S.cur_index[p]);
    }
    for (int k = 0; k < S.nrels; k++) {
        S.rel[k] = (DdNode *)(uintptr_t)PyLong_AsUnsignedLongLong(PySequence_Fast_GET_ITEM(rels, k));
        if (PyErr_Occurred()) goto done;
        S.written[k] = int_list(PySequence_Fast_GET_ITEM(wr, k), &S.nwritten[k]);
        if (!S.written[k]) goto done;
        S.last_written[k] = -1;
        for (int i = 0; i < S.nwritten[k]; i++)
            if (S.written[k][i] > S.last_written[k]) S.last_written[k] = S.written[k][i];
        if (!step && (tops[k] < 0 || tops[k] >= P)) { PyErr_SetString(PyExc_ValueError, "top out of range"); goto done; }
        if (!step) S.nat[tops[k]]++;
    }
    for (int p = 0; p < P; p++) if (S.nat[p]) {
        S.at[p] = malloc(S.nat[p] * sizeof(int));
        if (!S.at[p]) { PyErr_NoMemory(); goto done; }
        S.nat[p] = 0;
    }
    if (!step) for (int k = 0; k < S.nrels; k++) S.at[tops[k]][S.nat[tops[k]]++] = k;
    if (step && S.nrels != 1) { PyErr_SetString(PyExc_ValueError, "a step takes one relation"); goto done; }
    S.next_top[P] = P;
    for (int p = P - 1; p >= 0; p--) S.next_top[p] = S.nat[p] ? p : S.next_top[p + 1];
    {
        DdNode *z = (DdNode *)(uintptr_t)z_ptr, *c = (DdNode *)(uintptr_t)c_ptr;
        DdNode *r = step ? product(&S, z, z, S.rel[0], c, 0, 0, 0) : saturate(&S, z, c, 0);
        if (r) {
            result = Py_BuildValue("KL", (unsigned long long)(uintptr_t)r, S.fires);
            if (!result) c_deref(S.m, r);
        } else if (S.failed == 2) {
            PyErr_SetString(PyExc_MemoryError, "CUDD ran out of memory during saturation");
        } else if (!PyErr_Occurred()) {
            PyErr_SetString(PyExc_RuntimeError, "saturation failed");
        }
    }
done:
    if (S.m) { memo_free(&S.sat, S.m); memo_free(&S.prod, S.m); }
    if (S.written) for (int k = 0; k < S.nrels; k++) free(S.written[k]);
    if (S.at) for (int p = 0; p <= P; p++) free(S.at[p]);
    free(S.written); free(S.nwritten); free(S.last_written); free(S.at); free(S.nat); free(S.next_top);
    free(S.pos_of_index); free(S.var); free(S.rel); free(tops);
    free(S.cur_index); free(S.next_index); free(S.cur_first);
    Py_XDECREF(rels); Py_XDECREF(wr);
    return result;
}

static PyObject *py_release(PyObject *self, PyObject *args) {
    PyObject *true_fn, *bdd;
    unsigned long long one_ptr, u;
    int nvars;
    if (!PyArg_ParseTuple(args, "OOiKK", &true_fn, &bdd, &nvars, &one_ptr, &u)) return NULL;
    DdManager *m = manager_of(true_fn, bdd, (uintptr_t)one_ptr, nvars);
    if (!m) { PyErr_SetString(PyExc_RuntimeError, "cannot locate the CUDD manager"); return NULL; }
    c_deref(m, (DdNode *)(uintptr_t)u);
    Py_RETURN_NONE;
}

static PyMethodDef methods[] = {
    {"bind", py_bind, METH_VARARGS, "bind(path): look up the CUDD API in dd.cudd's shared object."},
    {"fixpoint", py_fixpoint, METH_VARARGS, "Node-local constrained saturation; see saturation.py."},
    {"release", py_release, METH_VARARGS, "Drop the reference fixpoint() returned with its result."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_saturation", NULL, -1, methods};

PyMODINIT_FUNC PyInit__saturation(void) { return PyModule_Create(&module); }
