// A process built from the PREVIOUS Paper3D IDL (papertrack_paper3d_v1.idl, test only): the
// "PC that was not updated" of test_type_evolution.cpp. It links Cyclone and its own generated
// type only (never papertrack::idl, whose Paper3D has the same C names), and uses Cyclone's C API
// directly, as an independent program of another team would.
//   paper3d_v1_peer write --domain D --config FILE [--duration S]
//       writes one old Paper3D every 50 ms: update_number 1, 2, ...; a 3 x 2 grid, node
//       coordinate k = 0.001 k, residual_rms_m 0.00125, one frame of camera "cam7"
//   paper3d_v1_peer read --domain D --config FILE [--count N] [--duration S]
//       prints one line per sample received (exit 0 after N, 1 when none came in time)
// FILE is the project's loopback configuration (deploy/dds/loopback.xml): nothing leaves the
// machine. QoS: Paper3D's profile (qos::paper3d() in common/dds), set by hand.

#include <dds/dds.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>

#include "papertrack/cli/args.hpp"
#include "papertrack_paper3d_v1.h"

namespace {

using namespace papertrack;
using Clock = std::chrono::steady_clock;

dds_entity_t check(dds_entity_t e, const char* what) {
  if (e < 0) throw std::runtime_error(std::string(what) + ": " + dds_strretcode(e));
  return e;
}

dds_qos_t* paper3d_qos() {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_ownership(q, DDS_OWNERSHIP_EXCLUSIVE);
  dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(50));
  return q;
}

int write(dds_entity_t participant, dds_entity_t topic, double duration_s) {
  dds_qos_t* q = paper3d_qos();
  const dds_entity_t writer = check(dds_create_writer(participant, topic, q, nullptr), "writer");
  dds_delete_qos(q);
  papertrack_msg_Paper3D m;
  std::memset(&m, 0, sizeof m);
  m.model = papertrack_msg_MODEL_ISOMETRIC;
  m.initialised = true;
  m.grid_cols = 3;
  m.grid_rows = 2;
  float nodes[18];
  for (int k = 0; k < 18; ++k)
    nodes[k] = 0.001f * static_cast<float>(k);
  m.nodes_m._buffer = nodes;
  m.nodes_m._length = m.nodes_m._maximum = 18;
  papertrack_msg_FrameRef frame;
  std::memset(&frame, 0, sizeof frame);
  std::snprintf(frame.camera_id, sizeof frame.camera_id, "cam7");
  frame.frame_number = 42;
  m.frames._buffer = &frame;
  m.frames._length = m.frames._maximum = 1;
  m.residual_rms_m = 0.00125;
  const auto end = Clock::now() + std::chrono::duration<double>(duration_s);
  while (Clock::now() < end) {
    ++m.update_number;
    m.data_time_ns = dds_time();
    check(dds_write(writer, &m), "write");
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return 0;
}

int read(dds_entity_t participant, dds_entity_t topic, long count, double duration_s) {
  dds_qos_t* q = paper3d_qos();
  const dds_entity_t reader = check(dds_create_reader(participant, topic, q, nullptr), "reader");
  dds_delete_qos(q);
  const dds_entity_t waitset = check(dds_create_waitset(participant), "waitset");
  const dds_entity_t cond = check(dds_create_readcondition(reader, DDS_ANY_STATE), "condition");
  dds_waitset_attach(waitset, cond, 0);
  const auto end = Clock::now() + std::chrono::duration<double>(duration_s);
  long got = 0;
  while (got < count && Clock::now() < end) {
    dds_waitset_wait(waitset, nullptr, 0, DDS_MSECS(100));
    void* samples[1] = {nullptr};
    dds_sample_info_t info;
    while (got < count && dds_take(reader, samples, &info, 1, 1) > 0) {
      const auto* m = static_cast<const papertrack_msg_Paper3D*>(samples[0]);
      if (info.valid_data) {
        std::printf(
            "update_number=%llu model=%d initialised=%d grid=%ux%u nodes=%u node5=%.4f "
            "frames=%u camera=%s residual_rms_m=%.5f\n",
            static_cast<unsigned long long>(m->update_number), static_cast<int>(m->model),
            m->initialised ? 1 : 0, m->grid_cols, m->grid_rows, m->nodes_m._length,
            m->nodes_m._length > 5 ? m->nodes_m._buffer[5] : -1.0f, m->frames._length,
            m->frames._length > 0 ? m->frames._buffer[0].camera_id : "-", m->residual_rms_m);
        std::fflush(stdout);
        ++got;
      }
      dds_return_loan(reader, samples, 1);
    }
  }
  return got >= count ? 0 : 1;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_main("paper3d_v1_peer", [&] {
    const cli::Args args(argc, argv, {"--domain", "--config", "--count", "--duration"});
    if (args.positional().size() != 1) throw cli::UsageError("write or read");
    const std::string mode = args.positional()[0];
    const int domain = args.integer("--domain", 0, 0, 232);
    const auto config = args.value("--config");
    if (!config) throw cli::UsageError("--config FILE is required (the loopback configuration)");
    const double duration_s = args.number("--duration", 20, 0.1, 600);
    const dds_entity_t dom =
        check(dds_create_domain(static_cast<dds_domainid_t>(domain), read_file(*config).c_str()),
              "domain");
    const dds_entity_t participant =
        check(dds_create_participant(static_cast<dds_domainid_t>(domain), nullptr, nullptr),
              "participant");
    const dds_entity_t topic = check(
        dds_create_topic(participant, &papertrack_msg_Paper3D_desc, "Paper3D", nullptr, nullptr),
        "topic");
    int rc = 1;
    if (mode == "write")
      rc = write(participant, topic, duration_s);
    else if (mode == "read")
      rc = read(participant, topic, args.integer("--count", 3, 1, 1000), duration_s);
    else
      throw cli::UsageError("unknown mode '" + mode + "' (write or read)");
    dds_delete(dom);
    return rc;
  });
}
