/*
 * Query a compliance map from C the way a force controller does: open it once, then one
 * comply_map_query per control period, and report the latency percentiles.
 *
 *   cargo build --release -p comply-c
 *   cc -O2 -Iinclude examples/c/query.c -Ltarget/release -lcomply_c \
 *      -Wl,-rpath,"$PWD/target/release" -lm -o target/query-c
 *
 *   target/query-c MAP.cmap [N] [HZ]    N queries (default 100000) of wrenches near the map's
 *                                       own, back to back, or paced at HZ per second (1000: a
 *                                       1 kHz loop); prints p50/p99/max latency.
 *   target/query-c MAP.cmap --wrenches FILE
 *                                       one JSON line per wrench of FILE (six numbers a line),
 *                                       with the keys and values of `comply query --json`.
 *
 * Exit status: 0, or 2 when the map cannot be opened (the message on stderr), 1 on a failed query.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "comply.h"

static int64_t now_ns(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (int64_t)t.tv_sec * 1000000000 + t.tv_nsec;
}

static int compare_i64(const void *a, const void *b) {
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

static const char *command_name(ComplyCommand c) {
    switch (c) {
    case COMPLY_TRANSITION: return "transition";
    case COMPLY_TRACK: return "track";
    case COMPLY_HOLD: return "hold";
    default: return "unrecoverable";
    }
}

/* One answer as `comply query --json` prints it (numbers with 17 significant digits, so that
 * each reads back as the same double). */
static void print_json(const ComplyMap *map, const ComplyHit *h) {
    if (!h->found) {
        printf("{\"velocity\":null,\"state\":null,\"key\":null,\"distance\":null,\"ambiguous\":false,"
               "\"inside\":false,\"cone\":false,\"resolution\":null,\"command\":null,\"next\":null,"
               "\"candidates\":[]}\n");
        return;
    }
    printf("{\"velocity\":");
    if (h->has_twist) {
        printf("[");
        for (int k = 0; k < 6; k++) printf("%s%.17g", k ? "," : "", h->twist[k]);
        printf("]");
    } else {
        printf("null");
    }
    printf(",\"state\":%u,\"key\":\"%s\",\"distance\":%.17g,\"ambiguous\":%s,\"inside\":%s,"
           "\"cone\":%s,\"resolution\":",
           h->state, h->key, h->distance, h->ambiguous ? "true" : "false",
           h->inside ? "true" : "false", h->cone ? "true" : "false");
    if (h->resolution == COMPLY_RESOLUTION_JOINT) printf("\"joint\"");
    else if (h->resolution == COMPLY_RESOLUTION_MAJORITY) printf("\"majority\"");
    else if (h->resolution == COMPLY_RESOLUTION_SIMPLEST) printf("\"simplest\"");
    else printf("null");
    printf(",\"command\":\"%s\",\"next\":", command_name(h->command));
    if (h->next == UINT32_MAX) printf("null");
    else printf("%u", h->next);
    printf(",\"candidates\":[");
    for (uint32_t k = 0; k < h->candidate_count; k++)
        printf("%s{\"state\":%u,\"key\":\"%s\",\"weight\":%.17g}", k ? "," : "",
               h->candidate_states[k], comply_map_key(map, h->candidate_states[k]),
               h->candidate_weights[k]);
    printf("]}\n");
}

static int answer_file(const ComplyMap *map, const char *file) {
    FILE *f = fopen(file, "r");
    if (!f) {
        perror(file);
        return 2;
    }
    double w[6];
    ComplyHit hit;
    while (fscanf(f, "%lf %lf %lf %lf %lf %lf", &w[0], &w[1], &w[2], &w[3], &w[4], &w[5]) == 6) {
        ComplyStatus s = comply_map_query(map, w, &hit);
        if (s != COMPLY_OK && s != COMPLY_NO_ENTRY) {
            fprintf(stderr, "comply_map_query: status %d\n", (int)s);
            fclose(f);
            return 1;
        }
        print_json(map, &hit);
    }
    fclose(f);
    return 0;
}

/* xorshift32 in [-1, 1]: the same noise as examples/query_loop.rs, so the latencies compare. */
static uint32_t rng_state = 0x9e3779b9u;
static double noise(void) {
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 17;
    rng_state ^= rng_state << 5;
    return 2.0 * ((double)rng_state / (double)UINT32_MAX) - 1.0;
}

static int timed_loop(const ComplyMap *map, size_t n, double hz) {
    size_t points = comply_map_points(map);
    if (points == 0) {
        fprintf(stderr, "the map has no points\n");
        return 1;
    }
    /* Wrenches near the map's representative wrenches, as examples/query_loop.rs makes them:
     * each scaled coordinate [f; m/L] moved by up to r/sqrt(6), r the sensor radius, so that the
     * error stays within the sensor ball; made before the loop. */
    double length_scale, radius;
    comply_map_scales(map, &length_scale, &radius);
    double step = radius / sqrt(6.0);
    double (*wrenches)[6] = malloc(n * sizeof *wrenches);
    int64_t *latency = malloc(n * sizeof *latency);
    if (!wrenches || !latency) {
        fprintf(stderr, "out of memory\n");
        return 1;
    }
    for (size_t i = 0; i < n; i++) {
        uint32_t state;
        comply_map_point(map, i % points, wrenches[i], &state);
        for (int k = 0; k < 6; k++) wrenches[i][k] += noise() * step * (k < 3 ? 1.0 : length_scale);
    }
    ComplyHit hit;
    size_t with_twist = 0;
    int64_t period = hz > 0 ? (int64_t)(1e9 / hz) : 0;
    struct timespec next;
    clock_gettime(CLOCK_MONOTONIC, &next);
    for (size_t i = 0; i < n; i++) {
        if (period) { /* the control period: sleep to the next tick, then read the sensor */
            next.tv_nsec += period;
            while (next.tv_nsec >= 1000000000) { next.tv_nsec -= 1000000000; next.tv_sec++; }
            clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, NULL);
        }
        int64_t t0 = now_ns();
        ComplyStatus s = comply_map_query(map, wrenches[i], &hit);
        latency[i] = now_ns() - t0;
        if (s < 0) {
            fprintf(stderr, "comply_map_query: status %d\n", (int)s);
            return 1;
        }
        with_twist += hit.found && hit.has_twist;
    }
    qsort(latency, n, sizeof *latency, compare_i64);
    printf("%zu queries (%s): %zu with a twist; latency p50 %.3f us, p99 %.3f us, max %.3f us\n", n,
           period ? "paced" : "back to back", with_twist, latency[(n - 1) / 2] / 1e3,
           latency[(size_t)((n - 1) * 0.99)] / 1e3, latency[n - 1] / 1e3);
    free(wrenches);
    free(latency);
    return 0;
}

int main(int argc, char **argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: %s MAP.cmap [N [HZ]] | MAP.cmap --wrenches FILE\n", argv[0]);
        return 2;
    }
    char err[512];
    ComplyMap *map = comply_map_open(argv[1], err, sizeof err);
    if (!map) {
        fprintf(stderr, "error: %s\n", err);
        return 2;
    }
    int rc;
    if (argc >= 4 && strcmp(argv[2], "--wrenches") == 0) {
        rc = answer_file(map, argv[3]);
    } else {
        size_t n = argc >= 3 ? strtoul(argv[2], NULL, 10) : 100000;
        double hz = argc >= 4 ? strtod(argv[3], NULL) : 0.0;
        if (n == 0) n = 1;
        fprintf(stderr, "comply %s: %zu queries of %s\n", comply_version(), n, argv[1]);
        rc = timed_loop(map, n, hz);
    }
    comply_map_close(map);
    return rc;
}
