#pragma once
// QoS as a value type, and the named profiles of the system (docs/dds.md, "QoS").
//
// A Reader and a Writer of one topic should use the same profile: a reliable reader does not
// match a best-effort writer, and a transient-local reader needs a transient-local writer.

#include <dds/dds.h>

#include <chrono>
#include <string>
#include <vector>

namespace papertrack::dds {

class Qos {
 public:
  Qos();  // Cyclone's defaults (nothing set)
  ~Qos();
  Qos(const Qos& other);
  Qos& operator=(const Qos& other);
  Qos(Qos&& other) noexcept;
  Qos& operator=(Qos&& other) noexcept;

  Qos& reliable(std::chrono::milliseconds max_blocking = std::chrono::milliseconds(100));
  Qos& best_effort();
  Qos& volatile_durability();
  Qos& transient_local();
  Qos& keep_last(int depth);
  Qos& keep_all();
  /// Partitions (on a Publisher or Subscriber only: Cyclone ignores them on readers/writers).
  Qos& partitions(const std::vector<std::string>& names);
  /// A property (e.g. on a participant, shown by the monitor).
  Qos& property(const std::string& name, const std::string& value);
  Qos& entity_name(const std::string& name);
  /// USER_DATA: bytes sent with discovery to every other participant.
  Qos& user_data(const std::string& bytes);
  /// Exclusive ownership (readers and writers alike: the kinds must match): of the writers of an
  /// instance that are alive, a reader takes the samples of the strongest only.
  Qos& exclusive_ownership();
  /// A writer's ownership strength (higher wins; ties go to the lower GUID).
  Qos& ownership_strength(int strength);
  /// Automatic liveliness: Cyclone's own threads assert it (at 0.8 x the lease) and every sample
  /// renews it; a reader declares the writer not alive when `lease` passes without either. On a
  /// reader: the longest lease it accepts (a writer of any kind with a lease up to it matches).
  Qos& automatic_liveliness(std::chrono::milliseconds lease);
  /// Manual-by-participant liveliness (writers): alive while the participant asserts it
  /// (dds::LivelinessAsserter, papertrack/dds/liveliness.hpp) or the writer writes, within `lease`.
  Qos& manual_liveliness(std::chrono::milliseconds lease);

  bool is_reliable() const;
  bool is_transient_local() const;
  bool is_exclusive() const;
  /// The ownership strength (0 when not set).
  int strength() const;
  /// History depth; 0 for keep-all.
  int history_depth() const;

  const dds_qos_t* get() const { return qos_; }

 private:
  dds_qos_t* qos_;
};

namespace qos {

/// The Active Memory nodes (Paper3D, CameraInfo, TaskState): reliable, transient-local,
/// keep-last 1. The writer keeps the latest sample of each instance and hands it to every reader
/// that joins later, at once.
Qos memory_state();

/// Paper3D's lease: how long a reader waits without a sign of life from the owning modeller's
/// writer before it takes the standby's samples (docs/dds.md, "Hot standby": why 50 ms).
inline constexpr std::chrono::milliseconds kPaper3DLease{50};
/// How often a modeller asserts its liveliness (its writer: manual_liveliness(kPaper3DLease)),
/// from a thread of its own: five signs of life per lease, so that a starved thread or a lost
/// message does not make a live primary look dead (Cyclone's automatic kind gives one per 0.8
/// lease).
inline constexpr std::chrono::milliseconds kPaper3DAssertPeriod{10};

/// Paper3D, the "Paper 3D" memory with a hot standby: memory_state() (reliable, transient-local,
/// keep-last 1) with exclusive ownership and liveliness within kPaper3DLease (automatic here: what
/// a reader asks for; the modeller's writer is manual and asserted, see above). Several
/// modellers write it, each with its own strength (`papertrack-modeller --ownership-strength`);
/// readers get the strongest live one's samples only, and the next one's within a lease when it
/// dies, stops or is cut off. Every reader and writer of Paper3D must use it (an ownership kind
/// that differs does not match).
Qos paper3d();

/// Streams of fresh data (Paper2D, WorldState): reliable, volatile, keep-last 1 per
/// instance. Reliable so that a lost fragment of a multi-fragment sample is repaired instead of
/// losing the whole sample; keep-last 1 so that the writer never blocks on a slow reader (the
/// newest sample replaces an unacknowledged one) and a reader only ever sees the freshest frame
/// of each camera. A best-effort reader (the monitor's choice for hz) still matches it.
Qos stream();

/// Commands (RobotCommand): reliable, volatile, keep-last 8, so that a burst of commands is not
/// collapsed before the driver takes it.
Qos command();

// The robot topics' profiles by name, so that their writers and readers (task controller, robot
// driver, simulated robot, monitor) say which topic they mean, not which mechanism.

/// RobotCommand: command() (reliable, volatile, keep-last 8). A command replaces the previous
/// one; a driver that joins late must not act on an old one, hence volatile.
Qos robot_command();
/// RobotState: memory_state() (reliable, transient-local, keep-last 1): a controller that
/// (re)starts knows where the hands are at once.
Qos robot_state();
/// TaskState: memory_state(): the monitor and the demo see the controller's state when they join.
Qos task_state();

}  // namespace qos
}  // namespace papertrack::dds
