/* A C frontend linking the installed contactfuse::c (libcontactfuse.so): one cloud in, one contact out. */
#include <contactfuse/contactfuse.h>

#include <stdio.h>
#include <string.h>

int main(void) {
  cf_config config;
  cf_config_default(&config);
  cf_integrator* fuser = NULL;
  if (cf_integrator_create(&config, &fuser) != CF_OK) return 1;
  const double x[] = {0.42}, y[] = {0.10}, z[] = {0.30}, p[] = {0.5};
  cf_cloud cloud;
  memset(&cloud, 0, sizeof cloud);
  cloud.source = "tactile";
  cloud.t_s = 0.25;
  cloud.type = CF_REGULAR;
  cloud.size = 1;
  cloud.x_m = x, cloud.y_m = y, cloud.z_m = z, cloud.likelihood = p;
  int ready = 0;
  if (cf_add_cloud(fuser, &cloud, &ready) != CF_OK || !ready) return 1;
  const size_t n = cf_frame_contact_count(fuser);
  printf("C API %s: %zu contact\n", cf_version(), n);
  cf_integrator_destroy(fuser);
  return n == 1 ? 0 : 1;
}
