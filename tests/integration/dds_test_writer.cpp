// A stand-in publisher for the integration tests (not installed): publishes Paper2D (of camera
// --camera), Paper3D or RobotCommand (to robot --camera: the right hand 5 cm above the origin)
// at a rate until --duration
// or SIGTERM, on --config (default: the loopback configuration) and --domain. A writer that DDS
// Security refuses is a one-line error and exit status 1 (tests/integration/test_security.cpp).
//   dds_test_writer --domain D --topic Paper2D|Paper3D|RobotCommand [--rate HZ] [--camera ID]
//                   [--duration S] [--config FILE]

#include <iostream>

#include "papertrack/cli/args.hpp"
#include "papertrack/dds/convert_detections.hpp"
#include "papertrack/dds/convert_paper3d.hpp"
#include "papertrack/dds/convert_robot.hpp"
#include "papertrack/dds/shutdown.hpp"
#include "papertrack/dds/topic.hpp"
#include "papertrack/dds/waitset.hpp"
#include "papertrack/models/surface_grid.hpp"

using namespace papertrack;

int main(int argc, char** argv) {
  return cli::run_main("dds_test_writer", [&] {
    const cli::Args args(argc, argv,
                         {"--domain", "--topic", "--rate", "--camera", "--duration", "--config"});
    const int domain = args.integer("--domain", 0, 0, dds::kMaxDomainId);
    const std::string topic = args.value("--topic").value_or("Paper2D");
    const double rate = args.number("--rate", 30, 0.1, 1000);
    const std::string camera = args.value("--camera").value_or("cam0");
    const double duration = args.number("--duration", 60, 0.1, 3600);
    auto participant = dds::Participant::create(
        dds::DomainConfig::resolve(domain, args.value("--config")), "dds-test-writer");
    dds::WaitsetLoop loop(participant);
    dds::SignalShutdown shutdown(loop);
    const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / rate));
    std::uint64_t n = 0;
    if (topic == "Paper2D") {
      dds::Topic<dds::Paper2DMsg> t(participant);
      dds::Writer<dds::Paper2DMsg> w(participant, t);
      const auto layout = markers::SheetLayout::make({});
      vision::DetectedMarker m;
      const auto& placed = layout.markers()[0];
      m.id = placed.id;
      m.code = placed.code;
      m.quality = 0.9;
      m.center_px = {300, 200};
      for (const auto& d : placed.dots)
        m.dot_storage[m.dot_count++] = {d.bar, d.index, {300, 200}};
      loop.every(period, [&] {
        const auto now = dds::now_ns();
        auto msg = dds::to_paper2d({camera, ++n, now, 1280, 960, 1.0}, std::span(&m, 1));
        w.write(*msg, now);
      });
      loop.run_for(std::chrono::nanoseconds(static_cast<std::int64_t>(duration * 1e9)));
    } else if (topic == "Paper3D") {
      dds::Topic<dds::Paper3DMsg> t(participant);
      dds::Writer<dds::Paper3DMsg> w(participant, t);
      models::PaperState s;
      s.surface = models::make_paper_grid(markers::SheetSpec{}, 21, 25);  // 4 x 4 quads per marker
      loop.every(period, [&] {
        s.updates = ++n;
        s.data_time_s = dds::to_seconds(dds::now_ns() - 1'000'000);  // "captured" 1 ms ago
        w.write(*dds::to_paper3d(s));
      });
      loop.run_for(std::chrono::nanoseconds(static_cast<std::int64_t>(duration * 1e9)));
    } else if (topic == "RobotCommand") {
      dds::Topic<dds::RobotCommandMsg> t(participant);
      dds::Writer<dds::RobotCommandMsg> w(participant, t);
      loop.every(period, [&] {
        robot::RobotCommand c;
        c.sequence_number = ++n;
        c.time_s = dds::to_seconds(dds::now_ns());
        robot::HandCommand h;
        h.world_T_wrist_target.translation() = Eigen::Vector3d(0, 0, 0.05);
        h.max_speed_m_s = 0.1;
        c.hands.push_back(h);
        w.write(*dds::to_robot_command_msg(camera, c));
      });
      loop.run_for(std::chrono::nanoseconds(static_cast<std::int64_t>(duration * 1e9)));
    } else {
      throw cli::UsageError("unknown --topic " + topic);
    }
    return 0;
  });
}
