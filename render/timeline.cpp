#include "render/timeline.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "geometry/motion.hpp"
#include "maps/input_error.hpp"

namespace ripsnav::render {
namespace {

std::string fmt_g(double v, const char* f = "%.6g") {
  char buf[48];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace

std::vector<FrameTime> step_frames(const RunData& run) {
  std::vector<FrameTime> out(run.frames.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i].frame = i;
  return out;
}

std::vector<FrameTime> sample_schedule(const RunData& run, double fps, long long max_frames) {
  if (!(fps > 0) || !std::isfinite(fps))
    throw InputError("--fps", "expected a finite number > 0, got " + fmt_g(fps));
  const auto& fr = run.frames;
  for (std::size_t i = 1; i < fr.size(); ++i) {
    if (fr[i].step != fr[i - 1].step + 1) {
      throw InputError("--fps", "expected every trajectory step in trajectory.csv (it records " +
                                    std::to_string(fr[i - 1].step) + " then " +
                                    std::to_string(fr[i].step) + ", trajectory_every " +
                                    std::to_string(run.summary.trajectory_every) +
                                    "); render without --fps");
    }
  }
  const double begin = fr.front().clock_s, end = fr.back().clock_s;
  std::vector<FrameTime> out;
  std::size_t base = 0;  // the largest frame index whose clock is <= t (times ascend)
  for (long long j = 0;; ++j) {
    const double t = begin + double(j) / fps;
    const bool last = !(t < end);
    if (static_cast<long long>(out.size()) >= max_frames) {
      // Roughly (end - begin) * fps + 1 frames; said as such, not counted one by one.
      throw InputError(
          "--fps", fmt_g(fps) + " frames per second over steps " + std::to_string(fr.front().step) +
                       ".." + std::to_string(fr.back().step) + " (" + fmt_g(end - begin, "%.2f") +
                       " s of schedule) make about " +
                       fmt_g(std::floor((end - begin) * fps) + 1, "%.0f") +
                       " frames, more than --max-frames " + std::to_string(max_frames) +
                       "; lower --fps, narrow --from/--to or raise --max-frames");
    }
    FrameTime ft;
    ft.clock_s = last ? end : t;
    if (last) {
      ft.frame = fr.size() - 1;
    } else {
      while (base + 1 < fr.size() && fr[base + 1].clock_s <= t) ++base;
      ft.frame = base;
      ft.local_s = t - fr[base].clock_s;
    }
    out.push_back(ft);
    if (last) return out;
  }
}

RobotFrame positions_at(const RunData& run, const FrameTime& at) {
  RobotFrame out = run.frames.at(at.frame);
  if (!at.local_s) return out;
  const auto it = run.moves.find(out.step + 1);
  if (it == run.moves.end()) return out;
  const double t = *at.local_s;
  std::vector<bool> seen(out.pos.size(), false);
  for (const MoveRow& m : it->second) {
    const auto r = std::size_t(m.robot);
    if (r >= out.pos.size()) continue;  // inserted at the next step: not shown yet
    if (seen[r] && t < m.t_start) continue;
    seen[r] = true;
    out.pos[r] = position_at(TimedMove<3>{m.from, m.to, m.t_start, m.t_end}, t);
  }
  return out;
}

}  // namespace ripsnav::render
