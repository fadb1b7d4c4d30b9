/* A small Eclipse Cyclone DDS (C API) peer of a pomnet room, built at test
 * time from pomnet's own IDL (idlc -l c). It subscribes to pomnet/detections
 * and pomnet/silhouettes in the room's partition and, with --tag, publishes
 * a UwbReading for that tag every 100 ms. At the end it prints
 *   silhouettes N
 *   detections N
 *   tagged N        (detection sets holding a detection with that tag)
 * and exits 0; 1 on a setup failure, 2 on bad arguments.
 *
 * What an integrator needs (deploy/LAN.md): topic names "pomnet/..." with
 * the scoped type names ("pomnet::Detections", which idlc registers too),
 * XCDR1 final types (idlc -x final; no type information: idlc -t), the
 * partition "pomnet.room.<room id>" on the publisher and subscriber, and
 * QoS compatible with pomnet's: readers of sensor streams best effort,
 * readers of results reliable or best effort, volatile.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dds/dds.h"
#include "Detections.h"
#include "Silhouette.h"
#include "UwbReading.h"

static int64_t now_ns(void) {
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return (int64_t)ts.tv_sec * 1000000000LL + ts.tv_nsec;
}

static void usage(void) {
  fprintf(stderr,
          "usage: pomnet_cyclone_peer --room ID [--domain N] [--seconds S] [--tag ID --x X --y Y]\n");
}

int main(int argc, char** argv) {
  const char* room = NULL;
  const char* tag = NULL;
  int domain = 0;
  double seconds = 5.0, x = 0.0, y = 0.0;
  for (int i = 1; i < argc; ++i) {
    if (i + 1 >= argc) { usage(); return 2; }
    if (!strcmp(argv[i], "--room")) room = argv[++i];
    else if (!strcmp(argv[i], "--domain")) domain = atoi(argv[++i]);
    else if (!strcmp(argv[i], "--seconds")) seconds = atof(argv[++i]);
    else if (!strcmp(argv[i], "--tag")) tag = argv[++i];
    else if (!strcmp(argv[i], "--x")) x = atof(argv[++i]);
    else if (!strcmp(argv[i], "--y")) y = atof(argv[++i]);
    else { usage(); return 2; }
  }
  if (!room) { usage(); return 2; }

  char partition[256];
  snprintf(partition, sizeof partition, "pomnet.room.%s", room);

  const dds_entity_t participant = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  if (participant < 0) { fprintf(stderr, "dds_create_participant: %s\n", dds_strretcode(-participant)); return 1; }

  dds_qos_t* pq = dds_create_qos();
  dds_qset_partition1(pq, partition);
  const dds_entity_t subscriber = dds_create_subscriber(participant, pq, NULL);
  const dds_entity_t publisher = dds_create_publisher(participant, pq, NULL);
  dds_delete_qos(pq);

  /* Topic names and type names exactly as pomnet's (topics.hpp). */
  const dds_entity_t t_det = dds_create_topic(participant, &pomnet_Detections_desc, "pomnet/detections", NULL, NULL);
  const dds_entity_t t_sil = dds_create_topic(participant, &pomnet_Silhouette_desc, "pomnet/silhouettes", NULL, NULL);
  const dds_entity_t t_uwb = dds_create_topic(participant, &pomnet_UwbReading_desc, "pomnet/uwb", NULL, NULL);
  if (subscriber < 0 || publisher < 0 || t_det < 0 || t_sil < 0 || t_uwb < 0) {
    fprintf(stderr, "DDS setup failed\n");
    return 1;
  }

  dds_qos_t* reliable = dds_create_qos();
  dds_qset_reliability(reliable, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(reliable, DDS_HISTORY_KEEP_LAST, 8);
  /* pomnet's occupancy/detections writers are EXCLUSIVE (a standby fusion
     server has a lower strength): a SHARED reader would not match them.
     Liveliness: Cyclone's default request (automatic, infinite lease)
     accepts their 1 s lease. */
  dds_qset_ownership(reliable, DDS_OWNERSHIP_EXCLUSIVE);
  dds_qos_t* best_effort = dds_create_qos();
  dds_qset_reliability(best_effort, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(best_effort, DDS_HISTORY_KEEP_LAST, 16);

  const dds_entity_t r_det = dds_create_reader(subscriber, t_det, reliable, NULL);
  const dds_entity_t r_sil = dds_create_reader(subscriber, t_sil, best_effort, NULL);
  const dds_entity_t w_uwb = tag ? dds_create_writer(publisher, t_uwb, best_effort, NULL) : 0;
  dds_delete_qos(reliable);
  dds_delete_qos(best_effort);
  if (r_det < 0 || r_sil < 0 || w_uwb < 0) {
    fprintf(stderr, "DDS reader/writer setup failed\n");
    return 1;
  }

  long n_det = 0, n_sil = 0, n_tagged = 0;
  void* samples[16] = {0};
  dds_sample_info_t infos[16];
  const int64_t end = now_ns() + (int64_t)(seconds * 1e9);
  int64_t next_uwb = 0;
  while (now_ns() < end) {
    if (tag && now_ns() >= next_uwb) {
      pomnet_UwbReading r;
      memset(&r, 0, sizeof r);
      r.room = (char*)room;
      r.tag = (char*)tag;
      r.schema_version = 1;
      r.capture_time_ns = now_ns();
      r.x = x;
      r.y = y;
      r.z = 1.0;
      r.sigma = 0.2;
      r.quality = 1.0f;
      r.person = (char*)"";
      dds_write(w_uwb, &r);
      next_uwb = now_ns() + 100000000LL;
    }
    int n = dds_take(r_det, samples, infos, 16, 16);
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const pomnet_Detections* d = (const pomnet_Detections*)samples[i];
      ++n_det;
      for (uint32_t k = 0; k < d->detections._length; ++k) {
        if (tag && d->detections._buffer[k].tag && !strcmp(d->detections._buffer[k].tag, tag)) {
          ++n_tagged;
          break;
        }
      }
    }
    if (n > 0) dds_return_loan(r_det, samples, n);
    n = dds_take(r_sil, samples, infos, 16, 16);
    for (int i = 0; i < n; ++i)
      if (infos[i].valid_data) ++n_sil;
    if (n > 0) dds_return_loan(r_sil, samples, n);
    dds_sleepfor(DDS_MSECS(10));
  }
  printf("silhouettes %ld\ndetections %ld\ntagged %ld\n", n_sil, n_det, n_tagged);
  fflush(stdout);
  dds_delete(participant);
  return 0;
}
