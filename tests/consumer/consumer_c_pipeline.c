/* A C robot loop linking the installed contactfuse::c_pipeline (libcontactfuse_pipeline.so): the
 * shipped robot, a step with a joint state and a wrench of 3 N along the sensor's z, then the step's
 * frames. Usage: consumer_c_pipeline ROBOT_DIR */
#include <contactfuse/pipeline.h>

#include <stdio.h>

int main(int argc, char** argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: %s ROBOT_DIR\n", argv[0]);
    return 2;
  }
  cf_pipeline* pipeline = NULL;
  if (cf_pipeline_create(argv[1], NULL, 1, 0, &pipeline) != CF_OK) {
    fprintf(stderr, "cf_pipeline_create: %s\n", cf_last_error());
    return 1;
  }
  size_t frames = 0, steps_with_frames = 0;
  for (int k = 0; k < 3; ++k) {
    cf_readings r;
    cf_readings_default(&r);
    r.t_s = 0.1 * k;
    r.has_wrench = 1;
    r.force_n[2] = k == 0 ? 0.0 : 3.0; /* the first reading contact-free */
    if (cf_pipeline_step(pipeline, &r, &frames) != CF_OK) {
      fprintf(stderr, "cf_pipeline_step: %s\n", cf_last_error());
      cf_pipeline_destroy(pipeline);
      return 1;
    }
    steps_with_frames += frames > 0;
  }
  /* A step back in time is refused, and says why. */
  cf_readings back;
  cf_readings_default(&back);
  back.t_s = 0.0;
  const int refused = cf_pipeline_step(pipeline, &back, &frames) == CF_INVALID_INPUT;
  printf("C pipeline %s: %zu of 3 steps gave frames; a step back refused: %s\n", cf_version(), steps_with_frames,
         refused ? cf_last_error() : "no");
  cf_pipeline_destroy(pipeline);
  return steps_with_frames > 0 && refused ? 0 : 1;
}
