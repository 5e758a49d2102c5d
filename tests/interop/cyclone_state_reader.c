/* A DDS program that is not Fast DDS: Eclipse Cyclone DDS (C API, types
 * generated from idl/roundup.idl by Cyclone's idlc) subscribes to
 * roundup/state on a domain while a roundup run goes on, and checks that it
 * gets valid samples: every field readable, ids in the roster's ranges,
 * finite positions inside the arena's bounds, ticks increasing per UAV.
 *
 *   roundup-cyclone-state-reader DOMAIN COUNT TIMEOUT_S
 *
 * Prints one line per valid sample ("uav_id tick role x y heading alive
 * assigned_target") and a summary; exit 0 when COUNT valid samples arrived
 * within TIMEOUT_S seconds, 1 otherwise (2 on bad usage). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dds/dds.h"
#include "roundup_xcdr1.h"

#define MAX_SAMPLES 64

static int usage(void) {
  fprintf(stderr, "usage: roundup-cyclone-state-reader DOMAIN COUNT TIMEOUT_S\n");
  return 2;
}

int main(int argc, char** argv) {
  if (argc != 4) return usage();
  char* end = NULL;
  const long domain = strtol(argv[1], &end, 10);
  if (*end || domain < 0 || domain > 232) return usage();
  const long count = strtol(argv[2], &end, 10);
  if (*end || count < 1) return usage();
  const double timeout_s = strtod(argv[3], &end);
  if (*end || !(timeout_s > 0)) return usage();

  const dds_entity_t participant = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  if (participant < 0) {
    fprintf(stderr, "cyclone: cannot create a participant: %s\n", dds_strretcode(-participant));
    return 1;
  }
  /* Topic name and type name as Fast DDS registers them. */
  const dds_entity_t topic = dds_create_topic(participant, &roundup_msg_State_desc, "roundup/state", NULL, NULL);
  if (topic < 0) {
    fprintf(stderr, "cyclone: cannot create topic roundup/state: %s\n", dds_strretcode(-topic));
    dds_delete(participant);
    return 1;
  }
  /* roundup/state is best effort, volatile, keep-last 1 per UAV (docs/design.md "Topics and QoS"). */
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 8);
  /* Fast DDS 2.9.1 (fastddsgen 2.3) writes XCDR1 for every type; Cyclone
   * accepts XCDR1 only for @final types, hence roundup_xcdr1.idl (the same
   * IDL with @appendable read as @final: identical bytes in XCDR1). */
  dds_data_representation_id_t reprs[1] = {DDS_DATA_REPRESENTATION_XCDR1};
  dds_qset_data_representation(qos, 1, reprs);
  const dds_entity_t reader = dds_create_reader(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  if (reader < 0) {
    fprintf(stderr, "cyclone: cannot create a reader: %s\n", dds_strretcode(-reader));
    dds_delete(participant);
    return 1;
  }
  const dds_entity_t waitset = dds_create_waitset(participant);
  const dds_entity_t cond = dds_create_readcondition(reader, DDS_ANY_STATE);
  dds_waitset_attach(waitset, cond, reader);

  void* samples[MAX_SAMPLES];
  dds_sample_info_t infos[MAX_SAMPLES];
  roundup_msg_State data[MAX_SAMPLES];
  for (int i = 0; i < MAX_SAMPLES; ++i) samples[i] = &data[i];
  long valid = 0, invalid = 0;
  long long last_tick[65536];
  for (int i = 0; i < 65536; ++i) last_tick[i] = -1;
  const dds_time_t deadline = dds_time() + (dds_duration_t)(timeout_s * 1e9);
  while (valid < count && dds_time() < deadline) {
    dds_waitset_wait_until(waitset, NULL, 0, deadline);
    const int n = dds_take(reader, samples, infos, MAX_SAMPLES, MAX_SAMPLES);
    for (int i = 0; i < n && valid < count; ++i) {
      if (!infos[i].valid_data) continue;
      const roundup_msg_State* s = &data[i];
      const int mission = s->role == 0 && s->uav_id >= 1 && s->uav_id <= 100;
      const int target = s->role == 1 && s->uav_id >= 101;
      const int ok = (mission || target) && s->tick >= 0 && s->tick >= last_tick[s->uav_id] &&
                     isfinite(s->position.x) && isfinite(s->position.y) && fabs(s->position.x) < 1e4 &&
                     fabs(s->position.y) < 1e4 && isfinite(s->heading) && fabs(s->heading) <= 3.1416 && s->speed >= 0 &&
                     s->speed < 1e3 && s->assigned_target >= -1;
      if (!ok) {
        ++invalid;
        fprintf(stderr, "cyclone: invalid sample: uav %u tick %lld role %u pos (%g, %g) heading %g speed %g\n",
                s->uav_id, (long long)s->tick, s->role, s->position.x, s->position.y, s->heading, s->speed);
        continue;
      }
      last_tick[s->uav_id] = s->tick;
      ++valid;
      printf("%u %lld %u %.6f %.6f %.6f %d %d\n", s->uav_id, (long long)s->tick, s->role, s->position.x, s->position.y,
             s->heading, s->alive ? 1 : 0, s->assigned_target);
    }
  }
  dds_subscription_matched_status_t m;
  dds_get_subscription_matched_status(reader, &m);
  fprintf(stderr, "cyclone: %ld valid and %ld invalid samples of roundup/state on domain %ld; matched %u writer(s)\n",
          valid, invalid, domain, m.total_count);
  dds_delete(participant);
  return valid >= count && invalid == 0 ? 0 : 1;
}
