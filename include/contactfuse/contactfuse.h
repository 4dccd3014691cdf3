/* contactfuse — the C API: an integrator behind opaque handles, for frontends in C, C++ or any
 * language with a C foreign-function interface (libcontactfuse.so).
 *
 *   cf_config config;             cf_config_default(&config);          documented defaults below
 *   cf_integrator* fuser;         cf_integrator_create(&config, &fuser);
 *   cf_declare_sources(fuser, names, 2);                               optional: who must report first
 *   cf_cloud cloud = {...};       cf_add_cloud(fuser, &cloud, &ready); ready = 1: a frame is out
 *   cf_frame_contact_count(fuser), cf_frame_contact(fuser, i, &c), cf_frame_json(fuser, 1, &text, &n)
 *   cf_integrator_destroy(fuser);
 *
 *   cf_log* log;  cf_log_open("clouds.jsonl", &log);  cf_log_next(log, &record)   a `fuse` log, record by record
 *                                                  (JSON Lines or .cfl; a .cfl log's arrays are its chunk's columns)
 *
 * Errors: every call that can fail returns a cf_status; CF_OK is 0. After a failure,
 * cf_last_error() returns the message (the same text the CLI prints), for the calling thread, until
 * that thread's next failing call. A call that fails has changed no state (a frame that could not
 * be built for lack of memory is the one exception: the cloud was fused, CF_FRAME_FAILED says so).
 * No C++ exception and no C++ type crosses this boundary.
 *
 * Ownership and lifetime: the caller owns what it creates (an integrator, a log) and frees it with the
 * matching destroy or close; NULL is accepted there. Every pointer the library returns into a frame
 * (source names, the JSON text) or a record (names, the cloud's arrays) stays valid until the next
 * call that takes the same handle non-const (cf_add_cloud, cf_detach, cf_take_frame, cf_frame_json,
 * cf_log_next, or destroy/close); copy what must outlive it. The cloud a caller passes in is only read during the
 * call: the arrays are not kept.
 *
 * Thread-safety: different handles may be used from different threads at once. One handle must not
 * be used by two threads at the same time (calls on one handle are not synchronised). An integrator
 * runs its own parallel stages on `threads` worker threads inside each call.
 *
 * The header compiles as C99 and as C++.
 */
#ifndef CONTACTFUSE_CONTACTFUSE_H
#define CONTACTFUSE_CONTACTFUSE_H

#include <stddef.h>
#include <stdint.h>

#if defined(_WIN32)
#define CF_API
#else
#define CF_API __attribute__((visibility("default")))
#endif

/* Nothing throws across the boundary; C++ callers see it in the declarations. */
#ifdef __cplusplus
#define CF_NOEXCEPT noexcept
#else
#define CF_NOEXCEPT
#endif

#ifdef __cplusplus
extern "C" {
#endif

typedef enum cf_status {
  CF_OK = 0,
  CF_INVALID_INPUT = 1, /* bad data: a malformed cloud or record, NaN, out of range, time going back */
  CF_INVALID_ARGUMENT = 2, /* a NULL handle or pointer, an index out of range */
  CF_OUT_OF_MEMORY = 3, /* nothing changed */
  CF_FRAME_FAILED = 4, /* the cloud was fused, but its frame could not be built (out of memory) */
  CF_IO_ERROR = 5, /* a log cannot be opened or read */
  CF_INTERNAL_ERROR = 6 /* anything else; the message says what */
} cf_status;

typedef enum cf_hypothesis_type { CF_REGULAR = 0, CF_SUPPORT = 1, CF_NULL = 2 } cf_hypothesis_type;

typedef enum cf_condensation { CF_CLUSTER = 0, CF_CENTROID = 1, CF_THRESHOLD = 2 } cf_condensation;

typedef enum cf_event_type { CF_STARTED = 0, CF_MOVED = 1, CF_ENDED = 2 } cf_event_type;

/* The integrator's settings; cf_config_default() gives the CLI's defaults. Always fill it with
 * cf_config_default() first, then set fields: the struct grows between minor versions while the
 * major version is 0 (0.2.0 added max_cloud_points and max_voxels, 0.3.0 max_contacts), so a program built against an
 * older header must be rebuilt; the library's soname carries MAJOR.MINOR until 1.0. */
typedef struct cf_config {
  double voxel_size_m; /* voxel edge [m], in [1e-6, 1e3]; default 0.005 (the seed's 5 mm) */
  double timeout_s; /* entries older than now - timeout are dropped [s], >= 0; default 1 */
  cf_condensation method; /* default CF_CLUSTER (the seed's experiments) */
  double threshold; /* tau in (0, 1]; 0 = the method's default (0.1 cluster/centroid, 0.6 threshold) */
  int tracking; /* 1: frames carry contact ids and events (`fuse --events`); default 0 */
  double track_radius_m; /* a contact continues a track this close [m]; default 0.02 */
  int end_after_frames; /* a track ends after this many frames without a contact, >= 1; default 1 */
  double move_threshold_m; /* moved: farther than this from the last reported position [m]; default 0.005 */
  int threads; /* worker threads of the parallel stages, in [0, 1024]; 0 = all cores (default) */
  /* Bounded memory: a cloud past either limit is refused (CF_INVALID_INPUT, nothing changed). */
  size_t max_cloud_points; /* points in one cloud, >= 1; default 2^24 */
  size_t max_voxels; /* voxels the space holds, in [1, 2^32 - 2]; default 2^22 (RELIABILITY.md) */
  /* contacts a frame reports, >= 1: the most massive; cf_frame_contacts_dropped() counts the rest;
   * default 1024 (RELIABILITY.md) */
  size_t max_contacts;
} cf_config;

/* One hypothesis cloud from one source at one time, as structure-of-arrays (`size` points). fx, fy,
 * fz are all NULL or all set. */
typedef struct cf_cloud {
  const char* source; /* generator id, non-empty */
  double t_s; /* log time [s] */
  cf_hypothesis_type type;
  int replace; /* 1: the source's earlier entries are removed first (fusion rule 7) */
  size_t size;
  const double* x_m;
  const double* y_m;
  const double* z_m;
  const double* likelihood; /* p in [0, 1] per point */
  const double* fx_n; /* optional force per point [N] */
  const double* fy_n;
  const double* fz_n;
} cf_cloud;

/* One condensed contact of the current frame (seed §4.6.2). */
typedef struct cf_contact {
  double position_m[3]; /* likelihood-weighted centre */
  double sigma_m; /* likelihood-weighted spread */
  double mass; /* sum of H */
  double likelihood; /* max H */
  size_t voxels;
  size_t source_count; /* names: cf_frame_contact_source() */
  int has_force;
  double force_n[3];
  int64_t id; /* track id; -1 when not tracked */
} cf_contact;

typedef struct cf_event {
  cf_event_type event;
  int64_t id;
  double position_m[3];
  double likelihood;
  size_t source_count; /* names: cf_frame_event_source() */
} cf_event;

typedef struct cf_integrator cf_integrator;
typedef struct cf_log cf_log;

/* The library's version, "MAJOR.MINOR.PATCH"; static storage. */
CF_API const char* cf_version(void) CF_NOEXCEPT;
/* The calling thread's last error message ("" if none); valid until that thread's next failing call. */
CF_API const char* cf_last_error(void) CF_NOEXCEPT;

CF_API void cf_config_default(cf_config* config) CF_NOEXCEPT;
CF_API cf_status cf_integrator_create(const cf_config* config, cf_integrator** out) CF_NOEXCEPT;
CF_API void cf_integrator_destroy(cf_integrator* integrator) CF_NOEXCEPT;

/* Makes these sources active (a log's header record). */
CF_API cf_status cf_declare_sources(cf_integrator* integrator, const char* const* names, size_t count) CF_NOEXCEPT;
/* Fuses one cloud; *frame_ready (may be NULL) is set to 1 when it completed a frame, else 0. */
CF_API cf_status cf_add_cloud(cf_integrator* integrator, const cf_cloud* cloud, int* frame_ready) CF_NOEXCEPT;
/* Unplugs an active source at t_s (fusion rule 6): the frame rule stops waiting for it. */
CF_API cf_status cf_detach(cf_integrator* integrator, const char* source, double t_s) CF_NOEXCEPT;
/* Condenses now, whether or not the frame rule is met: the result is the current frame. */
CF_API cf_status cf_take_frame(cf_integrator* integrator) CF_NOEXCEPT;

/* The current frame: the last one completed or taken (empty at time 0 before any). */
CF_API double cf_frame_time(const cf_integrator* integrator) CF_NOEXCEPT;
CF_API size_t cf_frame_contact_count(const cf_integrator* integrator) CF_NOEXCEPT;
/* Contacts the frame left out past its limit of 1024 (the least massive; the C++ max_contacts). */
CF_API size_t cf_frame_contacts_dropped(const cf_integrator* integrator) CF_NOEXCEPT;
CF_API cf_status cf_frame_contact(const cf_integrator* integrator, size_t i, cf_contact* out) CF_NOEXCEPT;
CF_API const char* cf_frame_contact_source(const cf_integrator* integrator, size_t contact, size_t k) CF_NOEXCEPT;
CF_API size_t cf_frame_event_count(const cf_integrator* integrator) CF_NOEXCEPT;
CF_API cf_status cf_frame_event(const cf_integrator* integrator, size_t i, cf_event* out) CF_NOEXCEPT;
CF_API const char* cf_frame_event_source(const cf_integrator* integrator, size_t event, size_t k) CF_NOEXCEPT;
/* The frame as the line `contactfuse fuse` writes (newline included), events when with_events. */
CF_API cf_status cf_frame_json(cf_integrator* integrator, int with_events, const char** text,
                               size_t* length) CF_NOEXCEPT;

/* A `fuse` log (JSON Lines, docs/formats.md), read record by record. */
typedef enum cf_record_kind { CF_RECORD_HEADER = 0, CF_RECORD_CLOUD = 1, CF_RECORD_DETACH = 2 } cf_record_kind;
typedef struct cf_record {
  cf_record_kind kind;
  size_t line; /* 1-based line of the record in the log */
  size_t source_count; /* header: the declared sources */
  const char* const* sources;
  cf_cloud cloud; /* cloud: the whole cloud; detach: source and t_s */
} cf_record;

CF_API cf_status cf_log_open(const char* path, cf_log** out) CF_NOEXCEPT;
CF_API void cf_log_close(cf_log* log) CF_NOEXCEPT;
/* The next record: CF_OK and *has_record = 1, or CF_OK and 0 at the end. A malformed record returns
 * CF_INVALID_INPUT with "PATH:LINE: reason" ("PATH: chunk N (byte O): reason" in a .cfl log) and is
 * skipped: the next call reads on after it. A damaged .cfl log returns CF_INVALID_INPUT once with
 * "PATH: byte O, chunk N: why", then ends. record->line is the line, or the chunk of a .cfl log. */
CF_API cf_status cf_log_next(cf_log* log, cf_record* record, int* has_record) CF_NOEXCEPT;

#ifdef __cplusplus
}
#endif

#endif /* CONTACTFUSE_CONTACTFUSE_H */
