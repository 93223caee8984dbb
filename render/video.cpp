#include "render/video.hpp"

#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>

extern char** environ;

namespace ripsnav::render {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

std::string shell_quote(const std::string& s) {
  const bool plain = !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) {
    return std::isalnum(c) || std::strchr("-_./=:+%,", c) != nullptr;
  });
  if (plain) return s;
  std::string out = "'";
  for (const char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string command_line(const std::vector<std::string>& args) {
  std::string s;
  for (const auto& a : args) s += (s.empty() ? "" : " ") + shell_quote(a);
  return s;
}

}  // namespace

std::optional<VideoFormat> video_format(const std::string& file) {
  const std::string ext = lower(std::filesystem::path(file).extension().string());
  if (ext == ".mp4") return VideoFormat::Mp4;
  if (ext == ".gif") return VideoFormat::Gif;
  return std::nullopt;
}

std::vector<std::string> ffmpeg_args(const VideoDef& def) {
  const std::string input = (std::filesystem::path(def.frames_dir) / "frame_%06d.png").string();
  const std::string fps = std::to_string(def.fps);
  std::vector<std::string> a = {"ffmpeg",     "-nostdin", "-y", "-loglevel", "error",
                                "-framerate", fps,        "-i", input};
  if (video_format(def.file) == VideoFormat::Gif) {
    a.insert(a.end(), {"-vf", "split[s0][s1];[s0]palettegen[p];[s1][p]paletteuse"});
  } else {
    a.insert(a.end(), {"-vf", "scale=trunc(iw/2)*2:trunc(ih/2)*2", "-c:v", "libx264", "-pix_fmt",
                       "yuv420p", "-movflags", "+faststart"});
  }
  a.push_back(def.file);
  return a;
}

std::optional<std::string> find_on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (!path) return std::nullopt;
  std::string dirs = path;
  std::size_t start = 0;
  for (;;) {
    const std::size_t colon = dirs.find(':', start);
    std::string dir = dirs.substr(start, colon == std::string::npos ? colon : colon - start);
    if (dir.empty()) dir = ".";
    const std::string full = dir + "/" + name;
    struct stat st {};
    if (::stat(full.c_str(), &st) == 0 && S_ISREG(st.st_mode) &&
        ::access(full.c_str(), X_OK) == 0) {
      return full;
    }
    if (colon == std::string::npos) return std::nullopt;
    start = colon + 1;
  }
}

VideoResult make_video(const VideoDef& def) {
  VideoResult r;
  const std::vector<std::string> args = ffmpeg_args(def);
  r.command = command_line(args);
  const auto exe = find_on_path("ffmpeg");
  if (!exe) {
    r.status = VideoStatus::FfmpegMissing;
    r.message =
        "ffmpeg not found on PATH: install the Debian package ffmpeg (apt-get install "
        "ffmpeg) and run: " +
        r.command;
    return r;
  }
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = ::posix_spawn(&pid, exe->c_str(), nullptr, nullptr, argv.data(), environ);
  if (rc != 0) {
    r.message = "cannot start " + *exe + ": " + std::strerror(rc);
    return r;
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      r.message = std::string("waitpid failed: ") + std::strerror(errno);
      return r;
    }
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
    r.status = VideoStatus::Written;
    r.message = def.file;
    return r;
  }
  std::error_code ec;
  std::filesystem::remove(def.file, ec);
  r.message = "ffmpeg failed (" +
              (WIFEXITED(status) ? "exit code " + std::to_string(WEXITSTATUS(status))
                                 : std::string("killed by a signal")) +
              "); command: " + r.command;
  return r;
}

}  // namespace ripsnav::render
