/* dds_raw_writer: writes malformed fg/control/command samples on the wire (test only), through
 * Cyclone DDS's C API and the unchecked twin type of loose_msgs.idl, named fg::msg::ControlCommand.
 * It waits for one reader, writes one malformed sample then one valid sample (seq 2), waits for
 * their acknowledgement and exits; it stops by itself within about 15 s.
 *   dds_raw_writer DOMAIN nan|enum|oversize
 * Loopback only, no multicast (the same configuration as the backends' built-in default). */
#include <dds/dds.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "loose_msgs.h"

static const char* const kLoopbackConfig =
    "<CycloneDDS xmlns=\"https://cdds.io/config\"><Domain Id=\"any\">"
    "<General><Interfaces><NetworkInterface address=\"127.0.0.1\"/></Interfaces>"
    "<AllowMulticast>false</AllowMulticast></General>"
    "<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>"
    "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery></Domain></CycloneDDS>";

int main(int argc, char** argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: dds_raw_writer DOMAIN nan|enum|oversize\n");
    return 2;
  }
  const int domain = atoi(argv[1]);
  const char* kind = argv[2];
  if (strcmp(kind, "nan") != 0 && strcmp(kind, "enum") != 0 && strcmp(kind, "oversize") != 0) {
    fprintf(stderr, "dds_raw_writer: unknown malformation '%s'\n", kind);
    return 2;
  }
  if (dds_create_domain((dds_domainid_t)domain, kLoopbackConfig) < 0) {
    fprintf(stderr, "dds_raw_writer: cannot create domain %d\n", domain);
    return 1;
  }
  const dds_entity_t participant = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  dds_topic_descriptor_t descriptor = fg_loose_ControlCommand_desc;
  descriptor.m_typename = "fg::msg::ControlCommand";
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 16);
  const dds_entity_t topic = dds_create_topic(participant, &descriptor, "fg/control/command", qos, NULL);
  const dds_entity_t writer = dds_create_writer(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  if (participant < 0 || topic < 0 || writer < 0) {
    fprintf(stderr, "dds_raw_writer: cannot create the writer\n");
    return 1;
  }
  dds_publication_matched_status_t matched;
  int waited_ms = 0;
  do {
    dds_sleepfor(DDS_MSECS(10));
    waited_ms += 10;
    dds_get_publication_matched_status(writer, &matched);
  } while (matched.current_count == 0 && waited_ms < 10000);
  if (matched.current_count == 0) {
    fprintf(stderr, "dds_raw_writer: no reader within 10 s\n");
    return 1;
  }
  dds_sleepfor(DDS_MSECS(300)); /* let the reader's side finish matching too */

  double u[16] = {1.0, 2.0};
  fg_loose_ControlCommand sample;
  memset(&sample, 0, sizeof sample);
  strcpy(sample.vehicle_id, "raw");
  sample.seq = 1;
  sample.u._buffer = u;
  sample.u._length = 2;
  sample.u._maximum = 16;
  sample.source = 1;
  if (strcmp(kind, "nan") == 0) sample.v[1] = NAN;
  if (strcmp(kind, "enum") == 0) sample.source = 9;
  if (strcmp(kind, "oversize") == 0) sample.u._length = 12; /* the bound is 8 */
  dds_return_t rc = dds_write(writer, &sample);

  memset(sample.v, 0, sizeof sample.v);
  sample.seq = 2;
  sample.source = 1;
  sample.u._length = 2;
  if (rc >= 0) rc = dds_write(writer, &sample);
  if (rc >= 0) rc = dds_wait_for_acks(writer, DDS_SECS(3));
  dds_sleepfor(DDS_MSECS(200));
  dds_delete(DDS_CYCLONEDDS_HANDLE);
  if (rc < 0) {
    fprintf(stderr, "dds_raw_writer: write failed: %s\n", dds_strretcode(rc));
    return 1;
  }
  printf("dds_raw_writer: wrote a %s sample and a valid one on domain %d\n", kind, domain);
  return 0;
}
