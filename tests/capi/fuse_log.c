/* `contactfuse fuse LOG -o OUT [--events]` written against the C API alone, in C99: reads a fuse log
 * record by record, fuses its clouds and writes each frame the CLI would write. CTest runs it on the
 * shipped sample and compares its output with the CLI's, byte for byte (capi_matches_cli.cmake).
 *
 *   fuse_log LOG OUT [--events]
 */
#include <stdio.h>
#include <string.h>

#include "contactfuse/contactfuse.h"

int main(int argc, char** argv) {
  if (argc < 3 || argc > 4 || (argc == 4 && strcmp(argv[3], "--events") != 0)) {
    fprintf(stderr, "usage: %s LOG OUT [--events]\n", argv[0]);
    return 2;
  }
  const int events = argc == 4;
  cf_config config;
  cf_config_default(&config);
  config.tracking = events;
  cf_integrator* fuser = NULL;
  cf_log* log = NULL;
  if (cf_integrator_create(&config, &fuser) != CF_OK || cf_log_open(argv[1], &log) != CF_OK) {
    fprintf(stderr, "%s\n", cf_last_error());
    cf_integrator_destroy(fuser);
    return 1;
  }
  FILE* out = fopen(argv[2], "wb");
  if (out == NULL) {
    fprintf(stderr, "%s: cannot open for writing\n", argv[2]);
    cf_log_close(log);
    cf_integrator_destroy(fuser);
    return 1;
  }
  int failed = 0;
  for (;;) {
    cf_record record;
    int has_record = 0;
    cf_status status = cf_log_next(log, &record, &has_record);
    if (status != CF_OK) { /* a malformed record: reported and skipped, as the CLI does */
      fprintf(stderr, "%s\n", cf_last_error());
      failed = 1;
      if (status == CF_IO_ERROR) break;
      continue;
    }
    if (!has_record) break;
    int frame_ready = 0;
    switch (record.kind) {
      case CF_RECORD_HEADER: status = cf_declare_sources(fuser, record.sources, record.source_count); break;
      case CF_RECORD_DETACH: status = cf_detach(fuser, record.cloud.source, record.cloud.t_s); break;
      case CF_RECORD_CLOUD: status = cf_add_cloud(fuser, &record.cloud, &frame_ready); break;
    }
    if (status != CF_OK) {
      fprintf(stderr, "%s:%lu: %s\n", argv[1], (unsigned long)record.line, cf_last_error());
      failed = 1;
      continue;
    }
    if (frame_ready) {
      const char* text = NULL;
      size_t length = 0;
      if (cf_frame_json(fuser, events, &text, &length) != CF_OK || fwrite(text, 1, length, out) != length) {
        fprintf(stderr, "%s: cannot write the frame\n", argv[2]);
        failed = 1;
        break;
      }
    }
  }
  if (fclose(out) != 0) failed = 1;
  cf_log_close(log);
  cf_integrator_destroy(fuser);
  return failed;
}
