// Helpers of `ripsnav bench`: option lists, small CSV/JSON readers for run folders, statistics,
// and running this executable as a child process with its peak memory.
#pragma once
#include <sys/types.h>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace ripsnav::cli::bench {

// "20,35,50" -> {20, 35, 50}; every entry an integer in [lo, hi], no duplicates. InputError naming
// `option` otherwise.
std::vector<std::int64_t> parse_int_list(const std::string& option, const std::string& text,
                                         std::int64_t lo, std::int64_t hi);
// "a,b" -> {"a", "b"}; empty entries and duplicates are an InputError naming `option`.
std::vector<std::string> parse_name_list(const std::string& option, const std::string& text);
// A planner.pushes value for a bench option: "auto" or one integer in [1, 100000]; else throws.
void check_pushes(const std::string& option, const std::string& text);

std::vector<std::string> split(const std::string& s, char sep);

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;  // rows with as many fields as the header
  // Index of a column, or -1.
  int col(const std::string& name) const;
};
// Reads a CSV without quoting (what ripsnav writes); nullopt when the file cannot be opened.
// A last line without its newline (a writer interrupted mid-row) is dropped.
std::optional<Csv> read_csv(const std::string& path);

// The scalar fields of a summary.json, as their JSON text (strings without quotes). A light
// reader on purpose: non-finite doubles are written as inf/nan, which JSON parsers reject.
std::map<std::string, std::string> read_summary_fields(const std::string& path);

// Parses a finite double; nullopt for empty, non-numeric or non-finite text.
std::optional<double> to_double(const std::string& s);
// "%.9g", or "" for nullopt.
std::string fmt(std::optional<double> v);

double mean(const std::vector<double>& v);
// Sample standard deviation (n - 1); nullopt below two values.
std::optional<double> sample_std(const std::vector<double>& v);
// Linear-interpolated quantile q in [0, 1] of unsorted values (numpy's default); v not empty.
double quantile(std::vector<double> v, double q);
// Least-squares slope of log(y) against log(x) over the pairs with x, y > 0; nullopt below two
// distinct x.
std::optional<double> loglog_slope(const std::vector<double>& x, const std::vector<double>& y);

// Starts this executable with args (argv[0] excluded); its stdout and stderr go to log_path.
// env_overrides ("K=V") replace or extend the inherited environment. Throws on spawn failure.
pid_t spawn_self(const std::vector<std::string>& args, const std::string& log_path,
                 const std::vector<std::string>& env_overrides);
// Starts an arbitrary program with args (argv[0] included) with inherited stdout/stderr; -1 when
// it cannot be started.
pid_t spawn_program(const std::vector<std::string>& argv);

struct ChildExit {
  pid_t pid = -1;
  int exit_code = -1;            // -1 when killed by a signal
  std::int64_t max_rss_kib = 0;  // ru_maxrss of the child
};
// Waits for one child (pid, or any child for -1); retries when a signal interrupts the wait.
ChildExit wait_child(pid_t pid);

// The last non-empty line of a text file ("" when missing or empty).
std::string last_line(const std::string& path);

inline constexpr int kExitInterrupted = 130;

// InputError naming `option` unless lo <= v <= hi.
void check_range(const char* option, std::int64_t v, std::int64_t lo, std::int64_t hi);
// Writes the scenario and parses it back, so that a bad value is reported before any mission
// starts (the child would report it too, but only in its log).
void write_scenario(const std::string& path, const std::string& text);
// Joins with commas.
std::string join(const std::vector<std::string>& v);
// Min of a steps.csv column as fmt() text, "" when absent (for summaries without
// min_separation/min_clearance).
std::string column_min(const std::string& steps_csv, const std::string& name);

// One-line progress on a TTY stderr only.
class Progress {
 public:
  explicit Progress(bool show) : show_(show) {}
  void line(const std::string& s);
  void done();

 private:
  bool show_;
  std::size_t width_ = 0;
};

// While alive, SIGINT only sets a flag: benches stop launching missions; the running ones end
// `interrupted` (they get the signal too).
class SigintGuard {
 public:
  SigintGuard();
  ~SigintGuard();
  SigintGuard(const SigintGuard&) = delete;
  SigintGuard& operator=(const SigintGuard&) = delete;

 private:
  void (*prev_)(int) = nullptr;
};
// True once SIGINT arrived under the current SigintGuard.
bool stop_requested();

}  // namespace ripsnav::cli::bench
