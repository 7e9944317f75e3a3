#pragma once
// Several "hosts" on one machine for multi-host tests: one network namespace per host, each with
// one veth link to a bridge in a hub namespace, addresses 10.<net>.0.<k>/24 of the test's own.
// Nothing is routed to the machine's real interfaces: traffic between the hosts stays inside the
// namespaces the test made.
//
// Everything is removed by the destructor. A test killed before it (a ctest timeout) leaves its
// namespaces behind; the next VirtualHosts removes those of processes that no longer run (names
// carry the creator's pid).

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/types.h>
#include <unistd.h>

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

namespace papertrack::testing {

class VirtualHosts {
 public:
  /// `hosts` namespaces named "pt<pid>h<k>" (plus the hub "pt<pid>x"), host k at address
  /// 10.<net>.0.<k+1>. Throws std::runtime_error when a namespace cannot be made (no root).
  VirtualHosts(int count, int net) : net_(net) {
    remove_stale();
    const std::string p = "pt" + std::to_string(::getpid());
    hub_ = p + "x";
    run("ip netns add " + hub_);
    run("ip -n " + hub_ + " link add br0 type bridge");
    run("ip -n " + hub_ + " link set br0 up");
    for (int k = 0; k < count; ++k) {
      const std::string ns = p + "h" + std::to_string(k);
      names_.push_back(ns);
      run("ip netns add " + ns);
      // veth ends: "<ns>a" inside the host, "<ns>b" on the hub's bridge (<= 15 characters).
      run("ip link add " + ns + "a netns " + ns + " type veth peer name " + ns + "b netns " + hub_);
      run("ip -n " + ns + " addr add " + address(k) + "/24 dev " + ns + "a");
      run("ip -n " + ns + " link set lo up");
      run("ip -n " + ns + " link set " + ns + "a up");
      run("ip -n " + hub_ + " link set " + ns + "b master br0");
      run("ip -n " + hub_ + " link set " + ns + "b up");
    }
  }
  ~VirtualHosts() {
    for (const auto& ns : names_)
      std::system(("ip netns del " + ns + " 2>/dev/null").c_str());
    std::system(("ip netns del " + hub_ + " 2>/dev/null").c_str());
  }
  VirtualHosts(const VirtualHosts&) = delete;
  VirtualHosts& operator=(const VirtualHosts&) = delete;

  int size() const { return static_cast<int>(names_.size()); }
  const std::string& name(int k) const { return names_.at(k); }
  std::string address(int k) const {
    return "10." + std::to_string(net_) + ".0." + std::to_string(k + 1);
  }
  /// argv prefix that runs a program inside host k.
  std::vector<std::string> exec_prefix(int k) const { return {"ip", "netns", "exec", name(k)}; }
  /// Cuts host k off the others (its link to the bridge goes down), and restores it.
  void cut(int k) { run("ip -n " + hub_ + " link set " + name(k) + "b down"); }
  void restore(int k) { run("ip -n " + hub_ + " link set " + name(k) + "b up"); }

  /// Moves the calling thread into host k's network namespace until the guard is destroyed:
  /// threads it starts meanwhile (a DDS participant's) live there too, so the test process
  /// itself can be a subscriber on that host. Throws std::runtime_error when it cannot.
  class Entered {
   public:
    Entered(const VirtualHosts& hosts, int k)
        : own_(::open("/proc/self/ns/net", O_RDONLY | O_CLOEXEC)) {
      const int target = ::open(("/var/run/netns/" + hosts.name(k)).c_str(), O_RDONLY | O_CLOEXEC);
      const bool ok = own_ >= 0 && target >= 0 && ::setns(target, CLONE_NEWNET) == 0;
      if (target >= 0) ::close(target);
      if (!ok) {
        if (own_ >= 0) ::close(own_);
        throw std::runtime_error("cannot enter the network namespace of " + hosts.name(k));
      }
    }
    ~Entered() {
      ::setns(own_, CLONE_NEWNET);
      ::close(own_);
    }
    Entered(const Entered&) = delete;
    Entered& operator=(const Entered&) = delete;

   private:
    int own_;
  };

  /// True when this machine lets the test make namespaces (root, iproute2).
  static bool available() {
    const std::string ns = "pt" + std::to_string(::getpid()) + "probe";
    const bool ok = std::system(("ip netns add " + ns + " 2>/dev/null").c_str()) == 0;
    if (ok) std::system(("ip netns del " + ns).c_str());
    return ok;
  }

 private:
  static void run(const std::string& command) {
    if (std::system((command + " 2>&1").c_str()) != 0)
      throw std::runtime_error("failed: " + command);
  }
  // Namespaces "pt<pid>..." of processes that are gone.
  static void remove_stale() {
    FILE* list = ::popen("ip netns list 2>/dev/null", "r");
    if (!list) return;
    char line[256];
    std::vector<std::string> stale;
    while (std::fgets(line, sizeof line, list)) {
      std::string name(line);
      name = name.substr(0, name.find_first_of(" \n"));
      if (name.rfind("pt", 0) != 0) continue;
      std::size_t end = 2;
      while (end < name.size() && std::isdigit(static_cast<unsigned char>(name[end])))
        ++end;
      if (end == 2) continue;
      const pid_t pid = static_cast<pid_t>(std::stol(name.substr(2, end - 2)));
      if (pid != ::getpid() && ::kill(pid, 0) != 0) stale.push_back(name);
    }
    ::pclose(list);
    for (const auto& name : stale)
      std::system(("ip netns del " + name + " 2>/dev/null").c_str());
  }

  int net_;
  std::string hub_;
  std::vector<std::string> names_;
};

}  // namespace papertrack::testing
