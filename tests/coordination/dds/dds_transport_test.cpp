// DdsTransport over Cyclone DDS on loopback: the wire fields survive DDS bit for bit (two
// transports in one process), a second process (dds_transport_peer) exchanging unicasts,
// broadcasts, range-filtered samples and 10,000-message bursts both ways without loss, bad
// configurations (a bad file, a participant index or port already in use, a topic of ours with
// another type), a peer that never appears, and an inherited CYCLONEDDS_URI.
//
// Isolation: every test has its own DDS domain (base + index, spread by the pid so concurrent
// ctest runs differ) and its own partition (pid + test name), so even two runs that land on one
// domain cannot see each other's samples. As root the multi-process test first moves into a
// private network namespace with only loopback up; otherwise it runs on the host's loopback.
// Either way the transport's built-in config keeps traffic on 127.0.0.1.
#include "coordination/dds/dds_transport.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <net/if.h>
#include <netinet/in.h>
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "geometry/rng.hpp"
#include "maps/input_error.hpp"
#include "tests/coordination/dds/dds_test_protocol.hpp"

extern char** environ;

namespace ripsnav {
namespace {

using namespace ddstest;
using Clock = std::chrono::steady_clock;

// Domain ids 0 .. 230; each test passes its own index (0 .. 8; 6 and 7: the port clash and the
// foreign type). 60 and up: the CLI tests (dds_run_cli_test.cpp) use fixed domains 41 .. 51, and
// ctest runs both executables at once (the port-clash test holds real ports of its domain).
int test_domain(int index) {
  constexpr int kTests = 9, kBase = 60;
  return kBase + static_cast<int>(::getpid() % 19) * kTests + index;  // at most 60 + 18*9 + 8 = 230
}

std::string test_partition() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return "ripsnav-test-" + std::to_string(::getpid()) + "-" + info->name();
}

DdsDef make_def(int index, std::vector<int> local, int robots) {
  DdsDef d;
  d.domain_id = test_domain(index);
  d.partition = test_partition();
  d.local_robots = std::move(local);
  d.robots = robots;
  return d;
}

// Polls every transport until done() or the deadline; false on timeout.
bool pump(std::vector<DdsTransport*> ts, const std::function<bool()>& done, double seconds = 10) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
  while (!done()) {
    if (Clock::now() > deadline) return false;
    for (DdsTransport* t : ts) t->poll(ts.size() == 1 ? 20 : 2);
  }
  return true;
}

std::filesystem::path scratch(const std::string& name) {
  auto dir = std::filesystem::path(::testing::TempDir()) /
             ("dds_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

// ---- (a) one process, two transports ---------------------------------------------------------

TEST(DdsTransport, WireFieldsSurviveDdsBitForBit) {
  DdsTransport a(make_def(0, {0}, 2));
  DdsTransport b(make_def(0, {1}, 2));  // same process: shares a's domain
  ASSERT_EQ(a.wait_for_transports(2, 10000), WaitStatus::Ready);
  ASSERT_EQ(b.wait_for_transports(2, 10000), WaitStatus::Ready);

  // Random byte strings decode to every kind of double (NaN payloads, -0, subnormals, inf).
  Rng rng(7);
  std::vector<WireBytes> want;
  std::vector<WireBytes> got;
  b.on_receive(1, [&](const Message& m) { got.push_back(encode(m)); });
  for (int k = 0; k < 300; ++k) {
    WireBytes raw{};
    for (auto& x : raw) x = static_cast<std::byte>(rng.below(256));
    Message m = decode(raw);
    if (k == 0)
      m.values = {-0.0,      std::numeric_limits<double>::denorm_min(),
                  -INFINITY, std::bit_cast<double>(0x7ff0000000000001ULL),
                  1e308,     -1e-308,
                  0.1,       1};
    m.sender = 12345;  // the transport stamps sender and receiver
    m.receiver = -77;
    a.send(0, 1, m);
    m.sender = 0;
    m.receiver = 1;
    want.push_back(encode(m));
  }
  ASSERT_TRUE(pump({&a, &b}, [&] { return got.size() >= want.size(); }));
  EXPECT_EQ(got, want);  // reliable + one writer: all of them, in order

  // A broadcast reaches the other robot, stamped kBroadcast, and not its sender.
  std::vector<Message> at_a;
  a.on_receive(0, [&](const Message& m) { at_a.push_back(m); });
  got.clear();
  Message m;
  m.stage = 9;
  m.ids[3] = 42;
  b.broadcast(1, m);
  ASSERT_TRUE(pump({&a, &b}, [&] { return !at_a.empty(); }));
  a.poll(50);
  b.poll(50);
  ASSERT_EQ(at_a.size(), 1u);
  EXPECT_EQ(at_a[0].sender, 1);
  EXPECT_EQ(at_a[0].receiver, kBroadcast);
  EXPECT_EQ(at_a[0].ids[3], 42);
  EXPECT_TRUE(got.empty());
  EXPECT_EQ(a.counters().delivered, 1u);
  EXPECT_EQ(b.counters().delivered, 300u);
  EXPECT_EQ(a.counters().taken, 301u);  // every process takes every sample, keeps its own
}

// Robot 0 in transport a, robots 1 and 2 in transport b (one process here), R = 10.
struct OneAndTwo {
  static DdsDef def(std::vector<int> local) {
    DdsDef d = make_def(1, std::move(local), 3);
    d.R = 10;
    return d;
  }
  DdsTransport a{def({0})};
  DdsTransport b{def({1, 2})};
  std::vector<int> heard = std::vector<int>(3, 0);
  bool ready() { return a.wait_for_transports(2, 10000) == WaitStatus::Ready; }
};

TEST(DdsTransport, RangeFilterUsesPublishedStatesInOneProcess) {
  OneAndTwo t;
  ASSERT_TRUE(t.ready());
  DdsTransport& a = t.a;
  DdsTransport& b = t.b;
  std::vector<int>& heard = t.heard;
  b.on_receive(1, [&](const Message&) { ++heard[1]; });
  b.on_receive(2, [&](const Message&) { ++heard[2]; });

  // No pose known yet: dropped as unknown.
  a.broadcast(0, Message{});
  ASSERT_TRUE(pump({&a, &b}, [&] { return b.counters().unknown_position == 2; }));

  a.publish_state(0, Vec3(0, 0, 0));
  b.publish_state(1, Vec3(10, 0, 0));  // exactly R: in range, as in SimNetwork
  b.publish_state(2, Vec3(10, 0, 1e-9));
  ASSERT_TRUE(pump({&a, &b}, [&] { return b.state(0).has_value(); }));
  a.broadcast(0, Message{});
  ASSERT_TRUE(pump({&a, &b}, [&] { return b.counters().taken == 2; }));
  EXPECT_EQ(heard, (std::vector<int>{0, 1, 0}));
  EXPECT_EQ(b.counters().out_of_range, 1u);

  // Robot 2 moves into range: the latest published pose decides.
  b.publish_state(2, Vec3(-3, 4, 0));
  a.send(0, 2, Message{});
  ASSERT_TRUE(pump({&a, &b}, [&] { return b.counters().taken == 3; }));
  EXPECT_EQ(heard, (std::vector<int>{0, 1, 1}));
}

// Two robots of one process talk without DDS: a unicast between them is delivered by the next
// poll (no sample written), under the same range rule; a broadcast reaches the other process
// by DDS and the process's other robot once, in process (its own DDS copy is skipped); and a
// reply sent from a handler is delivered by the same poll.
TEST(DdsTransport, RobotsOfOneProcessTalkInProcess) {
  OneAndTwo t;
  ASSERT_TRUE(t.ready());
  t.a.on_receive(0, [&](const Message&) { ++t.heard[0]; });
  t.b.on_receive(1, [&](const Message&) { ++t.heard[1]; });
  t.b.on_receive(2, [&](const Message& m) {
    ++t.heard[2];
    if (m.stage == 5) t.b.send(2, 1, Message{});  // a reply from inside the handler
  });
  t.a.publish_state(0, Vec3(0, 0, 0));
  t.b.publish_state(1, Vec3(5, 0, 0));
  t.b.publish_state(2, Vec3(20, 0, 0));  // 15 from robot 1: out of range
  ASSERT_TRUE(pump({&t.a, &t.b}, [&] { return t.a.state(1).has_value() && t.b.state(0).has_value(); }));

  t.b.send(1, 2, Message{});
  t.b.poll(0);
  EXPECT_EQ(t.heard, (std::vector<int>{0, 0, 0}));
  EXPECT_EQ(t.b.counters().out_of_range, 1u);
  t.b.publish_state(2, Vec3(8, 0, 0));
  Message m;
  m.stage = 5;
  t.b.send(1, 2, m);
  t.b.poll(0);
  EXPECT_EQ(t.heard, (std::vector<int>{0, 1, 1}));  // the message and the handler's reply
  EXPECT_EQ(t.b.counters().looped, 3u);
  EXPECT_EQ(t.b.counters().taken, 0u);  // nothing went through DDS

  t.b.broadcast(1, Message{});
  ASSERT_TRUE(pump({&t.a, &t.b}, [&] { return t.heard[0] == 1 && t.b.counters().taken == 1; }));
  for (int k = 0; k < 5; ++k) {
    t.a.poll(2);
    t.b.poll(2);
  }
  EXPECT_EQ(t.heard, (std::vector<int>{1, 1, 2}));  // robot 2 once, robot 1 not its own
  EXPECT_EQ(t.b.counters().looped, 4u);
  EXPECT_EQ(t.b.counters().taken, 1u);  // its own broadcast came back and was skipped
  EXPECT_EQ(t.b.counters().sent, 4u);
}

// Hearing a peer is not reaching it: its writer can be matched while its reader is not (here:
// not created yet, as discovery under load may leave it unmatched for a while).
TEST(DdsTransport, ReachesOnlyOnceThePeersReaderIsMatched) {
  DdsTransport w(make_def(8, {1}, 2));
  DdsDef late = make_def(8, {0}, 2);
  late.open_reader = false;
  DdsTransport a(late);
  // 1: with no reader of its own, only w's reader counts for a's writer.
  ASSERT_EQ(a.wait_for_transports(1, 10000), WaitStatus::Ready);
  EXPECT_TRUE(w.reaches(1));   // local
  EXPECT_FALSE(w.reaches(0));  // nothing heard of robot 0 yet
  int at_w = 0;
  w.on_receive(1, [&](const Message&) { ++at_w; });
  a.send(0, 1, Message{});
  ASSERT_TRUE(pump({&w, &a}, [&] { return at_w == 1; }));
  EXPECT_FALSE(w.reaches(0));  // heard, but a has no reader
  Message m;
  m.ids[0] = 1;
  w.send(1, 0, m);  // lost: no reader of a's is matched (volatile: no history for it later)
  a.open_reader();
  ASSERT_TRUE(pump({&w}, [&] { return w.reaches(0); }));
  std::vector<int> at_a;
  a.on_receive(0, [&](const Message& x) { at_a.push_back(x.ids[0]); });
  m.ids[0] = 2;
  w.send(1, 0, m);
  ASSERT_TRUE(pump({&w, &a}, [&] { return !at_a.empty(); }));
  a.poll(50);
  EXPECT_EQ(at_a, std::vector<int>{2});  // one writer delivers in order: 1 would come first
}

// ---- (b) two processes ---------------------------------------------------------------------

// Private network namespace with only loopback up (root only): a second wall around the test.
bool enter_loopback_netns() {
  if (::geteuid() != 0) return false;
  if (::unshare(CLONE_NEWNET) != 0) return false;  // e.g. no CAP_SYS_ADMIN in a container
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return false;
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, "lo", IFNAMSIZ - 1);
  bool ok = ::ioctl(fd, SIOCGIFFLAGS, &ifr) == 0;
  ifr.ifr_flags = static_cast<short>(ifr.ifr_flags | IFF_UP);
  ok = ok && ::ioctl(fd, SIOCSIFFLAGS, &ifr) == 0;
  ::close(fd);
  return ok;
}

// The peer process; killed on scope exit if it is still running (a failed ASSERT returns early).
class Peer {
 public:
  Peer(int domain, const std::string& partition, const std::filesystem::path& dir,
       const std::vector<std::string>& extra = {})
      : out_((dir / "peer_stdout.txt").string()), err_((dir / "peer_stderr.txt").string()) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    posix_spawn_file_actions_addopen(&fa, 2, err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    std::vector<std::string> args = {RIPSNAV_DDS_PEER, std::to_string(domain), partition};
    args.insert(args.end(), extra.begin(), extra.end());
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int rc = posix_spawn(&pid_, RIPSNAV_DDS_PEER, &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) pid_ = -1;
  }
  ~Peer() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  bool started() const { return pid_ > 0; }
  // Exit code, or -1 when it did not exit within `seconds` (then it is killed).
  int wait(double seconds) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
    while (pid_ > 0) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      if (Clock::now() > deadline) break;
      ::usleep(10000);
    }
    return -1;
  }
  std::string out() const { return slurp(out_); }
  // Waits up to `seconds` for `text` on its stdout.
  bool wait_for_output(const std::string& text, double seconds) const {
    const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
    while (out().find(text) == std::string::npos) {
      if (Clock::now() > deadline) return false;
      ::usleep(10000);
    }
    return true;
  }
  std::string err() const { return slurp(err_); }

 private:
  static std::string slurp(const std::string& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  std::string out_, err_;
  pid_t pid_ = -1;
};

TEST(DdsTransport, TwoProcessesUnicastBroadcastRangeAndNoLoss) {
  const bool netns = enter_loopback_netns();
  std::printf("[ network ] %s\n",
              netns ? "private network namespace, loopback only" : "host loopback");
  DdsDef def = make_def(2, {0, 1}, kRobots);
  def.R = kR;
  DdsTransport a(def);
  for (int r : def.local_robots) a.publish_state(r, start_pose(r));
  Peer peer(def.domain_id, def.partition, scratch("two_processes"));
  ASSERT_TRUE(peer.started());
  ASSERT_EQ(a.wait_for_transports(2, 10000), WaitStatus::Ready) << peer.err();
  ASSERT_TRUE(pump({&a}, [&] { return a.state(2) && a.state(3); }));

  std::vector<Message> inbox;  // robot 0's deliveries
  int heard1 = 0;
  a.on_receive(0, [&](const Message& m) { inbox.push_back(m); });
  a.on_receive(1, [&](const Message&) { ++heard1; });
  // Waits for n deliveries of `stage` (and of `epoch`, when given) at robot 0.
  auto wait_stage = [&](std::uint8_t stage, std::size_t n = 1, std::uint64_t epoch = 0) {
    return pump({&a}, [&] {
      std::size_t k = 0;
      for (const Message& m : inbox) k += m.stage == stage && (epoch == 0 || m.epoch == epoch);
      return k >= n;
    });
  };
  Message barrier;  // B answers in order, so its answers to earlier messages come before this echo
  barrier.stage = kPing;

  // Unicast echo. B may not know robot 0's pose yet (it drops, as unknown): retry until it does.
  Message ping;
  ping.stage = kPing;
  ping.epoch = 77;
  ping.values = {1.5, -0.0, 1e-300, 2, 3, 4, 5, 6};
  ping.ids = {-5, 1, 2, 3, 4, 5, 6, 2147483647};
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  while (inbox.empty() && Clock::now() < deadline) {
    a.send(0, 2, ping);
    pump(
        {&a}, [&] { return !inbox.empty(); }, 0.1);
  }
  ASSERT_FALSE(inbox.empty()) << "no echo from the peer process: " << peer.err();
  Message want = ping;
  want.stage = kPong;
  want.sender = 2;
  want.receiver = 0;
  EXPECT_EQ(inbox[0], want);
  inbox.clear();

  // Out of range (robot 3 at 200, robot 1 at 100): B drops these unicasts.
  a.send(0, 3, ping);
  a.send(1, 2, ping);
  // Broadcasts: from 0 only robot 2 is within R; from 1 nobody (B: 3 drops, A: robot 0 drops).
  Message bc;
  bc.stage = kBcast;
  a.broadcast(0, bc);
  a.broadcast(1, bc);
  barrier.epoch = 1001;
  a.send(0, 2, barrier);
  ASSERT_TRUE(wait_stage(kPong, 1, 1001));
  std::vector<int> ackers;
  for (const Message& m : inbox)
    if (m.stage == kBcastAck) ackers.push_back(m.ids[0]);
  EXPECT_EQ(ackers, std::vector<int>{2});

  // Robot 3 moves next to robot 0; once A has taken its new pose, it hears robot 0's broadcast.
  Message mv;
  mv.stage = kMove;
  mv.ids[0] = 3;
  mv.values[0] = 3;
  a.send(0, 2, mv);
  ASSERT_TRUE(wait_stage(kMoved));
  ASSERT_TRUE(pump({&a}, [&] { return a.state(3) && (*a.state(3))[0] == 3.0; }));
  inbox.clear();
  a.broadcast(0, bc);
  barrier.epoch = 1002;
  a.send(0, 2, barrier);
  ASSERT_TRUE(wait_stage(kPong, 1, 1002));
  ASSERT_TRUE(wait_stage(kBcastAck, 2));  // robot 3's samples share robot 2's writer: in order
  ackers.clear();
  for (const Message& m : inbox)
    if (m.stage == kBcastAck) ackers.push_back(m.ids[0]);
  std::sort(ackers.begin(), ackers.end());
  EXPECT_EQ(ackers, (std::vector<int>{2, 3}));

  // 10,000 messages each way, reliable keep-all: all of them, in order.
  constexpr int kBulkN = 10000;
  Message bulk;
  bulk.stage = kBulk;
  for (int i = 0; i < kBulkN; ++i) {
    bulk.ids[0] = i;
    a.send(0, 2, bulk);
    if (i % 1000 == 0) a.poll(0);
  }
  Message end;
  end.stage = kBulkEnd;
  a.send(0, 2, end);
  ASSERT_TRUE(wait_stage(kBulkReport));
  for (const Message& m : inbox)
    if (m.stage == kBulkReport) {
      EXPECT_EQ(m.ids[0], kBulkN);
      EXPECT_EQ(m.ids[1], 0) << "out-of-order samples at the peer";
    }
  inbox.clear();
  Message back;
  back.stage = kBulkBack;
  back.ids[0] = kBulkN;
  a.send(0, 2, back);
  ASSERT_TRUE(wait_stage(kBulkEnd));
  int n = 0, disorder = 0;
  for (const Message& m : inbox)
    if (m.stage == kBulk) disorder += m.ids[0] != n++;
  EXPECT_EQ(n, kBulkN);
  EXPECT_EQ(disorder, 0);

  Message quit;
  quit.stage = kQuit;
  a.send(0, 2, quit);
  EXPECT_EQ(a.flush(5000), WaitStatus::Ready);
  ASSERT_EQ(peer.wait(15), 0) << peer.err();
  // B: robot 3 heard only the broadcast after its move; five copies out of range (0->3 and
  // 1->2 unicasts, 0's first broadcast at 3, 1's broadcast at 2 and 3).
  unsigned long long r2 = 0, r3 = 0, oor = 0, unknown = 0;
  ASSERT_EQ(std::sscanf(peer.out().c_str(),
                        "peer r2=%llu r3=%llu out_of_range=%llu unknown_position=%llu", &r2, &r3,
                        &oor, &unknown),
            4)
      << peer.out();
  EXPECT_EQ(r3, 1u);
  EXPECT_EQ(oor, 5u);
  // A: robot 1 heard nothing; robot 0's two broadcasts missed robot 1 and robot 1's missed 0.
  EXPECT_EQ(heard1, 0);
  EXPECT_EQ(a.counters().out_of_range, 3u);
}

// ---- (c) bad configurations, missing peers ----------------------------------------------------

void expect_input_error_naming(const DdsDef& def, const std::string& file,
                               const std::string& what) {
  try {
    DdsTransport t(def);
    ADD_FAILURE() << "no error for " << file;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file, file);
    EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
    EXPECT_NE(e.message.find(what), std::string::npos) << e.what();
  }
}

TEST(DdsTransport, BadConfigFileNamesTheFile) {
  const auto dir = scratch("bad_config");
  DdsDef def = make_def(3, {0}, 1);
  def.config_file = (dir / "missing.xml").string();
  expect_input_error_naming(def, def.config_file, "cannot read");

  def.config_file = (dir / "not_xml.xml").string();
  std::ofstream(def.config_file) << "peers: 127.0.0.1\n";
  expect_input_error_naming(def, def.config_file, "not a Cyclone DDS XML configuration");

  def.config_file = (dir / "bogus.xml").string();
  std::ofstream(def.config_file)
      << "<CycloneDDS><Domain><NoSuchElement>1</NoSuchElement></Domain></CycloneDDS>\n";
  expect_input_error_naming(def, def.config_file, "rejected");

  // A valid file is used as given (here: the built-in text), and a second transport of the same
  // process and domain cannot bring another config.
  def.config_file = (dir / "good.xml").string();
  std::ofstream(def.config_file) << dds_loopback_config(4);
  DdsTransport t(def);
  EXPECT_EQ(t.domain_config(), dds_loopback_config(4));
  DdsDef other = make_def(3, {0}, 1);
  other.max_participants = 5;
  EXPECT_THROW(DdsTransport{other}, InputError);
}

TEST(DdsTransport, MissingPeerTimesOut) {
  DdsTransport t(make_def(4, {0}, 2));
  int heard = 0;
  t.on_receive(0, [&](const Message&) { ++heard; });
  EXPECT_EQ(t.wait_for_transports(2, 300), WaitStatus::Timeout);
  EXPECT_EQ(t.wait_for_transports(1, 3000), WaitStatus::Ready);  // itself
  EXPECT_EQ(t.poll(100), 0u);
  // A message to a robot nobody hosts goes nowhere; flush has no reader to wait for but itself.
  t.send(0, 1, Message{});
  EXPECT_EQ(t.flush(3000), WaitStatus::Ready);
  t.poll(50);
  EXPECT_EQ(heard, 0);
  EXPECT_EQ(t.counters().taken, 1u);
}

// Holds UDP 127.0.0.1:port as another program would (no SO_REUSEADDR). held(): bound here, or
// already bound by someone else (then the port is in use all the same).
class UdpPortHolder {
 public:
  explicit UdpPortHolder(int port) : fd_(::socket(AF_INET, SOCK_DGRAM, 0)) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    held_ = fd_ >= 0 && (::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 ||
                         errno == EADDRINUSE);
  }
  ~UdpPortHolder() { release(); }
  UdpPortHolder(const UdpPortHolder&) = delete;
  UdpPortHolder& operator=(const UdpPortHolder&) = delete;
  bool held() const { return held_; }
  void release() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_;
  bool held_ = false;
};

TEST(DdsTransport, PortClashNamesTheIndexTheDomainAndTheConfig) {
  const auto dir = scratch("port_clash");
  DdsDef def = make_def(6, {0}, 1);
  const std::string domain = "DDS domain " + std::to_string(def.domain_id);
  // Cyclone's ports for participant index i: discovery 7400 + 250 d + 10 + 2 i, data one above.
  const int base = 7410 + 250 * def.domain_id;

  // A config file that pins participant index 0, whose discovery port another socket holds.
  std::string xml = dds_loopback_config(4);
  const std::string kAuto = "<ParticipantIndex>auto</ParticipantIndex>";
  ASSERT_NE(xml.find(kAuto), std::string::npos);
  xml.replace(xml.find(kAuto), kAuto.size(), "<ParticipantIndex>0</ParticipantIndex>");
  def.config_file = (dir / "pinned.xml").string();
  std::ofstream(def.config_file) << xml;
  auto index0 = std::make_unique<UdpPortHolder>(base);
  ASSERT_TRUE(index0->held());
  ::testing::internal::CaptureStderr();  // the error is ours alone: Cyclone's log line is in it
  try {
    DdsTransport t(def);
    ADD_FAILURE() << "no error for a participant index whose port is in use";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file, def.config_file);
    EXPECT_NE(e.message.find(domain + ": participant index 0 is already in use on this host (UDP "
                                      "port " +
                             std::to_string(base) + " or " + std::to_string(base + 1)),
              std::string::npos)
        << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
  }
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");

  // The built-in config (participant index auto, 0 .. max_participants) with every index taken.
  DdsDef autodef = make_def(6, {0}, 1);
  autodef.max_participants = 1;
  UdpPortHolder index1(base + 2);
  ASSERT_TRUE(index1.held());
  try {
    DdsTransport t(autodef);
    ADD_FAILURE() << "no error when every participant index is in use";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file, "built-in DDS config");
    EXPECT_NE(e.message.find(domain + ": no free participant index (0 .. 1, UDP ports " +
                             std::to_string(base) + " .. " + std::to_string(base + 3) + ")"),
              std::string::npos)
        << e.what();
  }

  // The clash was the only problem: with the port free again, the pinned config works.
  index0.reset();
  DdsTransport t(def);
  EXPECT_EQ(t.wait_for_transports(1, 3000), WaitStatus::Ready);
}

TEST(DdsTransport, TopicOfAnotherTypeIsNamedWhenNoPeerMatches) {
  DdsTransport t(make_def(7, {0}, 2));
  const DdsDef& def = t.def();
  // A program with another IDL on our topic name, first in another partition: not a would-be
  // peer, so only the plain timeout. "seen": it has discovered our writer (and we, most likely,
  // its endpoints; if not, the next check fails rather than passes).
  Peer elsewhere(def.domain_id, def.partition + "-other", scratch("foreign_elsewhere"),
                 {"--foreign-type"});
  ASSERT_TRUE(elsewhere.started());
  ASSERT_TRUE(elsewhere.wait_for_output("seen", 15)) << elsewhere.err();
  EXPECT_EQ(t.wait_for_transports(2, 1000), WaitStatus::Timeout);

  // In our partition: the wait still ends at its timeout, now with the reason.
  Peer foreign(def.domain_id, def.partition, scratch("foreign_type"), {"--foreign-type"});
  ASSERT_TRUE(foreign.started());
  ASSERT_TRUE(foreign.wait_for_output("seen", 15)) << foreign.err();
  try {
    t.wait_for_transports(2, 3000);
    ADD_FAILURE() << "no error for a topic of ours with another type";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file, "DDS domain " + std::to_string(def.domain_id));
    EXPECT_NE(e.message.find("no peer with the ripsnav message types matched within 3000 ms (1 of "
                             "2 transports, this one included, in partition '" +
                             def.partition + "')"),
              std::string::npos)
        << e.what();
    // Only the endpoints in our partition: one writer and one reader.
    EXPECT_NE(e.message.find("topic rt/ripsnav/msg has type 'ripsnav::dds::RobotState' instead "
                             "of 'ripsnav::dds::Msg' (1 writer(s), 1 reader(s))"),
              std::string::npos)
        << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
  }
  EXPECT_EQ(t.wait_for_transports(1, 3000), WaitStatus::Ready);  // itself still works
}

// ---- (d) inherited CYCLONEDDS_URI --------------------------------------------------------------

TEST(DdsTransport, InheritedCycloneUriIsIgnoredWithAWarning) {
  // A URI that would fail (or, worse, pick real interfaces) if Cyclone read it.
  ::setenv("CYCLONEDDS_URI", "<CycloneDDS><Domain><NoSuchElement/></Domain></CycloneDDS>", 1);
  ::testing::internal::CaptureStderr();
  std::unique_ptr<DdsTransport> a;
  try {
    a = std::make_unique<DdsTransport>(make_def(5, {0}, 2));
  } catch (...) {
    ::testing::internal::GetCapturedStderr();
    throw;
  }
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("warning: ignoring CYCLONEDDS_URI"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_EQ(std::getenv("CYCLONEDDS_URI"), nullptr);
  EXPECT_EQ(a->domain_config(), dds_loopback_config(a->def().max_participants));

  // The built-in config is in effect: a second transport exchanges a message with the first.
  DdsTransport b(make_def(5, {1}, 2));
  int heard = 0;
  b.on_receive(1, [&](const Message&) { ++heard; });
  ASSERT_EQ(a->wait_for_transports(2, 10000), WaitStatus::Ready);
  a->send(0, 1, Message{});
  EXPECT_TRUE(pump({a.get(), &b}, [&] { return heard == 1; }));
}

}  // namespace
}  // namespace ripsnav
