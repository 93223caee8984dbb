#include <unistd.h>

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>

#include "coordination/dds/dds_transport_impl.hpp"
#include "maps/input_error.hpp"

namespace ripsnav {
namespace dds_detail {
namespace {

// Recursive: the last reference may be dropped inside acquire_domain, which holds the lock.
std::recursive_mutex g_domains_mu;
std::map<int, std::weak_ptr<Domain>> g_domains;

// An inherited CYCLONEDDS_URI would silently route traffic over whatever it names; we never
// want that. dds_create_domain with an explicit config does not read it, but implicit domain
// creation elsewhere in the process would, so it is removed (with one warning line). Called
// with the registry lock held, normally before Cyclone has started any thread that reads it.
void drop_inherited_uri() {
  const char* uri = std::getenv("CYCLONEDDS_URI");
  if (uri == nullptr) return;
  std::fprintf(stderr,
               "ripsnav: warning: ignoring CYCLONEDDS_URI (use DdsDef::config_file for another "
               "Cyclone DDS configuration)\n");
  ::unsetenv("CYCLONEDDS_URI");
}

// Cyclone reports why a domain cannot be created only in its log (dds_create_domain returns a
// bare DDS_RETCODE_ERROR). While one is created, its log lines are captured instead of printed,
// so that the failure becomes one line of ours; on success they are printed as Cyclone would.
// The sink is process-wide: lines of other domains' threads in that window are captured (and
// printed) too. Called with the registry lock held, so captures never nest.
class LogCapture {
 public:
  LogCapture() { dds_set_log_sink(&LogCapture::sink, this); }
  ~LogCapture() { dds_set_log_sink(nullptr, nullptr); }
  LogCapture(const LogCapture&) = delete;
  LogCapture& operator=(const LogCapture&) = delete;
  // The captured lines (trailing white space removed); restores the default sink first.
  std::vector<std::string> finish() {
    dds_set_log_sink(nullptr, nullptr);  // synchronous: no callback runs after this
    return std::move(lines_);
  }

 private:
  static void sink(void* self, const dds_log_data_t* d) {
    std::string line(d->message, d->size);
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
    auto* c = static_cast<LogCapture*>(self);
    std::lock_guard lock(c->mu_);
    c->lines_.push_back(std::move(line));
  }
  std::mutex mu_;
  std::vector<std::string> lines_;
};

// "config: ... (CYCLONEDDS_URI+0 line 1)": Cyclone names the XML it was given after the
// environment variable even when it came from dds_create_domain (here: the file's text).
std::string tidy_cyclone_line(std::string line) {
  const std::string uri = "CYCLONEDDS_URI+0 line";
  if (auto at = line.find(uri); at != std::string::npos) line.replace(at, uri.size(), "line");
  return line;
}

// The one-line reason a dds_create_domain failed, from Cyclone's log lines.
[[noreturn]] void throw_domain_error(int domain_id, int max_participants, const std::string& source,
                                     dds_return_t rc, const std::vector<std::string>& log) {
  const std::string file = source.empty() ? "built-in DDS config" : source;
  const std::string domain = "DDS domain " + std::to_string(domain_id);
  for (const std::string& l : log) {
    // A fixed <ParticipantIndex> whose unicast ports another socket of this host holds.
    int d = 0, index = 0;
    unsigned disc = 0, data = 0;
    const auto at = l.find("failed to create unicast sockets for domain");
    if (at != std::string::npos &&
        std::sscanf(l.c_str() + at,
                    "failed to create unicast sockets for domain %d participant index %d "
                    "(ports %u, %u)",
                    &d, &index, &disc, &data) == 4)
      throw InputError(file, domain + ": participant index " + std::to_string(index) +
                                 " is already in use on this host (UDP port " +
                                 std::to_string(disc) + " or " + std::to_string(data) +
                                 " is bound by another process, e.g. a DDS participant with the "
                                 "same fixed <ParticipantIndex>); use another index, "
                                 "<ParticipantIndex>auto</ParticipantIndex> or another domain");
    // ParticipantIndex auto, and every index up to MaxAutoParticipantIndex is taken.
    if (l.find("Failed to find a free participant index") != std::string::npos) {
      const std::string range =
          source.empty() ? " (0 .. " + std::to_string(max_participants) + ", UDP ports " +
                               std::to_string(7410 + 250 * domain_id) + " .. " +
                               std::to_string(7411 + 250 * domain_id + 2 * max_participants) + ")"
                         : " up to its MaxAutoParticipantIndex";
      throw InputError(file, domain + ": no free participant index" + range +
                                 ": all are in use on this host (other DDS processes of this "
                                 "domain, or other programs on those ports); stop them, or use "
                                 "another domain or more participants");
    }
  }
  std::string why;  // Cyclone's own explanation, e.g. an unknown element
  for (const std::string& l : log) why += (why.empty() ? "" : "; ") + tidy_cyclone_line(l);
  if (why.empty()) why = dds_strretcode(rc);
  if (source.empty())
    throw DdsError("dds_create_domain(" + std::to_string(domain_id) +
                   ") with the built-in loopback config: " + why);
  throw InputError(source,
                   "Cyclone DDS rejected this configuration for " + domain + " (" + why + ")");
}

}  // namespace

// Deleted under the lock, so that a transport created meanwhile in another thread does not
// see the registry entry expired while Cyclone still has the domain (and fail to recreate it).
Domain::~Domain() {
  std::lock_guard lock(g_domains_mu);
  handle.reset();
}

std::string read_config_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot read the Cyclone DDS configuration file");
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path, "cannot read the Cyclone DDS configuration file");
  std::string text = ss.str();
  if (text.find('<') == std::string::npos)
    throw InputError(path, "not a Cyclone DDS XML configuration (no '<CycloneDDS>' element)");
  return text;
}

std::shared_ptr<Domain> acquire_domain(int domain_id, const std::string& config,
                                       const std::string& source, int max_participants) {
  std::lock_guard lock(g_domains_mu);
  drop_inherited_uri();
  if (auto d = g_domains[domain_id].lock()) {
    // Same process, same domain: one config only (Cyclone cannot reconfigure a live domain).
    if (d->config != config)
      throw InputError(source.empty() ? "built-in DDS config" : source,
                       "DDS domain " + std::to_string(domain_id) +
                           " already exists in this process with another configuration");
    return d;
  }
  // Must come before any participant: a participant of a domain that does not exist yet makes
  // Cyclone create it implicitly with its default config, on every interface.
  LogCapture capture;
  const dds_entity_t h = dds_create_domain(domain_id, config.c_str());
  const std::vector<std::string> log = capture.finish();
  if (h < 0) throw_domain_error(domain_id, max_participants, source, h, log);
  for (const std::string& l : log) std::fprintf(stderr, "%s\n", l.c_str());
  auto d = std::make_shared<Domain>();
  d->handle = Entity(h, "dds_create_domain");
  d->config = config;
  g_domains[domain_id] = d;
  return d;
}

}  // namespace dds_detail

std::string dds_loopback_config(int max_participants) {
  // Unicast on 127.0.0.1 only. AllowMulticast=false also turns off multicast discovery, so
  // participants find each other through the peer list: SPDP goes to the unicast ports of
  // participant indices 0 .. MaxAutoParticipantIndex on 127.0.0.1. DontRoute sets SO_DONTROUTE:
  // even a misrouted packet cannot go through a gateway.
  std::string xml =
      "<CycloneDDS><Domain>"
      "<General>"
      "<Interfaces><NetworkInterface address=\"127.0.0.1\" multicast=\"false\"/></Interfaces>"
      "<AllowMulticast>false</AllowMulticast>"
      "<DontRoute>true</DontRoute>"
      "</General>"
      "<Discovery>"
      "<ParticipantIndex>auto</ParticipantIndex>"
      "<MaxAutoParticipantIndex>" +
      std::to_string(max_participants) +
      "</MaxAutoParticipantIndex>"
      "<Peers><Peer Address=\"127.0.0.1\"/></Peers>"
      "</Discovery>"
      "</Domain></CycloneDDS>";
  return xml;
}

}  // namespace ripsnav
