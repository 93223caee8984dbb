// Video from rendered frames with ffmpeg, when it is installed: H.264 MP4 (yuv420p; odd sizes are
// cropped to even by a scale filter) or GIF (palettegen / paletteuse). ffmpeg runs as a child
// process with an argument vector (no shell).
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace ripsnav::render {

enum class VideoFormat : std::uint8_t { Mp4, Gif };

// From the file name's extension (.mp4 / .gif, any case); nullopt otherwise.
std::optional<VideoFormat> video_format(const std::string& file);

struct VideoDef {
  std::string frames_dir;  // holds frame_000000.png, frame_000001.png, ...
  std::string file;
  int fps = 10;
};

enum class VideoStatus : std::uint8_t { Written, FfmpegMissing, Failed };

struct VideoResult {
  VideoStatus status = VideoStatus::Failed;
  std::string message;  // what happened, one line
  std::string command;  // the ffmpeg command line (to run by hand)
};

// The ffmpeg argument vector (argv[0] = "ffmpeg").
std::vector<std::string> ffmpeg_args(const VideoDef& def);
// Full path of an executable found on PATH.
std::optional<std::string> find_on_path(const std::string& name);

VideoResult make_video(const VideoDef& def);

}  // namespace ripsnav::render
