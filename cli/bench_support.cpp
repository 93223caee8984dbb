#include "cli/bench_support.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "maps/input_error.hpp"
#include "maps/scenario.hpp"

extern char** environ;

namespace ripsnav::cli::bench {

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (const char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

std::vector<std::int64_t> parse_int_list(const std::string& option, const std::string& text,
                                         std::int64_t lo, std::int64_t hi) {
  const std::string expected = "expected a comma-separated list of integers in " +
                               std::to_string(lo) + ".." + std::to_string(hi);
  std::vector<std::int64_t> out;
  for (const auto& item : split(text, ',')) {
    std::int64_t v = 0;
    const char* end = item.data() + item.size();
    const auto [p, ec] = std::from_chars(item.data(), end, v);
    if (item.empty() || ec != std::errc() || p != end || v < lo || v > hi)
      throw InputError(option, expected + ", got '" + item + "'");
    if (std::find(out.begin(), out.end(), v) != out.end())
      throw InputError(option, expected + ", got " + item + " twice");
    out.push_back(v);
  }
  return out;
}

void check_pushes(const std::string& option, const std::string& text) {
  if (text != "auto" && parse_int_list(option, text, 1, 100000).size() != 1)
    throw InputError(option, "expected auto or one integer in [1, 100000], got '" + text + "'");
}

std::vector<std::string> parse_name_list(const std::string& option, const std::string& text) {
  std::vector<std::string> out;
  for (const auto& item : split(text, ',')) {
    if (item.empty())
      throw InputError(option, "expected a comma-separated list of names, got '" + text + "'");
    if (std::find(out.begin(), out.end(), item) != out.end())
      throw InputError(option, "'" + item + "' is listed twice");
    out.push_back(item);
  }
  return out;
}

int Csv::col(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  return -1;
}

std::optional<Csv> read_csv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  Csv c;
  std::size_t pos = 0;
  bool first = true;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) break;  // a partial last row
    std::string line = text.substr(pos, nl - pos);
    pos = nl + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (first) {
      c.header = split(line, ',');
      first = false;
      continue;
    }
    if (line.empty()) continue;
    auto row = split(line, ',');
    if (row.size() == c.header.size()) c.rows.push_back(std::move(row));
  }
  return c;
}

std::map<std::string, std::string> read_summary_fields(const std::string& path) {
  std::map<std::string, std::string> out;
  std::ifstream in(path);
  std::string line;
  // run_folder.cpp writes one "key": value pair per line.
  while (std::getline(in, line)) {
    const std::size_t k0 = line.find('"');
    if (k0 == std::string::npos) continue;
    const std::size_t k1 = line.find('"', k0 + 1);
    const std::size_t colon = k1 == std::string::npos ? k1 : line.find(':', k1);
    if (colon == std::string::npos) continue;
    std::string v = line.substr(colon + 1);
    while (!v.empty() && (v.back() == ',' || v.back() == ' ' || v.back() == '\r')) v.pop_back();
    while (!v.empty() && v.front() == ' ') v.erase(v.begin());
    if (v.size() >= 2 && v.front() == '"' && v.back() == '"') v = v.substr(1, v.size() - 2);
    out[line.substr(k0 + 1, k1 - k0 - 1)] = v;
  }
  return out;
}

std::optional<double> to_double(const std::string& s) {
  if (s.empty()) return std::nullopt;
  double v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::string fmt(std::optional<double> v) {
  if (!v) return "";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", *v);
  return buf;
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (const double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

std::optional<double> sample_std(const std::vector<double>& v) {
  if (v.size() < 2) return std::nullopt;
  const double m = mean(v);
  double s = 0;
  for (const double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double at = q * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(at));
  if (i + 1 >= v.size()) return v.back();
  return v[i] + (at - static_cast<double>(i)) * (v[i + 1] - v[i]);
}

std::optional<double> loglog_slope(const std::vector<double>& x, const std::vector<double>& y) {
  std::vector<double> lx, ly;
  for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) {
    if (x[i] > 0 && y[i] > 0) {
      lx.push_back(std::log(x[i]));
      ly.push_back(std::log(y[i]));
    }
  }
  if (std::set<double>(lx.begin(), lx.end()).size() < 2) return std::nullopt;
  const double mx = mean(lx), my = mean(ly);
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < lx.size(); ++i) {
    sxy += (lx[i] - mx) * (ly[i] - my);
    sxx += (lx[i] - mx) * (lx[i] - mx);
  }
  return sxy / sxx;
}

namespace {

std::vector<char*> c_strings(std::vector<std::string>& v) {
  std::vector<char*> out;
  for (auto& s : v) out.push_back(s.data());
  out.push_back(nullptr);
  return out;
}

}  // namespace

pid_t spawn_self(const std::vector<std::string>& args, const std::string& log_path,
                 const std::vector<std::string>& env_overrides) {
  std::vector<std::string> argv{"/proc/self/exe"};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string entry = *e;
    const std::string key = entry.substr(0, entry.find('='));
    const bool replaced =
        std::any_of(env_overrides.begin(), env_overrides.end(),
                    [&](const std::string& o) { return o.rfind(key + "=", 0) == 0; });
    if (!replaced) env.push_back(entry);
  }
  env.insert(env.end(), env_overrides.begin(), env_overrides.end());
  auto cargv = c_strings(argv);
  auto cenv = c_strings(env);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  // The child's stdout (its run folder) and messages go to its log, never to our stdout.
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, "/proc/self/exe", &fa, nullptr, cargv.data(), cenv.data());
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0)
    throw std::runtime_error(std::string("cannot start a mission: ") + std::strerror(rc));
  return pid;
}

pid_t spawn_program(const std::vector<std::string>& argv) {
  std::vector<std::string> copy = argv;
  auto cargv = c_strings(copy);
  pid_t pid = 0;
  if (posix_spawn(&pid, copy[0].c_str(), nullptr, nullptr, cargv.data(), environ) != 0) return -1;
  return pid;
}

ChildExit wait_child(pid_t pid) {
  ChildExit out;
  int status = 0;
  rusage ru{};
  pid_t got = -1;
  do {
    got = wait4(pid, &status, 0, &ru);
  } while (got < 0 && errno == EINTR);
  if (got < 0) throw std::runtime_error(std::string("wait4: ") + std::strerror(errno));
  out.pid = got;
  out.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  out.max_rss_kib = ru.ru_maxrss;  // Linux: KiB
  return out;
}

std::string last_line(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

void check_range(const char* option, std::int64_t v, std::int64_t lo, std::int64_t hi) {
  if (v < lo || v > hi)
    throw InputError(option, "expected an integer in " + std::to_string(lo) + ".." +
                                 std::to_string(hi) + ", got " + std::to_string(v));
}

void write_scenario(const std::string& path, const std::string& text) {
  (void)parse_scenario(text, path);
  std::ofstream f(path);
  f << text;
  if (!f) throw InputError(path, "cannot write file");
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + v[i];
  return s;
}

std::string column_min(const std::string& steps_csv, const std::string& name) {
  const auto csv = read_csv(steps_csv);
  if (!csv || csv->col(name) < 0) return "";
  std::optional<double> best;
  for (const auto& row : csv->rows)
    if (const auto v = to_double(row[static_cast<std::size_t>(csv->col(name))]))
      best = best ? std::min(*best, *v) : *v;
  return fmt(best);
}

void Progress::line(const std::string& s) {
  if (!show_) return;
  std::string padded = s;
  if (padded.size() < width_) padded.append(width_ - padded.size(), ' ');
  width_ = s.size();
  std::fprintf(stderr, "\r%s", padded.c_str());
  std::fflush(stderr);
}

void Progress::done() {
  if (show_ && width_ > 0) std::fprintf(stderr, "\n");
  width_ = 0;
}

namespace {
std::atomic<bool> g_stop{false};
extern "C" void on_bench_sigint(int) { g_stop.store(true); }
}  // namespace

SigintGuard::SigintGuard() {
  g_stop.store(false);
  prev_ = std::signal(SIGINT, on_bench_sigint);
}

SigintGuard::~SigintGuard() { std::signal(SIGINT, prev_); }

bool stop_requested() { return g_stop.load(); }

}  // namespace ripsnav::cli::bench
