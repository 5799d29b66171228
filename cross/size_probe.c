/* Measures the tracker's state with the target compiler without running anything: each
 * size becomes the size of a .bss object, which `nm -S` prints (cross/build.sh reads them).
 *
 * It includes the tracker's source (AT_PROBE_SRC, lib/tracker.c or lib/tracker.wip.c) to see
 * the private struct tracker_state; the functions in it are compiled but unused here. */
#include AT_PROBE_SRC

#define AT_PROBE(name, type) char at_size_##name[sizeof(type)];

AT_PROBE(tracker_state, tracker_state)
AT_PROBE(at_tracker, at_tracker)
AT_PROBE(at_config, at_config)
AT_PROBE(at_xbus_parser, at_xbus_parser)
AT_PROBE(at_xbus_config, at_xbus_config)
AT_PROBE(at_sample, at_sample)
AT_PROBE(sample_queue, queued_sample[AT_QUEUE_LEN])
AT_PROBE(rx_buf, uint8_t[AT_XBUS_PARSER_BUF_SIZE(AT_XBUS_PAYLOAD_MAX)])
AT_PROBE(at_stats, at_stats)
AT_PROBE(at_fusion, at_fusion)
AT_PROBE(at_arm, at_arm)
AT_PROBE(at_pose, at_pose)
