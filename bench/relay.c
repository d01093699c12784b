/*
 * relay: the thinnest possible dualpose service, the baseline of the latency benchmark
 * (tools/bench_service.sh). A plain Cyclone DDS C program: a data-available listener (on Cyclone's receive
 * thread, as in dualposed) takes each Twist and writes a DualQuaternionPose (identity) with the
 * same body, stamp and seq, with the same QoS as dualposed; nothing else.
 *
 * Usage: relay [--prefix dualpose/] [--depth 64]     (CYCLONEDDS_URI selects domain and network)
 */
#include <dds/dds.h>

#include "dualpose.h"

#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static dds_entity_t g_writer;
static volatile sig_atomic_t g_stop = 0;

static void on_signal(int sig) {
  (void)sig;
  g_stop = 1;
}

static dds_entity_t check(dds_entity_t rc, const char* what) {
  if (rc < 0) {
    fprintf(stderr, "relay: %s: %s\n", what, dds_strretcode(rc));
    exit(1);
  }
  return rc;
}

#define BATCH 16

static void on_data(dds_entity_t reader, void* arg) {
  dualpose_msg_Twist samples[BATCH];
  dds_sample_info_t infos[BATCH];
  void* ptrs[BATCH];
  (void)arg;
  for (int i = 0; i < BATCH; i++) ptrs[i] = &samples[i];
  for (;;) {
    const dds_return_t n = dds_take(reader, ptrs, infos, BATCH, BATCH);
    for (dds_return_t i = 0; i < n; i++) {
      if (!infos[i].valid_data) continue;
      dualpose_msg_DualQuaternionPose out;
      memset(&out, 0, sizeof(out));
      memcpy(out.body, samples[i].body, sizeof(out.body));
      out.stamp_ns = samples[i].stamp_ns;
      out.seq = samples[i].seq;
      out.pose.real.w = 1.0;
      (void)dds_write(g_writer, &out);
    }
    if (n < BATCH) return;
  }
}

int main(int argc, char** argv) {
  const char* prefix = "dualpose/";
  int depth = 64;
  for (int i = 1; i < argc; i++) {
    if (strcmp(argv[i], "--prefix") == 0 && i + 1 < argc)
      prefix = argv[++i];
    else if (strcmp(argv[i], "--depth") == 0 && i + 1 < argc)
      depth = atoi(argv[++i]);
    else {
      fprintf(stderr, "usage: relay [--prefix dualpose/] [--depth 64]\n");
      return 2;
    }
  }
  if (depth < 1 || strlen(prefix) > 200) {
    fprintf(stderr, "relay: bad --depth or --prefix\n");
    return 2;
  }
  char twist_name[256], pose_name[256];
  snprintf(twist_name, sizeof twist_name, "%stwist", prefix);
  snprintf(pose_name, sizeof pose_name, "%spose/dual_quaternion", prefix);

  const dds_entity_t participant =
      check(dds_create_participant(DDS_DOMAIN_DEFAULT, NULL, NULL), "dds_create_participant");
  const dds_entity_t twist_topic =
      check(dds_create_topic(participant, &dualpose_msg_Twist_desc, twist_name, NULL, NULL), "dds_create_topic twist");
  const dds_entity_t pose_topic =
      check(dds_create_topic(participant, &dualpose_msg_DualQuaternionPose_desc, pose_name, NULL, NULL),
            "dds_create_topic pose");

  /* The QoS of docs/protocol.md §QoS, as dualposed uses them (client/dds/qos.cpp). */
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
  g_writer = check(dds_create_writer(participant, pose_topic, qos, NULL), "dds_create_writer");
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, depth);
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  dds_listener_t* listener = dds_create_listener(NULL);
  dds_lset_data_available(listener, on_data);
  const dds_entity_t reader = check(dds_create_reader(participant, twist_topic, qos, listener), "dds_create_reader");
  dds_delete_listener(listener);
  dds_delete_qos(qos);

  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  fprintf(stderr, "relay: %s -> %s\n", twist_name, pose_name);
  while (!g_stop) dds_sleepfor(DDS_MSECS(50));
  dds_delete(reader);
  dds_wait_for_acks(g_writer, DDS_SECS(1));
  dds_delete(participant);
  return 0;
}
