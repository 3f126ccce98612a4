/* Encodes a small grid with the height-field method through the installed C API, decodes it and
 * prints the point counts; exit status 0 on success. */
#include <stdio.h>
#include <string.h>

#include "hfdraco/hfdraco_c.h"

int main(void) {
  static float xyz[3 * 900];
  for (int i = 0; i < 900; ++i) {
    xyz[3 * i] = (float)(i % 30);
    xyz[3 * i + 1] = (float)(i / 30);
    xyz[3 * i + 2] = (float)((i % 7) * 0.05);
  }
  hfdraco_point_cloud *cloud = NULL, *decoded = NULL;
  hfdraco_buffer *drc = NULL;
  if (hfdraco_point_cloud_create(xyz, 900, &cloud) != HFDRACO_OK ||
      hfdraco_encode(cloud, NULL, &drc, NULL) != HFDRACO_OK ||
      hfdraco_decode(hfdraco_buffer_data(drc), hfdraco_buffer_size(drc), &decoded) != HFDRACO_OK) {
    fprintf(stderr, "consumer: %s\n", hfdraco_last_error());
    return 1;
  }
  printf("consumer: hfdraco %s: 900 points -> %zu bytes -> %zu points (%s)\n", hfdraco_version(),
         hfdraco_buffer_size(drc), hfdraco_point_cloud_num_points(decoded),
         hfdraco_point_cloud_method(decoded));
  const int ok = strcmp(hfdraco_point_cloud_method(decoded), "heightfield") == 0 &&
                 hfdraco_point_cloud_num_points(decoded) > 0;
  hfdraco_point_cloud_destroy(decoded);
  hfdraco_buffer_destroy(drc);
  hfdraco_point_cloud_destroy(cloud);
  return ok ? 0 : 1;
}
