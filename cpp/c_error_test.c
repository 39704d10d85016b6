/* c_error_test: every error path of the C interface, from C, so that it can run under valgrind
 * or AddressSanitizer. Prints one line per check (TAP style) and exits non-zero if any failed.
 *
 *   c_error_test SCRATCH_DIR MESH
 *
 * SCRATCH_DIR is a writable directory for malformed files; MESH a small valid mesh file (a few
 * hundred vertices) that the library reads itself. */
/* clock_gettime and pthreads under -std=c11. */
#define _POSIX_C_SOURCE 200809L

#include "shape_terra.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static int failures = 0;
static int checks = 0;

static void check(int ok, const char *what) {
    ++checks;
    if (ok) {
        printf("ok %d - %s\n", checks, what);
    } else {
        ++failures;
        printf("not ok %d - %s (last error: \"%s\")\n", checks, what, st_last_error());
    }
}

/* The status is `want`, and the last error is non-empty and mentions `needle`. */
static void check_fail(st_status got, st_status want, const char *needle, const char *what) {
    const char *msg = st_last_error();
    int ok = got == want && msg != NULL && msg[0] != '\0' && strstr(msg, needle) != NULL;
    if (!ok) {
        printf("# got status %d, wanted %d; message \"%s\" should contain \"%s\"\n", (int)got,
               (int)want, msg ? msg : "(null)", needle);
    }
    check(ok, what);
}

static double now_s(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Progress callback state: counts calls, cancels at call `cancel_at` (1-based; 0 = never),
 * records whether it was called again after cancelling and when it cancelled. */
typedef struct {
    long calls;
    long cancel_at;
    int called_after_cancel;
    double cancelled_at;
    int bad_fraction;
    int null_stage;
} progress_state;

static int progress(void *user, const char *stage, double fraction) {
    progress_state *s = (progress_state *)user;
    if (s->cancel_at > 0 && s->calls >= s->cancel_at) {
        s->called_after_cancel = 1;
    }
    ++s->calls;
    if (stage == NULL) {
        s->null_stage = 1;
    }
    if (!(fraction >= 0.0 && fraction <= 1.0)) {
        s->bad_fraction = 1;
    }
    if (s->cancel_at > 0 && s->calls == s->cancel_at) {
        s->cancelled_at = now_s();
        return 1;
    }
    return 0;
}

typedef struct {
    int empty_at_start; /* this thread's last error was "" before it failed */
    int own_failure;    /* and its own failure then set it */
} thread_result;

static void *other_thread(void *arg) {
    thread_result *res = (thread_result *)arg;
    /* The main thread has failed calls behind it; this thread has none. The strings are
     * thread-local and die with the thread: look at them here only. */
    res->empty_at_start = st_last_error()[0] == '\0';
    st_mesh *m = (st_mesh *)1;
    st_status s = st_mesh_read(NULL, &m);
    res->own_failure = s == ST_ERR_INVALID_ARGUMENT && m == NULL &&
                       strstr(st_last_error(), "path") != NULL;
    return NULL;
}

static void write_file(const char *path, const char *text) {
    FILE *f = fopen(path, "wb");
    if (f) {
        fputs(text, f);
        fclose(f);
    }
}

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: c_error_test SCRATCH_DIR MESH\n");
        return 2;
    }
    const char *scratch = argv[1];
    const char *mesh_path = argv[2];
    char path[4096];

    /* Version and an empty last error before any failure. */
    check(st_version() != NULL && strlen(st_version()) >= 5, "st_version is a version string");
    check(ST_ABI_VERSION == 1, "ST_ABI_VERSION is 1");
    check(st_last_error() != NULL && st_last_error()[0] == '\0',
          "st_last_error is empty before any failure");

    /* Every *_free accepts NULL. */
    st_mesh_free(NULL);
    st_params_free(NULL);
    st_report_free(NULL);
    check(1, "st_mesh_free, st_params_free, st_report_free accept NULL");

    /* NULL arguments. */
    st_mesh *m = (st_mesh *)1;
    check_fail(st_mesh_read(NULL, &m), ST_ERR_INVALID_ARGUMENT, "path", "st_mesh_read(NULL path)");
    check(m == NULL, "st_mesh_read clears *out on failure");
    check_fail(st_mesh_read(mesh_path, NULL), ST_ERR_INVALID_ARGUMENT, "out",
               "st_mesh_read(NULL out)");
    const double xyz[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    const uint32_t tet[12] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
    m = (st_mesh *)1;
    check_fail(st_mesh_from_arrays(NULL, 4, tet, 4, &m), ST_ERR_INVALID_ARGUMENT, "xyz",
               "st_mesh_from_arrays(NULL xyz)");
    check(m == NULL, "st_mesh_from_arrays clears *out on failure");
    check_fail(st_mesh_from_arrays(xyz, 4, NULL, 4, &m), ST_ERR_INVALID_ARGUMENT, "triangles",
               "st_mesh_from_arrays(NULL triangles)");
    check_fail(st_mesh_from_arrays(xyz, 4, tet, 4, NULL), ST_ERR_INVALID_ARGUMENT, "out",
               "st_mesh_from_arrays(NULL out)");
    check_fail(st_mesh_from_arrays(xyz, (size_t)-1, tet, 4, &m), ST_ERR_INVALID_ARGUMENT,
               "overflow", "st_mesh_from_arrays(n_vertices overflowing)");
    check(st_mesh_vertex_count(NULL) == 0 && st_mesh_triangle_count(NULL) == 0 &&
              st_mesh_positions(NULL) == NULL && st_mesh_triangles(NULL) == NULL,
          "st_mesh accessors answer 0/NULL for a NULL mesh");

    /* Invalid meshes. */
    const uint32_t bad_index[12] = {0, 2, 1, 0, 1, 3, 0, 3, 4, 1, 2, 3};
    check_fail(st_mesh_from_arrays(xyz, 4, bad_index, 4, &m), ST_ERR_INVALID_MESH, "triangle 2",
               "triangle index out of range");
    check(m == NULL, "no mesh for an out-of-range index");
    double nan_xyz[12];
    memcpy(nan_xyz, xyz, sizeof xyz);
    nan_xyz[7] = nan("");
    check_fail(st_mesh_from_arrays(nan_xyz, 4, tet, 4, &m), ST_ERR_INVALID_MESH, "vertex 2",
               "NaN coordinate");
    nan_xyz[7] = INFINITY;
    check_fail(st_mesh_from_arrays(nan_xyz, 4, tet, 4, &m), ST_ERR_INVALID_MESH, "vertex 2",
               "infinite coordinate");
    check_fail(st_mesh_from_arrays(xyz, 4, NULL, 0, &m), ST_ERR_INVALID_MESH, "no triangles",
               "mesh without triangles");
    check_fail(st_mesh_from_arrays(NULL, 0, NULL, 0, &m), ST_ERR_INVALID_MESH, "no triangles",
               "empty mesh");

    /* Unreadable and malformed files. */
    snprintf(path, sizeof path, "%s/does-not-exist.obj", scratch);
    check_fail(st_mesh_read(path, &m), ST_ERR_IO, "does-not-exist.obj", "missing file");
    check(m == NULL, "no mesh for a missing file");
    check_fail(st_mesh_read(scratch, &m), ST_ERR_IO, scratch, "a directory is not readable");
    snprintf(path, sizeof path, "%s/garbage.off", scratch);
    write_file(path, "OFF\n3 1 0\n0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n");
    check_fail(st_mesh_read(path, &m), ST_ERR_PARSE, "garbage.off", "malformed OFF is a parse error");
    snprintf(path, sizeof path, "%s/empty.stl", scratch);
    write_file(path, "");
    check_fail(st_mesh_read(path, &m), ST_ERR_PARSE, "empty", "empty file is a parse error");
    snprintf(path, sizeof path, "%s/range.obj", scratch);
    write_file(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
    st_status s = st_mesh_read(path, &m);
    check(s == ST_ERR_PARSE || s == ST_ERR_INVALID_MESH, "OBJ face naming a missing vertex fails");
    check(m == NULL, "no mesh for it");

    /* Parameters: NULL and out-of-range values, which leave the parameters unchanged. */
    check_fail(st_params_set_eigenpairs(NULL, 10), ST_ERR_INVALID_ARGUMENT, "params",
               "setter with NULL params");
    check_fail(st_params_set_time_range(NULL, 0.1, 1, 0.1), ST_ERR_INVALID_ARGUMENT, "params",
               "st_params_set_time_range(NULL)");
    check_fail(st_params_set_mu(NULL, 1), ST_ERR_INVALID_ARGUMENT, "params", "st_params_set_mu(NULL)");
    check_fail(st_params_set_eigen_tol(NULL, 1e-6), ST_ERR_INVALID_ARGUMENT, "params",
               "st_params_set_eigen_tol(NULL)");
    check_fail(st_params_set_similarity(NULL, 0.5), ST_ERR_INVALID_ARGUMENT, "params",
               "st_params_set_similarity(NULL)");
    check_fail(st_params_set_similarity_levels(NULL, NULL, 0), ST_ERR_INVALID_ARGUMENT, "params",
               "st_params_set_similarity_levels(NULL)");
    check_fail(st_params_set_edge_length(NULL, 1), ST_ERR_INVALID_ARGUMENT, "params",
               "st_params_set_edge_length(NULL)");
    check_fail(st_params_set_refine(NULL, ST_REFINE_NEVER), ST_ERR_INVALID_ARGUMENT, "params",
               "st_params_set_refine(NULL)");
    check_fail(st_params_set_intrinsic_delaunay(NULL, false), ST_ERR_INVALID_ARGUMENT, "params",
               "st_params_set_intrinsic_delaunay(NULL)");
    check_fail(st_params_set_seed(NULL, 1), ST_ERR_INVALID_ARGUMENT, "params",
               "st_params_set_seed(NULL)");
    check_fail(st_params_set_region(NULL, NULL, 0), ST_ERR_INVALID_ARGUMENT, "params",
               "st_params_set_region(NULL)");
    st_params *p = st_params_default();
    check(p != NULL, "st_params_default");
    check_fail(st_params_set_eigenpairs(p, 0), ST_ERR_INVALID_ARGUMENT, "eigenpairs", "0 eigenpairs");
    check_fail(st_params_set_time_range(p, 1.0, 0.5, 0.01), ST_ERR_INVALID_ARGUMENT, "t_min",
               "reversed time range");
    check_fail(st_params_set_time_range(p, 0.001, 1.0, 0.0), ST_ERR_INVALID_ARGUMENT, "t_step",
               "zero time step");
    check_fail(st_params_set_mu(p, nan("")), ST_ERR_INVALID_ARGUMENT, "mu", "NaN mu");
    check_fail(st_params_set_eigen_tol(p, 0.0), ST_ERR_INVALID_ARGUMENT, "eigen_tol",
               "zero eigen tolerance");
    check_fail(st_params_set_eigen_tol(p, nan("")), ST_ERR_INVALID_ARGUMENT, "eigen_tol",
               "NaN eigen tolerance");
    check_fail(st_params_set_similarity(p, 1.5), ST_ERR_INVALID_ARGUMENT, "similarity",
               "similarity above 1");
    const double levels[2] = {0.8, 0.0};
    check_fail(st_params_set_similarity_levels(p, levels, 2), ST_ERR_INVALID_ARGUMENT, "similarity",
               "similarity level 0");
    check_fail(st_params_set_similarity_levels(p, NULL, 3), ST_ERR_INVALID_ARGUMENT, "levels",
               "NULL levels with a count");
    check_fail(st_params_set_edge_length(p, -1.0), ST_ERR_INVALID_ARGUMENT, "edge_length",
               "negative edge length");
    check_fail(st_params_set_refine(p, 7), ST_ERR_INVALID_ARGUMENT, "st_refine", "refine 7");
    check_fail(st_params_set_region(p, NULL, 5), ST_ERR_INVALID_ARGUMENT, "vertices",
               "NULL region with a count");
    const uint32_t one = 0;
    check_fail(st_params_set_region(p, &one, 0), ST_ERR_INVALID_ARGUMENT, "empty region",
               "empty non-NULL region");
    check(st_params_set_eigenpairs(p, 16) == ST_OK && st_params_set_seed(p, 42) == ST_OK &&
              st_params_set_refine(p, ST_REFINE_NEVER) == ST_OK &&
              st_params_set_intrinsic_delaunay(p, true) == ST_OK &&
              st_params_set_edge_length(p, 0.0) == ST_OK &&
              st_params_set_time_range(p, 0.001, 1.0, 0.01) == ST_OK &&
              st_params_set_mu(p, 4.0) == ST_OK && st_params_set_similarity(p, 0.85) == ST_OK &&
              st_params_set_eigen_tol(p, 1e-8) == ST_OK,
          "valid setters succeed");

    /* A real mesh, read by the library. */
    m = NULL;
    check(st_mesh_read(mesh_path, &m) == ST_OK && m != NULL, "st_mesh_read of the test mesh");
    if (m == NULL) {
        printf("# cannot go on without the mesh\n");
        st_params_free(p);
        return 1;
    }
    size_t nv = st_mesh_vertex_count(m);
    check(nv > 0 && st_mesh_triangle_count(m) > 0 && st_mesh_positions(m) != NULL &&
              st_mesh_triangles(m) != NULL,
          "mesh accessors");

    /* st_recognize: NULL arguments, a region outside the mesh. */
    st_report *r = (st_report *)1;
    check_fail(st_recognize(NULL, p, NULL, NULL, &r), ST_ERR_INVALID_ARGUMENT, "mesh",
               "st_recognize(NULL mesh)");
    check(r == NULL, "st_recognize clears *out on failure");
    check_fail(st_recognize(m, p, NULL, NULL, NULL), ST_ERR_INVALID_ARGUMENT, "out",
               "st_recognize(NULL out)");
    uint32_t outside[2] = {0, (uint32_t)nv};
    check(st_params_set_region(p, outside, 2) == ST_OK, "region set (checked later)");
    check_fail(st_recognize(m, p, NULL, NULL, &r), ST_ERR_INVALID_ARGUMENT, "region",
               "region naming a vertex outside the mesh");
    check(st_params_set_region(p, NULL, 0) == ST_OK, "region cleared");

    /* A full run, counting progress calls. */
    progress_state full = {0, 0, 0, 0.0, 0, 0};
    r = NULL;
    s = st_recognize(m, p, progress, &full, &r);
    check(s == ST_OK && r != NULL, "st_recognize succeeds");
    check(full.calls >= 1, "progress is reported");
    check(!full.bad_fraction && !full.null_stage, "progress fractions in [0, 1], stage names given");
    printf("# a full run reported progress %ld times\n", full.calls);
    if (r != NULL) {
        size_t n = st_report_feature_count(r);
        const int32_t *labels = NULL;
        size_t nl = 0;
        check(st_report_labels(r, &labels, &nl) == ST_OK && nl == nv && labels != NULL,
              "one label per input vertex");
        check(st_report_input_vertex_count(r) == nv, "st_report_input_vertex_count");
        st_feature_kind kind;
        double d[3], h;
        bool through;
        size_t count;
        const uint32_t *verts;
        check_fail(st_report_feature_kind(r, n, &kind), ST_ERR_INVALID_ARGUMENT, "does not exist",
                   "feature index out of range: kind");
        check_fail(st_report_feature_direction(r, n, d), ST_ERR_INVALID_ARGUMENT, "does not exist",
                   "feature index out of range: direction");
        check_fail(st_report_feature_height(r, n + 5, &h), ST_ERR_INVALID_ARGUMENT,
                   "does not exist", "feature index out of range: height");
        check_fail(st_report_feature_through(r, n, &through), ST_ERR_INVALID_ARGUMENT,
                   "does not exist", "feature index out of range: through");
        check_fail(st_report_feature_vertex_count(r, n, &count), ST_ERR_INVALID_ARGUMENT,
                   "does not exist", "feature index out of range: vertex count");
        check_fail(st_report_feature_vertices(r, n, &verts, &count), ST_ERR_INVALID_ARGUMENT,
                   "does not exist", "feature index out of range: vertices");
        check(st_report_feature_kind_name(r, n) == NULL && st_report_feature_shape(r, n) == NULL,
              "string accessors answer NULL out of range");
        /* The optional machining fields: out of range, a bad role, NULL outs. */
        st_feature_class cls;
        st_hole_type ht;
        st_hole_bottom hb;
        uint32_t ends;
        bool known;
        check_fail(st_report_feature_class(r, n, &cls, &known), ST_ERR_INVALID_ARGUMENT,
                   "does not exist", "feature index out of range: class");
        check_fail(st_report_feature_open_ends(r, n, &ends, &known), ST_ERR_INVALID_ARGUMENT,
                   "does not exist", "feature index out of range: open ends");
        check_fail(st_report_feature_hole(r, n, &ht, &hb, &h, &h, &known),
                   ST_ERR_INVALID_ARGUMENT, "does not exist", "feature index out of range: hole");
        check_fail(st_report_feature_edge_blend(r, n, &h, &h, &h, &known),
                   ST_ERR_INVALID_ARGUMENT, "does not exist",
                   "feature index out of range: edge blend");
        check(st_report_feature_class_name(r, n) == NULL &&
                  st_report_feature_hole_type_name(r, n) == NULL &&
                  st_report_feature_hole_standard(r, n) == NULL,
              "machining string accessors answer NULL out of range");
        check_fail(st_report_feature_triangles(r, 0, ST_ROLE_BLEND + 1, &verts, &count),
                   ST_ERR_INVALID_ARGUMENT, "st_triangle_role", "a triangle role out of the enum");
        check_fail(st_report_base_triangles(r, ST_BASE_END + 1, &verts, &count),
                   ST_ERR_INVALID_ARGUMENT, "st_base_role", "a base role out of the enum");
        check_fail(st_report_feature_class(r, 0, &cls, NULL), ST_ERR_INVALID_ARGUMENT, "known",
                   "NULL known");
        const size_t *members;
        check_fail(st_report_pattern_features(r, (size_t)-1, &members, &count, &count),
                   ST_ERR_INVALID_ARGUMENT, "does not exist", "pattern index out of range");
        check_fail(st_report_feature_direction(r, 0, NULL), ST_ERR_INVALID_ARGUMENT, "direction",
                   "NULL direction");
        check_fail(st_report_labels(r, NULL, &nl), ST_ERR_INVALID_ARGUMENT, "labels", "NULL labels");
        const char *json = st_report_json(r);
        check(json != NULL && strstr(json, "\"shape-terra/report/v1\"") != NULL,
              "st_report_json is report-v1");
        st_report_free(r);
    }
    check(st_report_json(NULL) == NULL && st_report_feature_count(NULL) == 0,
          "report accessors answer NULL/0 for a NULL report");
    check_fail(st_report_feature_kind(NULL, 0, NULL), ST_ERR_INVALID_ARGUMENT, "report",
               "st_report_feature_kind(NULL report)");
    {
        st_report *back = (st_report *)1;
        check_fail(st_report_from_json(NULL, &back), ST_ERR_INVALID_ARGUMENT, "json",
                   "st_report_from_json(NULL json)");
        check(back == NULL, "st_report_from_json clears *out on failure");
        back = (st_report *)1;
        check_fail(st_report_from_json("{\"schema\": 1}", &back), ST_ERR_PARSE,
                   "not a report-v1 document", "st_report_from_json of text that is no report");
        check(back == NULL, "no report from text that is no report");
    }
    {
        st_base_kind bk;
        double dir[3], height;
        bool has;
        check_fail(st_report_base(NULL, &bk, dir, &height, &has), ST_ERR_INVALID_ARGUMENT,
                   "report", "st_report_base(NULL report)");
        check(st_report_base_kind_name(NULL) == NULL && st_report_base_shape(NULL) == NULL,
              "base strings answer NULL for a NULL report");
    }

    /* Cancel from the callback at several points of the run: the run stops with
     * ST_ERR_CANCELLED, no report, and the callback is not called again. */
    long points[6] = {1, 2, full.calls / 4, full.calls / 2, full.calls - 1, full.calls};
    double worst = 0.0;
    for (int i = 0; i < 6; ++i) {
        int seen_before = 0;
        for (int j = 0; j < i; ++j) {
            seen_before |= points[j] == points[i];
        }
        if (points[i] < 1 || points[i] > full.calls || seen_before) {
            continue;
        }
        progress_state c = {0, points[i], 0, 0.0, 0, 0};
        r = (st_report *)1;
        s = st_recognize(m, p, progress, &c, &r);
        double latency = c.cancelled_at > 0.0 ? now_s() - c.cancelled_at : 0.0;
        if (latency > worst) {
            worst = latency;
        }
        char what[128];
        snprintf(what, sizeof what, "cancel at progress call %ld of %ld", points[i], full.calls);
        check_fail(s, ST_ERR_CANCELLED, "cancel", what);
        check(r == NULL && !c.called_after_cancel, "no report, no call after cancelling");
        if (r != NULL && r != (st_report *)1) {
            st_report_free(r); /* only when the check above failed */
        }
    }
    printf("# cancellation: at most %.3f ms from the callback's return to st_recognize's\n",
           1e3 * worst);

    /* A caught panic, and the thread-locality of the last error. */
    check_fail(st_test_panic_boundary(), ST_ERR_INTERNAL, "panic", "a panic becomes ST_ERR_INTERNAL");
    thread_result res = {0, 0};
    pthread_t t;
    pthread_create(&t, NULL, other_thread, &res);
    pthread_join(t, NULL);
    check(res.empty_at_start, "another thread starts with an empty last error");
    check(res.own_failure, "another thread's failure sets its own last error");
    check(strstr(st_last_error(), "panic") != NULL,
          "this thread's last error is untouched by the other thread's failure");

    st_mesh_free(m);
    st_params_free(p);
    printf("1..%d\n", checks);
    if (failures) {
        printf("# %d of %d checks failed\n", failures, checks);
        return 1;
    }
    return 0;
}
