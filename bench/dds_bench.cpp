// Cyclone DDS transport between two processes on loopback (coordination/dds/dds_transport.hpp):
// one-way latency and throughput of 113-byte messages, reliable keep-all, poll-based receivers.
// A standalone program (not Google Benchmark): the measurement needs a second process, which is
// this binary started again with --echo.
//   dds_bench [--pings N] [--messages N] [--domain D]
// Latency: N ping-pongs, one in flight at a time. Both processes read the same CLOCK_MONOTONIC
// (steady_clock), so the one-way time is B's receive time minus A's send time, without halving
// a round trip. Throughput: A writes the messages back to back, B counts them; the rate is the
// count over (B's last receive - A's first send), and B reports how many arrived.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <optional>
#include <string>
#include <vector>

#include "coordination/dds/dds_transport.hpp"

extern char** environ;

namespace ripsnav {
namespace {

enum Stage : std::uint8_t { kPing = 1, kPong, kData, kDataEnd, kDataReport, kQuit };

double mono_ns() {
  return static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                 std::chrono::steady_clock::now().time_since_epoch())
                                 .count());
}

DdsDef bench_def(int domain, const std::string& partition, int robot) {
  DdsDef d;
  d.domain_id = domain;
  d.partition = partition;
  d.robots = 2;
  d.local_robots = {robot};
  return d;
}

int run_echo(int domain, const std::string& partition) {
  DdsTransport t(bench_def(domain, partition, 1));
  if (t.wait_for_transports(2, 10000) != WaitStatus::Ready) return 3;
  bool quit = false;
  std::int64_t count = 0;
  double first = 0, last = 0;
  t.on_receive(1, [&](const Message& m) {
    const double now = mono_ns();
    Message a = m;
    switch (m.stage) {
      case kPing:
        a.stage = kPong;
        a.values[1] = now;
        t.send(1, 0, a);
        break;
      case kData:
        if (count++ == 0) first = now;
        last = now;
        break;
      case kDataEnd:
        a.stage = kDataReport;
        a.values[0] = static_cast<double>(count);
        a.values[1] = first;
        a.values[2] = last;
        t.send(1, 0, a);
        count = 0;
        break;
      case kQuit:
        quit = true;
        break;
      default:
        break;
    }
  });
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  while (!quit && std::chrono::steady_clock::now() < deadline) t.poll(100);
  t.flush(5000);
  return quit ? 0 : 4;
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

int run_bench(int domain, int pings, int messages) {
  const std::string partition = "ripsnav-bench-" + std::to_string(::getpid());
  DdsTransport t(bench_def(domain, partition, 0));
  std::string self = "/proc/self/exe", dom = std::to_string(domain), echo = "--echo";
  std::vector<char*> argv = {self.data(), echo.data(), dom.data(),
                             const_cast<char*>(partition.c_str()), nullptr};
  pid_t pid = -1;
  if (posix_spawn(&pid, self.c_str(), nullptr, nullptr, argv.data(), environ) != 0) {
    std::fprintf(stderr, "dds_bench: cannot start the echo process\n");
    return 1;
  }
  auto fail = [&](const char* why) {
    std::fprintf(stderr, "dds_bench: %s\n", why);
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    return 1;
  };
  if (t.wait_for_transports(2, 10000) != WaitStatus::Ready)
    return fail("the echo process never appeared");

  std::vector<Message> inbox;
  t.on_receive(0, [&](const Message& m) { inbox.push_back(m); });
  auto await = [&](Stage s) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    for (;;) {
      for (std::size_t i = 0; i < inbox.size(); ++i)
        if (inbox[i].stage == s) {
          Message m = inbox[i];
          inbox.erase(inbox.begin() + static_cast<std::ptrdiff_t>(i));
          return std::optional<Message>(m);
        }
      if (std::chrono::steady_clock::now() > deadline) return std::optional<Message>();
      t.poll(100);
    }
  };

  // Latency; the first 10% warm up (discovery traffic, page faults) and are not counted.
  std::vector<double> one_way, back, rtt;
  const int warm = pings / 10;
  for (int i = 0; i < warm + pings; ++i) {
    Message m;
    m.stage = kPing;
    m.ids[0] = i;
    m.values[0] = mono_ns();
    t.send(0, 1, m);
    const auto r = await(kPong);
    const double now = mono_ns();
    if (!r) return fail("a ping was not answered within 30 s");
    if (i < warm) continue;
    one_way.push_back((r->values[1] - r->values[0]) / 1e3);
    back.push_back((now - r->values[1]) / 1e3);
    rtt.push_back((now - r->values[0]) / 1e3);
  }

  // Throughput.
  const double t0 = mono_ns();
  Message d;
  d.stage = kData;
  for (int i = 0; i < messages; ++i) {
    d.ids[0] = i;
    t.send(0, 1, d);
    if (i % 4096 == 0) t.poll(0);  // our own samples come back to our reader: drain them
  }
  Message end;
  end.stage = kDataEnd;
  t.send(0, 1, end);
  const auto rep = await(kDataReport);
  if (!rep) return fail("no throughput report within 30 s");
  const double received = rep->values[0];
  const double secs = (rep->values[2] - t0) / 1e9;

  Message q;
  q.stage = kQuit;
  t.send(0, 1, q);
  t.flush(5000);
  int status = 0;
  ::waitpid(pid, &status, 0);

  std::printf(
      "dds_bench: 2 processes on 127.0.0.1, %zu-byte messages, reliable keep-all, poll-based\n",
      Message::kWireBytes);
  std::printf("latency (us, %d ping-pongs after %d warm-up):\n", pings, warm);
  std::printf("  one-way A->B  median %8.1f  p99 %8.1f\n", percentile(one_way, 0.5),
              percentile(one_way, 0.99));
  std::printf("  one-way B->A  median %8.1f  p99 %8.1f\n", percentile(back, 0.5),
              percentile(back, 0.99));
  std::printf("  round trip    median %8.1f  p99 %8.1f\n", percentile(rtt, 0.5),
              percentile(rtt, 0.99));
  std::printf(
      "throughput: %d messages in %.3f s = %.0f msgs/s (%.1f MB/s of wire bytes), received "
      "%.0f/%d\n",
      messages, secs, received / secs, received * Message::kWireBytes / secs / 1e6, received,
      messages);
  return received == messages && WIFEXITED(status) && WEXITSTATUS(status) == 0 ? 0 : 1;
}

int arg_int(const char* s, const char* name) {
  char* end = nullptr;
  const long v = std::strtol(s, &end, 10);
  if (end == s || *end != '\0' || v < 0 || v > 100000000) {
    std::fprintf(stderr, "dds_bench: %s: expected a non-negative integer, got '%s'\n", name, s);
    std::exit(2);
  }
  return static_cast<int>(v);
}

}  // namespace
}  // namespace ripsnav

int main(int argc, char** argv) {
  using namespace ripsnav;
  try {
    if (argc == 4 && std::strcmp(argv[1], "--echo") == 0)
      return run_echo(arg_int(argv[2], "domain"), argv[3]);
    int pings = 5000, messages = 100000, domain = 229;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (i + 1 < argc && a == "--pings")
        pings = std::max(1, arg_int(argv[++i], "--pings"));
      else if (i + 1 < argc && a == "--messages")
        messages = std::max(1, arg_int(argv[++i], "--messages"));
      else if (i + 1 < argc && a == "--domain")
        domain = arg_int(argv[++i], "--domain");
      else {
        std::fprintf(stderr, "usage: dds_bench [--pings N] [--messages N] [--domain 0..230]\n");
        return 2;
      }
    }
    if (domain > 230) {
      std::fprintf(stderr, "dds_bench: --domain: expected 0 .. 230, got %d\n", domain);
      return 2;
    }
    return run_bench(domain, pings, messages);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dds_bench: %s\n", e.what());
    return 1;
  }
}
