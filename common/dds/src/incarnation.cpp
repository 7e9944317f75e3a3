#include "papertrack/dds/incarnation.hpp"

#include <dds/dds.h>
#include <unistd.h>

#include <random>

#include "papertrack/dds/sample.hpp"

namespace papertrack::dds {
namespace {

Incarnation make_incarnation() {
  Incarnation incarnation;
  std::random_device random;  // the kernel's entropy: two processes started together differ
  while (incarnation.random_id == 0)
    incarnation.random_id = (static_cast<std::uint64_t>(random()) << 32) ^ random();
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  incarnation.host = host;
  incarnation.started_ns = dds_time();
  return incarnation;
}

}  // namespace

const Incarnation& process_incarnation() {
  static const Incarnation incarnation = make_incarnation();
  return incarnation;
}

void stamp_incarnation(papertrack_msg_Incarnation& field) {
  const Incarnation& incarnation = process_incarnation();
  field.random_id = incarnation.random_id;
  // The host's name cut to the IDL's bound (a host name is at most 64 characters on Linux).
  assign(field.host, std::string_view(incarnation.host).substr(0, sizeof field.host - 1));
  field.started_ns = incarnation.started_ns;
}

Incarnation incarnation_of(const papertrack_msg_Incarnation& field) {
  return {field.random_id, std::string(text(field.host)), field.started_ns};
}

}  // namespace papertrack::dds
